"""Run this folder's study spec (see ``papers/_study.py`` and this folder's README).

    python papers/friction_models/run.py                 # a 1/50 slice, about a minute
    nice -n 10 python papers/friction_models/run.py --full --dask 20  # all, then 1/20 on Dask
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _study import main

if __name__ == "__main__":
    sys.exit(main(Path(__file__).resolve().parent))
