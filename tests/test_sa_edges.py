"""3D SA walls near open edges and corners: the ownership pruning of _relevant_3d.

sa_elements_3d leaves untraced the elements that cannot change which rays a triangle owns
(sphkit.boundaries.sa_3d_geometry._relevant_3d); sa_elements_3d_traced traces every
element that reaches the triangle's cone (the full quadrature of earlier versions). Both
must give the same integrals, element by element, at random positions near open edges,
convex and concave edges and corners, thin plates seen from both sides and the flushing-3d
outlet opening; the pruned one must trace fewer elements there.
"""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.boundaries.sa_3d import sa_elements_3d, sa_elements_3d_traced
from sphkit.boundaries.sa_3d_geometry import _relevant_3d
from sphkit.boundaries.sa_integrals import kernel_id
from sphkit.boundaries.wall_geometry import load_file
from sphkit.kernels import kernel_from_name

H = 0.0125
# agreement in units (1, 1/h, 1/h^2, 1/h^2, 1) of (Omega, G, L, L_n, M): the quadrature is
# accurate to ~1e-12 (sa_integrals); a ray given to the wrong element errs by >> 1e-6
TOL = 1e-10
SCALE = np.array([1.0] + [1.0 / H] * 3 + [1.0 / H**2] * 2 + [1.0] * 6)


def _rect(o, u, v):
    """Two triangles of the rectangle o, o+u, o+u+v, o+v (normal u x v)."""
    o, u, v = (np.asarray(a, float) for a in (o, u, v))
    return [[o, o + u, o + u + v], [o, o + u + v, o + v]]


def _mesh(rects):
    T = np.array([t for r in rects for t in _rect(*r)])
    g = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    return T, g / np.linalg.norm(g, axis=1)[:, None]


def _geometries():
    L = 0.1
    yield "open step", _mesh([((-L, 0, 0), (2 * L, 0, 0), (0, L, 0)),        # floor z = 0
                              ((L, 0, 0), (0, 0, 0.03), (0, L, 0)),           # riser x = L, open top
                              ((-L, 0, 0), (0, L, 0), (0, 0, 0.06))])         # left wall, open top
    yield "slot with open ends", _mesh([((0, 0, 0), (0.2, 0, 0), (0, 0.03, 0)),      # floor
                                        ((0, 0.03, 0), (0.2, 0, 0), (0, 0, 0.05)),   # side y = 0.03
                                        ((0, 0, 0), (0, 0, 0.05), (0.2, 0, 0))])     # side y = 0
    yield "convex box corner", _mesh([((0, 0, 0), (-L, 0, 0), (0, -L, 0)),    # solid x, y, z < 0
                                      ((0, 0, 0), (0, -L, 0), (0, 0, -L)),
                                      ((0, 0, 0), (0, 0, -L), (-L, 0, 0))])
    yield "thin plate", _mesh([((0, 0, 0), (0.05, 0, 0), (0, 0.05, 0)),       # both faces of an
                               ((0, 0, 0), (0, 0.05, 0), (0.05, 0, 0))])      # open square plate
    g = load_file("data/scenes/flushing-3d-walls.obj", 3, allow_open=True)
    yield "flushing-3d opening", (np.ascontiguousarray(g.T), np.ascontiguousarray(g.N))


def _points(name, T, rng, n):
    R = 2.0 * H
    if name == "flushing-3d opening":            # reservoir side and outlet duct, both edges
        res = np.c_[rng.uniform(0.41 - R, 0.4099, n), rng.uniform(5e-4, 0.0295, n), rng.uniform(0.075, 0.225, n)]
        duct = np.c_[rng.uniform(0.4101, 0.41 + R, n), rng.uniform(5e-4, 0.0295, n), rng.uniform(0.09, 0.21, n)]
        return np.r_[res, duct]
    if name == "thin plate":                     # above and below, around the open edges
        return np.c_[rng.uniform(-R, 0.05 + R, (n, 2)), rng.choice([-1.0, 1.0], n) * rng.uniform(0.02 * H, R, n)]
    lo, hi = T.reshape(-1, 3).min(0) - R, T.reshape(-1, 3).max(0) + R
    return rng.uniform(lo, hi, (n, 3))


@pytest.mark.parametrize("kname", ["wendland-c2", "cubic"])
def test_pruned_ownership_matches_traced_quadrature(kname):
    """Per element and summed, at random positions (about half within R of an edge or
    corner): the pruned quadrature equals the traced one to TOL (measured with wendland-c2
    at 1263 flushing-3d points: 1.2e-12)."""
    kid = kernel_id(kernel_from_name(kname))
    rng = np.random.default_rng(20)
    for name, (T, N) in _geometries():
        X = _points(name, T, rng, 40)
        elems = np.arange(len(T), dtype=np.int64)
        for x in X:
            a = np.zeros((len(T), 12))
            b = np.zeros((len(T), 12))
            sa_elements_3d(*x, H, kid, T, N, elems, True, 8, a)
            sa_elements_3d_traced(*x, H, kid, T, N, elems, True, 8, b)
            err = np.abs(a - b) / SCALE
            assert np.isfinite(a).all() and err.max() < TOL, (name, x, err.max(axis=0))


def test_pruning_traces_fewer_elements_at_the_flushing_opening():
    """At the flushing-3d opening the pruning removes most traced pairs (measured: about
    two thirds), and never adds one."""
    g = load_file("data/scenes/flushing-3d-walls.obj", 3, allow_open=True)
    T, N = np.ascontiguousarray(g.T), np.ascontiguousarray(g.N)
    R = 2.0 * H
    elems = np.arange(len(T), dtype=np.int64)
    rel, pts = np.empty(len(T), dtype=np.int64), np.empty((7, 3))
    pruned = traced = 0
    for x in _points("flushing-3d opening", T, np.random.default_rng(5), 100):
        for e in range(len(T)):
            z = float(np.dot(x - T[e, 0], N[e]))
            if not 0.0 <= z < R:
                continue
            p = _relevant_3d(*x, H, T, N, elems, e, z, True, R, rel, pts, True)
            t = _relevant_3d(*x, H, T, N, elems, e, z, True, R, rel, pts, False)
            assert p <= t
            pruned += p
            traced += t
    assert traced > 0 and pruned < 0.5 * traced


def test_an_exit_behind_the_triangle_keeps_the_tracing():
    """A plate whose back faces x0, behind a front-facing wall within R, ends the solid
    interval of that wall's rays: the element in front of it stays traced, and the
    integrals still agree with the traced quadrature."""
    T, N = _mesh([((0, 0, 0), (0.1, 0, 0), (0, 0.1, 0)),            # floor z = 0, normal +z
                  ((0, 0, -0.01), (0, 0.1, 0), (0.1, 0, 0))])       # plate below, normal -z
    kid = kernel_id(kernel_from_name("wendland-c2"))
    elems = np.arange(len(T), dtype=np.int64)
    x = np.array([0.05, 0.05, 0.004])
    rel, pts = np.empty(len(T), dtype=np.int64), np.empty((7, 3))
    assert _relevant_3d(*x, H, T, N, elems, 0, 0.004, True, 2 * H, rel, pts, True) > 0
    a = np.zeros((len(T), 12))
    b = np.zeros((len(T), 12))
    sa_elements_3d(*x, H, kid, T, N, elems, True, 8, a)
    sa_elements_3d_traced(*x, H, kid, T, N, elems, True, 8, b)
    assert (np.abs(a - b) / SCALE).max() < TOL
    assert a[2:].sum() == 0.0 and a[:2, 0].sum() > 0.0     # the plate owns nothing
