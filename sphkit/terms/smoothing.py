"""Pressure smoothing (Manenti et al. eq. 7, as implemented in the authors' SPHERA code).

    dp_i  = sum_j V_j W_ij (p_j - p_i),        S_i = V_i W(0) + sum_j V_j W_ij
    p_i  <- p_i + theta_p (c0 dt / h) [ dp_i + (p_ref - p_i)(1 - S_i) ]          [Pa]

then rho_i follows from the phase's equation of state. V_j = m_j/rho_j [m^3]. The last
term pulls particles with an incomplete kernel support (free surface) toward p_ref.
The paper uses theta_p = 0.2. dt is the previous time step [s].
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from .base import Term


@njit(inline="always")
def _smoothing_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j):
    vw = m_j / rho_j * w
    return vw, vw * (p_j - p_i)


@njit(inline="always")
def _smoothing_particle(P, sw_i, sp_i, m_i, rho_i, p_i):
    """P = (theta_p c0 dt / h, p_ref, W(0)); returns the smoothed p_i."""
    s = sw_i + m_i / rho_i * P[2]
    return p_i + P[0] * (sp_i + (P[1] - p_i) * (1.0 - s))


@dataclass(frozen=True, kw_only=True)
class PressureSmoothingSum(Term):
    """Gather part of pressure smoothing (no parameters)."""

    name = "pressure smoothing (sums)"
    reads = ("m", "rho", "p")
    writes = ("sw", "sp")
    body = _smoothing_pair
    equation = "dp_i = sum_j V_j W_ij (p_j - p_i),  S_i = sum_j V_j W_ij"
    reference = "Manenti et al. eq. 7"


@dataclass(frozen=True, kw_only=True)
class PressureSmoothing(Term):
    """Update part; theta_p dimensionless, c0 [m/s], h [m], p_ref [Pa], w0 = W(0) [1/m^D]."""

    theta_p: float
    c0: float
    h: float
    w0: float
    p_ref: float = 0.0
    name = "pressure smoothing"
    kind = "particle"
    mode = "set"
    reads = ("sw", "sp", "m", "rho", "p")
    writes = ("p",)
    body = _smoothing_particle
    equation = "p_i <- p_i + theta_p (c0 dt/h) [dp_i + (p_ref - p_i)(1 - S_i)]; rho_i from the EOS"
    reference = "Manenti et al. eq. 7; SPHERA"

    def __post_init__(self):
        if not 0.0 < self.theta_p <= 1.0:
            raise ValueError(f"pressure_smoothing: theta_p must be in (0, 1], got {self.theta_p}")

    def params_at(self, dt: float) -> tuple[float, float, float]:
        return (self.theta_p * self.c0 * dt / self.h, float(self.p_ref), float(self.w0))

    def describe(self):
        return f"{super().describe()} with theta_p = {self.theta_p:g}"
