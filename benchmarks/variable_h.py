"""Fixed against per-particle smoothing length (``--modes fixed,adaptive,grad-h``) on the
blast cases: the study case's scene at each dx, run to its end into a scratch folder, its
error metrics, the wall time and the stepping time (wall less the first step).

    PYTHONPATH=$PWD python benchmarks/variable_h.py sedov --dx 0.02,0.01 --out /tmp/vh
    PYTHONPATH=$PWD python benchmarks/variable_h.py vacuum --dx 0.01,0.005 --out /tmp/vh

``sedov``: the study case ``sedov`` (shock radius against the similarity solution,
sphkit.validation.sedov). ``vacuum``: explosion-vacuum-2d on a lattice charge of radius
0.1 m at spacing dx, the outer front speed (the 99th percentile of |x| at the last frame
over t) over the escape speed 2 c0/(gamma - 1), and the total-energy drift; dx = 0 is the
scene's own 1200-particle polar charge (the paper's case).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from sphkit.io import open_run
from sphkit.runner import Runner, SimulationError
from sphkit.scene import load_scene
from sphkit.study.case import get_case
import sphkit.study.cases  # noqa: F401  (registers the cases)

MODES = ("fixed", "adaptive", "grad-h")


def _sets(case, mode):
    if mode not in MODES:
        raise SystemExit(f"--modes: expected some of {', '.join(MODES)}, got {mode!r}")
    return [f"phases.{p}.h={mode}" for p in case]      # explicit: explosion-vacuum-2d is adaptive


def sedov(dx, mode, out, extra=()):
    case = get_case("sedov")
    scene = case.build_scene(dx, tuple(_sets(("blast", "ambient"), mode)) + tuple(extra))
    t0 = time.perf_counter()
    try:
        summary = Runner(scene, out, overwrite=True).run()
        status = "ok"
    except SimulationError as exc:
        status = f"stopped: {exc}"
    wall = time.perf_counter() - t0
    with open_run(out) as run:
        t_reached, steps = float(run.times[-1]), int(run.attrs.get("steps", 0))
    row = {"case": "sedov", "dx": dx, "mode": mode, "status": status, "t": t_reached,
           "steps": steps, "wall_s": round(wall, 1), "particles": scene and None}
    if status == "ok":
        row.update(case.error(summary.path, scene))
        row["particles"] = summary.fluid_particles
        row["stepping_s"] = round(summary.wall_seconds - summary.compile_seconds, 1)
        row.update(signed_radius_errors(out, dx))
    return row


def signed_radius_errors(run_path, dx) -> dict:
    """R_mid / R - 1 and R_peak / R - 1 with their signs (the case reports |.|)."""
    from sphkit.validation import sedov as exact
    e = exact.run_errors(run_path, center=(0.0, 0.0), E=1.0, rho0=1.0, gamma=1.4, bin_width=dx,
                         deposit_phase=0, p_ambient=1e-5)
    return {"R_mid_over_R_minus_1": e["shock_radius_error"], "R_peak_over_R_minus_1": e["peak_radius_error"],
            "min_density": e["min_density"]}


def vacuum(dx, mode, out, extra=()):
    sets = [] if dx == 0 else [       # dx = 0: the scene's 1200-particle polar charge
        f"numerics.dx={dx}", 'phases.charge.regions=[{shape = "circle", center = [0.0, 0.0], radius = 0.1}]']
    scene = load_scene("explosion-vacuum-2d", sets + _sets(("charge",), mode) + list(extra))
    eos = scene.phases[0].eos
    c0 = float(eos.sound_speed(np.array([eos.rho0]), np.array([eos.e0]))[0])
    escape = 2 * c0 / (eos.gamma - 1)
    t0 = time.perf_counter()
    try:
        summary = Runner(scene, out, overwrite=True).run()
        status, particles = "ok", summary.fluid_particles
        stepping = round(summary.wall_seconds - summary.compile_seconds, 1)
    except SimulationError as exc:
        status, particles, stepping = f"stopped: {exc}", None, None
    wall = time.perf_counter() - t0
    with open_run(out) as run:
        first, last, t = run.frame(0), run.frame(-1), float(run.times[-1])
        energy = []
        for f in (first, last):
            m = f["mass"].astype(float)
            v2 = np.sum(f["velocity"].astype(float) ** 2, axis=1)
            energy.append(np.sum(m * (f["internal_energy"] + 0.5 * v2)))
    r0 = np.linalg.norm(first["points"][:, :2], axis=1).max()
    r = np.linalg.norm(last["points"][:, :2], axis=1)
    return {"case": "vacuum", "dx": dx, "mode": mode, "status": status, "t": t,
            "particles": particles, "wall_s": round(wall, 1), "stepping_s": stepping,
            "front_over_escape_max": float((r.max() - r0) / t / escape),
            "front_over_escape_p99": float((np.percentile(r, 99) - r0) / t / escape),
            "energy_drift": float(energy[1] / energy[0] - 1)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", choices=("sedov", "vacuum"))
    ap.add_argument("--dx", required=True)
    ap.add_argument("--modes", default="fixed,adaptive")
    ap.add_argument("--out", required=True)
    ap.add_argument("--set", action="append", default=[], help="scene override in every run")
    ap.add_argument("--tag", default="", help="appended to the run folders' names")
    a = ap.parse_args(argv)
    run = {"sedov": sedov, "vacuum": vacuum}[a.case]
    for dx in (float(v) for v in a.dx.split(",")):
        for mode in a.modes.split(","):
            row = run(dx, mode, Path(a.out) / f"{a.case}-{dx:g}-{mode}{a.tag}", a.set)
            row["set"] = a.set
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
