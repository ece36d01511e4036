"""Equations of state: pressure, sound speed and the inverse p -> rho.

Every law is a small frozen, keyword-only dataclass.  It exists in two forms that must
agree to round-off:

* NumPy twins (``pressure``, ``sound_speed``, ``density``) for set-up, post-processing
  and tests; they are vectorised and broadcast ``rho`` (or ``p``) against ``e``;
* numba bodies (``pressure_body``, ``sound_speed_body``, ``density_body``), plain
  module-level ``@njit`` functions with the fixed signature ::

      p   = pressure_body(rho, e, params)
      c   = sound_speed_body(rho, e, params)
      rho = density_body(p, e, params)

  where ``rho`` [kg/m^3], ``e`` [J/kg], ``p`` [Pa] are float64 scalars and ``params`` is
  the flat float64 tuple returned by ``eos.params()`` (its layout is ``eos.param_names``;
  the length is fixed per class).  Barotropic laws ignore ``e`` (pass 0.0).

Conventions shared by all laws (SI units throughout):

* ``rho0`` is the reference density [kg/m^3]; for gases it is the initial density.
* ``e`` is the specific internal energy [J/kg]; ``needs_energy`` says whether p uses it.
* A density body returns NaN when no positive density reproduces the requested
  pressure (e.g. a pressure below the law's tension limit); the NumPy ``density`` raises
  ValueError instead, naming the offending pressure.
* Sound-speed bodies never return NaN for a positive density: a negative c^2 (a state
  outside the law's stable range) is clamped to 0.  Laws with a power or a 1/rho in the
  formula return NaN for rho <= 0.

The thermodynamic sound speed of an energy-dependent law p(rho, e) is

    c^2 = (dp/drho)_e + (p / rho^2) (dp/de)_rho,

which follows from de = (p / rho^2) drho along an isentrope (first law, ds = 0).

Scene files name the laws through ``EOS_TYPES`` and are read with ``eos_from_dict``.
"""
from __future__ import annotations

import abc
import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, Callable, ClassVar, Mapping

import numba
import numpy as np

__all__ = [
    "EquationOfState",
    "LinearWeaklyCompressible",
    "Tait",
    "IdealGas",
    "StiffenedGas",
    "JWL",
    "EOS_TYPES",
    "eos_from_dict",
]


# --------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------

