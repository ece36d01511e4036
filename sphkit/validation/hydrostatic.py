"""Water at rest in a tank: pressure against rho0 g (H - y), spurious motion, wall crossing.

    p_exact(y) = rho0 |g| (H - y)                                    [Pa]
Errors are reported relative to the bottom pressure rho0 |g| H.
"""
from __future__ import annotations

import numpy as np

from ..io import open_run


def frame_errors(frame: dict, *, rho0: float, g: float, H: float, phase: int = 0) -> dict:
    fl = frame["phase"] == phase
    y = frame["points"][fl, 1].astype(float)
    p = frame["pressure"][fl].astype(float)
    v = frame["velocity"][fl].astype(float)
    m = frame["mass"][fl].astype(float)
    scale = rho0 * g * H
    err = (p - rho0 * g * (H - y)) / scale
    deep = y < 0.8 * H                 # away from the free surface
    return {"rms": float(np.sqrt(np.mean(err**2))), "max": float(np.max(np.abs(err))),
            "rms_deep": float(np.sqrt(np.mean(err[deep] ** 2))),
            "kinetic": float(0.5 * np.sum(m * np.sum(v**2, axis=1))),
            "vmax": float(np.max(np.linalg.norm(v, axis=1)))}


def history(run_path, *, rho0: float, g: float, H: float) -> dict[str, np.ndarray]:
    """Per frame: time, rms/max pressure error, kinetic energy [J/m in 2D], max speed."""
    rows = []
    with open_run(run_path) as run:
        times = run.times
        for k in range(run.n_frames):
            rows.append(frame_errors(run.frame(k), rho0=rho0, g=g, H=H))
    out = {"time": np.asarray(times)}
    for key in rows[0]:
        out[key] = np.array([r[key] for r in rows])
    return out


def profile(frame: dict, *, rho0: float, g: float, H: float, bins: int = 10, phase: int = 0):
    """Mean and rms pressure error in horizontal slices: (y_mid, mean, rms)."""
    fl = frame["phase"] == phase
    y = frame["points"][fl, 1].astype(float)
    err = (frame["pressure"][fl] - rho0 * g * (H - y)) / (rho0 * g * H)
    edges = np.linspace(0.0, H, bins + 1)
    k = np.clip(np.digitize(y, edges) - 1, 0, bins - 1)
    mean = np.array([err[k == b].mean() if np.any(k == b) else np.nan for b in range(bins)])
    rms = np.array([np.sqrt((err[k == b] ** 2).mean()) if np.any(k == b) else np.nan for b in range(bins)])
    return 0.5 * (edges[1:] + edges[:-1]), mean, rms
