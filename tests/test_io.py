"""Tests for sphkit.io: results file (VTKHDF), reader, checkpoints.

Contracts checked: exact round trip (float32 frames), readability by VTK's vtkHDFReader
(times, per-step point counts, arrays, vertex cells), survival of completed frames after
SIGKILL, resume/truncation, refusal to overwrite, field validation, live refresh, and
atomic checkpoints.
"""
from __future__ import annotations

import inspect
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from sphkit.io import (CheckpointError, RunFileError, RunWriter, open_run, read_checkpoint,
                       write_checkpoint)
from sphkit.io.vtkhdf import VTKHDF_VERSION

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIELDS = {"velocity": (np.float32, 3), "density": (np.float32, 1),
          "phase": (np.int32, 1), "id": (np.int64, 1)}
COUNTS = [5, 3, 4]  # particles per frame: outlets remove, inlets add
SCENE = 'name = "dam"\n[fluid]\nrho0 = 1000.0\n'
PLAN = json.dumps({"terms": ["continuity", "momentum"], "dt": 1e-4})
UNITS = {"velocity": "m/s", "density": "kg/m3", "time": "s"}


def frame_data(k: int, n: int, dim: int = 2):
    """Deterministic frame k with n particles (values are exact in float32)."""
    ids = np.arange(n, dtype=np.int64) + 100 * k
    points = np.stack([ids * 0.5, ids * 0.25, ids * 0.125][:dim], axis=1)
    velocity = np.stack([ids * 1.0, -ids * 2.0, ids * 0.0 + 3.0][:dim], axis=1)
    fields = {"velocity": velocity, "density": 1000.0 + ids * 0.5,
              "phase": (ids % 3).astype(np.int32), "id": ids}
    return points, fields


def write_run(path, counts=COUNTS, dim=2, gauge=True):
    with RunWriter(path, dim=dim, scene_text=SCENE, plan_json=PLAN, units=UNITS,
                   point_fields=FIELDS) as w:
        for k, n in enumerate(counts):
            points, fields = frame_data(k, n, dim)
            if gauge:
                w.append_gauge("probe", position=(0.5, 0.25)[:dim] if dim == 2 else (1, 2, 3),
                               time=0.1 * k, values={"pressure": 10.0 * k,
                                                     "velocity": [k, 2.0 * k, 0.0]})
            w.write_frame(time=0.1 * k, step=100 * k, dt=1e-4, points=points, fields=fields)
        w.set_attrs(steps=100 * len(counts), particles=max(counts), wall_seconds=1.5,
                    compile_seconds=0.25, backend="cpu")
    return path


def expected_frame(k, n, dim=2):
    points, fields = frame_data(k, n, dim)
    p3 = np.zeros((n, 3), np.float32)
    p3[:, :dim] = points
    v3 = np.zeros((n, 3), np.float32)
    v3[:, :dim] = fields["velocity"]
    return {"points": p3, "velocity": v3, "density": fields["density"].astype(np.float32),
            "phase": fields["phase"], "id": fields["id"]}


def assert_frame(got, k, n, dim=2):
    want = expected_frame(k, n, dim)
    assert set(got) == set(want)
    for name, arr in want.items():
        assert got[name].dtype == arr.dtype, name
        np.testing.assert_array_equal(got[name], arr, err_msg=name)


# -- results file: writer + reader ------------------------------------------------------------

def test_round_trip_with_open_run(tmp_path):
    write_run(tmp_path / "run.vtkhdf")
    with open_run(tmp_path) as run:  # the folder works as well as the file
        assert run.n_frames == 3
        np.testing.assert_array_equal(run.times, [0.0, 0.1, 0.2])
        assert run.dim == 2
        assert run.field_names == list(FIELDS)
        assert run.scene_text == SCENE
        assert run.plan == json.loads(PLAN)
        assert run.units == UNITS
        assert run.attrs["steps"] == 300 and run.attrs["particles"] == 5
        assert run.attrs["wall_seconds"] == 1.5 and run.attrs["backend"] == "cpu"
        assert run.attrs["format_version"] == 1
        np.testing.assert_array_equal(run.steps, [0, 100, 200])
        for k, n in enumerate(COUNTS):
            assert_frame(run.frame(k), k, n)
        assert_frame(run.frame(-1), 2, COUNTS[-1])
        with pytest.raises(IndexError):
            run.frame(3)
        g = run.gauges()["probe"]
        np.testing.assert_array_equal(g["position"], [0.5, 0.25, 0.0])
        np.testing.assert_array_equal(g["time"], [0.0, 0.1, 0.2])
        np.testing.assert_array_equal(g["pressure"], [0.0, 10.0, 20.0])
        assert g["velocity"].shape == (3, 3)
        np.testing.assert_array_equal(g["velocity"][:, 1], [0.0, 2.0, 4.0])
    with h5py.File(tmp_path / "run.vtkhdf", "r") as f:
        assert tuple(f["VTKHDF"].attrs["Version"]) == VTKHDF_VERSION
        assert f["VTKHDF"].attrs["Type"] == b"PolyData"
        assert f.id.get_create_plist().get_version()[0] == 0  # superblock 0: libver earliest
        assert f["VTKHDF/PointData/phase"].dtype == np.int32
        assert f["VTKHDF/PointData/id"].dtype == np.int64
        assert f["VTKHDF/Points"].dtype == np.float32
        assert f["VTKHDF/Points"].compression is None


