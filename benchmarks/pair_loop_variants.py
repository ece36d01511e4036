"""Hand-written twins of dam-break-2d's balance loop on a frozen state (a script, not a test):

    NUMBA_NUM_THREADS=1 python benchmarks/pair_loop_variants.py [--dx 0.02] [--t 0.3]

Runs the scene to ``--t``, then times, on that state and its neighbour list, the loop of
continuity + pressure gradient + Monaghan viscosity written with and without each branch
(Pi_ij's early return for receding pairs, the kernel's q < 2 test, the r2 > 0 guard), and
a half (symmetric) list with private accumulators, against the generated stage. Each is
checked against the generated stage's rates. What it showed: the Pi_ij branch alone kept
the loop from vectorising (benchmarks/RESULTS.md, session 13).
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit, prange

from sphkit.scene import load_scene
from sphkit.solver import Simulation

FM = {"contract", "arcp", "nsz", "afn", "reassoc"}


@njit(inline="always")
def _dw_branch(q):
    t = 1.0 - 0.5 * q
    return -5.0 * q * t * t * t if q < 2.0 else 0.0


@njit(inline="always")
def _dw_clamp(q):
    t = max(1.0 - 0.5 * q, 0.0)
    return -5.0 * q * t * t * t


def make_full(kernel_branch, av_branch, live_select):
    """The full-list loop with the chosen branches (compile-time constants)."""
    @njit(parallel=True, fastmath=FM, error_model="numpy")
    def loop(rows, off, idx, x, v, rho, p, c, m, drho, dv, inv_h, dwfac, alpha, beta, h):
        for row in prange(rows.shape[0]):
            i = rows[row]
            xi0, xi1, vi0, vi1, ri, pri, ci = x[i, 0], x[i, 1], v[i, 0], v[i, 1], rho[i], p[i], c[i]
            a0 = a1 = ad = 0.0
            for jj in range(off[i], off[i + 1]):
                j = idx[jj]
                d0, d1 = xi0 - x[j, 0], xi1 - x[j, 1]
                r2 = d0 * d0 + d1 * d1
                live = r2 > 0.0
                r = (np.sqrt(r2) if live else 1.0) if live_select else np.sqrt(r2)
                q = r * inv_h
                dw = dwfac * (_dw_branch(q) if kernel_branch else _dw_clamp(q))
                if live_select:
                    dw = dw if live else 0.0
                vr = (vi0 - v[j, 0]) * d0 + (vi1 - v[j, 1]) * d1
                mj, rj = m[j], rho[j]
                f = dw / r
                ad += mj * vr * f
                pij = pri / (ri * ri) + p[j] / (rj * rj)
                if av_branch:
                    if vr < 0.0:
                        mu = h * vr / (r2 + 0.01 * h * h)
                        pij += (-alpha * 0.5 * (ci + c[j]) * mu + beta * mu * mu) / (0.5 * (ri + rj))
                else:
                    mu = h * min(vr, 0.0) / (r2 + 0.01 * h * h)
                    pij += (-alpha * 0.5 * (ci + c[j]) * mu + beta * mu * mu) / (0.5 * (ri + rj))
                s = -mj * pij * f
                a0 += s * d0
                a1 += s * d1
            drho[i] += ad
            dv[i, 0] += a0
            dv[i, 1] += a1
    return loop


@njit(error_model="numpy")
def half_list(rows, off, idx, n):
    """Each pair once: j > i, or j not a row (a wall particle)."""
    isrow = np.zeros(n, np.bool_)
    for i in rows:
        isrow[i] = True
    cnt = np.zeros(n + 1, np.int64)
    for i in rows:
        for jj in range(off[i], off[i + 1]):
            if idx[jj] > i or not isrow[idx[jj]]:
                cnt[i + 1] += 1
    cnt = np.cumsum(cnt)
    out = np.empty(cnt[n], idx.dtype)
    pos = cnt[:-1].copy()
    for i in rows:
        for jj in range(off[i], off[i + 1]):
            j = idx[jj]
            if j > i or not isrow[j]:
                out[pos[i]] = j
                pos[i] += 1
    return cnt, out, isrow


@njit(parallel=True, fastmath=FM, error_model="numpy")
def half_loop(rows, hoff, hidx, isrow, x, v, rho, p, c, m, acc, nchunk, inv_h, dwfac, alpha, beta, h):
    """The half list, rows in ``nchunk`` blocks with private accumulators acc[chunk]."""
    nr = rows.shape[0]
    for ch in prange(nchunk):
        A = acc[ch]
        for row in range(nr * ch // nchunk, nr * (ch + 1) // nchunk):
            i = rows[row]
            xi0, xi1, vi0, vi1, ri, ci, mi = x[i, 0], x[i, 1], v[i, 0], v[i, 1], rho[i], c[i], m[i]
            pri = p[i] / (ri * ri)
            a0 = a1 = ad = 0.0
            for jj in range(hoff[i], hoff[i + 1]):
                j = hidx[jj]
                d0, d1 = xi0 - x[j, 0], xi1 - x[j, 1]
                r2 = d0 * d0 + d1 * d1
                r = np.sqrt(r2)
                f = dwfac * _dw_clamp(r * inv_h) / r
                vr = (vi0 - v[j, 0]) * d0 + (vi1 - v[j, 1]) * d1
                mj, rj = m[j], rho[j]
                mu = h * min(vr, 0.0) / (r2 + 0.01 * h * h)
                s = (pri + p[j] / (rj * rj)
                     + (-alpha * 0.5 * (ci + c[j]) * mu + beta * mu * mu) / (0.5 * (ri + rj))) * f
                ad += mj * vr * f
                a0 -= mj * s * d0
                a1 -= mj * s * d1
                if isrow[j]:
                    A[j, 0] += mi * vr * f
                    A[j, 1] += mi * s * d0
                    A[j, 2] += mi * s * d1
            A[i, 0] += ad
            A[i, 1] += a0
            A[i, 2] += a1


def best_of(fn, n=300):
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--t", type=float, default=0.3)
    a = ap.parse_args(argv)
    sim = Simulation(load_scene("dam-break-2d", [f"numerics.dx={a.dx}"]))
    while sim.t < a.t:
        sim.step()
    F, R, nl = sim.F, sim.R, sim.neighbours
    rows = sim.gather_rows("fluid")
    k = next(k for k, s in enumerate(sim.plan.stages) if getattr(s, "name", "") == "balance equations")
    stage, PP, (inv_h, _, dwfac) = getattr(sim.module, f"stage_{k}"), sim._pp[k], sim.smoothing.kernel_args
    alpha, beta, h = (float(v) for v in PP[-1][:3])

    def generated():
        R.drho[:] = 0.0
        R.dv[:] = 0.0
        stage(rows, nl.offsets, nl.index, F, R, PP, *sim.smoothing.kernel_args)
    t = best_of(generated)
    ref = R.dv.copy()
    print(f"generated stage {k}: {1e3 * t:.3f} ms per call ({len(rows)} rows, "
          f"{(nl.offsets[rows + 1] - nl.offsets[rows]).mean():.1f} candidates per row)")
    n = len(F.x)
    drho, dv = np.zeros(n), np.zeros((n, 2))
    args = (F.x, F.v, F.rho, F.p, F.c, F.m)
    for av in (True, False):
        for kb in (True, False):
            for ls in (True, False):
                loop = make_full(kb, av, ls)

                def run():
                    drho[:] = 0.0
                    dv[:] = 0.0
                    loop(rows, nl.offsets, nl.index, *args, drho, dv, inv_h, dwfac, alpha, beta, h)
                t = best_of(run)
                print(f"full list, Pi branch {av!s:5} kernel branch {kb!s:5} r2 > 0 guard {ls!s:5}: "
                      f"{1e3 * t:.3f} ms, max |dv - generated| {np.abs(dv - ref).max():.1e}")
    hoff, hidx, isrow = half_list(rows, nl.offsets, nl.index, n)
    acc = np.zeros((2, n, 3))

    def run_half():
        acc[:] = 0.0
        half_loop(rows, hoff, hidx, isrow, *args, acc, 2, inv_h, dwfac, alpha, beta, h)
    t = best_of(run_half)
    s = acc.sum(0)
    print(f"half list ({len(hidx)} entries), branch-free: {1e3 * t:.3f} ms, "
          f"max |dv - generated| {np.abs(s[rows, 1:] - ref[rows]).max():.1e}")


if __name__ == "__main__":
    main()
