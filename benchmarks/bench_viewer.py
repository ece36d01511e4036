"""Frame switching in the replay viewer (``sphkit view``) for 1e5 particles.

Writes a synthetic 2D run with ``sphkit.io.RunWriter`` (N particles x F frames, the fields
of a sphkit run, 10 % of the particles walls), starts the viewer (``serve(block=False)``, no
browser) and times frame switches: read the frame from disk + colour it + push the point
cloud to the viser server. Reports the median and worst ms per switch (in order, random
order, and colour-field changes) and the process's peak RSS.

    python benchmarks/bench_viewer.py [--particles 100000] [--frames 20] [--repeat 3]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time

import numpy as np

from sphkit.io import RunWriter
from sphkit_viewer.app import serve
from sphkit_viewer.memory import rss_mb

FIELDS = {"velocity": (np.float32, 3), "density": (np.float32, 1), "pressure": (np.float32, 1),
          "mass": (np.float32, 1), "phase": (np.int32, 1), "id": (np.int64, 1)}


def write_run(path, n: int, frames: int) -> float:
    """A block of fluid sliding right over a strip of walls; returns the file size (MB)."""
    rng = np.random.default_rng(0)
    side = int(np.sqrt(n))
    dx = 4.0 / side
    i = np.arange(n)
    base = np.c_[(i % side) * dx, (i // side) * dx]
    walls = i >= int(0.9 * n)
    scene = (f'name = "bench"\ndimension = 2\n[domain]\nlower = [-0.5, -0.5]\n'
             f'upper = [{4.5 + frames * 0.05}, 4.5]\n')
    plan = json.dumps({"phases": ["water", "walls"], "dx": dx})
    with RunWriter(path, dim=2, scene_text=scene, plan_json=plan, point_fields=FIELDS,
                   units={"pressure": "Pa", "velocity": "m/s"}) as w:
        for k in range(frames):
            x = base + np.where(walls[:, None], 0.0, [0.05 * k, 0.0])
            v = rng.normal(size=(n, 2))
            w.write_frame(time=0.01 * k, step=10 * k, dt=1e-3, points=x, fields={
                "velocity": v, "density": 1000 + rng.normal(size=n), "mass": np.full(n, dx * dx * 1e3),
                "pressure": 1e4 * (4.0 - x[:, 1]) + 100 * k, "phase": walls.astype(np.int32),
                "id": i})
        w.set_attrs(status="completed")
    return os.path.getsize(path) / 2**20


def time_switches(viewer, order) -> list[dict]:
    out = []
    for k in order:
        viewer.goto(int(k))
        t0 = time.perf_counter()
        parts = dict(viewer.render())
        parts["total"] = time.perf_counter() - t0
        out.append(parts)
    return out


def summary(rows, key="total") -> str:
    ms = [r[key] * 1e3 for r in rows]
    return f"median {statistics.median(ms):6.1f} ms, max {max(ms):6.1f} ms"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=100_000)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rss0, _ = rss_mb()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "run.vtkhdf")
        t0 = time.perf_counter()
        size = write_run(path, args.particles, args.frames)
        print(f"wrote {args.particles} particles x {args.frames} frames ({size:.0f} MB) "
              f"in {time.perf_counter() - t0:.1f} s")
        handle = serve(path, port=0, block=False)
        viewer = handle.viewer
        viewer.stop()                  # time render() directly, without the playback loop
        rss_open, _ = rss_mb()
        try:
            n = args.frames
            time_switches(viewer, [1, 0])                                  # warm up
            seq = time_switches(viewer, list(range(n)) * args.repeat)
            rnd = time_switches(viewer, np.random.default_rng(1).integers(0, n, n * args.repeat))
            recolour = []
            for option in ["|velocity|", "density", "phase", "pressure"] * args.repeat:
                handle.controls.color_by.value = option
                t0 = time.perf_counter()
                parts = dict(viewer.render())
                parts["total"] = time.perf_counter() - t0
                recolour.append(parts)
        finally:
            handle.stop()
    rss_now, rss_peak = rss_mb()
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"frame switch, in order ({len(seq)}):  {summary(seq)}")
    for key in ("read", "colour", "push"):
        print(f"    {key:6s}                      {summary(seq, key)}")
    print(f"frame switch, random order ({len(rnd)}): {summary(rnd)}")
    print(f"colour-field change ({len(recolour)}):     {summary(recolour)}")
    print(f"RSS: {rss0:.0f} MB before the run was opened, {rss_open:.0f} MB with the viewer up, "
          f"{rss_now:.0f} MB at the end, peak {rss_peak:.0f} MB (run file {size:.0f} MB)")


if __name__ == "__main__":
    main()