def test_3d_run_round_trip(tmp_path):
    write_run(tmp_path / "run.vtkhdf", counts=[2, 6], dim=3)
    run = open_run(tmp_path / "run.vtkhdf")
    assert run.dim == 3
    assert_frame(run.frame(1), 1, 6, dim=3)
    np.testing.assert_array_equal(run.gauges()["probe"]["position"], [1, 2, 3])


def _vtk_read_all(path):
    """Per time step: (time, output) as read by VTK's vtkHDFReader through the pipeline."""
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP
    from vtkmodules.vtkIOHDF import vtkHDFReader

    reader = vtkHDFReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(SDDP.TIME_STEPS()) or ()
    outs = []
    for t in times or [None]:  # VTK reports no TIME_STEPS for a single-step file
        reader.UpdateTimeStep(t) if t is not None else reader.Update()
        out = reader.GetOutput().NewInstance()
        out.DeepCopy(reader.GetOutput())
        outs.append(out)
    return list(times), outs


def _vtk_arrays(out):
    from vtkmodules.util.numpy_support import vtk_to_numpy

    pd = out.GetPointData()
    arrays = {pd.GetArrayName(i): pd.GetArray(i) for i in range(pd.GetNumberOfArrays())}
    got = {name: vtk_to_numpy(a) for name, a in arrays.items()}
    got["points"] = vtk_to_numpy(out.GetPoints().GetData()) if out.GetNumberOfPoints() else \
        np.zeros((0, 3), np.float32)
    return arrays, got


