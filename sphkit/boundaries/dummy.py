"""Dummy-particle walls (Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057-7075).

Layers of fixed particles outside the tank. Before each rate evaluation their state is
extrapolated from the fluid around them (Adami et al. eqs. 22, 27):

    p_w  = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf ] / sum_f W_wf   [Pa]
    rho_w = EOS^-1(p_w)                       (the wall's reference fluid)
    vw_w = 2 v_w - sum_f v_f W_wf / sum_f W_wf  (no-slip velocity, viscous term only)  [m/s]

With no fluid in reach the wall particle takes p = 0. Fluid particles then treat wall
particles as ordinary neighbours in continuity, pressure gradient and artificial
viscosity (with the wall's own velocity v_w = 0), and in laminar viscosity with vw.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..scene.geometry import lattice
from ..stages import EosOp, GatherStage, MapItem, MapStage, PairRule
from ..terms.base import Term
from ..vec import dot, like, scale, sub
from .base import BoundaryModel


@njit(inline="always")
def _adami_pair(dx, r, w, dw, P, p_i, p_j, rho_i, rho_j, v_i, v_j):
    return w, w * p_j, scale(w * rho_j, dx), scale(w, v_j)


@njit(inline="always")
def _adami_particle(P, sw_i, swp_i, swr_i, swv_i, v_i):
    """P = g (D components); fixed walls, so a_w = 0. Returns (p_w, vw_w)."""
    if sw_i > 0.0:
        p = (swp_i + dot(like(P, v_i), swr_i)) / sw_i
        return p, sub(scale(2.0, v_i), scale(1.0 / sw_i, swv_i))
    return 0.0, v_i


@dataclass(frozen=True, kw_only=True)
class AdamiSums(Term):
    name = "wall sums"
    reads = ("p", "rho", "v")
    writes = ("sw", "swp", "swr", "swv")
    body = _adami_pair
    equation = "sum_f W_wf, sum_f p_f W_wf, sum_f rho_f x_wf W_wf, sum_f v_f W_wf"
    reference = "Adami et al. 2012 eqs. 22, 27"


@dataclass(frozen=True, kw_only=True)
class AdamiWallState(Term):
    g: tuple[float, ...]
    name = "wall pressure and no-slip velocity"
    kind = "particle"
    mode = "set"
    reads = ("sw", "swp", "swr", "swv", "v")
    writes = ("p", "vw")
    body = _adami_particle
    equation = "p_w = [sum p_f W + g . sum rho_f x_wf W]/sum W,  vw_w = 2 v_w - sum v_f W/sum W"
    reference = "Adami et al. 2012 eqs. 22, 27"

    def params(self):
        return tuple(float(a) for a in self.g)


@dataclass(frozen=True, kw_only=True)
class DummyParticles(BoundaryModel):
    """Walls of ``layers`` particle rows around the tank box [lower, upper] [m]."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    layers: int
    open_top: bool = True
    name = "dummy particles (Adami et al. 2012)"

    @staticmethod
    def layers_for(support_radius: float, dx: float) -> int:
        """Enough layers that a fluid particle at the wall has a full kernel support."""
        return max(1, math.ceil(support_radius / dx - 1e-9))

    def particles(self, dx, dim):
        lo, up = np.asarray(self.lower), np.asarray(self.upper)
        pad = self.layers * dx
        top = up.copy()
        top[-1] = up[-1] + (0.0 if self.open_top else pad)
        x = lattice(lo - pad, np.r_[up[:-1] + pad, top[-1]], dx)
        inside = np.all((x > lo) & (x < up), axis=1)
        x = x[~inside]
        if self.open_top:
            x = x[x[:, -1] < up[-1]]
        return x, np.full(len(x), dx**dim)

    def stages(self, *, wall_phase, fluid_phases, eos, gravity):
        sums = GatherStage("dummy wall extrapolation", "walls",
                           (PairRule((wall_phase,), tuple(fluid_phases), (AdamiSums(),)),),
                           zero=("sw", "swp", "swr", "swv"))
        state = MapStage("dummy wall state", (
            MapItem((wall_phase,), AdamiWallState(g=tuple(gravity))),
            MapItem((wall_phase,), EosOp(eos, "density"))))
        return [sums, state]

    def fields(self):
        return {"sw", "swp", "swr", "swv", "vw"}

    def penetrations(self, x, dx):
        """Fluid particles past the first row of wall particles (dx/2 outside the tank
        line): at the wall line itself a fluid particle is still in contact, not through."""
        lo, up = np.asarray(self.lower) - 0.5 * dx, np.asarray(self.upper) + 0.5 * dx
        bad = (x < lo) | (x > up)
        if self.open_top:
            bad[:, -1] = x[:, -1] < lo[-1]
        return np.flatnonzero(bad.any(axis=1))
