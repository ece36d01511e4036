"""Grad-h SPH pair terms (Springel & Hernquist 2002, MNRAS 333:649; Price 2012,
J. Comput. Phys. 231:759, sec. 2.3-2.4 and eqs. 30, 35), for the pairs of which at least
one end takes ``h = "grad-h"`` (sphkit.grad_h solves the density and h before these act).
A row of another scheme (fixed h, or the integrated-density adaptive h) has Omega = 1
(sphkit.smoothing_length) and its own h in these forms: the pair force across a
grad-h | fixed-h interface is then antisymmetric, and its work goes to the two ends'
energy equations as within a grad-h phase. Such a row keeps its continuity equation
(the volume form across phases, sphkit.terms.continuity), so for an energy phase beside
a grad-h one the first law at that row holds to the difference between the two forms.

Summation density and its h-derivative (the sums of the Newton iteration):

    rho_i = sum_j m_j W(r_ij, h_i),   d rho_i/dh_i = sum_j m_j dW(r_ij, h_i)/dh_i     [kg/m3], [kg/m4]

(here over the neighbours j != i; the self term m_i W(0, h_i) is added by sphkit.grad_h).

Momentum, with Omega_i = 1 - (dh_i/drho_i) sum_j m_j dW(r_ij, h_i)/dh_i [-]:

    dv_i/dt = -sum_j m_j [p_i/(Omega_i rho_i^2) grad_i W_ij(h_i)
                          + p_j/(Omega_j rho_j^2) grad_i W_ij(h_j)]                  [m/s2]

Energy (the first law with the summation density's own rate):

    de_i/dt = p_i/(Omega_i rho_i^2) sum_j m_j v_ij . grad_i W_ij(h_i)
              + 1/2 sum_j m_j Pi_ij v_ij . grad_i Wbar_ij                            [W/kg]

The artificial viscosity, in the momentum equation (ArtificialViscosityAdaptive) and in
the heating here, takes the average of the two gradients, grad Wbar_ij =
(grad W_ij(h_i) + grad W_ij(h_j))/2, and h_ij = (h_i + h_j)/2 in mu_ij (Price 2012
sec. 4.3 uses the same average). Momentum is conserved to round-off because the pair
force is antisymmetric (grad_i W_ij(h) = -grad_j W_ji(h) for one h), and the total energy
because sum_i m_i v_i . dv_i/dt equals minus the sum of the pressure work above.
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from ..vec import dot, scale, sub
from .base import Term
from .momentum import _monaghan_pi


@njit(inline="always")
def _summation_pair(dx, r, w_i, dwdh_i, P, m_i, m_j):
    return m_j * w_i, m_j * dwdh_i


@njit(inline="always")
def _pressure_grad_h_pair(dx, r, dw_i, dw_j, P, m_i, m_j, rho_i, rho_j, p_i, p_j, omega_i, omega_j):
    a = p_i / (omega_i * rho_i * rho_i) * dw_i + p_j / (omega_j * rho_j * rho_j) * dw_j
    return scale(-m_j * a / r, dx)


@njit(inline="always")
def _energy_grad_h_pair(dx, r, dw, dw_i, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j, c_i, c_j,
                        h_i, h_j, omega_i, omega_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], 0.5 * (h_i + h_j))
    return m_j * (p_i / (omega_i * rho_i * rho_i) * dw_i + 0.5 * pi_ij * dw) * vr / r


@dataclass(frozen=True, kw_only=True)
class SummationDensity(Term):
    """The neighbour sums of the summation density and of its h-derivative (no parameters)."""

    name = "summation density"
    kernel = ("w_i", "dwdh_i")
    reads = ("m",)
    writes = ("rsum", "hsum")
    body = _summation_pair
    equation = "rho_i = sum_j m_j W(r_ij, h_i), d rho_i/dh_i = sum_j m_j dW(r_ij, h_i)/dh_i"
    reference = "Price 2012 eqs. 10, 12; Springel & Hernquist 2002"
    key = "summation-density"


@dataclass(frozen=True, kw_only=True)
class PressureGradientGradH(Term):
    """The grad-h pressure gradient (no parameters); declared by
    :class:`~sphkit.terms.momentum.PressureGradient` for grad-h pairs."""

    name = "pressure gradient (grad-h)"
    kernel = ("dw_i", "dw_j")
    reads = ("m", "rho", "p", "omega")
    writes = ("dv",)
    body = _pressure_grad_h_pair
    equation = ("dv_i/dt = -sum_j m_j [p_i/(Omega_i rho_i^2) grad_i W_ij(h_i) "
                "+ p_j/(Omega_j rho_j^2) grad_i W_ij(h_j)]")
    reference = "Price 2012 eq. 30; Springel & Hernquist 2002 eq. 7"
    key = "pressure-gradient"


@dataclass(frozen=True, kw_only=True)
class EnergyEquationGradH(Term):
    """The grad-h energy equation with the viscous heating of the pair's artificial
    viscosity (alpha, beta [-]; h [m] unused: h_ij from field ``h``); declared by
    :class:`~sphkit.terms.energy.EnergyEquation` for grad-h pairs."""

    alpha: float
    beta: float
    h: float
    name = "energy equation (grad-h)"
    kernel = ("dw", "dw_i")
    reads = ("m", "rho", "p", "v", "c", "h", "omega")
    writes = ("de",)
    body = _energy_grad_h_pair
    equation = ("de_i/dt = sum_j m_j [p_i/(Omega_i rho_i^2) v_ij . grad_i W_ij(h_i) "
                "+ Pi_ij/2 v_ij . grad_i Wbar_ij], h_ij = (h_i + h_j)/2")
    reference = "Price 2012 eq. 35; Monaghan 1992 eq. 4.1"
    key = "energy"

    def params(self):
        return (float(self.alpha), float(self.beta), float(self.h))
