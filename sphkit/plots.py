"""Plots of run results (matplotlib, Agg backend): gauge time series."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .io import open_run


def plot_gauges(run_path, out_png, *, quantity: str = "pressure", time_unit: float = 1e-3,
                unit_label: str = "ms") -> dict[str, tuple[float, float]]:
    """Draw ``quantity`` against time at every gauge of a run into ``out_png``, each peak
    labelled; returns {gauge: (time of peak [s], peak value)}."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open_run(run_path) as run:
        gauges = run.gauges()
        units = run.units
    if not gauges:
        raise ValueError(f"{run_path}: the run has no gauges")
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    peaks = {}
    for name, g in gauges.items():
        t, y = np.asarray(g["time"]), np.asarray(g[quantity], dtype=float)
        line, = ax.plot(t / time_unit, y, label=name)
        if np.isfinite(y).any():
            k = int(np.nanargmax(y))
            peaks[name] = (float(t[k]), float(y[k]))
            ax.annotate(f"{y[k]:.3g}", (t[k] / time_unit, y[k]), textcoords="offset points",
                        xytext=(4, 4), color=line.get_color(), fontsize=8)
            ax.plot([t[k] / time_unit], [y[k]], "o", color=line.get_color(), ms=4)
    ax.set_xlabel(f"time [{unit_label}]")
    ax.set_ylabel(f"{quantity} [{units.get(quantity, '')}]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    Path(out_png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png)
    plt.close(fig)
    return peaks
