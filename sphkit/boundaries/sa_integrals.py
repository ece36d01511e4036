"""Kernel integrals of semi-analytic (SA) walls (Di Monaco et al. 2011), for every sphkit kernel.

The fluid beyond a wall that falls inside the kernel support of particle 0 is treated as a
continuum. Its contributions need integrals over V', the part of the support (ball or disc of
radius R = support * h about x0) that lies beyond the walls:

    Omega = int_V' W dV                          [-]     missing kernel mass
    G     = int_V' grad_x W dV                   [1/m]   (= int dW/dr r_hat dV)
    L     = int_V' (1/r) dW/dr dV                [1/m^2] (< 0)
    L_n   = int_V' (1/r) dW/dr (r_hat . n)^2 dV  [1/m^2] (< 0), n of the element the ray hits
    M     = int_V' (x - x0) (x) grad_x W dV      [-]     symmetric, negative semi-definite

with W(|x - x0|), r = |x - x0|, r_hat = (x - x0)/r. Over the whole support Omega = 1, G = 0
and M = -I, so a flat wall at zeta = 0 gives Omega = 1/2. For a flat wall G is parallel to
+n (n points into the fluid): n . G > 0.

What V' is
----------
Along a ray from x0 the wall elements are crossed either from the fluid side (the element
normal n points against the ray: an *entry* into solid) or from the back (an *exit*). For a
union of elements (a polyline in 2D, a triangle mesh in 3D) V' is, ray by ray,

* ``exits=True`` (default): the part of [0, R) inside solid, found by walking the crossings
  in order (depth counter; an exit with nothing open is ignored). Each interval belongs to
  the element through which the ray entered. For a closed wall description this is exactly
  support ∩ solid, which makes sum_j V_j W_ij + Omega = 1 hold at convex corners too.
* ``exits=False``: from the first entry to R ("cut at the first crossing"). This is the
  per-face V' of SPHERA without double counting. At a convex corner it also contains fluid
  seen *through* the corner (the ray re-emerges from the solid within R), so Omega there is
  too large (see the tests: up to 0.1 in 2D with the cubic spline at h/dx = 1.3).

Back-facing elements (particle on their solid side) never own a ray; they only end intervals
(``exits=True``). Crossings of two elements at the same distance (coplanar neighbours, the
shared edge) do not hide each other.

Radial part: exact
------------------
With q = r/h, W = sigma_d/h^d f(q), and the closed-form piecewise polynomials

    I_k(rho) = int_rho^S f(q) q^k dq,     J_k(rho) = int_rho^S f'(q) q^k dq,   k = 0..3,

(S = support / h; derived here exactly in rational arithmetic from the kernels' piecewise
polynomials, evaluated per piece in Horner form about the piece midpoint, about S on the
last piece), the radial
integrals along a ray from r1 to r2 are, per unit angle (2D) or solid angle (3D):

    2D: W r dr -> s2 dI1,   dW/dr r dr -> s2/h dJ1,   (1/r)dW/dr r dr -> s2/h^2 dJ0,
        r dW/dr r dr -> s2 dJ2
    3D: W r^2 dr -> s3 dI2, dW/dr r^2 dr -> s3/h dJ2, (1/r)dW/dr r^2 dr -> s3/h^2 dJ1,
        r dW/dr r^2 dr -> s3 dJ3

with dP = P(r1/h) - P(r2/h) and s_d = sigma_d.

Angular part: Gauss-Legendre on analytic pieces
-----------------------------------------------
2D: over the angle psi from -n, split at psi = 0, at the element ends, where the crossing
distance zeta/cos(psi) meets a kernel knot or R, and at the same features of the other
elements (their end directions, foot directions, knot directions). 3D: over the in-plane
angle theta about the particle's foot point (split at the vertex directions, the edge foot
directions and where the edge lines meet the knot circles and the cut-off circle), then over
the polar angle phi from -n (split at the knot angles). On each piece the integrand is
analytic; near the poles of 1/cos the pieces are graded geometrically (each at most half as
long as its distance to the pole), so ``order``-point Gauss-Legendre converges exponentially.

Where no other element is crossed (always, for a triangle that no other element can reach
within its cone x0-triangle, e.g. flat walls and concave corners), the 3D integrand separates
in (theta, phi): the eight polar-angle integrals are tabulated once per call on graded pieces
(Gauss totals, Chebyshev antiderivatives of degree 16 for partial values, ~1e-15), azimuth
intervals fully inside the cut-off circle are integrated exactly, and only the azimuths where
an edge of the triangle lies inside the support need ``order``-point quadrature. Where other
elements are crossed, every polar node traces its ray through them; the polar range is then
also split where the fan of rays meets their edges and where their crossing distances meet
the knots, and the azimuth range where the fan passes their vertices or becomes tangent to
those knot circles.

Max abs error over random cases (units 1, 1/h, 1/h^2, 1 for Omega, G, L, M; references: order
16 and the brute-force quadratures of the tests): single elements and concave corners, order
4 ~5e-7 (2D) / ~4e-8 (3D), order 6 ~2e-9 / ~4e-11, order 8 ~1e-12 / ~5e-14 (default);
convex 3D box corners (rays cut by exits), order 8 ~4e-9 cubic, ~2e-10 Wendland C2, ~2e-12
quintic.

API
---
numba (array geometry, scalar/tuple results, for the per-particle loops):
``sa_radial(kid, p, rho)``, ``sa_prims_2d(kid, rho)``, ``sa_prims_3d(kid, rho)``,
``sa_segment_2d(x0x, x0y, h, kid, A, B, N, elems, k, exits, order) -> 8-tuple``,
``sa_elements_2d(..., out)``, ``sa_triangle_3d(x0x, x0y, x0z, h, kid, T, N, elems, k,
exits, order) -> 12-tuple``, ``sa_elements_3d(..., out)``.
Python: :func:`primitive`, :func:`segment_integrals`, :func:`polyline_integrals`,
:func:`polyline_elements`, :func:`triangle_integrals`, :func:`mesh_integrals`.

References: Di Monaco, Manenti, Gallati, Sibilla, Agate, Guandalini (2011), Eng. Appl. Comput.
Fluid Mech. 5(1):1-15; SPHERA v10 (RSE), see ``../shared/reference/semi_analytic_walls.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numba
import numpy as np

from ..kernels import Kernel, kernel_from_name

__all__ = [
    "KERNEL_IDS",
    "kernel_id",
    "ROW_2D",
    "ROW_3D",
    "WallIntegrals",
    "primitive",
    "segment_integrals",
    "polyline_integrals",
    "polyline_elements",
    "triangle_integrals",
    "mesh_integrals",
    "sa_radial",
    "sa_prims_2d",
    "sa_prims_3d",
    "sa_segment_2d",
    "sa_elements_2d",
    "sa_triangle_3d",
    "sa_elements_3d",
]

# ---------------------------------------------------------------------------------------
# Exact piecewise polynomials of the kernels' shape functions f(q) (2D/3D forms)
# ---------------------------------------------------------------------------------------
_F = Fraction


def _padd(a, b):
    n = max(len(a), len(b))
    return [(a[i] if i < len(a) else _F(0)) + (b[i] if i < len(b) else _F(0)) for i in range(n)]


def _pscale(c, a):
    return [c * x for x in a]


def _pmul(a, b):
    out = [_F(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _ppow(a, n):
    out = [_F(1)]
    for _ in range(n):
        out = _pmul(out, a)
    return out


def _pderiv(a):
    return [i * a[i] for i in range(1, len(a))] or [_F(0)]


def _pint(a):
    """Antiderivative vanishing at 0."""
    return [_F(0)] + [a[i] / (i + 1) for i in range(len(a))]


def _peval(a, x):
    acc = _F(0)
    for c in reversed(a):
        acc = acc * x + c
    return acc


def _pshift(a, m):
    """Coefficients of p(m + x) in powers of x."""
    out = [_F(0)] * len(a)
    for i, c in enumerate(a):
        # c (m + x)^i
        for j in range(i + 1):
            out[j] += c * math.comb(i, j) * m ** (i - j)
    return out


def _lin(c0, c1):  # c0 + c1 q
    return [_F(c0), _F(c1)]


def _kernel_pieces():
    """name -> (knots, [polynomial of f on each piece]) with exact rational coefficients."""
    a3 = _ppow(_lin(3, -1), 5)
    a2 = _ppow(_lin(2, -1), 5)
    a1 = _ppow(_lin(1, -1), 5)
    return {
        "cubic": (
            [_F(0), _F(1), _F(2)],
            [
                [_F(1), _F(0), _F(-3, 2), _F(3, 4)],
                _pscale(_F(1, 4), _ppow(_lin(2, -1), 3)),
            ],
        ),
        "quintic": (
            [_F(0), _F(1), _F(2), _F(3)],
            [
                _padd(_padd(a3, _pscale(_F(-6), a2)), _pscale(_F(15), a1)),
                _padd(a3, _pscale(_F(-6), a2)),
                a3,
            ],
        ),
        "wendland-c2": (
            [_F(0), _F(2)],
            [_pmul(_ppow(_lin(1, _F(-1, 2)), 4), _lin(1, 2))],
        ),
    }


KERNEL_IDS = {"cubic": 0, "quintic": 1, "wendland-c2": 2}
_NAMES = tuple(KERNEL_IDS)
_NK = len(_NAMES)
_MAXPIECE = 3
_NC = 10  # coefficients per piece (degree <= 9: f of degree 5 times q^3, integrated)

#: column layout of the rows written by sa_elements_2d / sa_elements_3d
ROW_2D = ("omega", "gx", "gy", "lap", "lap_n", "mxx", "mxy", "myy")
ROW_3D = ("omega", "gx", "gy", "gz", "lap", "lap_n", "mxx", "mxy", "mxz", "myy", "myz", "mzz")


def _build_tables():
    """Exact primitives -> float tables.

    _COEF[kid, p, j, i]: coefficient of x**i, x = rho - _MID[kid, j], of primitive p on piece j
    (_MID: piece midpoint, support S on the last piece);
    p = 0..3 -> I_p, p = 4..7 -> J_(p-4).
    """
    coef = np.zeros((_NK, 8, _MAXPIECE, _NC))
    mid = np.zeros((_NK, _MAXPIECE))
    knots = np.zeros((_NK, _MAXPIECE + 1))
    npiece = np.zeros(_NK, dtype=np.int64)
    exact = {}
    for kid, name in enumerate(_NAMES):
        kn, polys = _kernel_pieces()[name]
        npc = len(polys)
        npiece[kid] = npc
        knots[kid, : npc + 1] = [float(x) for x in kn]
        dpolys = [_pderiv(p) for p in polys]
        for p in range(8):
            k = p % 4
            base = polys if p < 4 else dpolys
            qk = [_F(0)] * k + [_F(1)]
            antis = [_pint(_pmul(base[j], qk)) for j in range(npc)]
            full = [_peval(antis[j], kn[j + 1]) - _peval(antis[j], kn[j]) for j in range(npc)]
            for j in range(npc):
                tail = sum(full[j + 1:], _F(0))
                # I(rho) = A_j(b_j) - A_j(rho) + tail
                poly = _pscale(_F(-1), antis[j])
                poly[0] += _peval(antis[j], kn[j + 1]) + tail
                exact[(name, p, j)] = poly
                # expansion point: the piece midpoint, or the support for the last piece
                # (where every primitive vanishes to high order: exact zero coefficients,
                # hence small values near S keep their sign and relative accuracy)
                m = kn[j + 1] if j == npc - 1 else (kn[j] + kn[j + 1]) / 2
                mid[kid, j] = float(m)
                sh = _pshift(poly, m)
                if len(sh) > _NC:
                    assert all(c == 0 for c in sh[_NC:])
                    sh = sh[:_NC]
                coef[kid, p, j, : len(sh)] = [float(c) for c in sh]
    return coef, mid, knots, npiece, exact


# _EXACT[(name, p, piece)]: the primitives as exact rational polynomials in rho (reference)
_COEF, _MID, _KNOTS, _NPIECE, _EXACT = _build_tables()
_SUPPORT = np.array([_KNOTS[k, _NPIECE[k]] for k in range(_NK)])
_SIGMA2 = np.array([kernel_from_name(n).sigma(2) for n in _NAMES])
_SIGMA3 = np.array([kernel_from_name(n).sigma(3) for n in _NAMES])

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
_NCH = 16  # degree of the Chebyshev tables of the polar integrals (3D fast path)
_CHX = np.cos(np.pi * (np.arange(_NCH) + 0.5) / _NCH)
_CHC = np.cos(np.pi * np.outer(np.arange(_NCH) + 0.5, np.arange(_NCH)) / _NCH)
_MAXPCS = 256  # cap on graded pieces per interval (~10 typical, <= ~170 when degenerate)


def kernel_id(kernel) -> int:
    """Integer id of a kernel (instance, class or registered name) for the numba functions."""
    if isinstance(kernel, str):
        name = kernel
    elif isinstance(kernel, Kernel) or (isinstance(kernel, type) and issubclass(kernel, Kernel)):
        name = kernel.name
    else:
        raise TypeError(f"not a kernel: {kernel!r}")
    if name not in KERNEL_IDS:
        raise ValueError(f"no SA integrals for kernel {name!r}; known: {', '.join(KERNEL_IDS)}")
    return KERNEL_IDS[name]


# ---------------------------------------------------------------------------------------
# numba: radial primitives
# ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _piece(kid, rho):
    n = _NPIECE[kid]
    for j in range(n):
        if rho < _KNOTS[kid, j + 1]:
            return j
    return -1


@numba.njit(cache=True)
def sa_radial(kid, p, rho):
    """One radial primitive (dimensionless, no sigma): p = 0..3 -> I_p(rho) =
    int_rho^S f q^p dq, p = 4..7 -> J_(p-4)(rho) = int_rho^S f' q^(p-4) dq. 0 for rho >= S."""
    j = _piece(kid, rho)
    if j < 0:
        return 0.0
    x = rho - _MID[kid, j]
    acc = 0.0
    for i in range(_NC - 1, -1, -1):
        acc = acc * x + _COEF[kid, p, j, i]
    return acc


