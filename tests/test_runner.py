"""Running scenes to the end: output schedule, result file contents (sphkit reader and VTK),
resume after ``kill -9``, blow-up diagnosis, and ``Simulation.check``.

All runs are coarse dam breaks (built-in scene with ``--set`` overrides) so that every run
uses the same generated loops (compiled once, then loaded from ``$SPHKIT_CACHE_DIR``).
"""
from __future__ import annotations

import functools
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from sphkit.cli import main
from sphkit.io import RunFileError, open_run, read_checkpoint
from sphkit.plan import assemble
from sphkit.runner import Runner, run_scene
from sphkit.scene import load_scene, scene_from_dict
from sphkit.solver import Simulation, SimulationError

from scenes import liquid_box

# 200 fluid particles, 516 wall particles; frames every 10 ms, t_end not a multiple of it
COARSE = ["numerics.dx=0.1", "numerics.t_end=0.045", "output.dt=0.01", "output.gauge_dt=0.002",
          "gauges=[{name = 'right-wall', position = [3.99, 0.2]}, "
          "{name = 'base', position = [0.5, 0.1]}]"]
COARSE_TIMES = [0.0, 0.01, 0.02, 0.03, 0.04, 0.045]
# 800 fluid particles, ~800 steps: long enough to be killed in the middle
LONG = ["numerics.dx=0.05", "numerics.t_end=0.2", "output.dt=0.02"]
LONG_FRAMES = 11


