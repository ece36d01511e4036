"""Tests for sphkit.boundaries.sa_integrals: the kernel integrals of semi-analytic walls.

Every kernel (cubic, quintic, Wendland C2), 2D segments and 3D triangles:

* radial primitives I_k, J_k against scipy quad, and against SPHERA's cubic closed forms;
* single elements against independent brute-force quadrature (2D: adaptive quad over the
  global angle; 3D: adaptive quad over the azimuth about the foot point with a composite
  Gauss rule in the in-plane radius; both with numerical radial integrals of the NumPy
  kernel twins);
* unions: 2D concave and convex corners against the explicit region support ∩ solid, the 3D
  concave box corner against the sum of the faces' brute-force integrals, the 3D convex box
  corner against the explicit region (product rule over directions, slab method);
* kernel completeness on lattices (h/dx = 1.3): sum_j V_j W_ij + Omega = 1 near a flat
  wall, in a concave and a convex corner (2D and 3D), and its convergence under refinement;
* exact identities for an infinite flat wall (Omega(0) = 1/2, Omega(zeta >= R) = 0,
  G = (n . G) n with n . G = int_wall W, M_tt = -Omega, M_nn = -zeta n.G - Omega, ...).

Accuracy of the default rule (order 8), max abs error in units of (1, 1/h, 1/h^2, 1) for
(Omega, G, L & L_n, M): ~1e-12 in 2D and ~1e-13 in 3D for single elements and concave
corners (the brute-force references agree to ~1e-13: TOL_ORDER8 = 1e-9 leaves room for
them); 3D convex corners ~4e-9. Lattice completeness errors at h/dx = 1.3 are lattice-
quadrature errors (they fall like (dx/h)^2): see COMPLETENESS_TOL.
"""
from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, quad_vec

from sphkit.boundaries import sa_integrals as sa
from sphkit.kernels import CubicSpline, QuinticSpline, WendlandC2

KERNELS = (CubicSpline(), QuinticSpline(), WendlandC2())
KERNEL_PARAMS = [pytest.param(k, id=k.name) for k in KERNELS]
KNOTS = {"cubic": (1.0, 2.0), "quintic": (1.0, 2.0, 3.0), "wendland-c2": (2.0,)}
# abs tolerance vs the brute force for the default order 8, in units (1, 1/h, 1/h^2, 1)
TOL_ORDER8 = 1e-9

_GX16, _GW16 = np.polynomial.legendre.leggauss(16)


# ------------------------------------------------------------------------------------
# brute-force references (independent of the module: numerical radial integrals of the
# NumPy kernel twins, other parametrisations, scipy adaptive quadrature)
# ------------------------------------------------------------------------------------
def radial_vec(K, h, rb, dim):
    """Radial integrals from each rb to R by Gauss-Legendre on the kernel's polynomial
    pieces: dim 2 -> (W r, dW r, dW, dW r^2), dim 3 -> (W r^2, dW r^2, dW r, dW r^3)."""
    rb = np.atleast_1d(np.asarray(rb, float))
    R = K.support * h
    kn = np.array([0.0] + [k * h for k in KNOTS[K.name]])
    p = dim - 1

    def g(r):
        W = K.W(r, h, dim)
        dW = K.dWdr(r, h, dim)
        return np.stack([W * r**p, dW * r**p, dW * r ** (p - 1), dW * r ** (p + 1)], axis=-1)

    full = []
    for a, b in zip(kn[:-1], kn[1:]):
        r = 0.5 * (a + b) + 0.5 * (b - a) * _GX16
        full.append((0.5 * (b - a) * _GW16[:, None] * g(r)).sum(0))
    tail = np.vstack([np.cumsum(np.array(full)[::-1], axis=0)[::-1], np.zeros(4)])
    rc = np.minimum(rb, R)
    j = np.clip(np.searchsorted(kn, rc, side="right") - 1, 0, len(kn) - 2)
    b = kn[j + 1]
    r = 0.5 * (rc + b)[:, None] + 0.5 * (b - rc)[:, None] * _GX16[None, :]
    part = (0.5 * (b - rc)[:, None, None] * _GW16[None, :, None] * g(r)).sum(1)
    out = part + tail[j + 1]
    out[rb >= R] = 0.0
    return out


def _row_2d(rad, d, n):
    om, g, l, m = rad
    dn = d @ n
    return np.array([om, g * d[0], g * d[1], l, l * dn * dn,
                     m * d[0] * d[0], m * d[0] * d[1], m * d[1] * d[1]])


def brute_segment(K, h, x0, a, b, n, tol=1e-11):
    """int over the global angle alpha (adaptive) of the numerical radial integrals."""
    x0, a, b, n = (np.asarray(v, float) for v in (x0, a, b, n))
    R = K.support * h
    zeta = (x0 - a) @ n
    if zeta <= 0.0 or zeta >= R:
        return np.zeros(8)
    aa = math.atan2(a[1] - x0[1], a[0] - x0[0])
    span = (math.atan2(b[1] - x0[1], b[0] - x0[0]) - aa + math.pi) % (2 * math.pi) - math.pi
    lo, hi = (aa, aa + span) if span > 0 else (aa + span, aa)
    foot = math.atan2(-n[1], -n[0])
    pts = []
    for k in list(KNOTS[K.name]):
        if k * h > zeta:
            for s in (-1, 1):
                p = foot + s * math.acos(zeta / (k * h))
                p = lo + (p - lo) % (2 * math.pi)
                if lo < p < hi:
                    pts.append(p)

    def f(al):
        d = np.array([math.cos(al), math.sin(al)])
        dn = d @ n
        if dn >= 0.0:
            return np.zeros(8)
        t = -zeta / dn
        if t >= R:
            return np.zeros(8)
        return _row_2d(radial_vec(K, h, [t], 2)[0], d, n)

    return quad_vec(f, lo, hi, epsabs=tol, epsrel=tol, limit=2000,
                    points=sorted(pts) or None)[0]


