"""SA wall integrals of 3D triangles: the quadrature over the rays a triangle owns.

:func:`sa_triangle_3d` integrates one triangle, :func:`sa_elements_3d` all triangles of a
union at once (rows in the layout ``ROW_3D`` of :mod:`sphkit.boundaries.sa_integrals`,
where the maths is described). Geometry helpers are in
:mod:`sphkit.boundaries.sa_3d_geometry`, the azimuthal breakpoints and the rays other
elements may hide in :mod:`sphkit.boundaries.sa_3d_rays`, the polar-angle tables in
:mod:`sphkit.boundaries.sa_3d_polar`. Only the elements that can change which rays a
triangle owns, or where its solid interval ends, are traced along its rays
(:func:`sphkit.boundaries.sa_3d_geometry._relevant_3d`); :func:`sa_elements_3d_traced`
traces every element that reaches the triangle's cone, the reference of that choice.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .sa_3d_geometry import _clip_ray, _edge_2d, _relevant_3d
from .sa_3d_polar import _NCH, _cheb_eval, _cheb_pieces, _cheb_totals
from .sa_3d_rays import _NO_PARTIAL, _add_separable, _azimuth_breaks, _hidden_ray
from .sa_quadrature import (_GW, _GX, _HALF_PI, _INF, _MAXORDER, _MAXPCS, _TIE, _ZTINY, _grade,
                            _isort, _wrap)
from .sa_radial import _MAXPIECE, _SIGMA3, _SUPPORT


# ---------------------------------------------------------------------------------------
# numba: 3D triangles, quadrature
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order,
                 cr_r, cr_t, cr_i, rel, bp, pco, pci, cpb, coff, pts, bpi, acc, prune):
    e = elems[k]
    R = _SUPPORT[kid] * h
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    nx = N[e, 0]
    ny = N[e, 1]
    nz = N[e, 2]
    zeta = (x0x - T[e, 0, 0]) * nx + (x0y - T[e, 0, 1]) * ny + (x0z - T[e, 0, 2]) * nz
    if zeta < 0.0 or zeta >= R:
        return zero
    if zeta < _ZTINY * h:
        zeta = 0.0
    # in-plane frame t1, t2 (t1 x t2 = n)
    t1x = T[e, 1, 0] - T[e, 0, 0]
    t1y = T[e, 1, 1] - T[e, 0, 1]
    t1z = T[e, 1, 2] - T[e, 0, 2]
    tn = t1x * nx + t1y * ny + t1z * nz
    t1x -= tn * nx
    t1y -= tn * ny
    t1z -= tn * nz
    tl = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    if tl == 0.0:
        return zero
    t1x /= tl
    t1y /= tl
    t1z /= tl
    t2x = ny * t1z - nz * t1y
    t2y = nz * t1x - nx * t1z
    t2z = nx * t1y - ny * t1x
    # vertices in plane coordinates about the foot point
    p0x = (T[e, 0, 0] - x0x) * t1x + (T[e, 0, 1] - x0y) * t1y + (T[e, 0, 2] - x0z) * t1z
    p0y = (T[e, 0, 0] - x0x) * t2x + (T[e, 0, 1] - x0y) * t2y + (T[e, 0, 2] - x0z) * t2z
    p1x = (T[e, 1, 0] - x0x) * t1x + (T[e, 1, 1] - x0y) * t1y + (T[e, 1, 2] - x0z) * t1z
    p1y = (T[e, 1, 0] - x0x) * t2x + (T[e, 1, 1] - x0y) * t2y + (T[e, 1, 2] - x0z) * t2z
    p2x = (T[e, 2, 0] - x0x) * t1x + (T[e, 2, 1] - x0y) * t1y + (T[e, 2, 2] - x0z) * t1z
    p2y = (T[e, 2, 0] - x0x) * t2x + (T[e, 2, 1] - x0y) * t2y + (T[e, 2, 2] - x0z) * t2z
    area2 = (p1x - p0x) * (p2y - p0y) - (p1y - p0y) * (p2x - p0x)
    if area2 == 0.0:
        return zero
    o = 1.0 if area2 > 0.0 else -1.0
    # inward edge normals m_i and signed foot distances a_i = m_i . (foot - P_i)
    m0x, m0y, a0 = _edge_2d(p0x, p0y, p1x, p1y, o)
    m1x, m1y, a1 = _edge_2d(p1x, p1y, p2x, p2y, o)
    m2x, m2y, a2 = _edge_2d(p2x, p2y, p0x, p0y, o)
    c = math.sqrt(R * R - zeta * zeta)
    inside = a0 >= 0.0 and a1 >= 0.0 and a2 >= 0.0
    # quick reject: the triangle lies beyond distance c of the foot (outside an edge line)
    if a0 <= -c or a1 <= -c or a2 <= -c:
        return zero
    # angular range (relative to thc)
    if inside:
        thc = 0.0
        lo = -math.pi
        hi = math.pi
    else:
        thc = math.atan2(p0y + p1y + p2y, p0x + p1x + p2x)
        r0 = _wrap(math.atan2(p0y, p0x) - thc)
        r1 = _wrap(math.atan2(p1y, p1x) - thc)
        r2 = _wrap(math.atan2(p2y, p2x) - thc)
        lo = min(r0, min(r1, r2))
        hi = max(r0, max(r1, r2))
    nrel = _relevant_3d(x0x, x0y, x0z, h, T, N, elems, e, zeta, exits, R, rel, pts, prune)
    nb = _azimuth_breaks(bp, lo, hi, thc, kid, h, zeta, c, (p0x, p0y, p1x, p1y, p2x, p2y),
                         (m0x, m0y, a0, m1x, m1y, a1, m2x, m2y, a2),
                         (t1x, t1y, t1z, t2x, t2y, t2z, nx, ny, nz), (x0x, x0y, x0z),
                         T, N, rel, nrel)
    _isort(bp, nb)
    # Where no other element is crossed, the integrand separates in (theta, phi): the
    # polar integrals are tabulated on graded pieces (totals by Gauss, partial values by
    # piecewise Chebyshev antiderivatives built on demand; both accurate to ~1e-15).
    ncp = _cheb_pieces(kid, h, zeta, pci, cpb)
    _cheb_totals(kid, h, zeta, cpb, ncp, coff)
    ccoef = np.empty((ncp, 8, _NCH + 1))
    built = np.zeros(ncp, dtype=np.int64)
    for n in range(12):
        acc[n] = 0.0
    tie = _TIE * h
    for ib in range(nb - 1):
        a = bp[ib]
        b = bp[ib + 1]
        if b - a <= 1e-15:
            continue
        mid = 0.5 * (a + b)
        cmx = math.cos(mid + thc)
        cmy = math.sin(mid + thc)
        rin, ein, rout, eout = _clip_ray(cmx, cmy, m0x, m0y, a0, m1x, m1y, a1, m2x, m2y, a2)
        if not (rin < rout) or rin >= c:
            continue
        if nrel == 0 and ein < 0 and rout >= c:
            # whole cone 0 <= phi < phi_R on this azimuth interval: exact in theta
            ta = a + thc
            tb = b + thc
            sa_ = math.sin(ta)
            sb_ = math.sin(tb)
            ca_ = math.cos(ta)
            cb_ = math.cos(tb)
            W = b - a
            ic = sb_ - sa_
            is_ = ca_ - cb_
            s2 = sb_ * cb_ - sa_ * ca_
            icc = 0.5 * (W + s2)
            iss = 0.5 * (W - s2)
            ics = 0.5 * (sb_ * sb_ - sa_ * sa_)
            Ex = ic * t1x + is_ * t2x
            Ey = ic * t1y + is_ * t2y
            Ez = ic * t1z + is_ * t2z
            Exx = icc * t1x * t1x + 2.0 * ics * t1x * t2x + iss * t2x * t2x
            Exy = icc * t1x * t1y + ics * (t1x * t2y + t2x * t1y) + iss * t2x * t2y
            Exz = icc * t1x * t1z + ics * (t1x * t2z + t2x * t1z) + iss * t2x * t2z
            Eyy = icc * t1y * t1y + 2.0 * ics * t1y * t2y + iss * t2y * t2y
            Eyz = icc * t1y * t1z + ics * (t1y * t2z + t2y * t1z) + iss * t2y * t2z
            Ezz = icc * t1z * t1z + 2.0 * ics * t1z * t2z + iss * t2z * t2z
            F0 = coff[ncp, 0]
            F1 = coff[ncp, 1]
            F2 = coff[ncp, 2]
            F3 = coff[ncp, 3]
            F4 = coff[ncp, 4]
            F5 = coff[ncp, 5]
            F6 = coff[ncp, 6]
            F7 = coff[ncp, 7]
            acc[0] += F0 * W
            acc[1] += F1 * Ex - F2 * W * nx
            acc[2] += F1 * Ey - F2 * W * ny
            acc[3] += F1 * Ez - F2 * W * nz
            acc[4] += F3 * W
            acc[5] += F4 * W
            acc[6] += F5 * Exx - F6 * 2.0 * Ex * nx + F7 * W * nx * nx
            acc[7] += F5 * Exy - F6 * (Ex * ny + nx * Ey) + F7 * W * nx * ny
            acc[8] += F5 * Exz - F6 * (Ex * nz + nx * Ez) + F7 * W * nx * nz
            acc[9] += F5 * Eyy - F6 * 2.0 * Ey * ny + F7 * W * ny * ny
            acc[10] += F5 * Eyz - F6 * (Ey * nz + ny * Ez) + F7 * W * ny * nz
            acc[11] += F5 * Ezz - F6 * 2.0 * Ez * nz + F7 * W * nz * nz
            continue
        sa = _INF
        sb = _INF
        for side in range(2):
            ee = eout if side == 0 else ein
            if ee < 0:
                continue
            if side == 0 and rout >= c:
                continue
            if side == 1 and rin <= 0.0:
                continue
            if ee == 0:
                mx, my, ai = m0x, m0y, a0
            elif ee == 1:
                mx, my, ai = m1x, m1y, a1
            else:
                mx, my, ai = m2x, m2y, a2
            sg = 1.0 if ai > 0.0 else -1.0
            pu = math.atan2(-sg * my, -sg * mx) - thc
            for s2 in (-1.0, 1.0):
                p = mid + _wrap(pu + s2 * _HALF_PI - mid)
                if p >= b:
                    sb = min(sb, p - b)
                elif p <= a:
                    sa = min(sa, a - p)
        npo = _grade(a, b, sa, sb, pco)
        for ipo in range(npo):
            half = 0.5 * (pco[ipo, 1] - pco[ipo, 0])
            cen = 0.5 * (pco[ipo, 1] + pco[ipo, 0])
            for iqo in range(order):
                th = cen + half * _GX[order, iqo] + thc
                wth = half * _GW[order, iqo]
                ctx = math.cos(th)
                cty = math.sin(th)
                # in-plane distances along this azimuth (same edges as at mid); at the
                # rounding level the bounding edge can turn parallel to the ray
                r_in = 0.0
                if ein >= 0:
                    if ein == 0:
                        mx, my, ai = m0x, m0y, a0
                    elif ein == 1:
                        mx, my, ai = m1x, m1y, a1
                    else:
                        mx, my, ai = m2x, m2y, a2
                    den = mx * ctx + my * cty
                    r_in = -ai / den if den > 0.0 else _INF
                if eout == 0:
                    mx, my, ai = m0x, m0y, a0
                elif eout == 1:
                    mx, my, ai = m1x, m1y, a1
                else:
                    mx, my, ai = m2x, m2y, a2
                den = mx * ctx + my * cty
                r_out = -ai / den if den < 0.0 else _INF
                r_in = max(r_in, 0.0)
                r_out = min(r_out, c)
                if not r_in < r_out:
                    continue
                ph1 = math.atan2(r_in, zeta)
                ph2 = math.atan2(r_out, zeta)
                # direction of this azimuth in 3D
                ex = ctx * t1x + cty * t2x
                ey = ctx * t1y + cty * t2y
                ez = ctx * t1z + cty * t2z
                if nrel == 0:
                    C = _cheb_eval(kid, h, zeta, ph2, cpb, ncp, ccoef, coff, built)
                    D = _NO_PARTIAL
                    if ph1 > 0.0:
                        D = _cheb_eval(kid, h, zeta, ph1, cpb, ncp, ccoef, coff, built)
                    _add_separable(acc, wth, C, D, ex, ey, ez, nx, ny, nz)
                    continue
                _hidden_ray(acc, kid, h, zeta, ph1, ph2, wth, ex, ey, ez, nx, ny, nz, x0x, x0y,
                            x0z, T, N, rel, nrel, R, e, exits, order, tie, cpb, ncp, ccoef, coff,
                            built, bpi, pci, cr_r, cr_t, cr_i)
    s3 = _SIGMA3[kid]
    g = s3 / h
    l_ = s3 / (h * h)
    return (s3 * acc[0], g * acc[1], g * acc[2], g * acc[3], l_ * acc[4], l_ * acc[5],
            s3 * acc[6], s3 * acc[7], s3 * acc[8], s3 * acc[9], s3 * acc[10], s3 * acc[11])


@numba.njit(cache=True)
def sa_triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order):
    """SA integrals of the 3D wall triangle elems[k] for the particle at x0.

    T: (ntri, 3, 3) vertices, N: (ntri, 3) unit normals into the fluid (float64); elems,
    exits, order as in :func:`sa_segment_2d`. Returns (Omega, Gx, Gy, Gz, L, L_n, Mxx, Mxy,
    Mxz, Myy, Myz, Mzz) of the rays that triangle owns.
    """
    ne = elems.shape[0]
    order = min(max(order, 1), _MAXORDER)
    cr_r = np.empty(ne)
    cr_t = np.empty(ne, dtype=np.int64)
    cr_i = np.empty(ne, dtype=np.int64)
    rel = np.empty(ne, dtype=np.int64)
    bp = np.empty(40 + 16 * ne)
    pco = np.empty((_MAXPCS, 2))
    pci = np.empty((_MAXPCS, 2))
    cpb = np.empty(_MAXPIECE * _MAXPCS + 1)
    coff = np.empty((_MAXPIECE * _MAXPCS + 1, 8))
    pts = np.empty((7, 3))
    bpi = np.empty(8 + 12 * ne)
    acc = np.empty(12)
    return _triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order,
                        cr_r, cr_t, cr_i, rel, bp, pco, pci, cpb, coff, pts, bpi, acc, True)


@numba.njit(cache=True)
def _elements_3d(x0x, x0y, x0z, h, kid, T, N, elems, exits, order, out, prune):
    ne = elems.shape[0]
    order = min(max(order, 1), _MAXORDER)
    cr_r = np.empty(ne)
    cr_t = np.empty(ne, dtype=np.int64)
    cr_i = np.empty(ne, dtype=np.int64)
    rel = np.empty(ne, dtype=np.int64)
    bp = np.empty(40 + 16 * ne)
    pco = np.empty((_MAXPCS, 2))
    pci = np.empty((_MAXPCS, 2))
    cpb = np.empty(_MAXPIECE * _MAXPCS + 1)
    coff = np.empty((_MAXPIECE * _MAXPCS + 1, 8))
    pts = np.empty((7, 3))
    bpi = np.empty(8 + 12 * ne)
    acc = np.empty(12)
    for k in range(ne):
        res = _triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order,
                           cr_r, cr_t, cr_i, rel, bp, pco, pci, cpb, coff, pts, bpi, acc, prune)
        for c in range(12):
            out[k, c] = res[c]


@numba.njit(cache=True)
def sa_elements_3d(x0x, x0y, x0z, h, kid, T, N, elems, exits, order, out):
    """All triangles of elems at once: out[k, :] = sa_triangle_3d(..., k, ...) (ROW_3D)."""
    _elements_3d(x0x, x0y, x0z, h, kid, T, N, elems, exits, order, out, True)


@numba.njit(cache=True)
def sa_elements_3d_traced(x0x, x0y, x0z, h, kid, T, N, elems, exits, order, out):
    """:func:`sa_elements_3d` with every element that can reach a triangle's cone traced
    along its rays, also those that cannot change which rays it owns (the reference of
    tests/test_sa_edges.py; slower near open edges and corners)."""
    _elements_3d(x0x, x0y, x0z, h, kid, T, N, elems, exits, order, out, False)
