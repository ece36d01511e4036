"""Particle fields and rates: the two containers that cross into numba.

Contract: one fixed pair of named tuples of arrays, so that every generated loop sees the
same types (and numba's on-disk cache stays valid). A field a plan does not use is
allocated with length zero, so absent physics costs no memory and no bandwidth.

Particles are stored fluid phases first (each phase a contiguous index range), then walls.
Vectors are (N, D) arrays, never separate x/y/z arrays; tensors (N, D, D) arrays. The
generated loops read a vector as a D-tuple and a tensor as the D*D-tuple of its entries
in row-major order (sphkit.vec.matvec).
SI units throughout.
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
    h: np.ndarray      # smoothing length [m]                         (plans with adaptive h)
    alpha: np.ndarray  # artificial-viscosity alpha_i [-]             (viscosity switch only)
    omega: np.ndarray  # grad-h correction Omega_i [-]                (grad-h plans only)


class Rates(NamedTuple):
    """Accumulators and per-evaluation quantities written by the loops (gather: row i
    written only by particle i). The semi-analytic wall integrals (om ... drift) are
    written by the wall runtime (sphkit.boundaries.sa_rows) and read by the generated wall
    terms (sphkit.boundaries.sa_terms); V' is the part of the support beyond the wall."""

    drho: np.ndarray   # d rho/dt [kg/m3/s]
    dv: np.ndarray     # dv/dt [m/s2], (N, D)
    de: np.ndarray     # de/dt [W/kg]                          (gas only)
    xsph: np.ndarray   # XSPH velocity correction [m/s], (N, D) (XSPH only)
    sw: np.ndarray     # kernel sum  sum_j V_j W_ij [-]        (smoothing, walls, SA wall pressure)
    sp: np.ndarray     # sum_j V_j W_ij (p_j - p_i) [Pa]       (pressure smoothing)
    swp: np.ndarray    # sum W p [Pa]: dummy walls' extrapolation; fluid: semi-analytic wall pressure
    swr: np.ndarray    # walls: sum_f W rho_f (x_w - x_f) [kg/m2], (N, D)
    swv: np.ndarray    # walls: sum_f W v_f [m/s], (N, D)
    om: np.ndarray     # semi-analytic walls: Omega_i = int_V' W, the wall's share of the support [-]
    G: np.ndarray      # int_V' grad W [1/m], (N, D)
    M: np.ndarray      # int_V' (x - x_i) (x) grad W [-], (N, D, D)
    L: np.ndarray      # int_V' W'/r [1/m2]
    TL: np.ndarray     # sum_e L_e n_e n_e^T [1/m2], (N, D, D)
    TLn: np.ndarray    # sum_e L_n,e n_e n_e^T [1/m2], (N, D, D)
    zeta: np.ndarray   # signed distance to the nearest element [m] (inf: none within the support)
    uw: np.ndarray     # velocity of the nearest element [m/s], (N, D)
    KB: np.ndarray     # sum_e K3_e min(u_n,e, 0)^2 n_e [1/(m s2)], (N, D)
    KG: np.ndarray     # sum_e K3_e |min(u_n,e, 0)| [1/(m2 s)]
    nz: np.ndarray     # grad zeta, unit, into the fluid [-], (N, D)
    drift: np.ndarray  # x_i - x_i at the previous evaluation [m], (N, D)
    rsum: np.ndarray   # grad-h: sum_j m_j W(r_ij, h_i) over the neighbours [kg/m3]
    hsum: np.ndarray   # grad-h: sum_j m_j dW(r_ij, h_i)/dh_i over the neighbours [kg/m4]


SCALAR, VECTOR, TENSOR = 0, 1, 2
FIELD_SHAPES = {  # name -> rank: 0 scalar (N,), 1 vector (N, D), 2 tensor (N, D, D)
    "x": VECTOR, "v": VECTOR, "m": SCALAR, "rho": SCALAR, "p": SCALAR, "c": SCALAR,
    "phase": SCALAR, "e": SCALAR, "mu": SCALAR, "vw": VECTOR,
    "h": SCALAR, "alpha": SCALAR, "omega": SCALAR,
}
RATE_SHAPES = {
    "drho": SCALAR, "dv": VECTOR, "de": SCALAR, "xsph": VECTOR, "sw": SCALAR,
    "sp": SCALAR, "swp": SCALAR, "swr": VECTOR, "swv": VECTOR, "om": SCALAR,
    "G": VECTOR, "M": TENSOR, "L": SCALAR, "TL": TENSOR, "TLn": TENSOR, "zeta": SCALAR,
    "uw": VECTOR, "KB": VECTOR, "KG": SCALAR, "nz": VECTOR, "drift": VECTOR,
    "rsum": SCALAR, "hsum": SCALAR,
}
ALWAYS = ("x", "v", "m", "rho", "p", "c", "phase", "drho", "dv")


def _alloc(shapes, used, n, dim):
    out = {}
    for name, rank in shapes.items():
        k = n if name in used else 0
        dtype = np.int32 if name == "phase" else np.float64
        out[name] = np.zeros((k,) + (dim,) * int(rank), dtype=dtype)
    return out


def allocate(used: set[str], n: int, dim: int) -> tuple[Fields, Rates]:
    """Allocate the fields named in ``used`` (plus the always-present ones) for n particles."""
    used = set(used) | set(ALWAYS)
    unknown = used - set(FIELD_SHAPES) - set(RATE_SHAPES)
    if unknown:
        raise KeyError(f"unknown fields {sorted(unknown)}")
    return (Fields(**_alloc(FIELD_SHAPES, used, n, dim)),
            Rates(**_alloc(RATE_SHAPES, used, n, dim)))
