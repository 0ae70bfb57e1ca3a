"""The standard summary and figures of a finished study (``stancelab study report DIR``).

The summary has one row per (group, friction model): cases, errors, region status counts, the
support polygon's unsafe rate (CoM inside it yet not balanced, among the CoMs inside it), its
over-cautious rate (balanced CoM outside it, among the balanced ones), the mean and median
fraction of its area that is unsafe and how often more than :data:`ANY_UNSAFE` of it is, the
balanced area outside it (per unit of its area, bounded regions: how often it exceeds
:data:`ANY_UNSAFE` and its mean),
the conservative polygon's violations and the area it
keeps, and the mean case time. Figures (matplotlib, PNG):

* ``area_ratios.png``: distributions of region area / support polygon area, and of the
  conservative polygon's area / region area;
* ``margins.png``: distributions of the CoM's margin in the region, the support polygon and the
  conservative polygon;
* ``unsafe_rates.png``: the support polygon's unsafe rate and unsafe area fraction against
  slope, roughness and mu;
* ``friction_errors.png`` (studies with an exact model and polyhedral ones on the same samples):
  polyhedral area and margin errors against the exact model by number of edges;
* ``robust.png`` (studies with disturbances or force limits): the disturbance scale and force
  margin at the CoM per disturbance model, and the fraction of the region the limits keep per
  limit model.

The tables and figures above use the gravity-only rows (``disturbance == torque_limits == ""``);
studies with disturbances add ``robust.csv`` (one row per group, friction and disturbance model:
robust region status counts, the CoM held under the whole set, median robust volume and slice
area, the disturbance scale's quantiles and how often it is below 1, the force margin, notes)
and studies with force limits ``limited.csv`` (per group, friction and limit model: the area
kept, how often the limits move the CoM out, the binding limit nearest the CoM and how often
each kind binds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .engine import read

REPORT = "report"
# a support polygon counts as unsafe somewhere when more than this fraction of its area is
# outside the region: above the exact inner polygon's certified band (tol times the perimeter,
# ~1e-5 of the area at tol = 1e-6 m for feet 0.1 m apart) and far below any real failure
ANY_UNSAFE = 1e-3
# a polyhedral model changes a region's area when it differs from the exact one by more than
# this fraction: ten times the exact reference's own band at tol = 1e-6 m
AFFECTED = 1e-4


@dataclass(frozen=True)
class StudyReport:
    """``summary`` a pandas DataFrame, ``friction`` the friction-error table (or ``None``),
    ``text`` both as plain text, ``figures`` the PNG paths written."""

    summary: object
    friction: object
    text: str
    figures: tuple[Path, ...] = field(default_factory=tuple)


def gravity_rows(df):
    """The gravity-only rows (no disturbance, no force limits): the rows every study has."""
    if "disturbance" not in df:
        return df
    return df[(df.disturbance == "") & (df.torque_limits == "")]


def summary(df):
    """One row per (group, friction): see the module docstring."""
    import pandas as pd

    df = gravity_rows(df)
    rows = []
    for (group, friction), d in df.groupby(["group", "friction"], sort=False):
        ok = d[d.error == ""]
        in_sp = ok[ok.in_sp]
        held = ok[ok.in_region == 1]
        cons = ok[ok.cons_status != ""]
        bounded = ok[np.isfinite(ok.region_area) & (ok.sp_area > 0)]
        beyond = (bounded.region_area - bounded.sp_in_region) / bounded.sp_area
        rows.append({
            "group": group, "friction": friction, "cases": len(d), "errors": int((d.error != "").sum()),
            "empty": int((ok.status == "empty").sum()), "unbounded": int((ok.status == "unbounded").sum()),
            "com_in_sp": len(in_sp),
            "unsafe_rate": float(in_sp.unsafe.mean()) if len(in_sp) else math.nan,
            "overcautious_rate": float(held.overcautious.mean()) if len(held) else math.nan,
            "sp_unsafe_fraction_mean": float(ok.sp_unsafe_fraction.mean()),
            "sp_unsafe_fraction_median": float(ok.sp_unsafe_fraction.median()),
            "sp_any_unsafe": float((ok.sp_unsafe_fraction > ANY_UNSAFE).mean()) if len(ok) else math.nan,
            # balanced area the rule forbids, per unit support-polygon area (bounded regions)
            "beyond_sp_any": float((beyond > ANY_UNSAFE).mean()) if len(beyond) else math.nan,
            "beyond_sp_mean": float(beyond.mean()) if len(beyond) else math.nan,
            "cons_violations": int((cons.cons_violation > 1e-9).sum()),
            "cons_violation_max": float(cons.cons_violation.max()) if len(cons) else math.nan,
            "cons_oracle_points": int(cons.cons_oracle_points.sum()),
            "cons_oracle_failures": int(cons.cons_oracle_failures.sum()),
            "cons_kept_mean": float(cons.cons_kept.mean()),
            "cons_kept_median": float(cons.cons_kept.median()),
            "cons_empty": int((cons.cons_status == "empty").sum()),
            "ms_per_case": 1e3 * float(d.seconds.mean()),
        })
    return pd.DataFrame(rows)


def robot_summary(df):
    """One row per (robot, friction) of the cases drawn from catalog robots (``None`` without
    any): cases, the unsafe rate, how often and how much of the support polygon is unsafe, and
    the area the conservative polygon keeps."""
    import pandas as pd

    df = gravity_rows(df)
    ok = df[(df.error == "") & (df.robot != "")]
    if ok.empty:
        return None
    rows = []
    for (robot, friction), d in ok.groupby(["robot", "friction"], sort=True):
        inside = d[d.in_sp]
        rows.append({"robot": robot, "friction": friction, "cases": len(d),
                     "empty": int((d.status == "empty").sum()),
                     "unsafe_rate": float(inside.unsafe.mean()) if len(inside) else math.nan,
                     "sp_any_unsafe": float((d.sp_unsafe_fraction > ANY_UNSAFE).mean()),
                     "sp_unsafe_fraction_mean": float(d.sp_unsafe_fraction.mean()),
                     "cons_kept_mean": float(d.cons_kept.mean()),
                     "cons_violations": int((d.cons_violation > 1e-9).sum())})
    return pd.DataFrame(rows)


def friction_errors(df):
    """Polyhedral models against the exact one on the same samples (``None`` without both):
    per model, the fraction of samples whose area it changes (by more than :data:`AFFECTED`), the
    area error ``area / exact_area - 1`` (median, 90th percentile of its size, range
    over exact regions that are bounded polygons; ``exact_area`` the mean of the certified inner and
    outer areas), the CoM margin error ``margin - exact_margin``
    (m; median, 90th percentile and largest size) and, with support columns, the
    support-function error ``max_d |h - h_exact|`` (median and largest)
    (a lower bound on the Hausdorff distance)."""
    import pandas as pd

    df = gravity_rows(df)
    ok = df[df.error == ""]
    exact = ok[ok.friction.str.startswith("exact")]
    poly = ok[ok.friction.str.startswith("polyhedral")]
    if exact.empty or poly.empty:
        return None
    ref = exact.set_index(["group", "sample"]).copy()
    # the exact area lies between the certified inner and outer areas: their mean is within half
    # their gap (~tol times the perimeter) of it
    ref["region_area"] = 0.5 * (ref.region_area + ref.region_area_outer)
    keep = ref[(ref.status == "polygon") & (ref.region_area > 0)]  # bounded, with interior
    rows = []
    for friction, d in poly.groupby("friction", sort=False):
        j = d.merge(keep[["region_area", "margin", "support"]].reset_index(), on=["group", "sample"],
                    suffixes=("", "_exact"), how="inner")
        j = j[np.isfinite(j.region_area)]
        rel = j.region_area / j.region_area_exact - 1.0
        dm = j.margin - j.margin_exact
        dm = dm[np.isfinite(dm)]
        row = {"friction": friction, "edges": int(friction.split(":")[1]), "cone": friction.split(":")[2],
               "samples": len(j), "area_affected": float((rel.abs() > AFFECTED).mean()),
               "area_error_median": float(rel.median()),
               "area_error_p90_abs": float(rel.abs().quantile(0.9)), "area_error_min": float(rel.min()),
               "area_error_max": float(rel.max()), "margin_error_median": float(dm.median()),
               "margin_error_p90_abs": float(dm.abs().quantile(0.9)) if len(dm) else math.nan,
               "margin_error_max_abs": float(dm.abs().max()) if len(dm) else math.nan}
        pairs = zip(j.support, j.support_exact, strict=True)
        sup = [np.max(np.abs(np.asarray(a) - np.asarray(b))) for a, b in pairs if len(a) and len(b)]
        sup = [s for s in sup if np.isfinite(s)]
        row["support_error_median"] = float(np.median(sup)) if sup else math.nan
        row["support_error_max"] = float(np.max(sup)) if sup else math.nan
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["cone", "edges"]).reset_index(drop=True)


def _hist(ax, values, label, bins):
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v >= bins[0]) & (v <= bins[-1])]
    if len(v):
        ax.hist(v, bins=bins, histtype="step", density=True, label=f"{label} (n={len(v)})")


def figures(df, folder: Path) -> list[Path]:
    """Write the standard figures into ``folder``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    full = df
    df = gravity_rows(df)
    ok = df[df.error == ""]
    keys = list(ok.groupby(["group", "friction"], sort=False).groups)
    paths = []

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for g, f in keys:
        d = ok[(ok.group == g) & (ok.friction == f)]
        ratio = d.region_area / d.sp_area.where(d.sp_area > 0)
        _hist(axes[0], np.clip(ratio, 0, 3), f"{g}, {f}", np.linspace(0, 3, 61))
        # clipped at 1: an exact region's area is its certified inner polygon's, slightly smaller
        _hist(axes[1], np.clip(d.cons_kept, 0, 1), f"{g}, {f}", np.linspace(0, 1, 51))
    axes[0].set(xlabel="region area / support polygon area (clipped at 3)", ylabel="density",
                title="Equilibrium region against the support polygon")
    axes[1].set(xlabel="conservative polygon area / region area", title="Area the conservative polygon keeps")
    for ax in axes:
        if ax.get_legend_handles_labels()[0]:  # a study without conservative polygons leaves one empty
            ax.legend(fontsize=7)
    paths.append(_save(fig, folder / "area_ratios.png"))

    fig, axes = plt.subplots(1, 3, figsize=(15, 4), sharey=True)
    bins = np.linspace(-0.3, 0.3, 61)
    for g, f in keys:
        d = ok[(ok.group == g) & (ok.friction == f)]
        for ax, col in zip(axes, ("margin", "margin_sp", "margin_cons"), strict=True):
            _hist(ax, np.clip(d[col], -0.3, 0.3), f"{g}, {f}", bins)
    for ax, what in zip(axes, ("the region (certified lower bound)", "the support polygon",
                               "the conservative polygon"), strict=True):
        ax.set(xlabel="CoM margin (m, clipped at ±0.3)", title=f"Margin in {what}")
        ax.axvline(0, color="k", lw=0.5)
    axes[0].set_ylabel("density")
    axes[0].legend(fontsize=7)
    paths.append(_save(fig, folder / "margins.png"))

    fig, axes = plt.subplots(2, 3, figsize=(15, 8))
    bins = (("slope", "slope (deg)", np.linspace(0, max(1.0, float(ok.slope.max())), 9)),
            ("roughness", "roughness (m)", np.linspace(0, max(1e-3, float(ok.roughness.max())), 9)),
            ("mu", "mu", np.linspace(float(ok.mu.min()), float(ok.mu.max()) + 1e-9, 9)))
    for g, f in keys:
        d = ok[(ok.group == g) & (ok.friction == f)]
        for col, (by, label, edges) in enumerate(bins):
            mid, rate, frac = _binned(d, by, edges)
            axes[0, col].plot(mid, rate, "o-", label=f"{g}, {f}")
            axes[1, col].plot(mid, frac, "o-", label=f"{g}, {f}")
            axes[1, col].set_xlabel(label)
    axes[0, 0].set_ylabel("unsafe rate\nP(not balanced | CoM in support polygon)")
    axes[1, 0].set_ylabel("unsafe area\n(mean fraction of the support polygon)")
    for ax in axes.ravel():
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("How often the support-polygon rule is unsafe")
    paths.append(_save(fig, folder / "unsafe_rates.png"))

    fe = friction_errors(df)
    if fe is not None:
        from matplotlib.ticker import NullFormatter

        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for (cone, d), c in zip(fe.groupby("cone"), ("C0", "C1"), strict=False):
            axes[0].plot(d.edges, 100 * d.area_error_median.abs(), "o-", color=c, label=f"{cone}, median")
            axes[0].plot(d.edges, 100 * d.area_error_p90_abs, "s--", color=c, label=f"{cone}, 90th pct")
            axes[1].plot(d.edges, 1e3 * d.margin_error_median.abs(), "o-", color=c, label=f"{cone}, median")
            axes[1].plot(d.edges, 1e3 * d.margin_error_p90_abs, "s--", color=c, label=f"{cone}, 90th pct")
        for ax, what in zip(axes, ("|area error| (%)", "|CoM margin error| (mm)"), strict=True):
            ax.set(xscale="log", yscale="log", xlabel="edges N", ylabel=what)
            ax.set_xticks(sorted(fe.edges.unique()), [str(n) for n in sorted(fe.edges.unique())])
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.grid(alpha=0.3, which="both")
            ax.legend()
        fig.suptitle("Polyhedral cones against exact ones")
        paths.append(_save(fig, folder / "friction_errors.png"))
    robust_fig = _robust_figure(full, folder)
    if robust_fig is not None:
        paths.append(robust_fig)
    return paths


