"""Pressure gradient and Monaghan artificial viscosity (Manenti et al., eq. 6).

    dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij        [m/s2]

    Pi_ij = (-alpha cbar_ij mu_ij + beta mu_ij^2) / rhobar_ij   if v_ij . x_ij < 0, else 0
    mu_ij = h v_ij . x_ij / (r_ij^2 + eta^2),  eta^2 = 0.01 h^2
(Monaghan 1992, eq. 4.2). With per-particle smoothing lengths h is h_ij = (h_i + h_j)/2
(:class:`ArtificialViscosityAdaptive`; Monaghan 1992 sec. 4). The symmetric form conserves linear momentum exactly
(pairwise antisymmetric forces), which the tests check to round-off.
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from ..vec import dot, scale, sub
from .base import Term


@njit(inline="always")
def _pressure_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j):
    return scale(-m_j * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)) * dw / r, dx)


@njit(inline="always")
def _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, alpha, beta, h):
    """Pi_ij of Monaghan (1992), vr = v_ij . x_ij; zero for receding pairs (vr >= 0).

    mu_ij = h min(vr, 0) / (r^2 + 0.01 h^2) is zero for those, and so is Pi_ij: written
    without a branch, the pair loops vectorise over a row's neighbours (LLVM does not
    if-convert an early return that skips divisions)."""
    mu = h * min(vr, 0.0) / (r * r + 0.01 * h * h)
    return (-alpha * 0.5 * (c_i + c_j) * mu + beta * mu * mu) / (0.5 * (rho_i + rho_j))


@njit(inline="always")
def _artificial_viscosity_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, v_i, v_j, c_i, c_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], P[2])
    return scale(-m_j * pi_ij * dw / r, dx)


@njit(inline="always")
def _artificial_viscosity_pair_h(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, v_i, v_j, c_i, c_j, h_i, h_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], 0.5 * (h_i + h_j))
    return scale(-m_j * pi_ij * dw / r, dx)


@dataclass(frozen=True, kw_only=True)
class PressureGradient(Term):
    """Symmetric SPH pressure gradient (no parameters)."""

    name = "pressure gradient"
    reads = ("m", "rho", "p")
    writes = ("dv",)
    body = _pressure_pair
    equation = "dv_i/dt = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij"
    reference = "Manenti et al. eq. 6"
    key = "pressure-gradient"

    @classmethod
    def declare(cls, pair, options):
        """Every pair but one across a water-sediment interface; grad-h pairs take the
        grad-h form (:class:`~sphkit.terms.grad_h.PressureGradientGradH`) where either
        end takes grad-h (Omega = 1 at the other), so that the pair force stays
        antisymmetric across a grad-h | fixed-h interface."""
        if pair.interface:
            return None
        if pair.any_grad_h:
            from .grad_h import PressureGradientGradH
            return PressureGradientGradH()
        return cls()


@dataclass(frozen=True, kw_only=True)
class ArtificialViscosity(Term):
    """Monaghan artificial viscosity; alpha, beta dimensionless, h the smoothing length [m]."""

    alpha: float
    beta: float
    h: float
    name = "Monaghan artificial viscosity"
    reads = ("m", "rho", "v", "c")   # body order: m, rho, v, c
    writes = ("dv",)
    body = _artificial_viscosity_pair
    equation = "dv_i/dt = -sum_j m_j Pi_ij grad_i W_ij,  Pi_ij = (-alpha cbar mu_ij + beta mu_ij^2)/rhobar"
    reference = "Monaghan 1992 eq. 4.2"
    key = "artificial-viscosity"

    @classmethod
    def declare(cls, pair, options):
        """Where the pair's mean alpha or beta is > 0, unless both phases take the
        switch (then :class:`~sphkit.terms.viscosity_switch.ArtificialViscositySwitch`
        acts instead)."""
        if (pair.alpha > 0 or pair.beta > 0) and not (pair.switched or pair.signal):
            kind = ArtificialViscosityAdaptive if pair.adaptive else cls
            return kind(alpha=pair.alpha, beta=pair.beta, h=pair.h)
        return None

    def __post_init__(self):
        if self.alpha < 0 or self.beta < 0:
            raise ValueError(f"artificial viscosity: alpha and beta must be >= 0, got {self.alpha}, {self.beta}")
        if self.h <= 0:
            raise ValueError(f"artificial viscosity: h must be > 0, got {self.h}")

    def params(self):
        return (float(self.alpha), float(self.beta), float(self.h))


@dataclass(frozen=True, kw_only=True)
class ArtificialViscosityAdaptive(ArtificialViscosity):
    """The Monaghan artificial viscosity with per-particle smoothing lengths: mu_ij with
    h_ij = (h_i + h_j)/2 [m] from field ``h`` (``h``, the scene's, is not used)."""

    reads = ("m", "rho", "v", "c", "h")
    body = _artificial_viscosity_pair_h
    equation = ("dv_i/dt = -sum_j m_j Pi_ij grad_i W_ij,  Pi_ij = (-alpha cbar mu_ij + beta mu_ij^2)/rhobar, "
                "h_ij = (h_i + h_j)/2")
