"""Running a study: chunks of cases on joblib's loky processes or a Dask cluster, each chunk
one Parquet file written atomically, a manifest, and resumption.

Layout of an output folder::

    DIR/manifest.json          spec hash, package version, seed, case and chunk counts, columns
    DIR/spec.toml              the spec as given
    DIR/chunks/chunk-000012.parquet   cases 12 * chunk_size .. (one file per finished chunk)

A chunk is computed in a worker and written by the calling process to a temporary name, then
renamed (``os.replace``, atomic on one file system), so a file under its final name is always
whole. Rerunning the same spec into the same folder computes only the chunks whose file is
missing; an interrupted run (Ctrl-C, a killed worker or a killed parent) loses at most the
chunks in flight. A folder holding another spec is refused. The rows depend only on the spec
and the case index (:mod:`robots.study.cases`), so the table is the same whatever the number of
jobs or the backend, timings aside.

Threads: every worker runs one case at a time with BLAS and numba pinned to one thread, set in
its environment before it imports numpy (loky: ``inner_max_num_threads=1``; Dask workers
started by :func:`local_cluster`: the nanny's ``env``; Dask's nannies pin the BLAS libraries by
default, ``distributed.nanny.pre-spawn-environ``).
"""

from __future__ import annotations

import json
import os
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from .cases import SCHEMA, run_chunk
from .spec import Spec, SpecError
from .spec import load as load_spec

MANIFEST = "manifest.json"
CHUNKS = "chunks"
# the environment of a worker: one BLAS / OpenMP / numba thread
PINNED_ENV = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                                     "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMBA_NUM_THREADS",
                                     "NUMEXPR_NUM_THREADS")}


@dataclass(frozen=True)
class RunResult:
    """What :func:`run` did: ``computed`` chunks this time, ``skipped`` ones already on disk,
    ``cases`` in the study, ``seconds`` of wall time, ``backend`` ``"loky"``, ``"sequential"``
    or ``"dask"``."""

    out: Path
    cases: int
    chunks: int
    computed: int
    skipped: int
    seconds: float
    backend: str


def chunk_path(out: Path, c: int) -> Path:
    return Path(out) / CHUNKS / f"chunk-{c:06d}.parquet"


def _version() -> str:
    import importlib.metadata as md

    try:
        return md.version("stancelab")
    except md.PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def _write_atomic(path: Path, write) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def manifest(spec: Spec) -> dict:
    return {"spec_hash": spec.hash, "name": spec.name, "stancelab_version": _version(), "seed": spec.seed,
            "cases": spec.cases, "chunk_size": spec.chunk_size, "chunks": spec.chunks,
            "groups": [{"name": g.name, "source": g.source, "count": g.count} for g in spec.groups],
            "frictions": [f.label for f in spec.frictions],
            **({"disturbances": [d.label for d in spec.disturbances]} if spec.disturbances else {}),
            **({"torque_limits": [t.label for t in spec.limits]} if spec.limits else {}),
            "columns": SCHEMA.names, "spec": spec.to_dict()}


