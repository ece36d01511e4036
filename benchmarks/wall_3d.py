"""Time of the 3D semi-analytic wall integrals per evaluation, split by the path each row takes.

    NUMBA_NUM_THREADS=1 python benchmarks/wall_3d.py [--scene flushing-3d]
        [--checkpoint runs/flushing-3d/checkpoint.h5] [--repeat 5] [--steps 100]

Loads the scene (its initial state, or the state of a run's checkpoint), then times
``SemiAnalyticRuntime.run("integrals")`` as a whole and, with every other row held, the
rows of each path of :func:`sphkit.boundaries.sa_rows._integrals_row`:

* ``flat``: every near element on planes whose solids are apart (the plane table);
* ``wedge``: right-angled edges between such planes (the edge table, sa_wedge);
* ``quadrature``: the angular quadrature of sa_3d, split into the rows with an open edge
  of a near element within the support (``quadrature-open``) and the others.

Best of ``--repeat`` per figure, in CPU time of this process (``time.process_time``: with
``NUMBA_NUM_THREADS=1`` that is the compute time, less disturbed by other jobs on a busy
machine than the wall time), ms per evaluation; the ``pec`` integrator evaluates once per
step. ``--steps N`` then times N whole steps (CPU per step, the wall integrals' share).
Prints the CPU model and the load average.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numba  # noqa: E402
import numpy as np  # noqa: E402

from sphkit.boundaries import sa_rows  # noqa: E402
from sphkit.boundaries import wall_distance as wd  # noqa: E402
from sphkit.boundaries.sa_planes import MAX_PLANES, _separate_planes  # noqa: E402
from sphkit.io import read_checkpoint  # noqa: E402
from sphkit.scene import load_scene  # noqa: E402
from sphkit.solver import Simulation  # noqa: E402


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            info = f.read()
        model = next(line.split(":", 1)[1].strip() for line in info.splitlines() if line.startswith("model name"))
        flags = next(line.split(":", 1)[1].split() for line in info.splitlines() if line.startswith("flags"))
        ext = [e for e in ("avx2", "avx512f") if e in flags]
        return f"{model} ({os.cpu_count()} cores, {', '.join(ext) or 'no AVX2'})"
    except (OSError, StopIteration):
        return platform.processor() or "unknown CPU"


def _open_edge_near(x, i, elems, T, open_edge, R):
    """True if an open edge of one of elems passes within R of x[i]."""
    p = x[i]
    for e in elems:
        for c in range(3):
            if not open_edge[e, c]:
                continue
            a, b = T[e, c], T[e, (c + 1) % 3]
            d = b - a
            t = np.clip(np.dot(p - a, d) / np.dot(d, d), 0.0, 1.0)
            if np.linalg.norm(p - a - t * d) < R:
                return True
    return False


def classify(sim):
    """Path per fluid row: 'none' (held or no element in its cell), 'flat', 'wedge',
    'quadrature-open', 'quadrature'."""
    w = sim.runtime("walls")
    g = w.geometry
    A, B, T, N, PN, lo, inv, dims, off, idx = w._geo
    x = sim.F.x[: sim.n_fluid]
    held, _ = sim.held_masks()
    held = np.zeros(len(x), bool) if held is None else held
    paths = np.full(len(x), "none", dtype=object)
    for i in range(len(x)):
        c = wd.cell_of(x, i, lo, inv, dims)
        if held[i] or c < 0 or off[c + 1] == off[c]:
            continue
        elems, _, _ = sa_rows._near_elements(x, i, A, B, T, PN, 3, lo, inv, dims, off, idx, w.R)
        if len(elems) == 0:
            continue
        partners = np.empty((MAX_PLANES, 2), dtype=np.int64)
        planes = _separate_planes(x, i, elems, A, B, T, N, g.group, g.open_edge, w.R,
                                  np.empty(MAX_PLANES), np.empty(MAX_PLANES, dtype=np.int64), partners)
        if planes > 0:
            paths[i] = "wedge" if (partners[:planes, 0] >= 0).any() else "flat"
        else:
            paths[i] = "quadrature-open" if _open_edge_near(x, i, elems, T, g.open_edge, w.R) else "quadrature"
    return paths


def time_rows(sim, rows_mask, repeat):
    """Best time [s] of the wall integrals of the rows in rows_mask (the others held)."""
    w = sim.runtime("walls")
    sim_held, _ = sim.held_masks()
    held = ~rows_mask if sim_held is None else (~rows_mask | sim_held)
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        sa_rows._integrals(w.n, sim.F.x, sim.F.v, held, *w._geo, w.h, None, w.kid, w.R,
                           w.model.order,
                           w.geometry.group, w.geometry.open_edge, w.table, w.wedge,
                           np.ascontiguousarray(w.geometry.V), sim.R, 16 * numba.get_num_threads())
        best = min(best, time.process_time() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="flushing-3d")
    ap.add_argument("--checkpoint", help="a run's checkpoint.h5 to take the state from")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--steps", type=int, default=0, help="then time this many whole steps")
    a = ap.parse_args(argv)
    sim = Simulation(load_scene(a.scene))
    if a.checkpoint:
        arrays, state = read_checkpoint(a.checkpoint)
        sim.load_state(arrays, state)
    w = sim.runtime("walls")
    w.run("integrals", sim.F, sim.R)            # compile
    best = np.inf
    for _ in range(a.repeat):
        t0 = time.process_time()
        w.run("integrals", sim.F, sim.R)
        best = min(best, time.process_time() - t0)
    paths = classify(sim)
    print(f"CPU: {cpu_name()}; numba threads {numba.get_num_threads()}; scene {a.scene} at t = {sim.t:.4g} s "
          f"({sim.n_fluid} fluid rows)")
    print(f"all wall integrals: {best * 1e3:.2f} ms per evaluation")
    print(f"{'path':<16} {'rows':>6} {'ms':>8} {'us/row':>8}")
    print(f"load average {os.getloadavg()[0]:.1f}; rows held or with no element near: {int((paths == 'none').sum())}")
    for name in ("flat", "wedge", "quadrature-open", "quadrature"):
        mask = paths == name
        if not mask.any():
            continue
        t = time_rows(sim, mask, a.repeat)
        print(f"{name:<16} {int(mask.sum()):>6} {t * 1e3:>8.2f} {t / mask.sum() * 1e6:>8.1f}")
    if a.steps:
        time_steps(sim, a.steps)


def time_steps(sim, n):
    """CPU time per whole step over n steps, and the share of the wall integrals in it."""
    w = sim.runtime("walls")
    spent = [0.0, 0]
    run = w.run

    def timed(action, F, R):
        t0 = time.process_time()
        run(action, F, R)
        spent[0] += time.process_time() - t0
        spent[1] += 1
    w.run = timed
    sim.step()                                  # compile what the state above did not
    spent[:] = [0.0, 0]
    t0 = time.process_time()
    t_sim = sim.t
    for _ in range(n):
        sim.step()
    t = time.process_time() - t0
    print(f"{n} steps from t = {t_sim:.4g} s: {t / n * 1e3:.2f} ms CPU per step, of which wall integrals "
          f"{spent[0] / n * 1e3:.2f} ms ({spent[1]} evaluations)")


if __name__ == "__main__":
    main()