def brute_region_2d(K, h, x0, intervals, points, tol=1e-11):
    """int over the full circle of directions of the radial integrals over the solid
    intervals [(r1, r2, n), ...] = intervals(d) along each direction."""
    x0 = np.asarray(x0, float)

    def f(al):
        d = np.array([math.cos(al), math.sin(al)])
        out = np.zeros(8)
        for r1, r2, n in intervals(d):
            rad = radial_vec(K, h, [r1, r2], 2)
            out += _row_2d(rad[0] - rad[1], d, np.asarray(n, float))
        return out

    return quad_vec(f, -math.pi, math.pi, epsabs=tol, epsrel=tol, limit=4000,
                    points=sorted(points))[0]


def brute_triangle(K, h, x0, tri, n, tol=1e-10):
    """Plane-polar coordinates (rho, theta) about the foot point: adaptive in theta (split
    at vertex directions and at edge/circle crossings), composite Gauss in rho (graded near
    the foot, split at the knot circles), solid-angle Jacobian zeta rho / r^3."""
    x0, tri, n = (np.asarray(v, float) for v in (x0, tri, n))
    R = K.support * h
    zeta = (x0 - tri[0]) @ n
    if zeta <= 0.0 or zeta >= R:
        return np.zeros(12)
    foot = x0 - zeta * n
    t1 = tri[1] - tri[0]
    t1 -= (t1 @ n) * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    P = np.array([[(v - foot) @ t1, (v - foot) @ t2] for v in tri])
    area = (P[1, 0] - P[0, 0]) * (P[2, 1] - P[0, 1]) - (P[1, 1] - P[0, 1]) * (P[2, 0] - P[0, 0])
    c = math.sqrt(R * R - zeta * zeta)
    knot_rho = [math.sqrt((k * h) ** 2 - zeta**2) for k in KNOTS[K.name][:-1] if k * h > zeta]

    def clip(d):
        s0, s1 = 0.0, np.inf
        for i in range(3):
            A, B = P[i], P[(i + 1) % 3]
            e = B - A
            m = np.sign(area) * np.array([-e[1], e[0]])
            num, den = m @ (-A), m @ d
            if den == 0.0:
                if num < 0.0:
                    return 1.0, 0.0
            elif den > 0.0:
                s0 = max(s0, -num / den)
            else:
                s1 = min(s1, -num / den)
        return s0, s1

    def f(th):
        d = np.array([math.cos(th), math.sin(th)])
        s0, s1 = clip(d)
        s1 = min(s1, c)
        if s1 <= s0:
            return np.zeros(12)
        grade = [x for x in zeta * np.geomspace(1e-3, 1e3, 37) if s0 < x < s1]
        pts = sorted(set([s0] + grade + [x for x in knot_rho if s0 < x < s1] + [s1]))
        rho = np.concatenate([0.5 * (a + b) + 0.5 * (b - a) * _GX16 for a, b in zip(pts, pts[1:])])
        w = np.concatenate([0.5 * (b - a) * _GW16 for a, b in zip(pts, pts[1:])])
        rb = np.sqrt(zeta**2 + rho**2)
        rad = radial_vec(K, h, rb, 3)
        dirs = (rho[:, None] * (d[0] * t1 + d[1] * t2) - zeta * n) / rb[:, None]
        jac = w * zeta * rho / rb**3
        om, g, l, m = (jac * rad[:, i] for i in range(4))
        dn = dirs @ n
        G = g @ dirs
        M = np.einsum("k,ki,kj->ij", m, dirs, dirs)
        return np.array([om.sum(), *G, l.sum(), (l * dn * dn).sum(),
                         M[0, 0], M[0, 1], M[0, 2], M[1, 1], M[1, 2], M[2, 2]])

    ang = [math.atan2(p[1], p[0]) for p in P]
    for i in range(3):
        A, B = P[i], P[(i + 1) % 3]
        e = B - A
        for rr in knot_rho + [c]:
            qa, qb, qc = e @ e, 2 * (A @ e), A @ A - rr * rr
            disc = qb * qb - 4 * qa * qc
            if disc > 0:
                for t in ((-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)):
                    if 0 < t < 1:
                        q = A + t * e
                        ang.append(math.atan2(q[1], q[0]))
    return quad_vec(f, -math.pi, math.pi, epsabs=tol, epsrel=tol, limit=2000,
                    points=sorted(set(ang)))[0]