def _quantile(x, q: float) -> float:
    x = np.asarray(x, dtype=float)
    x = x[~np.isnan(x)]
    # an order statistic, not an interpolation: a scale may be inf (held at any size)
    return float(np.quantile(x, q, method="lower")) if len(x) else math.nan


def robust_summary(df):
    """One row per (group, friction, disturbance) of the disturbed rows (``None`` without any):
    cases, errors, rows with notes, empty robust regions, the CoM held under the whole set
    (``robust_in == 1``; undecided ones counted apart), the median robust volume (m³) and slice
    area at the CoM (m²), the median highest robust CoM (m), the disturbance scale's 10th, 50th
    and 90th percentiles and the fraction below 1 (the set as given is not held), and the median
    force margin (per unit weight)."""
    import pandas as pd

    if "disturbance" not in df:
        return None
    d0 = df[df.disturbance != ""]
    if d0.empty:
        return None
    rows = []
    for (group, friction, dist), d in d0.groupby(["group", "friction", "disturbance"], sort=False):
        ok = d[d.error == ""]
        s = ok.disturbance_scale[ok.scale_status != ""]
        rows.append({"group": group, "friction": friction, "disturbance": dist, "cases": len(d),
                     "errors": int((d.error != "").sum()), "notes": int((ok.notes != "").sum()),
                     "robust_empty": int((ok.robust_status == "empty").sum()),
                     "com_held": float((ok.robust_in == 1).mean()) if len(ok) else math.nan,
                     "com_undecided": int((ok.robust_in == 0).sum()),
                     "volume_median": _quantile(ok.robust_volume, 0.5),
                     "slice_area_median": _quantile(ok.robust_area, 0.5),
                     "max_height_median": _quantile(ok.robust_max_height, 0.5),
                     "scale_p10": _quantile(s, 0.1), "scale_median": _quantile(s, 0.5),
                     "scale_p90": _quantile(s, 0.9),
                     "scale_below_1": float((s < 1).mean()) if len(s) else math.nan,
                     "force_margin_median": _quantile(ok.force_margin, 0.5),
                     "ms_per_case": 1e3 * float(d.seconds.mean())})
    return pd.DataFrame(rows)