def _as_real(owner: str, name: str, value: Any) -> float:
    """Return ``value`` as a finite float or raise ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{owner}: {name} must be a real number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{owner}: {name} must be finite, got {value!r}")
    return out


def _check_gt(owner: str, name: str, value: float, bound: float, what: str = "") -> None:
    if not value > bound:
        hint = f" ({what})" if what else ""
        raise ValueError(f"{owner}: {name} must be > {bound:g}{hint}, got {value!r}")


def _check_ge(owner: str, name: str, value: float, bound: float, what: str = "") -> None:
    if not value >= bound:
        hint = f" ({what})" if what else ""
        raise ValueError(f"{owner}: {name} must be >= {bound:g}{hint}, got {value!r}")


# --------------------------------------------------------------------------------------
# base class
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, kw_only=True)
class EquationOfState(abc.ABC):
    """Abstract equation of state p = p(rho[, e]).

    Fields
    ------
    rho0 : reference density [kg/m^3] (for gases: the initial density).

    Class attributes
    ----------------
    needs_energy : True if the pressure depends on the specific internal energy e.
    param_names : names of the entries of ``params()``, in order.
    pressure_body, sound_speed_body, density_body : numba dispatchers, see module doc.
    """

    needs_energy: ClassVar[bool]
    param_names: ClassVar[tuple[str, ...]]
    pressure_body: ClassVar[Callable[..., float]]
    sound_speed_body: ClassVar[Callable[..., float]]
    density_body: ClassVar[Callable[..., float]]

    rho0: float

    # -- validation ------------------------------------------------------------------

    def __post_init__(self) -> None:
        owner = type(self).__name__
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _as_real(owner, f.name, getattr(self, f.name)))
        _check_gt(owner, "rho0", self.rho0, 0.0, "reference density in kg/m^3")
        self._validate(owner)

    def _validate(self, owner: str) -> None:  # pragma: no cover - overridden
        """Law-specific checks; fields are already finite floats."""

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:
        """Pretty-printer hook (IPython, hypothesis reports): the dataclass repr."""
        printer.text(repr(self))

    # -- parameters for the numba bodies ---------------------------------------------

    def params(self) -> tuple[float, ...]:
        """Flat float tuple for the numba bodies, laid out as ``param_names``."""
        return tuple(float(getattr(self, name)) for name in self.param_names)

    # -- NumPy twins -----------------------------------------------------------------

    def _energy(self, e: Any, what: str) -> np.ndarray | None:
        if not self.needs_energy:
            return None
        if e is None:
            raise ValueError(
                f"{type(self).__name__}.{what}: e (specific internal energy in J/kg) is "
                "required because this law depends on it"
            )
        return np.asarray(e, dtype=float)

    def pressure(self, rho: Any, e: Any = None) -> np.ndarray:
        """Pressure p [Pa] at density ``rho`` [kg/m^3] (and energy ``e`` [J/kg])."""
        rho = np.asarray(rho, dtype=float)
        e_arr = self._energy(e, "pressure")
        with np.errstate(all="ignore"):
            return np.asarray(self._pressure(rho, e_arr), dtype=float)

    def sound_speed(self, rho: Any, e: Any = None) -> np.ndarray:
        """Sound speed c [m/s] at density ``rho`` [kg/m^3] (and energy ``e`` [J/kg])."""
        rho = np.asarray(rho, dtype=float)
        e_arr = self._energy(e, "sound_speed")
        with np.errstate(all="ignore"):
            return np.asarray(self._sound_speed(rho, e_arr), dtype=float)

    def density(self, p: Any, e: Any = None) -> np.ndarray:
        """Inverse of ``pressure``: the density rho [kg/m^3] with p(rho[, e]) = ``p``.

        Raises ValueError if some pressure has no positive density under this law.
        """
        p = np.asarray(p, dtype=float)
        e_arr = self._energy(e, "density")
        with np.errstate(all="ignore"):
            rho = np.asarray(self._density(p, e_arr), dtype=float)
        bad = ~(np.isfinite(rho) & (rho > 0.0))
        if np.any(bad):
            pb = float(np.broadcast_to(p, rho.shape)[bad].flat[0])
            msg = f"{type(self).__name__}.density: no positive density gives p = {pb!r} Pa"
            if e_arr is not None:
                eb = float(np.broadcast_to(e_arr, rho.shape)[bad].flat[0])
                msg += f" at e = {eb!r} J/kg"
            raise ValueError(msg + f" ({self!r})")
        return rho

    def reference_sound_speed(self) -> float:
        """Sound speed [m/s] at rest, for the CFL time-step estimate.

        Barotropic laws: c(rho0).  Energy laws: c(rho0, e0) with the initial specific
        internal energy field ``e0``; a law without ``e0`` raises ValueError.
        """
        if self.needs_energy:
            e0 = getattr(self, "e0", None)
            if e0 is None:
                raise ValueError(
                    f"{type(self).__name__}.reference_sound_speed: the law depends on e but "
                    "has no initial specific internal energy e0"
                )
            return float(self.sound_speed(self.rho0, e0))
        return float(self.sound_speed(self.rho0))

    @abc.abstractmethod
    def _pressure(self, rho: np.ndarray, e: np.ndarray | None) -> np.ndarray: ...

    @abc.abstractmethod
    def _sound_speed(self, rho: np.ndarray, e: np.ndarray | None) -> np.ndarray: ...

    @abc.abstractmethod
    def _density(self, p: np.ndarray, e: np.ndarray | None) -> np.ndarray: ...


# --------------------------------------------------------------------------------------
# barotropic laws
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, kw_only=True)
class LinearWeaklyCompressible(EquationOfState):
    """Linear weakly-compressible law of Manenti et al. ("SPH modeling of rapid
    multiphase flows and shock wave propagation")::

        p   = p0 + eps (rho - rho0) / rho0          [Pa]
        c^2 = eps / rho0   (constant)               [m^2/s^2]
        rho = rho0 (1 + (p - p0) / eps)             (inverse)

    Fields: ``rho0`` [kg/m^3] reference density; ``eps`` [Pa] compressibility (bulk)
    modulus, paper Table 1: 1.0e6 Pa water, 1.75e6 Pa sediment; ``p0`` [Pa] pressure at
    rho0 (default 0).  ``from_sound_speed(rho0=, c0=)`` sets eps = rho0 c0^2.

    params = (rho0, eps, p0).  The density body returns NaN for p <= p0 - eps.
    """

    needs_energy: ClassVar[bool] = False
    param_names: ClassVar[tuple[str, ...]] = ("rho0", "eps", "p0")

    eps: float
    p0: float = 0.0

    def _validate(self, owner: str) -> None:
        _check_gt(owner, "eps", self.eps, 0.0, "compressibility modulus in Pa")

    @classmethod
    def from_sound_speed(
        cls, rho0: float, c0: float, p0: float = 0.0
    ) -> "LinearWeaklyCompressible":
        """Build from a sound speed c0 [m/s]: eps = rho0 c0^2 [Pa]."""
        rho0 = _as_real(cls.__name__, "rho0", rho0)
        c0 = _as_real(cls.__name__, "c0", c0)
        _check_gt(cls.__name__, "c0", c0, 0.0, "sound speed in m/s")
        return cls(rho0=rho0, eps=rho0 * c0 * c0, p0=p0)

    def _pressure(self, rho, e):
        return self.p0 + self.eps * (rho - self.rho0) / self.rho0

    def _sound_speed(self, rho, e):
        return np.full(np.shape(rho), math.sqrt(self.eps / self.rho0))

    def _density(self, p, e):
        rho = self.rho0 * (1.0 + (p - self.p0) / self.eps)
        return np.where(rho > 0.0, rho, np.nan)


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
    returns NaN for p <= p0 - B.
    """

    needs_energy: ClassVar[bool] = False
    param_names: ClassVar[tuple[str, ...]] = ("rho0", "c0", "gamma", "p0", "B")

    c0: float
    gamma: float = 7.0
    p0: float = 0.0

    def _validate(self, owner: str) -> None:
        _check_gt(owner, "c0", self.c0, 0.0, "sound speed in m/s")
        _check_gt(owner, "gamma", self.gamma, 0.0, "dimensionless exponent, typically 1-10")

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


# --------------------------------------------------------------------------------------
# energy-dependent laws
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, kw_only=True)
class IdealGas(EquationOfState):
    """Ideal (calorically perfect) gas::

        p   = (gamma - 1) rho e                     [Pa]
        c   = sqrt(gamma (gamma - 1) e)             [m/s]
        rho = p / ((gamma - 1) e)                   (inverse)

    A negative e (possible after a large explicit energy step) is clamped to 0 in the
    pressure and sound speed, so p >= 0 and c is real; the density body returns NaN when
    the clamped e is 0 or p <= 0.

    Fields: ``gamma`` [-] ratio of specific heats (> 1, default 1.4); ``rho0`` [kg/m^3]
    initial density; ``e0`` [J/kg] initial specific internal energy (> 0).  Manenti et
    al.'s detonated TNT: rho0 = 1630, e0 = 4.29e6 -> p0 = 2.797 GPa, c0 = 1550 m/s.

    params = (gamma, rho0, e0).
    """

    needs_energy: ClassVar[bool] = True
    param_names: ClassVar[tuple[str, ...]] = ("gamma", "rho0", "e0")

    gamma: float = 1.4
    e0: float

    def _validate(self, owner: str) -> None:
        _check_gt(owner, "gamma", self.gamma, 1.0, "ratio of specific heats")
        _check_gt(owner, "e0", self.e0, 0.0, "initial specific internal energy in J/kg")

    def vacuum_front_speed(self, e: float | None = None) -> float:
        """Speed [m/s] of the front of a gas at rest expanding into vacuum (centred
        rarefaction, e.g. Zel'dovich & Raizer): u = 2 c / (gamma - 1), with c at ``e``
        (default e0)."""
        c = float(self.sound_speed(self.rho0, self.e0 if e is None else e))
        return 2.0 * c / (self.gamma - 1.0)

    def _pressure(self, rho, e):
        return (self.gamma - 1.0) * rho * np.maximum(e, 0.0)

    def _sound_speed(self, rho, e):
        c = np.sqrt(self.gamma * (self.gamma - 1.0) * np.maximum(e, 0.0))
        return c + np.zeros(np.shape(rho))

    def _density(self, p, e):
        ec = np.maximum(e, 0.0)
        ok = (ec > 0.0) & (p > 0.0)
        return np.where(ok, p / ((self.gamma - 1.0) * np.where(ok, ec, 1.0)), np.nan)


