"""Tait law for weakly-compressible liquids, with the fused state bodies used by the
generated equation-of-state stages."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np

from .base import EquationOfState, check_gt

__all__ = ["Tait"]


# numba bodies: (rho or p, e, params) with params = (rho0, c0, gamma, p0, B)

@numba.njit
def _tait_pressure(rho, e, params):
    rho0, c0, gamma, p0, B = params[0], params[1], params[2], params[3], params[4]
    if not rho > 0.0:
        return math.nan
    return B * math.expm1(gamma * math.log1p((rho - rho0) / rho0)) + p0


@numba.njit
def _tait_sound_speed(rho, e, params):
    rho0, c0, gamma, p0, B = params[0], params[1], params[2], params[3], params[4]
    if not rho > 0.0:
        return math.nan
    return c0 * math.sqrt(math.pow(rho / rho0, gamma - 1.0))


@numba.njit
def _tait_density(p, e, params):
    rho0, c0, gamma, p0, B = params[0], params[1], params[2], params[3], params[4]
    y = (p - p0) / B
    if not y > -1.0:
        return math.nan
    return rho0 * math.exp(math.log1p(y) / gamma)


# Fused state bodies: (p, c) from rho and (rho, c) from p in one call, sharing the
# transcendental functions.  The separate bodies above are their reference
# (tests/test_eos.py compares the two).

@numba.njit(inline="always")
def _tait_state(rho, e, params):
    rho0, c0, gamma, p0, B = params[0], params[1], params[2], params[3], params[4]
    if not rho > 0.0:
        return math.nan, math.nan
    x = (rho - rho0) / rho0
    if gamma == 7.0:
        # water's exponent: r^7 - 1 = x (1 + r + ... + r^6) with r = 1 + x, c = c0 r^3;
        # products only (no libm call) and no cancellation near r = 1
        r = 1.0 + x
        r3 = r * r * r
        t = x * ((1.0 + r + r * r) * (1.0 + r3) + r3 * r3)
        return B * t + p0, c0 * r3
    t = math.expm1(gamma * math.log1p(x))          # (rho/rho0)^gamma - 1
    return B * t + p0, c0 * math.sqrt((1.0 + t) / (1.0 + x))


@numba.njit(inline="always")
def _tait_density_state(p, e, params):
    rho0, c0, gamma, p0, B = params[0], params[1], params[2], params[3], params[4]
    y = (p - p0) / B
    if not y > -1.0:
        return math.nan, math.nan
    r = math.exp(math.log1p(y) / gamma)            # rho/rho0
    return rho0 * r, c0 * math.sqrt((1.0 + y) / r)


@dataclass(frozen=True, kw_only=True)
class Tait(EquationOfState):
    """Tait law (Batchelor 1967, *An Introduction to Fluid Dynamics*; Monaghan 1994,
    J. Comput. Phys. 110, 399-406)::

        B   = rho0 c0^2 / gamma                              [Pa]
        p   = B ((rho / rho0)^gamma - 1) + p0                [Pa]
        c^2 = c0^2 (rho / rho0)^(gamma - 1)                  [m^2/s^2]
        rho = rho0 (1 + (p - p0) / B)^(1 / gamma)            (inverse)

    Fields: ``rho0`` [kg/m^3]; ``c0`` [m/s] sound speed at rho0; ``gamma`` [-] stiffness
    exponent (> 0; 7 for water, 1.4-7 in explosion studies); ``p0`` [Pa] background
    pressure (default 0).

    (rho/rho0)^gamma - 1 is evaluated as expm1(gamma log1p((rho - rho0)/rho0)), which
    keeps full relative precision in p - p0 for the small density deviations of
    weakly-compressible flow (|rho/rho0 - 1| ~ 1e-3 or less); the inverse likewise uses
    rho0 exp(log1p((p - p0)/B) / gamma).

    params = (rho0, c0, gamma, p0, B).  Bodies return NaN for rho <= 0; the density body
    returns NaN for p <= p0 - B.  ``state_body`` / ``density_state_body`` return (p, c)
    and (rho, c) in one call.
    """

    law: ClassVar[str] = "tait"
    needs_energy: ClassVar[bool] = False
    param_names: ClassVar[tuple[str, ...]] = ("rho0", "c0", "gamma", "p0", "B")
    # staticmethod: a numba dispatcher would otherwise bind like a method
    pressure_body = staticmethod(_tait_pressure)
    sound_speed_body = staticmethod(_tait_sound_speed)
    density_body = staticmethod(_tait_density)
    state_body = staticmethod(_tait_state)
    density_state_body = staticmethod(_tait_density_state)

    c0: float
    gamma: float = 7.0
    p0: float = 0.0

    def _validate(self, owner: str) -> None:
        check_gt(owner, "c0", self.c0, 0.0, "sound speed in m/s")
        check_gt(owner, "gamma", self.gamma, 0.0, "dimensionless exponent, typically 1-10")

    @property
    def B(self) -> float:
        """Pressure constant B = rho0 c0^2 / gamma [Pa]."""
        return self.rho0 * self.c0 * self.c0 / self.gamma

    def _pressure(self, rho, e):
        pos = rho > 0.0
        x = (np.where(pos, rho, self.rho0) - self.rho0) / self.rho0
        return np.where(pos, self.B * np.expm1(self.gamma * np.log1p(x)) + self.p0, np.nan)

    def _sound_speed(self, rho, e):
        pos = rho > 0.0
        r = np.where(pos, rho, self.rho0) / self.rho0
        return np.where(pos, self.c0 * np.sqrt(r ** (self.gamma - 1.0)), np.nan)

    def _density(self, p, e):
        y = (p - self.p0) / self.B
        pos = y > -1.0
        y = np.where(pos, y, 0.0)
        return np.where(pos, self.rho0 * np.exp(np.log1p(y) / self.gamma), np.nan)
