"""Dam break (collapse of a water column): surge front against Martin & Moyce (1952) and
Koshizuka & Oka (1996).

Non-dimensional front Z = x_front / a against T = t sqrt(2 g / a), a = initial column width.
Front definition (documented choice): the largest x among water particles in the bottom
layer y < 0.1 a, plus dx/2 (a particle stands for a cell of width dx). Only particles
near the floor count, so droplets thrown up by the splash do not.
"""
from __future__ import annotations

import numpy as np

from ..io import open_run
from ..scene.load import data_dir


def reference_curves() -> dict[str, np.ndarray]:
    """{label: (n, 2) array of (T, Z)} for every reference series."""
    ref = data_dir() / "reference"
    out = {}
    mm = np.loadtxt(ref / "martin_moyce_1952.csv", delimiter=",", comments="#", skiprows=3)
    for a in np.unique(mm[:, 0]):
        out[f"Martin & Moyce 1952, a = {a:g} m"] = mm[mm[:, 0] == a][:, 1:]
    ko = np.loadtxt(ref / "koshizuka_oka_1996.csv", delimiter=",", comments="#", skiprows=3)
    out["Koshizuka & Oka 1996"] = ko
    return out


def front_history(run_path, *, a: float, dx: float, g: float = 9.81, phase: int = 0):
    """(T, Z) of the surge front in every frame of a run."""
    T, Z = [], []
    with open_run(run_path) as run:
        for k in range(run.n_frames):
            f = run.frame(k)
            mine = (f["phase"] == phase) & (f["points"][:, 1] < 0.1 * a)
            if not mine.any():
                continue
            T.append(run.times[k] * np.sqrt(2 * g / a))
            Z.append((f["points"][mine, 0].max() + 0.5 * dx) / a)
    return np.array(T), np.array(Z)


def front_error(T, Z, reference: np.ndarray, *, z_max: float) -> dict[str, float]:
    """Error of the simulated front against one reference series, at the reference times
    inside the simulated range and before the front reaches ``z_max`` (the far wall)."""
    ref = reference[(reference[:, 0] >= T.min()) & (reference[:, 0] <= T.max())
                    & (reference[:, 1] < z_max)]
    if len(ref) == 0:
        return {"n": 0, "mean_abs": np.nan, "max_abs": np.nan, "mean_rel": np.nan}
    z_sph = np.interp(ref[:, 0], T, Z)
    d = z_sph - ref[:, 1]
    return {"n": int(len(ref)), "mean_abs": float(np.mean(np.abs(d))),
            "max_abs": float(np.max(np.abs(d))), "mean_rel": float(np.mean(np.abs(d) / ref[:, 1])),
            "bias": float(np.mean(d))}