@dataclass(frozen=True, kw_only=True)
class StiffenedGas(EquationOfState):
    """Stiffened gas (Harlow & Amsden 1971, LANL report LA-4700; Saurel & Abgrall 1999,
    J. Comput. Phys. 150, 425-467)::

        p   = (gamma - 1) rho e - gamma p_inf               [Pa]
        c^2 = gamma (p + p_inf) / rho                        [m^2/s^2]
            = gamma (gamma - 1) (e - p_inf / rho)
        rho = (p + gamma p_inf) / ((gamma - 1) e)            (inverse)

    A state with p < -p_inf has c^2 < 0; the sound speed is clamped to 0 there.  Bodies
    return NaN for the sound speed at rho <= 0 and for the density when e <= 0 or
    p <= -gamma p_inf.

    Fields: ``gamma`` [-] (> 1); ``p_inf`` [Pa] stiffening pressure (>= 0; 0 is the ideal
    gas; water e.g. gamma = 4.4, p_inf = 6e8 Pa); ``rho0`` [kg/m^3] initial density;
    ``e0`` [J/kg] initial specific internal energy, > p_inf / rho0 so that c(rho0, e0) > 0.

    params = (gamma, p_inf, rho0, e0).
    """

    needs_energy: ClassVar[bool] = True
    param_names: ClassVar[tuple[str, ...]] = ("gamma", "p_inf", "rho0", "e0")

    gamma: float
    p_inf: float
    e0: float

    def _validate(self, owner: str) -> None:
        _check_gt(owner, "gamma", self.gamma, 1.0, "ratio of specific heats")
        _check_ge(owner, "p_inf", self.p_inf, 0.0, "stiffening pressure in Pa")
        _check_gt(owner, "e0", self.e0, 0.0, "initial specific internal energy in J/kg")
        lim = self.p_inf / self.rho0
        if not self.e0 > lim:
            raise ValueError(
                f"{owner}: e0 must be > p_inf/rho0 = {lim:g} J/kg so that "
                f"c^2 = gamma (p + p_inf)/rho > 0 at rest, got {self.e0!r}"
            )

    def _pressure(self, rho, e):
        return (self.gamma - 1.0) * rho * e - self.gamma * self.p_inf

    def _sound_speed(self, rho, e):
        p = self._pressure(rho, e)
        pos = rho > 0.0
        c2 = self.gamma * (p + self.p_inf) / np.where(pos, rho, 1.0)
        return np.where(pos, np.sqrt(np.maximum(c2, 0.0)), np.nan)

    def _density(self, p, e):
        num = p + self.gamma * self.p_inf
        ok = (e > 0.0) & (num > 0.0)
        return np.where(ok, num / ((self.gamma - 1.0) * np.where(ok, e, 1.0)), np.nan)