def test_vtk_hdf_reader_reads_every_step(tmp_path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import VTK_FLOAT, VTK_INT, VTK_LONG, VTK_LONG_LONG

    path = write_run(tmp_path / "run.vtkhdf")
    times, outs = _vtk_read_all(path)
    np.testing.assert_allclose(times, [0.0, 0.1, 0.2])
    for k, (n, out) in enumerate(zip(COUNTS, outs)):
        assert out.GetNumberOfPoints() == n
        assert out.GetNumberOfVerts() == n
        np.testing.assert_array_equal(vtk_to_numpy(out.GetVerts().GetConnectivityArray()),
                                      np.arange(n))
        arrays, got = _vtk_arrays(out)
        assert set(arrays) == set(FIELDS)
        assert arrays["velocity"].GetNumberOfComponents() == 3
        assert arrays["density"].GetNumberOfComponents() == 1
        assert arrays["density"].GetDataType() == VTK_FLOAT
        assert arrays["phase"].GetDataType() == VTK_INT
        assert arrays["id"].GetDataType() in (VTK_LONG, VTK_LONG_LONG)
        want = expected_frame(k, n)
        for name in want:
            np.testing.assert_array_equal(got[name], want[name], err_msg=f"step {k} {name}")


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(counts=st.lists(st.integers(0, 5), min_size=1, max_size=7))
def test_changing_and_empty_frames_read_by_vtk_and_spec(tmp_path_factory, counts):
    """Frames without particles must not shift the vertex cells of later frames, neither for
    a reader following the spec formula nor for VTK's reader."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    path = write_run(tmp_path_factory.mktemp("run") / "run.vtkhdf", counts=counts, gauge=False)
    with h5py.File(path, "r") as f:  # spec: step s starts at CellOffsets[s] + PartOffsets[s]
        offs = f["VTKHDF/Vertices/Offsets"][:]
        for s, n in enumerate(counts):
            start = f["VTKHDF/Steps/CellOffsets"][s, 0] + f["VTKHDF/Steps/PartOffsets"][s]
            np.testing.assert_array_equal(offs[start:start + n + 1], np.arange(n + 1))
    _, outs = _vtk_read_all(path)
    assert len(outs) == len(counts)
    run = open_run(path)
    for k, (n, out) in enumerate(zip(counts, outs)):
        assert out.GetNumberOfPoints() == n
        verts = out.GetVerts()
        np.testing.assert_array_equal(vtk_to_numpy(verts.GetOffsetsArray()), np.arange(n + 1))
        np.testing.assert_array_equal(vtk_to_numpy(verts.GetConnectivityArray()), np.arange(n))
        assert_frame(run.frame(k), k, n)


def test_refuses_to_overwrite(tmp_path):
    path = write_run(tmp_path / "run.vtkhdf")
    with pytest.raises(FileExistsError, match="run.vtkhdf"):
        RunWriter(path, dim=2, scene_text="", plan_json="{}", units={}, point_fields=FIELDS)
    assert open_run(path).n_frames == 3  # untouched
    RunWriter(path, dim=2, scene_text="", plan_json="{}", units={}, point_fields=FIELDS,
              overwrite=True).close()
    assert open_run(path).n_frames == 0


def _bad(fields_update=(), points=None, drop=None):
    points0, fields = frame_data(0, 4)
    fields.update(dict(fields_update))
    if drop:
        del fields[drop]
    return (points0 if points is None else points), fields


@pytest.mark.parametrize("case, name", [
    (_bad({"density": np.ones(3)}), "density"),                     # wrong length
    (_bad({"velocity": np.ones((4, 4))}), "velocity"),              # wrong components
    (_bad({"velocity": np.ones(4)}), "velocity"),                   # scalar for vector
    (_bad({"phase": np.ones(4) * 0.5}), "phase"),                   # float into int field
    (_bad({"id": np.array(["a"] * 4)}), "id"),                      # not numeric
    (_bad({"phase": np.full(4, 2**40)}), "phase"),                  # out of int32 range
    (_bad({"extra": np.ones(4)}), "extra"),                         # undeclared field
    (_bad(drop="density"), "density"),                              # missing field
    (_bad(points=np.ones((4, 3))), "points"),                       # 3D points in a 2D run
])
def test_bad_fields_raise_value_error_naming_the_field(tmp_path, case, name):
    points, fields = case
    with RunWriter(tmp_path / "run.vtkhdf", dim=2, scene_text="", plan_json="{}", units={},
                   point_fields=FIELDS) as w:
        with pytest.raises(ValueError, match=name):
            w.write_frame(time=0.0, step=0, dt=1e-4, points=points, fields=fields)
        assert w.n_frames == 0
    assert open_run(tmp_path).n_frames == 0


def test_bad_declarations_and_gauges(tmp_path):
    with pytest.raises(ValueError, match="flag"):
        RunWriter(tmp_path / "a.vtkhdf", dim=2, scene_text="", plan_json="{}", units={},
                  point_fields={"flag": (np.int8, 1)})
    with RunWriter(tmp_path / "b.vtkhdf", dim=2, scene_text="", plan_json="{}", units={},
                   point_fields=FIELDS) as w:
        w.append_gauge("g", position=(0, 0), time=0.0, values={"pressure": 1.0})
        with pytest.raises(ValueError, match="g"):
            w.append_gauge("g", position=(0, 0), time=0.1, values={"rho": 1.0})
        with pytest.raises(ValueError, match="position"):
            w.append_gauge("g", position=(1, 0), time=0.1, values={"pressure": 1.0})
        with pytest.raises(ValueError, match="reserved"):
            w.set_attrs(dim=3)
    g = open_run(tmp_path / "b.vtkhdf").gauges()["g"]  # written on close, without frames
    np.testing.assert_array_equal(g["pressure"], [1.0])


def test_resume_truncates_and_continues(tmp_path):
    path = tmp_path / "run.vtkhdf"
    write_run(path, counts=[5, 3, 4, 6, 2])
    w = RunWriter.resume(path, n_frames=2)
    assert w.n_frames == 2
    run = open_run(path)
    assert run.n_frames == 2
    np.testing.assert_array_equal(run.gauges()["probe"]["time"], [0.0, 0.1])
    # continue with different particle counts than the discarded frames
    for k, n in [(2, 7), (3, 1)]:
        w.append_gauge("probe", position=(0.5, 0.25), time=0.1 * k,
                       values={"pressure": 10.0 * k, "velocity": [k, 2.0 * k, 0.0]})
        w.write_frame(time=0.1 * k, step=100 * k, dt=1e-4, points=frame_data(k, n)[0],
                      fields=frame_data(k, n)[1])
    w.close()
    assert run.refresh() is True
    assert run.n_frames == 4
    for k, n in enumerate([5, 3, 7, 1]):
        assert_frame(run.frame(k), k, n)
    np.testing.assert_array_equal(run.gauges()["probe"]["pressure"], [0, 10, 20, 30])
    _, outs = _vtk_read_all(path)
    assert [o.GetNumberOfPoints() for o in outs] == [5, 3, 7, 1]
    with h5py.File(path, "r") as f:  # no leftovers of the discarded frames
        assert f["VTKHDF/Points"].shape[0] == 16
        assert f["sphkit/frames/time"].shape[0] == 4
    with pytest.raises(ValueError, match="4 frames"):
        RunWriter.resume(path, n_frames=5)
    RunWriter.resume(path, n_frames=0).close()
    assert open_run(path).n_frames == 0 and open_run(path).gauges()["probe"]["time"].size == 0


def test_reader_errors_name_the_file(tmp_path):
    with pytest.raises(RunFileError, match="nothing.vtkhdf"):
        open_run(tmp_path / "nothing.vtkhdf")
    junk = tmp_path / "junk.vtkhdf"
    junk.write_bytes(b"not hdf5 at all")
    with pytest.raises(RunFileError, match="junk.vtkhdf"):
        open_run(junk)


def test_refresh_sees_new_frames(tmp_path):
    path = tmp_path / "run.vtkhdf"
    w = RunWriter(path, dim=2, scene_text=SCENE, plan_json=PLAN, units=UNITS,
                  point_fields=FIELDS)
    run = open_run(path)
    assert run.n_frames == 0 and run.refresh() is False
    for k, n in enumerate(COUNTS):
        w.write_frame(time=0.1 * k, step=k, dt=1e-4, points=frame_data(k, n)[0],
                      fields=frame_data(k, n)[1])
        assert run.refresh() is True
        assert run.n_frames == k + 1
        assert_frame(run.frame(k), k, n)
    assert run.refresh() is False
    w.close()


# -- robustness: kill -9 and a live viewer ----------------------------------------------------

CHILD = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {root!r})
    import numpy as np
    from sphkit.io import RunWriter
    FIELDS = {fields}
    path, n_frames, pause = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    w = RunWriter(path, dim=2, scene_text="s", plan_json="{{}}", units={{}}, point_fields=FIELDS)
    for k in range(n_frames):
        w.append_gauge("probe", position=(0, 0), time=0.1 * k, values={{"pressure": float(k)}})
        points, fields = frame_data(k, count_of(k))
        w.write_frame(time=0.1 * k, step=k, dt=1e-4, points=points, fields=fields)
        print(k, flush=True)
        time.sleep(pause)
    w.close()
""")


