"""The browser replay viewer (``sphkit view``, package ``sphkit_viewer``).

Unit tests (no browser): colour mapping, colour-by fields, the frame source (lazy: reading
frame k reads only frame k's rows; live: a frame appended by a ``RunWriter`` while the viewer
is open is picked up and followed), the bound URL. End to end: a coarse dam break replayed in
headless Chromium (Playwright); screenshots of the canvas go to ``test-artifacts/viewer/``.
"""
from __future__ import annotations

import io
import json
import os
import socket
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from sphkit.io import RunWriter
from sphkit.io.reader import Run
from sphkit_viewer import colors, fields
from sphkit_viewer.app import serve
from sphkit_viewer.paint import masks, paint
from sphkit_viewer.source import FrameSource

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts" / "viewer"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking"]
FIELDS = {"velocity": (np.float32, 3), "pressure": (np.float32, 1), "phase": (np.int32, 1),
          "id": (np.int64, 1)}
SCENE = 'name = "box"\ndimension = 2\n[domain]\nlower = [0.0, 0.0]\nupper = [2.0, 1.0]\n'
PLAN = json.dumps({"phases": ["water", "walls"], "dx": 0.1})


def wait_for(predicate, timeout=10.0, every=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(every)
    return predicate()


def synthetic_frame(k: int, n: int = 40):
    """Frame k: n particles whose x encodes the frame (x = k + i/n), the last 10 walls."""
    i = np.arange(n)
    points = np.c_[k + i / n, 0.5 + 0.01 * i]
    phase = (i >= n - 10).astype(np.int32)
    return points, {"velocity": np.c_[i * 0.1, -i * 0.1, 0 * i], "pressure": 100.0 * k + i,
                    "phase": phase, "id": i.astype(np.int64)}


def write_synthetic(path, frames: int, *, finish: bool = True) -> RunWriter:
    w = RunWriter(path, dim=2, scene_text=SCENE, plan_json=PLAN, units={"pressure": "Pa"},
                  point_fields=FIELDS)
    for k in range(frames):
        w.append_gauge("probe", position=(1.0, 0.5, 0.0), time=0.1 * k,
                       values={"pressure": 10.0 * k})
        points, fields_ = synthetic_frame(k)
        w.write_frame(time=0.1 * k, step=k, dt=0.1, points=points, fields=fields_)
    if finish:
        w.set_attrs(status="completed")
    return w


# -- colour maps and fields ---------------------------------------------------------------
def test_map_continuous_ends_clipping_and_nan():
    lut = colors.lut("viridis")
    rgb = colors.map_continuous(np.array([0.0, 0.5, 1.0, np.nan, -5.0, 5.0]), 0.0, 1.0, "viridis")
    assert rgb.dtype == np.uint8 and rgb.shape == (6, 3)
    np.testing.assert_array_equal(rgb[[0, 2, 4, 5]], lut[[0, 255, 0, 255]])
    np.testing.assert_array_equal(rgb[1], lut[128])
    np.testing.assert_array_equal(rgb[3], colors.NAN_COLOR)


def test_map_categorical_is_stable_and_ranges_are_finite():
    rgb = colors.map_categorical(np.array([0, 1, 10]))
    np.testing.assert_array_equal(rgb[0], rgb[2])
    assert not np.array_equal(rgb[0], rgb[1])
    assert colors.finite_range(np.array([np.nan, 1.0, 3.0])) == (1.0, 3.0)
    lo, hi = colors.finite_range(np.array([2.0, 2.0]))
    assert lo < 2.0 < hi
    assert colors.finite_range(np.array([np.nan])) == (0.0, 1.0)
    legend = colors.legend_continuous("pressure [Pa]", -1.5, 2.5e4, "plasma")
    assert "-1.5" in legend and "2.5e+04" in legend and "pressure [Pa]" in legend


def test_color_options_and_values():
    points, f = synthetic_frame(2)
    frame = {"points": points, **f}
    opts = fields.color_options(frame, dim=2)
    assert opts[:3] == ["pressure", "|velocity|", "phase"]
    assert "velocity x" in opts and "velocity y" in opts and "velocity z" not in opts
    np.testing.assert_allclose(fields.values(frame, "|velocity|"),
                               np.linalg.norm(f["velocity"], axis=1))
    np.testing.assert_array_equal(fields.values(frame, "velocity y"), f["velocity"][:, 1])
    assert fields.is_integer(frame, "phase") and not fields.is_integer(frame, "pressure")


def test_masks_split_walls_and_hidden_phases():
    points, f = synthetic_frame(0)
    frame = {"points": points, **f}
    fluid, walls = masks(frame, ["water", "walls"], {"water": True}, wall_code=1)
    assert fluid.sum() == 30 and walls.sum() == 10 and not np.any(fluid & walls)
    fluid, walls = masks(frame, ["water", "walls"], {"water": False}, wall_code=1)
    assert fluid.sum() == 0 and walls.sum() == 10
    rgb, legend, rng = paint(frame, walls, "phase", cmap="viridis", category_name=str)
    assert rng is None and rgb.shape == (10, 3) and "1" in legend
    rgb, legend, rng = paint(frame, ~walls, "pressure", cmap="viridis", units={"pressure": "Pa"})
    assert rng == (0.0, 29.0) and "pressure [Pa]" in legend


# -- frame source -------------------------------------------------------------------------
def test_frame_source_reads_only_the_requested_frame(tmp_path, monkeypatch):
    write_synthetic(tmp_path / "run.vtkhdf", frames=6)
    src = FrameSource(tmp_path)
    assert (src.n_frames, src.wall_code, src.phases) == (6, 1, ["water", "walls"])
    rows = []
    original = h5py.Dataset.__getitem__

    def spy(self, key):
        if "VTKHDF/Points" in self.name or "VTKHDF/PointData" in self.name:
            rows.append(key)
        return original(self, key)

    monkeypatch.setattr(h5py.Dataset, "__getitem__", spy)
    frame = src.frame(3)
    assert rows and all(isinstance(k, slice) and (k.start, k.stop) == (120, 160) for k in rows)
    np.testing.assert_allclose(frame["points"][:, 0], 3 + np.arange(40) / 40, rtol=1e-6)
    rows.clear()
    src.frame(3)                       # the cached frame: no read at all
    assert rows == [] and src.reads == 1


def test_viewer_reads_one_frame_per_switch(tmp_path, monkeypatch):
    write_synthetic(tmp_path / "run.vtkhdf", frames=6)
    asked = []
    original = Run.frame
    monkeypatch.setattr(Run, "frame", lambda self, k: asked.append(k) or original(self, k))
    handle = serve(tmp_path, port=0, block=False)
    try:
        v = handle.viewer
        assert wait_for(lambda: v.shown == 0)
        handle.controls.time.value = 0.4          # the slider snaps to frame 4
        assert wait_for(lambda: v.shown == 4)
        assert asked == [0, 4]
        # walls are drawn apart (grey), the fluid cloud holds the 30 water particles
        assert len(v.cloud.points) == 30 and len(v.walls.cloud.points) == 10
        assert v.error == ""
    finally:
        handle.stop()


def test_live_run_is_followed(tmp_path):
    writer = write_synthetic(tmp_path / "run.vtkhdf", frames=2, finish=False)
    handle = serve(tmp_path, port=0, block=False)
    try:
        v = handle.viewer
        assert v.source.live and handle.controls.follow.value
        assert wait_for(lambda: v.shown == 1)
        points, f = synthetic_frame(2)
        writer.write_frame(time=0.2, step=2, dt=0.1, points=points, fields=f)
        assert wait_for(lambda: v.shown == 2, timeout=5)
        assert v.source.n_frames == 3 and handle.controls.time.max == pytest.approx(0.2)
        np.testing.assert_allclose(v.cloud.points[:, 0], 2 + np.arange(30) / 40, rtol=1e-6)
        writer.set_attrs(status="completed")
        assert wait_for(lambda: not v.source.live, timeout=5)
        assert v.error == ""
    finally:
        handle.stop()


def test_serve_prints_the_port_actually_bound(tmp_path, capsys):
    write_synthetic(tmp_path / "run.vtkhdf", frames=1)
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        taken = busy.getsockname()[1]
        handle = serve(tmp_path, port=taken, block=False)
        try:
            assert handle.port != taken
            assert handle.url == f"http://127.0.0.1:{handle.port}"
            assert handle.url in capsys.readouterr().out
        finally:
            handle.stop()


# -- end to end in a browser --------------------------------------------------------------
@pytest.fixture(scope="module")
def dam_break(tmp_path_factory):
    from sphkit.runner import run_scene
    from sphkit.scene import load_scene
    out = tmp_path_factory.mktemp("viewer-dam")
    scene = load_scene("dam-break-2d", ["numerics.dx=0.1", "output.dt=0.05"])
    run_scene(scene, out, t_end=0.3)
    return out


def _shot(page, name) -> np.ndarray:
    """Screenshot of the 3D canvas (GUI panel and notifications masked white)."""
    from PIL import Image
    png = page.locator("canvas").first.screenshot(
        path=str(ARTIFACTS / name), mask_color="#ffffff",
        mask=[page.locator(".mantine-Paper-root"), page.locator(".mantine-Notification-root")])
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)
    img[-90:, :90] = 255                  # the axes gizmo (bottom left)
    return img