def brute_convex_octant(K, h, x0, ncell=(160, 320), ng=4):
    """Explicit solid {x < 0, y < 0, z < 0} (fluid outside a box corner): composite Gauss
    product rule over (cos polar angle, azimuth) of the radial integrals over the solid part
    of each ray (slab method), with the normal of the entry face for L_n. The integrand has
    kinks (and, for L_n, jumps) along the directions of the box edges, so this converges
    algebraically: ~1e-7 here (L_n ~1e-4)."""
    R = K.support * h
    gx, gw = np.polynomial.legendre.leggauss(ng)
    mu_e = np.linspace(-1, 1, ncell[0] + 1)
    ph_e = np.linspace(0, 2 * np.pi, ncell[1] + 1)
    mu = (0.5 * (mu_e[:-1] + mu_e[1:])[:, None] + 0.5 * np.diff(mu_e)[:, None] * gx).ravel()
    wm = (0.5 * np.diff(mu_e)[:, None] * gw).ravel()
    ph = (0.5 * (ph_e[:-1] + ph_e[1:])[:, None] + 0.5 * np.diff(ph_e)[:, None] * gx).ravel()
    wp = (0.5 * np.diff(ph_e)[:, None] * gw).ravel()
    MU, PH = np.meshgrid(mu, ph, indexing="ij")
    W = np.outer(wm, wp).ravel()
    st = np.sqrt(1 - MU**2).ravel()
    d = np.stack([st * np.cos(PH.ravel()), st * np.sin(PH.ravel()), MU.ravel()], 1)
    lo = np.zeros(len(d))
    hi = np.full(len(d), R)
    face = np.full(len(d), -1)
    for i in range(3):
        di = d[:, i]
        with np.errstate(divide="ignore"):
            t = -x0[i] / di
        hi = np.where(di > 0, np.minimum(hi, t), hi)
        upd = (di < 0) & (t > lo)
        lo = np.where(upd, t, lo)
        face = np.where(upd, i, face)
        hi = np.where((di == 0) & (x0[i] >= 0), -1.0, hi)
    ok = (hi > lo) & (face >= 0)
    d, lo, hi, face, W = d[ok], lo[ok], hi[ok], face[ok], W[ok]
    rad = radial_vec(K, h, lo, 3) - radial_vec(K, h, hi, 3)
    n = np.eye(3)[face]
    om, g, l, m = (W * rad[:, i] for i in range(4))
    dn = np.sum(d * n, 1)
    G = g @ d
    M = np.einsum("k,ki,kj->ij", m, d, d)
    return np.array([om.sum(), *G, l.sum(), (l * dn * dn).sum(),
                     M[0, 0], M[0, 1], M[0, 2], M[1, 1], M[1, 2], M[2, 2]])


def rotation_3d(a, b, c):
    ca, sa_, cb, sb, cc, sc = (math.cos(a), math.sin(a), math.cos(b), math.sin(b),
                               math.cos(c), math.sin(c))
    rz = np.array([[ca, -sa_, 0], [sa_, ca, 0], [0, 0, 1]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rx = np.array([[1, 0, 0], [0, cc, -sc], [0, sc, cc]])
    return rz @ ry @ rx


def rot2(t):
    return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])


# ------------------------------------------------------------------------------------
# 1. radial primitives
# ------------------------------------------------------------------------------------
@settings(deadline=None, max_examples=200)
@given(kidx=st.integers(0, 2), kind=st.sampled_from("IJ"), k=st.integers(0, 3),
       u=st.floats(0.0, 1.0))
def test_primitives_against_quad(kidx, kind, k, u):
    K = KERNELS[kidx]
    S = K.support
    rho = u * S
    fn = K._f_np if kind == "I" else K._df_np
    scale = float(K._f_np(np.array(0.0), 3)) * S ** (k + 1)
    edges = [rho] + [kn for kn in KNOTS[K.name] if rho < kn]
    ref = sum(quad(lambda q: float(fn(np.array(q), 3)) * q**k, a, b, epsabs=1e-16 * scale,
                   epsrel=1e-12)[0] for a, b in zip(edges[:-1], edges[1:]))
    assert abs(sa.primitive(K, kind, k, rho) - ref) <= 1e-14 * scale


@pytest.mark.parametrize("K", KERNEL_PARAMS)
def test_primitive_identities(K):
    """J0 = -f (ties the exact tables to kernels.py), I_k(S) = 0, continuity at the knots,
    normalisation: 2 pi sigma2 I1(0) = 1, 4 pi sigma3 I2(0) = 1, J_k(0) = -k I_(k-1)(0)."""
    S = K.support
    q = np.linspace(0.0, S, 301)
    assert np.allclose(sa.primitive(K, "J", 0, q), -K._f_np(q, 3), rtol=0, atol=1e-13)
    for kind in "IJ":
        for k in range(4):
            assert abs(sa.primitive(K, kind, k, S)) == 0.0
            assert abs(sa.primitive(K, kind, k, S * (1 - 1e-12))) < 1e-10
            for kn in KNOTS[K.name][:-1]:
                left = sa.primitive(K, kind, k, np.nextafter(kn, 0.0))
                assert abs(left - sa.primitive(K, kind, k, kn)) < 1e-12
    assert 2 * math.pi * K.sigma(2) * sa.primitive(K, "I", 1, 0.0) == pytest.approx(1.0, abs=1e-14)
    assert 4 * math.pi * K.sigma(3) * sa.primitive(K, "I", 2, 0.0) == pytest.approx(1.0, abs=1e-14)
    for k in range(1, 4):  # integration by parts: int_0^S f' q^k = -k int_0^S f q^(k-1)
        assert sa.primitive(K, "J", k, 0.0) == pytest.approx(
            -k * sa.primitive(K, "I", k - 1, 0.0), abs=1e-12)


def test_primitives_match_sphera_cubic_forms():
    """SPHERA's A0, P and J0..J3 (note section 2.1) are right: we reproduce them."""
    K = CubicSpline()
    a2, a3 = 10 / (7 * math.pi), 1 / math.pi

    def sphera(name, r):
        s = 2 - r
        inner = r < 1
        return {
            "A0": a2 * (0.35 - (r**2 / 2 - 3 * r**4 / 8 + 0.15 * r**5)) if inner
            else a2 * (s**4 / 8 - s**5 / 20),
            "P": 0.25 - (r**3 / 3 - 0.3 * r**5 + r**6 / 8) if inner
            else 4 / 15 - (2 * r**3 / 3 - 3 * r**4 / 4 + 0.3 * r**5 - r**6 / 24),
            "J0": a3 * (-1 + 1.5 * r**2 - 0.75 * r**3 if inner else -0.25 * s**3),
            "J1": a3 * (-0.75 + r**3 - 0.5625 * r**4 if inner
                        else -1 + 1.5 * r**2 - r**3 + 0.1875 * r**4),
            "J2": a3 * (-0.7 + 0.75 * r**4 - 0.45 * r**5 if inner
                        else -0.8 + r**3 - 0.75 * r**4 + 0.15 * r**5),
            "J3": a3 * (-0.75 + 0.6 * r**5 - 0.375 * r**6 if inner
                        else -0.8 + 0.75 * r**4 - 0.6 * r**5 + 0.125 * r**6),
        }[name]

    ours = {"A0": lambda r: a2 * sa.primitive(K, "I", 1, r),
            "P": lambda r: sa.primitive(K, "I", 2, r),
            **{f"J{n}": (lambda r, n=n: a3 * sa.primitive(K, "J", n, r)) for n in range(4)}}
    for r in np.linspace(0, 1.999, 41):
        for name, fn in ours.items():
            assert fn(r) == pytest.approx(sphera(name, r), abs=2e-15), (name, r)