def count_of(k: int) -> int:
    """Particles in frame k of the child writers (changes every frame)."""
    return 2000 + (k * 7919) % 3000


def _spawn_writer(tmp_path, path, n_frames, pause):
    script = tmp_path / "child_writer.py"
    fields = "{" + ", ".join(f"{k!r}: (np.{np.dtype(d).name}, {c})"
                             for k, (d, c) in FIELDS.items()) + "}"
    helpers = inspect.getsource(frame_data) + "\n" + inspect.getsource(count_of)
    main = CHILD.format(root=ROOT, fields=fields)
    head, loop = main.split("path, n_frames", 1)
    script.write_text(head + helpers + "\npath, n_frames" + loop)
    return subprocess.Popen([sys.executable, str(script), str(path), str(n_frames), str(pause)],
                            stdout=subprocess.PIPE, text=True)


@pytest.mark.parametrize("delay", [0.0, 0.003])
def test_completed_frames_survive_sigkill(tmp_path, delay):
    path = tmp_path / "run.vtkhdf"
    proc = _spawn_writer(tmp_path, path, n_frames=10_000, pause=0.0)
    try:
        done = -1
        while done < 5:  # frames 0..done have been written completely
            line = proc.stdout.readline()
            assert line, "writer died"
            done = int(line)
        time.sleep(delay)  # land somewhere inside the next write
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
        proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    run = open_run(path)
    assert run.n_frames >= done + 1
    for k in range(run.n_frames):
        assert_frame(run.frame(k), k, count_of(k))
    np.testing.assert_allclose(run.times, 0.1 * np.arange(run.n_frames))
    assert run.gauges()["probe"]["time"].size >= run.n_frames
    times, outs = _vtk_read_all(path)
    assert len(times) == run.n_frames
    for k in (0, run.n_frames - 1):
        assert outs[k].GetNumberOfPoints() == count_of(k)
        _, got = _vtk_arrays(outs[k])
        np.testing.assert_array_equal(got["id"], expected_frame(k, count_of(k))["id"])
    # and the run can be resumed from a checkpointed frame
    w = RunWriter.resume(path, n_frames=done + 1)
    points, fields = frame_data(done + 1, 3)
    w.write_frame(time=0.1 * (done + 1), step=done + 1, dt=1e-4, points=points, fields=fields)
    w.close()
    assert open_run(path).n_frames == done + 2


