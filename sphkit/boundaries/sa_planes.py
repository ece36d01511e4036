"""Flat walls in the semi-analytic integrals: when the elements near a particle lie on
planes (lines in 2D) whose solids do not meet inside its support, the integrals are
sums of the infinite-plane table (:func:`plane_table`), and in 3D also of the
right-angled edge table (:mod:`sphkit.boundaries.sa_wedge`); elsewhere (corners, open
edges, other angles) the integrals come from the quadrature of
:mod:`sphkit.boundaries.sa_integrals`. Used by :mod:`sphkit.boundaries.sa_rows`.
"""
from __future__ import annotations

import numba
import numpy as np

from .sa_beta import plane_k3, plane_ratio
from .sa_integrals import mesh_integrals, polyline_integrals


@numba.njit(cache=True, inline="always")
def _on_a_plane(p, planes, n_planes):
    """True if the point p lies on one of planes[:n_planes] (rows: normal, offset)."""
    for k in range(n_planes):
        r = planes[k, 3]
        for a in range(p.shape[0]):
            r -= planes[k, a] * p[a]
        if abs(r) < 1e-9:
            return True
    return False


@numba.njit(cache=True)
def _inside_one_plane(x, i, elems, A, B, T, N, group, open_edge, R, others, n_others):
    """Signed distance zeta to the plane if every near element lies on one line/plane and
    the part of the support on it (radius sqrt(R^2 - zeta^2) about the foot point) is
    covered by them (foot point on an element, no open edge within that radius, except
    edges that lie on one of the planes ``others[:n_others]`` (rows: normal, offset): the
    plane ends there at another wall); else -1."""
    dim = x.shape[1]
    e0 = elems[0]
    for k in range(1, elems.shape[0]):
        if group[elems[k]] != group[e0]:
            return -1.0
    zeta = 0.0
    for a in range(dim):
        zeta += (x[i, a] - (A[e0, a] if T is None else T[e0, 0, a])) * N[e0, a]
    if zeta < 0.0 or zeta >= R:
        return -1.0
    rd2 = R * R - zeta * zeta
    # the foot point f, in scalars: an array temporary would cost a heap allocation per
    # particle
    f0 = x[i, 0] - zeta * N[e0, 0]
    f1 = x[i, 1] - zeta * N[e0, 1]
    f2 = x[i, 2] - zeta * N[e0, 2] if dim == 3 else 0.0
    covered = False
    for k in range(elems.shape[0]):
        e = elems[k]
        if T is None:                        # 2D (T is None: sphkit.boundaries.wall_distance)
            ex = B[e, 0] - A[e, 0]
            ey = B[e, 1] - A[e, 1]
            t = ((f0 - A[e, 0]) * ex + (f1 - A[e, 1]) * ey) / (ex * ex + ey * ey)
            if 0.0 <= t <= 1.0:
                covered = True
            for c in range(2):
                if open_edge[e, c]:
                    px = A[e, 0] if c == 0 else B[e, 0]
                    py = A[e, 1] if c == 0 else B[e, 1]
                    if (f0 - px) ** 2 + (f1 - py) ** 2 < rd2:
                        if not _on_a_plane(A[e] if c == 0 else B[e], others, n_others):
                            return -1.0
        else:
            inside = True
            for c in range(3):
                c1 = (c + 1) % 3
                ed0 = T[e, c1, 0] - T[e, c, 0]
                ed1 = T[e, c1, 1] - T[e, c, 1]
                ed2 = T[e, c1, 2] - T[e, c, 2]
                rel0 = f0 - T[e, c, 0]
                rel1 = f1 - T[e, c, 1]
                rel2 = f2 - T[e, c, 2]
                # side test: (ed x rel) . n >= 0 for a counter-clockwise triangle about n
                cx = ed1 * rel2 - ed2 * rel1
                cy = ed2 * rel0 - ed0 * rel2
                cz = ed0 * rel1 - ed1 * rel0
                if cx * N[e, 0] + cy * N[e, 1] + cz * N[e, 2] < 0.0:
                    inside = False
                if open_edge[e, c]:
                    t = min(1.0, max(0.0, (rel0 * ed0 + rel1 * ed1 + rel2 * ed2)
                                     / (ed0 * ed0 + ed1 * ed1 + ed2 * ed2)))
                    d0 = rel0 - t * ed0
                    d1 = rel1 - t * ed1
                    d2 = rel2 - t * ed2
                    if d0 * d0 + d1 * d1 + d2 * d2 < rd2 and not (
                            _on_a_plane(T[e, c], others, n_others)
                            and _on_a_plane(T[e, c1], others, n_others)):
                        return -1.0
            if inside:
                covered = True
    return zeta if covered else -1.0