@numba.njit(cache=True)
def _prims4(kid, rho, p0, p1, p2, p3):
    j = _piece(kid, rho)
    if j < 0:
        return 0.0, 0.0, 0.0, 0.0
    x = rho - _MID[kid, j]
    a = 0.0
    b = 0.0
    c = 0.0
    d = 0.0
    for i in range(_NC - 1, -1, -1):
        a = a * x + _COEF[kid, p0, j, i]
        b = b * x + _COEF[kid, p1, j, i]
        c = c * x + _COEF[kid, p2, j, i]
        d = d * x + _COEF[kid, p3, j, i]
    return a, b, c, d


@numba.njit(cache=True)
def sa_prims_2d(kid, rho):
    """(I1, J0, J1, J2)(rho): the primitives the 2D integrals need."""
    return _prims4(kid, rho, 1, 4, 5, 6)


@numba.njit(cache=True)
def sa_prims_3d(kid, rho):
    """(I2, J1, J2, J3)(rho): the primitives the 3D integrals need."""
    return _prims4(kid, rho, 2, 5, 6, 7)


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


# ---------------------------------------------------------------------------------------
# numba: 3D triangles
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
def _relevant_3d(x0x, x0y, x0z, h, T, N, elems, e, zeta, exits, R, rel, pts):
    """3D analogue of _relevant_2d: the cone x0-e is bounded by the three planes through x0
    and the edges of e. Elements that survive those cheap tests are checked for overlap
    with the tetrahedron x0-e (crossings before e) or, with exits and vertices behind e's
    plane, with the cone truncated at distance R (separating axes). pts: (7, 3) scratch."""
    nx = N[e, 0]
    ny = N[e, 1]
    nz = N[e, 2]
    tol = _TIE * h
    # side planes s_i = (V_i - x0) x (V_j - x0), oriented toward the third vertex
    s0x, s0y, s0z, ok0 = _side_plane(x0x, x0y, x0z, T, e, 0)
    s1x, s1y, s1z, ok1 = _side_plane(x0x, x0y, x0z, T, e, 1)
    s2x, s2y, s2z, ok2 = _side_plane(x0x, x0y, x0z, T, e, 2)
    sides = zeta > 0.0 and ok0 and ok1 and ok2
    nrel = 0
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
        out = False
        if sides:
            for i in range(3):
                if i == 0:
                    sx, sy, sz = s0x, s0y, s0z
                elif i == 1:
                    sx, sy, sz = s1x, s1y, s1z
                else:
                    sx, sy, sz = s2x, s2y, s2z
                allout = True
                for v in range(3):
                    d = ((T[f, v, 0] - x0x) * sx + (T[f, v, 1] - x0y) * sy
                         + (T[f, v, 2] - x0z) * sz)
                    if d > tol:
                        allout = False
                        break
                if allout:
                    out = True
                    break
        if out:
            continue
        if sides:
            # tetrahedron x0 + t (V_i - x0), t = 1 (up to e) or R/zeta (the cone within R)
            t = 1.0 if (front or not exits) else R / zeta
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