def test_live_reader_while_writer_appends(tmp_path):
    path = tmp_path / "run.vtkhdf"
    n_frames = 25
    proc = _spawn_writer(tmp_path, path, n_frames=n_frames, pause=0.01)
    try:
        assert proc.stdout.readline()  # file exists and holds a frame
        run = open_run(path)
        seen, grew = run.n_frames, 0
        while True:
            alive = proc.poll() is None
            if run.refresh():
                assert run.n_frames > seen
                seen, grew = run.n_frames, grew + 1
                k = run.n_frames - 1
                assert_frame(run.frame(k), k, count_of(k))
            if not alive:
                break
        run.refresh()
    finally:
        proc.wait()
        proc.stdout.close()
    assert proc.returncode == 0
    assert run.n_frames == n_frames and grew >= 2
    for k in range(n_frames):
        assert_frame(run.frame(k), k, count_of(k))


# -- checkpoints ------------------------------------------------------------------------------

def _arrays():
    rng = np.random.default_rng(1)
    return {"x": rng.random((7, 2)), "v": rng.standard_normal((7, 2)),
            "rho": np.array([1000.0, np.nan, np.inf, -0.0, 1e-300, 5e-324, 1.0]),
            "phase": np.arange(7, dtype=np.int32), "id": np.arange(7, dtype=np.int64),
            "alive": np.ones(7, bool), "empty": np.zeros((0, 2)), "scalar": np.array(3.5)}


def _assert_same(a, b):
    assert set(a) == set(b)
    for name in a:
        assert a[name].dtype == b[name].dtype and a[name].shape == b[name].shape, name
        assert a[name].tobytes() == b[name].tobytes(), name


def test_checkpoint_round_trip(tmp_path):
    path = tmp_path / "checkpoint.h5"
    state = {"step": 12345, "time": 0.1 + 0.2, "frame": 7, "scene": "dam ü", "restart": True,
             "big": 2**62, "long_text": "x = 1\n" * 50_000, "empty": ""}
    write_checkpoint(path, arrays=_arrays(), state=state)
    arrays, got = read_checkpoint(path)
    _assert_same(arrays, _arrays())
    assert got == state
    assert all(type(got[k]) is type(v) for k, v in state.items())


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(arr=hnp.arrays(st.sampled_from([np.float64, np.float32, np.int32, np.int64, np.uint8]),
                      hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)))
def test_checkpoint_round_trip_any_array(tmp_path, arr):
    path = tmp_path / "cp.h5"
    write_checkpoint(path, arrays={"a": arr}, state={"n": 1})
    _assert_same(read_checkpoint(path)[0], {"a": arr})


def test_checkpoint_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.h5"):
        read_checkpoint(tmp_path / "missing.h5")
    bad = tmp_path / "corrupt.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    with pytest.raises(CheckpointError, match="corrupt.h5"):
        read_checkpoint(bad)
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(CheckpointError, match="other.h5"):
        read_checkpoint(tmp_path / "other.h5")
    with pytest.raises(ValueError, match="state"):
        write_checkpoint(tmp_path / "c.h5", arrays={}, state={"state": [1, 2]})


def test_checkpoint_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "checkpoint.h5"
    write_checkpoint(path, arrays={"x": np.arange(3.0)}, state={"step": 1})
    # a stale temporary file left by a writer killed mid-write does not matter
    (tmp_path / "checkpoint.h5.tmp").write_bytes(b"garbage from a killed writer")
    assert read_checkpoint(path)[1] == {"step": 1}
    write_checkpoint(path, arrays={"x": np.arange(4.0)}, state={"step": 2})
    assert read_checkpoint(path)[1] == {"step": 2}
    assert not (tmp_path / "checkpoint.h5.tmp").exists()

    # a failure before the rename keeps the previous checkpoint intact
    def boom(*args):
        raise OSError("disk full")
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        write_checkpoint(path, arrays={"x": np.arange(5.0)}, state={"step": 3})
    monkeypatch.undo()
    arrays, state = read_checkpoint(path)
    assert state == {"step": 2}
    np.testing.assert_array_equal(arrays["x"], np.arange(4.0))
    assert not (tmp_path / "checkpoint.h5.tmp").exists()
