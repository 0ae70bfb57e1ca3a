"""Studies at scale: a TOML spec of stances and friction models, run case by case on joblib
(loky) processes or a Dask cluster into chunked Parquet files, resumable, and reported.

:func:`load` reads and checks a spec (:mod:`.spec`), :func:`run` computes or resumes it
(:mod:`.engine`; each case is :func:`.cases.run_case`), :func:`read` gives its table as a pandas
DataFrame and :func:`report` its summary and figures (:mod:`.report`). :func:`add_commands`
registers ``stancelab study run`` and ``stancelab study report`` on the command line.
"""

from .cli import add_commands
from .engine import RunResult, local_cluster, read, run
from .report import StudyReport, report
from .spec import Spec, SpecError, load, loads

__all__ = ["RunResult", "Spec", "SpecError", "StudyReport", "add_commands", "load", "loads", "local_cluster",
           "read", "report", "run"]
