"""Studies at scale (robots.study) and the conservative polygon (stance3d.conservative_polygon).

The study specs here are tiny (a few dozen cases in chunks of a few) so that the engine's
properties -- the same table whatever the backend, resumption after a kill, recorded failures,
the report -- are checked in seconds; the studies themselves live in ``papers/``.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies3d import assert_contains, stances3d, upright_stances

import stance3d as s3
from robots import study
from robots.cli import main as cli_main
from robots.study import cases as study_cases
from robots.study.cases import TIMING
from robots.study.engine import CHUNKS, chunk_path

ROOT = Path(__file__).resolve().parents[1]

SPEC = """
[study]
name = "tiny"
seed = 11
chunk_size = 4

[[stances]]
name = "random"
source = "random"
count = 9
k = [3, 5]
slope = [0, 40]
roughness = [0, 0.03]
mu = [0.2, 1.0]

[[stances]]
name = "robots"
source = "robots"
robots = ["hyq"]
count = 2
terrains = ["slope", "random"]
slope = [0, 20]
roughness = [0, 0.02]
mu = [0.5, 1.0]
posture = 0.03

[friction]
models = ["polyhedral:4", "exact:1e-3"]

[checks]
oracle_every = 3
support_directions = 4
"""


def _table(out) -> pd.DataFrame:
    return study.read(out).drop(columns=list(TIMING))


def _write_spec(tmp_path: Path, text: str = SPEC) -> Path:
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The tiny study run in this process (n_jobs=1): the table the others must reproduce."""
    tmp = tmp_path_factory.mktemp("ref")
    spec = _write_spec(tmp)
    res = study.run(spec, tmp / "out", n_jobs=1, progress=False)
    assert res.backend == "sequential" and res.computed == res.chunks == 6
    return spec, tmp / "out", _table(tmp / "out")


# ------------------------------------------------------------------------ specs


