"""The per-simulation runtime of a semi-analytic wall (:mod:`sphkit.runtime` protocol).

It holds the oriented geometry, its element grid and the tables, and implements:

- ``run("integrals", F, R)``: the wall integrals of the current positions into the rate
  fields om, G, M, L, TL, TLn, zeta, uw, KB, KG, nz and the drift since the previous
  evaluation (:mod:`sphkit.boundaries.sa_rows`); the generated row stage of the plan then
  applies the wall terms (:mod:`sphkit.boundaries.sa_terms`);
- ``time_step_limits``: ``wall-av``, the step at which the wall's artificial viscosity
  cannot reverse the normal velocity;
- ``crossings(x, dx)``: the fluid rows that went through the wall;
- ``viscous_blocks(rows, F)``: the laminar wall term for the implicit viscous update;
- ``state()`` / ``load_state(arrays, t)``: the positions of the previous evaluation (the
  reaction's drift), so that a resumed run repeats an uninterrupted one.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from ..outlets import inside_outlets
from ..periodic import moved2
from ..runtime import Runtime
from . import wall_geometry as wg
from .sa_integrals import kernel_id
from .sa_planes import _has_right_angle, plane_table
from .sa_rows import _integrals
from .sa_wedge import wedge_table


@numba.njit(cache=True)
def _viscous_blocks(rows, mu, rho, om, L, TL, uw_all, slip, B, uw):
    """B_k = -4 nu_i (s L_i I + (1 - s) TL_i) and uw_k = u_w,i for i = rows[k]; B_k = 0
    with no wall within the support (SemiAnalyticRuntime.viscous_blocks)."""
    d = B.shape[1]
    for k in range(len(rows)):
        i = rows[k]
        f = -4.0 * mu[i] / rho[i] if om[i] > 0.0 else 0.0
        for a in range(d):
            uw[k, a] = uw_all[i, a]
            for b in range(d):
                B[k, a, b] = f * (slip * L[i] * (1.0 if a == b else 0.0) + (1.0 - slip) * TL[i, a, b])


@numba.njit(cache=True)
def _crossing_candidates(x, x_prev, zeta, held, margin, R, period):
    """Rows that may have reached a wall element since x_prev (SemiAnalyticRuntime.crossings):
    min(|zeta|, R) <= drift + margin (zeta = inf: no element within R), zeta < 0, or held
    (no zeta) and moved."""
    out = np.empty(x.shape[0], dtype=np.int64)
    k = 0
    for i in range(x.shape[0]):
        drift = np.sqrt(moved2(x, x_prev, i, period))
        if min(abs(zeta[i]), R) <= drift + margin or zeta[i] < 0.0 or (held[i] and drift > 0.0):
            out[k] = i
            k += 1
    return out[:k]


@numba.njit(cache=True)
def _max_damping(n, alpha, beta, phase, c, TLn, KG, h, hs, skip):
    """max over rows not skipped of 2 alpha c h |tr TLn| + 8 beta h^2 KG, h = hs[i] unless
    hs is None (SemiAnalyticRuntime.max_damping_rate)."""
    best = 0.0
    masked = len(skip) > 0
    dim = TLn.shape[1]
    for i in range(n):
        if masked and skip[i]:
            continue
        tr = 0.0
        for a in range(dim):
            tr -= TLn[i, a, a]
        ph = phase[i]
        hi = h
        if hs is not None:
            hi = hs[i]
        best = max(best, 2.0 * alpha[ph] * c[i] * hi * tr + 8.0 * beta[ph] * (hi * hi) * KG[i])
    return best


def outlets_behind_walls(scene, geometry, grid) -> list[str]:
    """Notices for outlet boxes that reach onto the solid side of a wall element.

    Inside an outlet box the wall check lets particles pass (they are past an opening), so
    a particle that goes through the wall where the box overlaps the solid is not
    reported; the SA integrals of its neighbours on the fluid side count that region as
    wall (V') while the particle is in it too, so their kernel sum exceeds 1 (flushing-2d
    with its box 0.01 m below the opening: 2.0 at the grain that then went through the
    wall). Tested on a lattice of spacing dx/4 over each box, within the element grid's
    reach of the wall."""
    out = []
    step = 0.25 * scene.dx
    for o in scene.outlets:
        lo = np.maximum(np.asarray(o.lower, dtype=np.float64), np.asarray(scene.lower))
        up = np.minimum(np.asarray(o.upper, dtype=np.float64), np.asarray(scene.upper))
        if np.any(up <= lo):
            continue
        axes = [np.linspace(a, b, max(2, int(np.ceil((b - a) / step)) + 1)) for a, b in zip(lo, up)]
        pts = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
        d = wg.signed_distance(geometry, grid, pts)
        behind = np.flatnonzero(d < -1e-9 * scene.dx)
        if len(behind):
            p = pts[behind[np.argmin(d[behind])]]
            out.append(f"outlet {o.name!r}: its box reaches behind the wall ({len(behind)} of "
                       f"{len(pts)} sample points on the solid side, e.g. x = {p.round(6).tolist()}): "
                       f"a particle that goes through the wall there is not reported, and the "
                       f"wall integrals of its neighbours count it twice; make the box end at "
                       f"the opening")
    return out


class SemiAnalyticRuntime(Runtime):
    """Per-simulation state of a semi-analytic wall: the oriented geometry, its element
    grid, the tables, and the integrals of the current positions (rate fields of sim.R,
    also reachable as attributes: omega, G, M, L, TL, TLn, zeta, uw, KB, KG, nz, drift).

    With per-particle h (plans with adaptive phases) row i takes its own h_i = F.h[i]:
    the tables, built for the scene's h, are read at zeta h/h_i and scaled (the integrals
    are homogeneous in h), the quadrature takes h_i, and the element grid of the integrals
    is rebuilt for the largest support kappa h_i whenever that outgrows it."""

    key = "walls"

    def __init__(self, model, sim):
        s = sim.scene
        self.model, self.sim = model, sim
        self.n = n = sim.n_fluid
        self.dim = d = s.dimension
        self.R = sim.plan.support_radius
        self.geometry = model.geometry
        x0 = sim.F.x[:n]                # points past an opening (outlets) are not behind a wall
        wg.check_orientation(self.geometry, x0[~inside_outlets(s, x0)], self.R)
        sim.notices += self.geometry.notices
        self.grid = wg.ElementGrid.build(self.geometry, self.R)     # distances, crossings
        sim.notices += outlets_behind_walls(s, self.geometry, self.grid)
        self.per_particle_h = bool(sim.plan.adaptive)
        self.kid = kernel_id(sim.plan.kernel)
        self.table = plane_table(sim.plan.kernel, s.h, d)
        # the edge table (a 2 x 2 stand-in: none, edges take the quadrature)
        self.wedge = (wedge_table(self.kid, s.h, self.R) if d == 3 and _has_right_angle(self.geometry)
                      else np.zeros((2, 2, 9)))
        self._elements = wg.element_arrays(self.geometry)
        self._use_grid(self.grid, self.R)
        R = sim.R
        self.omega, self.G, self.M, self.L = R.om, R.G, R.M, R.L
        self.TL, self.TLn, self.zeta, self.uw = R.TL, R.TLn, R.zeta, R.uw
        self.KB, self.KG, self.nz, self.drift = R.KB, R.KG, R.nz, R.drift
        self.zeta[:] = np.inf                # no element within the support yet
        phases = s.phases
        self.alpha = np.array([p.alpha for p in phases], dtype=np.float64)
        self.beta = np.array([p.beta for p in phases], dtype=np.float64)
        self.slip = 1.0 if model.slip == "no-slip" else 0.0
        self.h = s.h
        self._none_held = np.zeros(n, dtype=np.bool_)
        self._held = self._none_held             # held at the last integrals (no zeta)
        self._period = (np.zeros(d) if sim.box is None else np.asarray(sim.box.period, dtype=np.float64))
        # positions at the previous evaluation (the reaction's approach test reads the
        # drift since then: sphkit.boundaries.sa_terms); no drift before the first one
        self._x_prev = None

    def _record_drift(self, x):
        if self._x_prev is None:
            self.drift[:] = 0.0
        else:
            np.subtract(x, self._x_prev, out=self.drift)
            if self.sim.box is not None:        # a particle that crossed a seam moved little
                self.drift[:] = self.sim.box.min_image(self.drift)
        self._x_prev = x.copy()

    def _use_grid(self, grid, radius):
        """Take ``grid`` (built for ``radius``) as the element grid of the integrals."""
        A, B, T, PN = self._elements
        self.grid_radius = radius
        self._geo = (A, B, T, np.ascontiguousarray(self.geometry.N), PN, grid.lo, 1.0 / grid.cell,
                     grid.dims, grid.offsets, grid.index)

    def _row_lengths(self, F):
        """F.h with per-particle h, else None (every row takes the scene's h).
        The element grid of the integrals is then built for R 1.25^k, the smallest such
        radius (k >= 0) that holds the largest support: a function of the current lengths
        alone, so that a resumed run sums the same elements in the same order."""
        if not self.per_particle_h:
            return None
        reach = self.R / self.h * float(F.h[: self.n].max())
        k = max(0, math.ceil(math.log(reach / self.R) / math.log(1.25) - 1e-12))
        radius = self.R * 1.25**k
        if radius != self.grid_radius:
            self._use_grid(wg.ElementGrid.build(self.geometry, radius), radius)
        return F.h

    # ---- runtime protocol -------------------------------------------------------------
    def run(self, action, F, R):
        if action != "integrals":
            raise KeyError(f"unknown wall action {action!r}")
        self._record_drift(F.x[: self.n])
        # The held rows (bed grains, drained particles) are skipped: their rates are set
        # by the hold stages. Erosion runs before this stage, so a grain it releases has
        # its wall integrals, and the wall's pressure, from its first free evaluation.
        held, _ = self.sim.held_masks()
        self._held = self._none_held if held is None else held
        hs = self._row_lengths(F)
        _integrals(self.n, F.x, F.v, self._held, *self._geo, self.h, hs, self.kid, self.R,
                   self.model.order,
                   self.geometry.group, self.geometry.open_edge, self.table, self.wedge,
                   np.ascontiguousarray(self.geometry.V), R, 16 * numba.get_num_threads())

    def time_step_limits(self, F, R, imposed):
        """{"wall-av": k/2 / max gamma_i} over the rows not imposed (k: the integrator's
        decay range, sphkit.integrators), gamma_i of :meth:`max_damping_rate`."""
        gmax = self.max_damping_rate(F, imposed)
        return {"wall-av": self.sim.integrator.diffusion_range / 2.0 / gmax} if gmax > 0 else {}

    def max_damping_rate(self, F, skip):
        """Largest rate gamma_i [1/s] over the rows not skipped at which the wall's
        artificial viscosity damps the normal velocity: the derivative of its
        acceleration with respect to u_n,

            gamma_i = 2 alpha c_i h |tr TLn_i| + 8 beta h^2 sum_e K3_e |min(u_n,e, 0)|,

        so that a step with gamma dt <= 1 cannot reverse u_n (h = h_i with per-particle h)."""
        hs = F.h if self.per_particle_h else None
        return _max_damping(self.n, self.alpha, self.beta, F.phase, F.c, self.TLn, self.KG,
                            self.h, hs, skip)

    def viscous_blocks(self, rows, F):
        """The wall's laminar term of the given rows as dv_i/dt = -B_i (v_i - u_w,i) for the
        implicit update (sphkit.implicit): B_i = -4 nu_i (s L_i I + (1 - s) TL_i), s = 1
        for no-slip [1/s] (positive semi-definite: L_i and TL_i are <= 0), and u_w,i."""
        B = np.empty((len(rows), self.dim, self.dim))
        uw = np.empty((len(rows), self.dim))
        _viscous_blocks(rows, F.mu, F.rho, self.omega, self.L, self.TL, self.uw, self.slip, B, uw)
        return B, uw

    def penetrations(self, x, dx):
        """Fluid particles on the solid side of the wall (pseudo-normal signed distance < 0)."""
        d = wg.signed_distance(self.geometry, self.grid, x)
        return np.flatnonzero(d < 0.0)

    def crossings(self, x, dx):
        """:meth:`penetrations` of the current positions x of the fluid rows, tested only
        where a crossing is possible since the last wall integrals: a particle whose
        nearest element was |zeta| away there (zeta = inf: none within R) and which has
        moved less than |zeta| since cannot have reached any element. Tested: particles
        with min(|zeta|, R) <= drift + dx/4 or zeta < 0, and particles held at the
        integrals (no zeta) that have moved."""
        if self._x_prev is None or len(x) != len(self._x_prev):
            return self.penetrations(x, dx)
        reach = self.R      # zeta = inf says "none within the row's support": the smallest
        if self.per_particle_h:
            reach = min(reach, self.R / self.h * float(self.sim.F.h[: self.n].min()))
        idx = _crossing_candidates(x, self._x_prev, self.zeta, self._held, 0.25 * dx, reach,
                                   self._period)
        return idx[self.penetrations(x[idx], dx)]

    def state(self) -> dict:
        """The positions of the previous evaluation (the reaction's drift)."""
        return {} if self._x_prev is None else {"wall_x_prev": self._x_prev.copy()}

    def load_state(self, arrays: dict, t: float = np.nan):
        self._x_prev = arrays["wall_x_prev"].copy() if "wall_x_prev" in arrays else None
