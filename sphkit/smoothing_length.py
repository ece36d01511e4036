"""The smoothing length of a simulation: the plan's one h, or per-particle h.

Fixed h (every plan without an adaptive phase): the generated pair loops take the kernel
factors q = r / h, w = sigma_D / h^D W(q), dw = sigma_D / h^(D+1) W'(q) as the arguments
(inv_h, wfac, dwfac).

Adaptive h (some phase has ``h = "adaptive"``; docs/variable_h.md): before each rate
evaluation the rows of adaptive phases get

    h_i = eta (m_i / rho_i)^(1/D)                                                 [m]

from the density the integrator carries (continuity equation), the rows of the other
phases keep the scene's h; the pair loops average the kernel over the pair's two lengths
(Hernquist & Katz 1989: W_ij = (W(r, h_i) + W(r, h_j)) / 2), so pairwise antisymmetry and
with it the exact conservation of momentum and energy are kept.

Grad-h (the phases have ``h = "grad-h"``): h is part of the state, solved with the
summation density before each evaluation (:mod:`sphkit.grad_h`); the kernel lines are
the same per-particle ones, and the pair terms take the one-sided kernel values.

Neighbours with per-particle reach. A list built when the particles had lengths hb
(largest H_b) keeps the pairs with

    r_ij < max(R_i, R_j),   R_k = (1 + GROWTH) kappa hb_k + SKIN kappa H_b

(the cell search runs with the largest R). A pair left out had r_ij >= (1 + GROWTH) kappa
max(hb_i, hb_j) + 2 delta, delta = SKIN kappa H_b / 2; after displacements of at most d it
is still beyond both supports, kappa max(h_i, h_j), while

    d <= delta - max(0, max_k kappa (h_k - (1 + GROWTH) hb_k)) / 2

which is the reuse test: the displacement budget of a fixed-radius list, less half of
any growth of a particle's h beyond GROWTH. Pairs in the list beyond both supports add
exact zeros. A dense core next to a rarefied region (a charge expanding into vacuum)
then carries the pairs within its own reach, not all within the largest h of the run.
"""
from __future__ import annotations

import numpy as np

from .errors import SimulationError
from .grad_h import DensityIteration
from .loops import cells
from .neighbours import NeighbourList

SKIN = 0.15                         # Verlet skin, as a fraction of the support radius
GROWTH = 0.15                       # adaptive h: growth of h a list absorbs (fraction)


def _rows_of(scene, ranges, mode):
    """The particle rows of the phases with ``h = mode`` and their eta, as arrays."""
    rows, eta = [np.zeros(0, dtype=np.int64)], [np.zeros(0)]
    for p, (lo, hi) in zip(scene.phases, ranges):
        if p.h_mode == mode:
            rows.append(np.arange(lo, hi, dtype=np.int64))
            eta.append(np.full(hi - lo, p.eta or scene.h_over_dx))
    return np.concatenate(rows), np.concatenate(eta)


