"""Per-robot tables of the robust study (run after ``run.py --full``; reads ``data/``, writes
``results/robots_robust.md`` and ``results/robots_limited.md``).

    python papers/robust_study/tables.py [--data DIR]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from robots import study


def _quantile(x, q: float) -> float:
    x = np.asarray(x, dtype=float)
    x = x[~np.isnan(x)]
    return float(np.quantile(x, q, method="lower")) if len(x) else float("nan")  # inf-safe


def _markdown(table: pd.DataFrame) -> str:
    def cell(v):
        return ("" if np.isnan(v) else f"{v:.4g}") if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(map(str, table.columns)) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in r) + " |" for r in table.itertuples(index=False)]
    return "\n".join(lines)


def robust_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per (robot, disturbance): rows, the CoM held under the whole set, the disturbance scale's
    median and share below 1, the median highest robust CoM above the CoM, notes."""
    rows = []
    ok = df[(df.error == "") & (df.robot != "") & (df.disturbance != "")]
    for (robot, dist), d in ok.groupby(["robot", "disturbance"], sort=True):
        s = d.disturbance_scale[d.scale_status != ""]
        rows.append({"robot": robot, "disturbance": dist, "rows": len(d),
                     "com_held": float((d.robust_in == 1).mean()),
                     "scale_median": _quantile(s, 0.5), "scale_below_1": float((s < 1).mean()),
                     "headroom_median_m": _quantile(d.robust_max_height - d.com_z, 0.5),
                     "force_margin_median": _quantile(d.force_margin, 0.5),
                     "notes": int((d.notes != "").sum())})
    return pd.DataFrame(rows)


def limited_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per (robot, limit model): rows, median area kept, empty regions, balanced CoMs lost, the
    most common binding joint nearest the CoM (friction aside) and how often friction binds."""
    rows = []
    ok = df[(df.error == "") & (df.robot != "") & (df.torque_limits != "")]
    for (robot, lim), d in ok.groupby(["robot", "torque_limits"], sort=True):
        held = d[d.in_region == 1]
        other = d.binding[(d.binding != "") & (d.binding != "friction")]
        rows.append({"robot": robot, "limits": lim, "rows": len(d),
                     "kept_median": _quantile(d.limited_kept, 0.5),
                     "kept_min": float(np.nanmin(d.limited_kept)) if d.limited_kept.notna().any() else np.nan,
                     "empty": int((d.limited_status == "empty").sum()),
                     "com_lost": float((held.limited_in == -1).mean()) if len(held) else np.nan,
                     "binding_friction": float((d.binding == "friction").mean()),
                     "binding_top": str(other.mode().iloc[0]) if len(other) else ""})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    here = Path(__file__).resolve().parent
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=here / "data")
    args = ap.parse_args(argv)
    df = study.read(args.data)
    out = here / "results"
    out.mkdir(exist_ok=True)
    for name, table in (("robots_robust", robust_table(df)), ("robots_limited", limited_table(df))):
        (out / f"{name}.md").write_text(_markdown(table) + "\n")
        print(_markdown(table), "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
