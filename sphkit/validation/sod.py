"""Sod (1978) shock tube against the exact Riemann solution (Toro 2009, ch. 4).

Metric: L1 errors of rho, u, p over the window 0 <= x <= 1 at t = 0.2, i.e. the mean over
the particles in the window of |q_sph(x_i) - q_exact(x_i)| (particles sample the window
with their own, density-dependent, spacing).
"""
from __future__ import annotations

import numpy as np

from ..io import open_run
from .riemann import sample

LEFT, RIGHT, GAMMA, X0 = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4, 0.5


def l1_errors(frame: dict, t: float, window=(0.0, 1.0)) -> dict[str, float]:
    x = frame["points"][:, 0].astype(float)
    keep = (x >= window[0]) & (x <= window[1])
    rho_e, u_e, p_e = sample(LEFT, RIGHT, GAMMA, x[keep], t, X0)
    return {"rho": float(np.mean(np.abs(frame["density"][keep] - rho_e))),
            "u": float(np.mean(np.abs(frame["velocity"][keep, 0] - u_e))),
            "p": float(np.mean(np.abs(frame["pressure"][keep] - p_e))),
            "particles_in_window": int(keep.sum())}


def run_errors(run_path) -> dict[str, float]:
    with open_run(run_path) as run:
        return l1_errors(run.frame(-1), float(run.times[-1]))
