"""Shared quadrature machinery of the SA wall integrals (2D segments and 3D triangles).

Gauss-Legendre rules, the tolerances of the angular quadrature, and small scalar numba
helpers: angle wrapping, collecting and sorting split points, pieces graded toward the
poles of 1/cos, and the bookkeeping of which element owns which part of a ray
(:func:`_owned_until`). The maths is in :mod:`sphkit.boundaries.sa_integrals`.
"""
from __future__ import annotations

import math

import numba
import numpy as np

# Gauss-Legendre rules on [-1, 1], orders 1..16
_MAXORDER = 16
_GX = np.zeros((_MAXORDER + 1, _MAXORDER))
_GW = np.zeros((_MAXORDER + 1, _MAXORDER))
for _n in range(1, _MAXORDER + 1):
    _x, _w = np.polynomial.legendre.leggauss(_n)
    _GX[_n, :_n] = _x
    _GW[_n, :_n] = _w
del _n, _x, _w

_HALF_PI = 0.5 * math.pi
_INF = math.inf
_ZTINY = 1e-12  # zeta/h below this is treated as 0 (error ~1e-12)
_TIE = 1e-10  # crossings within _TIE*h of each other do not hide each other
_GRADE = 0.5  # graded pieces are at most _GRADE times as long as their distance to the pole
_MAXPCS = 256  # cap on graded pieces per interval (~10 typical, <= ~170 when degenerate)


# ---------------------------------------------------------------------------------------
# numba: small helpers (scalar, no allocation)
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _wrap(a):
    """Angle into (-pi, pi]."""
    two_pi = 2.0 * math.pi
    while a > math.pi:
        a -= two_pi
    while a <= -math.pi:
        a += two_pi
    return a


@numba.njit(cache=True)
def _push(buf, n, v, lo, hi):
    if v > lo and v < hi:
        buf[n] = v
        return n + 1
    return n


@numba.njit(cache=True)
def _isort(buf, n):
    for i in range(1, n):
        v = buf[i]
        j = i - 1
        while j >= 0 and buf[j] > v:
            buf[j + 1] = buf[j]
            j -= 1
        buf[j + 1] = v


@numba.njit(cache=True)
def _grade_left(a, b, s, pc, cnt):
    """Pieces of [a, b] graded toward a pole at a - s (each piece at most _GRADE times as
    long as its distance to the pole). Always covers [a, b]."""
    s = max(s, 1e-14 * (b - a), 1e-15 * max(abs(a), abs(b)))
    x = a
    while x < b:
        y = x + _GRADE * ((x - a) + s)
        if y > b or y <= x or cnt == _MAXPCS - 1:
            y = b
        pc[cnt, 0] = x
        pc[cnt, 1] = y
        cnt += 1
        x = y
    return cnt


@numba.njit(cache=True)
def _grade_right(a, b, s, pc, cnt):
    """Pieces of [a, b] graded toward a pole at b + s (stored in decreasing order)."""
    s = max(s, 1e-14 * (b - a), 1e-15 * max(abs(a), abs(b)))
    y = b
    while y > a:
        x = y - _GRADE * ((b - y) + s)
        if x < a or x >= y or cnt == _MAXPCS - 1:
            x = a
        pc[cnt, 0] = x
        pc[cnt, 1] = y
        cnt += 1
        y = x
    return cnt


@numba.njit(cache=True)
def _grade(a, b, sa, sb, pc):
    """Split [a, b] so that no piece is longer than its distance to a pole lying sa before a
    or sb after b (Gauss-Legendre then converges like 5.8**(-2n) on every piece)."""
    ln = (b - a) / _GRADE
    if sa < ln and sb < ln:
        m = 0.5 * (a + b)
        cnt = _grade_left(a, m, sa, pc, 0)
        return _grade_right(m, b, sb, pc, cnt)
    if sa < ln:
        return _grade_left(a, b, sa, pc, 0)
    if sb < ln:
        return _grade_right(a, b, sb, pc, 0)
    pc[0, 0] = a
    pc[0, 1] = b
    return 1


@numba.njit(cache=True)
def _owned_until(re, e, cr_r, cr_t, cr_i, m, exits, R):
    """End of the solid interval that starts where the ray enters element e (at re), or -1
    if e does not own the ray. cr_*[:m]: the other crossings (distance, +1 entry / -1 exit,
    element) within [0, R), none within the tie tolerance of re."""
    if not exits:
        for k in range(m):
            if cr_t[k] > 0 and cr_r[k] < re:
                return -1.0
        return R
    # insertion sort by distance
    for i in range(1, m):
        vr = cr_r[i]
        vt = cr_t[i]
        vi = cr_i[i]
        j = i - 1
        while j >= 0 and cr_r[j] > vr:
            cr_r[j + 1] = cr_r[j]
            cr_t[j + 1] = cr_t[j]
            cr_i[j + 1] = cr_i[j]
            j -= 1
        cr_r[j + 1] = vr
        cr_t[j + 1] = vt
        cr_i[j + 1] = vi
    depth = 0
    k = 0
    while k < m and cr_r[k] < re:
        if cr_t[k] > 0:
            depth += 1
        elif depth > 0:
            depth -= 1
        k += 1
    if depth > 0:
        return -1.0
    depth = 1
    while k < m:
        if cr_t[k] > 0:
            depth += 1
        else:
            depth -= 1
            if depth == 0:
                return cr_r[k]
        k += 1
    return R