def prepare(spec: Spec, out: str | Path, spec_text: str | None = None) -> Path:
    """Create (or check) the output folder of ``spec``; remove leftovers of interrupted writes.
    A folder whose manifest has another spec hash raises :class:`SpecError`."""
    out = Path(out)
    (out / CHUNKS).mkdir(parents=True, exist_ok=True)
    mpath = out / MANIFEST
    if mpath.exists():
        try:
            old = json.loads(mpath.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise SpecError(f"--out {out}: its {MANIFEST} cannot be read ({exc})") from None
        if old.get("spec_hash") != spec.hash:
            theirs = str(old.get("spec_hash"))[:12]
            raise SpecError(f"--out {out}: it holds another study (spec hash {theirs}, this spec "
                            f"{spec.hash[:12]}); choose another folder")
    else:
        _write_atomic(mpath, lambda p: p.write_text(json.dumps(manifest(spec), indent=2)))
    if spec_text is not None and not (out / "spec.toml").exists():
        _write_atomic(out / "spec.toml", lambda p: p.write_text(spec_text))
    for tmp in (out / CHUNKS).glob(".*.tmp"):
        tmp.unlink()
    return out


def missing(spec: Spec, out: str | Path) -> list[int]:
    """The chunks of ``spec`` with no file in ``out``."""
    return [c for c in range(spec.chunks) if not chunk_path(Path(out), c).exists()]


def _save(out: Path, c: int, table: pa.Table) -> None:
    _write_atomic(chunk_path(out, c), lambda p: pq.write_table(table, p))


def _progress(spec: Spec, done: int, show: bool | None):
    from tqdm import tqdm

    disable = (not sys.stderr.isatty()) if show is None else not show
    return tqdm(total=spec.cases, initial=done, unit="case", unit_scale=True, desc=spec.name,
                disable=disable, smoothing=0.1, dynamic_ncols=True)


def _joblib(spec: Spec, todo: list[int], n_jobs: int):
    from joblib import Parallel, delayed, parallel_config

    with parallel_config(backend="loky", inner_max_num_threads=1):
        par = Parallel(n_jobs=n_jobs, return_as="generator_unordered", batch_size=1, pre_dispatch="2*n_jobs")
        yield from par(delayed(_numbered)(spec, c) for c in todo)


def _numbered(spec: Spec, c: int) -> tuple[int, pa.Table]:
    return c, run_chunk(spec, c)


def _dask(spec: Spec, todo: list[int], scheduler):
    from distributed import Client, as_completed

    client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
    try:
        spec_f = client.scatter(spec, broadcast=True)
        futures = client.map(_numbered, [spec_f] * len(todo), todo, pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)
    finally:
        if client is not scheduler:
            client.close()


def run(spec: Spec | str | Path, out: str | Path, n_jobs: int | None = None, scheduler=None,
        progress: bool | None = None, on_chunk=None) -> RunResult:
    """Run (or resume) ``spec`` into folder ``out``.

    ``spec``: a :class:`Spec` or the path of its TOML file. ``n_jobs``: loky worker processes
    (default: all cores; 1 runs in this process). ``scheduler``: a Dask scheduler address
    (``"tcp://HOST:PORT"``) or a ``distributed.Client``; when given, the chunks run on that
    cluster instead. ``progress``: the tqdm bar (``None``: only on a terminal).
    ``on_chunk(c, table)``: called after chunk ``c`` is on disk."""
    text = None
    if not isinstance(spec, Spec):
        text = Path(spec).read_text() if Path(spec).is_file() else None
        spec = load_spec(spec)
    if n_jobs is not None and (isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0):
        raise SpecError(f"--n-jobs must be a non-zero integer, got {n_jobs!r}")
    out = prepare(spec, out, text)
    todo = missing(spec, out)
    skipped = spec.chunks - len(todo)
    done_cases = spec.cases - sum(len(spec.chunk_range(c)) for c in todo)
    t0 = time.perf_counter()
    if scheduler is not None:
        backend, stream = "dask", _dask(spec, todo, scheduler)
    elif n_jobs == 1 or (n_jobs is None and (os.cpu_count() or 1) == 1) or len(todo) <= 1:
        backend, stream = "sequential", (_numbered(spec, c) for c in todo)
    else:
        backend, stream = "loky", _joblib(spec, todo, -1 if n_jobs is None else n_jobs)
    computed = 0
    with _progress(spec, done_cases, progress) as bar:
        for c, table in stream:
            _save(out, c, table)
            computed += 1
            bar.update(table.num_rows)
            if on_chunk is not None:
                on_chunk(c, table)
    return RunResult(out, spec.cases, spec.chunks, computed, skipped, time.perf_counter() - t0, backend)


def read(out: str | Path, complete: bool = True):
    """The study's table (a pandas DataFrame sorted by case) from the chunk files of ``out``.
    ``complete``: raise :class:`SpecError` unless every chunk is there."""
    out = Path(out)
    mpath = out / MANIFEST
    if not mpath.is_file():
        raise SpecError(f"{out}: no {MANIFEST}; not a study folder")
    man = json.loads(mpath.read_text())
    files = sorted((out / CHUNKS).glob("chunk-*.parquet"))
    if complete and len(files) != man["chunks"]:
        raise SpecError(f"{out}: {len(files)} of {man['chunks']} chunks are done; rerun `stancelab study "
                        "run` with the same spec and --out to finish it")
    if not files:
        return SCHEMA.empty_table().to_pandas()
    table = pa.concat_tables([_conform(pq.read_table(f)) for f in files])
    return table.to_pandas().sort_values("case", kind="stable").reset_index(drop=True)


def _conform(table: pa.Table) -> pa.Table:
    """A chunk in :data:`SCHEMA`: the columns a chunk written before they existed lacks are
    filled as a case without disturbance or limits fills them (NaN, ``""``, 0, ``[]``)."""
    n = table.num_rows
    cols = []
    for field in SCHEMA:
        if field.name in table.column_names:
            cols.append(table.column(field.name).cast(field.type))
            continue
        t = field.type
        value = (float("nan") if pa.types.is_floating(t) else "" if pa.types.is_string(t)
                 else [] if pa.types.is_list(t) else False if pa.types.is_boolean(t) else 0)
        cols.append(pa.array([value] * n, type=t))
    return pa.Table.from_arrays(cols, schema=SCHEMA)


def local_cluster(n_workers: int = 2, processes: bool = True):
    """A Dask ``LocalCluster``, one thread per worker, no dashboard: worker processes on the
    loopback interface only with BLAS and numba pinned to one thread in their environment, or
    (``processes=False``) worker threads in this process, which share its libraries' threads."""
    from distributed import LocalCluster

    # worker processes listen on 127.0.0.1 only; threads (processes=False) talk in-process (inproc://)
    kw = {"env": dict(PINNED_ENV), "host": "127.0.0.1"} if processes else {}
    return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes,
                        dashboard_address=None, **kw)


__all__ = ["PINNED_ENV", "RunResult", "chunk_path", "local_cluster", "manifest", "missing", "prepare", "read",
           "run"]