# ---------------------------------------------------------------------------------------
# Python wrappers
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WallIntegrals:
    """SA wall integrals for one particle (see the module docstring for definitions)."""

    omega: float          # int W dV [-]
    grad: np.ndarray      # int grad_x W dV [1/m], shape (d,)
    lap: float            # int (1/r) dW/dr dV [1/m^2]
    lap_n: float          # int (1/r) dW/dr (r_hat . n)^2 dV [1/m^2]
    moment: np.ndarray    # int (x - x0) (x) grad_x W dV [-], shape (d, d)

    @classmethod
    def from_row(cls, row, dim):
        row = np.asarray(row, dtype=np.float64)
        if dim == 2:
            m = np.array([[row[5], row[6]], [row[6], row[7]]])
            return cls(float(row[0]), row[1:3].copy(), float(row[3]), float(row[4]), m)
        m = np.array([[row[6], row[7], row[8]], [row[7], row[9], row[10]],
                      [row[8], row[10], row[11]]])
        return cls(float(row[0]), row[1:4].copy(), float(row[4]), float(row[5]), m)


def primitive(kernel, kind: str, k: int, rho):
    """I_k(rho) = int_rho^S f q^k dq (kind "I") or J_k(rho) = int_rho^S f' q^k dq (kind
    "J"), k = 0..3, without sigma; vectorised over rho >= 0 (0 for rho >= S)."""
    kid = kernel_id(kernel)
    if kind not in ("I", "J") or k not in (0, 1, 2, 3):
        raise ValueError("kind must be 'I' or 'J' and k in 0..3")
    p = k + (0 if kind == "I" else 4)
    rho = np.asarray(rho, dtype=np.float64)
    out = np.array([sa_radial(kid, p, float(x)) for x in rho.ravel()])
    return out.reshape(rho.shape)


