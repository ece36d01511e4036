"""The wall terms of semi-analytic walls: per-row terms over the wall integrals.

Each term is a frozen dataclass with a numba body ``body(P, a_i, b_i, ...)`` over its
``reads`` (vectors as D-tuples, tensors as D*D-tuples, row-major), returning the values of its
``writes``, which the generated row stage (:class:`~sphkit.stages.RowStage`,
:mod:`sphkit.loops.fused`) adds to row i. The model
(:class:`~sphkit.boundaries.semi_analytic.SemiAnalyticWall`) puts into the plan, per
phase, only the terms that phase calls for; the integral terms run where a wall lies
within the support (Omega_i > 0), the reaction within its range (zeta_i < zeta_min).

The wall is the continuum V' beyond it (Di Monaco et al. 2011; Manenti et al. eq. 8)
with rho_SA = rho_i, its velocity mirrored about the wall's (u_SA - u_i = -2 u_n n, and
-2 u_t for no-slip) and the pressure p_SA(x) = pw_i + rho_i g . (x - x_i); u = v_i - u_w
is the velocity relative to the nearest element. Substituting it for the neighbours
beyond the wall in the SPH sums of :mod:`sphkit.terms` and integrating over V':

    continuity     drho_i/dt += -rho_i u . G                                [kg/m3/s]
    pressure       dv_i/dt   += (p_i + pw_i)/rho_i G + M g                  [m/s2]
                   pw_i = (swp_i + V_i W_0 p_i) / (sw_i + V_i W_0)   (Shepard, j = i included)
    Monaghan AV    dv_i/dt   += 2 alpha c_i h TLn u                         [m/s2]
    quadratic AV   dv_i/dt   += 4 beta h^2 sum_e K3_e min(u_n,e, 0)^2 n_e   [m/s2]
    laminar        dv_i/dt   += 4 nu_i L u   (no-slip),  4 nu_i TL u (free-slip)   [m/s2]
    energy         de_i/dt   += (p_i/rho_i^2) drho_wall - u . a_AV,wall     [W/kg]
    reaction       dv_i/dt   += -c_i^2 ln((h + max(zeta, 0) - zeta_min)/h)/h n_zeta,
                                approaching                                 [m/s2]

The p_i part of the pressure term pairs with the continuity term, so the power they
exchange cancels; the pw part is -grad(pw Omega)/rho for a wall pressure that moves with
the fluid around i (its Shepard average, shifted hydrostatically to x_i as Adami et al.
2012 do for wall particles: sphkit.boundaries.semi_analytic.SAWallPressureSums), not
with particle i alone, which would make M g a force with a curl along side walls. The
energy terms are the work of the wall's compression and the heating by its artificial
viscosity (the power -u . a_AV the AV force takes from the motion).

The elastic reaction (SPHERA; Di Monaco et al. 2011 sec. 3.4) is a log barrier of range
zeta_min = dx/4 along n_zeta = grad zeta (the barrier is a function of zeta, and n_zeta
keeps its direction on both sides of the wall, where the integrals of back-facing
elements vanish). Approaching is read from the drift d_i since the previous rate
evaluation, d_i . n_zeta < 0 (u . n_zeta < 0 if d_i = 0): in a two-stage scheme the
predictor's velocity already carries half of the reaction's kick, so a test on u_i at the
corrector would switch the barrier off while the step's velocity still approaches. Behind
the wall (zeta < 0) the barrier has its full height.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..terms.base import Term
from ..vec import add, dot, like, matvec, scale, sub

_REF = "Di Monaco et al. 2011; Manenti et al. eq. 8"


@njit(inline="always")
def _continuity(P, rho, v, uw, G):
    return -rho * dot(sub(v, uw), G)


@njit(inline="always")
def _pressure(P, m, rho, p, sw, swp, G, M):
    """P = (g_1 .. g_D, W(0))."""
    vw0 = m / rho * P[len(G)]
    pw = (swp + vw0 * p) / (sw + vw0)
    return add(scale((p + pw) / rho, G), matvec(M, like(P, G)))


@njit(inline="always")
def _av_alpha(P, c, v, uw, TLn):
    """P = (alpha, h)."""
    return scale(2.0 * P[0] * c * P[1], matvec(TLn, sub(v, uw)))


@njit(inline="always")
def _av_beta(P, KB):
    """P = (beta, h)."""
    return scale(4.0 * P[0] * P[1] * P[1], KB)


@njit(inline="always")
def _no_slip(P, rho, mu, v, uw, L):
    return scale(4.0 * (mu / rho), scale(L, sub(v, uw)))


@njit(inline="always")
def _free_slip(P, rho, mu, v, uw, TL):
    return scale(4.0 * (mu / rho), matvec(TL, sub(v, uw)))


@njit(inline="always")
def _energy(P, rho, p, v, uw, G):
    return p / (rho * rho) * (-rho * dot(sub(v, uw), G))


@njit(inline="always")
def _heating_alpha(P, c, v, uw, TLn):
    """P = (alpha, h)."""
    u = sub(v, uw)
    return -dot(scale(2.0 * P[0] * c * P[1], matvec(TLn, u)), u)


@njit(inline="always")
def _heating_beta(P, v, uw, KB):
    """P = (beta, h)."""
    return -dot(scale(4.0 * P[0] * P[1] * P[1], KB), sub(v, uw))


@njit(inline="always")
def _pressure_h(P, m, rho, p, sw, swp, G, M, h):
    """P = (g_1 .. g_D, W(0, h0), h0): the self term at h_i, W(0, h_i) = W(0, h0) (h0/h_i)^D."""
    d = len(G)
    vw0 = m / rho * P[d] * (P[d + 1] / h) ** d
    pw = (swp + vw0 * p) / (sw + vw0)
    return add(scale((p + pw) / rho, G), matvec(M, like(P, G)))


@njit(inline="always")
def _av_alpha_h(P, c, v, uw, TLn, h):
    """P = (alpha,); h = h_i."""
    return scale(2.0 * P[0] * c * h, matvec(TLn, sub(v, uw)))


@njit(inline="always")
def _av_beta_h(P, KB, h):
    """P = (beta,); h = h_i."""
    return scale(4.0 * P[0] * h * h, KB)


@njit(inline="always")
def _heating_alpha_h(P, c, v, uw, TLn, h):
    u = sub(v, uw)
    return -dot(scale(2.0 * P[0] * c * h, matvec(TLn, u)), u)


@njit(inline="always")
def _heating_beta_h(P, v, uw, KB, h):
    return -dot(scale(4.0 * P[0] * h * h, KB), sub(v, uw))


@njit(inline="always")
def _reaction(P, v, c, zeta, uw, drift, nz):
    """P = (h, zeta_min)."""
    h, zmin = P[0], P[1]
    dn = dot(drift, nz)
    if dn == 0.0:               # no drift recorded (first evaluation): the velocity's sign
        dn = dot(sub(v, uw), nz)
    k = -c * c * np.log((h + max(zeta, 0.0) - zmin) / h) / h if dn < 0.0 else 0.0
    return scale(k, nz)


# ---- the terms -------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class _WallTerm(Term):
    kind = "wall"
    mode = "add"
    reference = _REF


@dataclass(frozen=True, kw_only=True)
class SAContinuity(_WallTerm):
    name = "wall continuity"
    reads = ("rho", "v", "uw", "G")
    writes = ("drho",)
    body = _continuity
    equation = "drho_i/dt += -rho_i (v_i - u_w) . G"


@dataclass(frozen=True, kw_only=True)
class SAPressure(_WallTerm):
    """g [m/s2] (D components), w0 = W(0) [1/m^D] (the self term of the Shepard sums)."""

    g: tuple[float, ...]
    w0: float
    name = "wall pressure"
    reads = ("m", "rho", "p", "sw", "swp", "G", "M")
    writes = ("dv",)
    body = _pressure
    equation = "dv_i/dt += (p_i + pw_i)/rho_i G + M g, pw_i = Shepard sum (sw, swp) with i"

    def params(self):
        return tuple(float(a) for a in self.g) + (float(self.w0),)


@dataclass(frozen=True, kw_only=True)
class SAArtificialViscosity(_WallTerm):
    alpha: float
    h: float
    name = "wall artificial viscosity"
    reads = ("c", "v", "uw", "TLn")
    writes = ("dv",)
    body = _av_alpha
    equation = "dv_i/dt += 2 alpha c_i h TLn (v_i - u_w)"

    def params(self):
        return (float(self.alpha), float(self.h))


@dataclass(frozen=True, kw_only=True)
class SAArtificialViscosityBeta(_WallTerm):
    beta: float
    h: float
    name = "wall artificial viscosity (quadratic)"
    reads = ("KB",)
    writes = ("dv",)
    body = _av_beta
    equation = "dv_i/dt += 4 beta h^2 sum_e K3_e min(u_n,e, 0)^2 n_e"

    def params(self):
        return (float(self.beta), float(self.h))


@dataclass(frozen=True, kw_only=True)
class SANoSlip(_WallTerm):
    name = "wall laminar viscosity (no-slip)"
    reads = ("rho", "mu", "v", "uw", "L")
    writes = ("dv",)
    body = _no_slip
    equation = "dv_i/dt += 4 nu_i L (v_i - u_w)"


@dataclass(frozen=True, kw_only=True)
class SAFreeSlip(_WallTerm):
    name = "wall laminar viscosity (free-slip)"
    reads = ("rho", "mu", "v", "uw", "TL")
    writes = ("dv",)
    body = _free_slip
    equation = "dv_i/dt += 4 nu_i TL (v_i - u_w)"


@dataclass(frozen=True, kw_only=True)
class SAEnergy(_WallTerm):
    name = "wall energy (compression)"
    reads = ("rho", "p", "v", "uw", "G")
    writes = ("de",)
    body = _energy
    equation = "de_i/dt += (p_i/rho_i^2) drho_wall"


@dataclass(frozen=True, kw_only=True)
class SAHeating(_WallTerm):
    alpha: float
    h: float
    name = "wall energy (artificial viscosity heating)"
    reads = ("c", "v", "uw", "TLn")
    writes = ("de",)
    body = _heating_alpha
    equation = "de_i/dt += -(v_i - u_w) . 2 alpha c_i h TLn (v_i - u_w)"

    def params(self):
        return (float(self.alpha), float(self.h))


@dataclass(frozen=True, kw_only=True)
class SAHeatingBeta(_WallTerm):
    beta: float
    h: float
    name = "wall energy (quadratic artificial viscosity heating)"
    reads = ("v", "uw", "KB")
    writes = ("de",)
    body = _heating_beta
    equation = "de_i/dt += -(v_i - u_w) . 4 beta h^2 sum_e K3_e min(u_n,e, 0)^2 n_e"

    def params(self):
        return (float(self.beta), float(self.h))


@dataclass(frozen=True, kw_only=True)
class SAReaction(_WallTerm):
    h: float
    zmin: float
    name = "wall elastic reaction"
    reads = ("v", "c", "zeta", "uw", "drift", "nz")
    writes = ("dv",)
    body = _reaction
    equation = ("dv_i/dt += -c_i^2 ln((h + max(zeta, 0) - zeta_min)/h)/h grad zeta, "
                "if the drift since the last evaluation approaches")
    reference = "Di Monaco et al. 2011 sec. 3.4 (SPHERA)"

    def params(self):
        return (float(self.h), float(self.zmin))


# ---- per-particle h (phases with h = "adaptive") ---------------------------------------
# The integrals of such a row are taken with its own h_i (SemiAnalyticRuntime); the terms
# whose coefficient holds h read h_i from the field h. The elastic reaction keeps the
# scene's h: its range zeta_min = dx/4 and height are set by the particle spacing.
@dataclass(frozen=True, kw_only=True)
class SAPressureH(SAPressure):
    """As :class:`SAPressure`, the Shepard self term at h_i (h0 [m]: the h of w0)."""

    h0: float
    reads = ("m", "rho", "p", "sw", "swp", "G", "M", "h")
    body = _pressure_h
    equation = ("dv_i/dt += (p_i + pw_i)/rho_i G + M g, pw_i = Shepard sum (sw, swp) with i, "
                "W(0, h_i)")

    def params(self):
        return tuple(float(a) for a in self.g) + (float(self.w0), float(self.h0))


@dataclass(frozen=True, kw_only=True)
class SAArtificialViscosityH(_WallTerm):
    alpha: float
    name = "wall artificial viscosity (h_i)"
    reads = ("c", "v", "uw", "TLn", "h")
    writes = ("dv",)
    body = _av_alpha_h
    equation = "dv_i/dt += 2 alpha c_i h_i TLn (v_i - u_w)"

    def params(self):
        return (float(self.alpha),)


@dataclass(frozen=True, kw_only=True)
class SAArtificialViscosityBetaH(_WallTerm):
    beta: float
    name = "wall artificial viscosity (quadratic, h_i)"
    reads = ("KB", "h")
    writes = ("dv",)
    body = _av_beta_h
    equation = "dv_i/dt += 4 beta h_i^2 sum_e K3_e min(u_n,e, 0)^2 n_e"

    def params(self):
        return (float(self.beta),)


@dataclass(frozen=True, kw_only=True)
class SAHeatingH(_WallTerm):
    alpha: float
    name = "wall energy (artificial viscosity heating, h_i)"
    reads = ("c", "v", "uw", "TLn", "h")
    writes = ("de",)
    body = _heating_alpha_h
    equation = "de_i/dt += -(v_i - u_w) . 2 alpha c_i h_i TLn (v_i - u_w)"

    def params(self):
        return (float(self.alpha),)


@dataclass(frozen=True, kw_only=True)
class SAHeatingBetaH(_WallTerm):
    beta: float
    name = "wall energy (quadratic artificial viscosity heating, h_i)"
    reads = ("v", "uw", "KB", "h")
    writes = ("de",)
    body = _heating_beta_h
    equation = "de_i/dt += -(v_i - u_w) . 4 beta h_i^2 sum_e K3_e min(u_n,e, 0)^2 n_e"

    def params(self):
        return (float(self.beta),)
