"""Polar-angle integrals of the 3D SA wall integrals.

The eight separable polar-angle factors and their tables (Gauss totals and Chebyshev
antiderivatives on graded pieces) used where no other element is crossed, and the split
points of the polar range where other elements are (:func:`_inner_breaks`). Used by
:mod:`sphkit.boundaries.sa_3d`; the maths is in :mod:`sphkit.boundaries.sa_integrals`.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .sa_quadrature import _GW, _GX, _HALF_PI, _INF, _grade, _isort, _push, _wrap
from .sa_radial import _KNOTS, _NPIECE, _SUPPORT, sa_prims_3d

_NCH = 16  # degree of the Chebyshev tables of the polar integrals (3D fast path)
_CHX = np.cos(np.pi * (np.arange(_NCH) + 0.5) / _NCH)
_CHC = np.cos(np.pi * np.outer(np.arange(_NCH) + 0.5, np.arange(_NCH)) / _NCH)


# ---------------------------------------------------------------------------------------
# numba: 3D triangles, polar-angle factors and tables
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _g8(kid, h, zeta, ph):
    """The 8 separable radial-angular factors at polar angle ph (from -n): I2 s, J2 s^2,
    J2 s c, J1 s, J1 s c^2, J3 s^3, J3 s^2 c, J3 s c^2 with s = sin ph, c = cos ph and the
    primitives at zeta / (h c)."""
    sf = math.sin(ph)
    cf = math.cos(ph)
    i2, j1, j2, j3 = sa_prims_3d(kid, zeta / cf / h)
    s2 = sf * sf
    sc = sf * cf
    return (i2 * sf, j2 * s2, j2 * sc, j1 * sf, j1 * sc * cf, j3 * s2 * sf, j3 * s2 * cf,
            j3 * sc * cf)


@numba.njit(cache=True)
def _cheb_pieces(kid, h, zeta, pci, cpb):
    """Pieces of [0, phi_R] (phi_R = acos(zeta/R)): split at the knot angles, graded toward
    the poles at +-pi/2. Writes the sorted ends to cpb[0..n] and returns n."""
    R = _SUPPORT[kid] * h
    phr = math.acos(zeta / R)
    npc = _NPIECE[kid]
    n = 0
    cpb[0] = 0.0
    a = 0.0
    for j in range(1, npc + 1):
        if j < npc:
            kn = _KNOTS[kid, j] * h
            if kn <= zeta:
                continue
            b = math.acos(zeta / kn)
            if b <= a or b >= phr:
                continue
        else:
            b = phr
        sb = (_HALF_PI - b) if zeta > 0.0 else _INF
        npi = _grade(a, b, a + _HALF_PI, sb, pci)
        for ip in range(npi):
            n += 1
            cpb[n] = pci[ip, 1]
        a = b
    _isort(cpb[1:n + 1], n)
    return n


@numba.njit(cache=True)
def _cheb_totals(kid, h, zeta, cpb, ncp, coff):
    """coff[p, q] = int_0^{cpb[p]} of the 8 factors of _g8 (8-point Gauss-Legendre per
    piece: the graded pieces make that exact to rounding)."""
    for q in range(8):
        coff[0, q] = 0.0
    for p in range(ncp):
        half = 0.5 * (cpb[p + 1] - cpb[p])
        mid = 0.5 * (cpb[p + 1] + cpb[p])
        t0 = t1 = t2 = t3 = t4 = t5 = t6 = t7 = 0.0
        for k in range(8):
            w = half * _GW[8, k]
            g = _g8(kid, h, zeta, mid + half * _GX[8, k])
            t0 += w * g[0]
            t1 += w * g[1]
            t2 += w * g[2]
            t3 += w * g[3]
            t4 += w * g[4]
            t5 += w * g[5]
            t6 += w * g[6]
            t7 += w * g[7]
        coff[p + 1, 0] = coff[p, 0] + t0
        coff[p + 1, 1] = coff[p, 1] + t1
        coff[p + 1, 2] = coff[p, 2] + t2
        coff[p + 1, 3] = coff[p, 3] + t3
        coff[p + 1, 4] = coff[p, 4] + t4
        coff[p + 1, 5] = coff[p, 5] + t5
        coff[p + 1, 6] = coff[p, 6] + t6
        coff[p + 1, 7] = coff[p, 7] + t7


@numba.njit(cache=True)
def _cheb_build(kid, h, zeta, cpb, p, ccoef):
    """Chebyshev antiderivatives (degree _NCH) of the 8 factors of _g8 on piece p:
    int_{cpb[p]}^{phi} = half_p * sum_j ccoef[p, q, j] T_j(x), x in [-1, 1]."""
    n = _NCH
    a = cpb[p]
    b = cpb[p + 1]
    half = 0.5 * (b - a)
    mid = 0.5 * (a + b)
    tmp = np.zeros((8, n + 2))
    for k in range(n):
        g = _g8(kid, h, zeta, mid + half * _CHX[k])
        for j in range(n):
            c = _CHC[k, j]
            tmp[0, j] += g[0] * c
            tmp[1, j] += g[1] * c
            tmp[2, j] += g[2] * c
            tmp[3, j] += g[3] * c
            tmp[4, j] += g[4] * c
            tmp[5, j] += g[5] * c
            tmp[6, j] += g[6] * c
            tmp[7, j] += g[7] * c
    for q in range(8):
        for j in range(n):
            tmp[q, j] *= 2.0 / n
        tmp[q, 0] *= 0.5
        # antiderivative: A_1 = c_0 - c_2/2, A_j = (c_(j-1) - c_(j+1)) / (2j); F(-1) = 0
        ccoef[p, q, 1] = tmp[q, 0] - 0.5 * tmp[q, 2]
        for j in range(2, n + 1):
            ccoef[p, q, j] = (tmp[q, j - 1] - tmp[q, j + 1]) / (2.0 * j)
        a0 = 0.0
        sg = -1.0
        for j in range(1, n + 1):
            a0 -= sg * ccoef[p, q, j]
            sg = -sg
        ccoef[p, q, 0] = a0


@numba.njit(cache=True)
def _cheb_eval(kid, h, zeta, ph, cpb, ncp, ccoef, coff, built):
    """int_0^ph of the 8 factors of _g8 (0 <= ph; constant beyond phi_R). The Chebyshev
    table of a piece is built the first time the piece is needed."""
    if ph >= cpb[ncp]:
        return (coff[ncp, 0], coff[ncp, 1], coff[ncp, 2], coff[ncp, 3], coff[ncp, 4],
                coff[ncp, 5], coff[ncp, 6], coff[ncp, 7])
    if ph <= 0.0:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    lo = 0
    hi = ncp
    while hi - lo > 1:
        md = (lo + hi) // 2
        if cpb[md] <= ph:
            lo = md
        else:
            hi = md
    p = lo
    if built[p] == 0:
        _cheb_build(kid, h, zeta, cpb, p, ccoef)
        built[p] = 1
    half = 0.5 * (cpb[p + 1] - cpb[p])
    x = (ph - 0.5 * (cpb[p + 1] + cpb[p])) / half
    x2 = 2.0 * x
    b1_0 = b1_1 = b1_2 = b1_3 = b1_4 = b1_5 = b1_6 = b1_7 = 0.0
    b2_0 = b2_1 = b2_2 = b2_3 = b2_4 = b2_5 = b2_6 = b2_7 = 0.0
    for j in range(_NCH, 0, -1):
        t = ccoef[p, 0, j] + x2 * b1_0 - b2_0
        b2_0 = b1_0
        b1_0 = t
        t = ccoef[p, 1, j] + x2 * b1_1 - b2_1
        b2_1 = b1_1
        b1_1 = t
        t = ccoef[p, 2, j] + x2 * b1_2 - b2_2
        b2_2 = b1_2
        b1_2 = t
        t = ccoef[p, 3, j] + x2 * b1_3 - b2_3
        b2_3 = b1_3
        b1_3 = t
        t = ccoef[p, 4, j] + x2 * b1_4 - b2_4
        b2_4 = b1_4
        b1_4 = t
        t = ccoef[p, 5, j] + x2 * b1_5 - b2_5
        b2_5 = b1_5
        b1_5 = t
        t = ccoef[p, 6, j] + x2 * b1_6 - b2_6
        b2_6 = b1_6
        b1_6 = t
        t = ccoef[p, 7, j] + x2 * b1_7 - b2_7
        b2_7 = b1_7
        b1_7 = t
    return (coff[p, 0] + half * (ccoef[p, 0, 0] + x * b1_0 - b2_0),
            coff[p, 1] + half * (ccoef[p, 1, 0] + x * b1_1 - b2_1),
            coff[p, 2] + half * (ccoef[p, 2, 0] + x * b1_2 - b2_2),
            coff[p, 3] + half * (ccoef[p, 3, 0] + x * b1_3 - b2_3),
            coff[p, 4] + half * (ccoef[p, 4, 0] + x * b1_4 - b2_4),
            coff[p, 5] + half * (ccoef[p, 5, 0] + x * b1_5 - b2_5),
            coff[p, 6] + half * (ccoef[p, 6, 0] + x * b1_6 - b2_6),
            coff[p, 7] + half * (ccoef[p, 7, 0] + x * b1_7 - b2_7))


@numba.njit(cache=True)
def _inner_breaks(kid, h, zeta, ph1, ph2, ex, ey, ez, nx, ny, nz, x0x, x0y, x0z, T, N, rel,
                  nrel, R, bpi):
    """Sorted split points of the polar range [ph1, ph2] of the fan of rays
    d = sin(phi) e - cos(phi) n from x0: the knot angles of this element, and for every
    other element f the angles at which the fan meets f's edges and at which the crossing
    distance of f's plane equals a knot radius or R."""
    nb = 0
    bpi[nb] = ph1
    nb += 1
    npc = _NPIECE[kid]
    for j in range(1, npc):
        kn = _KNOTS[kid, j] * h
        if kn > zeta:
            nb = _push(bpi, nb, math.acos(zeta / kn), ph1, ph2)
    # normal of the fan plane
    wx = ny * ez - nz * ey
    wy = nz * ex - nx * ez
    wz = nx * ey - ny * ex
    for q in range(nrel):
        f = rel[q]
        for a in range(3):
            b = (a + 1) % 3
            sa_ = ((T[f, a, 0] - x0x) * wx + (T[f, a, 1] - x0y) * wy + (T[f, a, 2] - x0z) * wz)
            sb_ = ((T[f, b, 0] - x0x) * wx + (T[f, b, 1] - x0y) * wy + (T[f, b, 2] - x0z) * wz)
            if (sa_ < 0.0) == (sb_ < 0.0) and sa_ != 0.0:
                continue
            if sa_ == sb_:
                continue
            t = sa_ / (sa_ - sb_)
            qx = T[f, a, 0] + t * (T[f, b, 0] - T[f, a, 0]) - x0x
            qy = T[f, a, 1] + t * (T[f, b, 1] - T[f, a, 1]) - x0y
            qz = T[f, a, 2] + t * (T[f, b, 2] - T[f, a, 2]) - x0z
            u = qx * ex + qy * ey + qz * ez
            v = -(qx * nx + qy * ny + qz * nz)
            if u >= 0.0:
                nb = _push(bpi, nb, math.atan2(u, v), ph1, ph2)
        fnx = N[f, 0]
        fny = N[f, 1]
        fnz = N[f, 2]
        zf = (x0x - T[f, 0, 0]) * fnx + (x0y - T[f, 0, 1]) * fny + (x0z - T[f, 0, 2]) * fnz
        fa = ex * fnx + ey * fny + ez * fnz
        fb = nx * fnx + ny * fny + nz * fnz
        mm = math.sqrt(fa * fa + fb * fb)
        if mm == 0.0:
            continue
        beta = math.atan2(fb, fa)
        for j in range(1, npc + 1):
            cc = -zf / (_KNOTS[kid, j] * h) / mm
            if abs(cc) <= 1.0:
                g = math.asin(cc)
                for pp in (beta + g, beta + math.pi - g):
                    nb = _push(bpi, nb, _wrap(pp), ph1, ph2)
    bpi[nb] = ph2
    nb += 1
    _isort(bpi, nb)
    return nb