def _unit(v, what):
    v = np.asarray(v, dtype=np.float64)
    nrm = np.linalg.norm(v, axis=-1, keepdims=True)
    if np.any(nrm == 0.0):
        raise ValueError(f"zero {what}")
    return v / nrm


def polyline_elements(points, closed: bool = False):
    """Segments (A, B, N) of a polyline; N is the tangent rotated by +90 degrees, so the
    fluid lies to the left of the direction of travel (SPHERA convention)."""
    p = np.asarray(points, dtype=np.float64)
    if closed:
        p = np.vstack([p, p[:1]])
    a = p[:-1].copy()
    b = p[1:].copy()
    t = _unit(b - a, "segment")
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    return a, b, n


def polyline_integrals(x0, seg_a, seg_b, normals, h, kernel, *, exits=True, order=8,
                       per_element=False):
    """SA integrals of a union of 2D segments (each ray counted once, by the segment through
    which it enters the solid). Returns a WallIntegrals (sum over segments) or, with
    ``per_element=True``, the (nseg, 8) array of rows (layout ROW_2D)."""
    a = np.ascontiguousarray(seg_a, dtype=np.float64).reshape(-1, 2)
    b = np.ascontiguousarray(seg_b, dtype=np.float64).reshape(-1, 2)
    n = np.ascontiguousarray(_unit(normals, "normal")).reshape(-1, 2)
    if not (a.shape == b.shape == n.shape):
        raise ValueError("seg_a, seg_b and normals must have the same shape (nseg, 2)")
    t = b - a
    if np.any(np.abs(np.sum(t * n, axis=1)) > 1e-9 * np.linalg.norm(t, axis=1)):
        raise ValueError("normals must be perpendicular to their segments")
    elems = np.arange(a.shape[0], dtype=np.int64)
    out = np.zeros((a.shape[0], 8))
    x0 = np.asarray(x0, dtype=np.float64)
    sa_elements_2d(float(x0[0]), float(x0[1]), float(h), kernel_id(kernel), a, b, n, elems,
                   bool(exits), int(order), out)
    if per_element:
        return out
    return WallIntegrals.from_row(out.sum(axis=0), 2)