@dataclass(frozen=True, kw_only=True)
class JWL(EquationOfState):
    """Jones-Wilkins-Lee law for detonation products (Lee, Hornig & Kury 1968, UCRL-50422)::

        p = A (1 - omega rho/(R1 rho0)) exp(-R1 rho0/rho)
          + B (1 - omega rho/(R2 rho0)) exp(-R2 rho0/rho) + omega rho e        [Pa]

    Sound speed from c^2 = (dp/drho)_e + (p/rho^2)(dp/de)_rho with (dp/de)_rho = omega rho
    and, writing v = rho0/rho (relative volume),

        (dp/drho)_e = (A/rho0) exp(-R1 v) (R1 v^2 - omega v - omega/R1)
                    + (B/rho0) exp(-R2 v) (R2 v^2 - omega v - omega/R2) + omega e,

    so c^2 = (dp/drho)_e + omega p / rho, clamped to >= 0.  Bodies return NaN for rho <= 0.

    The inverse rho(p, e) has no closed form; it is found by a safeguarded Newton
    iteration: the root is bracketed by doubling/halving from rho0, then Newton steps on
    p(rho) - p_target that leave the bracket are replaced by bisection (at most 200
    steps, relative tolerance 4 ulp).  The density body returns NaN (the NumPy ``density``
    raises) if no bracket exists (e.g. p <= 0, or p above the law's maximum at this e) or
    if the root lies on a branch with (dp/drho)_e <= 0 (non-monotone law).

    Fields: ``rho0`` [kg/m^3] explosive density; ``A``, ``B`` [Pa]; ``R1``, ``R2``,
    ``omega`` [-]; ``e0`` [J/kg] initial specific internal energy (E0 = rho0 e0 [J/m^3]
    per unit initial volume).  TNT of Liu et al. 2003 (Comput. Fluids 32, 305-322):
    ``JWL.tnt_liu2003()``.

    params = (rho0, A, B, R1, R2, omega, e0).
    """

    needs_energy: ClassVar[bool] = True
    param_names: ClassVar[tuple[str, ...]] = ("rho0", "A", "B", "R1", "R2", "omega", "e0")

    A: float
    B: float
    R1: float
    R2: float
    omega: float
    e0: float

    def _validate(self, owner: str) -> None:
        _check_gt(owner, "A", self.A, 0.0, "JWL constant in Pa")
        _check_gt(owner, "B", self.B, 0.0, "JWL constant in Pa")
        _check_gt(owner, "R1", self.R1, 0.0, "dimensionless JWL constant")
        _check_gt(owner, "R2", self.R2, 0.0, "dimensionless JWL constant")
        _check_gt(owner, "omega", self.omega, 0.0, "Grueneisen coefficient")
        _check_ge(owner, "e0", self.e0, 0.0, "initial specific internal energy in J/kg")

    @classmethod
    def tnt_liu2003(cls) -> "JWL":
        """TNT of Liu et al. (2003): A = 3.712e11 Pa, B = 3.231e9 Pa, R1 = 4.15,
        R2 = 0.95, omega = 0.30, rho0 = 1630 kg/m^3, E0 = rho0 e0 = 7.0e9 J/m^3."""
        rho0 = 1630.0
        return cls(rho0=rho0, A=3.712e11, B=3.231e9, R1=4.15, R2=0.95, omega=0.30,
                   e0=7.0e9 / rho0)

    # NumPy twins ----------------------------------------------------------------------

    def _p_np(self, rho, e):
        """Pressure for rho > 0 (no guard)."""
        v = self.rho0 / rho
        w = self.omega
        return (self.A * (1.0 - w / (self.R1 * v)) * np.exp(-self.R1 * v)
                + self.B * (1.0 - w / (self.R2 * v)) * np.exp(-self.R2 * v)
                + w * rho * e)

    def _dpdrho_np(self, rho, e):
        """(dp/drho)_e for rho > 0 (no guard)."""
        v = self.rho0 / rho
        w = self.omega
        R1, R2 = self.R1, self.R2
        return (self.A / self.rho0 * np.exp(-R1 * v) * (R1 * v * v - w * v - w / R1)
                + self.B / self.rho0 * np.exp(-R2 * v) * (R2 * v * v - w * v - w / R2)
                + w * e)

    def _pressure(self, rho, e):
        rho, e = np.broadcast_arrays(rho, e)
        pos = rho > 0.0
        return np.where(pos, self._p_np(np.where(pos, rho, self.rho0), e), np.nan)

    def _sound_speed(self, rho, e):
        rho, e = np.broadcast_arrays(rho, e)
        pos = rho > 0.0
        r = np.where(pos, rho, self.rho0)
        c2 = self._dpdrho_np(r, e) + self.omega * self._p_np(r, e) / r
        return np.where(pos, np.sqrt(np.maximum(c2, 0.0)), np.nan)

    def _density(self, p, e):
        p, e = np.broadcast_arrays(p, e)
        p = p.astype(float)
        e = e.astype(float)
        shape = p.shape
        lo = np.full(shape, self.rho0)
        hi = np.full(shape, self.rho0)
        f0 = self._p_np(lo, e) - p
        ok = np.isfinite(f0)
        # bracket: p(lo) <= p <= p(hi)
        need = ok & (f0 < 0.0)
        for _ in range(_JWL_MAX_BRACKET):
            if not need.any():
                break
            lo = np.where(need, hi, lo)
            hi = np.where(need, 2.0 * hi, hi)
            need &= ~(self._p_np(hi, e) - p >= 0.0)
        ok &= ~need
        need = ok & (f0 > 0.0)
        for _ in range(_JWL_MAX_BRACKET):
            if not need.any():
                break
            hi = np.where(need, lo, hi)
            lo = np.where(need, 0.5 * lo, lo)
            need &= ~(self._p_np(lo, e) - p <= 0.0)
        ok &= ~need
        # safeguarded Newton
        rho = np.where(f0 < 0.0, lo, hi)
        active = ok & (f0 != 0.0)
        for _ in range(_JWL_MAX_NEWTON):
            if not active.any():
                break
            f = self._p_np(rho, e) - p
            d = self._dpdrho_np(rho, e)
            hit = active & (f == 0.0)
            active &= ~hit
            lo = np.where(active & (f < 0.0), rho, lo)
            hi = np.where(active & (f > 0.0), rho, hi)
            newton = rho - f / np.where(d > 0.0, d, 1.0)
            conv = active & (d > 0.0) & (np.abs(newton - rho) <= _JWL_RTOL * rho)
            use_newton = (d > 0.0) & (newton > lo) & (newton < hi)
            new = np.where(use_newton | conv, newton, 0.5 * (lo + hi))
            conv |= active & (hi - lo <= _JWL_RTOL * rho)
            rho = np.where(active, new, rho)
            active &= ~conv
        ok &= self._dpdrho_np(rho, e) > 0.0
        return np.where(ok, rho, np.nan)


