"""Implicit (backward Euler) laminar viscosity between very viscous phases.

A phase with ``viscous_update = "implicit"`` (the eroded sediment of the flushing scenes,
750 Pa s) would set the explicit viscous limit dt <= 0.125 h^2 rho/mu, 4.6e-5 s at
dx = 0.01 m, half the CFL step. Its viscous exchange with phases that are implicit too,
and with the walls, is therefore taken out of the rate evaluation and applied after each
velocity update of the integrator as a backward Euler step over the stage's time tau:

    v_i' = v_i + tau [ sum_j K_ij (v_i' - v_j') - B_i (v_i' - u_w,i) ]
    K_ij = m_j 2 mu_ij / (rho_i rho_j) (x_ij . grad_i W_ij) / (r_ij^2 + eta^2)   (<= 0)
    B_i  = -4 nu_i (s L_i I + (1 - s) TL_i)      (semi-analytic wall; s = 1 no-slip)

the same Morris et al. (1997) term as :mod:`sphkit.terms.viscosity` (harmonic-mean mu_ij,
Manenti et al. eq. 5) and the semi-analytic wall term (Di Monaco et al. 2011). Against
dummy wall particles the neighbour velocity is their no-slip velocity ``vw``. Held
particles (bed grains, drained, outlet buffer) keep their velocities and enter as given
values. tau = dt/2 in the symplectic half step and dt in the full step (then
x' = x + dt (v + v')/2 moves by dt/2 times the change of v') and in forward Euler.

Backward Euler is L-stable: a mode of any stiffness decays in one step, as the grains of
a very viscous bed load should; it is first order in the viscous part (the rest of the
scheme keeps its order). The system is solved by conjugate gradients with the particles'
diagonal blocks as preconditioner: m_i K_ij = m_j K_ji makes it symmetric in the
mass-weighted inner product, and it is positive definite (>= I). The flushing scenes take
~15 iterations a solve.

The pairs between an implicit and an explicit phase (sediment with water: the harmonic
mean is below twice the water's viscosity) stay in the rate evaluation, so the explicit
viscous limit of an implicit particle is min(mu_i, 2 max mu_explicit)/rho_i
(:meth:`ImplicitViscosityRuntime.explicit_viscosity`, used by the time step).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .errors import SimulationError
from .kernels import piecewise_eval
from .periodic import min_image
from .runtime import Runtime, RuntimeComponent
from .terms.base import Term

TOLERANCE = 1e-12       # relative residual at which the iterations stop
MAX_ITERATIONS = 1000


@dataclass(frozen=True, kw_only=True, eq=False)
class ImplicitViscosity(Term, RuntimeComponent):
    """Plan entry and runtime component (:mod:`sphkit.runtime`): the phases (names and
    indices) whose mutual (and wall) viscosity is integrated implicitly."""

    phases: tuple[str, ...]
    indices: tuple[int, ...]
    h: float
    name = "laminar viscosity, implicit (backward Euler)"
    kind = "update"
    equation = ("after each velocity update: v_i' = v_i + tau [sum_j K_ij (v_i' - v_j') - B_i v_i'], "
                "K_ij the Morris term with mu_ij harmonic, B_i the wall term; preconditioned CG")
    reference = "Morris et al. 1997 eq. 8; Manenti et al. eq. 5; sphkit.implicit"

    def parameters(self):
        return {"phases": self.phases}

    def bind(self, sim) -> "ImplicitViscosityRuntime":
        return ImplicitViscosityRuntime(sim, self.indices)


def implicit_phases(scene) -> tuple[int, ...]:
    return tuple(k for k, p in enumerate(scene.phases) if p.viscous_update == "implicit")


# ---- numba: preconditioned conjugate gradients -----------------------------------------
@numba.njit(cache=True)
def _inverse_into(A, out):
    """out = the inverse of the 1x1, 2x2 or 3x3 matrix A (adjugate over determinant)."""
    d = A.shape[0]
    if d == 1:
        out[0, 0] = 1.0 / A[0, 0]
    elif d == 2:
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        out[0, 0], out[0, 1] = A[1, 1] / det, -A[0, 1] / det
        out[1, 0], out[1, 1] = -A[1, 0] / det, A[0, 0] / det
    else:
        for a in range(3):
            for b in range(3):
                a1, a2 = (b + 1) % 3, (b + 2) % 3
                b1, b2 = (a + 1) % 3, (a + 2) % 3
                out[a, b] = A[a1, b1] * A[a2, b2] - A[a1, b2] * A[a2, b1]
        det = A[0, 0] * out[0, 0] + A[0, 1] * out[1, 0] + A[0, 2] * out[2, 0]
        for a in range(3):
            for b in range(3):
                out[a, b] /= det


@numba.njit(cache=True)
def _diagonal_blocks(tau, S, B, Dm, D_inv):
    """Dm_k = (1 + tau S_k) I + tau B_k (B_k positive semi-definite) and its inverse."""
    d = B.shape[1]
    for k in range(len(S)):
        for a in range(d):
            for b in range(d):
                Dm[k, a, b] = tau * B[k, a, b] + ((1.0 + tau * S[k]) if a == b else 0.0)
        _inverse_into(Dm[k], D_inv[k])     # (in place: a row assignment would compile
                                            # numba's shape-mismatch message, seconds of it)


@numba.njit(cache=True)
def _apply(tau, x, start, K, local, Dm, out):
    """out = A x for the unknowns: (A x)_k = ((1 + tau S_k) I + tau B_k) x_k - tau sum_q |K_kq| x_q
    (Dm holds the diagonal blocks)."""
    n, d = x.shape
    _block_multiply(Dm, x, out)
    for k in range(n):
        for p in range(start[k], start[k + 1]):
            q = local[p]
            if q >= 0:
                w = tau * K[p]                 # = -tau |K_kq|
                for a in range(d):
                    out[k, a] += w * x[q, a]


@numba.njit(cache=True)
def _dot(m, a, b):
    """<a, b>_M = sum_k m_k a_k . b_k, the inner product in which A is symmetric."""
    s = 0.0
    for k in range(a.shape[0]):
        for c in range(a.shape[1]):
            s += m[k] * a[k, c] * b[k, c]
    return s


@numba.njit(cache=True)
def _block_multiply(blocks, x, out):
    """out_k = blocks_k x_k (one d x d block per unknown)."""
    for k in range(x.shape[0]):
        for a in range(x.shape[1]):
            s = 0.0
            for b in range(x.shape[1]):
                s += blocks[k, a, b] * x[k, b]
            out[k, a] = s


@numba.njit(cache=True)
def _conjugate_gradients(tau, x, b, m, start, K, local, Dm, D_inv, tol, max_iterations):
    """Solve A x = b in place, x the first guess, by conjugate gradients preconditioned
    with the diagonal blocks. m_k A_kq = m_q A_qk (K_kq m_k = K_qk m_q), so A is symmetric
    in <., .>_M. Stops when max |r_k| <= tol max |b_k|; since A >= I in that inner
    product, the error in v is at most the residual. Returns the iterations
    (max_iterations + 1 if not converged)."""
    n, d = x.shape
    r = np.empty_like(x)
    z = np.empty_like(x)
    Ap = np.empty_like(x)
    _apply(tau, x, start, K, local, Dm, Ap)
    bmax = 1e-300
    for k in range(n):
        for a in range(d):
            r[k, a] = b[k, a] - Ap[k, a]
            bmax = max(bmax, abs(b[k, a]))
    _block_multiply(D_inv, r, z)
    p = z.copy()
    rz = _dot(m, r, z)
    for it in range(1, max_iterations + 1):
        if _max_abs(r) <= tol * bmax:
            return it - 1
        _apply(tau, p, start, K, local, Dm, Ap)
        alpha = rz / _dot(m, p, Ap)
        for k in range(n):
            for a in range(d):
                x[k, a] += alpha * p[k, a]
                r[k, a] -= alpha * Ap[k, a]
        _block_multiply(D_inv, r, z)
        rz_new = _dot(m, r, z)
        beta = rz_new / rz
        rz = rz_new
        for k in range(n):
            for a in range(d):
                p[k, a] = z[k, a] + beta * p[k, a]
    return max_iterations + 1 if _max_abs(r) > tol * bmax else max_iterations


@numba.njit(cache=True)
def _max_abs(a):
    out = 0.0
    for k in range(a.shape[0]):
        for c in range(a.shape[1]):
            out = max(out, abs(a[k, c]))
    return out


@numba.njit(cache=True)
def _pairs(rows, offsets, index, x, m, rho, mu, member, n_fluid, R, inv_h, dwfac, eta2, df_tab,
           period, start, cols, K):
    """Neighbours j of each row i = rows[k] in an implicit phase (or dummy walls, j >= n_fluid)
    within the support R, in CSR form (start, cols), with the Morris coefficient
    K_ij = m_j 2 mu_ij/(rho_i rho_j) dW/dr r/(r^2 + eta^2) [1/s] (mu_ij harmonic; mu_i at
    walls). Returns the number of pairs."""
    dim = x.shape[1]
    p = 0
    for k in range(len(rows)):
        i = rows[k]
        start[k] = p
        for jj in range(offsets[i], offsets[i + 1]):
            j = index[jj]
            if j == i or not member[j]:
                continue
            r2 = 0.0
            for a in range(dim):
                t = min_image(x[i, a] - x[j, a], period[a])
                r2 += t * t
            if r2 >= R * R:
                continue
            r = np.sqrt(r2)
            if j >= n_fluid:
                mu_ij = mu[i]
            else:
                s = mu[i] + mu[j]
                mu_ij = 2.0 * mu[i] * mu[j] / s if s > 0.0 else 0.0
            dw = dwfac * piecewise_eval(df_tab, r * inv_h)
            K[p] = m[j] * 2.0 * mu_ij / (rho[i] * rho[j]) * dw * r / (r2 + eta2)
            cols[p] = j
            p += 1
    start[len(rows)] = p
    return p


@numba.njit(cache=True)
def _system(tau, rows, start, cols, K, local_of, v, vw, n_fluid, S, rhs, local):
    """S_k = sum_j |K_kj|, local[p] = the unknown of column p (-1: a given value) and
    rhs_k = v_k + tau sum_(j given) |K_kj| v_j (dummy wall particles, j >= n_fluid: vw_j)."""
    d = v.shape[1]
    for k in range(len(rows)):
        S[k] = 0.0
        for a in range(d):
            rhs[k, a] = v[rows[k], a]
        for p in range(start[k], start[k + 1]):
            j = cols[p]
            S[k] -= K[p]
            local[p] = local_of[j]
            if local[p] < 0:
                for a in range(d):
                    rhs[k, a] -= tau * K[p] * (vw[j, a] if j >= n_fluid else v[j, a])


@numba.njit(cache=True)
def _solve(tau, shift, rows, offsets, index, x, v, vw, m, rho, mu, member, n_fluid, R, inv_h,
           dwfac, eta2, df_tab, period, local_of, B, uw, tol, max_iterations):
    """The backward Euler step of :meth:`ImplicitViscosityRuntime.solve` in one call:
    the pairs, the system (wall blocks B_k, wall velocities uw_k), the preconditioned CG,
    then v_i <- v_i', x_i += shift (v_i' - v_i). Returns the CG iterations; above
    max_iterations (no convergence) v and x are left as they were."""
    k, d = len(rows), v.shape[1]
    size = 0
    for q in range(k):
        size += offsets[rows[q] + 1] - offsets[rows[q]]
    start = np.empty(k + 1, dtype=np.int64)
    cols = np.empty(size, dtype=np.int64)
    K = np.empty(size)
    p = _pairs(rows, offsets, index, x, m, rho, mu, member, n_fluid, R, inv_h, dwfac, eta2, df_tab,
               period, start, cols, K)
    for q in range(k):
        local_of[rows[q]] = q
    S, rhs, local = np.empty(k), np.empty((k, d)), np.empty(p, dtype=np.int64)
    _system(tau, rows, start, cols, K, local_of, v, vw, n_fluid, S, rhs, local)
    for q in range(k):
        local_of[rows[q]] = -1
    out = np.empty((k, d))
    m_rows = np.empty(k)
    for q in range(k):
        m_rows[q] = m[rows[q]]
        for a in range(d):
            out[q, a] = v[rows[q], a]
            for b in range(d):
                rhs[q, a] += tau * B[q, a, b] * uw[q, b]
    Dm = np.empty((k, d, d))
    D_inv = np.empty((k, d, d))
    _diagonal_blocks(tau, S, B, Dm, D_inv)
    iterations = _conjugate_gradients(tau, out, rhs, m_rows, start, K, local, Dm, D_inv, tol,
                                      max_iterations)
    if iterations > max_iterations:
        return iterations
    for q in range(k):
        i = rows[q]
        for a in range(d):
            change = out[q, a] - v[i, a]
            v[i, a] = out[q, a]
            x[i, a] += shift * change
    return iterations


# ---- the runtime ---------------------------------------------------------------------------
class ImplicitViscosityRuntime(Runtime):
    """Applies the backward Euler viscous step to the moving particles of implicit phases."""

    key = "implicit-viscosity"

    def __init__(self, sim, phases: tuple[int, ...]):
        s = sim.scene
        self.sim = sim
        self.n = n = sim.n_fluid
        self.member = np.zeros(sim.n, dtype=np.bool_)     # rows of implicit phases
        for k in phases:
            lo, hi = sim.ranges[k]
            self.member[lo:hi] = True
        wall_particles = sim.plan.wall_phase is not None
        if wall_particles:                                 # dummy walls: no-slip neighbours
            self.member[n:] = True
        self.wall_particles = wall_particles
        self.h = s.h
        self.eta2 = 0.01 * s.h * s.h
        self.support = sim.plan.support_radius
        k = sim.plan.kernel
        self.df_tab = k.tables(s.dimension)[1]   # f'(q) for piecewise_eval
        self.dwfac = k.sigma(s.dimension) / s.h ** (s.dimension + 1)
        self.period = (np.zeros(s.dimension) if sim.box is None
                       else np.asarray(sim.box.period, dtype=np.float64))
        self.dim = s.dimension
        explicit = [p.viscosity for k, p in enumerate(s.phases) if k not in phases and p.viscosity > 0]
        self.mu_explicit = max(explicit, default=0.0)
        self._local_of = np.full(sim.n, -1, dtype=np.int64)   # row -> unknown (scratch)
        self.iterations = 0               # CG iterations of the last solve
        self.max_iterations_seen = 0

    def explicit_viscosity(self, mu: np.ndarray) -> np.ndarray:
        """Viscosity [Pa s] of each fluid row in the explicit (rate) part: for implicit
        rows the largest harmonic mean with an explicit phase, < 2 mu_explicit."""
        out = np.array(mu, dtype=np.float64)
        m = self.member[: len(out)]
        out[m] = np.minimum(out[m], 2.0 * self.mu_explicit)
        return out

    def unknowns(self) -> np.ndarray:
        held, prescribed = self.sim.held_masks()
        move = self.member[: self.n].copy()
        if held is not None:
            move &= ~(held | prescribed)
        return np.flatnonzero(move)

    def after_velocity_update(self, tau, shift):
        self.solve(tau, shift)

    def solve(self, tau: float, shift: float) -> int:
        """Backward Euler viscous step over tau [s] for the moving implicit rows, then
        x += shift * (change of v) [shift in s]. Returns the number of CG iterations."""
        sim, F = self.sim, self.sim.F
        rows = self.unknowns()
        if len(rows) == 0 or tau <= 0.0:
            self.iterations = 0
            return 0
        B, uw = np.zeros((len(rows), self.dim, self.dim)), np.zeros((len(rows), self.dim))
        for rt in sim.runtimes:                 # a wall's viscous term (semi-analytic walls)
            blocks = rt.viscous_blocks(rows, F)
            if blocks is not None:
                B, uw = blocks
                break
        nl = sim.neighbours
        self.iterations = _solve(tau, shift, rows, nl.offsets, nl.index, F.x, F.v,
                                 F.vw if self.wall_particles else F.v, F.m, F.rho, F.mu,
                                 self.member, self.n, self.support, 1.0 / self.h, self.dwfac,
                                 self.eta2, self.df_tab, self.period, self._local_of, B, uw,
                                 TOLERANCE, MAX_ITERATIONS)
        if self.iterations > MAX_ITERATIONS:
            raise SimulationError(f"implicit viscosity: no convergence in {MAX_ITERATIONS} iterations "
                               f"({len(rows)} unknowns, tau = {tau:.3g} s) at t = {sim.t:.6g} s")
        self.max_iterations_seen = max(self.max_iterations_seen, self.iterations)
        return self.iterations
