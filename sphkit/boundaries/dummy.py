"""Dummy-particle walls (Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057-7075).

Layers of fixed particles outside the tank. Before each rate evaluation their state is
extrapolated from the fluid around them (Adami et al. eqs. 22, 27):

    p_w  = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf ] / sum_f W_wf   [Pa]
    rho_w = EOS^-1(p_w)                       (the wall's reference fluid)
    vw_w = 2 v_w - sum_f v_f W_wf / sum_f W_wf  (no-slip velocity, viscous term only)  [m/s]

With no fluid in reach the wall particle takes p = 0. Fluid particles then treat wall
particles as ordinary neighbours in continuity, pressure gradient and artificial
viscosity (with the wall's own velocity v_w), and in laminar viscosity with vw.

Wall velocity: v_w = 0, or the constant tangential velocity prescribed for its side
(``velocity``, e.g. the moving plate of Couette flow). The side slides in its own plane
like a belt: the particles keep their positions, so the geometry never changes; a_w = 0.
Periodic axes (``periodic``) get no wall layers: the layers span the whole period and
the neighbour search connects them across the seam.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..loops import steps
from ..scene.geometry import lattice
from ..stages import EosOp, GatherStage, MapItem, MapStage, PairRule
from ..terms.base import Term
from ..vec import dot, like, scale, sub
from . import wall_geometry
from .base import BoundaryModel


@njit(inline="always")
def _adami_pressure_pair(dx, r, w, dw, P, p_i, p_j):
    return w, w * p_j


@njit(inline="always")
def _adami_hydrostatic_pair(dx, r, w, dw, P, rho_i, rho_j):
    return scale(w * rho_j, dx)


@njit(inline="always")
def _adami_velocity_pair(dx, r, w, dw, P, v_i, v_j):
    return scale(w, v_j)


@njit(inline="always")
def _adami_pressure(P, sw_i, swp_i):
    return swp_i / sw_i if sw_i > 0.0 else 0.0


@njit(inline="always")
def _adami_pressure_hydrostatic(P, sw_i, swp_i, swr_i):
    """P = g (D components); fixed walls, so a_w = 0."""
    return (swp_i + dot(like(P, swr_i), swr_i)) / sw_i if sw_i > 0.0 else 0.0


@njit(inline="always")
def _adami_no_slip(P, sw_i, swv_i, v_i):
    if sw_i > 0.0:
        return sub(scale(2.0, v_i), scale(1.0 / sw_i, swv_i))
    return v_i


_REF = "Adami et al. 2012 eqs. 22, 27"


@dataclass(frozen=True, kw_only=True)
class AdamiPressureSums(Term):
    name = "wall kernel and pressure sums"
    reads = ("p",)
    writes = ("sw", "swp")
    body = _adami_pressure_pair
    equation = "sum_f W_wf, sum_f p_f W_wf"
    reference = _REF


@dataclass(frozen=True, kw_only=True)
class AdamiHydrostaticSum(Term):
    name = "wall hydrostatic sum"
    reads = ("rho",)
    writes = ("swr",)
    body = _adami_hydrostatic_pair
    equation = "sum_f rho_f (x_w - x_f) W_wf"
    reference = _REF


@dataclass(frozen=True, kw_only=True)
class AdamiVelocitySum(Term):
    name = "wall velocity sum"
    reads = ("v",)
    writes = ("swv",)
    body = _adami_velocity_pair
    equation = "sum_f v_f W_wf"
    reference = _REF


@dataclass(frozen=True, kw_only=True)
class AdamiWallPressure(Term):
    name = "wall pressure"
    kind = "particle"
    mode = "set"
    reads = ("sw", "swp")
    writes = ("p",)
    body = _adami_pressure
    equation = "p_w = sum_f p_f W_wf / sum_f W_wf"
    reference = _REF


@dataclass(frozen=True, kw_only=True)
class AdamiWallPressureHydrostatic(Term):
    g: tuple[float, ...]
    name = "wall pressure (hydrostatic)"
    kind = "particle"
    mode = "set"
    reads = ("sw", "swp", "swr")
    writes = ("p",)
    body = _adami_pressure_hydrostatic
    equation = "p_w = [sum_f p_f W_wf + g . sum_f rho_f (x_w - x_f) W_wf] / sum_f W_wf"
    reference = _REF

    def params(self):
        return tuple(float(a) for a in self.g)


@dataclass(frozen=True, kw_only=True)
class AdamiNoSlipVelocity(Term):
    name = "wall no-slip velocity"
    kind = "particle"
    mode = "set"
    reads = ("sw", "swv", "v")
    writes = ("vw",)
    body = _adami_no_slip
    equation = "vw_w = 2 v_w - sum_f v_f W_wf / sum_f W_wf"
    reference = _REF


@dataclass(frozen=True, kw_only=True, eq=False)
class DummyParticles(BoundaryModel):
    """Walls of ``layers`` particle rows around the tank box [lower, upper] [m], none along
    ``periodic`` axes; ``velocity``: (side, vector [m/s]) pairs, side "x_lower", "y_upper",
    ... (see :class:`sphkit.scene.model.Walls`). Or, with ``geometry`` (a
    :class:`~sphkit.boundaries.wall_geometry.WallGeometry`), behind its elements: the points
    of the lattice anchored at ``origin`` that lie within ``layers`` dx behind the wall. On
    walls not aligned with the lattice the rows are ragged (fluid-wall gaps between dx/2
    and 3dx/2): the model's known weakness there."""

    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()
    layers: int
    open_top: bool = True
    geometry: object = None
    origin: tuple[float, ...] = ()
    periodic: tuple[bool, ...] = ()
    velocity: tuple[tuple[str, tuple[float, ...]], ...] = ()
    name = "dummy particles (Adami et al. 2012)"

    def _walled(self, dim) -> np.ndarray:
        """(D,) bool: axes that have walls (the non-periodic ones)."""
        return ~np.asarray(self.periodic or (False,) * dim, dtype=bool)

    @staticmethod
    def layers_for(support_radius: float, dx: float) -> int:
        """Enough layers that a fluid particle at the wall has a full kernel support."""
        return max(1, math.ceil(support_radius / dx - 1e-9))

    def particles(self, dx, dim):
        if self.geometry is not None:
            return self._particles_behind(dx, dim)
        lo, up = np.asarray(self.lower), np.asarray(self.upper)
        walled = self._walled(dim)
        pad = np.where(walled, self.layers * dx, 0.0)
        top = up + pad
        top[-1] = up[-1] + (0.0 if self.open_top else pad[-1])
        x = lattice(lo - pad, top, dx)
        inside = np.all(((x > lo) & (x < up)) | ~walled, axis=1)
        x = x[~inside]
        if self.open_top:
            x = x[x[:, -1] < up[-1]]
        return x, np.full(len(x), dx**dim)

    def _particles_behind(self, dx, dim):
        g = self.geometry
        v = g.vertices()
        pad = (self.layers + 1) * dx
        o = np.asarray(self.origin, float)
        lo = o + np.floor((v.min(0) - pad - o) / dx) * dx
        up = o + np.ceil((v.max(0) + pad - o) / dx) * dx
        x = lattice(lo, up, dx)
        d = wall_geometry.signed_distance_all(g, x)
        x = x[(d < 0.0) & (d >= -self.layers * dx)]
        return x, np.full(len(x), dx**dim)

    def keep_inside(self, x, dx):
        if self.geometry is not None:
            return wall_geometry.signed_distance_all(self.geometry, x) >= 0.5 * dx * (1 - 1e-9)
        lo = np.asarray(self.lower) + 0.5 * dx * (1 - 1e-9)
        up = np.asarray(self.upper) - 0.5 * dx * (1 - 1e-9)
        ok = (x >= lo) & (x <= up)
        if self.open_top:
            ok[:, -1] = x[:, -1] >= lo[-1]
        return ok.all(axis=1)

    def stages(self, *, wall_phase, fluid_phases, eos, gravity, no_slip):
        """Only the sums a scene needs: the hydrostatic one if g != 0, the velocity one if
        a fluid is viscous (no-slip through the mirrored velocity)."""
        hydrostatic = any(a != 0.0 for a in gravity)
        sums = [AdamiPressureSums()]
        state = []
        if hydrostatic:
            sums.append(AdamiHydrostaticSum())
            state.append(AdamiWallPressureHydrostatic(g=tuple(gravity)))
        else:
            state.append(AdamiWallPressure())
        if no_slip:
            sums.append(AdamiVelocitySum())
            state.append(AdamiNoSlipVelocity())
        zero = tuple(f for t in sums for f in t.writes)
        gather = GatherStage("dummy wall extrapolation", "walls",
                             (PairRule((wall_phase,), tuple(fluid_phases), tuple(sums)),), zero=zero)
        items = tuple(MapItem((wall_phase,), t) for t in state) + (MapItem((wall_phase,), EosOp(eos, "density")),)
        return [gather, MapStage("dummy wall state", items)]

    def velocities(self, x):
        """Velocity [m/s] of wall particles at x (N, D): that of the side they lie beyond.
        A corner particle, beyond two sides, takes the velocity of the later side in the
        order x_lower, x_upper, y_lower, ... (a lid on the last axis covers its corners)."""
        v = np.zeros_like(x)
        order = {f"{a}_{s}": 2 * d + k for d, a in enumerate("xyz") for k, s in enumerate(("lower", "upper"))}
        for side, vec in sorted(self.velocity, key=lambda sv: order[sv[0]]):
            d = "xyz".index(side[0])
            beyond = x[:, d] > self.upper[d] if side.endswith("upper") else x[:, d] < self.lower[d]
            v[beyond] = vec
        return v

    def penetrations(self, x, dx):
        """Fluid particles past the first row of wall particles (dx/2 outside the tank
        line): at the wall line itself a fluid particle is still in contact, not through.
        Periodic axes have no walls to go through."""
        if self.geometry is not None:
            return np.flatnonzero(wall_geometry.signed_distance_all(self.geometry, x) < -0.5 * dx)
        lo, up = np.asarray(self.lower) - 0.5 * dx, np.asarray(self.upper) + 0.5 * dx
        return steps.outside_box(x, lo, up, self._walled(x.shape[1]), self.open_top)
