"""SA wall integrals of 3D triangles: the quadrature over the rays a triangle owns.

:func:`sa_triangle_3d` integrates one triangle, :func:`sa_elements_3d` all triangles of a
union at once (rows in the layout ``ROW_3D`` of :mod:`sphkit.boundaries.sa_integrals`,
where the maths is described). Geometry helpers are in
:mod:`sphkit.boundaries.sa_3d_geometry`, the polar-angle tables in
:mod:`sphkit.boundaries.sa_3d_polar`.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .sa_3d_geometry import _clip_ray, _cross3d, _edge_2d, _relevant_3d
from .sa_3d_polar import _NCH, _cheb_eval, _cheb_pieces, _cheb_totals, _inner_breaks
from .sa_quadrature import (_GW, _GX, _HALF_PI, _INF, _MAXORDER, _MAXPCS, _TIE, _ZTINY, _grade,
                            _isort, _owned_until, _push, _wrap)
from .sa_radial import _KNOTS, _MAXPIECE, _NPIECE, _SIGMA3, _SUPPORT, sa_prims_3d


# ---------------------------------------------------------------------------------------
# numba: 3D triangles, quadrature
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order,
                 cr_r, cr_t, cr_i, rel, bp, pco, pci, cpb, coff, pts, bpi):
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
    npc = _NPIECE[kid]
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
    nb = 2
    bp[0] = lo
    bp[1] = hi
    for i in range(3):
        if i == 0:
            px, py, mx, my, ai = p0x, p0y, m0x, m0y, a0
        elif i == 1:
            px, py, mx, my, ai = p1x, p1y, m1x, m1y, a1
        else:
            px, py, mx, my, ai = p2x, p2y, m2x, m2y, a2
        if px != 0.0 or py != 0.0:
            nb = _push(bp, nb, _wrap(math.atan2(py, px) - thc), lo, hi)
        de = abs(ai)
        if de > 0.0:
            sg = 1.0 if ai > 0.0 else -1.0  # foot direction u = -sign(a) m
            pu = _wrap(math.atan2(-sg * my, -sg * mx) - thc)
            nb = _push(bp, nb, pu, lo, hi)
            for j in range(1, npc + 1):
                kn = _KNOTS[kid, j] * h
                if kn <= zeta:
                    continue
                rk = math.sqrt(kn * kn - zeta * zeta) if j < npc else c
                if de < rk:
                    g = math.acos(de / rk)
                    nb = _push(bp, nb, _wrap(pu + g), lo, hi)
                    nb = _push(bp, nb, _wrap(pu - g), lo, hi)
    nrel = _relevant_3d(x0x, x0y, x0z, h, T, N, elems, e, zeta, exits, R, rel, pts)
    for q in range(nrel):
        # azimuths of the fans of rays through the vertices of the other elements
        f = rel[q]
        for v in range(3):
            ux = (T[f, v, 0] - x0x) * t1x + (T[f, v, 1] - x0y) * t1y + (T[f, v, 2] - x0z) * t1z
            uy = (T[f, v, 0] - x0x) * t2x + (T[f, v, 1] - x0y) * t2y + (T[f, v, 2] - x0z) * t2z
            if ux != 0.0 or uy != 0.0:
                nb = _push(bp, nb, _wrap(math.atan2(uy, ux) - thc), lo, hi)
        # azimuths at which the fan becomes tangent to the sphere-plane circles where the
        # crossing distance of f's plane equals a knot radius or R (see _inner_breaks)
        fa = t1x * N[f, 0] + t1y * N[f, 1] + t1z * N[f, 2]
        fb = t2x * N[f, 0] + t2y * N[f, 1] + t2z * N[f, 2]
        fc = nx * N[f, 0] + ny * N[f, 1] + nz * N[f, 2]
        zf = ((x0x - T[f, 0, 0]) * N[f, 0] + (x0y - T[f, 0, 1]) * N[f, 1]
              + (x0z - T[f, 0, 2]) * N[f, 2])
        rab = math.sqrt(fa * fa + fb * fb)
        if rab > 0.0:
            th0 = math.atan2(fb, fa)
            for j in range(1, npc + 1):
                cc = zf / (_KNOTS[kid, j] * h)
                if cc * cc > fc * fc:
                    val = math.sqrt(cc * cc - fc * fc) / rab
                    if val <= 1.0:
                        for sv in (-1.0, 1.0):
                            g = math.acos(sv * val)
                            nb = _push(bp, nb, _wrap(th0 + g - thc), lo, hi)
                            nb = _push(bp, nb, _wrap(th0 - g - thc), lo, hi)
    _isort(bp, nb)
    # Where no other element is crossed, the integrand separates in (theta, phi): the
    # polar integrals are tabulated on graded pieces (totals by Gauss, partial values by
    # piecewise Chebyshev antiderivatives built on demand; both accurate to ~1e-15).
    ncp = _cheb_pieces(kid, h, zeta, pci, cpb)
    _cheb_totals(kid, h, zeta, cpb, ncp, coff)
    ccoef = np.empty((ncp, 8, _NCH + 1))
    built = np.zeros(ncp, dtype=np.int64)
    om = 0.0
    gx = 0.0
    gy = 0.0
    gz = 0.0
    lap = 0.0
    lapn = 0.0
    mxx = 0.0
    mxy = 0.0
    mxz = 0.0
    myy = 0.0
    myz = 0.0
    mzz = 0.0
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
            om += F0 * W
            gx += F1 * Ex - F2 * W * nx
            gy += F1 * Ey - F2 * W * ny
            gz += F1 * Ez - F2 * W * nz
            lap += F3 * W
            lapn += F4 * W
            mxx += F5 * Exx - F6 * 2.0 * Ex * nx + F7 * W * nx * nx
            mxy += F5 * Exy - F6 * (Ex * ny + nx * Ey) + F7 * W * nx * ny
            mxz += F5 * Exz - F6 * (Ex * nz + nx * Ez) + F7 * W * nx * nz
            myy += F5 * Eyy - F6 * 2.0 * Ey * ny + F7 * W * ny * ny
            myz += F5 * Eyz - F6 * (Ey * nz + ny * Ez) + F7 * W * ny * nz
            mzz += F5 * Ezz - F6 * 2.0 * Ez * nz + F7 * W * nz * nz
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
                    C0, C1, C2, C3, C4, C5, C6, C7 = _cheb_eval(kid, h, zeta, ph2, cpb, ncp,
                                                                ccoef, coff, built)
                    if ph1 > 0.0:
                        D0, D1, D2, D3, D4, D5, D6, D7 = _cheb_eval(kid, h, zeta, ph1, cpb,
                                                                    ncp, ccoef, coff, built)
                        C0 -= D0
                        C1 -= D1
                        C2 -= D2
                        C3 -= D3
                        C4 -= D4
                        C5 -= D5
                        C6 -= D6
                        C7 -= D7
                    W = wth
                    om += C0 * W
                    gx += W * (C1 * ex - C2 * nx)
                    gy += W * (C1 * ey - C2 * ny)
                    gz += W * (C1 * ez - C2 * nz)
                    lap += C3 * W
                    lapn += C4 * W
                    mxx += W * (C5 * ex * ex - C6 * 2.0 * ex * nx + C7 * nx * nx)
                    mxy += W * (C5 * ex * ey - C6 * (ex * ny + nx * ey) + C7 * nx * ny)
                    mxz += W * (C5 * ex * ez - C6 * (ex * nz + nx * ez) + C7 * nx * nz)
                    myy += W * (C5 * ey * ey - C6 * 2.0 * ey * ny + C7 * ny * ny)
                    myz += W * (C5 * ey * ez - C6 * (ey * nz + ny * ez) + C7 * ny * nz)
                    mzz += W * (C5 * ez * ez - C6 * 2.0 * ez * nz + C7 * nz * nz)
                    continue
                # ---- general path: other elements may hide or end this element's rays;
                # split the polar range where this fan of rays meets their edges and
                # where their crossing distances meet the knots
                nbi = _inner_breaks(kid, h, zeta, ph1, ph2, ex, ey, ez, nx, ny, nz,
                                    x0x, x0y, x0z, T, N, rel, nrel, R, bpi)
                for ibi in range(nbi - 1):
                    ia = bpi[ibi]
                    ib2 = bpi[ibi + 1]
                    if ib2 - ia <= 1e-15:
                        continue
                    sai = _INF
                    sbi = (_HALF_PI - ib2) if zeta > 0.0 else _INF
                    pm = 0.5 * (ia + ib2)
                    dmx = math.sin(pm) * ex - math.cos(pm) * nx
                    dmy = math.sin(pm) * ey - math.cos(pm) * ny
                    dmz = math.sin(pm) * ez - math.cos(pm) * nz
                    crossed = False
                    rem = zeta / math.cos(pm)
                    for q in range(nrel):
                        f = rel[q]
                        r, typ = _cross3d(x0x, x0y, x0z, dmx, dmy, dmz, T, N, f, R)
                        if typ == 0 or abs(r - rem) <= tie:
                            continue
                        crossed = True
                        # d . n_f = A sin(phi) - B cos(phi) vanishes at beta (mod pi)
                        fa = ex * N[f, 0] + ey * N[f, 1] + ez * N[f, 2]
                        fb = nx * N[f, 0] + ny * N[f, 1] + nz * N[f, 2]
                        beta = math.atan2(fb, fa)
                        for sh in (-1.0, 0.0, 1.0):
                            pp = beta + sh * math.pi
                            if pp >= ib2:
                                sbi = min(sbi, pp - ib2)
                            elif pp <= ia:
                                sai = min(sai, ia - pp)
                    if not crossed:
                        # no other element on these rays: separable, tabulated
                        C0, C1, C2, C3, C4, C5, C6, C7 = _cheb_eval(kid, h, zeta, ib2, cpb, ncp,
                                                                    ccoef, coff, built)
                        D0, D1, D2, D3, D4, D5, D6, D7 = _cheb_eval(kid, h, zeta, ia, cpb, ncp,
                                                                    ccoef, coff, built)
                        C0 -= D0
                        C1 -= D1
                        C2 -= D2
                        C3 -= D3
                        C4 -= D4
                        C5 -= D5
                        C6 -= D6
                        C7 -= D7
                        W = wth
                        om += C0 * W
                        gx += W * (C1 * ex - C2 * nx)
                        gy += W * (C1 * ey - C2 * ny)
                        gz += W * (C1 * ez - C2 * nz)
                        lap += C3 * W
                        lapn += C4 * W
                        mxx += W * (C5 * ex * ex - C6 * 2.0 * ex * nx + C7 * nx * nx)
                        mxy += W * (C5 * ex * ey - C6 * (ex * ny + nx * ey) + C7 * nx * ny)
                        mxz += W * (C5 * ex * ez - C6 * (ex * nz + nx * ez) + C7 * nx * nz)
                        myy += W * (C5 * ey * ey - C6 * 2.0 * ey * ny + C7 * ny * ny)
                        myz += W * (C5 * ey * ez - C6 * (ey * nz + ny * ez) + C7 * ny * nz)
                        mzz += W * (C5 * ez * ez - C6 * 2.0 * ez * nz + C7 * nz * nz)
                        continue
                    npi = _grade(ia, ib2, sai, sbi, pci)
                    for ipi in range(npi):
                        hh = 0.5 * (pci[ipi, 1] - pci[ipi, 0])
                        cc = 0.5 * (pci[ipi, 1] + pci[ipi, 0])
                        for iqi in range(order):
                            ph = cc + hh * _GX[order, iqi]
                            sf = math.sin(ph)
                            cf = math.cos(ph)
                            w = wth * hh * _GW[order, iqi] * sf
                            dx = sf * ex - cf * nx
                            dy = sf * ey - cf * ny
                            dz = sf * ez - cf * nz
                            re = zeta / cf
                            m = 0
                            for q in range(nrel):
                                f = rel[q]
                                r, typ = _cross3d(x0x, x0y, x0z, dx, dy, dz, T, N, f, R)
                                if typ != 0 and abs(r - re) > tie:
                                    cr_r[m] = r
                                    cr_t[m] = typ
                                    cr_i[m] = f
                                    m += 1
                            rr = _owned_until(re, e, cr_r, cr_t, cr_i, m, exits, R)
                            if rr < 0.0:
                                continue
                            i2, j1, j2, j3 = sa_prims_3d(kid, re / h)
                            if rr < R:
                                o1, o2, o3, o4 = sa_prims_3d(kid, rr / h)
                                i2 -= o1
                                j1 -= o2
                                j2 -= o3
                                j3 -= o4
                            om += w * i2
                            wj = w * j2
                            gx += wj * dx
                            gy += wj * dy
                            gz += wj * dz
                            lap += w * j1
                            lapn += w * j1 * cf * cf
                            wj = w * j3
                            mxx += wj * dx * dx
                            mxy += wj * dx * dy
                            mxz += wj * dx * dz
                            myy += wj * dy * dy
                            myz += wj * dy * dz
                            mzz += wj * dz * dz
    s3 = _SIGMA3[kid]
    g = s3 / h
    l_ = s3 / (h * h)
    return (s3 * om, g * gx, g * gy, g * gz, l_ * lap, l_ * lapn,
            s3 * mxx, s3 * mxy, s3 * mxz, s3 * myy, s3 * myz, s3 * mzz)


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
    return _triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order,
                        cr_r, cr_t, cr_i, rel, bp, pco, pci, cpb, coff, pts, bpi)


@numba.njit(cache=True)
def sa_elements_3d(x0x, x0y, x0z, h, kid, T, N, elems, exits, order, out):
    """All triangles of elems at once: out[k, :] = sa_triangle_3d(..., k, ...) (ROW_3D)."""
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
    for k in range(ne):
        res = _triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k, exits, order,
                           cr_r, cr_t, cr_i, rel, bp, pco, pci, cpb, coff, pts, bpi)
        for c in range(12):
            out[k, c] = res[c]
