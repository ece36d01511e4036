"""flushing-2d at the opening of the right wall: where the pressure spikes are, and the 9 s field.

    python benchmarks/flushing_opening.py RUN:LABEL [RUN:LABEL ...] [--t-plot 9] [--out DIR]

For every frame of each run: the pressure extremes over the particles not drained, split
into classes, each with the particle (id, grain state, position):

* ``buffer``: past the opening (x > 0.41 m), the outlet's buffer;
* ``opening``: the reservoir within a kernel support (0.025 m) of the opening's section
  (x > 0.385 m, 0.075 < z < 0.225 m), bed grains excluded;
* ``wall bed``: bed grains (hidden or exposed) in the last reservoir column beside the
  right wall (0.40 < x < 0.41 m), whose pressure is eq. 13's;
* ``rest``: everything else,

and the 1st / 99th percentiles of all. Then, per run, the pressure along the opening: in
the reservoir strip 0.39 < x < 0.41 m, the largest |p - p_h| of bins dz = 0.01 m over
0.10 < z < 0.20 m, p_h the median pressure of the bin over the run (the level's fall,
~2 kPa in 11 s, adds at most ~1 kPa), and a PNG of the pressure at t-plot with the colour
range from the 0.5th to the 99.5th percentile (the spikes are a few dozen of ~2600
particles; the 99th percentile already cuts off the bottom of the bed), so that the bed's
lithostatic gradient and the water's hydrostatic one show (``flushing_pressure_9s.png``
in --out).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from sphkit.io import open_run  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"
X_WALL, Z_LO, Z_HI, R = 0.41, 0.10, 0.20, 0.025
DRAINED, HIDDEN, EXPOSED = 3, 0, 1


def classes(x, st):
    bed = (st == HIDDEN) | (st == EXPOSED)
    buffer = x[:, 0] > X_WALL
    opening = (~buffer & ~bed & (x[:, 0] > X_WALL - R) & (x[:, 1] > Z_LO - R) & (x[:, 1] < Z_HI + R))
    wall_bed = bed & ~buffer & (x[:, 0] > X_WALL - 0.01)
    rest = ~(buffer | opening | wall_bed)
    return {"buffer": buffer, "opening": opening, "wall bed": wall_bed, "rest": rest}


def frames(path):
    with open_run(path) as run:
        for k in range(run.n_frames):
            f = run.frame(k)
            live = f["state"] != DRAINED
            yield run.times[k], {key: np.asarray(v)[live] for key, v in f.items()}


def _who(f, i):
    x = f["points"][i]
    return (f"{f['pressure'][i] / 1e3:+.0f} (id {f['id'][i]}, state {f['state'][i]}, "
            f"x {x[0]:.3f} z {x[1]:.3f})")


def spike_table(path, label):
    lines = [f"### {label}: pressure extremes [kPa] by class", "",
             "| t [s] | buffer min / max | opening min / max | wall bed min / max | rest min / max | p1 / p99 |",
             "|---|---|---|---|---|---|"]
    strip = []
    for t, f in frames(path):
        x, p, st = f["points"], f["pressure"], f["state"]
        row = [f"{t:.1f}"]
        for name, mask in classes(x, st).items():
            idx = np.flatnonzero(mask)
            if len(idx) == 0:
                row.append("-")
                continue
            lo, hi = idx[np.argmin(p[idx])], idx[np.argmax(p[idx])]
            row.append(f"{_who(f, lo)} / {_who(f, hi)}")
        q = np.percentile(p, [1, 99]) / 1e3
        row.append(f"{q[0]:.1f} / {q[1]:.1f}")
        lines.append("| " + " | ".join(row) + " |")
        sel = (x[:, 0] > X_WALL - 0.02) & (x[:, 0] < X_WALL) & (x[:, 1] > Z_LO) & (x[:, 1] < Z_HI)
        strip.append((t, np.floor((x[sel, 1] - Z_LO) / 0.01).astype(int), p[sel]))
    # along the opening: |p - median of the bin over the run|
    bins = {b: np.median(np.concatenate([p[k == b] for _, k, p in strip[1:]] or [np.zeros(1)]))
            for b in range(10)}
    lines += ["", f"{label}: along the opening (0.39 < x < 0.41 m, 0.10 < z < 0.20 m), "
              "largest |p - p_h| [kPa] per frame (p_h: the bin's median over the run): "
              + ", ".join(f"{t:.1f} s {max((abs(pp - bins[b]) for b, pp in zip(k, p)), default=0) / 1e3:.1f}"
                          for t, k, p in strip[1:]), ""]
    return lines


def plot(runs, t_plot, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 6), squeeze=False)
    for ax, (path, label) in zip(axes[0], runs):
        with open_run(path) as run:
            k = int(np.argmin(np.abs(run.times - t_plot)))
            f, t = run.frame(k), run.times[k]
        keep = (f["state"] != DRAINED) & (f["mass"] > 0)
        x, p = f["points"][keep], f["pressure"][keep] / 1e3
        lo, hi = np.percentile(p, [0.5, 99.5])
        sc = ax.scatter(x[:, 0], x[:, 1], c=p, s=5, cmap="viridis", vmin=lo, vmax=hi)
        fig.colorbar(sc, ax=ax, label=f"pressure [kPa], 0.5-99.5 % ({lo:.1f} to {hi:.1f}); "
                                       f"all {p.min():.0f} to {p.max():.0f}")
        ax.set_aspect("equal")
        ax.set_xlim(-0.01, 0.45)
        ax.set_ylim(-0.01, 0.7)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_title(f"{label}, t = {t:.3g} s", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "flushing_pressure_9s.png", dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="RUN:LABEL (result folder or run file)")
    ap.add_argument("--t-plot", type=float, default=9.0, help="time of the pressure plot [s]")
    ap.add_argument("--out", default=str(RESULTS), help="folder of the PNG")
    ap.add_argument("--no-table", action="store_true")
    a = ap.parse_args(argv)
    runs = []
    for spec in a.runs:
        path, _, label = spec.partition(":")
        path = Path(path)
        runs.append((path / "run.vtkhdf" if path.is_dir() else path, label or path.name))
    if not a.no_table:
        for path, label in runs:
            print("\n".join(spike_table(path, label)))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    plot(runs, a.t_plot, out)
    print(f"wrote {out / 'flushing_pressure_9s.png'}")


if __name__ == "__main__":
    main()