# ------------------------------------------------------------------------------------
# 2. single elements against brute force
# ------------------------------------------------------------------------------------
@settings(deadline=None, max_examples=24)
@given(kidx=st.integers(0, 2), zf=st.floats(0.005, 0.995), off=st.floats(-1.5, 1.2),
       length=st.one_of(st.floats(0.02, 1.0), st.floats(10.0, 30.0)),
       theta=st.floats(0.0, 2 * math.pi), h=st.floats(0.5, 2.0))
def test_segment_against_brute_force(kidx, zf, off, length, theta, h):
    K = KERNELS[kidx]
    R = K.support * h
    Q = rot2(theta)
    shift = np.array([0.3, -1.7])
    x0 = Q @ [0.0, zf * R] + shift
    a = Q @ [off * R, 0.0] + shift
    b = Q @ [(off + length) * R, 0.0] + shift
    n = Q @ [0.0, 1.0]
    ref = brute_segment(K, h, x0, a, b, n)
    got = sa.polyline_integrals(x0, [a], [b], [n], h, K, per_element=True)[0]
    scale = np.array([1, 1 / h, 1 / h, 1 / h**2, 1 / h**2, 1, 1, 1])
    assert np.all(np.abs(got - ref) <= TOL_ORDER8 * scale), np.abs(got - ref) / scale


@settings(deadline=None, max_examples=14)
@example(kidx=0, zf=0.03125, verts=[0.0, 0.0, 0.0, 1.0, 1.0, 0.0], size=0.3,
         angles=(1.3109720719380917, 0.5, 0.0))  # foot on a vertex, up to rounding
@given(kidx=st.integers(0, 2), zf=st.floats(0.01, 0.97),
       verts=st.lists(st.floats(-1.3, 1.3), min_size=6, max_size=6),
       size=st.sampled_from([0.3, 1.0, 4.0]),
       angles=st.tuples(*[st.floats(0.0, 2 * math.pi)] * 3))
def test_triangle_against_brute_force(kidx, zf, verts, size, angles):
    K = KERNELS[kidx]
    h = 0.7
    R = K.support * h
    P = size * R * np.array(verts).reshape(3, 2)
    e1, e2 = P[1] - P[0], P[2] - P[0]
    area = 0.5 * abs(e1[0] * e2[1] - e1[1] * e2[0])
    if area < 0.02 * (size * R) ** 2:
        return
    # the adaptive brute force loses ~1e-9 when the foot is within ~1e-9 R of an edge line
    # without being on it; that regime is covered by test_triangle_near_degenerate_foot
    for i in range(3):
        e = P[(i + 1) % 3] - P[i]
        d = abs(e[0] * P[i][1] - e[1] * P[i][0]) / np.linalg.norm(e)
        if 0.0 < d < 1e-4 * R:
            return
    Q = rotation_3d(*angles)
    shift = np.array([0.2, 0.5, -1.0])
    tri = np.column_stack([P, np.zeros(3)]) @ Q.T + shift
    x0 = Q @ [0.0, 0.0, zf * R] + shift
    n = Q @ [0.0, 0.0, 1.0]
    ref = brute_triangle(K, h, x0, tri, n)
    got = sa.mesh_integrals(x0, [tri], [n], h, K, per_element=True)[0]
    scale = np.array([1, 1 / h, 1 / h, 1 / h, 1 / h**2, 1 / h**2, 1, 1, 1, 1, 1, 1])
    assert np.all(np.abs(got - ref) <= TOL_ORDER8 * scale), np.abs(got - ref) / scale
    # and order 12 is near machine precision
    got12 = sa.mesh_integrals(x0, [tri], [n], h, K, per_element=True, order=12)[0]
    assert np.all(np.abs(got12 - ref) <= 1e-11 * scale), np.abs(got12 - ref) / scale


@pytest.mark.parametrize("K", KERNEL_PARAMS)
def test_triangle_near_degenerate_foot(K):
    """Foot on, or 1e-12 .. 1e-6 R away from, a vertex and an edge line (inside and outside):
    the integrals depend linearly on the offset (no lost slivers, no spurious layers), and
    the exactly degenerate case matches the brute force."""
    h = 0.7
    R = K.support * h
    x0 = np.array([0.0, 0.0, 0.3 * R])
    n = [0.0, 0.0, 1.0]
    for base, direction in (([0.0, 0.0], [1.0, 0.3]), ([0.0, 0.0], [-1.0, -0.2]),
                            ([0.0, -0.5], [0.0, 1.0])):
        def tri(off, base=base, direction=direction):
            P = 0.6 * R * np.array([[0.0, 0.0], [1.0, 0.1], [0.2, 1.0]])
            P = P + np.array(base) * R + off * np.array(direction) * R
            return np.column_stack([P, np.zeros(3)])
        v0 = sa.mesh_integrals(x0, [tri(0.0)], [n], h, K, per_element=True, order=12)[0]
        ref = brute_triangle(K, h, x0, tri(0.0), n)
        assert np.all(np.abs(v0 - ref) <= 1e-11 / np.array([1, h, h, h, h * h, h * h] + [1] * 6))
        slopes = []
        for off in (1e-12, 1e-9, 1e-6):
            v = sa.mesh_integrals(x0, [tri(off)], [n], h, K, per_element=True, order=12)[0]
            slopes.append((v - v0) / off)
        assert np.allclose(slopes[1], slopes[2], rtol=1e-4, atol=1e-6)
        tol0 = 2e-3 * np.abs(slopes[2]).max() + 1e-3  # roundoff / 1e-12
        assert np.allclose(slopes[0], slopes[2], rtol=0, atol=tol0)


