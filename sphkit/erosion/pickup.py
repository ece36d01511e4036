"""van Rijn's pick-up function as an erosion model: grains leave the bed at a rate.

van Rijn (1984), "Sediment pick-up functions", J. Hydraul. Eng. 110(10), 1494-1502,
eq. (8): the mass of sediment picked up per unit bed area and time is

    E = 0.00033 rho_s [(s - 1) g d50]^0.5 D*^0.3 T^1.5        [kg/m^2/s]
    T = (tau_b - tau_cr) / tau_cr     for tau_b > tau_cr, else E = 0      [-]

with rho_s the grain density, s = rho_s/rho_w, D* = d50 ((s - 1) g / nu_w^2)^(1/3). The
bed shear tau_b and the critical shear tau_cr are those of the Shields model
(:mod:`sphkit.erosion.model`: log-law u* at the partner with k_s = 3 d50, i.e. the
grain-related shear van Rijn's T asks for; tau_cr from the same critical Shields curve
and, with ``slope = true``, the same slope factor k).

Erosion at a rate: the bed loses E / (rho_s (1 - n)) metres per second, n the bed
porosity. Each exposed grain accumulates that eroded depth,

    h_i += E_i / (rho_s (1 - n)) dt                            [m]

(per step, with the rate of the last evaluation of the step before: for the two-stage
integrators the rate at the half-step state), and is eroded when h_i reaches its own
size, the particle spacing dx, provided the flow still exceeds the threshold (tau_b >
tau_cr). So the rate, not the threshold alone, sets how fast the bed goes: under a
constant shear a grain goes after dx / (E / (rho_s (1 - n))) seconds. An eroded grain on
the bed is deposited when tau_b <= tau_cr, as in the Shields model (the pick-up function
says nothing about deposition); a grain eroded and deposited again starts from h = 0. A
grain on a bed steeper than its friction angle (k = 0, tau_cr = 0: no threshold to scale
T by) slides at once, as in the Shields model. h_i is the output field
``eroded_depth`` [m] and part of the checkpoint.

Porosity: n = ``SedimentProperties.porosity`` (paper Table 1: 0.53), the same porosity
that turns the paper's saturated density rho_sat = 1750 kg/m^3 into the grain density
rho_s = (rho_sat - n rho_w)/(1 - n) = 2595.7 kg/m^3; so rho_s (1 - n) = rho_sat - n rho_w
= 1220 kg/m^3, the dry bulk density of the bed. With Table 1 (D* = 2.50,
[(s - 1) g d50]^0.5 = 0.0396 m/s) E = 0.0446 T^1.5 kg/m^2/s, the bed goes down at
3.66e-5 T^1.5 m/s, and a 1 cm grain goes in 273 s at T = 1, 8.6 s at T = 10.

Scene: ``model = "van-rijn-pickup"`` with the Shields model's keys (``curve``,
``log_law``, ``slope``) and the grain data.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba

from . import _checks
from .model import Shields, ShieldsCriterion, shear_threshold_body

__all__ = ["VanRijnPickup", "VanRijnPickupTerm", "van_rijn_pickup_body", "pickup_rate_body"]

PICKUP_COEFFICIENT = 0.00033
"""van Rijn (1984) eq. (8) [-]."""


@dataclass(frozen=True, kw_only=True)
class VanRijnPickupTerm(ShieldsCriterion):
    """Plan entry of the pick-up erosion stage."""

    grain_size: float
    porosity: float
    name = "erosion pick-up (van Rijn 1984)"
    equation = ("exposed grain: h += E/(rho_s (1 - n)) dt, E = 0.00033 rho_s ((s-1) g d50)^0.5 "
                "D*^0.3 T^1.5, T = (tau_b - tau_cr)/tau_cr; eroded when h >= dx and tau_b > tau_cr")
    reference = "van Rijn 1984, J. Hydraul. Eng. 110(10) eq. 8; Shields shear as in Manenti et al. 2012"

    def describe(self):
        return (f"{super().describe()}; grain size {self.grain_size:g} m, porosity {self.porosity:g}")


@dataclass(frozen=True, kw_only=True)
class VanRijnPickup(Shields):
    """van Rijn's pick-up function on the Shields model's shear (module docstring).

    The Shields fields, and grain_size: the eroded depth [m] at which a grain leaves the
    bed (the scene's dx)."""

    grain_size: float
    key = "van-rijn-pickup"
    name = VanRijnPickupTerm.name
    equation = VanRijnPickupTerm.equation
    reference = VanRijnPickupTerm.reference
    grain_field = "eroded_depth"
    grain_unit = "m"

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "grain_size",
                           _checks.positive(type(self).__name__, "grain_size", self.grain_size, "m"))

    @classmethod
    def from_scene(cls, erosion, scene):
        return cls(**cls._shields_arguments(erosion), grain_size=scene.dx)

    @property
    def flux_coefficient(self) -> float:
        """A = 0.00033 rho_s [(s - 1) g d50]^0.5 D*^0.3 [kg/m^2/s], so that E = A T^1.5."""
        s = self.properties
        return (PICKUP_COEFFICIENT * s.rho_grain * math.sqrt((s.s - 1.0) * s.g * s.d50)
                * s.d_star ** 0.3)

    @property
    def dry_density(self) -> float:
        """rho_s (1 - n) [kg/m^3]: mass of grains per unit bed volume."""
        s = self.properties
        return s.rho_grain * (1.0 - s.porosity)

    def params(self) -> tuple[float, ...]:
        """(grain_size, A, rho_s (1 - n), *Shields.params())."""
        return (self.grain_size, self.flux_coefficient, self.dry_density) + super().params()

    def erosion_speed(self, tau_b: float, tau_c: float) -> float:
        """The bed's lowering speed E / (rho_s (1 - n)) [m/s] at the bed shear tau_b and
        critical shear tau_c [Pa] (0 at or below the threshold)."""
        tau_b = _checks.non_negative("VanRijnPickup.erosion_speed", "tau_b", tau_b, "Pa")
        tau_c = _checks.positive("VanRijnPickup.erosion_speed", "tau_c", tau_c, "Pa")
        return float(pickup_rate_body(tau_b, tau_c, self.flux_coefficient, self.dry_density))

    def term(self):
        s = self.properties
        return VanRijnPickupTerm(curve=self.curve, d50=s.d50, ks=s.ks, rho_grain=s.rho_grain,
                                 phi_deg=s.angle_of_repose_deg, slope=self.slope,
                                 log_law=self.law_name, shields_density=self.shields_density,
                                 slope_law=self.slope_law,
                                 grain_size=self.grain_size,
                                 porosity=s.porosity)

    def describe(self):
        return f"{super().describe()}; grain size {self.grain_size:g} m"