# --------------------------------------------------------------------------------------
# scene-file construction
# --------------------------------------------------------------------------------------

EOS_TYPES: dict[str, type[EquationOfState]] = {
    "linear": LinearWeaklyCompressible,
    "tait": Tait,
    "ideal-gas": IdealGas,
    "stiffened-gas": StiffenedGas,
    "jwl": JWL,
}


def eos_from_dict(d: Mapping[str, Any], where: str) -> EquationOfState:
    """Build an equation of state from a scene-file table.

    ``d`` holds ``law`` (a key of ``EOS_TYPES``) and the law's fields, e.g.
    ``{"law": "tait", "rho0": 1000, "c0": 30, "gamma": 7}``.  For ``"linear"`` a sound
    speed ``c0`` [m/s] may be given instead of ``eps`` (eps = rho0 c0^2).  Every error is a
    ValueError starting with ``where`` (e.g. ``"scene.toml: phases.water.eos"``) and naming
    the offending key and what was expected.
    """
    if not isinstance(d, Mapping):
        raise ValueError(f"{where}: expected a table with a 'law' key, got {type(d).__name__}")
    known = ", ".join(repr(k) for k in EOS_TYPES)
    if "law" not in d:
        raise ValueError(f"{where}: missing key 'law' (expected one of {known})")
    law = d["law"]
    if not isinstance(law, str) or law not in EOS_TYPES:
        raise ValueError(f"{where}: unknown law {law!r} for key 'law' (expected one of {known})")
    cls = EOS_TYPES[law]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    allowed = set(fields)
    values = {k: v for k, v in d.items() if k != "law"}
    use_c0 = cls is LinearWeaklyCompressible and "c0" in values
    if use_c0:
        allowed = (allowed - {"eps"}) | {"c0"}
        if "eps" in values:
            raise ValueError(f"{where}: give either 'eps' or 'c0' for law 'linear', not both")
    for key in values:
        if key not in allowed:
            exp = ", ".join(repr(k) for k in sorted(allowed))
            raise ValueError(f"{where}: unknown key {key!r} for law {law!r} (expected {exp})")
    for key in sorted(allowed):
        required = key == "c0" or (
            fields[key].default is dataclasses.MISSING
            and fields[key].default_factory is dataclasses.MISSING
        )
        if required and key not in values:
            raise ValueError(f"{where}: missing key {key!r} for law {law!r}")
    for key, v in values.items():
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise ValueError(f"{where}: key {key!r} must be a number, got {v!r}")
    try:
        if use_c0:
            return LinearWeaklyCompressible.from_sound_speed(**values)
        return cls(**values)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


