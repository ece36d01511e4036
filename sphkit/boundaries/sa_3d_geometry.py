"""Geometry of the 3D SA wall integrals: ray-triangle crossings and relevant neighbours.

Ray-triangle crossings, the side planes of the cone x0-triangle, the separating-axis test
and the selection of the other triangles a ray through a triangle can cross
(:func:`_relevant_3d`), plus the in-plane edge and ray clipping used by the azimuth
quadrature. Used by :mod:`sphkit.boundaries.sa_3d`; the maths is in
:mod:`sphkit.boundaries.sa_integrals`.
"""
from __future__ import annotations

import math

import numba

from .sa_quadrature import _INF, _TIE


# ---------------------------------------------------------------------------------------
# numba: 3D triangles, crossings and relevant neighbours
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _cross3d(x0x, x0y, x0z, dx, dy, dz, T, N, f, R):
    """Crossing of the ray x0 + t d (0 <= t < R) with triangle f: (t, +1/-1/0)."""
    nx = N[f, 0]
    ny = N[f, 1]
    nz = N[f, 2]
    dn = dx * nx + dy * ny + dz * nz
    if dn == 0.0:
        return -1.0, 0
    ax = T[f, 0, 0]
    ay = T[f, 0, 1]
    az = T[f, 0, 2]
    t = -((x0x - ax) * nx + (x0y - ay) * ny + (x0z - az) * nz) / dn
    if t < 0.0 or t >= R:
        return -1.0, 0
    px = x0x + t * dx
    py = x0y + t * dy
    pz = x0z + t * dz
    # geometric normal g = (V1 - V0) x (V2 - V0); inside iff all edge functions have its sign
    e1x = T[f, 1, 0] - ax
    e1y = T[f, 1, 1] - ay
    e1z = T[f, 1, 2] - az
    e2x = T[f, 2, 0] - ax
    e2y = T[f, 2, 1] - ay
    e2z = T[f, 2, 2] - az
    gx = e1y * e2z - e1z * e2y
    gy = e1z * e2x - e1x * e2z
    gz = e1x * e2y - e1y * e2x
    for i in range(3):
        j = (i + 1) % 3
        vix = T[f, i, 0]
        viy = T[f, i, 1]
        viz = T[f, i, 2]
        ux = T[f, j, 0] - vix
        uy = T[f, j, 1] - viy
        uz = T[f, j, 2] - viz
        wx = px - vix
        wy = py - viy
        wz = pz - viz
        s = (uy * wz - uz * wy) * gx + (uz * wx - ux * wz) * gy + (ux * wy - uy * wx) * gz
        if s < 0.0:
            return -1.0, 0
    return t, (1 if dn < 0.0 else -1)


@numba.njit(cache=True)
def _side_plane(x0x, x0y, x0z, T, e, i):
    """Unit normal of the plane through x0 and edge i -> i+1 of triangle e, pointing to the
    side of the third vertex; ok = False if degenerate."""
    j = (i + 1) % 3
    k = (i + 2) % 3
    ax = T[e, i, 0] - x0x
    ay = T[e, i, 1] - x0y
    az = T[e, i, 2] - x0z
    bx = T[e, j, 0] - x0x
    by = T[e, j, 1] - x0y
    bz = T[e, j, 2] - x0z
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    o = cx * (T[e, k, 0] - x0x) + cy * (T[e, k, 1] - x0y) + cz * (T[e, k, 2] - x0z)
    ln = math.sqrt(cx * cx + cy * cy + cz * cz)
    if o == 0.0 or ln == 0.0:
        return 0.0, 0.0, 0.0, False
    sg = 1.0 if o > 0.0 else -1.0
    return sg * cx / ln, sg * cy / ln, sg * cz / ln, True


