"""SPH smoothing kernels: cubic spline, quintic spline and Wendland C2.

Convention (all kernels, dimension d in {1, 2, 3})::

    W(r, h)   = sigma_d / h**d     * f(q),      q = r / h
    dW/dr     = sigma_d / h**(d+1) * f'(q),     f' = df/dq

``r`` is a distance [m], ``h`` the smoothing length [m]; W has units [m**-d] and dW/dr
[m**-(d+1)]. ``f`` is dimensionless and vanishes for ``q >= support``. ``sigma_d`` makes
the integral of W over R**d equal to 1.

Every kernel exists twice:

* a NumPy "slow twin" (:meth:`Kernel.W`, :meth:`Kernel.dWdr`, :meth:`Kernel.gradW`),
  vectorised with ``np.where`` and used for reference, plotting and tests;
* scalar, branch-based numba bodies ``f(q)`` and ``df(q)`` (module level, private names,
  bottom of this file), returned by :meth:`Kernel.bodies` for the generated loops. The
  bodies do not include ``sigma_d / h**d``; the caller multiplies by it.

The twins never call the bodies, so the tests can compare one against the other. Both
evaluate the same algebraic expression with the same operation order.
"""
from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np

__all__ = [
    "Kernel",
    "CubicSpline",
    "QuinticSpline",
    "WendlandC2",
    "KERNELS",
    "kernel_from_name",
]


@dataclass(frozen=True, kw_only=True)
class Kernel(abc.ABC):
    """Abstract radial SPH kernel W(r, h) = sigma_d / h**d * f(r / h).

    Subclasses define ``name``, ``support`` (support radius in units of h), the
    normalisations ``_sigmas = (sigma_1, sigma_2, sigma_3)``, the NumPy shape functions
    ``_f_np`` / ``_df_np`` and :meth:`bodies`.
    """

    name: ClassVar[str]
    support: ClassVar[float]
    _sigmas: ClassVar[tuple[float, float, float]]

    # -- normalisation -------------------------------------------------------------
    def sigma(self, dim: int) -> float:
        """Normalisation sigma_d [-] such that the integral of W over R**dim is 1.

        Raises ValueError for ``dim`` not in (1, 2, 3).
        """
        return self._sigmas[_check_dim(dim) - 1]

    # -- NumPy twins -----------------------------------------------------------------
    def W(self, r, h, dim: int) -> np.ndarray:
        """Kernel value W(r, h) = sigma_d / h**d * f(r/h)  [m**-d].

        ``r`` (distances >= 0, [m]) and ``h`` (> 0, [m]) broadcast against each other.
        """
        r, h = _check_rh(r, h)
        return self.sigma(dim) / h**dim * self._f_np(r / h, dim)

    def dWdr(self, r, h, dim: int) -> np.ndarray:
        """Radial derivative dW/dr = sigma_d / h**(d+1) * f'(r/h)  [m**-(d+1)].

        Zero at r = 0 and for r >= support * h.
        """
        r, h = _check_rh(r, h)
        return self.sigma(dim) / h ** (dim + 1) * self._df_np(r / h, dim)

    def gradW(self, rij, h) -> np.ndarray:
        """Gradient with respect to x_i of W(|x_i - x_j|, h)  [m**-(d+1)].

        grad_i W_ij = dW/dr(r_ij) * r_ij / |r_ij|, with ``rij = x_i - x_j`` of shape
        (..., d), d = rij.shape[-1]. Antisymmetric: grad_i W_ij = -grad_j W_ij, i.e.
        ``gradW(-rij) == -gradW(rij)``. Defined as 0 at r_ij = 0 (dW/dr(0) = 0).
        """
        rij = np.asarray(rij, dtype=np.float64)
        if rij.ndim == 0:
            raise ValueError("rij must have shape (..., d) with d in (1, 2, 3)")
        dim = _check_dim(rij.shape[-1])
        r = np.sqrt(np.sum(rij * rij, axis=-1))
        dw = self.dWdr(r, h, dim)
        safe = np.where(r > 0.0, r, 1.0)
        return (np.where(r > 0.0, dw / safe, 0.0))[..., None] * rij

    # -- numba bodies -------------------------------------------------------------------
    @abc.abstractmethod
    def bodies(self, dim: int) -> tuple:
        """(f, df): numba-compiled scalar functions f(q) and df/dq(q), q >= 0, both
        exactly 0 for q >= support (and for NaN): the generated pair loops do not branch
        on the distance and rely on it (:mod:`sphkit.loops.fused`)."""

    # -- shape functions (NumPy) -----------------------------------------------------
    @abc.abstractmethod
    def _f_np(self, q: np.ndarray, dim: int) -> np.ndarray:
        """Dimensionless shape f(q), vectorised."""

    @abc.abstractmethod
    def _df_np(self, q: np.ndarray, dim: int) -> np.ndarray:
        """Dimensionless derivative df/dq(q), vectorised."""


