"""The ``stancelab`` command: every catalog robot on every terrain kind, bad input ending in a
one-line error with exit status 2 instead of a traceback, outputs that are never lost or written
where not asked, unbounded regions reported as unbounded, and ``--check``."""

import json
import subprocess
import sys

import numpy as np
import pytest

import robots
from robots import NAMES, terrain
from robots.catalog import entry
from robots.cli import EXIT_BAD_INPUT, EXIT_CHECK_FAILED, EXIT_OK, main

TERRAINS = ("flat", "slope:12:40", "stairs:0.05:0.3", "trough:10", "random:3:0.01")


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("mesh") / "ramp.stl"
    terrain.slope(8.0, 90.0).mesh.export(path)
    return path


@pytest.mark.parametrize("name", NAMES)
def test_every_robot_on_every_terrain_kind(name, mesh_file, tmp_path, capsys):
    specs = (*TERRAINS, f"mesh:{mesh_file}")
    assert {terrain.parse(s).kind for s in specs} == set(terrain.KINDS)
    for spec in specs:
        out = tmp_path / spec.split(":")[0]
        pictures = [] if spec in ("flat", "trough:10") else ["--no-pictures"]  # pictures twice per robot
        assert main(["analyse", name, "--terrain", spec, "--out", str(out), *pictures]) == 0, spec
        text = capsys.readouterr().out
        assert name in text and "region (exact cones" in text
        files = sorted(p.name for p in out.iterdir())
        assert any(f.endswith(".json") for f in files)
        if not pictures:
            assert any(f.endswith("-top.png") for f in files) and any(f.endswith("-scene.glb") for f in files)
            assert all((out / f).stat().st_size > 1000 for f in files)