@numba.njit(cache=True)
def _sat_separated(pts, tol):
    """Separating-axis test between the tetrahedron pts[0:4] and the triangle pts[4:7]
    (rows are points): True if some axis separates them by more than tol (touching along a
    shared vertex or edge counts as separated)."""
    for ax_i in range(23):
        if ax_i < 5:
            # face normals: tetrahedron faces (1,2,3), (0,1,2), (0,1,3), (0,2,3); triangle
            if ax_i == 0:
                i0, i1, i2 = 1, 2, 3
            elif ax_i == 1:
                i0, i1, i2 = 0, 1, 2
            elif ax_i == 2:
                i0, i1, i2 = 0, 1, 3
            elif ax_i == 3:
                i0, i1, i2 = 0, 2, 3
            else:
                i0, i1, i2 = 4, 5, 6
            ux = pts[i1, 0] - pts[i0, 0]
            uy = pts[i1, 1] - pts[i0, 1]
            uz = pts[i1, 2] - pts[i0, 2]
            vx = pts[i2, 0] - pts[i0, 0]
            vy = pts[i2, 1] - pts[i0, 1]
            vz = pts[i2, 2] - pts[i0, 2]
        else:
            # edge x edge: 6 tetrahedron edges times 3 triangle edges
            q = ax_i - 5
            te = q // 3
            fe = q % 3
            if te == 0:
                i0, i1 = 0, 1
            elif te == 1:
                i0, i1 = 0, 2
            elif te == 2:
                i0, i1 = 0, 3
            elif te == 3:
                i0, i1 = 1, 2
            elif te == 4:
                i0, i1 = 1, 3
            else:
                i0, i1 = 2, 3
            j0 = 4 + fe
            j1 = 4 + (fe + 1) % 3
            ux = pts[i1, 0] - pts[i0, 0]
            uy = pts[i1, 1] - pts[i0, 1]
            uz = pts[i1, 2] - pts[i0, 2]
            vx = pts[j1, 0] - pts[j0, 0]
            vy = pts[j1, 1] - pts[j0, 1]
            vz = pts[j1, 2] - pts[j0, 2]
        ax = uy * vz - uz * vy
        ay = uz * vx - ux * vz
        az = ux * vy - uy * vx
        ln = math.sqrt(ax * ax + ay * ay + az * az)
        if ln == 0.0:
            continue
        ax /= ln
        ay /= ln
        az /= ln
        tmin = _INF
        tmax = -_INF
        for i in range(4):
            v = pts[i, 0] * ax + pts[i, 1] * ay + pts[i, 2] * az
            tmin = min(tmin, v)
            tmax = max(tmax, v)
        fmin = _INF
        fmax = -_INF
        for i in range(4, 7):
            v = pts[i, 0] * ax + pts[i, 1] * ay + pts[i, 2] * az
            fmin = min(fmin, v)
            fmax = max(fmax, v)
        if fmax <= tmin + tol or tmax <= fmin + tol:
            return True
    return False


@numba.njit(cache=True)
def _outside_a_side(x0x, x0y, x0z, T, f, s0x, s0y, s0z, s1x, s1y, s1z, s2x, s2y, s2z, tol):
    """True if every vertex of triangle f lies outside (within tol) one of the three side
    planes (through x0, unit normals s_i toward the cone) of a cone from x0."""
    for i in range(3):
        if i == 0:
            sx, sy, sz = s0x, s0y, s0z
        elif i == 1:
            sx, sy, sz = s1x, s1y, s1z
        else:
            sx, sy, sz = s2x, s2y, s2z
        allout = True
        for v in range(3):
            d = (T[f, v, 0] - x0x) * sx + (T[f, v, 1] - x0y) * sy + (T[f, v, 2] - x0z) * sz
            if d > tol:
                allout = False
                break
        if allout:
            return True
    return False


