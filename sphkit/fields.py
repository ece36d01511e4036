"""Particle fields and rates: the two containers that cross into numba.

Contract: one fixed pair of named tuples of arrays, so that every generated loop sees the
same types (and numba's on-disk cache stays valid). A field a plan does not use is
allocated with length zero, so absent physics costs no memory and no bandwidth.

Particles are stored fluid phases first (each phase a contiguous index range), then walls.
Vectors are (N, D) arrays, never separate x/y/z arrays. SI units throughout.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Fields(NamedTuple):
    """State read by the rate loops (per particle)."""

    x: np.ndarray      # position [m], (N, D)
    v: np.ndarray      # velocity [m/s], (N, D); walls: the wall's own velocity
    m: np.ndarray      # mass [kg]
    rho: np.ndarray    # density [kg/m3]
    p: np.ndarray      # pressure [Pa]
    c: np.ndarray      # sound speed [m/s]
    phase: np.ndarray  # phase index (int32)
    e: np.ndarray      # specific internal energy [J/kg]             (gas only)
    mu: np.ndarray     # dynamic viscosity [Pa s]                     (viscous only)
    vw: np.ndarray     # walls: extrapolated no-slip velocity [m/s]   (viscous + dummy walls)


class Rates(NamedTuple):
    """Accumulators written by the loops (gather: row i written only by particle i)."""

    drho: np.ndarray   # d rho/dt [kg/m3/s]
    dv: np.ndarray     # dv/dt [m/s2], (N, D)
    de: np.ndarray     # de/dt [W/kg]                          (gas only)
    xsph: np.ndarray   # XSPH velocity correction [m/s], (N, D) (XSPH only)
    sw: np.ndarray     # kernel sum  sum_j V_j W_ij [-]        (smoothing, walls, SA wall pressure)
    sp: np.ndarray     # sum_j V_j W_ij (p_j - p_i) [Pa]       (pressure smoothing)
    swp: np.ndarray    # sum W p [Pa]: dummy walls' extrapolation; fluid: semi-analytic wall pressure
    swr: np.ndarray    # walls: sum_f W rho_f (x_w - x_f) [kg/m2], (N, D)
    swv: np.ndarray    # walls: sum_f W v_f [m/s], (N, D)
    om: np.ndarray     # semi-analytic walls: the wall's share Omega_i of the support [-]


FIELD_SHAPES = {  # name -> vector?   (used by allocate)
    "x": True, "v": True, "m": False, "rho": False, "p": False, "c": False,
    "phase": False, "e": False, "mu": False, "vw": True,
}
RATE_SHAPES = {
    "drho": False, "dv": True, "de": False, "xsph": True, "sw": False,
    "sp": False, "swp": False, "swr": True, "swv": True, "om": False,
}
ALWAYS = ("x", "v", "m", "rho", "p", "c", "phase", "drho", "dv")


def _alloc(shapes, used, n, dim):
    out = {}
    for name, vector in shapes.items():
        k = n if name in used else 0
        dtype = np.int32 if name == "phase" else np.float64
        out[name] = np.zeros((k, dim) if vector else (k,), dtype=dtype)
    return out


def allocate(used: set[str], n: int, dim: int) -> tuple[Fields, Rates]:
    """Allocate the fields named in ``used`` (plus the always-present ones) for n particles."""
    used = set(used) | set(ALWAYS)
    unknown = used - set(FIELD_SHAPES) - set(RATE_SHAPES)
    if unknown:
        raise KeyError(f"unknown fields {sorted(unknown)}")
    return (Fields(**_alloc(FIELD_SHAPES, used, n, dim)),
            Rates(**_alloc(RATE_SHAPES, used, n, dim)))