# ------------------------------------------------------------------------------------
# 3. unions
# ------------------------------------------------------------------------------------
L_WALL = 40.0
CORNERS_2D = {
    # fluid inside the 90-degree corner {x > 0, y > 0}
    "concave": (np.array([[0.0, 0.0], [0.0, L_WALL]]), np.array([[L_WALL, 0.0], [0.0, 0.0]]),
                np.array([[0.0, 1.0], [1.0, 0.0]]),
                lambda X: (X[:, 0] > 0) & (X[:, 1] > 0)),
    # fluid outside the box corner {x < 0, y < 0} (270 degrees of fluid)
    "convex": (np.array([[-L_WALL, 0.0], [0.0, 0.0]]), np.array([[0.0, 0.0], [0.0, -L_WALL]]),
               np.array([[0.0, 1.0], [1.0, 0.0]]),
               lambda X: ~((X[:, 0] < 0) & (X[:, 1] < 0))),
}


def _solid_intervals_2d(kind, x0, R):
    """Explicit geometry: the solid part of the ray x0 + t d, t in [0, R), with the normal
    of the face through which it enters."""
    def concave(d):
        ts = [(x0[i] / -d[i], i) for i in range(2) if d[i] < 0]
        if not ts:
            return []
        t, i = min(ts)
        n = [1.0, 0.0] if i == 0 else [0.0, 1.0]
        return [(t, R, n)] if t < R else []

    def convex(d):  # solid {x < 0, y < 0}
        lo, hi, face = 0.0, R, None
        for i in range(2):
            if d[i] == 0.0:
                if x0[i] >= 0:
                    return []
                continue
            t = -x0[i] / d[i]
            if d[i] > 0:
                hi = min(hi, t)
            elif t > lo:
                lo, face = t, i
        if hi <= lo or face is None:
            return []
        return [(lo, hi, [1.0, 0.0] if face == 0 else [0.0, 1.0])]

    return concave if kind == "concave" else convex


@settings(deadline=None, max_examples=12)
@given(kidx=st.integers(0, 2), kind=st.sampled_from(["concave", "convex"]),
       u=st.floats(-1.0, 1.0), v=st.floats(0.02, 1.0), swap=st.booleans())
def test_corner_2d_against_explicit_region(kidx, kind, u, v, swap):
    """V' of the union (exits=True) is exactly support ∩ solid, each ray counted once."""
    K = KERNELS[kidx]
    h = 1.0
    R = K.support * h
    A, B, N, fluid = CORNERS_2D[kind]
    if kind == "concave":
        x0 = np.array([abs(u) * R + 0.02, v * R])
    else:  # anywhere in the fluid near the corner, also beside the faces
        x0 = np.array([u * R, v * R])
    if swap:
        x0 = x0[::-1].copy()
    assert fluid(x0[None])[0]
    pts = [math.atan2(-x0[1], -x0[0])]
    feet = ((-0.5 * math.pi if x0[1] > 0 else 0.5 * math.pi, x0[1]),
            (math.pi if x0[0] > 0 else 0.0, x0[0]))
    for foot, z in feet:
        for k in KNOTS[K.name]:
            if k * h > abs(z):
                g = math.acos(abs(z) / (k * h))
                pts += [(foot + s * g + math.pi) % (2 * math.pi) - math.pi for s in (-1, 1)]
    ref = brute_region_2d(K, h, x0, _solid_intervals_2d(kind, x0, R), pts)
    got = sa.polyline_integrals(x0, A, B, N, h, K, per_element=True).sum(0)
    assert np.all(np.abs(got - ref) <= TOL_ORDER8), np.abs(got - ref)
    first = sa.polyline_integrals(x0, A, B, N, h, K, exits=False, per_element=True).sum(0)
    if kind == "concave":  # nothing re-emerges: both definitions agree
        assert np.allclose(first, got, rtol=0, atol=1e-12)
    else:  # first-crossing V' also holds the fluid seen through the corner
        assert first[0] >= got[0] - 1e-12


def _square(o, u, v, n):
    o, u, v = (np.asarray(a, float) for a in (o, u, v))
    return [np.array([o, o + u, o + u + v]), np.array([o, o + u + v, o + v])], [n, n]


def _mesh(*parts):
    T, N = [], []
    for t, n in parts:
        T += t
        N += n
    return np.array(T), np.array(N, float)


L3 = 30.0
GEOMETRIES_3D = {
    "flat": (lambda X: X[:, 2] > 0,
             _mesh(_square([-L3, -L3, 0], [2 * L3, 0, 0], [0, 2 * L3, 0], [0, 0, 1]))),
    "concave": (lambda X: (X > 0).all(1),
                _mesh(_square([0, 0, 0], [L3, 0, 0], [0, L3, 0], [0, 0, 1]),
                      _square([0, 0, 0], [0, L3, 0], [0, 0, L3], [1, 0, 0]),
                      _square([0, 0, 0], [0, 0, L3], [L3, 0, 0], [0, 1, 0]))),
    "convex": (lambda X: ~(X < 0).all(1),
               _mesh(_square([0, 0, 0], [-L3, 0, 0], [0, -L3, 0], [0, 0, 1]),
                     _square([0, 0, 0], [0, -L3, 0], [0, 0, -L3], [1, 0, 0]),
                     _square([0, 0, 0], [0, 0, -L3], [-L3, 0, 0], [0, 1, 0]))),
}


