"""SA wall integrals of 2D segments: crossings, relevant neighbours and the angular quadrature.

:func:`sa_segment_2d` integrates over the rays one segment owns, :func:`sa_elements_2d`
does all segments of a union at once (rows in the layout ``ROW_2D`` of
:mod:`sphkit.boundaries.sa_integrals`, where the maths is described).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .sa_quadrature import (_GW, _GX, _HALF_PI, _INF, _MAXORDER, _MAXPCS, _TIE, _ZTINY, _grade,
                            _isort, _owned_until, _push, _wrap)
from .sa_radial import _KNOTS, _NPIECE, _SIGMA2, _SUPPORT, sa_prims_2d


# ---------------------------------------------------------------------------------------
# numba: 2D segments
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _cross2d(x0x, x0y, dx, dy, A, B, N, f, R):
    """Crossing of the ray x0 + t d (0 <= t < R) with segment f: (t, +1 entry / -1 exit / 0)."""
    nx = N[f, 0]
    ny = N[f, 1]
    dn = dx * nx + dy * ny
    if dn == 0.0:
        return -1.0, 0
    ax = A[f, 0]
    ay = A[f, 1]
    zeta = (x0x - ax) * nx + (x0y - ay) * ny
    t = -zeta / dn
    if t < 0.0 or t >= R:
        return -1.0, 0
    px = x0x + t * dx - ax
    py = x0y + t * dy - ay
    ex = B[f, 0] - ax
    ey = B[f, 1] - ay
    s = px * ex + py * ey
    if s < 0.0 or s > ex * ex + ey * ey:
        return -1.0, 0
    return t, (1 if dn < 0.0 else -1)


@numba.njit(cache=True)
def _foot_angle_2d(x0x, x0y, A, N, f, tx, ty, nx, ny):
    """|zeta_f| and the angle (in the frame psi of the current element: direction
    sin(psi) t - cos(psi) n) of the foot direction of element f."""
    fnx = N[f, 0]
    fny = N[f, 1]
    zf = (x0x - A[f, 0]) * fnx + (x0y - A[f, 1]) * fny
    sg = 1.0 if zf > 0.0 else -1.0
    ux = -sg * fnx
    uy = -sg * fny
    return abs(zf), math.atan2(ux * tx + uy * ty, -(ux * nx + uy * ny))


@numba.njit(cache=True)
def _relevant_2d(x0x, x0y, h, A, B, N, elems, e, zeta, exits, R, rel):
    """Indices (into A, B, N) of the other segments that can be crossed, within R, by a ray
    through segment e; written to rel, count returned. A segment is dropped when it lies
    (up to _TIE*h) outside the wedge x0-e, at or above x0's level, or, without exits, on or
    behind e's line."""
    nx = N[e, 0]
    ny = N[e, 1]
    vax = A[e, 0] - x0x
    vay = A[e, 1] - x0y
    vbx = B[e, 0] - x0x
    vby = B[e, 1] - x0y
    pax = -vay
    pay = vax
    if pax * vbx + pay * vby < 0.0:
        pax = -pax
        pay = -pay
    pbx = -vby
    pby = vbx
    if pbx * vax + pby * vay < 0.0:
        pbx = -pbx
        pby = -pby
    la = math.sqrt(pax * pax + pay * pay)
    lb = math.sqrt(pbx * pbx + pby * pby)
    sides = zeta > 0.0 and la > 0.0 and lb > 0.0
    if sides:
        pax /= la
        pay /= la
        pbx /= lb
        pby /= lb
    tol = _TIE * h
    nrel = 0
    for kk in range(elems.shape[0]):
        f = elems[kk]
        if f == e:
            continue
        zf = (x0x - A[f, 0]) * N[f, 0] + (x0y - A[f, 1]) * N[f, 1]
        if abs(zf) >= R:
            continue
        px = A[f, 0] - x0x
        py = A[f, 1] - x0y
        qx = B[f, 0] - x0x
        qy = B[f, 1] - x0y
        zp = zeta + px * nx + py * ny
        zq = zeta + qx * nx + qy * ny
        if zp >= zeta - tol and zq >= zeta - tol:
            continue
        if (not exits) and zp <= tol and zq <= tol:
            continue
        if sides:
            if px * pax + py * pay <= tol and qx * pax + qy * pay <= tol:
                continue
            if px * pbx + py * pby <= tol and qx * pbx + qy * pby <= tol:
                continue
        rel[nrel] = f
        nrel += 1
    return nrel


