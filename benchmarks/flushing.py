"""Sediment flushing runs, 2D and 3D: profiles, drained volume, mass balance, cost.

    sphkit simulate flushing-2d --out runs/flushing-2d        # ~7 min on one core, 4.4 on two
    sphkit simulate flushing-3d --out runs/flushing-3d        # ~80 min on two cores (resumable)
    python benchmarks/flushing.py --run2d runs/flushing-2d [--run3d runs/flushing-3d] \
        [--reference2d RUN --reference-label TEXT] [--time-steps 2000 --threads 1 2]

Reads the run files (a 3D run may be partial: ``sphkit simulate ... --resume`` continues
it) and writes, next to this script (``benchmarks/results/``):

* ``FLUSHING.md``: per run the final time, steps, dt limits, wall time, particle-steps per
  second; the drained volume against q0 t at every frame; the mass-balance error; the
  grain-state counts; the bed lowering near the intake;
* ``flushing_profile.png``: the bed profile at t = 0, 9 s and 11 s (or the last frame)
  with the water surface, 2D and (y-averaged) 3D;
* ``flushing_drained.png``: drained volume per metre of width against q0 t;
* ``flushing_fields_9s.png``, ``flushing_fields_9s_3d.png``: pressure and speed at t = 9 s
  (3D: the middle layer across the slab), colours within the 0.5th-99.5th percentiles.

``--time-steps N`` also times N steps of each built-in scene from t = 0 (after one warm-up
step) with each ``--threads`` count (a fresh interpreter per count, so that numba's
thread pool is set before it starts) and reports particle-steps per second and the wall
time to 11 s that rate implies with the full run's step count.
"""
from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from sphkit.erosion.interface import STATE_NAMES  # noqa: E402
from sphkit.io import open_run  # noqa: E402
from sphkit.study.docs import cpu_model  # noqa: E402
from sphkit.validation.flushing import (bed_profile, mass_balance_error,  # noqa: E402
                                        outlet_history, water_surface)

Q0 = 7.9e-3          # m^2/s per metre of width (paper sec. 3.1, read per unit width)
THICKNESS = 0.03     # flushing-3d [m]
OUTLET = "bottom-outlet"
WIDTH = 0.025        # interface columns, 2h [m]
RESULTS = Path(__file__).resolve().parent / "results"


def summarise(path, label, per_width):
    """Numbers of one run; volumes per metre of width (3D: divided by its thickness)."""
    with open_run(path) as run:
        attrs, times = run.attrs, run.times
        last = run.frame(run.n_frames - 1)
    hist = outlet_history(path, OUTLET)
    vol = hist["volume"] / per_width
    states = {name: int(np.sum(last["state"] == k)) for k, name in STATE_NAMES.items()}
    limits = json.loads(attrs.get("dt_limit_steps", "{}"))
    steps = int(attrs.get("steps", 0))
    wall = float(attrs.get("wall_seconds", float("nan")))
    n = int(attrs.get("fluid_particles", len(last["mass"])))
    x0, z0 = bed_profile(path, 0.0)
    x1, z1 = bed_profile(path, float(times[-1]))
    near = (x1 > 0.3) & (x1 < 0.41)
    return {"label": label, "path": path, "per_width": per_width, "t": float(times[-1]), "status": attrs.get("status", "running"),
            "steps": steps, "wall_s": wall, "particles": n, "limits": limits,
            "rate": n * steps / wall if wall > 0 else float("nan"),
            "hist": hist, "volume": vol, "balance": mass_balance_error(hist), "states": states,
            "profile0": (x0, z0), "profile": (x1, z1),
            "lowering_near_intake": float(np.max(np.interp(x1[near], x0, z0) - z1[near])) if near.any() else 0.0,
            "surface": water_surface(last, width=WIDTH)}


TIMER = """
import sys, time
from sphkit.scene import load_scene
from sphkit.solver import Simulation
sim = Simulation(load_scene(sys.argv[1]))
sim.step()
t0 = time.perf_counter()
for _ in range(int(sys.argv[2])):
    sim.step()
print(sim.n_fluid, time.perf_counter() - t0)
"""