def limited_summary(df):
    """One row per (group, friction, limit model) of the force-limited rows (``None`` without
    any): cases, errors, empty limited regions, the median and 10th percentile of the area kept
    (``limited_kept``), how often the limits cut the region (keep less than ``1 - AFFECTED``),
    how often they move a balanced CoM out (in the region without them, out with them), the
    share of rows whose nearest binding limit is friction, and the most common binding limit
    other than friction."""
    import pandas as pd

    if "torque_limits" not in df:
        return None
    d0 = df[df.torque_limits != ""]
    if d0.empty:
        return None
    rows = []
    for (group, friction, lim), d in d0.groupby(["group", "friction", "torque_limits"], sort=False):
        ok = d[d.error == ""]
        held = ok[ok.in_region == 1]
        bound = ok.binding[ok.binding != ""]
        other = bound[bound != "friction"]
        rows.append({"group": group, "friction": friction, "torque_limits": lim, "cases": len(d),
                     "errors": int((d.error != "").sum()),
                     "limited_empty": int((ok.limited_status == "empty").sum()),
                     "kept_median": _quantile(ok.limited_kept, 0.5),
                     "kept_p10": _quantile(ok.limited_kept, 0.1),
                     "cut": float((ok.limited_kept < 1 - AFFECTED).mean()) if len(ok) else math.nan,
                     "com_lost": float((held.limited_in == -1).mean()) if len(held) else math.nan,
                     "binding_friction": float((bound == "friction").mean()) if len(bound) else math.nan,
                     "binding_top": str(other.mode().iloc[0]) if len(other) else "",
                     "ms_per_case": 1e3 * float(d.seconds.mean())})
    return pd.DataFrame(rows)