@pytest.mark.parametrize("K", KERNEL_PARAMS)
def test_concave_box_corner_3d_against_faces(K):
    """Fluid inside a box corner: every ray leaves through exactly one face, so the union
    (6 triangles, each hidden-ray test active) equals the sum of the three faces'
    independent brute-force integrals."""
    h = 1.0
    R = K.support * h
    x0 = np.array([0.31, 0.55, 0.23]) * R
    T, N = GEOMETRIES_3D["concave"][1]
    got = sa.mesh_integrals(x0, T, N, h, K, per_element=True).sum(0)
    big = 4 * R
    faces = [(np.array([[0, 0, 0], [big, 0, 0], [0, big, 0]], float), [0, 0, 1]),
             (np.array([[0, 0, 0], [0, big, 0], [0, 0, big]], float), [1, 0, 0]),
             (np.array([[0, 0, 0], [0, 0, big], [big, 0, 0]], float), [0, 1, 0])]
    ref = sum(brute_triangle(K, h, x0, t, n, tol=1e-9) for t, n in faces)
    assert np.all(np.abs(got - ref) <= TOL_ORDER8), np.abs(got - ref)


@pytest.mark.parametrize("K", KERNEL_PARAMS)
def test_convex_box_corner_3d_against_explicit_region(K):
    """Fluid outside a box corner, particle beside a side face below the top face: with
    exits the union is support ∩ box (rays re-emerging through the top face are cut)."""
    h = 1.0
    R = K.support * h
    x0 = np.array([0.3, -0.5, -0.2]) * R
    T, N = GEOMETRIES_3D["convex"][1]
    got = sa.mesh_integrals(x0, T, N, h, K, per_element=True).sum(0)
    ref = brute_convex_octant(K, h, x0)
    err = np.abs(got - ref)
    assert np.all(np.delete(err, 5) <= 3e-6), err
    assert err[5] <= 3e-4, err
    first = sa.mesh_integrals(x0, T, N, h, K, exits=False)
    assert first.omega > got[0] + 1e-3  # the fluid seen through the corner


@pytest.mark.parametrize("K", KERNEL_PARAMS)
def test_splitting_elements_changes_nothing(K):
    """Collinear pieces of a segment and coplanar pieces of a triangle: the union gives the
    integrals of the whole (shared ends and edges neither hide rays nor count them twice)."""
    h = 1.0
    R = K.support * h
    x0 = np.array([0.2, 0.4 * R])
    whole = sa.polyline_integrals(x0, [[-R, 0]], [[R, 0]], [[0, 1]], h, K, per_element=True,
                                  order=12)
    parts = sa.polyline_integrals(x0, [[-R, 0], [0.1, 0], [0.7, 0]], [[0.1, 0], [0.7, 0], [R, 0]],
                                  [[0, 1]] * 3, h, K, per_element=True, order=12)
    assert np.allclose(parts.sum(0), whole[0], rtol=0, atol=1e-12)
    tri = np.array([[-R, -R, 0], [1.5 * R, -0.5 * R, 0], [0, 1.2 * R, 0]])
    c = np.array([0.3, 0.1, 0.0])
    sub = np.array([[tri[0], tri[1], c], [tri[1], tri[2], c], [tri[2], tri[0], c]])
    x3 = np.array([0.25, -0.3, 0.45 * R])
    w = sa.mesh_integrals(x3, [tri], [[0, 0, 1]], h, K, per_element=True, order=12)
    s = sa.mesh_integrals(x3, sub, [[0, 0, 1]] * 3, h, K, per_element=True, order=12)
    assert np.allclose(s.sum(0), w[0], rtol=0, atol=1e-11)


# ------------------------------------------------------------------------------------
# 4. kernel completeness on lattices
# ------------------------------------------------------------------------------------
# max |sum_j V_j W_ij + Omega - 1| over the lattice particles near the wall or corner,
# h/dx = 1.3, exits=True (measured: 2D flat 1.8e-2/9.6e-3/3.1e-2 for cubic/quintic/Wendland,
# concave 2.6e-2/1.7e-2/4.3e-2, convex 1.8e-2/9.3e-3/3.1e-2; 3D flat 1.7e-2/1.0e-2/3.1e-2,
# concave 3.1e-2/2.5e-2/4.7e-2, convex 1.2e-2/7.5e-3/2.7e-2). These are lattice-quadrature
# errors of the particle sum (Wendland C2 is already 1.0e-2 off in the bulk at h/dx = 1.3).
COMPLETENESS_TOL = {"cubic": 0.035, "quintic": 0.03, "wendland-c2": 0.05}


def _lattice(dim, dx, extent):
    n = int(math.ceil(extent / dx)) + 1
    g = (np.arange(-n, n) + 0.5) * dx
    return np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim)


def _completeness_errors(K, dim, h, dx, X, probes, walls, exits=True):
    errs = []
    for x in probes:
        r = np.linalg.norm(X - x, axis=1)
        s = np.sum(K.W(r, h, dim)) * dx**dim
        if dim == 2:
            w = sa.polyline_integrals(x, *walls, h, K, exits=exits, order=6)
        else:
            w = sa.mesh_integrals(x, *walls, h, K, exits=exits, order=6)
        errs.append(s + w.omega - 1.0)
    return np.array(errs)