# --------------------------------------------------------------------------------------
# numba bodies: (rho or p, e, params) -> float, params laid out as cls.param_names
# --------------------------------------------------------------------------------------

_JWL_MAX_BRACKET = 200   # doublings / halvings from rho0 when bracketing the root
_JWL_MAX_NEWTON = 200    # safeguarded Newton steps
_JWL_RTOL = 4.0 * 2.220446049250313e-16


@numba.njit
def _linear_pressure(rho, e, params):
    rho0, eps, p0 = params[0], params[1], params[2]
    return p0 + eps * (rho - rho0) / rho0


@numba.njit
def _linear_sound_speed(rho, e, params):
    rho0, eps, p0 = params[0], params[1], params[2]
    return math.sqrt(eps / rho0)


@numba.njit
def _linear_density(p, e, params):
    rho0, eps, p0 = params[0], params[1], params[2]
    rho = rho0 * (1.0 + (p - p0) / eps)
    if rho > 0.0:
        return rho
    return math.nan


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


@numba.njit
def _ideal_gas_pressure(rho, e, params):
    gamma, rho0, e0 = params[0], params[1], params[2]
    return (gamma - 1.0) * rho * max(e, 0.0)


@numba.njit
def _ideal_gas_sound_speed(rho, e, params):
    gamma, rho0, e0 = params[0], params[1], params[2]
    return math.sqrt(gamma * (gamma - 1.0) * max(e, 0.0))