def _robust_figure(df, folder: Path):
    """``robust.png``: disturbance scale and force margin per disturbance model, area kept per
    limit model (``None`` without either)."""
    import matplotlib.pyplot as plt

    if "disturbance" not in df:
        return None
    ok = df[df.error == ""]
    dist = ok[ok.disturbance != ""]
    lim = ok[ok.torque_limits != ""]
    if dist.empty and lim.empty:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for (g, f, m), d in dist.groupby(["group", "friction", "disturbance"], sort=False):
        s = d.disturbance_scale[np.isfinite(d.disturbance_scale)]
        _hist(axes[0], np.clip(s, 0, 5), f"{g}, {f}, {m}", np.linspace(0, 5, 51))
        _hist(axes[1], np.clip(d.force_margin, 0, 1), f"{g}, {f}, {m}", np.linspace(0, 1, 51))
    axes[0].axvline(1, color="k", lw=0.5)
    axes[0].set(xlabel="disturbance scale at the CoM (clipped at 5; < 1: the set is not held)",
                ylabel="density", title="How much of the disturbance the CoM holds")
    axes[1].set(xlabel="force margin at the CoM (per unit weight, clipped at 1)",
                title="Largest extra force held under gravity")
    for (g, f, m), d in lim.groupby(["group", "friction", "torque_limits"], sort=False):
        _hist(axes[2], np.clip(d.limited_kept, 0, 1), f"{g}, {f}, {m}", np.linspace(0, 1, 51))
    axes[2].set(xlabel="region area with the limits / without", title="Area the force limits keep")
    for ax in axes:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    return _save(fig, folder / "robust.png")