@dataclass(frozen=True, kw_only=True)
class CubicSpline(Kernel):
    """M4 cubic B-spline, Monaghan & Lattanzio (1985), A&A 149, 135; support 2h.

    f(q) = 1 - 3/2 q**2 + 3/4 q**3      0 <= q < 1
         = 1/4 (2 - q)**3               1 <= q < 2
         = 0                            q >= 2
    f'(q) = q (-3 + 9/4 q)              0 <= q < 1
          = -3/4 (2 - q)**2             1 <= q < 2

    sigma_1 = 2/3, sigma_2 = 10/(7 pi), sigma_3 = 1/pi. C2 continuous.
    """

    name: ClassVar[str] = "cubic"
    support: ClassVar[float] = 2.0
    _sigmas: ClassVar[tuple[float, float, float]] = (
        2.0 / 3.0,
        10.0 / (7.0 * math.pi),
        1.0 / math.pi,
    )

    def bodies(self, dim: int) -> tuple:
        _check_dim(dim)
        return _cubic_f, _cubic_df

    def _f_np(self, q, dim):
        a = np.maximum(2.0 - q, 0.0)
        inner = 1.0 + q * q * (-1.5 + 0.75 * q)
        outer = 0.25 * (a * a * a)
        return np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))

    def _df_np(self, q, dim):
        a = np.maximum(2.0 - q, 0.0)
        inner = q * (-3.0 + 2.25 * q)
        outer = -0.75 * (a * a)
        return np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))


@dataclass(frozen=True, kw_only=True)
class QuinticSpline(Kernel):
    """M6 quintic spline, Morris, Fox & Zhu (1997), J. Comput. Phys. 136, 214; support 3h.

    f(q) = (3 - q)**5 - 6 (2 - q)**5 + 15 (1 - q)**5    (each term while its bracket > 0)

    On 0 <= q < 1 the three terms are expanded to the equivalent, cancellation-free
    f = 66 - 60 q**2 + 30 q**4 - 10 q**5,  f' = -120 q + 120 q**3 - 50 q**4,
    so that f'(0) = 0 exactly. On 1 <= q < 2: f = (3-q)**5 - 6 (2-q)**5,
    f' = -5 (3-q)**4 + 30 (2-q)**4; on 2 <= q < 3: f = (3-q)**5, f' = -5 (3-q)**4.

    sigma_1 = 1/120, sigma_2 = 7/(478 pi), sigma_3 = 1/(120 pi). C4 continuous.
    """

    name: ClassVar[str] = "quintic"
    support: ClassVar[float] = 3.0
    _sigmas: ClassVar[tuple[float, float, float]] = (
        1.0 / 120.0,
        7.0 / (478.0 * math.pi),
        1.0 / (120.0 * math.pi),
    )

    def bodies(self, dim: int) -> tuple:
        _check_dim(dim)
        return _quintic_f, _quintic_df

    def _f_np(self, q, dim):
        q2 = q * q
        inner = 66.0 + q2 * (-60.0 + q2 * (30.0 - 10.0 * q))
        a = np.maximum(3.0 - q, 0.0)
        b = np.maximum(2.0 - q, 0.0)
        a2 = a * a
        b2 = b * b
        a5 = a2 * a2 * a
        b5 = b2 * b2 * b
        mid = a5 - 6.0 * b5
        return np.where(q < 1.0, inner, np.where(q < 2.0, mid, np.where(q < 3.0, a5, 0.0)))

    def _df_np(self, q, dim):
        q2 = q * q
        inner = q * (-120.0 + q2 * (120.0 - 50.0 * q))
        a = np.maximum(3.0 - q, 0.0)
        b = np.maximum(2.0 - q, 0.0)
        a2 = a * a
        b2 = b * b
        a4 = a2 * a2
        b4 = b2 * b2
        mid = -5.0 * a4 + 30.0 * b4
        return np.where(
            q < 1.0, inner, np.where(q < 2.0, mid, np.where(q < 3.0, -5.0 * a4, 0.0))
        )