@numba.njit
def _ideal_gas_density(p, e, params):
    gamma, rho0, e0 = params[0], params[1], params[2]
    ec = max(e, 0.0)
    if not (ec > 0.0 and p > 0.0):
        return math.nan
    return p / ((gamma - 1.0) * ec)


@numba.njit
def _stiffened_gas_pressure(rho, e, params):
    gamma, p_inf, rho0, e0 = params[0], params[1], params[2], params[3]
    return (gamma - 1.0) * rho * e - gamma * p_inf


@numba.njit
def _stiffened_gas_sound_speed(rho, e, params):
    gamma, p_inf, rho0, e0 = params[0], params[1], params[2], params[3]
    if not rho > 0.0:
        return math.nan
    p = (gamma - 1.0) * rho * e - gamma * p_inf
    c2 = gamma * (p + p_inf) / rho
    return math.sqrt(max(c2, 0.0))


@numba.njit
def _stiffened_gas_density(p, e, params):
    gamma, p_inf, rho0, e0 = params[0], params[1], params[2], params[3]
    num = p + gamma * p_inf
    if not (e > 0.0 and num > 0.0):
        return math.nan
    return num / ((gamma - 1.0) * e)


@numba.njit
def _jwl_p(rho, e, params):
    """JWL pressure for rho > 0 (no guard)."""
    rho0, A, B, R1, R2, omega, e0 = params[0], params[1], params[2], params[3], params[4], params[5], params[6]
    v = rho0 / rho
    return (A * (1.0 - omega / (R1 * v)) * math.exp(-R1 * v)
            + B * (1.0 - omega / (R2 * v)) * math.exp(-R2 * v)
            + omega * rho * e)


