"""Internal energy equation of the energy (gas) phases, in two forms.

Compatible form (default, key ``energy``; Price 2012, J. Comput. Phys. 231, eq. 35 with
the viscous heating of Monaghan 1992 eq. 4.1 split equally between i and j):

    de_i/dt = sum_j m_j (p_i/rho_i^2 + Pi_ij/2) (v_i - v_j) . grad_i W_ij        [W/kg]

Symmetric form (on request, key ``energy-symmetric``; Manenti et al. eq. 14):

    de_i/dt = 1/2 sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) (v_i - v_j) . grad_i W_ij

Both conserve the total energy sum m (e + v^2/2) exactly in the semi-discrete equations
together with the symmetric momentum equation (the sum over i and j of
p_i/rho_i^2 v_ij . grad_i W_ij equals that of p_j/rho_j^2 v_ij . grad_i W_ij, since
v_ij and grad_i W_ij both change sign under i <-> j). They differ in where the work goes.
With the continuity equation d rho_i/dt = sum_j m_j v_ij . grad_i W_ij the compatible
form's pressure part is p_i/rho_i^2 d rho_i/dt, the first law for particle i itself: an
expanding particle (d rho_i/dt < 0) loses energy in proportion to its own pressure and
so its e decays along its own adiabat and never crosses zero (for the ideal gas
p_i/rho_i^2 = (gamma - 1) e_i/rho_i, so de_i/dt is proportional to e_i), while the
viscous part is >= 0. In the symmetric form a particle's e changes with its neighbours'
pressures: a cold particle beside a hot one that expands loses energy at the hot one's
rate, and its e goes negative (the Sedov blast's ambient particles at its first step).
The compatible form is therefore the default wherever the energy equation acts; it is
also the right form across phases (gas next to water, whose e is not integrated): the
gas does p_i dV work only with its own pressure.

With per-particle smoothing lengths (sphkit.smoothing_length) Pi_ij takes
h_ij = (h_i + h_j)/2 from field ``h`` (the ``...Adaptive`` classes), as the momentum
equation's artificial viscosity does, so that the exact conservation is kept.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from numba import njit

from ..vec import dot, sub
from .base import Term
from .momentum import _monaghan_pi


@njit(inline="always")
def _energy_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j, c_i, c_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], P[2])
    return m_j * (p_i / (rho_i * rho_i) + 0.5 * pi_ij) * vr * dw / r


@njit(inline="always")
def _energy_symmetric_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j, c_i, c_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], P[2])
    pp = p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)
    return 0.5 * m_j * (pp + pi_ij) * vr * dw / r


@njit(inline="always")
def _energy_work_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j):
    return m_j * p_i / (rho_i * rho_i) * dot(sub(v_i, v_j), dx) * dw / r


@njit(inline="always")
def _energy_work_symmetric_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j):
    pp = p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)
    return 0.5 * m_j * pp * dot(sub(v_i, v_j), dx) * dw / r


@njit(inline="always")
def _energy_pair_h(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j, c_i, c_j, h_i, h_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], 0.5 * (h_i + h_j))
    return m_j * (p_i / (rho_i * rho_i) + 0.5 * pi_ij) * vr * dw / r


@njit(inline="always")
def _energy_symmetric_pair_h(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j, v_i, v_j, c_i, c_j,
                             h_i, h_j):
    vr = dot(sub(v_i, v_j), dx)
    pi_ij = _monaghan_pi(vr, r, c_i, c_j, rho_i, rho_j, P[0], P[1], 0.5 * (h_i + h_j))
    pp = p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)
    return 0.5 * m_j * (pp + pi_ij) * vr * dw / r


@dataclass(frozen=True, kw_only=True)
class EnergyEquation(Term):
    """Compatible energy equation, with the same alpha, beta [-] and h [m] as the pair's
    artificial viscosity (its viscous heating)."""

    alpha: float
    beta: float
    h: float
    name = "energy equation"
    reads = ("m", "rho", "p", "v", "c")
    writes = ("de",)
    body = _energy_pair
    equation = "de_i/dt = sum_j m_j (p_i/rho_i^2 + Pi_ij/2) v_ij . grad_i W_ij"
    reference = "Price 2012 eq. 35; Monaghan 1992 eq. 4.1"
    key = "energy"
    adaptive_form: ClassVar[type | None] = None     # the class used with per-particle h
    switched_form: ClassVar[type | None] = None     # the pressure work alone (viscosity switch)

    @classmethod
    def declare(cls, pair, options):
        """For every phase whose equation of state depends on the internal energy, with
        the pair's artificial-viscosity coefficients (its viscous heating). Where both
        phases take the viscosity switch or the signal-velocity viscosity, the pressure
        work alone (``switched_form``): their heating term adds the viscous part
        (:mod:`sphkit.terms.viscosity_switch`, :mod:`sphkit.terms.viscosity_signal`)."""
        if pair.a.eos.needs_energy:
            if pair.any_grad_h:         # the work of the grad-h pair force (Omega_i = 1 at a
                return cls._grad_h_form(pair)       # row beside a grad-h phase)
            if pair.switched or pair.signal:        # their viscous heating is a term of its own
                return cls.switched_form(alpha=0.0, beta=0.0, h=pair.h)
            kind = cls.adaptive_form if pair.adaptive else cls
            return kind(alpha=pair.alpha, beta=pair.beta, h=pair.h)
        return None

    @classmethod
    def _grad_h_form(cls, pair):
        """The grad-h energy equation (:class:`~sphkit.terms.grad_h.EnergyEquationGradH`):
        the compatible form with Omega_i and grad W(h_i); the symmetric form has none."""
        if cls is not EnergyEquation:
            raise ValueError(f"{cls.key!r} has no grad-h form: a phase with h = 'grad-h', and an "
                             f"energy phase beside one, take the compatible energy equation "
                             f"('energy')")
        from .grad_h import EnergyEquationGradH
        return EnergyEquationGradH(alpha=pair.alpha, beta=pair.beta, h=pair.h)

    def params(self):
        return (float(self.alpha), float(self.beta), float(self.h))


@dataclass(frozen=True, kw_only=True)
class EnergyEquationSymmetric(EnergyEquation):
    """Symmetric energy equation (Manenti et al. eq. 14), on request: a scene that wants
    it removes ``energy`` and adds ``energy-symmetric`` for its energy phases."""

    name = "energy equation (symmetric)"
    body = _energy_symmetric_pair
    equation = "de_i/dt = 1/2 sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) v_ij . grad_i W_ij"
    reference = "Manenti et al. eq. 14; Monaghan 1992 eq. 4.1"
    key = "energy-symmetric"
    on_request = True


@dataclass(frozen=True, kw_only=True)
class EnergyEquationAdaptive(EnergyEquation):
    """The compatible form with h_ij = (h_i + h_j)/2 [m] in Pi_ij (field ``h``)."""

    reads = ("m", "rho", "p", "v", "c", "h")
    body = _energy_pair_h
    equation = EnergyEquation.equation + ", h_ij = (h_i + h_j)/2"


@dataclass(frozen=True, kw_only=True)
class EnergyEquationSymmetricAdaptive(EnergyEquationSymmetric):
    """The symmetric form with h_ij = (h_i + h_j)/2 [m] in Pi_ij (field ``h``)."""

    reads = ("m", "rho", "p", "v", "c", "h")
    body = _energy_symmetric_pair_h
    equation = EnergyEquationSymmetric.equation + ", h_ij = (h_i + h_j)/2"


@dataclass(frozen=True, kw_only=True)
class EnergyWork(EnergyEquation):
    """The compatible form's pressure work alone, for pairs whose viscous heating a term
    of its own adds: the viscosity switch's or the signal-velocity viscosity's (alpha =
    beta = 0 here; h unused)."""

    reads = ("m", "rho", "p", "v")
    body = _energy_work_pair
    equation = "de_i/dt = sum_j m_j p_i/rho_i^2 v_ij . grad_i W_ij (+ the viscous heating term)"


@dataclass(frozen=True, kw_only=True)
class EnergyWorkSymmetric(EnergyEquationSymmetric):
    """The symmetric form's pressure work alone (as :class:`EnergyWork`)."""

    reads = ("m", "rho", "p", "v")
    body = _energy_work_symmetric_pair
    equation = ("de_i/dt = 1/2 sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) v_ij . grad_i W_ij "
                "(+ the viscous heating term)")


EnergyEquation.adaptive_form = EnergyEquationAdaptive
EnergyEquationSymmetric.adaptive_form = EnergyEquationSymmetricAdaptive
EnergyEquation.switched_form = EnergyWork
EnergyEquationSymmetric.switched_form = EnergyWorkSymmetric
