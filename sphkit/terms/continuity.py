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
    key = "continuity"

    @classmethod
    def declare(cls, pair, options):
        """Within a phase and against wall particles, but not in a phase with adaptive h
        (nor grad-h: there rho is the summation density)."""
        return None if pair.across or _adaptive(pair) else cls()


@njit(inline="always")
def _continuity_volume_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, v_i, v_j):
    return rho_i * m_j / rho_j * dot(sub(v_i, v_j), dx) * dw / r


@dataclass(frozen=True, kw_only=True)
class ContinuityVolume(Term):
    """Volume-weighted continuity for pairs across an interface between two phases of
    different density (Colagrossi & Landrini 2003, J. Comput. Phys. 191:448-475, eq. 2.5):

        d rho_i/dt = rho_i sum_j (m_j / rho_j) (v_i - v_j) . grad_i W_ij     [kg/m3/s]

    Each neighbour contributes through its volume, not its mass, so a heavy neighbour does
    not drive the density of a light particle negative (in Sod's tube the mass form of
    eq. 5 takes the first low-density particle to rho < 0 within a few steps)."""

    name = "continuity (volume form, across phases)"
    reads = ("m", "rho", "v")
    writes = ("drho",)
    body = _continuity_volume_pair
    equation = "d rho_i/dt = rho_i sum_j (m_j/rho_j) (v_i - v_j) . grad_i W_ij"
    reference = "Colagrossi & Landrini 2003 eq. 2.5"
    key = "continuity-volume"

    @classmethod
    def declare(cls, pair, options):
        """Across an interface between two phases, and within a phase with adaptive h
        (sphkit.smoothing_length): there h_i follows rho_i, and this form's relative rate
        d ln rho_i/dt = -div v does not depend on the neighbours' density, so a particle
        at a rarefied edge (a blast's centre, a gas front) is not driven to rho <= 0 by
        denser neighbours as it is by the mass form."""
        if pair.grad_h:
            return None
        return cls() if pair.across or _adaptive(pair) else None


def _adaptive(pair) -> bool:
    return pair.adaptive and getattr(pair.a, "adaptive", False)
