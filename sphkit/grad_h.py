"""Grad-h SPH: the summation density solved together with the smoothing length.

For the rows of a plan whose phases take ``h = "grad-h"`` (docs/variable_h.md), before the
equation of state of every rate evaluation,

    rho_i = sum_j m_j W(r_ij, h_i)   (j = i included),   h_i = eta (m_i / rho_i)^(1/D)

are solved together by Newton's method on f(h_i) = rho_sum(h_i) - rho_h(h_i),
rho_h = m_i (eta / h_i)^D (Price 2012, J. Comput. Phys. 231:759, sec. 2.4; Springel &
Hernquist 2002):

    f'(h_i) = sum_j m_j dW(r_ij, h_i)/dh_i + D rho_h / h_i,    h_i <- h_i - f / f'

starting from the h of the previous evaluation. A row is converged when the Newton step
|dh_i| < TOL h_i: it then keeps its h_i and the summation density at that h_i, so rho_i
and eta (m_i/rho_i)^(1/D) agree to about D Omega_i TOL. Only the rows not yet converged
are summed again (the generated gather of :class:`sphkit.stages.SummationStage`); a step
that is not a finite positive contraction (f' <= 0, or h off by more than a factor 2) is
replaced by the fixed-point value eta (m_i / rho_sum)^(1/D), limited to [h/2, 2h]. Between
iterations the Verlet list is rebuilt if the new h outgrows it (``VerletList.holds``).

Then, at the converged h,

    Omega_i = 1 - (dh_i/drho_i) sum_j m_j dW(r_ij, h_i)/dh_i
            = 1 + h_i / (D rho_i) sum_j m_j dW(r_ij, h_i)/dh_i                  [-]

(dh/drho = -h/(D rho)), which the grad-h pair terms read (sphkit.terms.grad_h). The self
term is m_i W(0, h_i) = m_i w0 / h_i^D in rho and -D m_i w0 / h_i^(D+1) in the h-sum.
"""
from __future__ import annotations

import numpy as np

from .errors import SimulationError

TOL = 1e-6                          # relative Newton step at which a row is converged [-]
MAX_ITERATIONS = 30


class DensityIteration:
    """The density-h solve of the grad-h ``rows`` (factors ``eta``) of a plan (dimension
    ``dim``, kernel ``kernel``)."""

    def __init__(self, rows, eta, dim: int, kernel):
        self.rows, self.dim = rows, dim
        self.eta = np.zeros(int(rows.max()) + 1 if len(rows) else 0)
        self.eta[rows] = eta                                        # by particle id
        self.w0 = float(kernel.W(np.array([0.0]), 1.0, dim)[0])     # W(0, h) h^D [-]
        self.iterations = 0            # Newton passes of the last solve
        self.total_iterations = 0

    def solve(self, sim, stage_fn, PP) -> None:
        """Iterate to convergence, then set F.rho, F.h and F.omega on the rows."""
        F, R, D = sim.F, sim.R, self.dim
        todo = self.rows
        for it in range(1, MAX_ITERATIONS + 1):
            nl = sim.neighbour_list()
            R.rsum[todo] = 0.0
            R.hsum[todo] = 0.0
            stage_fn(todo, nl.offsets, nl.index, F, R, PP, *sim.smoothing.kernel_args)
            h, m = F.h[todo], F.m[todo]
            self_w = m * self.w0 / h**D
            rho = R.rsum[todo] + self_w
            drho_dh = R.hsum[todo] - D * self_w / h
            eta = self.eta[todo]
            rho_h = m * eta**D / h**D
            fprime = drho_dh + D * rho_h / h
            step = (rho - rho_h) / fprime
            F.rho[todo] = rho
            F.omega[todo] = 1.0 + h / (D * rho) * drho_dh
            done = np.abs(step) < TOL * h
            new = h - step
            bad = ~(fprime > 0) | ~(new > 0.5 * h) | ~(new < 2.0 * h)
            if bad.any():
                fixed = eta * (m / rho) ** (1.0 / D)
                new = np.where(bad, np.clip(fixed, 0.5 * h, 2.0 * h), new)
                done &= ~bad
            F.h[todo[~done]] = new[~done]
            todo = todo[~done]
            if len(todo) == 0:
                break
        else:
            i = int(todo[0])
            raise SimulationError(
                f"grad-h: the density-h iteration did not converge in {MAX_ITERATIONS} passes for "
                f"{len(todo)} particles at t = {sim.t:.6g} s (step {sim.step_count}); first: id {i} "
                f"with h = {F.h[i]:.4g} m, rho = {F.rho[i]:.4g} kg/m3")
        self.iterations = it
        self.total_iterations += it
