"""flushing-duct-2d against flushing-2d (issue 18 item 1): does a berm form past the intake
when the bed can go on along a bottom-outlet duct?

    NUMBA_NUM_THREADS=1 sphkit simulate flushing-2d --out runs/flushing-2d
    NUMBA_NUM_THREADS=1 sphkit simulate flushing-duct-2d --out runs/flushing-duct-2d
    [NUMBA_NUM_THREADS=1 sphkit simulate flushing-duct-3d --out runs/flushing-duct-3d]   # partial is fine
    python benchmarks/flushing_duct.py --duct runs/flushing-duct-2d --old runs/flushing-2d \
        [--run3d runs/flushing-duct-3d] [--t 11]

Writes ``benchmarks/results/FLUSHING_DUCT.md`` (and prints it) and
``benchmarks/results/flushing_duct_profile.png`` (``--name NAME``: ``NAME.md`` and
``name_profile.png``, for a variant of the duct scene):

* per run: last frame, status, steps, wall time, drained water and sediment [kg per metre of
  width] and drained volume against q0 t, the mass-balance error;
* the bed profile at t (``sphkit.validation.flushing.bed_profile``, the top bed grain of each
  2h-wide column, as ``flushing_literal.py`` reads it) of both scenes column by column, and
  their difference over the reservoir (``flushing_literal.difference``);
* past the intake (x > 0.41 m, the duct): the columns that still hold bed grains, their
  length, mean level and least-squares slope (the berm, if any);
* where the drained grains started (reservoir, duct, outlet buffer);
* the water surface in the reservoir (highest water particle per 2h bin).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from flushing_literal import difference, drained_history  # noqa: E402
from sphkit.erosion.interface import DRAINED  # noqa: E402
from sphkit.io import open_run  # noqa: E402
from sphkit.validation.flushing import (bed_profile, mass_balance_error,  # noqa: E402
                                        outlet_history, water_surface)

Q0 = 7.9e-3                  # m^2/s per metre of width (the scenes' reading of the paper's q0)
L, DUCT_END, FLOOR = 0.41, 0.61, 0.10      # reservoir length, duct end, duct floor [m]
DX, WIDTH = 0.01, 0.025      # spacing, interface column width 2h [m]
THICKNESS = 0.03             # 3D slab [m]
RESULTS = Path(HERE) / "results"


def run_numbers(path, t, per_width=1.0):
    """Cost, drained masses and volume at the frame nearest t, mass balance, profile."""
    with open_run(path) as run:
        attrs, times = run.attrs, np.asarray(run.times)
        k = int(np.argmin(np.abs(times - t)))
        first, frame = run.frame(0), run.frame(k)
    tt, water, sed = drained_history(path)
    j = int(np.argmin(np.abs(tt - times[k])))
    hist = outlet_history(path, "bottom-outlet")
    x, z = bed_profile(path, float(times[k]))
    x0, z0 = bed_profile(path, 0.0)
    return {"t": float(times[k]), "t_last": float(times[-1]), "status": attrs.get("status", "running"),
            "steps": int(attrs.get("steps", 0)), "wall": float(attrs.get("wall_seconds", np.nan)),
            "n": len(first["mass"]), "water": water[j] / per_width, "sediment": sed[j] / per_width,
            "volume": hist["volume"][j] / per_width, "balance": mass_balance_error(hist),
            "x": x, "z": z, "x0": x0, "z0": z0, "first": first, "frame": frame}


def origins(r, buffer_start):
    """Drained sediment grains by where they started: the reservoir (x < L), a duct
    (L < x < buffer_start), the outlet buffer (x > buffer_start)."""
    f0, f = r["first"], r["frame"]
    start = dict(zip(f0["id"].tolist(), f0["points"][:, 0].tolist()))
    gone = (f["phase"] == 1) & (f["state"] == DRAINED)
    xs = np.array([start[i] for i in f["id"][gone].tolist()])
    out = {"reservoir": int(np.sum(xs < L)), "duct": int(np.sum((xs > L) & (xs < buffer_start))),
           "outlet buffer": int(np.sum(xs > buffer_start))}
    if buffer_start <= L:
        del out["duct"]
    return out


def berm(r):
    """Past the intake: the columns wholly in the duct (x - 2h/2 >= L; the column
    0.400-0.425 m holds the reservoir's last lattice column and the duct's first) whose top
    bed grain is above the duct floor, from the intake on without a gap; their extent,
    mean level and slope."""
    x, z = r["x"], r["z"]
    past = np.flatnonzero(x - WIDTH / 2 >= L - 1e-9)
    keep = []
    for k in past:
        if z[k] <= FLOOR or (keep and x[k] - x[keep[-1]] > 1.5 * WIDTH):   # floor bare, or a column without bed
            break
        keep.append(k)
    if len(keep) < 2:
        return None
    xs, zs = x[keep], z[keep]
    slope = np.polyfit(xs, zs, 1)[0]
    half = xs < 0.5 * (L + DUCT_END)          # the duct's upstream half, away from its exit
    slope_up = np.polyfit(xs[half], zs[half], 1)[0] if half.sum() >= 2 else np.nan
    return {"slope_up_deg": float(np.degrees(np.arctan(slope_up))),"from": float(xs[0] - WIDTH / 2), "to": float(xs[-1] + WIDTH / 2), "columns": len(keep),
            "mean": float(zs.mean()), "min": float(zs.min()), "max": float(zs.max()),
            "slope_deg": float(np.degrees(np.arctan(slope))), "x": xs, "z": zs}


def sediment_top(r, lower=-0.1):
    """(x, z) per 2h column (the interface columns' grid, from the domain's lower x) of the
    highest sediment grain not drained, in any state: eroded grains that are flagged but
    have hardly moved (750 Pa s) keep the bed's shape, where bed_profile (bed grains only)
    dips by two rows whenever the top grains are flagged eroded."""
    f = r["frame"]
    vertical = 1 if np.allclose(f["points"][:, 2], 0.0) else 2
    keep = (f["phase"] == 1) & (f["state"] != DRAINED) & (f["mass"] > 0)
    x, z = f["points"][keep, 0].astype(float), f["points"][keep, vertical].astype(float)
    k = np.floor((x - lower) / WIDTH).astype(int)
    cols = np.unique(k)
    return lower + (cols + 0.5) * WIDTH, np.array([z[k == c].max() for c in cols])


def surface(r):
    xs, zs = water_surface(r["frame"], width=WIDTH)
    inside = (xs > 0) & (xs < L)
    return xs[inside], zs[inside]


def report(old, duct, r3, command):
    lines = [f"# flushing-duct-2d against flushing-2d at t = {duct['t']:g} s", "",
             f"`{command}`", "",
             "| run | particles | last frame [s], status | steps | wall [min] | drained water / sediment "
             "[kg/m] | drained volume [m2/m] (q0 t) | mass balance |", "|---|---|---|---|---|---|---|---|"]
    for label, r in (("flushing-2d", old), ("flushing-duct-2d", duct), ("flushing-duct-3d (per m)", r3)):
        if r is None:
            continue
        lines.append(f"| {label} | {r['n']} | {r['t_last']:.4g}, {r['status']} | {r['steps']:,} | "
                     f"{r['wall'] / 60:.1f} | {r['water']:.2f} / {r['sediment']:.3f} (t = {r['t']:.3g}) | "
                     f"{r['volume']:.5f} ({Q0 * r['t']:.5f}) | {r['balance']:.1e} |")
    lines += ["", "Drained sediment grains by where they started:", ""]
    for label, r, start in (("flushing-2d", old, L), ("flushing-duct-2d", duct, DUCT_END),
                            ("flushing-duct-3d", r3, DUCT_END)):
        if r is not None:
            lines.append(f"* {label} (t = {r['t']:.3g} s): {origins(r, start)}")
    big, rms, n = difference(duct, old)
    res = lambda r: {"x": r["x"][r["x"] < L], "z": r["z"][r["x"] < L]}     # noqa: E731
    rbig, rrms, rn = difference(res(duct), res(old))
    lines += ["", f"Bed profile difference duct - old: {big:.2f} cm largest / {rms:.2f} cm rms over "
              f"{n} common columns; in the reservoir (x < {L} m): {rbig:.2f} / {rrms:.2f} cm ({rn} columns).", ""]
    xs, zs = sediment_top(duct)
    past = xs - WIDTH / 2 >= L - 1e-9
    lines.append(f"Top sediment grain in any state (eroded included, drained not) per column, duct run, "
                 f"x = {xs[past][0]:.4f}-{xs[past][-1]:.4f} m: " + " ".join(f"{v:.3f}" for v in zs[past])
                 + f"; least-squares slope {np.degrees(np.arctan(np.polyfit(xs[past], zs[past], 1)[0])):+.1f} deg.")
    b = berm(duct)
    if b is None:
        lines.append("Past the intake: fewer than two columns with bed above the duct floor (no berm).")
    else:
        lines.append(f"Past the intake (duct columns, x >= 0.425 m): bed above the duct floor from x = {b['from']:.4f} to "
                     f"{b['to']:.4f} m ({b['columns']} columns, {b['to'] - b['from']:.3f} m); top grain "
                     f"{b['min']:.3f}-{b['max']:.3f} m, mean {b['mean']:.3f} m (t = 0: 0.155 m); "
                     f"least-squares slope {b['slope_deg']:+.1f} deg ({b['slope_up_deg']:+.1f} deg over the duct's "
                     f"upstream half, x < {0.5 * (L + DUCT_END):.2f} m).")
    for label, r in (("flushing-2d", old), ("flushing-duct-2d", duct)):
        xs, zs = surface(r)
        lines.append(f"Water surface {label} (top water particle per {WIDTH} m bin, x < {L} m): "
                     f"{zs.min():.3f}-{zs.max():.3f} m, mean {zs.mean():.3f} m "
                     f"(t = 0 plus level drop q0 t / L: {0.795 - Q0 * r['t'] / L:.3f} m).")
    lines += ["", "| x [m] | t = 0 | flushing-2d | flushing-duct-2d |"
              + (f" flushing-duct-3d (t = {r3['t']:.3g} s) |" if r3 else ""),
              "|---|---|---|---|" + ("---|" if r3 else "")]
    for k, x in enumerate(duct["x"]):
        cells = [f"{duct['z0'][np.argmin(np.abs(duct['x0'] - x))]:.3f}"]
        for r in (old, duct) + ((r3,) if r3 else ()):
            j = np.flatnonzero(np.isclose(r["x"], x))
            cells.append(f"{r['z'][j[0]]:.3f}" if len(j) else "-")
        if x > 0.2:
            lines.append(f"| {x:.4f} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(old, duct, r3, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(9, 8.5), gridspec_kw={"height_ratios": [1.3, 1]})
    from sphkit.scene import load_scene
    walls_duct = np.asarray(load_scene("flushing-duct-2d").walls.polyline)   # as the scene has them
    for ax in axes:
        ax.plot(*walls_duct.T, color="k", lw=1.5, label="flushing-duct-2d walls")
        ax.plot([0.41, 0.41], [0.10, 0.20], color="0.6", lw=1, ls="--", label="intake (flushing-2d's opening)")
        ax.step(duct["x0"], duct["z0"], where="mid", color="0.5", lw=1, label="bed, t = 0")
        ax.step(old["x"], old["z"], where="mid", color="C3", lw=2, label=f"flushing-2d bed, t = {old['t']:.3g} s")
        ax.step(duct["x"], duct["z"], where="mid", color="C0", lw=2, label=f"flushing-duct-2d bed, t = {duct['t']:.3g} s")
        if r3 is not None:
            ax.step(r3["x"], r3["z"], where="mid", color="C2", lw=1.5,
                    label=f"flushing-duct-3d bed (y-mean), t = {r3['t']:.3g} s")
        ax.step(*sediment_top(duct), where="mid", color="C0", lw=1, ls="--",
                label="flushing-duct-2d top sediment grain, any state (eroded included)")
        for r, c, label in ((old, "C3", "flushing-2d"), (duct, "C0", "flushing-duct-2d")):
            xs, zs = surface(r)
            ax.plot(xs, zs, color=c, ls=":", lw=1.5, label=f"{label} water surface")
        ax.axvspan(0.61, 0.64, 0.0, 1.0, color="C2", alpha=0.15, label="outlet buffer (duct)")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
    f = duct["frame"]
    alive = f["mass"] > 0
    dots = []
    for phase, state_sel, c, label in ((0, None, "#9ecae1", "water"), (1, "bed", "#a6761d", "bed grains"),
                                       (1, "moving", "#e7298a", "eroded grains")):
        sel = alive & (f["phase"] == phase)
        if state_sel == "bed":
            sel &= f["state"] <= 1
        elif state_sel == "moving":
            sel &= f["state"] == 2
        pts = axes[1].scatter(f["points"][sel, 0], f["points"][sel, 1], s=6, c=c, zorder=0)
        dots.append((pts, f"duct run: {label}"))
    axes[0].set_xlim(-0.01, 0.66)
    axes[0].set_ylim(0.0, 0.85)
    axes[0].set_title("Sediment flushing: bed profile and water surface, with and without the outlet duct")
    axes[0].legend(fontsize=7, loc="upper right", ncol=2)
    axes[1].set_xlim(0.2, 0.66)
    axes[1].set_ylim(0.0, 0.22)
    axes[1].set_aspect("equal")
    axes[1].set_title(f"intake and duct, particles of flushing-duct-2d at t = {duct['t']:.3g} s", fontsize=9)
    axes[1].legend([d for d, _ in dots], [t for _, t in dots], fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duct", required=True, help="flushing-duct-2d result folder")
    ap.add_argument("--old", required=True, help="flushing-2d result folder")
    ap.add_argument("--run3d", default="", help="flushing-duct-3d result folder (the last frame is used)")
    ap.add_argument("--t", type=float, default=11.0, help="time of the comparison [s]")
    ap.add_argument("--name", default="FLUSHING_DUCT",
                    help="report name: NAME.md and NAME_profile.png in benchmarks/results (lower case)")
    args = ap.parse_args(argv)
    duct, old = run_numbers(args.duct, args.t), run_numbers(args.old, args.t)
    r3 = run_numbers(args.run3d, 1e9, per_width=THICKNESS) if args.run3d else None
    command = "python benchmarks/flushing_duct.py " + " ".join(argv if argv is not None else sys.argv[1:])
    text = report(old, duct, r3, command)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"{args.name}.md").write_text(text)
    plot(old, duct, r3, RESULTS / f"{args.name.lower()}_profile.png")
    print(text)


if __name__ == "__main__":
    main()