MAX_PLANES = 4      # separate planes summed from the table (e.g. the two faces of a slab);
                    # also the row length of _integrals' float work array


@numba.njit(cache=True)
def _add_partner(partners, p, q, N, firsts):
    """Record q as a right-angle partner of plane p: the first, or a second one facing the
    first (n . n' = -1); False if p cannot take it."""
    if partners[p, 0] < 0:
        partners[p, 0] = q
        return True
    if partners[p, 1] < 0:
        c = 0.0
        for a in range(N.shape[1]):
            c += N[firsts[partners[p, 0]], a] * N[firsts[q], a]
        if c < -1.0 + 1e-12:
            partners[p, 1] = q
            return True
    return False


@numba.njit(cache=True)
def _separate_planes(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts, partners):
    """:func:`_separate_planes_into` with its work arrays allocated here."""
    return _separate_planes_into(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts,
                                 partners, np.empty(elems.shape[0], dtype=np.int64),
                                 np.empty((MAX_PLANES, 4)), np.empty((MAX_PLANES, 4)))


@numba.njit(cache=True)
def _separate_planes_into(x, i, elems, A, B, T, N, group, open_edge, R, zetas, firsts, partners,
                          sub, planes, others):
    """How many planes (lines in 2D) the near elements lie on, if the table can be summed
    over them: each plane's part of the support is covered by its elements (as in
    :func:`_inside_one_plane`) and the solid half-spaces behind any two planes do not meet
    inside the support sphere, so the integrals (volume integrals over the solid) add.
    Fills zetas[k] (signed distance) and firsts[k] (an element) per plane; -1 if not.

    Two half-spaces s_1 < 0, s_2 < 0 seen from x with s_1, s_2 > 0 meet within R of x
    unless: the planes are parallel and face each other (n_1 . n_2 < 0), or the closest
    point of their intersection to x is at least R away. That closest point is the foot
    on plane 1 if it is behind plane 2, the foot on plane 2 if behind plane 1, else the
    foot on the intersection line (a point in 2D). In 3D two perpendicular planes p, q may
    meet within R: q is then a partner of p (partners[p, k] = q, -1 for none) and p one of
    q. The fluid fills the quadrant between them (each foot point is on its plane's
    elements), and sa_wedge's table gives each plane's share. A plane may have two
    partners if they face each other (a wall strip between two parallel walls); any
    other meeting within R returns -1. Work arrays: sub (at least len(elems)), planes
    and others (MAX_PLANES, 4)."""
    dim = x.shape[1]
    m = elems.shape[0]
    count = 0
    for k in range(m):                       # distinct groups, in order of appearance
        g = group[elems[k]]
        seen = False
        for q in range(count):
            if group[firsts[q]] == g:
                seen = True
        if not seen:
            if count == MAX_PLANES:
                return -1
            firsts[count] = elems[k]
            count += 1
    for q in range(count):                     # normal, offset of each plane
        e = firsts[q]
        planes[q, 3] = 0.0
        for a in range(dim):
            planes[q, a] = N[e, a]
            planes[q, 3] += N[e, a] * (A[e, a] if T is None else T[e, 0, a])
    for q in range(count):
        ns = 0
        for k in range(m):
            if group[elems[k]] == group[firsts[q]]:
                sub[ns] = elems[k]
                ns += 1
        no = 0                                 # the other planes: an edge may end on one
        for r in range(count):
            if r != q:
                for a in range(4):             # (element-wise: a row copy compiles numba's
                    others[no, a] = planes[r, a]   # shape-mismatch message, seconds of it)
                no += 1
        zetas[q] = _inside_one_plane(x, i, sub[:ns], A, B, T, N, group, open_edge, R, others, no)
        if zetas[q] < 0.0:
            return -1
    for p in range(count):
        partners[p, 0] = -1
        partners[p, 1] = -1
    for p in range(count):
        n1 = N[firsts[p]]
        s1 = zetas[p]
        for q in range(p + 1, count):
            n2 = N[firsts[q]]
            s2 = zetas[q]
            c = 0.0
            for a in range(dim):
                c += n1[a] * n2[a]
            if 1.0 - c * c < 1e-12:          # parallel
                if c < 0.0:
                    continue                 # facing: the fluid lies between them
                return -1
            # foot on plane 1: x - s1 n1; its distance to plane 2: s2 - s1 c
            if s2 - s1 * c <= 0.0 or s1 - s2 * c <= 0.0:
                return -1                    # that foot (at s1 or s2 < R) is behind the other plane
            # foot on the intersection: x - a n1 - b n2 with a + b c = s1, a c + b = s2
            det = 1.0 - c * c
            a1 = (s1 - c * s2) / det
            b2 = (s2 - c * s1) / det
            d2 = a1 * a1 + b2 * b2 + 2.0 * a1 * b2 * c
            if d2 < R * R:
                # a right-angled edge within the support (3D): tabulated too (sa_wedge), if
                # neither plane meets a third one within the support
                if not (dim == 3 and abs(c) < 1e-9 and _add_partner(partners, p, q, N, firsts)
                        and _add_partner(partners, q, p, N, firsts)):
                    return -1
    return count


