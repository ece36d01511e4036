"""Periodic axes: the box, the minimum-image convention and wrapping.

Along a periodic axis d with lower bound a_d and period L_d = upper_d - a_d, a particle at
x stands for all its images x + k L_d e_d. The pair vector is the minimum image

    dx_d = t - L_d   if t >  L_d / 2
           t + L_d   if t < -L_d / 2        t = x_i,d - x_j,d            [m]
           t         otherwise

evaluated in exactly this float64 arithmetic by the neighbour search
(:mod:`sphkit.loops.cells`), the generated pair loops (:mod:`sphkit.loops.fused`) and the
NumPy twins here, so that all of them agree bit for bit. It is exactly antisymmetric
(dx_ji == -dx_ij), so the neighbour relation stays symmetric. With L_d = 0 (a
non-periodic axis) the formula is the identity, which is how period arrays mark such axes.

It is the right image as long as both positions lie in [a_d, a_d + L_d] (then |t| <= L_d)
and it is unique within a search radius R only if L_d >= 2 R (checked by the search).
Positions are wrapped back into [a_d, a_d + L_d) by the integrators after every position
update (:meth:`PeriodicBox.wrap`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

AXES = "xyz"


@njit(inline="always")
def min_image(t, period):
    """Minimum image of a coordinate difference t [m] for a period [m] (0: identity)."""
    if t > 0.5 * period:
        return t - period
    if t < -0.5 * period:
        return t + period
    return t


@njit(inline="always")
def moved2(x, x0, i, period):
    """|x_i - x0_i|^2 [m2] with each coordinate difference as its minimum image (a
    particle that crossed a seam moved little)."""
    d2 = 0.0
    for a in range(x.shape[1]):
        t = min_image(x[i, a] - x0[i, a], period[a])
        d2 += t * t
    return d2


@dataclass(frozen=True, kw_only=True)
class PeriodicBox:
    """The domain box [lower, upper] [m] with a flag per axis saying which axes wrap."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    periodic: tuple[bool, ...]

    def __post_init__(self):
        if not len(self.lower) == len(self.upper) == len(self.periodic):
            raise ValueError("PeriodicBox: lower, upper and periodic need one entry per axis")
        if not all(b > a for a, b in zip(self.lower, self.upper)):
            raise ValueError(f"PeriodicBox: upper {self.upper} must exceed lower {self.lower}")

    @property
    def any(self) -> bool:
        return any(self.periodic)

    @property
    def period(self) -> np.ndarray:
        """(D,) float64: upper - lower on periodic axes, 0.0 on the others."""
        return np.array([b - a if p else 0.0 for a, b, p in
                         zip(self.lower, self.upper, self.periodic)], dtype=np.float64)

    @property
    def axes(self) -> tuple[int, ...]:
        return tuple(d for d, p in enumerate(self.periodic) if p)

    def describe(self) -> str:
        return ", ".join(f"{AXES[d]} (period {self.upper[d] - self.lower[d]:g} m)" for d in self.axes)

    def min_image(self, d: np.ndarray) -> np.ndarray:
        """NumPy twin of :func:`min_image` on differences d (..., D) [m] (a new array)."""
        d = np.array(d, dtype=np.float64)
        for k in self.axes:
            L = self.upper[k] - self.lower[k]
            t = d[..., k]
            d[..., k] = np.where(t > 0.5 * L, t - L, np.where(t < -0.5 * L, t + L, t))
        return d

    def wrap(self, x: np.ndarray) -> None:
        """Move positions x (N, D) [m] back into [lower, upper) along periodic axes, in place.
        Non-periodic axes are left untouched."""
        for k in self.axes:
            a, L = self.lower[k], self.upper[k] - self.lower[k]
            col = x[:, k]
            out = (col < a) | (col >= a + L)
            if out.any():
                y = a + np.mod(col[out] - a, L)
                y[y >= a + L] = a          # np.mod of a tiny negative number rounds to L
                col[out] = y
