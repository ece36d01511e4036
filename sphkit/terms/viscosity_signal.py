"""Artificial viscosity with a signal velocity (Monaghan 1997, J. Comput. Phys. 136:298-307,
eqs. 4.5-4.7, the "Riemann solver" form; Price 2012, J. Comput. Phys. 231:759, sec. 4.1):

    dv_i/dt = -sum_j m_j Pi_ij grad_i W_ij                                           [m/s2]
    de_i/dt = sum_j m_j Pi_ij/2 (v_i - v_j) . grad_i W_ij          (energy phases)   [W/kg]

    Pi_ij = -alpha_ij v_sig w_ij / (2 rhobar_ij)   for approaching pairs (w_ij < 0), else 0
    w_ij  = (v_i - v_j) . (x_i - x_j) / r_ij,   v_sig = c_i + c_j - beta_s w_ij      [m/s]

with alpha_ij the mean of the two phases' artificial-viscosity alpha and beta_s = 3
(Monaghan 1997) by default. Pi_ij is symmetric in i and j, so momentum is conserved
exactly, and its heating is the same half of Pi_ij v_ij . grad W as the Monaghan (1992)
viscosity's, so the total energy is too (the energy equation of these pairs is then
their pressure work alone, :class:`~sphkit.terms.energy.EnergyWork`). Unlike Monaghan
1992's mu_ij = h v_ij . x_ij / (r^2 + 0.01 h^2), Pi_ij holds no smoothing length: it
acts the same with a fixed and with a per-particle h, and it is linear in the
approach speed with the signal speed of the pair as its coefficient (the quadratic
part, beta_s w^2, takes over in strong compressions).

On request: ``[phases.<name>.terms.add.artificial-viscosity-signal]`` (``beta``, default
3), acting between two phases that both ask for it (their Pi_ij must be the same at both
rows); between others, and against wall particles and semi-analytic walls, the phase's
Monaghan (1992) viscosity acts. Not with the viscosity switch (one replaces the other)
nor with grad-h phases (their energy equation carries the Monaghan heating).
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from ..vec import dot, scale, sub
from .base import SIGNAL_KEY, Term

DEFAULT_BETA = 3.0


@njit(inline="always")
def _signal_pi(dx, r, v_i, v_j, c_i, c_j, rho_i, rho_j, alpha, beta):
    """(v_ij . x_ij, Pi_ij) of the module docstring; w = min(v_ij . x_ij / r, 0), so
    Pi_ij = 0 for receding pairs without a branch (the pair loops vectorise)."""
    vr = dot(sub(v_i, v_j), dx)
    w = min(vr / r, 0.0)
    vsig = c_i + c_j - beta * w
    return vr, -alpha * vsig * w / (rho_i + rho_j)          # alpha v_sig w / (2 rhobar)


@njit(inline="always")
def _signal_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, v_i, v_j, c_i, c_j):
    vr, pi_ij = _signal_pi(dx, r, v_i, v_j, c_i, c_j, rho_i, rho_j, P[0], P[1])
    return scale(-m_j * pi_ij * dw / r, dx)


@njit(inline="always")
def _signal_heating_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, v_i, v_j, c_i, c_j):
    vr, pi_ij = _signal_pi(dx, r, v_i, v_j, c_i, c_j, rho_i, rho_j, P[0], P[1])
    return 0.5 * m_j * pi_ij * vr * dw / r


def _beta(pair) -> float:
    """The pair's beta_s: the mean of the two phases' options."""
    a = pair.a.terms_add[SIGNAL_KEY] or {}
    b = pair.b.terms_add[SIGNAL_KEY] or {}
    return 0.5 * (a.get("beta", DEFAULT_BETA) + b.get("beta", DEFAULT_BETA))


@dataclass(frozen=True, kw_only=True)
class ArtificialViscositySignal(Term):
    """The signal-velocity viscosity; alpha (the pair's mean phase alpha) and beta [-]."""

    alpha: float
    beta: float
    name = "artificial viscosity (signal velocity)"
    reads = ("m", "rho", "v", "c")
    writes = ("dv",)
    body = _signal_pair
    equation = ("dv_i/dt = -sum_j m_j Pi_ij grad_i W_ij,  Pi_ij = -alpha v_sig w_ij/(2 rhobar), "
                "v_sig = c_i + c_j - beta w_ij, w_ij = v_ij . x_ij/r < 0")
    reference = "Monaghan 1997 eqs. 4.5-4.7; Price 2012 sec. 4.1"
    key = SIGNAL_KEY
    on_request = True
    options = {"beta": f"coefficient of the approach speed in v_sig [-] (default {DEFAULT_BETA:g})"}

    @classmethod
    def declare(cls, pair, options):
        """Between two fluid phases that both asked for it."""
        return cls(alpha=pair.alpha, beta=_beta(pair)) if pair.signal else None

    @classmethod
    def check_options(cls, options, phase):
        """beta >= 0 and a phase alpha > 0."""
        out = {}
        if not float(phase.get("alpha", 0.0)) > 0:
            out[""] = "a phase with artificial_viscosity alpha > 0 (its alpha is the coefficient)"
        if not options.get("beta", DEFAULT_BETA) >= 0:
            out["beta"] = "a number >= 0"
        return out

    def params(self):
        return (float(self.alpha), float(self.beta))


@dataclass(frozen=True, kw_only=True)
class ViscousHeatingSignal(ArtificialViscositySignal):
    """Its viscous heating, in the energy equation of energy phases (declared with it)."""

    name = "viscous heating (signal velocity)"
    writes = ("de",)
    body = _signal_heating_pair
    equation = "de_i/dt = sum_j m_j Pi_ij/2 v_ij . grad_i W_ij, Pi_ij of the signal-velocity viscosity"
    reference = "Monaghan 1997; Monaghan 1992 eq. 4.1"
    key = "artificial-viscosity-signal-heating"
    on_request = False
    options = {}

    @classmethod
    def declare(cls, pair, options):
        if not (pair.signal and pair.a.eos.needs_energy):
            return None
        return cls(alpha=pair.alpha, beta=_beta(pair))
