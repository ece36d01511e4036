"""The ``Shields`` erosion criterion, the paper's model (paper sec. 2.3; SPHERA,
re-derived in reference/sediment_model.md sections 2G-H, 3-5). An ErosionModel
(:mod:`sphkit.erosion.base`), scene key ``model = "shields"``.

All SI:

    u*     = log-law friction velocity at (U, z), z0 iterated on u*   (erosion.log_law)
    tau_b  = rho_b u*^2                                               [Pa]
    Re*    = u* d50 / nu_b,   D* = d50 ((s - 1) g / nu_w^2)^(1/3)
    tau_c  = k theta_cr(Re*, D*) (rho_grain - rho_w) g d50             [Pa]
             (rho_grain -> rho_sat with shields_density = "saturated", below)
    k      = k_beta_gamma(beta, gamma, phi, Delta)  (1 without slope corrections;
             Delta the lift-to-drag parameter, 3D only, erosion.slope), or with
             slope_law = "paper" the paper's separate factors k_beta(beta) k_gamma(gamma)
    erode  <=> tau_b > tau_c

An exposed grain is eroded, an eroded grain on the bed deposited, as soon as the
inequality says so: a threshold, without per-grain state.

Decision (the note's SPHERA uses rho_s - rho_b): the buoyancy uses the water density
rho_w, so that a mobile-grain partner (rho_b = rho_sat) does not change the submerged
weight of the grain.

Scene keys (``read_options``): ``curve`` (a key of CRITICAL_SHIELDS, default "manenti"),
``log_law`` ("default": blended z0, or "sphera": SPHERA's regime switch), ``slope``
(slope factors on the critical shear, default true), ``slope_law`` ("seminara", default:
Seminara et al.'s combined factor with the lift parameter; "paper": the product of the
paper's longitudinal and transverse factors, which differs from it only where both
angles are non-zero, i.e. in 3D) and ``shields_density``: the density
of the submerged weight in tau_c, "grain" (default: rho_grain = (rho_sat - n rho_w)/(1 - n),
SPHERA doc eq. 4.34, 2595.7 kg/m^3 for Table 1) or "saturated" (the paper's eq. 9 as
printed, rho^s = rho_sat = 1750 kg/m^3 of Table 1, which lowers tau_c by a factor
(1750 - 1000)/(2595.7 - 1000) = 0.47). D* (the curves in D*) keeps the grain density.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from ..terms.base import Term
from .base import ErosionModel
from .log_law import LogLaw, bed_shear_stress_body, friction_velocity_body
from .properties import SedimentProperties
from .shields import (CRITICAL_SHIELDS, critical_shear_stress_body, theta_cr_brownlie_body,
                      theta_cr_manenti_body, theta_cr_soulsby_whitehouse_body,
                      theta_cr_van_rijn_body)
from .slope import k_beta_body, k_beta_gamma_body, k_gamma_body, lift_drag_parameter_body

__all__ = ["ErosionModel", "Shields", "ShieldsCriterion", "CURVE_IDS", "LOG_LAWS", "SHIELDS_DENSITIES",
           "SLOPE_LAWS", "shear_threshold_body", "shields_body"]

CURVE_IDS = {name: k for k, name in enumerate(CRITICAL_SHIELDS)}
"""Curve name -> the integer the numba body switches on (order of CRITICAL_SHIELDS)."""

LOG_LAWS = {"default": LogLaw, "sphera": LogLaw.sphera}
"""Scene name of a log-law preset -> its constructor."""

SHIELDS_DENSITIES = ("grain", "saturated")
"""Values of the scene key ``shields_density`` (module docstring); the first is the default."""

SLOPE_LAWS = ("seminara", "paper")
"""Values of the scene key ``slope_law`` (module docstring); the first is the default."""


@dataclass(frozen=True, kw_only=True)
class ShieldsCriterion(Term):
    """Plan entry of the Shields erosion stage."""

    curve: str
    d50: float
    ks: float
    rho_grain: float
    phi_deg: float
    slope: bool
    log_law: str
    shields_density: str = "grain"
    slope_law: str = "seminara"
    name = "erosion criterion (Shields)"
    kind = "sediment"
    equation = ("exposed grain -> eroded if rho_b u*^2 > k theta_cr(Re*) (rho_grain - rho_w) g d50,"
                " u* from the log law at the fluid partner b")
    reference = "Manenti et al. 2012; paper sec. 2.3; Seminara et al. 2002 (k)"

    def parameters(self):
        out = super().parameters()
        if self.shields_density == SHIELDS_DENSITIES[0]:
            del out["shields_density"]          # the defaults: the plan reads as before
        if self.slope_law == SLOPE_LAWS[0]:
            del out["slope_law"]
        return out

    def describe(self):
        return (f"{super().describe()}; curve {self.curve!r}, d50 = {self.d50:g} m, k_s = "
                f"{self.ks:g} m, rho_grain = {self.rho_grain:.1f} kg/m3, phi = {self.phi_deg:g} deg, "
                f"slope factors {'on' if self.slope else 'off'}, log law {self.log_law!r}"
                + _density_note(self.shields_density) + _slope_note(self.slope_law))


def _slope_note(law: str) -> str:
    return ("" if law == SLOPE_LAWS[0] else
            "; the paper's slope factors k_beta k_gamma in place of Seminara et al.'s combined k")


def _density_note(choice: str) -> str:
    return ("" if choice == SHIELDS_DENSITIES[0] else
            "; Shields density rho_sat (saturated bed, the paper's eq. 9 as printed) in place of rho_grain")


@dataclass(frozen=True, kw_only=True)
class Shields(ErosionModel):
    """Shields criterion with the log-law friction velocity (module docstring).

    properties: grain and water data (SedimentProperties, paper Table 1 by default);
    curve: a key of CRITICAL_SHIELDS; law: LogLaw coefficients; slope: apply the slope
    factor k (else k = 1); lift: the 3D lift-to-drag parameter Delta in k (SPHERA);
    shields_density: "grain" (rho_grain in tau_c) or "saturated" (rho_sat, paper eq. 9)."""

    properties: SedimentProperties = field(default_factory=SedimentProperties)
    curve: str = "manenti"
    law: LogLaw = field(default_factory=LogLaw)
    slope: bool = True
    lift: bool = True
    shields_density: str = "grain"
    slope_law: str = "seminara"
    key = "shields"
    name = ShieldsCriterion.name
    equation = ShieldsCriterion.equation
    reference = ShieldsCriterion.reference

    def __post_init__(self):
        owner = type(self).__name__
        if self.curve not in CURVE_IDS:
            raise ValueError(f"{owner}: unknown curve {self.curve!r} (expected one of "
                             f"{', '.join(map(repr, CURVE_IDS))})")
        if not isinstance(self.properties, SedimentProperties):
            raise ValueError(f"{owner}: properties must be a SedimentProperties, got {self.properties!r}")
        if not isinstance(self.law, LogLaw):
            raise ValueError(f"{owner}: law must be a LogLaw, got {self.law!r}")
        if self.shields_density not in SHIELDS_DENSITIES:
            raise ValueError(f"{owner}: shields_density must be one of "
                             f"{', '.join(map(repr, SHIELDS_DENSITIES))}, got {self.shields_density!r}")
        if self.slope_law not in SLOPE_LAWS:
            raise ValueError(f"{owner}: slope_law must be one of "
                             f"{', '.join(map(repr, SLOPE_LAWS))}, got {self.slope_law!r}")

    # ---- the scene ---------------------------------------------------------------------
    @classmethod
    def read_options(cls, c) -> dict:
        return {"curve": c.get("curve", str, "manenti", choices=tuple(CRITICAL_SHIELDS)),
                "log_law": c.get("log_law", str, "default", choices=tuple(LOG_LAWS)),
                "slope": c.get("slope", bool, True),
                "slope_law": c.get("slope_law", str, SLOPE_LAWS[0], choices=SLOPE_LAWS),
                "shields_density": c.get("shields_density", str, SHIELDS_DENSITIES[0],
                                         choices=SHIELDS_DENSITIES)}

    @classmethod
    def from_scene(cls, erosion, scene):
        return cls(**cls._shields_arguments(erosion))

    @staticmethod
    def _shields_arguments(erosion) -> dict:
        o = dict(erosion.options)
        return {"properties": erosion.properties, "curve": o["curve"], "slope": o["slope"],
                "law": LOG_LAWS[o["log_law"]](),
                "shields_density": o.get("shields_density", SHIELDS_DENSITIES[0]),
                "slope_law": o.get("slope_law", SLOPE_LAWS[0])}

    @property
    def law_name(self) -> str:
        """The scene name of the log law ("default", "sphera"), or its repr if custom."""
        return next((k for k, make in LOG_LAWS.items() if make() == self.law), repr(self.law))

    @property
    def shields_rho(self) -> float:
        """The density [kg/m^3] of the submerged weight in tau_c: rho_grain or rho_sat."""
        s = self.properties
        return s.rho_grain if self.shields_density == "grain" else s.rho_sat

    # ---- the body ----------------------------------------------------------------------
    def params(self) -> tuple[float, ...]:
        """(d50, ks, shields_rho, rho_w, g, phi, D*, curve id, slope, k form, *LogLaw.params());
        k form: 0 Seminara without lift, 1 Seminara with lift, 2 the paper's k_beta k_gamma."""
        s = self.properties
        form = 2.0 if self.slope_law == "paper" else float(self.lift)
        return (s.d50, s.ks, self.shields_rho, s.rho_w, s.g, s.phi, s.d_star,
                float(CURVE_IDS[self.curve]), float(self.slope), form) + self.law.params()

    def term(self):
        s = self.properties
        return ShieldsCriterion(curve=self.curve, d50=s.d50, ks=s.ks, rho_grain=s.rho_grain,
                                phi_deg=s.angle_of_repose_deg, slope=self.slope, log_law=self.law_name,
                                shields_density=self.shields_density, slope_law=self.slope_law)

    def critical_speed(self, z: float, *, nu: float | None = None, rho: float | None = None) -> float:
        """The partner speed U [m/s] at distance z [m] above a flat bed at which
        tau_b = tau_c (flat bed, k = 1): the onset speed of the Shields threshold (bisection)."""
        s = self.properties
        nu = s.nu_w if nu is None else nu
        rho = s.rho_w if rho is None else rho
        P = np.asarray(Shields.params(self), dtype=np.float64)
        lo, hi = 0.0, 1.0
        while not shields_body(hi, z, nu, rho, 0.0, 0.0, hi, 0.0, P)[0]:
            hi *= 2.0
            if hi > 1e4:
                raise ValueError("Shields.critical_speed: no onset below 1e4 m/s")
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if shields_body(mid, z, nu, rho, 0.0, 0.0, mid, 0.0, P)[0]:
                hi = mid
            else:
                lo = mid
        return 0.5 * (lo + hi)

    def describe(self):
        s = self.properties
        return (f"{super().describe()}; curve {self.curve!r}, d50 = {s.d50:g} m, "
                f"k_s = {s.ks:g} m, rho_grain = {s.rho_grain:.1f} kg/m3, phi = "
                f"{s.angle_of_repose_deg:g} deg, slope factors {'on' if self.slope else 'off'}"
                + _density_note(self.shields_density) + _slope_note(self.slope_law))