def _coloured(img) -> np.ndarray:
    """Pixels of a saturated colour (particles coloured by a map; not white, not grey)."""
    return (img.max(axis=2) - img.min(axis=2)) > 40


def _changed(a, b) -> float:
    return float(np.mean(np.abs(a - b).max(axis=2) > 40))


def _next_shot(page, name, before, min_change, timeout=10.0):
    """Screenshots until one differs from ``before`` by ``min_change`` (or time runs out)."""
    end = time.monotonic() + timeout
    while True:
        img = _shot(page, name)
        if _changed(img, before) >= min_change or time.monotonic() > end:
            return img
        time.sleep(0.25)


@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"no Chromium at {CHROMIUM}")
def test_browser_replay(dam_break):
    from playwright.sync_api import sync_playwright
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    handle = serve(dam_break, port=0, block=False)
    v, c = handle.viewer, handle.controls
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(handle.url)
            page.wait_for_selector("canvas", timeout=30_000)
            blank = np.full((800, 1280, 3), 255, np.int16)
            # (1) particles are drawn: frame 0, coloured by pressure
            first = _next_shot(page, "1_frame0_pressure.png", blank, 0.05, timeout=20)
            assert np.mean(_coloured(first)) > 0.02, "no coloured particles on the canvas"
            assert np.mean(np.abs(first - 255).max(axis=2) > 40) > 0.05   # walls + fluid
            assert first.std() > 20
            # (2) the time slider (driven through its GUI handle) changes the frame shown
            last = v.source.n_frames - 1
            c.time.value = float(v.source.times[last])
            assert wait_for(lambda: v.shown == last)
            moved = _next_shot(page, "2_last_frame_pressure.png", first, 0.02)
            assert _changed(first, moved) > 0.02, "moving the time slider did not change the view"
            # (3) colouring by phase (all water: one palette colour) changes the colours only
            c.color_by.value = "phase"
            recoloured = _next_shot(page, "3_last_frame_phase.png", moved, 0.01)
            assert _changed(moved, recoloured) > 0.01, "changing the colour field changed nothing"
            water = np.all(np.abs(recoloured - colors.PALETTE[0].astype(np.int16)) < 25, axis=2)
            was = np.all(np.abs(moved - colors.PALETTE[0].astype(np.int16)) < 25, axis=2)
            assert water.mean() > 0.02 and water.mean() > 5 * was.mean()
            browser.close()
        assert v.error == ""
    finally:
        handle.stop()