@numba.njit(cache=True)
def _segment_2d(x0x, x0y, h, kid, A, B, N, elems, k, exits, order,
                cr_r, cr_t, cr_i, rel, bp, pc):
    e = elems[k]
    R = _SUPPORT[kid] * h
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ax = A[e, 0]
    ay = A[e, 1]
    ex = B[e, 0] - ax
    ey = B[e, 1] - ay
    ln = math.sqrt(ex * ex + ey * ey)
    if ln <= 0.0:
        return zero
    tx = ex / ln
    ty = ey / ln
    nx = N[e, 0]
    ny = N[e, 1]
    zeta = (x0x - ax) * nx + (x0y - ay) * ny
    if zeta < 0.0 or zeta >= R:
        return zero
    if zeta < _ZTINY * h:
        zeta = 0.0
    sa_ = (ax - x0x) * tx + (ay - x0y) * ty
    lo = max(math.atan2(sa_, zeta), -math.acos(zeta / R))
    hi = min(math.atan2(sa_ + ln, zeta), math.acos(zeta / R))
    if not hi > lo:
        return zero
    npc = _NPIECE[kid]
    nrel = _relevant_2d(x0x, x0y, h, A, B, N, elems, e, zeta, exits, R, rel)
    # ---- split points: psi = 0, knots of e; ends, foot and knot directions of the others
    nb = 2
    bp[0] = lo
    bp[1] = hi
    nb = _push(bp, nb, 0.0, lo, hi)
    for j in range(1, npc):
        kn = _KNOTS[kid, j] * h
        if zeta < kn:
            g = math.acos(zeta / kn)
            nb = _push(bp, nb, g, lo, hi)
            nb = _push(bp, nb, -g, lo, hi)
    for kk in range(nrel):
        f = rel[kk]
        for end in range(2):
            if end == 0:
                px = A[f, 0] - x0x
                py = A[f, 1] - x0y
            else:
                px = B[f, 0] - x0x
                py = B[f, 1] - x0y
            nb = _push(bp, nb, math.atan2(px * tx + py * ty, -(px * nx + py * ny)), lo, hi)
        azf, pu = _foot_angle_2d(x0x, x0y, A, N, f, tx, ty, nx, ny)
        if azf > 0.0 and azf < R:
            nb = _push(bp, nb, pu, lo, hi)
            for j in range(1, npc + 1):
                kn = _KNOTS[kid, j] * h
                if azf < kn:
                    g = math.acos(azf / kn)
                    nb = _push(bp, nb, _wrap(pu + g), lo, hi)
                    nb = _push(bp, nb, _wrap(pu - g), lo, hi)
    _isort(bp, nb)
    # ---- quadrature
    om = 0.0
    gx = 0.0
    gy = 0.0
    lap = 0.0
    lapn = 0.0
    mxx = 0.0
    mxy = 0.0
    myy = 0.0
    tie = _TIE * h
    for ib in range(nb - 1):
        a = bp[ib]
        b = bp[ib + 1]
        if b - a <= 1e-15:
            continue
        mid = 0.5 * (a + b)
        sa = _INF
        sb = _INF
        if zeta > 0.0:
            if mid >= 0.0:
                sb = _HALF_PI - b
            else:
                sa = a + _HALF_PI
        if nrel > 0:
            dmx = math.sin(mid) * tx - math.cos(mid) * nx
            dmy = math.sin(mid) * ty - math.cos(mid) * ny
            for kk in range(nrel):
                f = rel[kk]
                r, typ = _cross2d(x0x, x0y, dmx, dmy, A, B, N, f, R)
                if typ == 0:
                    continue
                azf, pu = _foot_angle_2d(x0x, x0y, A, N, f, tx, ty, nx, ny)
                if azf == 0.0:
                    continue
                for sg in (-1.0, 1.0):
                    p = mid + _wrap(pu + sg * _HALF_PI - mid)
                    if p >= b:
                        sb = min(sb, p - b)
                    elif p <= a:
                        sa = min(sa, a - p)
        npcs = _grade(a, b, sa, sb, pc)
        for ip in range(npcs):
            half = 0.5 * (pc[ip, 1] - pc[ip, 0])
            cen = 0.5 * (pc[ip, 1] + pc[ip, 0])
            for iq in range(order):
                psi = cen + half * _GX[order, iq]
                w = half * _GW[order, iq]
                sp = math.sin(psi)
                cp = math.cos(psi)
                dx = sp * tx - cp * nx
                dy = sp * ty - cp * ny
                re = zeta / cp
                rout = R
                if nrel > 0:
                    m = 0
                    for kk in range(nrel):
                        f = rel[kk]
                        r, typ = _cross2d(x0x, x0y, dx, dy, A, B, N, f, R)
                        if typ != 0 and abs(r - re) > tie:
                            cr_r[m] = r
                            cr_t[m] = typ
                            cr_i[m] = f
                            m += 1
                    rout = _owned_until(re, e, cr_r, cr_t, cr_i, m, exits, R)
                    if rout < 0.0:
                        continue
                i1, j0, j1, j2 = sa_prims_2d(kid, re / h)
                if rout < R:
                    o1, o2, o3, o4 = sa_prims_2d(kid, rout / h)
                    i1 -= o1
                    j0 -= o2
                    j1 -= o3
                    j2 -= o4
                om += w * i1
                wj1 = w * j1
                gx += wj1 * dx
                gy += wj1 * dy
                lap += w * j0
                lapn += w * j0 * cp * cp
                wj2 = w * j2
                mxx += wj2 * dx * dx
                mxy += wj2 * dx * dy
                myy += wj2 * dy * dy
    s2 = _SIGMA2[kid]
    return (s2 * om, s2 / h * gx, s2 / h * gy, s2 / (h * h) * lap, s2 / (h * h) * lapn,
            s2 * mxx, s2 * mxy, s2 * myy)