@pytest.mark.parametrize("K", KERNEL_PARAMS)
@pytest.mark.parametrize("geom", ["flat", "concave", "convex"])
def test_completeness_2d(K, geom):
    h = 1.3
    dx = 1.0
    R = K.support * h
    if geom == "flat":
        walls = (np.array([[-L_WALL, 0.0]]), np.array([[L_WALL, 0.0]]), np.array([[0.0, 1.0]]))
        fluid = lambda X: X[:, 1] > 0  # noqa: E731
    else:
        A, B, N, fluid = CORNERS_2D[geom]
        walls = (A, B, N)
    X = _lattice(2, dx, R + 4.0)
    X = X[fluid(X)]
    probes = X[np.abs(X).max(1) <= 3.0]
    err = _completeness_errors(K, 2, h, dx, X, probes, walls)
    assert np.abs(err).max() <= COMPLETENESS_TOL[K.name], np.abs(err).max()


@pytest.mark.parametrize("K", KERNEL_PARAMS)
@pytest.mark.parametrize("geom", ["flat", "concave", "convex"])
def test_completeness_3d(K, geom):
    h = 1.3
    dx = 1.0
    R = K.support * h
    fluid, walls = GEOMETRIES_3D[geom]
    X = _lattice(3, dx, R + 2.5)
    X = X[fluid(X)]
    probes = X[np.abs(X).max(1) <= 2.0]
    err = _completeness_errors(K, 3, h, dx, X, probes, walls)
    assert np.abs(err).max() <= COMPLETENESS_TOL[K.name], np.abs(err).max()


@pytest.mark.parametrize("K", KERNEL_PARAMS)
def test_completeness_converges_at_convex_corner_only_with_exits(K):
    """Refining the lattice (h/dx 1.3 -> 5.2) drives the error to 0 when V' stops where the
    ray re-emerges from the solid (exits=True); cut only at the first crossing, V' keeps the
    fluid seen through the corner and the error tends to that volume's kernel mass."""
    h = 1.0
    R = K.support * h
    A, B, N, fluid = CORNERS_2D["convex"]
    out = {}
    for hdx in (1.3, 5.2):
        dx = h / hdx
        X = _lattice(2, dx, R + 1.5)
        X = X[fluid(X)]
        probes = X[np.abs(X).max(1) <= 1.0]
        for exits in (True, False):
            out[hdx, exits] = np.abs(
                _completeness_errors(K, 2, h, dx, X, probes, (A, B, N), exits)).max()
    assert out[5.2, True] < out[1.3, True] / 8
    assert out[5.2, True] < 2e-3
    assert out[5.2, False] > 0.05


# ------------------------------------------------------------------------------------
# 5. infinite flat wall: exact identities and limits
# ------------------------------------------------------------------------------------
def _flat_wall_3d(K, h, zeta, order=8):
    T, N = GEOMETRIES_3D["flat"][1]
    return sa.mesh_integrals([0.3, -0.2, zeta], T, N, h, K, order=order)


def _flat_wall_2d(K, h, zeta, order=8):
    return sa.segment_integrals([0.3, zeta], [-L_WALL, 0], [L_WALL, 0], [0, 1], h, K, order=order)


@settings(deadline=None, max_examples=30)
@given(kidx=st.integers(0, 2), zf=st.floats(0.0, 1.0), dim=st.sampled_from([2, 3]))
@example(kidx=1, zf=0.10546875, dim=2)  # needs the knots as quad points in the reference
def test_flat_wall_identities(kidx, zf, dim):
    """G = (n.G) n with n.G = int over the wall plane of W (Gauss) > 0: G points into the
    fluid; Omega = int_zeta^R (n.G)(z) dz; M_tt = -Omega and M_nn = -zeta n.G - Omega
    (integration by parts), M_tn = 0; 3D: L = -2 pi int_zeta^R W(z) dz."""
    K = KERNELS[kidx]
    h = 1.0
    R = K.support * h
    zeta = zf * R

    def plane_W(z):  # int over the wall plane at distance z of W
        if z >= R:
            return 0.0
        if dim == 2:
            smax = math.sqrt(R * R - z * z)
            kinks = [math.sqrt((k * h) ** 2 - z * z) for k in KNOTS[K.name][:-1] if k * h > z]
            return 2 * quad(lambda s: float(K.W(math.hypot(z, s), h, 2)), 0, smax,
                            points=kinks or None, epsabs=1e-14, limit=200)[0]
        return 2 * math.pi * quad(lambda r: float(K.W(r, h, 3)) * r, z, R,
                                  points=[k * h for k in KNOTS[K.name]], epsabs=1e-14)[0]

    w = _flat_wall_2d(K, h, zeta) if dim == 2 else _flat_wall_3d(K, h, zeta)
    S = plane_W(zeta)
    tol = 1e-8
    assert np.all(np.abs(w.grad[:-1]) <= tol)
    assert w.grad[-1] == pytest.approx(S, abs=tol)
    if zeta < R:
        assert w.grad[-1] > 0.0
    om = quad(plane_W, zeta, R, points=[k * h for k in KNOTS[K.name]], epsabs=1e-12, limit=200)[0]
    assert w.omega == pytest.approx(om, abs=1e-8)
    M = w.moment
    for t in range(dim - 1):
        assert M[t, t] == pytest.approx(-w.omega, abs=tol)
        assert abs(M[t, -1]) <= tol
    assert M[-1, -1] == pytest.approx(-zeta * w.grad[-1] - w.omega, abs=tol)
    assert w.lap <= w.lap_n <= 0.0
    if dim == 3:
        lap = -2 * math.pi * quad(lambda z: float(K.W(z, h, 3)), zeta, R,
                                  points=[k * h for k in KNOTS[K.name]], epsabs=1e-14)[0]
        assert w.lap == pytest.approx(lap, abs=1e-8)