def time_steps(scene, steps, threads):
    """(particles, seconds for ``steps`` steps) in a fresh interpreter with that many threads."""
    import subprocess
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    out = subprocess.run([sys.executable, "-c", TIMER, scene, str(steps)], env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    return int(out[-2]), float(out[-1])


def plot(runs, out, run2d):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = {r["label"]: f"C{k}" for k, r in zip((0, 3, 1, 2), runs)}
    for r in runs:
        c = colours[r["label"]]
        ax.step(*r["profile"], where="mid", color=c, lw=2, label=f"{r['label']} bed, t = {r['t']:.3g} s")
        xs, zs = r["surface"]
        ax.plot(xs[xs < 0.41], zs[xs < 0.41], color=c, ls=":", label=f"{r['label']} water surface, t = {r['t']:.3g} s")
    ax.step(*runs[0]["profile0"], where="mid", color="0.5", lw=1, label="bed, t = 0")
    if runs[0]["t"] > 9.0:
        x9, z9 = bed_profile(run2d, 9.0)
        ax.step(x9, z9, where="mid", color="C0", lw=1, ls="--", label="2D bed, t = 9 s")
    ax.axvspan(0.41, 0.44, 0.10 / 0.9, 0.20 / 0.9, color="C2", alpha=0.3, label="outlet buffer")
    ax.set_xlim(0.0, 0.45)
    ax.set_ylim(0.0, 0.9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title("Sediment flushing (paper sec. 5.1): bed profile and water surface")
    ax.legend(fontsize=7, loc="center left")
    fig.tight_layout()
    fig.savefig(out / "flushing_profile.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    t_max = max(r["t"] for r in runs)
    ax.plot([0, t_max], [0, Q0 * t_max], color="k", lw=1, label="q0 t")
    for r in runs:
        ax.plot(r["hist"]["time"], r["volume"], "o-", ms=3, color=colours[r["label"]], label=r["label"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("drained volume per metre of width [m$^2$]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "flushing_drained.png", dpi=120)
    plt.close(fig)

    for r in runs:
        if r["label"] in ("2D", "3D"):
            plot_fields(r["path"], r["label"], out / f"flushing_fields_9s{'' if r['label'] == '2D' else '_3d'}.png")


def plot_fields(path, label, png, t=9.0):
    """Pressure and speed at the frame nearest ``t`` (3D: the particles of the middle
    layer across the slab, |y - y_mid| < dx/2), the pressure's colours from the 0.5th to
    the 99.5th percentile so that a few intake spikes do not hide the bed's lithostatic
    gradient (the range is in the title)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    with open_run(path) as run:
        if run.times[-1] < t:
            return
        k = int(np.argmin(np.abs(run.times - t)))
        f = run.frame(k)
        t9, dx = run.times[k], tomllib.loads(run.scene_text)["numerics"]["dx"]
    keep = (f["mass"] > 0) & (f["state"] != 3)
    x = f["points"][keep]
    if label == "3D":
        y = x[:, 1]
        mid = 0.5 * (y.min() + y.max())
        layer = np.abs(y - mid) < 0.5 * dx
        x, idx = x[layer][:, [0, 2]], np.flatnonzero(keep)[layer]
    else:
        x, idx = x[:, :2], np.flatnonzero(keep)
    pressure, speed = f["pressure"][idx] / 1e3, np.linalg.norm(f["velocity"][idx], axis=1)
    lo, hi = np.percentile(pressure, [0.5, 99.5])
    fig, axes = plt.subplots(1, 2, figsize=(9, 5), sharey=True)
    for ax, values, name, clim in ((axes[0], pressure, "pressure [kPa]", (lo, hi)),
                                   (axes[1], speed, "speed [m/s]", (None, None))):
        sc = ax.scatter(x[:, 0], x[:, 1], c=values, s=4, cmap="viridis", vmin=clim[0], vmax=clim[1])
        fig.colorbar(sc, ax=ax, label=name)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
    axes[0].set_ylabel("z [m]")
    where = "middle layer across the slab" if label == "3D" else "all particles"
    fig.suptitle(f"flushing {label} at t = {t9:.3g} s ({where}); pressure colours "
                 f"{lo:.1f} to {hi:.1f} kPa (0.5th-99.5th percentile of {pressure.min():.1f} to "
                 f"{pressure.max():.1f})", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def intake_columns(path, t=9.0, wall=0.41):
    """Markdown rows, per bed column of width 2h (from x = 0) in the last 0.1 m before the
    wall, at the frame nearest t: the bed top, the lowest liquid particle above it (the
    reference of eq. 13's bed pressure, sphkit.erosion.interface.column_references) and
    its pressure, and the bed grains' pressures, so that a column whose grains show a
    spike can be traced to its reference."""
    with open_run(path) as run:
        k = int(np.argmin(np.abs(run.times - t)))
        f, tk = run.frame(k), run.times[k]
        dim = tomllib.loads(run.scene_text)["dimension"]
    x, p, st, m = f["points"], f["pressure"] / 1e3, f["state"], f["mass"]
    z = x[:, dim - 1]
    col = np.floor(x[:, 0] / WIDTH).astype(int)
    bed = (st == 0) | (st == 1)
    liquid = ((st == -1) | (st == 2)) & (m > 0) & (x[:, 0] < wall)
    rows = ["| t [s] | column x [m] | bed top z [m] | reference z [m] | reference p [kPa] "
            "| bed grains p [kPa]: min / median / max |", "|---|---|---|---|---|---|"]
    for c in range(int((wall - 0.1) / WIDTH), int(np.ceil(wall / WIDTH))):
        g = bed & (col == c)
        if not g.any():
            continue
        top = z[g].max()
        above = np.flatnonzero(liquid & (col == c) & (z >= top))
        ref = above[np.argmin(z[above])] if len(above) else -1
        q = np.percentile(p[g], [0, 50, 100])
        rows.append(f"| {tk:.3g} | {c * WIDTH:.3f}-{(c + 1) * WIDTH:.3f} | {top:.3f} | "
                    + (f"{z[ref]:.3f} | {p[ref]:.2f}" if ref >= 0 else "- | -")
                    + f" | {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f} |")
    return rows


def report(runs, command, timings=(), note=""):
    lines = ["# Sediment flushing: 2D and 3D runs", "",
             f"Machine: {cpu_model()}, {os.cpu_count()} cores. "
             + (note + " " if note else "") + "Produced by:", "", "```", command, "```", "",
             "| run | t reached [s] | status | particles | steps | dt limit (steps) | wall [s] | particle-steps/s |",
             "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        lim = ", ".join(f"{k} {v}" for k, v in sorted(r["limits"].items(), key=lambda kv: -kv[1]))
        lines.append(f"| {r['label']} | {r['t']:.3g} | {r['status']} | {r['particles']} | {r['steps']} | "
                     f"{lim} | {r['wall_s']:.0f} | {r['rate']:.3g} |")
    lines += ["", "Drained volume per metre of width against q0 t (q0 = 7.9e-3 m2/s):", "",
              "| t [s] | " + " | ".join(f"{r['label']} [m2]" for r in runs) + " | q0 t [m2] |",
              "|---|" + "---|" * (len(runs) + 1)]
    times = runs[0]["hist"]["time"]
    for k, t in enumerate(times):
        cells = []
        for r in runs:
            ht = r["hist"]["time"]
            j = np.flatnonzero(np.isclose(ht, t))
            cells.append(f"{r['volume'][j[0]]:.4g}" if len(j) else "")
        lines.append(f"| {t:.3g} | " + " | ".join(cells) + f" | {Q0 * t:.4g} |")
    lines += [""]
    for r in runs:
        hist = r["hist"]
        sed = hist.get("volume:sediment", np.zeros(1))[-1] / r["per_width"]
        lines += [f"**{r['label']}** at t = {r['t']:.3g} s: mass balance |M_domain + M_drained - M0|/M0 "
                  f"<= {r['balance']:.1e} over all frames; drained {r['volume'][-1]:.4g} m2/m "
                  f"({r['volume'][-1] / (Q0 * r['t']) - 1:+.1%} against q0 t), of which sediment "
                  f"{sed:.3g} m2/m; grain states {r['states']}; largest bed lowering within 0.11 m "
                  f"of the intake {r['lowering_near_intake'] * 100:.1f} cm.", ""]
    xs = runs[0]["profile"][0]
    near = xs[xs > 0.2]
    lines += ["Bed top (centre of the highest bed grain) per column near the intake at each run's "
              "last frame [m] (3D: averaged over y):", "",
              "| run | t [s] | " + " | ".join(f"x = {x:.3f}" for x in near) + " |",
              "|---|---|" + "---|" * len(near)]
    for r in runs:
        x, z = r["profile"]
        cells = [f"{z[np.argmin(np.abs(x - a))]:.3f}" if np.min(np.abs(x - a)) < 1e-6 else "" for a in near]
        lines.append(f"| {r['label']} | {r['t']:.3g} | " + " | ".join(cells) + " |")
    lines.append("")
    for r in runs:
        if r["label"] in ("2D", "3D") and r["t"] >= 9.0:
            lines += [f"**{r['label']}**, bed columns before the wall at 9 s and the reference of "
                      "their bed pressure (eq. 13: the lowest liquid particle above the column's "
                      "bed top):", "", *intake_columns(r["path"]), ""]
    if timings:
        lines += ["Timed segments (steps from t = 0 of the built-in scenes, current code; the full "
                  "runs above may predate it). The implied time to 11 s uses the run's own step "
                  "count, or for a 3D run that did not finish the 2D run's (same dx and viscous "
                  "limit):", "",
                  "| scene | threads | particles | steps | wall [s] | particle-steps/s | implied wall to 11 s |",
                  "|---|---|---|---|---|---|---|"]
        for scene, threads, n, steps, wall, total in timings:
            implied = f"{wall / steps * total / 60:.0f} min ({total} steps)" if total else ""
            lines.append(f"| {scene} | {threads} | {n} | {steps} | {wall:.1f} | {n * steps / wall:.3g} | {implied} |")
        lines.append("")
    lines += ["![profile](flushing_profile.png)", "", "![drained](flushing_drained.png)", ""]
    for name in ("flushing_fields_9s.png", "flushing_fields_9s_3d.png"):
        if (RESULTS / name).exists():
            lines += [f"![fields at 9 s]({name})", ""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run2d", required=True, help="result folder (or run file) of flushing-2d")
    ap.add_argument("--run3d", help="result folder (or run file) of flushing-3d, may be partial")
    ap.add_argument("--reference2d", help="a second flushing-2d run to compare with (other numerics)")
    ap.add_argument("--reference-label", default="2D reference")
    ap.add_argument("--note", default="", help="a sentence for the header (threads, load)")
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument("--time-steps", type=int, default=0, help="also time this many steps per scene")
    ap.add_argument("--time-steps-3d", type=int, default=0, help="steps for flushing-3d (default: a tenth)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [summarise(a.run2d, "2D", 1.0)]
    if a.run3d:
        runs.append(summarise(a.run3d, "3D", THICKNESS))
    if a.reference2d:
        runs.append(summarise(a.reference2d, a.reference_label, 1.0))
    plot(runs, out, a.run2d)
    timings = []
    if a.time_steps:
        full = {"flushing-2d": runs[0], "flushing-3d": runs[1] if a.run3d else None}
        done2d = runs[0]["steps"] if runs[0]["status"] == "completed" else 0
        for scene, r in full.items():
            # without a finished 3D run, the 2D run's step count (same dx, same viscous limit)
            total = r["steps"] if r is not None and r["status"] == "completed" else done2d
            steps = a.time_steps if scene == "flushing-2d" else (a.time_steps_3d or max(1, a.time_steps // 10))
            for threads in a.threads:
                n, wall = time_steps(scene, steps, threads)
                timings.append((scene, threads, n, steps, wall, total))
                print(scene, threads, n, wall, flush=True)
    command = "python benchmarks/flushing.py " + shlex.join(argv if argv is not None else sys.argv[1:])
    (out / "FLUSHING.md").write_text(report(runs, command, timings, a.note) + "\n")
    print((out / "FLUSHING.md").read_text())


if __name__ == "__main__":
    main()