class SmoothingLength:
    """The smoothing length(s) of a simulation (``plan``, fields ``F``, phase ``ranges``)."""

    def __init__(self, plan, F, ranges):
        scene, k = plan.scene, plan.kernel
        dim, h = scene.dimension, scene.h
        self.dim, self.h, self.kappa = dim, h, k.support
        self.support = plan.support_radius          # fixed: kappa h
        self.adaptive = plan.adaptive
        self.grad_h = plan.grad_h
        self.iteration = None          # grad-h: the density-h solve (sphkit.grad_h)
        if not self.adaptive:
            self.kernel_args = (1.0 / h, k.sigma(dim) / h**dim, k.sigma(dim) / h ** (dim + 1))
            return
        self.kernel_args = (0.0, k.sigma(dim), k.sigma(dim))   # (unused, sigma_D, unused)
        # the rows whose h follows the integrated density ("adaptive"), and the grad-h rows
        self.rows, self.eta = _rows_of(scene, ranges, "adaptive")
        F.h[:] = h
        self._set_h(F)
        if self.grad_h:
            grad_rows, grad_eta = _rows_of(scene, ranges, "grad-h")
            # the Newton iteration starts from eta (m/rho)^(1/D) of the initial density
            F.h[grad_rows] = grad_eta * (F.m[grad_rows] / F.rho[grad_rows]) ** (1.0 / dim)
            self.iteration = DensityIteration(grad_rows, grad_eta, dim, k)
            F.omega[:] = 1.0          # and 1 at the rows of the other schemes

    def of_rows(self, F, rows) -> np.ndarray:
        """h of the adaptive ``rows`` from the current m and rho [m]."""
        return self.eta * (F.m[rows] / F.rho[rows]) ** (1.0 / self.dim)

    def update(self, F) -> None:
        """Set F.h on the adaptive rows from the current density (nothing with fixed h,
        nor with grad-h, where h is part of the state and solved with the summation
        density, :mod:`sphkit.grad_h`). Raises SimulationError if some rho <= 0 there (h
        undefined): the runner then keeps the last good state, as for its own checks."""
        self._set_h(F)

    def _set_h(self, F) -> None:
        if self.adaptive and len(self.rows):
            h = self.of_rows(F, self.rows)
            if not np.all(np.isfinite(h)):
                i = int(self.rows[np.flatnonzero(~np.isfinite(h))[0]])
                raise SimulationError(
                    f"particle id {i} has density rho = {F.rho[i]:.4g} kg/m3 within a step: its "
                    f"smoothing length eta (m/rho)^(1/D) is undefined")
            F.h[self.rows] = h

    def support_now(self, F) -> float:
        """kappa max h [m] (fixed: the plan's support radius)."""
        return self.kappa * float(np.max(F.h)) if self.adaptive else self.support

    def list_radius(self, support: float) -> float:
        """Radius of the cell search of a list built when the largest support radius was
        ``support`` [m]: (1 + SKIN) support, adaptive h (1 + GROWTH + SKIN) support."""
        return (1.0 + SKIN + (GROWTH if self.adaptive else 0.0)) * support

    def restrict(self, nl, x_built, h_built, support, period):
        """Adaptive h: the pairs of the list ``nl`` with r_ij < max(R_i, R_j) at the build
        (positions ``x_built``, lengths ``h_built`` and largest support radius ``support``
        [m]; module docstring); fixed h: ``nl`` itself."""
        if not self.adaptive:
            return nl
        reach = (1.0 + GROWTH) * self.kappa * h_built + SKIN * support
        offsets, index = cells.keep_within_reach(nl.offsets, nl.index, x_built, reach, period)
        return NeighbourList(offsets=offsets, index=index)

    def reuse_limit2(self, built: float, F, h_built=None) -> float:
        """The squared displacement [m2] below which a list built at the largest support
        radius ``built`` (adaptive h: and the lengths ``h_built``) still holds every pair
        within the support (negative: rebuild)."""
        if not self.adaptive:
            return (0.5 * SKIN * self.support) ** 2
        growth = self.kappa * float(np.max(F.h - (1.0 + GROWTH) * h_built))
        slack = 0.5 * SKIN * built - 0.5 * max(growth, 0.0)
        return slack * slack if slack > 0 else -1.0

    def fluid_h(self, F, n: int):
        """h of the fluid rows [m] from the current state: the scalar h (fixed) or an
        (n,) array, recomputed from rho (so that it depends on the state alone)."""
        if not self.adaptive:
            return self.h
        h = F.h[:n].copy() if self.grad_h else np.full(n, self.h)
        h[self.rows] = self.of_rows(F, self.rows)
        return h

    def probe(self, sim, position) -> dict[str, np.ndarray | float]:
        """Shepard-interpolated fluid pressure, velocity and density at a point (gauge):
        weights m_j/rho_j W(|x - x_j|, h_j) over the fluid particles whose support holds
        the point (h_j the scene's h, or the particle's with adaptive h)."""
        n, F, k, dim = sim.n_fluid, sim.F, sim.plan.kernel, self.dim
        d = F.x[:n] - np.asarray(position)
        r = np.linalg.norm(d if sim.box is None else sim.box.min_image(d), axis=1)
        if self.adaptive:
            hj = F.h[:n]
            near = np.flatnonzero(r < self.kappa * hj)
            w = F.m[near] / F.rho[near] * k.W(r[near], hj[near], dim)
        else:
            near = np.flatnonzero(r < self.support)
            w = F.m[near] / F.rho[near] * k.W(r[near], self.h, dim)
        if len(near) == 0:
            return {"pressure": np.nan, "velocity": np.full(3, np.nan), "density": np.nan}
        s = w.sum()
        vel = np.zeros(3)
        vel[:dim] = (w[:, None] * F.v[near]).sum(0) / s
        return {"pressure": float((w * F.p[near]).sum() / s), "velocity": vel,
                "density": float((w * F.rho[near]).sum() / s)}