@dataclass(frozen=True, kw_only=True)
class WendlandC2(Kernel):
    """Wendland C2 kernel, Wendland (1995), Adv. Comput. Math. 4, 389; support 2h.

    2D / 3D (psi_{3,1}):  f(q) = (1 - q/2)**4 (2 q + 1),   f'(q) = -5 q (1 - q/2)**3
        sigma_2 = 7/(4 pi), sigma_3 = 21/(16 pi).
    1D (psi_{1,1}):       f(q) = (1 - q/2)**3 (3/2 q + 1), f'(q) = -3 q (1 - q/2)**2
        sigma_1 = 5/8 (2 * int_0^2 f dq = 8/5).
    f = 0 for q >= 2. Positive definite in the dimension it is built for; C2 at q = 2.
    """

    name: ClassVar[str] = "wendland-c2"
    support: ClassVar[float] = 2.0
    _sigmas: ClassVar[tuple[float, float, float]] = (
        5.0 / 8.0,
        7.0 / (4.0 * math.pi),
        21.0 / (16.0 * math.pi),
    )

    def bodies(self, dim: int) -> tuple:
        if _check_dim(dim) == 1:
            return _wendland_c2_1d_f, _wendland_c2_1d_df
        return _wendland_c2_f, _wendland_c2_df

    def _f_np(self, q, dim):
        t = np.maximum(1.0 - 0.5 * q, 0.0)
        t2 = t * t
        if dim == 1:
            val = t2 * t * (1.5 * q + 1.0)
        else:
            val = t2 * t2 * (2.0 * q + 1.0)
        return np.where(q < 2.0, val, 0.0)

    def _df_np(self, q, dim):
        t = np.maximum(1.0 - 0.5 * q, 0.0)
        t2 = t * t
        if dim == 1:
            val = -3.0 * q * t2
        else:
            val = -5.0 * q * (t2 * t)
        return np.where(q < 2.0, val, 0.0)


KERNELS: dict[str, type[Kernel]] = {
    CubicSpline.name: CubicSpline,
    QuinticSpline.name: QuinticSpline,
    WendlandC2.name: WendlandC2,
}


def kernel_from_name(name: str) -> Kernel:
    """Instantiate the kernel registered under ``name`` (see :data:`KERNELS`).

    Raises ValueError listing the valid names if ``name`` is unknown.
    """
    try:
        cls = KERNELS[name]
    except (KeyError, TypeError):
        valid = ", ".join(repr(k) for k in KERNELS)
        raise ValueError(f"unknown kernel {name!r}; valid names: {valid}") from None
    return cls()


# ---------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------
def _check_dim(dim) -> int:
    if isinstance(dim, bool) or dim not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3, got {dim!r}")
    return int(dim)


