"""Where a step's time goes: ``cProfile`` of N steps of a built-in scene after a warm-up,
the functions with the most time of their own (generated stages appear as ``stage_K``).

    NUMBA_NUM_THREADS=1 python benchmarks/profile_step.py dam-break-2d --set numerics.dx=0.02 \\
        [--steps 300] [--top 15]
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import time

from sphkit.scene import load_scene
from sphkit.solver import Simulation


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--set", action="append", default=[], help="scene override key=value")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--top", type=int, default=15)
    a = ap.parse_args(argv)
    sim = Simulation(load_scene(a.scene, a.set))
    for _ in range(20):                     # compile or load, fill the neighbour list
        sim.step()
    t0 = time.process_time()
    for _ in range(a.steps):
        sim.step()
    cpu = time.process_time() - t0
    print(f"{a.scene}: {sim.n_fluid} fluid particles, {1e3 * cpu / a.steps:.2f} ms of CPU per step "
          f"({sim.n_fluid * a.steps / cpu:.3g} particle-steps per CPU second)")
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(a.steps):
        sim.step()
    prof.disable()
    pstats.Stats(prof).sort_stats("tottime").print_stats(a.top)


if __name__ == "__main__":
    main()