@numba.njit(cache=True)
def sa_segment_2d(x0x, x0y, h, kid, A, B, N, elems, k, exits, order):
    """SA integrals of the 2D wall segment elems[k] for the particle at (x0x, x0y).

    A, B, N: (nseg, 2) float64 arrays of segment ends and unit normals (into the fluid);
    elems: int64 indices of the segments near the particle (the union whose first
    crossings decide which rays segment elems[k] owns); h [m]; kid = kernel_id(kernel);
    exits: end solid intervals at back-facing crossings; order: Gauss points per piece
    (1..16, 8 recommended). Returns (Omega, Gx, Gy, L, L_n, Mxx, Mxy, Myy) of the rays that
    segment owns (M symmetric).
    """
    ne = elems.shape[0]
    order = min(max(order, 1), _MAXORDER)
    cr_r = np.empty(ne)
    cr_t = np.empty(ne, dtype=np.int64)
    cr_i = np.empty(ne, dtype=np.int64)
    rel = np.empty(ne, dtype=np.int64)
    bp = np.empty(16 + 10 * ne)
    pc = np.empty((_MAXPCS, 2))
    return _segment_2d(x0x, x0y, h, kid, A, B, N, elems, k, exits, order,
                       cr_r, cr_t, cr_i, rel, bp, pc)


@numba.njit(cache=True)
def sa_elements_2d(x0x, x0y, h, kid, A, B, N, elems, exits, order, out):
    """All segments of elems at once: out[k, :] = sa_segment_2d(..., k, ...) (layout ROW_2D).
    The sums over k are the integrals over V' of the union."""
    ne = elems.shape[0]
    order = min(max(order, 1), _MAXORDER)
    cr_r = np.empty(ne)
    cr_t = np.empty(ne, dtype=np.int64)
    cr_i = np.empty(ne, dtype=np.int64)
    rel = np.empty(ne, dtype=np.int64)
    bp = np.empty(16 + 10 * ne)
    pc = np.empty((_MAXPCS, 2))
    for k in range(ne):
        res = _segment_2d(x0x, x0y, h, kid, A, B, N, elems, k, exits, order,
                          cr_r, cr_t, cr_i, rel, bp, pc)
        for c in range(8):
            out[k, c] = res[c]