def _check_rh(r, h) -> tuple[np.ndarray, np.ndarray]:
    r = np.asarray(r, dtype=np.float64)
    h = np.asarray(h, dtype=np.float64)
    if np.any(r < 0.0):
        raise ValueError("r must be a distance (>= 0)")
    if not np.all(h > 0.0):
        raise ValueError("h must be > 0")
    return r, h


# ---------------------------------------------------------------------------------------
# numba bodies: scalar, branch-based, q = r/h >= 0; no sigma_d / h**d factor.
# Same expressions and operation order as the NumPy twins above.
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True, inline="always")
def _cubic_f(q):
    if q < 1.0:
        return 1.0 + q * q * (-1.5 + 0.75 * q)
    if q < 2.0:
        a = 2.0 - q
        return 0.25 * (a * a * a)
    return 0.0


@numba.njit(cache=True, inline="always")
def _cubic_df(q):
    if q < 1.0:
        return q * (-3.0 + 2.25 * q)
    if q < 2.0:
        a = 2.0 - q
        return -0.75 * (a * a)
    return 0.0


@numba.njit(cache=True, inline="always")
def _quintic_f(q):
    if q < 1.0:
        q2 = q * q
        return 66.0 + q2 * (-60.0 + q2 * (30.0 - 10.0 * q))
    if q < 3.0:
        a = 3.0 - q
        a2 = a * a
        a5 = a2 * a2 * a
        if q < 2.0:
            b = 2.0 - q
            b2 = b * b
            return a5 - 6.0 * (b2 * b2 * b)
        return a5
    return 0.0


@numba.njit(cache=True, inline="always")
def _quintic_df(q):
    if q < 1.0:
        q2 = q * q
        return q * (-120.0 + q2 * (120.0 - 50.0 * q))
    if q < 3.0:
        a = 3.0 - q
        a2 = a * a
        a4 = a2 * a2
        if q < 2.0:
            b = 2.0 - q
            b2 = b * b
            return -5.0 * a4 + 30.0 * (b2 * b2)
        return -5.0 * a4
    return 0.0


@numba.njit(cache=True, inline="always")
def _wendland_c2_f(q):
    if q < 2.0:
        t = 1.0 - 0.5 * q
        t2 = t * t
        return t2 * t2 * (2.0 * q + 1.0)
    return 0.0


@numba.njit(cache=True, inline="always")
def _wendland_c2_df(q):
    if q < 2.0:
        t = 1.0 - 0.5 * q
        t2 = t * t
        return -5.0 * q * (t2 * t)
    return 0.0


@numba.njit(cache=True, inline="always")
def _wendland_c2_1d_f(q):
    if q < 2.0:
        t = 1.0 - 0.5 * q
        t2 = t * t
        return t2 * t * (1.5 * q + 1.0)
    return 0.0


@numba.njit(cache=True, inline="always")
def _wendland_c2_1d_df(q):
    if q < 2.0:
        t = 1.0 - 0.5 * q
        t2 = t * t
        return -3.0 * q * t2
    return 0.0


# Kernel derivative by integer id, for numba code outside the generated loops (which
# take the bodies themselves): see :func:`derivative_id`.
_DF_IDS = {("cubic", False): 0, ("quintic", False): 1, ("wendland-c2", False): 2, ("wendland-c2", True): 3}


def derivative_id(kernel: Kernel, dim: int) -> int:
    """The id of ``kernel.bodies(dim)[1]`` for :func:`df_by_id`."""
    return _DF_IDS[(kernel.name, _check_dim(dim) == 1 and kernel.name == "wendland-c2")]


@numba.njit(cache=True)
def df_by_id(kid, q):
    """f'(q) of the kernel body with id kid (:func:`derivative_id`)."""
    if kid == 0:
        return _cubic_df(q)
    if kid == 1:
        return _quintic_df(q)
    if kid == 2:
        return _wendland_c2_df(q)
    return _wendland_c2_1d_df(q)