@numba.njit(cache=True)
def _theta_cr(curve, re_star, d_star):
    if curve == 0:
        return theta_cr_manenti_body(re_star)
    if curve == 1:
        return theta_cr_soulsby_whitehouse_body(d_star)
    if curve == 2:
        return theta_cr_brownlie_body(d_star ** 1.5)
    return theta_cr_van_rijn_body(d_star)


@numba.njit(cache=True)
def shear_threshold_body(U, z, nu_b, rho_b, beta, gamma, speed_b, P):
    """(tau_b, tau_c) [Pa] of the module docstring; P = Shields.params(). Without a
    tangential speed or a distance: (0, inf), i.e. no shear."""
    d50, ks, rho_s, rho_w, g, phi, d_star = P[0], P[1], P[2], P[3], P[4], P[5], P[6]
    curve, slope, paper, lift = int(P[7]), P[8] > 0.0, P[9] > 1.5, 0.5 < P[9] < 1.5
    law = P[10:]
    if not (U > 0.0 and z > 0.0):
        return 0.0, math.inf
    u_star, status = friction_velocity_body(U, z, nu_b, ks, law)
    tau_b = bed_shear_stress_body(rho_b, u_star)
    theta = _theta_cr(curve, u_star * d50 / nu_b, d_star)
    tau_c = critical_shear_stress_body(theta, rho_s, rho_w, g, d50)
    if slope and paper:
        tau_c *= k_beta_body(beta, phi) * k_gamma_body(gamma, phi)
    elif slope:
        delta = 0.0
        if lift and gamma != 0.0 and speed_b > 0.0:
            delta = lift_drag_parameter_body(u_star, speed_b, z, d50, nu_b, phi, law[0])
            if delta >= 1.0:
                delta = 0.0
        tau_c *= k_beta_gamma_body(beta, gamma, phi, delta)
    return tau_b, tau_c


@numba.njit(cache=True)
def shields_body(U, z, nu_b, rho_b, beta, gamma, speed_b, acc, P):
    """(erode, tau_b [Pa], tau_c [Pa], 0) of the Shields criterion, the ErosionModel body
    signature (acc unused); P = Shields.params()."""
    tau_b, tau_c = shear_threshold_body(U, z, nu_b, rho_b, beta, gamma, speed_b, P)
    return tau_b > tau_c, tau_b, tau_c, 0.0


Shields.body = staticmethod(shields_body)

# guard: CURVE_IDS must follow the order _theta_cr switches on
assert list(CURVE_IDS) == ["manenti", "soulsby-whitehouse", "brownlie", "van-rijn"]