def _refused(tmp_path, capsys, base: str, edit: tuple[str, str], key: str) -> None:
    """The edited spec is refused in one line naming ``key``, from Python and (exit 2) from the
    command line."""
    text = base.replace(*edit)
    assert text != base
    with pytest.raises(study.SpecError) as err:
        study.loads(text)
    assert key in str(err.value) and "\n" not in str(err.value)
    spec = _write_spec(tmp_path, text)
    assert cli_main(["study", "run", str(spec), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and lines[0].startswith("stancelab: error:")


@pytest.mark.parametrize("edit, key", [
    (('robots = ["hyq"]', 'robots = ["hyq", "robonaut"]'), "stances[1].robots"),
    (("slope = [0, 40]", "slope = [40, 0]"), "stances[0].slope"),
    (("mu = [0.2, 1.0]", "mu = [-0.2, 1.0]"), "stances[0].mu"),
    (("count = 9\n", ""), "stances[0].count"),
    (('models = ["polyhedral:4", "exact:1e-3"]', 'models = ["polyhedral:two"]'), "friction.models[0]"),
    (("chunk_size = 4", "chunk_size = 4\ncolour = 3"), "study.colour"),
    (("[checks]", "[disturbance]\nbox = 1\n[checks]"), "disturbance.box"),
    (("[checks]", '[torque_limits]\nmodels = ["model", "model"]\n[checks]'), "torque_limits.models"),
    (("[checks]", '[checks]\nconservative = ["polyhedral:5"]'), "checks.conservative[0]"),
])
def test_bad_spec_names_the_key(tmp_path, capsys, edit, key):
    _refused(tmp_path, capsys, SPEC, edit, key)


def test_spec_cases_are_numbered_sample_major():
    spec = study.loads(SPEC)
    assert spec.cases == (9 + 2) * 2 and spec.chunks == 6
    assert spec.locate(0) == (0, 0, 0, -1, -1) and spec.locate(1) == (0, 0, 1, -1, -1)
    assert spec.locate(18) == (1, 0, 0, -1, -1)
    # no disturbance or limits: the hash of the spec as it was before they existed
    assert not {"disturbances", "limits", "com_height"} & set(spec.to_dict())
    assert study.loads(SPEC + "\n# a comment\n").hash == spec.hash
    assert spec.conservative == ("polyhedral:4:inscribed", "exact:0.001")
    some = study.loads(SPEC.replace("[checks]", '[checks]\nconservative = ["exact:1e-3"]'))
    assert some.conservative == ("exact:0.001",) and some.hash != spec.hash


# ------------------------------------------------------------------------ the engine


def test_backends_give_identical_tables(reference, tmp_path):
    spec, _, ref = reference
    assert len(ref) == 22 and ref.case.tolist() == list(range(22))
    assert (ref.error == "").all(), ref.error[ref.error != ""].tolist()
    res = study.run(spec, tmp_path / "loky", n_jobs=2, progress=False)
    assert res.backend == "loky" and res.computed == 6
    pd.testing.assert_frame_equal(_table(tmp_path / "loky"), ref)
    from distributed import Client

    # worker threads in this process (processes=True costs two more interpreter start-ups, ~20 s
    # on a loaded 2-core machine; papers/*/README.md record the studies run on worker processes)
    with study.local_cluster(n_workers=2, processes=False) as cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        assert cluster.scheduler_address.startswith("inproc://")  # no network socket at all
        res = study.run(spec, tmp_path / "dask", scheduler=client, progress=False)
    assert res.backend == "dask" and res.computed == 6
    pd.testing.assert_frame_equal(_table(tmp_path / "dask"), ref)


def test_killed_run_resumes_to_the_same_table(reference, tmp_path):
    spec, _, ref = reference
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    proc = subprocess.Popen([sys.executable, "-m", "robots.cli", "study", "run", str(spec), "--out", str(out),
                             "--n-jobs", "1"], env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not chunk_path(out, 1).exists():
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    done = sorted((out / CHUNKS).glob("chunk-*.parquet"))
    assert 2 <= len(done) < 6, "the kill must land part-way"
    res = study.run(spec, out, n_jobs=1, progress=False)
    assert res.skipped == len(done) and res.computed == 6 - len(done)
    table = _table(out)
    assert not table.case.duplicated().any() and table.case.tolist() == list(range(22))
    pd.testing.assert_frame_equal(table, ref)
    assert not list((out / CHUNKS).glob(".*.tmp"))


def test_interrupt_keeps_finished_chunks(reference, tmp_path):
    spec, _, ref = reference
    seen = []

    def ctrl_c(c, table):
        seen.append(c)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        study.run(spec, tmp_path / "out", n_jobs=1, progress=False, on_chunk=ctrl_c)
    assert len(list((tmp_path / "out" / CHUNKS).glob("chunk-*.parquet"))) == 2
    with pytest.raises(study.SpecError, match="2 of 6 chunks"):
        study.read(tmp_path / "out")
    res = study.run(spec, tmp_path / "out", n_jobs=1, progress=False)
    assert (res.skipped, res.computed) == (2, 4)
    pd.testing.assert_frame_equal(_table(tmp_path / "out"), ref)


def test_other_spec_in_the_same_folder_is_refused(reference, tmp_path):
    _, out, _ = reference
    other = _write_spec(tmp_path, SPEC.replace("seed = 11", "seed = 12"))
    with pytest.raises(study.SpecError, match="another study"):
        study.run(other, out, n_jobs=1, progress=False)


def test_a_raising_case_is_recorded(reference, tmp_path, monkeypatch):
    spec, _, ref = reference
    real = study_cases.draw

    def flaky(spec_, group, sample):
        if (group, sample) == (0, 2):
            raise ValueError("a broken sample\nsecond line")
        return real(spec_, group, sample)

    monkeypatch.setattr(study_cases, "draw", flaky)
    res = study.run(spec, tmp_path / "out", n_jobs=1, progress=False)
    assert res.computed == 6
    table = _table(tmp_path / "out")
    bad = table["sample"].eq(2) & table["group"].eq("random")
    assert bad.sum() == 2  # both friction models of that sample
    assert (table.error[bad] == "ValueError: a broken sample").all()
    assert (table.status[bad] == "error").all() and table.region_area[bad].isna().all()
    pd.testing.assert_frame_equal(table[~bad], ref[~bad])


def test_report_figures_and_summary_match_the_data(reference):
    _, out, _ = reference
    rep = study.report(out)
    names = {p.name for p in rep.figures}
    assert names == {"area_ratios.png", "margins.png", "unsafe_rates.png", "friction_errors.png"}
    for p in rep.figures:
        assert p.is_file() and p.stat().st_size > 10_000
    df = pd.read_parquet(out / CHUNKS)
    assert len(df) == 22
    s = rep.summary.set_index(["group", "friction"])
    for (g, f), d in df.groupby(["group", "friction"]):
        row = s.loc[(g, f)]
        assert row.cases == len(d) and row.errors == 0
        inside = d[d.in_sp]
        assert row.com_in_sp == len(inside)
        if len(inside):
            assert row.unsafe_rate == pytest.approx(inside.unsafe.mean())
        assert row.sp_unsafe_fraction_mean == pytest.approx(d.sp_unsafe_fraction.mean(), nan_ok=True)
        assert row.cons_violations == (d.cons_violation > 1e-9).sum() == 0
        assert row.cons_oracle_failures == 0 and row.cons_oracle_points == d.cons_oracle_points.sum()
    assert s.cons_oracle_points.sum() > 0, "the oracle must have checked some vertices"
    fe = rep.friction
    assert fe is not None and fe.friction.tolist() == ["polyhedral:4:inscribed"]
    assert (out / "report" / "summary.csv").is_file() and "unsafe_rate" in rep.text


def test_report_cli_prints_summary(reference, capsys):
    _, out, _ = reference
    assert cli_main(["study", "report", str(out), "--no-figures"]) == 0
    text = capsys.readouterr().out
    assert "polyhedral:4:inscribed" in text and "exact:0.001" in text


# ------------------------------------------------------------------------ disturbances and limits

VARIANTS = """
[study]
name = "tiny_variants"
seed = 5
chunk_size = 4

[[stances]]
name = "random"
source = "random"
count = 3
k = [3, 5]
slope = [0, 25]
mu = [0.5, 1.0]

[[stances]]
name = "robots"
source = "robots"
robots = ["hyq"]
count = 1
terrains = ["slope"]
slope = [0, 10]
mu = [0.7, 0.9]

[friction]
models = ["polyhedral:4"]

[checks]
conservative = false

[disturbance]
com_height = 0.4
models = [{kind = "box", name = "push", p = 0.05, q = [[-0.01, 0.01], [-0.01, 0.01], [0, 0]]},
          {kind = "limbs", name = "swing", limb = ["arm_left", "lf"], qdd = 2.0}]

[torque_limits]
models = ["normal:0.5", "scale:0.5"]
"""


@pytest.mark.parametrize("edit, key", [
    (("com_height = 0.4", "com_height = 0.4\nspeed = 1"), "disturbance.speed"),
    (('{kind = "box"', '{kind = "cube"'), "disturbance.models[0].kind"),
    (("p = 0.05", "p = [0.05]"), "disturbance.models[0].p"),
    (("[0, 0]]}", "[1, 0]]}"), "disturbance.models[0].q[2]"),
    (('name = "swing"', 'name = "push"'), "disturbance.models"),
    (("qdd = 2.0", "qdd = -2.0"), "disturbance.models[1].qdd"),
    (("com_height = 0.4", "com_height = [0.1, 0.4]"), "disturbance.com_height"),
    (('"normal:0.5", "scale:0.5"', '"normal:0.5", "scale:-1"'), "torque_limits.models[1]"),
    (('"normal:0.5", "scale:0.5"', '"normal:0.5", "newton"'), "torque_limits.models[1]"),
    (('robots = ["hyq"]\ncount = 1', 'robots = ["hyq"]\ncount = 0'), "stances[1].count"),
])
def test_bad_variant_spec_names_the_key(tmp_path, capsys, edit, key):
    _refused(tmp_path, capsys, VARIANTS, edit, key)


def test_robot_only_models_need_a_robot_group():
    cut = VARIANTS.index("[[stances]]\nname = \"robots\"")
    random_only = VARIANTS[:cut] + VARIANTS[VARIANTS.index("[friction]"):]
    with pytest.raises(study.SpecError, match=r"disturbance.models\[1\]: 'swing' applies to catalog robots"):
        study.loads(random_only)
    limbs = ',\n          {kind = "limbs", name = "swing", limb = ["arm_left", "lf"], qdd = 2.0}'
    no_limbs = random_only.replace(limbs, "")
    with pytest.raises(study.SpecError, match=r"torque_limits.models\[1\]: 'scale:0.5'"):
        study.loads(no_limbs)
    spec = study.loads(no_limbs.replace(', "scale:0.5"', ""))
    assert spec.variants(0) == ((-1, -1), (0, -1), (-1, 0))


def test_variant_cases_are_numbered_sample_major():
    spec = study.loads(VARIANTS)
    # random: gravity, push, normal; robots: gravity, push, swing, normal, scale
    assert spec.variants(0) == ((-1, -1), (0, -1), (-1, 0))
    assert spec.variants(1) == ((-1, -1), (0, -1), (1, -1), (-1, 0), (-1, 1))
    assert spec.cases == 3 * 3 + 5 and spec.chunks == 4
    assert [spec.locate(i) for i in (0, 1, 2, 3, 9, 13)] == [
        (0, 0, 0, -1, -1), (0, 0, 0, 0, -1), (0, 0, 0, -1, 0), (0, 1, 0, -1, -1), (1, 0, 0, -1, -1),
        (1, 0, 0, -1, 1)]
    assert {"disturbances", "limits"} <= set(spec.to_dict())


@pytest.fixture(scope="module")
def variants(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("variants")
    spec = _write_spec(tmp, VARIANTS)
    res = study.run(spec, tmp / "out", n_jobs=1, progress=False)
    assert res.computed == 4
    return study.load(spec), tmp / "out", study.read(tmp / "out")


def test_variant_rows_against_the_direct_oracle(variants):
    spec, _, df = variants
    assert (df.error == "").all(), df.error[df.error != ""].tolist()
    assert (df.notes == "").all(), df.notes[df.notes != ""].tolist()
    assert df.disturbance.tolist()[:3] == ["", "push", ""]
    assert df.torque_limits.tolist()[:3] == ["", "", "normal:0.5"]
    gravity = df[(df.disturbance == "") & (df.torque_limits == "")].set_index(["group", "sample"])
    base = ["status", "region_area", "margin", "in_region", "sp_area", "com_x", "com_y", "com_z"]
    for _, row in df.iterrows():  # a variant row carries its sample's gravity-only columns
        assert row[base].tolist() == gravity.loc[(row.group, row["sample"]), base].tolist()
    robust = df[df.disturbance != ""]
    assert len(robust) == 3 + 2 and (robust.robust_status != "").all()
    checked = 0
    for _, row in robust.iterrows():
        g, sample = spec.groups.index(next(x for x in spec.groups if x.name == row.group)), row["sample"]
        drawn = study_cases.draw(spec, g, sample)
        dist = next(d for d in spec.disturbances if d.label == row.disturbance)
        W, stance = study_cases.disturbance_set(dist, drawn)
        assert row.robust_contacts == len(stance) == (3 if dist.kind == "limbs" else len(drawn.stance))
        # the robust verdict against one LP per vertex wrench at the 3D CoM
        held = all(s3.is_feasible(stance, drawn.com, wrench=w, edges=4) for w in W.wrenches())
        if abs(row.robust_margin) > 1e-7:
            assert (row.robust_in == 1) == held
            checked += 1
        # ... against the disturbance scale (an LP over the set's vertices, another algorithm)
        if abs(row.disturbance_scale - 1) > 1e-7 and row.robust_status != "empty":
            assert (row.robust_in == 1) == (row.disturbance_scale > 1)
        # the set holds gravity itself: its slice at the CoM lies in the gravity region
        assert row.robust_area <= row.region_area * (1 + 1e-9) + 1e-12
        assert row.force_margin >= 0
        if dist.kind == "box":  # on the sample's own stance: a positive margin is the CoM held
            assert (row.force_margin > 0) == (row.in_region == 1)
    assert checked >= 3, "the oracle must have decided some rows"
    lim = df[df.torque_limits != ""]
    assert len(lim) == 3 + 2 and (lim.limited_status != "").all()
    for _, row in lim.iterrows():
        assert 0 <= row.limited_kept <= 1 + 1e-9 and row.limited_area <= row.region_area * (1 + 1e-9)
        if row.limited_in == 1:  # limits only remove CoM positions
            assert row.in_region == 1 and row.limited_margin <= row.margin + 1e-9
        names = set(row.binding_joints)
        if row.torque_limits.startswith("normal"):
            assert names <= {"friction"} | {f"contact {i} normal force" for i in range(row.k)}
        else:
            assert names and all(n == "friction" or n[:3] in ("lf_", "lh_", "rf_", "rh_") for n in names)
        assert row.binding in names or (row.binding == "" and not names)
    assert df[df.disturbance == ""].robust_volume.isna().all()
    assert df[df.torque_limits == ""].limited_area.isna().all()


def test_variant_rows_do_not_depend_on_chunking(variants, tmp_path):
    _, _, df = variants
    spec = study.loads(VARIANTS.replace("chunk_size = 4", "chunk_size = 5"))
    again = study.run(spec, tmp_path / "out", n_jobs=1, progress=False)
    assert again.computed == 3
    pd.testing.assert_frame_equal(_table(tmp_path / "out"), df.drop(columns=list(TIMING)))


def test_a_failing_optional_value_is_a_note(monkeypatch):
    spec = study.loads(VARIANTS)

    def broken(*args, **kwargs):
        raise s3.SolverError("cdd gave up\nsecond line")

    monkeypatch.setattr(s3, "force_margin", broken)
    row = study_cases.run_case(spec, 1)  # the push row of sample 0
    assert row["error"] == "" and row["notes"] == "force_margin: SolverError: cdd gave up"
    assert math.isnan(row["force_margin"])
    assert row["robust_status"] != "" and math.isfinite(row["robust_volume"])


def test_variant_report_matches_the_data(variants):
    _, out, df = variants
    rep = study.report(out)
    assert {"robust.png", "area_ratios.png"} <= {p.name for p in rep.figures}
    assert (rep.summary.cases.sum() == 3 + 1)  # the gravity-only rows alone
    rob = pd.read_csv(out / "report" / "robust.csv").set_index(["group", "disturbance"])
    for (g, d), part in df[df.disturbance != ""].groupby(["group", "disturbance"]):
        row = rob.loc[(g, d)]
        assert row.cases == len(part) and row.com_held == pytest.approx((part.robust_in == 1).mean())
        assert row.scale_below_1 == pytest.approx((part.disturbance_scale < 1).mean())
    lim = pd.read_csv(out / "report" / "limited.csv").set_index(["group", "torque_limits"])
    for (g, t), part in df[df.torque_limits != ""].groupby(["group", "torque_limits"]):
        assert lim.loc[(g, t)].cases == len(part)
        median = np.quantile(part.limited_kept, 0.5, method="lower")
        assert lim.loc[(g, t)].kept_median == pytest.approx(median)


def test_chunks_written_before_the_variant_columns_still_read(reference, tmp_path):
    import shutil

    import pyarrow.parquet as pq

    _, out, ref = reference
    old = tmp_path / "old"
    shutil.copytree(out, old)
    new_columns = ["disturbance", "torque_limits", "com_z", "robust_volume", "binding_joints", "notes",
                   "seconds_robust", "limited_in"]
    for f in (old / CHUNKS).glob("chunk-*.parquet"):
        pq.write_table(pq.read_table(f).drop_columns(new_columns), f)
    table = study.read(old)
    pd.testing.assert_frame_equal(table.drop(columns=[*TIMING, "com_z"]), ref.drop(columns=["com_z"]))
    assert table.com_z.isna().all() and (table.notes == "").all()


# ------------------------------------------------------------------------ the conservative polygon


def _points(poly):
    return poly.vertices if len(poly.vertices) else poly.anchors


@settings(max_examples=25, deadline=None, derandomize=True)
@given(stance=stances3d(min_k=1, max_k=6), model=st.sampled_from([(4, "inscribed"), (8, "circumscribed")]),
       pairs=st.sampled_from(["hull", "all"]))
def test_conservative_polygon_is_inside_the_polyhedral_region(stance, model, pairs):
    edges, cone = model
    C = s3.conservative_polygon(stance, friction="polyhedral", edges=edges, cone=cone, pairs=pairs)
    R = s3.cross_section(stance, edges=edges, cone=cone)
    assert_contains(R, C, "conservative in polyhedral")
    if not C.is_empty:
        pts = _points(C)
        pts = pts[np.abs(pts).max(axis=1) < 1e3]
        assert np.all(s3.is_feasible(stance, pts, edges=edges, cone=cone))  # the LP oracle


@settings(max_examples=12, deadline=None, derandomize=True)
@given(stance=stances3d(min_k=2, max_k=5, tilt_max=50.0))
def test_conservative_polygon_is_inside_the_exact_region(stance):
    C = s3.conservative_polygon(stance)
    E = s3.cross_section(stance, friction="exact", tol=1e-7)
    # outer contains the exact section, which must contain C (to the solver's certified bound)
    assert_contains(E.outer, C, "conservative in exact outer")
    if not C.is_empty and C.is_bounded:
        assert np.all(s3.is_feasible_exact(stance, _points(C)))  # the SOCP oracle, on the boundary


@settings(max_examples=15, deadline=None, derandomize=True)
@given(stance=upright_stances(min_k=1, max_k=6))
def test_conservative_polygon_contains_the_support_polygon_when_every_cone_holds_alone(stance):
    # upright_stances: every cone (exact too) contains the vertical, so the support polygon is
    # safe and the rule keeps at least all of it
    assert np.all(stance.normals[:, 2] * np.sqrt(1 + stance.mu ** 2) >= 1.0)
    C = s3.conservative_polygon(stance)
    assert_contains(C, s3.support_polygon(stance), "support polygon in conservative")
    A = s3.conservative_polygon(stance, pairs="all")
    assert_contains(A, C, "all pairs contain hull pairs")


def test_conservative_polygon_holds_where_no_contact_holds_alone():
    # a trough: four feet on two 50-degree walls, mu 0.6 (friction angle 31 deg) -- no foot can
    # carry the weight alone, and the support polygon rule has nothing to say about that; the
    # planar pairs across the trough still hold the body
    t = math.radians(50.0)
    pos = [(-0.3, -0.2, 0.0), (-0.3, 0.2, 0.0), (0.3, -0.2, 0.0), (0.3, 0.2, 0.0)]
    nor = [(math.sin(t), 0, math.cos(t)), (math.sin(t), 0, math.cos(t)), (-math.sin(t), 0, math.cos(t)),
           (-math.sin(t), 0, math.cos(t))]
    stance = s3.Stance.from_arrays(pos, nor, [0.6] * 4)
    C = s3.conservative_polygon(stance)
    E = s3.cross_section(stance, friction="exact", tol=1e-8)
    assert C.area > 0.5 * E.inner.area > 0
    assert_contains(E.outer, C)


def test_conservative_polygon_bad_input():
    stance = s3.Stance.from_arrays([(0, 0, 0), (1, 0, 0)], [(0, 0, 1)] * 2, [0.5, 0.5])
    with pytest.raises(s3.StanceError, match="pairs"):
        s3.conservative_polygon(stance, pairs="some")
    with pytest.raises(s3.StanceError, match="edges and cone"):
        s3.conservative_polygon(stance, edges=8)
    with pytest.raises(s3.StanceError, match="friction"):
        s3.conservative_polygon(stance, friction="quadratic")


def test_conservative_polygon_is_the_region_on_a_plane_within_friction():
    # coplanar feet on a 20-degree slope, mu 0.6: the net force crosses the plane inside the
    # feet's hull, so the region is the support polygon, and so is the conservative polygon
    rng = np.random.default_rng(1)
    xy = rng.uniform(-0.4, 0.4, (5, 2))
    down = math.tan(math.radians(20.0)) * np.array([math.cos(1.0), math.sin(1.0)])
    n = np.array([-down[0], -down[1], 1.0]) / math.hypot(1.0, *down)
    stance = s3.Stance.from_arrays(np.column_stack([xy, xy @ down]), np.tile(n, (5, 1)), [0.6] * 5)
    H = s3.support_polygon(stance)
    for C, R in ((s3.conservative_polygon(stance, friction="polyhedral", edges=16),
                  s3.cross_section(stance, edges=16)),
                 (s3.conservative_polygon(stance), s3.support_polygon(stance))):
        assert C.hausdorff(H) <= 1e-12 and R.hausdorff(H) <= 1e-12
