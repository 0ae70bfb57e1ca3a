"""The ``stancelab`` command: every catalog robot on every terrain kind, and bad input ending in a
one-line error with a non-zero exit instead of a traceback."""

import json
import subprocess
import sys

import numpy as np
import pytest

from robots import NAMES, terrain
from robots.cli import EXIT_BAD_INPUT, main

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


def test_json_output_is_the_analysis(tmp_path, capsys):
    args = ["analyse", "go1", "--friction", "polyhedral:16", "--mu", "0.8", "--json", "--no-pictures"]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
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
        assert main(["analyse", "solo12", "--q", str(path), "--json", "--no-pictures"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["configuration"] == "given"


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
    (["nonsense"], ["nonsense"]),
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
    assert "wrote" in ok.stdout and (tmp_path / "a1-slope_20_0-polyhedral8-top.png").exists()
    bad = subprocess.run([sys.executable, "-m", "robots", "analyse", "a1", "--terrain", "slope:95"],
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode == EXIT_BAD_INPUT
    assert "Traceback" not in bad.stderr and bad.stderr.count("\n") == 1
