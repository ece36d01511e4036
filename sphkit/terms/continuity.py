"""Continuity equation (Manenti et al., eq. 5; Monaghan 1992, eq. 2.13).

    d rho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij          [kg/m3/s]

Walls take part through their own velocity (zero for fixed walls).
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from ..vec import dot, sub
from .base import Term


@njit(inline="always")
def _continuity_pair(dx, r, w, dw, P, m_i, m_j, v_i, v_j):
    return m_j * dot(sub(v_i, v_j), dx) * dw / r


@dataclass(frozen=True, kw_only=True)
class Continuity(Term):
    """Density rate from the velocity divergence (no parameters)."""

    name = "continuity"
    reads = ("m", "v")
    writes = ("drho",)
    body = _continuity_pair
    equation = "d rho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij"
    reference = "Manenti et al. eq. 5; Monaghan 1992"