def segment_integrals(x0, a, b, normal, h, kernel, *, order=8) -> WallIntegrals:
    """SA integrals of one 2D segment a-b with unit normal into the fluid."""
    return polyline_integrals(x0, [a], [b], [normal], h, kernel, order=order)


def mesh_integrals(x0, tris, normals, h, kernel, *, exits=True, order=8, per_element=False):
    """SA integrals of a union of triangles (ntri, 3, 3) with unit normals (ntri, 3) into
    the fluid. Returns a WallIntegrals (sum) or the (ntri, 12) rows (layout ROW_3D)."""
    tr = np.ascontiguousarray(tris, dtype=np.float64).reshape(-1, 3, 3)
    n = np.ascontiguousarray(_unit(normals, "normal")).reshape(-1, 3)
    if n.shape[0] != tr.shape[0]:
        raise ValueError("one normal per triangle")
    g = np.cross(tr[:, 1] - tr[:, 0], tr[:, 2] - tr[:, 0])
    gl = np.linalg.norm(g, axis=1)
    if np.any(gl == 0.0):
        raise ValueError("degenerate triangle")
    if np.any(np.abs(np.abs(np.sum(g * n, axis=1)) / gl - 1.0) > 1e-9):
        raise ValueError("normals must be perpendicular to their triangles")
    elems = np.arange(tr.shape[0], dtype=np.int64)
    out = np.zeros((tr.shape[0], 12))
    x0 = np.asarray(x0, dtype=np.float64)
    sa_elements_3d(float(x0[0]), float(x0[1]), float(x0[2]), float(h), kernel_id(kernel), tr,
                   n, elems, bool(exits), int(order), out)
    if per_element:
        return out
    return WallIntegrals.from_row(out.sum(axis=0), 3)


def triangle_integrals(x0, tri, normal, h, kernel, *, order=8) -> WallIntegrals:
    """SA integrals of one triangle (3, 3) with unit normal into the fluid."""
    return mesh_integrals(x0, [tri], [normal], h, kernel, order=order)