@numba.njit(cache=True)
def pickup_rate_body(tau_b, tau_c, A, dry):
    """E / (rho_s (1 - n)) [m/s] with E = A T^1.5 [kg/m^2/s], T = (tau_b - tau_c)/tau_c,
    for tau_b > tau_c > 0 [Pa]; 0 otherwise. A [kg/m^2/s], dry = rho_s (1 - n) [kg/m^3]."""
    if not (tau_b > tau_c and tau_c > 0.0):
        return 0.0
    T = (tau_b - tau_c) / tau_c
    return A * T ** 1.5 / dry


@numba.njit(cache=True)
def van_rijn_pickup_body(U, z, nu_b, rho_b, beta, gamma, speed_b, acc, P):
    """(erode, tau_b [Pa], tau_c [Pa], dh/dt [m/s]) for a grain with eroded depth acc [m]
    (ErosionModel body signature); P = VanRijnPickup.params()."""
    tau_b, tau_c = shear_threshold_body(U, z, nu_b, rho_b, beta, gamma, speed_b, P[3:])
    erode = tau_b > tau_c and (acc >= P[0] or not tau_c > 0.0)
    return erode, tau_b, tau_c, pickup_rate_body(tau_b, tau_c, P[1], P[2])


VanRijnPickup.body = staticmethod(van_rijn_pickup_body)
