"""Which time-step limit sets dt in each built-in scene (a script, not a test):

    NUMBA_NUM_THREADS=1 python benchmarks/step_limits.py [--steps 300] [SCENE ...]

Runs ``--steps`` steps of each scene (all built-in scenes by default; fewer if the
scene's ``t_end`` comes first) with ``Simulation.step`` and prints the scene's integrator and ``diag.limit_steps``, the
number of steps each limit (cfl, force, viscous, the runtimes' own) set. A scene whose
every step the CFL limit sets can take ``pec`` (one evaluation per step) at no loss of
range; one the viscous or a damping limit sets needs ``symplectic``'s decay range
(sphkit.integrators).
"""
from __future__ import annotations

import argparse

from sphkit.scene import load_scene
from sphkit.scene.source import builtin_scenes
from sphkit.solver import Simulation


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*")
    ap.add_argument("--steps", type=int, default=300)
    a = ap.parse_args(argv)
    for name in a.scenes or sorted(builtin_scenes()):
        scene = load_scene(name)
        sim = Simulation(scene)
        while sim.step_count < a.steps and sim.t < scene.t_end:
            sim.step(min(scene.output_dt, scene.t_end - sim.t))
        print(f"{name:24s} {scene.integrator:10s} {dict(sim.diag.limit_steps)}", flush=True)


if __name__ == "__main__":
    main()