def test_json_output_is_the_analysis(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing may be written without --out, here or anywhere
    args = ["analyse", "go1", "--friction", "polyhedral:16", "--mu", "0.8", "--json"]
    assert main(args) == 0
    out = capsys.readouterr()
    assert list(tmp_path.iterdir()) == [] and out.err == ""
    data = json.loads(out.out)
    assert data["robot"] == "go1" and data["friction"] == "polyhedral" and data["edges"] == 16
    assert data["inside"] is True and data["status"] == "polygon"
    assert len(data["contacts"]) == 4 and all(c["mu"] == 0.8 for c in data["contacts"])
    assert data["area_ratio"] == pytest.approx(1.0, abs=1e-9)


def test_configuration_file_forms(tmp_path, capsys):
    import example_robot_data

    q = np.array(example_robot_data.load("solo12").q0, dtype=float)
    for path, write in ((tmp_path / "q.npy", lambda p: np.save(p, q)),
                        (tmp_path / "q.json", lambda p: p.write_text(json.dumps({"q": q.tolist()}))),
                        (tmp_path / "q.txt", lambda p: p.write_text(" ".join(map(repr, q.tolist()))))):
        write(path)
        assert main(["analyse", "solo12", "--q", str(path), "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["configuration"] == "given" and data["placed"] is False
        # the configuration read is the one analysed (used as given: not placed)
        np.testing.assert_allclose(data["q"], q, rtol=0, atol=1e-15)


def test_robots_lists_the_catalog(capsys):
    assert main(["robots"]) == 0
    text = capsys.readouterr().out
    for name in NAMES:
        assert name in text


@pytest.mark.parametrize("args, words", [
    (["analyse", "spot"], ["unknown robot", "spot"]),
    (["analyse", "solo12", "--terrain", "cliff:3"], ["cliff"]),
    (["analyse", "solo12", "--terrain", "slope:abc"], ["abc"]),
    (["analyse", "solo12", "--friction", "polyhedral:two"], ["polyhedral:two"]),
    (["analyse", "solo12", "--q", "/nonexistent/q.npy"], ["--q", "no such file"]),
    (["analyse", "solo12", "--mu", "-0.3"], ["mu"]),
    (["analyse", "solo12", "--mu", "lots"], ["--mu"]),
    (["nonsense"], ["nonsense", "see stancelab --help"]),
    (["analyse"], ["robot", "see stancelab analyse --help"]),
    (["analyse", "solo12", "--friction", "polyhedral", "--tol", "1e-6"], ["--tol", "exact"]),
])
def test_bad_input_one_line_error(args, words, capsys):
    try:
        code = main(args)
    except SystemExit as exc:  # argparse's own errors exit from inside parse_args
        code = exc.code
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert err.count("\n") == 1 and err.startswith("stancelab: error:")
    for w in words:
        assert w in err


@pytest.mark.parametrize("content", ["1 2 3", "[1, 2, \"x\"]", "not numbers at all"])
def test_bad_configuration_file(content, tmp_path, capsys):
    path = tmp_path / ("q.json" if content.startswith("[") else "q.txt")
    path.write_text(content)
    assert main(["analyse", "solo12", "--q", str(path), "--no-pictures"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "q" in err


def test_console_script_in_a_real_process(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "robots", "analyse", "a1", "--terrain", "slope:20",
                         "--friction", "polyhedral", "--out", str(tmp_path)], capture_output=True, text=True,
                        timeout=600)
    assert ok.returncode == 0, ok.stderr
    assert "wrote" in ok.stdout and (tmp_path / "a1-slope_20_0-mu0.6-polyhedral8-top.png").exists()
    bad = subprocess.run([sys.executable, "-m", "robots", "analyse", "a1", "--terrain", "slope:95"],
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode == EXIT_BAD_INPUT
    assert "Traceback" not in bad.stderr and bad.stderr.count("\n") == 1


def test_bare_stancelab_prints_its_usage(capsys):
    assert main([]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith("usage: stancelab") and "stancelab stancelab" not in err
    assert "analyse" in err and "exit status: 0 done; 1 --check failed" in err


def test_help_documents_the_exit_codes(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["analyse", "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "exit status: 0 done; 1 --check failed" in text and "2 bad input" in text


def _one_line_error(capsys, *words) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("stancelab: error:") and "Traceback" not in err, err
    for w in words:
        assert w in err, err
    return err


def test_distinct_runs_get_distinct_files_and_none_is_overwritten(tmp_path, capsys):
    # these two runs used to write the same hyq-random_0_0.json (with_suffix cut at the first dot)
    runs = [["--terrain", "random", "--friction", "polyhedral:8"],
            ["--terrain", "random:0:0.07", "--friction", "exact", "--no-pictures"]]
    for extra in runs:
        assert main(["analyse", "solo12", *extra, "--out", str(tmp_path)]) == EXIT_OK
    capsys.readouterr()
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["solo12-random_0_0.05-mu0.6-polyhedral8-scene.glb",
                     "solo12-random_0_0.05-mu0.6-polyhedral8-top.png",
                     "solo12-random_0_0.05-mu0.6-polyhedral8.json",
                     "solo12-random_0_0.07-mu0.6-exact.json"]
    first = json.loads((tmp_path / names[2]).read_text())
    assert first["terrain"] == "random:0:0.05" and first["edges"] == 8
    assert json.loads((tmp_path / names[3]).read_text())["friction"] == "exact"
    # a second run of the same analysis is refused, before any work, and nothing changes
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert main(["analyse", "solo12", *runs[0], "--out", str(tmp_path)]) == EXIT_BAD_INPUT
    _one_line_error(capsys, "exists", "--force")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    assert main(["analyse", "solo12", *runs[1], "--out", str(tmp_path), "--force"]) == EXIT_OK
    assert sorted(p.name for p in tmp_path.iterdir()) == names


def test_other_mu_and_configuration_files_get_their_own_names(tmp_path, capsys):
    q = tmp_path / "crouch.json"
    q.write_text(json.dumps(robots.lump("solo12").q.tolist()))
    out = tmp_path / "out"
    for extra in (["--mu", "0.6"], ["--mu", "0.45"], ["--q", str(q)]):
        assert main(["analyse", "solo12", "--no-pictures", "--out", str(out), *extra]) == EXIT_OK
    names = sorted(p.name for p in out.iterdir())
    assert names == ["solo12-flat_0-mu0.45-exact.json", "solo12-flat_0-mu0.6-exact-q_crouch.json",
                     "solo12-flat_0-mu0.6-exact.json"]
    # a placed configuration given back: the terrain label is not rounding noise (was flat:6.9e-17)
    assert json.loads((out / names[1]).read_text())["terrain"] == "flat:0"


@pytest.mark.parametrize("kind", ["file", "proc"])
def test_out_must_be_a_usable_folder_and_is_checked_first(kind, tmp_path, capsys, monkeypatch):
    def no_analysis(*args, **kw):
        raise AssertionError("the robot was loaded before --out was checked")

    monkeypatch.setattr(robots, "lump", no_analysis)
    if kind == "file":
        out = tmp_path / "afile"
        out.write_text("not a folder")
    else:
        out = "/proc/stancelab-out"
    assert main(["analyse", "solo12", "--out", str(out)]) == EXIT_BAD_INPUT
    _one_line_error(capsys, "--out", str(out))


def test_files_written_are_listed_and_json_output_stays_json(tmp_path, capsys):
    args = ["analyse", "solo12", "--friction", "polyhedral", "--json", "--out", str(tmp_path)]
    assert main(args) == EXIT_OK
    out = capsys.readouterr()
    json.loads(out.out)  # stdout is the JSON alone; the files written are said on stderr
    written = sorted(line.split(" ", 1)[1] for line in out.err.splitlines())
    assert all(line.startswith("wrote ") for line in out.err.splitlines())
    assert written == sorted(str(p) for p in tmp_path.iterdir()) and len(written) == 3
    stems = {p.name.removesuffix(".json").removesuffix("-top.png").removesuffix("-scene.glb")
             for p in tmp_path.iterdir()}
    assert stems == {"solo12-flat_0-mu0.6-polyhedral8"}  # one run, one stem


@pytest.mark.parametrize("friction", ["exact", "polyhedral"])
def test_the_whole_plane_is_reported_unbounded_not_as_its_clipping_window(friction, capsys):
    # feet on two facing 89 degree walls: every CoM position balances
    assert main(["analyse", "solo12", "--terrain", "trough:89", "--friction", friction, "--json"]) == EXIT_OK
    raw = capsys.readouterr().out
    data = json.loads(raw, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert data["status"] == "unbounded" and data["whole_plane"] is True and data["inside"] is True
    assert data["area"] is None and data["area_ratio"] is None and data["margin"] is None
    assert data["infinite"] == {"margin": "inf", "margin_bounds.0": "inf", "margin_bounds.1": "inf",
                                "area": "inf", "area_ratio": "inf"}
    assert len(data["region_rays"]) >= 3
    assert main(["analyse", "solo12", "--terrain", "trough:89", "--friction", friction]) == EXIT_OK
    text = capsys.readouterr().out
    assert "40000" not in text and "99.9" not in text  # was: area 40000 m², margin 99.999 m
    assert "unbounded: the whole plane" in text and "margin          inf" in text
    assert "whole plane" in text.splitlines()[-1]


def test_an_unbounded_wedge_keeps_its_finite_margin():
    import stance3d
    from robots.analyse import is_whole_plane, region_margin_bounds

    # hands on two facing walls, slippery on the right: a wedge opening to +x (tests/test_robots_pictures)
    st = stance3d.Stance.from_arrays(
        np.array([[-0.5, -0.2, 1], [-0.5, 0.2, 1], [0.5, -0.2, 1], [0.5, 0.2, 1]], float),
        np.array([[1, 0, 0.2], [1, 0, 0.2], [-1, 0, 0.2], [-1, 0, 0.2]], float), [0.5, 0.5, 0.05, 0.05])
    for friction in ("polyhedral", "exact"):
        region = stance3d.cross_section(st, friction=friction)
        assert region.status == "unbounded" and not is_whole_plane(region)
        lo, hi = region_margin_bounds(region, [10.0, 0.0, 1.0])
        # finite (the wedge's sides, ~3.1 m at x = 10), not the clipping window's ~90 m
        assert 3.0 < lo <= hi < 3.5
    # exact cones: bracketed by the 64-edge inscribed and circumscribed cones' sections
    # (inscribed ⊆ exact ⊆ circumscribed)
    ins = stance3d.cross_section(st, friction="polyhedral", edges=64)
    circ = stance3d.cross_section(st, friction="polyhedral", edges=64, cone="circumscribed")
    assert stance3d.polygon_margin(ins, [10.0, 0.0]) <= hi + 1e-6
    assert stance3d.polygon_margin(circ, [10.0, 0.0]) >= lo - 1e-6


def test_a_terrain_no_foot_reaches_is_refused(capsys):
    # 5 m bumps: every foot of the placed robot is far from the ground
    assert main(["analyse", "hyq", "--terrain", "random:1:5"]) == EXIT_BAD_INPUT
    _one_line_error(capsys, "no contact touches the terrain", "random:1:5")


def test_check_exit_status(capsys):
    assert main(["analyse", "solo12", "--friction", "polyhedral", "--check"]) == EXIT_OK
    capsys.readouterr()
    empty = ["analyse", "solo12", "--terrain", "slope:35", "--friction", "polyhedral"]
    assert main(empty) == EXIT_OK  # without --check the status says only that the analysis ran
    assert main([*empty, "--check"]) == EXIT_CHECK_FAILED
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("stancelab: check failed:") and "empty" in err


def test_json_is_plain_utf8_and_never_writes_infinity_as_a_string(capsys):
    assert main(["analyse", "solo12", "--terrain", "slope:35", "--json"]) == EXIT_OK
    raw = capsys.readouterr().out
    assert "°" in raw and "\\u00b0" not in raw  # the summary's degree sign, not escaped
    data = json.loads(raw, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert data["status"] == "empty" and data["balanced"] is False
    assert data["margin"] is None and data["margin_bounds"] == [None, None]
    assert data["infinite"] == {"margin": "-inf", "margin_bounds.0": "-inf", "margin_bounds.1": "-inf"}
    assert "-inf" not in json.dumps({k: v for k, v in data.items() if k != "infinite"})


def test_the_table_says_which_call_it_timed(capsys):
    # the second call in the process, and the first's time beside it (not "warm": in a fresh
    # install the first calls run interpreted while the background warm-up compiles, stance2d.jit)
    assert main(["analyse", "solo12", "--friction", "polyhedral"]) == EXIT_OK
    (line,) = [t for t in capsys.readouterr().out.splitlines() if t.strip().startswith("time")]
    assert "the second call in this process" in line and "the first took" in line


@pytest.mark.parametrize("name", ["laikago", "g1", "anymal"])
def test_the_catalog_listing_names_the_configuration_analyse_uses(name, capsys):
    assert main(["robots", "--json"]) == EXIT_OK
    listed = {r["name"]: r["configuration"] for r in json.loads(capsys.readouterr().out)}
    assert listed[name] == entry(name).configuration == robots.lump(name).configuration
    assert main(["robots"]) == EXIT_OK
    assert "neutral (placed)" not in capsys.readouterr().out


def test_analyse_takes_each_option_once_and_only_where_it_applies():
    body = robots.lump("solo12")
    with pytest.raises(robots.RobotError, match="edges=N"):
        robots.analyse(body, friction="polyhedral:16")  # the string used to win over edges= silently
    with pytest.raises(robots.RobotError, match="edges=N"):
        robots.analyse(body, friction="polyhedral:16", edges=8)
    with pytest.raises(ValueError, match="edges"):
        robots.analyse(body, friction="exact", edges=8)
    with pytest.raises(ValueError, match="method"):
        robots.analyse(body, friction="exact", method="shadow")
    with pytest.raises(robots.RobotError, match="friction"):
        robots.analyse(body, friction="coulomb")
    assert robots.analyse(body, friction="polyhedral", edges=16).edges == 16
    assert robots.analyse(body, friction="polyhedral").edges == 8