def _binned(d, by: str, edges: np.ndarray):
    idx = np.clip(np.digitize(d[by], edges) - 1, 0, len(edges) - 2)
    mid, rate, frac = [], [], []
    for b in range(len(edges) - 1):
        sel = d[idx == b]
        if sel.empty:
            continue
        inside = sel[sel.in_sp]
        mid.append(0.5 * (edges[b] + edges[b + 1]))
        rate.append(float(inside.unsafe.mean()) if len(inside) else math.nan)
        frac.append(float(sel.sp_unsafe_fraction.mean()))
    return mid, rate, frac


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _text(table) -> str:
    import pandas as pd

    with pd.option_context("display.max_columns", None, "display.width", 200, "display.float_format",
                           lambda v: f"{v:.4g}"):
        return table.to_string(index=False)


def report(out: str | Path, draw: bool = True) -> StudyReport:
    """Summary (also written to ``DIR/report/summary.csv`` and ``.md``), the friction-error
    table when the study has one, and the figures in ``DIR/report/``."""
    out = Path(out)
    df = read(out)
    s = summary(df)
    fe = friction_errors(df)
    folder = out / REPORT
    folder.mkdir(parents=True, exist_ok=True)
    s.to_csv(folder / "summary.csv", index=False)
    parts = [_text(s)]
    md = [_markdown(s)]
    rs = robot_summary(df)
    for name, extra in (("friction_errors", fe), ("robots", rs), ("robust", robust_summary(df)),
                        ("limited", limited_summary(df))):
        if extra is not None:
            extra.to_csv(folder / f"{name}.csv", index=False)
            parts.append(_text(extra))
            md.append(_markdown(extra))
    (folder / "summary.md").write_text("\n\n".join(md) + "\n")
    paths = tuple(figures(df, folder)) if draw else ()
    return StudyReport(s, fe, "\n\n".join(parts), paths)


def _cell(v) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def _markdown(table) -> str:
    """A DataFrame as a Markdown table (numbers to 4 significant digits)."""
    lines = ["| " + " | ".join(map(str, table.columns)) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join(lines)


__all__ = ["StudyReport", "figures", "friction_errors", "gravity_rows", "limited_summary", "report",
           "robot_summary", "robust_summary", "summary"]
