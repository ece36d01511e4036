"""Hydrostatic tanks at rest with both wall models, side by side (a script, not a test).

    python benchmarks/walls_hydrostatic.py [--dx 0.04 0.02] [--t-end 32] [--out /tmp/walls]

For each tank (flat box, tilted wall, V-shaped wedge) and each wall model (dummy particles,
semi-analytic) it runs the built-in scene to ``--t-end`` (default 100 sqrt(H/g) = 32 s)
and records, at the last frame: the rms / max / deep pressure error relative to rho g H,
the peak and final kinetic energy, whether a particle went through a wall, the wall time
and the particle-steps per second. Writes ``walls_hydrostatic.csv``, a Markdown table
``WALLS_RESULTS.md`` and ``walls_hydrostatic.png`` (pressure error against wall time)
next to this script (``benchmarks/results/``), plus the per-depth error profiles.
"""
from __future__ import annotations

import argparse
import csv
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from sphkit.io import open_run  # noqa: E402
from sphkit.runner import run_scene  # noqa: E402
from sphkit.scene import load_scene  # noqa: E402
from sphkit.solver import SimulationError  # noqa: E402
from sphkit.validation.hydrostatic import history, profile  # noqa: E402

TANKS = ("hydrostatic-2d", "hydrostatic-tilted-2d", "hydrostatic-wedge-2d")
MODELS = ("dummy-particles", "semi-analytic")
# (wall model, pressure smoothing theta_p): the paper's 0.2 with both models, and the
# semi-analytic walls without smoothing (before the smoothing of sphkit.terms.smoothing
# was made wall-aware, the only stable semi-analytic setting).
VARIANTS = {"dummy-0.2": ("dummy-particles", 0.2), "sa-0.2": ("semi-analytic", 0.2),
            "sa-0": ("semi-analytic", 0.0)}
RHO0, G, H = 1000.0, 9.81, 1.0
NUMERIC = {"dx", "particles", "t", "rms", "max", "rms_deep", "ke_peak", "ke_final", "steps",
           "wall_s", "particle_steps_per_s", "smoothing"}


def one(tank, model, theta, dx, t_end, out):
    scene = load_scene(tank, [f"walls.model={model}", f"numerics.dx={dx}", "output.dt=0.5",
                              f"phases.water.pressure_smoothing={theta}"])
    path = Path(out) / f"{tank}-{model}-{theta:g}-{dx:g}"
    t0 = time.perf_counter()
    failure = ""
    try:
        summary = run_scene(scene, path, t_end=t_end, overwrite=True)
        steps, rate, wall = summary.steps, summary.particle_steps_per_second, summary.wall_seconds
    except SimulationError as err:
        failure = str(err).split(";")[0]
        steps, rate, wall = 0, float("nan"), time.perf_counter() - t0
    hist = history(path / "run.vtkhdf", rho0=RHO0, g=G, H=H)
    with open_run(path / "run.vtkhdf") as run:
        frame = run.frame(run.n_frames - 1)
        n = int((frame["phase"] == 0).sum())
    y, mean, rms = profile(frame, rho0=RHO0, g=G, H=H)
    return {"tank": tank, "model": model, "dx": dx, "particles": n, "t": float(hist["time"][-1]),
            "rms": hist["rms"][-1], "max": hist["max"][-1], "rms_deep": hist["rms_deep"][-1],
            "ke_peak": float(hist["kinetic"].max()), "ke_final": float(hist["kinetic"][-1]),
            "steps": steps, "wall_s": wall, "particle_steps_per_s": rate,
            "failure": failure, "profile_mean": " ".join(f"{a:.4f}" for a in mean[::-1]),
            "smoothing": theta}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.04])
    ap.add_argument("--t-end", type=float, default=32.0)
    ap.add_argument("--tanks", nargs="+", default=list(TANKS))
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--out", default="/tmp/sphkit-walls")
    ap.add_argument("--report-only", action="store_true", help="rewrite the table and plot from the CSV")
    args = ap.parse_args()
    rows = []
    for dx in ([] if args.report_only else args.dx):
        for tank in args.tanks:
            for model, theta in (VARIANTS[v] for v in args.variants):
                r = one(tank, model, theta, dx, args.t_end, args.out)
                rows.append(r)
                print(f"{tank:24s} {model:16s} theta={theta:g} dx={dx:g} N={r['particles']} t={r['t']:.2f} "
                      f"rms={r['rms']:.4f} max={r['max']:.4f} deep={r['rms_deep']:.4f} "
                      f"KE peak {r['ke_peak']:.3g} final {r['ke_final']:.3g} wall {r['wall_s']:.0f} s "
                      f"{r['failure']}", flush=True)
    res = Path(__file__).parent / "results"
    res.mkdir(exist_ok=True)
    # Keep the rows of earlier invocations (other dx), replacing re-measured ones.
    old = res / "walls_hydrostatic.csv"
    if old.exists():
        def key(r):
            return r["tank"], r["model"], r["smoothing"], r["dx"]
        new = {key(r) for r in rows}
        with open(old) as f:
            for r in csv.DictReader(f):
                r = {k: (float(v) if k in NUMERIC else v) for k, v in r.items()}
                if key(r) not in new:
                    rows.append(r)
        rows.sort(key=lambda r: (r["tank"], r["model"], -r["smoothing"], -r["dx"]))
    with open(res / "walls_hydrostatic.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    lines = [f"# Hydrostatic tanks: dummy-particle vs semi-analytic walls",
             "", f"Machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_version()}; "
             f"date {time.strftime('%Y-%m-%d')}; command: `python benchmarks/walls_hydrostatic.py "
             f"--dx D --t-end {args.t_end:g} [--variants ...]` for each dx in the table (theta_p: "
             f"pressure smoothing; alpha 0.1, Wendland C2, h = 1.3 dx). Errors relative to rho g H "
             f"at the last frame; KE in J/m.", "",
             "| tank | walls | theta_p | dx [m] | N | t [s] | rms | max | rms deep | KE peak | KE final | wall [s] | particle-steps/s | note |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['tank']} | {r['model']} | {r['smoothing']:g} | {r['dx']:g} | {int(r['particles'])} | {r['t']:.1f} | "
                     f"{r['rms']:.4f} | {r['max']:.4f} | {r['rms_deep']:.4f} | {r['ke_peak']:.3g} | "
                     f"{r['ke_final']:.3g} | {r['wall_s']:.0f} | {r['particle_steps_per_s']:.3g} | "
                     f"{r['failure'] or 'no wall crossing'} |")
    lines += ["", "Mean pressure error by depth (10 slices, top to bottom) at the last frame:", ""]
    lines += [f"- {r['tank']} / {r['model']} / theta_p {r['smoothing']:g} / dx {r['dx']:g}: {r['profile_mean']}"
              for r in rows]
    (res / "WALLS_RESULTS.md").write_text("\n".join(lines) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for (model, theta), mk in zip(VARIANTS.values(), "os^"):
            for tank, col in zip(TANKS, ("C0", "C1", "C2")):
                sel = [r for r in rows if r["model"] == model and r["tank"] == tank and r["smoothing"] == theta]
                if sel:
                    ax.loglog([r["wall_s"] for r in sel], [r["rms"] for r in sel], mk + "-", color=col,
                              label=f"{tank.replace('hydrostatic-', '')} / {model} / {theta:g}")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("rms pressure error / (rho g H)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(res / "walls_hydrostatic.png", dpi=120)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