@numba.njit(cache=True, inline="always")
def _plane_row(tab, zeta, R):
    """Row k and weight w of the linear interpolation in the infinite-plane table (rows
    at zeta_k = k R/(n-1)): a value is (1 - w) tab[k, c] + w tab[k + 1, c]."""
    n = tab.shape[0]
    s = zeta / R * (n - 1)
    k = min(int(s), n - 2)
    return k, s - k


@numba.njit(cache=True, inline="always")
def _plane_value(tab, zeta, R, c):
    """Column c of the infinite-plane table at zeta (linear interpolation)."""
    k, w = _plane_row(tab, zeta, R)
    return (1.0 - w) * tab[k, c] + w * tab[k + 1, c]


PLANE_ROWS = 1025


def _has_right_angle(geometry) -> bool:
    """True if two element groups (planes) of the geometry are perpendicular."""
    first = {}
    for e, g in enumerate(np.asarray(geometry.group)):
        first.setdefault(int(g), e)
    normals = np.asarray(geometry.N)[list(first.values())]
    c = np.abs(normals @ normals.T)
    return bool(np.any(c < 1e-9))


def plane_table(kernel, h, dim, rows=PLANE_ROWS):
    """Integrals of an infinite flat wall at distances zeta_k = k R/(rows-1), columns
    (Omega, G.n, L, L_n, M_nn, M_tt, K3, K3/L_n) [-, 1/m, 1/m2, 1/m2, -, -, 1/m3, 1/m];
    computed with one element much larger than the support (8-point Gauss pieces), K3 as
    in :mod:`sphkit.boundaries.sa_beta`. Linear interpolation between rows errs by < 1e-5
    of the largest value in each column (tested)."""
    R = kernel.support * h
    big = 1e3 * R
    out = np.zeros((rows, 8))
    for k, z in enumerate(np.linspace(0.0, R, rows)):
        if dim == 2:
            wi = polyline_integrals([0.0, z], [[big, 0.0]], [[-big, 0.0]], [[0.0, 1.0]], h, kernel)
            out[k, :6] = wi.omega, wi.grad[1], wi.lap, wi.lap_n, wi.moment[1, 1], wi.moment[0, 0]
        else:
            tri = [[[-big, -big, 0.0], [big, -big, 0.0], [0.0, big, 0.0]]]
            wi = mesh_integrals([0.0, 0.0, z], tri, [[0.0, 0.0, 1.0]], h, kernel)
            out[k, :6] = wi.omega, wi.grad[2], wi.lap, wi.lap_n, wi.moment[2, 2], wi.moment[0, 0]
    out[:, 6] = plane_k3(kernel, h, dim, np.linspace(0.0, R, rows))
    out[:, 7] = plane_ratio(out[:, 6], out[:, 3])
    return out