@numba.njit
def _jwl_dpdrho(rho, e, params):
    """JWL (dp/drho)_e for rho > 0 (no guard)."""
    rho0, A, B, R1, R2, omega, e0 = params[0], params[1], params[2], params[3], params[4], params[5], params[6]
    v = rho0 / rho
    return (A / rho0 * math.exp(-R1 * v) * (R1 * v * v - omega * v - omega / R1)
            + B / rho0 * math.exp(-R2 * v) * (R2 * v * v - omega * v - omega / R2)
            + omega * e)


@numba.njit
def _jwl_pressure(rho, e, params):
    if not rho > 0.0:
        return math.nan
    return _jwl_p(rho, e, params)


@numba.njit
def _jwl_sound_speed(rho, e, params):
    if not rho > 0.0:
        return math.nan
    omega = params[5]
    c2 = _jwl_dpdrho(rho, e, params) + omega * _jwl_p(rho, e, params) / rho
    return math.sqrt(max(c2, 0.0))


@numba.njit
def _jwl_density(p, e, params):
    rho0 = params[0]
    f0 = _jwl_p(rho0, e, params) - p
    if f0 == 0.0:
        return rho0
    if not (f0 < 0.0 or f0 > 0.0):  # NaN input
        return math.nan
    lo = rho0
    hi = rho0
    found = False
    if f0 < 0.0:
        for _ in range(_JWL_MAX_BRACKET):
            lo = hi
            hi = 2.0 * hi
            if _jwl_p(hi, e, params) - p >= 0.0:
                found = True
                break
        rho = lo
    else:
        for _ in range(_JWL_MAX_BRACKET):
            hi = lo
            lo = 0.5 * lo
            if _jwl_p(lo, e, params) - p <= 0.0:
                found = True
                break
        rho = hi
    if not found:
        return math.nan
    for _ in range(_JWL_MAX_NEWTON):
        f = _jwl_p(rho, e, params) - p
        if f == 0.0:
            break
        d = _jwl_dpdrho(rho, e, params)
        if f < 0.0:
            lo = rho
        else:
            hi = rho
        if d > 0.0:
            new = rho - f / d
            if abs(new - rho) <= _JWL_RTOL * rho:
                rho = new
                break
            if not (lo < new < hi):
                new = 0.5 * (lo + hi)
        else:
            new = 0.5 * (lo + hi)
        if hi - lo <= _JWL_RTOL * rho:
            rho = new
            break
        rho = new
    if not _jwl_dpdrho(rho, e, params) > 0.0:
        return math.nan
    return rho


# bind the bodies (staticmethod: a numba dispatcher would otherwise bind like a method)
# Fused state bodies: (p, c) from rho and (rho, c) from p in one call, sharing the
# transcendental functions (used by the generated equation-of-state stages; the separate
# bodies above are their reference, and tests/test_eos.py compares the two).
@numba.njit(inline="always")
def _tait_state(rho, e, params):
    rho0, c0, gamma, p0, B = params[0], params[1], params[2], params[3], params[4]
    if not rho > 0.0:
        return math.nan, math.nan
    x = (rho - rho0) / rho0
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


LinearWeaklyCompressible.pressure_body = staticmethod(_linear_pressure)
LinearWeaklyCompressible.sound_speed_body = staticmethod(_linear_sound_speed)
LinearWeaklyCompressible.density_body = staticmethod(_linear_density)
Tait.pressure_body = staticmethod(_tait_pressure)
Tait.sound_speed_body = staticmethod(_tait_sound_speed)
Tait.density_body = staticmethod(_tait_density)
IdealGas.pressure_body = staticmethod(_ideal_gas_pressure)
IdealGas.sound_speed_body = staticmethod(_ideal_gas_sound_speed)
IdealGas.density_body = staticmethod(_ideal_gas_density)
StiffenedGas.pressure_body = staticmethod(_stiffened_gas_pressure)
StiffenedGas.sound_speed_body = staticmethod(_stiffened_gas_sound_speed)
StiffenedGas.density_body = staticmethod(_stiffened_gas_density)
JWL.pressure_body = staticmethod(_jwl_pressure)
JWL.sound_speed_body = staticmethod(_jwl_sound_speed)
JWL.density_body = staticmethod(_jwl_density)

Tait.state_body = staticmethod(_tait_state)
Tait.density_state_body = staticmethod(_tait_density_state)
