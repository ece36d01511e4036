"""Semi-analytic walls (Di Monaco, Manenti, Gallati, Sibilla, Agate, Guandalini 2011, Eng.
Appl. Comput. Fluid Mech. 5(1):1-15; Manenti et al. eq. 8): the model and its plan entries.

The part V' of particle i's kernel support beyond the wall is a continuum with the
particle's density, the wall's velocity (mirrored about it) and a hydrostatic pressure
field anchored to the fluid around i:

    rho_SA = rho_i,   p_SA(x) = pw_i + rho_i g . (x - x_i),
    pw_i = sum_j V_j W_ij [p_j + rho_j g . (x_i - x_j)] / sum_j V_j W_ij    (j = i included)

(pw_i is the Shepard average of the neighbours' pressures shifted hydrostatically to x_i,
as Adami et al. 2012 extrapolate to wall particles). Substituting it for the neighbours
beyond the wall in the SPH sums and integrating over V' gives the wall terms of
:mod:`sphkit.boundaries.sa_terms` (continuity, pressure, artificial viscosity, laminar
viscosity, energy) and an elastic reaction. A plan with these walls runs, per rate
evaluation:

1. a runtime stage (:class:`~sphkit.stages.RuntimeStage`, :mod:`sphkit.boundaries.sa_runtime`)
   that computes the integrals over V' of every fluid particle near a wall
   (:mod:`sphkit.boundaries.sa_rows`) into rate fields (Omega, G, M, L, TL, TLn, ...);
2. in the balance sums, the wall-pressure sums sw, swp (:class:`SAWallPressureSums`);
3. a generated row stage (:class:`~sphkit.stages.RowStage`) with, per phase, the wall
   terms that phase calls for: Monaghan terms only with alpha or beta > 0, laminar
   viscosity only for a viscous phase whose viscosity is explicit (an implicit phase
   has it in the implicit update, :meth:`SemiAnalyticRuntime.viscous_blocks`), energy
   terms only where the equation of state carries an energy. The integral terms run
   where Omega_i > 0, the reaction where zeta_i < zeta_min.

Why pw_i and not SPHERA's p_SA = p_i + rho g . (x - x_i): the latter ties the wall
pressure to particle i, which makes M g a non-conservative (curl-carrying) force along
side walls, and a tank at rest without pressure smoothing then gains energy. With pw_i
the p_i part pairs exactly with the continuity term (the power they exchange cancels),
and the pw part is -grad(pw Omega)/rho for a pressure field that moves with the fluid.

Pressure smoothing (Manenti et al. eq. 7) runs in a wall-aware form
(:mod:`sphkit.terms.smoothing`): the neighbours' pressures are shifted hydrostatically to
x_i, the wall's share Omega_i completes the support, and only a support deficit (a free
surface) pulls towards p_ref; the support is clamped to 1, since at a wall the sum
S_i + Omega_i slightly exceeds 1 and would otherwise raise the floor pressure at every
smoothing step (benchmarks/results/WALLS_RESULTS.md gives the tank errors).

The artificial viscosity acts on the normal velocity: its alpha part whether the particle
approaches or leaves (as in SPHERA), its quadratic beta part (Monaghan 1992), with
K3 = int_V' (n . r_hat)^3 W'/r^2 dV of :mod:`sphkit.boundaries.sa_beta`, only on
approach, as between particles: without it the wall is far softer than a particle
contact at high speed. Its time step limit is ``wall-av``
(:meth:`SemiAnalyticRuntime.time_step_limits`). Walls may slide in their own plane (2D
tank-box sides): every velocity is then relative to the nearest element's velocity u_w.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..stages import RowBlock, RowGuard, RowRule, RowStage, RuntimeStage
from ..terms.base import Term
from ..terms.smoothing import PressureSmoothingSumHydrostatic, PressureSmoothingWalls
from ..vec import dot, like
from . import wall_geometry as wg
from .base import BoundaryModel
from .sa_planes import MAX_PLANES, PLANE_ROWS, _separate_planes, plane_table  # noqa: F401
from .sa_rows import _near_elements  # noqa: F401 (re-exported for the tests)
from .sa_runtime import SemiAnalyticRuntime
from .sa_terms import (SAArtificialViscosity, SAArtificialViscosityBeta,
                       SAArtificialViscosityBetaH, SAArtificialViscosityH, SAContinuity, SAEnergy,
                       SAFreeSlip, SAHeating, SAHeatingBeta, SAHeatingBetaH, SAHeatingH, SANoSlip,
                       SAPressure, SAPressureH, SAReaction)

INTEGRAL_FIELDS = ("om", "G", "M", "L", "TL", "TLn", "zeta", "uw", "KB", "KG", "nz", "drift")


@dataclass(frozen=True, kw_only=True)
class SAIntegrals(Term):
    order: int
    name = "semi-analytic wall integrals"
    kind = "wall"
    writes = INTEGRAL_FIELDS
    equation = "Omega, G, M, L, TL, TLn, K3 over V' (support beyond the wall)"
    reference = "Di Monaco et al. 2011 sec. 3"

    def describe(self):
        return f"{super().describe()} ({self.order}-point Gauss angular pieces)"


@numba.njit(inline="always")
def _wall_pressure_pair(dx, r, w, dw, P, m_i, m_j, rho_i, rho_j, p_i, p_j):
    """P = g (D components); dx = x_i - x_j."""
    vw = m_j / rho_j * w
    return vw, vw * (p_j + rho_j * dot(like(P, dx), dx))


@dataclass(frozen=True, kw_only=True)
class SAWallPressureSums(Term):
    """The sums of the wall pressure pw_i [Pa]: sum_j V_j W_ij and
    sum_j V_j W_ij (p_j + rho_j g . (x_i - x_j)) over the fluid (self term added by the
    wall pressure term)."""

    g: tuple[float, ...]
    name = "wall pressure sums"
    reads = ("m", "rho", "p")
    writes = ("sw", "swp")
    body = _wall_pressure_pair
    equation = "pw_i = sum_j V_j W_ij (p_j + rho_j g.(x_i - x_j)) / sum_j V_j W_ij  (j = i included)"
    reference = "Adami et al. 2012 eq. 27 (hydrostatic Shepard extrapolation)"

    def params(self):
        return tuple(float(a) for a in self.g)


@dataclass(frozen=True, kw_only=True, eq=False)
class SemiAnalyticWall(BoundaryModel):
    """Semi-analytic walls on ``geometry`` (normals into the fluid); ``slip`` "no-slip" or
    "free-slip" (laminar viscosity only); ``order`` Gauss points per angular piece."""

    geometry: wg.WallGeometry
    slip: str = "no-slip"
    order: int = 4
    name = "semi-analytic (Di Monaco et al. 2011)"
    has_particles = False
    supports_pressure_smoothing = True

    def __post_init__(self):
        if self.slip not in ("no-slip", "free-slip"):
            raise ValueError(f"slip must be 'no-slip' or 'free-slip', got {self.slip!r}")
        if not 1 <= self.order <= 16:
            raise ValueError(f"order must be 1..16, got {self.order}")

    def particles(self, dx, dim):
        return np.zeros((0, dim)), np.zeros(0)

    def stages(self, *, wall_phase, fluid_phases, eos, gravity, no_slip):
        return [RuntimeStage("semi-analytic wall integrals", runtime=self, action="integrals",
                             terms=(SAIntegrals(order=self.order),))]

    def fluid_pair_terms(self, gravity):
        return (SAWallPressureSums(g=tuple(gravity)),)

    def smoothing_terms(self, gravity):
        """Hydrostatically shifted sums and the wall's share Omega_i in the support
        (sphkit.terms.smoothing)."""
        return PressureSmoothingSumHydrostatic(g=tuple(gravity)), PressureSmoothingWalls

    def phase_terms(self, phase, *, gravity, h, w0):
        """The integral terms (where Omega_i > 0) that act on ``phase`` (with h_i from the
        field h in a phase with h = "adaptive")."""
        g = tuple(float(a) for a in gravity)
        own = phase.h_mode == "adaptive"
        terms = [SAContinuity(), SAPressureH(g=g, w0=float(w0), h0=float(h)) if own
                 else SAPressure(g=g, w0=float(w0))]
        if phase.alpha > 0:
            terms.append(SAArtificialViscosityH(alpha=phase.alpha) if own
                         else SAArtificialViscosity(alpha=phase.alpha, h=h))
        if phase.beta > 0:
            terms.append(SAArtificialViscosityBetaH(beta=phase.beta) if own
                         else SAArtificialViscosityBeta(beta=phase.beta, h=h))
        if phase.viscosity > 0 and phase.viscous_update != "implicit":
            terms.append(SANoSlip() if self.slip == "no-slip" else SAFreeSlip())
        if phase.eos.needs_energy:
            terms.append(SAEnergy())
            if phase.alpha > 0:
                terms.append(SAHeatingH(alpha=phase.alpha) if own
                             else SAHeating(alpha=phase.alpha, h=h))
            if phase.beta > 0:
                terms.append(SAHeatingBetaH(beta=phase.beta) if own
                             else SAHeatingBeta(beta=phase.beta, h=h))
        return tuple(terms)

    def rate_stages(self, phases, *, scene, kernel):
        """The wall terms of the fluid ``phases`` (phase k = index k): a row stage with a
        block where Omega_i > 0 (phases with the same terms share a rule) and a block
        where zeta_i < zeta_min = dx/4 (the elastic reaction's range, SPHERA's)."""
        h, dim = scene.h, scene.dimension
        w0 = float(kernel.W(np.zeros(1), h, dim)[0])
        by_terms: dict[tuple, list[int]] = {}
        for k, p in enumerate(phases):
            by_terms.setdefault(self.phase_terms(p, gravity=scene.gravity, h=h, w0=w0), []).append(k)
        fluid = tuple(range(len(phases)))
        integral = RowBlock(RowGuard("om", ">", 0.0),
                            tuple(RowRule(tuple(ks), terms) for terms, ks in by_terms.items()))
        reaction = RowBlock(RowGuard("zeta", "<", 0.25 * scene.dx),
                            (RowRule(fluid, (SAReaction(h=h, zmin=0.25 * scene.dx),)),))
        return [RowStage("wall terms of the balance equations", "fluid", (integral, reaction))]

    def keep_inside(self, x, dx):
        """Mask of points at least dx/2 on the fluid side of the wall (region clipping)."""
        return wg.signed_distance_all(self.geometry, x) >= 0.5 * dx * (1 - 1e-9)

    def bind(self, sim):
        return SemiAnalyticRuntime(self, sim)