def _sphkit(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _cli_sets(sets):
    return [a for s in sets for a in ("--set", s)]


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    out = tmp_path_factory.mktemp("coarse")
    scene = load_scene("dam-break-2d", COARSE)
    summary = run_scene(scene, out)
    return scene, summary, out


def _vtk_read(path):
    """(time steps, [(n_points, {array name: numpy array}, points)] per step) via vtkHDFReader."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP
    from vtkmodules.vtkIOHDF import vtkHDFReader

    reader = vtkHDFReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    times = list(reader.GetOutputInformation(0).Get(SDDP.TIME_STEPS()) or ())
    steps = []
    for t in times:
        reader.UpdateTimeStep(t)
        out = reader.GetOutput()
        pd = out.GetPointData()
        arrays = {}
        for i in range(pd.GetNumberOfArrays()):
            a = pd.GetArray(i)
            arrays[a.GetName()] = (a.GetNumberOfComponents(), vtk_to_numpy(a).copy())
        points = vtk_to_numpy(out.GetPoints().GetData()).copy()
        steps.append((out.GetNumberOfPoints(), out.GetNumberOfCells(), arrays, points))
    return times, steps


# --------------------------------------------------------------------------------------
# a coarse run: schedule and contents
# --------------------------------------------------------------------------------------
def test_frame_times_are_exact(coarse):
    scene, summary, out = coarse
    with open_run(out) as run:
        assert run.times.dtype == np.float64
        assert run.times.tolist() == COARSE_TIMES              # exactly, not approximately
        assert run.n_frames == summary.frames == len(COARSE_TIMES)
        assert run.steps[0] == 0 and np.all(np.diff(run.steps) > 0)
        assert run.steps[-1] == summary.steps
        assert run.dts[0] == 0.0 and np.all(run.dts[1:] > 0)
    assert summary.t == scene.t_end == 0.045


def test_frame_times_follow_output_dt(tmp_path):
    scene = load_scene("dam-break-2d", ["numerics.dx=0.1", "numerics.t_end=0.03",
                                        "output.dt=0.0075"])
    run_scene(scene, tmp_path)
    with open_run(tmp_path) as run:
        assert run.times.tolist() == [k * 0.0075 for k in range(5)]


def test_run_attributes(coarse):
    scene, summary, out = coarse
    with open_run(out) as run:
        a = run.attrs
    for key in ("steps", "particles", "fluid_particles", "wall_seconds", "compile_seconds",
                "evaluations", "neighbour_builds", "t_end", "dt_limit", "status"):
        assert key in a, key
    assert a["status"] == "completed"
    assert a["steps"] == summary.steps > 0 and isinstance(a["steps"], int)
    assert a["particles"] == summary.particles == 716 and a["fluid_particles"] == 200
    assert a["wall_seconds"] >= a["compile_seconds"] >= 0.0
    assert a["evaluations"] == a["steps"] + 1     # pec: one per step, one more at the start
    assert a["t_end"] == 0.045 and a["dt_limit"] in ("cfl", "force", "viscous")


def test_gauges(coarse):
    scene, summary, out = coarse
    with open_run(out) as run:
        gauges = run.gauges()
    assert set(gauges) == {"right-wall", "base"}
    for name, position in (("right-wall", [3.99, 0.2, 0.0]), ("base", [0.5, 0.1, 0.0])):
        g = gauges[name]
        np.testing.assert_array_equal(g["position"], position)
        t = g["time"]
        assert len(t) == len(g["pressure"]) == len(g["density"]) == len(g["velocity"])
        assert g["velocity"].shape == (len(t), 3)
        assert t[0] == 0.0 and np.all(np.diff(t) >= scene.gauge_dt * (1 - 1e-9))
        # a sample at the first step end after each gauge time: at most gauge_dt + dt
        # apart, dt < 1e-3 s here (C h / c0 = 0.3 x 0.13 / 62.6 = 6.2e-4 s)
        assert np.all(np.diff(t) < scene.gauge_dt + 1e-3)
        assert t[-1] <= scene.t_end
        assert len(t) >= 0.045 / (0.002 + 1e-3)
    # no water near the right wall yet; hydrostatic pressure at the base of the column
    assert np.all(np.isnan(gauges["right-wall"]["pressure"]))
    p = gauges["base"]["pressure"]
    assert np.all(np.isfinite(p))
    assert 0.7 * 1000 * 9.81 * 1.9 < p[0] < 1.3 * 1000 * 9.81 * 1.9


def test_scene_and_plan_are_stored(coarse):
    scene, summary, out = coarse
    with open_run(out) as run:
        text, plan, units = run.scene_text, run.plan, run.units
    assert text == scene.text
    raw = tomllib.loads(text)
    assert raw["numerics"]["dx"] == 0.1 and raw["output"]["dt"] == 0.01
    again = scene_from_dict(raw, source=scene.source, base_dir=scene.base_dir)
    assert again == scene
    assert plan == json.loads(assemble(scene).to_json())
    assert plan["phases"] == ["water", "walls"] and plan["scene"] == "dam-break-2d"
    assert units["pressure"] == "Pa" and units["velocity"] == "m/s"


def test_frames_hold_the_state(coarse):
    scene, summary, out = coarse
    with open_run(out) as run:
        first, last = run.frame(0), run.frame(-1)
        assert run.field_names == ["velocity", "density", "pressure", "mass", "phase", "id"]
    n = 716
    assert first["points"].shape == (n, 3) and first["points"].dtype == np.float32
    np.testing.assert_array_equal(first["id"], np.arange(n))
    assert first["phase"].dtype == np.int32 and set(first["phase"][:200]) == {0}
    assert set(first["phase"][200:]) == {1}
    np.testing.assert_array_equal(first["mass"], last["mass"])       # mass is constant
    np.testing.assert_array_equal(first["points"][200:], last["points"][200:])   # walls fixed
    assert np.all(first["velocity"][:200] == 0) and np.any(last["velocity"][:200, 1] < 0)
    for f in (first, last):
        assert np.all(f["points"][:, 2] == 0) and np.all(f["velocity"][:, 2] == 0)
        for name, a in f.items():
            assert np.all(np.isfinite(a)), name


def test_vtk_reader_reads_the_run(coarse):
    scene, summary, out = coarse
    times, steps = _vtk_read(out / "run.vtkhdf")
    with open_run(out) as run:
        assert times == run.times.tolist()
        for k, (n_points, n_cells, arrays, points) in enumerate(steps):
            frame = run.frame(k)
            assert n_points == n_cells == len(frame["points"]) == 716
            assert set(arrays) == {"velocity", "density", "pressure", "mass", "phase", "id"}
            assert arrays["velocity"][0] == 3
            assert all(arrays[a][0] == 1 for a in ("density", "pressure", "mass", "phase", "id"))
            assert arrays["phase"][1].dtype == np.int32 and arrays["id"][1].dtype == np.int64
            assert arrays["density"][1].dtype == np.float32
            np.testing.assert_array_equal(points, frame["points"])
            for name, (_, values) in arrays.items():
                np.testing.assert_array_equal(values, frame[name], err_msg=name)


# --------------------------------------------------------------------------------------
# kill -9 and resume
# --------------------------------------------------------------------------------------
def _frames(path):
    with open_run(path) as run:
        return run.times.copy(), run.steps.copy(), [run.frame(k) for k in range(run.n_frames)]


def _assert_frames_equal(a, b):
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_resume_after_kill_matches_uninterrupted_run(tmp_path):
    killed, reference = tmp_path / "killed", tmp_path / "reference"
    args = ["simulate", "dam-break-2d", *_cli_sets(LONG), "--out", str(killed)]
    log = open(tmp_path / "killed.log", "w")
    proc = subprocess.Popen([sys.executable, "-m", "sphkit.cli", *args], cwd=tmp_path,
                            stdout=log, stderr=subprocess.STDOUT, env=dict(os.environ))
    try:
        deadline = time.monotonic() + 300
        while True:
            assert proc.poll() is None, "the run ended before it could be killed: " + \
                (tmp_path / "killed.log").read_text()
            assert time.monotonic() < deadline, "no frames written in time"
            try:
                n = open_run(killed).n_frames
            except RunFileError:
                n = 0
            if n >= 3:
                break
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        log.close()
    assert proc.returncode == -signal.SIGKILL
    k_times, k_steps, k_frames = _frames(killed)
    assert 3 <= len(k_frames) < LONG_FRAMES

    # the uninterrupted run, in another folder
    run_scene(load_scene("dam-break-2d", LONG), reference)
    r_times, r_steps, r_frames = _frames(reference)
    assert len(r_frames) == LONG_FRAMES

    # frames written before the kill are intact: identical to the uninterrupted run's ...
    n = len(k_frames)
    assert k_times.tolist() == r_times[:n].tolist() and k_steps.tolist() == r_steps[:n].tolist()
    for a, b in zip(k_frames, r_frames):
        _assert_frames_equal(a, b)
    # ... and VTK reads them
    vtk_times, vtk_steps = _vtk_read(killed / "run.vtkhdf")
    assert vtk_times == k_times.tolist()
    for (n_points, _, arrays, points), frame in zip(vtk_steps, k_frames):
        assert n_points == len(frame["points"])
        np.testing.assert_array_equal(points, frame["points"])
        np.testing.assert_array_equal(arrays["density"][1], frame["density"])

    result = _sphkit(*args, "--resume")
    assert result.exit_code == 0, result.output
    times, steps, frames = _frames(killed)
    # every frame time, step number and frame equal: the resumed run is bit-identical
    assert times.tolist() == r_times.tolist()
    assert steps.tolist() == r_steps.tolist()
    for a, b in zip(frames, r_frames):
        _assert_frames_equal(a, b)
    # the full float64 state at the end (checkpoints) is identical too
    ka, kstate = read_checkpoint(killed / "checkpoint.h5")
    ra, rstate = read_checkpoint(reference / "checkpoint.h5")
    for name in ("x", "v", "rho"):
        np.testing.assert_allclose(ka[name], ra[name], rtol=1e-12, atol=0)
        np.testing.assert_array_equal(ka[name], ra[name])
    assert (kstate["t"], kstate["step"], kstate["frames"]) == (rstate["t"], rstate["step"],
                                                              rstate["frames"])
    # gauges: the samples lost with the kill were taken again
    with open_run(killed) as a, open_run(reference) as b:
        ga, gb = a.gauges(), b.gauges()
        assert a.attrs["status"] == "completed" and a.attrs["steps"] == b.attrs["steps"]
        assert vtk_times != _vtk_read(killed / "run.vtkhdf")[0]     # VTK sees the new frames
    for name in gb:
        for q in gb[name]:
            np.testing.assert_array_equal(ga[name][q], gb[name][q], err_msg=f"{name}/{q}")


def test_resumed_run_totals(tmp_path):
    sets = ["numerics.dx=0.1", "numerics.t_end=0.02", "output.dt=0.01"]
    scene = load_scene("dam-break-2d", sets)
    runner = Runner(scene, tmp_path, t_end=0.01)
    runner.run()
    Runner(scene, tmp_path, resume=True).run()                   # continue to t_end = 0.02
    with open_run(tmp_path) as run:
        assert run.times.tolist() == [0.0, 0.01, 0.02]
        # pec: one evaluation per step and one at the start; the checkpoint carries the
        # rates, so the resumed run adds none
        assert run.attrs["evaluations"] == run.attrs["steps"] + 1


# --------------------------------------------------------------------------------------
# blow-up
# --------------------------------------------------------------------------------------
THROUGH_WALL = ["numerics.dx=0.1", "numerics.t_end=0.1", "phases.water.velocity=[1000.0, 0.0]"]
NON_FINITE = ["numerics.dx=0.1", "numerics.t_end=0.1", "output.dt=0.01", "numerics.cfl=1.0",
              "phases.water.eos.c0=2.0", "phases.water.initial=rest"]


def _blow_up(sets, out):
    scene = load_scene("dam-break-2d", sets)
    with pytest.raises(SimulationError) as info:
        run_scene(scene, out)
    return scene, str(info.value)


def _assert_last_frame_is_good_state(out, msg, scene):
    t_fail = float(re.search(r"at t = ([0-9.e+-]+) s", msg).group(1))
    t_good = float(re.search(r"last good state \(t = ([0-9.e+-]+) s\)", msg).group(1))
    assert str(out / "run.vtkhdf") in msg
    with open_run(out) as run:
        last, t_last = run.frame(-1), float(run.times[-1])
        status = run.attrs["status"]
        assert run.attrs["t_end"] == t_last
    assert t_last == pytest.approx(t_good, rel=1e-5, abs=1e-12) and t_last < t_fail
    assert status != "completed" and status in msg
    for name, a in last.items():
        assert np.all(np.isfinite(a)), name
    x = last["points"][:200, :2]
    lo, up = np.asarray(scene.walls.lower), np.asarray(scene.walls.upper)
    half = 0.5 * scene.dx                             # "through" = past the first wall row
    assert np.all((x >= lo - half) & (x <= up + half))            # nothing through a wall yet
    arrays, state = read_checkpoint(out / "checkpoint.h5")       # resumable from the good state
    assert state["t"] == t_last and np.all(np.isfinite(arrays["x"]))
    return status


def test_blow_up_through_a_wall(tmp_path):
    scene, msg = _blow_up(THROUGH_WALL, tmp_path)
    m = re.search(r"(\d+) particles went through a wall at t = ([0-9.e+-]+) s \(step (\d+)\); "
                  r"first: id (\d+) at x = \[([^\]]+)\]", msg)
    assert m, msg
    x = [float(a) for a in m.group(5).split(",")]
    assert x[0] > 4.05 or x[0] < -0.05 or x[1] < -0.05 or x[1] > 4.05   # past the first wall row
    assert 0 <= int(m.group(4)) < 200                                 # a fluid particle
    status = _assert_last_frame_is_good_state(tmp_path, msg, scene)
    assert "went through a wall" in status
    with open_run(tmp_path) as run:
        assert np.all(np.diff(run.times) > 0)


def test_blow_up_non_finite(tmp_path):
    scene, msg = _blow_up(NON_FINITE, tmp_path)
    m = re.search(r"(\d+) particles have non-finite (x|v|rho) at t = ([0-9.e+-]+) s "
                  r"\(step (\d+)\); first: id (\d+) \(water\)", msg)
    assert m, msg
    status = _assert_last_frame_is_good_state(tmp_path, msg, scene)
    assert "non-finite" in status


def test_blow_up_right_after_a_frame_keeps_times_increasing(tmp_path):
    _blow_up(NON_FINITE, tmp_path)                # fails in step 1, right after frame 0
    with open_run(tmp_path) as run:
        assert np.all(np.diff(run.times) > 0), run.times


def test_cli_blow_up_exits_3(tmp_path):
    out = tmp_path / "OUT"
    result = _sphkit("simulate", "dam-break-2d", *_cli_sets(THROUGH_WALL), "--out", out)
    assert result.exit_code == 3, result.output
    assert "unstable" in result.stderr and "went through a wall" in result.stderr
    assert re.search(r"at t = [0-9.e+-]+ s", result.stderr) and re.search(r"id \d+", result.stderr)
    assert "last good state" in result.stderr and str(out / "run.vtkhdf") in result.stderr
    with open_run(out) as run:
        assert "went through a wall" in run.attrs["status"]
        assert all(np.all(np.isfinite(a)) for a in run.frame(-1).values())


# --------------------------------------------------------------------------------------
# Simulation.check
# --------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _sim(name="dam-break-2d"):
    sim = Simulation(load_scene(name, ["numerics.dx=0.1"]))
    sim.save_good()
    return sim


def _reset(sim):
    sim.restore_good()
    sim.save_good()
    return sim


def test_check_passes_on_initial_state():
    for name in ("dam-break-2d", "hydrostatic-2d"):
        _reset(_sim(name)).check()


@settings(max_examples=25, deadline=None)
@given(i=st.integers(0, 199), axis=st.integers(0, 1), side=st.sampled_from([-1, 1]),
       beyond=st.floats(0.5 + 1e-6, 100.0))
def test_check_flags_particle_through_a_wall(i, axis, side, beyond):
    """Through a wall: more than dx/2 past the tank line (beyond the first wall row)."""
    sim = _reset(_sim())
    lo, up, dx = sim.scene.walls.lower, sim.scene.walls.upper, sim.scene.dx
    sim.F.x[i, axis] = (up[axis] + beyond * dx) if side > 0 else (lo[axis] - beyond * dx)
    with pytest.raises(SimulationError, match=rf"1 particles went through a wall at t = 0 s "
                                              rf"\(step 0\); first: id {i} at x = "):
        sim.check()
    _reset(sim)


@settings(max_examples=15, deadline=None)
@given(i=st.integers(0, 199), axis=st.integers(0, 1), side=st.sampled_from([-1, 1]),
       beyond=st.floats(0.0, 0.499))
def test_check_allows_contact_with_a_wall(i, axis, side, beyond):
    """Up to dx/2 past the tank line a particle touches the wall: not flagged."""
    sim = _reset(_sim())
    lo, up, dx = sim.scene.walls.lower, sim.scene.walls.upper, sim.scene.dx
    sim.F.x[i, axis] = (up[axis] + beyond * dx) if side > 0 else (lo[axis] - beyond * dx)
    sim.check()
    _reset(sim)


def test_check_open_top_tank():
    sim = _reset(_sim("hydrostatic-2d"))
    assert sim.scene.walls.open_top
    sim.F.x[5, 1] = sim.scene.walls.upper[1] + 0.1      # above an open top: allowed
    sim.check()
    sim.F.x[5, 1] = sim.scene.walls.lower[1] - 0.06     # through the floor (dx = 0.1)
    with pytest.raises(SimulationError, match="went through a wall.*id 5 "):
        sim.check()
    _reset(sim)


@pytest.mark.parametrize("field,value", [("rho", math.nan), ("rho", math.inf), ("x", math.nan),
                                         ("v", -math.inf)])
def test_check_flags_non_finite(field, value):
    sim = _reset(_sim())
    getattr(sim.F, field)[17] = value
    with pytest.raises(SimulationError, match=rf"1 particles have non-finite {field} at t = 0 s "
                                              rf"\(step 0\); first: id 17 \(water\) last near x"):
        sim.check()
    _reset(sim)


def test_check_ignores_wall_particles():
    sim = _reset(_sim())
    sim.F.rho[sim.n_fluid + 3] = math.nan           # walls are derived each evaluation
    sim.check()
    _reset(sim)


def test_check_without_walls_flags_leaving_the_domain():
    sim = Simulation(scene_from_dict(liquid_box()))
    sim.save_good()
    sim.check()
    sim.F.x[4, 0] = sim.scene.upper[0] + 0.01
    with pytest.raises(SimulationError, match="1 particles left the domain.*id 4 "):
        sim.check()


def test_check_on_fresh_simulation_flags_nan():
    sim = Simulation(load_scene("dam-break-2d", ["numerics.dx=0.1"]))
    sim.F.rho[3] = math.nan
    with pytest.raises(SimulationError, match="non-finite rho"):
        sim.check()


@pytest.mark.parametrize("alpha", [0.1, 1.0])
def test_checkpoint_holds_the_semi_analytic_wall_state(alpha):
    """The wall model's own state (the positions of the previous evaluation, from which the
    elastic reaction reads whether a particle approaches) goes into the checkpoint, so a
    resumed run starts from the same drift as the uninterrupted one. With pec (the scene's
    integrator) the step starts from the last evaluation, so its wall integrals go in too:
    at alpha = 1 the wall's artificial-viscosity limit (from those integrals) sets dt."""
    scene = load_scene("dam-break-2d", ["numerics.dx=0.1", "walls.model=semi-analytic",
                                        f"phases.water.artificial_viscosity={{alpha={alpha}, beta=0.0}}"])
    a = Simulation(scene)
    for _ in range(30):
        a.step()
    assert a.integrator.reuses_rates
    assert (a.diag.dt_limit == "wall-av") == (alpha == 1.0)
    a.update_pressure()             # as the runner does at the frame a checkpoint goes with
    arrays, clock = a.state()
    b = Simulation(scene)
    b.load_state(arrays, clock)
    np.testing.assert_array_equal(b.runtime("walls")._x_prev, a.runtime("walls")._x_prev)
    for _ in range(20):
        a.step()
        b.step()
    for name in ("x", "v", "rho"):
        np.testing.assert_array_equal(getattr(b.F, name), getattr(a.F, name), err_msg=name)
