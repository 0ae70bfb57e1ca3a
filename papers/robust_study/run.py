"""Run this folder's study spec (see ``papers/_study.py`` and this folder's README).

    python papers/robust_study/run.py                 # a 1/50 slice, under a minute
    nice -n 10 python papers/robust_study/run.py --full --dask 3  # all, then 1/3 on Dask
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _study import main

if __name__ == "__main__":
    sys.exit(main(Path(__file__).resolve().parent))