@pytest.mark.parametrize("K", KERNEL_PARAMS)
@pytest.mark.parametrize("dim", [2, 3])
def test_flat_wall_limits(K, dim):
    """Omega(0) = 1/2, M(0) = -I/2, L(0) = half the full-space value; everything 0 for
    zeta >= R and behind the wall; continuity as zeta -> 0+ and zeta -> R-."""
    h = 0.8
    R = K.support * h
    wall = _flat_wall_2d if dim == 2 else _flat_wall_3d
    w0 = wall(K, h, 0.0)
    assert w0.omega == pytest.approx(0.5, abs=1e-13)
    assert np.allclose(w0.moment, -0.5 * np.eye(dim), rtol=0, atol=1e-12)
    f0 = float(K._f_np(np.array(0.0), dim))
    if dim == 2:  # L = pi sigma2/h^2 J0(0) = -pi sigma2 f(0)/h^2, L_n = L/2
        assert w0.lap == pytest.approx(-math.pi * K.sigma(2) * f0 / h**2, rel=1e-12)
    else:
        assert w0.lap == pytest.approx(2 * math.pi * K.sigma(3) / h**2
                                       * sa.primitive(K, "J", 1, 0.0), rel=1e-12)
    assert w0.lap_n == pytest.approx(w0.lap / dim, rel=1e-12)
    assert wall(K, h, 1e-9 * h).omega == pytest.approx(0.5, abs=1e-8)
    for z in (R, 1.5 * R, -0.1 * h, -0.9 * R):
        w = wall(K, h, z)
        assert w.omega == 0.0 and not np.any(w.grad) and w.lap == 0.0 and not np.any(w.moment)
    assert abs(wall(K, h, R * (1 - 1e-6)).omega) < 1e-14  # roundoff of the polynomials


def test_sphera_infinite_wall_table_2d():
    """SPHERA's BoundIntegralTab2D check values (note section 2.4), cubic spline:
    (delta: h S, Omega, h^2 K1, h^2 Kn, h^2 Kt) with S = n.G, K1 = -L, Kn = -L_n."""
    K = CubicSpline()
    h = 1.0
    rows = {0.001: (0.6821, 0.4993, 1.4266, 0.7143, 0.7124),
            0.501: (0.4832, 0.1937, 0.5872, 0.4319, 0.1553),
            1.001: (0.1581, 0.0373, 0.1304, 0.1121, 0.0183)}
    for delta, ref in rows.items():
        w = _flat_wall_2d(K, h, delta * h)
        got = (h * w.grad[1], w.omega, -h * h * w.lap, -h * h * w.lap_n,
               -h * h * (w.lap - w.lap_n))
        assert np.allclose(got, ref, rtol=0, atol=1.5e-4), (delta, got)


# ------------------------------------------------------------------------------------
# 6. numba API
# ------------------------------------------------------------------------------------
@numba.njit
def _loop_2d(xs, h, kid, A, B, N, elems, exits, order, out):
    for i in range(xs.shape[0]):
        om = 0.0
        for k in range(elems.shape[0]):
            om += sa.sa_segment_2d(xs[i, 0], xs[i, 1], h, kid, A, B, N, elems, k, exits,
                                   order)[0]
        out[i] = om


@numba.njit
def _loop_3d(xs, h, kid, T, N, elems, exits, order, out):
    for i in range(xs.shape[0]):
        om = 0.0
        for k in range(elems.shape[0]):
            om += sa.sa_triangle_3d(xs[i, 0], xs[i, 1], xs[i, 2], h, kid, T, N, elems, k,
                                    exits, order)[0]
        out[i] = om


def test_numba_per_particle_loops():
    K = QuinticSpline()
    kid = sa.kernel_id(K)
    A, B, N, _ = CORNERS_2D["convex"]
    xs = np.array([[0.5, -0.4], [0.3, 0.2], [-1.0, 0.7]])
    out = np.zeros(3)
    _loop_2d(xs, 1.0, kid, A, B, N, np.arange(2, dtype=np.int64), True, 6, out)
    ref = [sa.polyline_integrals(x, A, B, N, 1.0, K, order=6).omega for x in xs]
    assert np.allclose(out, ref, rtol=0, atol=1e-15)
    T, N3 = GEOMETRIES_3D["convex"][1]
    xs3 = np.array([[0.5, -0.4, -0.2], [0.3, 0.2, 0.1], [-1.0, 0.7, -0.3]])
    out3 = np.zeros(3)
    _loop_3d(xs3, 1.0, kid, T, N3, np.arange(T.shape[0], dtype=np.int64), True, 6, out3)
    ref3 = [sa.mesh_integrals(x, T, N3, 1.0, K, order=6).omega for x in xs3]
    assert np.allclose(out3, ref3, rtol=0, atol=1e-15)


def test_api_errors_and_helpers():
    assert sa.kernel_id("cubic") == 0 and sa.kernel_id(WendlandC2()) == 2
    assert sa.kernel_id(QuinticSpline) == 1
    with pytest.raises(ValueError):
        sa.kernel_id("gaussian")
    with pytest.raises(TypeError):
        sa.kernel_id(3)
    with pytest.raises(ValueError):
        sa.primitive("cubic", "K", 1, 0.5)
    with pytest.raises(ValueError):
        sa.segment_integrals([0, 1], [0, 0], [1, 0], [1, 1], 1.0, "cubic")
    with pytest.raises(ValueError):
        sa.triangle_integrals([0, 0, 1], [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0, 1, 0], 1.0,
                              "cubic")
    a, b, n = sa.polyline_elements([[0, 0], [1, 0], [1, 1]])
    assert np.allclose(n, [[0, 1], [-1, 0]])
    assert np.allclose(a, [[0, 0], [1, 0]]) and np.allclose(b, [[1, 0], [1, 1]])
    row = sa.polyline_integrals([0.2, 0.5], a, b, n, 1.0, "cubic", per_element=True)
    assert row.shape == (2, len(sa.ROW_2D))
