"""The ``sphkit`` command line: scenes, simulate (output, errors, refusal to overwrite).

Runs go through click's ``CliRunner`` on ``sphkit.cli.main`` (in-process, so the loops
compiled by the first run are reused). The simulated scene is a very coarse dam break
(dx = 0.1 m, 200 fluid particles) for a few milliseconds of physical time.
"""
from __future__ import annotations

import hashlib
import tomllib

import pytest
import tomli_w
from click.testing import CliRunner

from sphkit.cli import main
from sphkit.io import open_run
from sphkit.scene import builtin_scenes

COARSE = ["dam-break-2d", "--set", "numerics.dx=0.1", "--set", "output.dt=0.005"]


def _sphkit(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _nothing_written(out):
    assert not out.exists() or not any(out.iterdir()), list(out.iterdir())


def test_scenes_lists_builtins_with_descriptions():
    result = _sphkit("scenes")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    for name, path in builtin_scenes().items():
        desc = tomllib.loads(path.read_text())["description"]
        line = next(l for l in lines if l.split()[0] == name)
        assert line.split(None, 1)[1] == desc
    assert {l.split()[0] for l in lines} >= {"dam-break-2d", "hydrostatic-2d"}


def test_version():
    result = _sphkit("--version")
    assert result.exit_code == 0 and "version" in result.stdout


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "OUT"
    result = _sphkit("simulate", *COARSE, "--t-end", 0.01, "--out", out)
    return out, result


def test_simulate_writes_run_file(first_run):
    out, result = first_run
    assert result.exit_code == 0, result.output
    path = out / "run.vtkhdf"
    assert path.is_file() and (out / "checkpoint.h5").is_file()
    assert f"result: {path}" in result.stdout
    assert "dam-break-2d: 200 fluid" in result.stdout and f"-> {path}" in result.stdout
    assert "done: " in result.stdout
    with open_run(out) as run:
        assert run.times.tolist() == [0.0, 0.005, 0.01]
        assert run.attrs["status"] == "completed"


def test_default_out_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = _sphkit("simulate", *COARSE, "--t-end", 0.005)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "runs" / "dam-break-2d" / "run.vtkhdf").is_file()


def test_rerun_without_force_refuses_and_keeps_file(first_run):
    out, _ = first_run
    run_file, ckpt = out / "run.vtkhdf", out / "checkpoint.h5"
    before = (_digest(run_file), _digest(ckpt), run_file.stat().st_mtime_ns)
    result = _sphkit("simulate", *COARSE, "--t-end", 0.02, "--out", out)
    assert result.exit_code == 2, result.output
    assert "exists" in result.stderr and "--force" in result.stderr and str(run_file) in result.stderr
    assert (_digest(run_file), _digest(ckpt), run_file.stat().st_mtime_ns) == before


def test_force_replaces_result(tmp_path):
    out = tmp_path / "OUT"
    assert _sphkit("simulate", *COARSE, "--t-end", 0.005, "--out", out).exit_code == 0
    old = _digest(out / "run.vtkhdf")
    result = _sphkit("simulate", *COARSE, "--set", "output.dt=0.0025", "--t-end", 0.01,
                     "--out", out, "--force")
    assert result.exit_code == 0, result.output
    assert _digest(out / "run.vtkhdf") != old
    with open_run(out) as run:
        assert run.times.tolist() == [0.0, 0.0025, 0.005, 0.0075, 0.01]
        assert "0.0025" in run.scene_text


# --------------------------------------------------------------------------------------
# invalid input: exit code 2, a message naming the key, nothing written
# --------------------------------------------------------------------------------------
def _scene_file(tmp_path, **changes):
    raw = tomllib.loads(builtin_scenes()["dam-break-2d"].read_text())
    raw["numerics"]["dx"] = 0.1
    for dotted, value in changes.items():
        node = raw
        *parents, last = dotted.split("__")
        for p in parents:
            node = node[p]
        node[last] = value
    path = tmp_path / "scene.toml"
    path.write_text(tomli_w.dumps(raw))
    return path


def test_scene_file_runs(tmp_path):
    path = _scene_file(tmp_path)
    result = _sphkit("simulate", path, "--t-end", 0.005, "--out", tmp_path / "OUT")
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("case", ["negative dx", "unknown key", "bad value in file", "bad TOML",
                                  "phase outside domain", "unknown kernel", "negative t-end",
                                  "missing file"])
def test_invalid_scene_exits_2_and_writes_nothing(tmp_path, case):
    out = tmp_path / "OUT"
    scene, extra, expect = "dam-break-2d", [], []
    if case == "negative dx":
        extra, expect = ["--set", "numerics.dx=-1"], ["numerics.dx", "> 0", "-1"]
    elif case == "unknown key":
        extra, expect = ["--set", "numerics.dt=0.1"], ["numerics.dt", "unknown key"]
    elif case == "unknown kernel":
        extra, expect = ["--set", "numerics.kernel=gauss"], ["numerics.kernel", "'gauss'"]
    elif case == "bad value in file":
        scene = _scene_file(tmp_path, numerics__cfl="fast")
        expect = [str(scene), "numerics.cfl", "expected a number", "'fast'"]
    elif case == "bad TOML":
        scene = tmp_path / "broken.toml"
        scene.write_text('name = "broken"\n[numerics\ndx = 0.1\n')
        expect = [str(scene), "not valid TOML"]
    elif case == "phase outside domain":
        scene = _scene_file(tmp_path, phases__water__regions=[
            {"shape": "box", "lower": [3.0, 3.0], "upper": [4.0, 4.4]}])     # domain ends at 4.2
        expect = [str(scene), "phases.water.regions", "inside the domain"]
    elif case == "negative t-end":
        extra, expect = ["--t-end", "-1"], ["--t-end", "> 0"]
    elif case == "missing file":
        scene = tmp_path / "nope.toml"
        expect = [str(scene), "no such scene file"]
    result = _sphkit("simulate", scene, "--set", "numerics.dx=0.1", *extra, "--out", out)
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("error: "), result.stderr
    for what in expect:
        assert what in result.stderr, (what, result.stderr)
    assert "Traceback" not in result.output
    _nothing_written(out)


def test_resume_errors_exit_2(tmp_path):
    out = tmp_path / "OUT"
    result = _sphkit("simulate", *COARSE, "--t-end", 0.005, "--out", out, "--resume")
    assert result.exit_code == 2 and "no checkpoint" in result.stderr
    _nothing_written(out)
    assert _sphkit("simulate", *COARSE, "--t-end", 0.005, "--out", out).exit_code == 0
    before = _digest(out / "run.vtkhdf")
    result = _sphkit("simulate", *COARSE, "--set", "numerics.cfl=0.2", "--t-end", 0.01,
                     "--out", out, "--resume")
    assert result.exit_code == 2 and "different scene" in result.stderr, result.output
    assert _digest(out / "run.vtkhdf") == before