@numba.njit(cache=True)
def _relevant_3d(x0x, x0y, x0z, h, T, N, elems, e, zeta, exits, R, rel, pts, prune):
    """3D analogue of _relevant_2d: the cone x0-e is bounded by the three planes through x0
    and the edges of e. Elements that survive those cheap tests are checked for overlap
    with the tetrahedron x0-e (crossings before e) or, with exits and vertices behind e's
    plane, with the cone truncated at distance R (separating axes). Behind e, an element
    whose front faces x0 can only be entered, which changes the end of e's interval only
    if some element whose back faces x0 (an exit) reaches behind e's plane in e's cone;
    without one it is tested against the tetrahedron alone (prune = False: these two
    rules off, every element that can reach the cone is traced). pts: (7, 3) scratch."""
    nx = N[e, 0]
    ny = N[e, 1]
    nz = N[e, 2]
    tol = _TIE * h
    # side planes s_i = (V_i - x0) x (V_j - x0), oriented toward the third vertex
    s0x, s0y, s0z, ok0 = _side_plane(x0x, x0y, x0z, T, e, 0)
    s1x, s1y, s1z, ok1 = _side_plane(x0x, x0y, x0z, T, e, 1)
    s2x, s2y, s2z, ok2 = _side_plane(x0x, x0y, x0z, T, e, 2)
    sides = zeta > 0.0 and ok0 and ok1 and ok2
    # Can a ray that entered e leave the solid within R? Only through an element whose
    # back faces x0 (an exit) and that reaches behind e's plane inside e's cone. If none
    # can, the interval e owns runs to R whatever it crosses after e, and an element whose
    # front faces x0 matters only where it is crossed before e (the tetrahedron x0-e).
    exit_after = not prune
    if exits and prune:
        for q in range(elems.shape[0]):
            b = elems[q]
            if b == e:
                continue
            zb = ((x0x - T[b, 0, 0]) * N[b, 0] + (x0y - T[b, 0, 1]) * N[b, 1]
                  + (x0z - T[b, 0, 2]) * N[b, 2])
            if zb > -tol or zb <= -R:
                continue
            deep = False
            for v in range(3):
                if zeta + ((T[b, v, 0] - x0x) * nx + (T[b, v, 1] - x0y) * ny
                           + (T[b, v, 2] - x0z) * nz) < -tol:
                    deep = True
            if deep and not (sides and _outside_a_side(x0x, x0y, x0z, T, b, s0x, s0y, s0z,
                                                       s1x, s1y, s1z, s2x, s2y, s2z, tol)):
                exit_after = True
                break
    nrel = 0
    backs_only = True   # every relevant element so far has its back to x0
    for q in range(elems.shape[0]):
        f = elems[q]
        if f == e:
            continue
        zf = ((x0x - T[f, 0, 0]) * N[f, 0] + (x0y - T[f, 0, 1]) * N[f, 1]
              + (x0z - T[f, 0, 2]) * N[f, 2])
        if abs(zf) >= R:
            continue
        above = True
        behind = True
        front = True
        for v in range(3):
            z = zeta + ((T[f, v, 0] - x0x) * nx + (T[f, v, 1] - x0y) * ny
                        + (T[f, v, 2] - x0z) * nz)
            if z < zeta - tol:
                above = False
            if z > tol:
                behind = False
            if z < -tol:
                front = False
        if above or ((not exits) and behind):
            continue
        if sides and _outside_a_side(x0x, x0y, x0z, T, f, s0x, s0y, s0z, s1x, s1y, s1z,
                                     s2x, s2y, s2z, tol):
            continue
        if sides:
            # tetrahedron x0 + t (V_i - x0), t = 1 (up to e) or R/zeta (the cone within R)
            t = 1.0 if (front or not exits or (zf > tol and not exit_after)) else R / zeta
            if t <= 1e6:
                pts[0, 0] = 0.0
                pts[0, 1] = 0.0
                pts[0, 2] = 0.0
                for i in range(3):
                    pts[1 + i, 0] = t * (T[e, i, 0] - x0x)
                    pts[1 + i, 1] = t * (T[e, i, 1] - x0y)
                    pts[1 + i, 2] = t * (T[e, i, 2] - x0z)
                    pts[4 + i, 0] = T[f, i, 0] - x0x
                    pts[4 + i, 1] = T[f, i, 1] - x0y
                    pts[4 + i, 2] = T[f, i, 2] - x0z
                if _sat_separated(pts, tol):
                    continue
        rel[nrel] = f
        nrel += 1
        if zf > -tol:
            backs_only = False
    # An exit before e ends nothing if no entry can come before it: with only elements
    # whose back faces x0 left (and none that can end e's interval), none is relevant.
    if backs_only and not exit_after:
        return 0
    return nrel


@numba.njit(cache=True)
def _edge_2d(pix, piy, pjx, pjy, o):
    """Inward unit normal (mx, my) of the edge Pi -> Pj of a triangle of orientation o, and
    a = m . (0 - Pi), the signed distance of the origin (the foot) inside that edge."""
    ex = pjx - pix
    ey = pjy - piy
    el = math.sqrt(ex * ex + ey * ey)
    if el == 0.0:
        return 0.0, 0.0, 0.0
    mx = -o * ey / el
    my = o * ex / el
    return mx, my, -(mx * pix + my * piy)


@numba.njit(cache=True)
def _clip_ray(cx, cy, m0x, m0y, a0, m1x, m1y, a1, m2x, m2y, a2):
    """Part [rin, rout] of the in-plane ray {rho c, rho >= 0} inside the triangle
    (Cyrus-Beck), with the edges that bound it (-1: none)."""
    rin = 0.0
    rout = _INF
    ein = -1
    eout = -1
    for i in range(3):
        if i == 0:
            mx, my, ai = m0x, m0y, a0
        elif i == 1:
            mx, my, ai = m1x, m1y, a1
        else:
            mx, my, ai = m2x, m2y, a2
        bi = mx * cx + my * cy
        if bi > 0.0:
            t = -ai / bi
            if t > rin:
                rin = t
                ein = i
        elif bi < 0.0:
            t = -ai / bi
            if t < rout:
                rout = t
                eout = i
        elif ai < 0.0:
            return 0.0, -1, -1.0, -1
    return rin, ein, rout, eout
