"""Periodic axes: neighbour search, generated pair loops, solver, walls and scene keys.

NumPy twins: a dense minimum-image distance matrix (PeriodicBox.min_image) for the
neighbour search, dense minimum-image pair sums for the rates.
"""
from __future__ import annotations

import copy

import numba
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sphkit.loops import fused
from sphkit.neighbours import AllPairs, CellList
from sphkit.periodic import PeriodicBox
from sphkit.plan import assemble
from sphkit.scene import SceneError, scene_from_dict
from sphkit.solver import Simulation

from scenes import liquid_box

JIT = not numba.config.DISABLE_JIT
N_MAX = 300 if JIT else 40
SETTINGS = settings(deadline=None, max_examples=60 if JIT else 10,
                    suppress_health_check=[HealthCheck.too_slow])


def dense_pairs(x, radius, box):
    """Twin: minimum-image squared distances, summed over d ascending from 0.0."""
    n, dim = x.shape
    diff = box.min_image(x[:, None, :] - x[None, :, :])
    d2 = np.zeros((n, n))
    for d in range(dim):
        d2 = d2 + diff[..., d] * diff[..., d]
    mask = d2 < radius * radius
    np.fill_diagonal(mask, False)
    i, j = np.nonzero(mask)
    return set(zip(i.tolist(), j.tolist()))


@st.composite
def periodic_clouds(draw):
    """(x, radius, box): points in a box with random periodic axes, some on its faces."""
    dim = draw(st.integers(1, 3))
    periodic = tuple(draw(st.lists(st.booleans(), min_size=dim, max_size=dim)))
    if not any(periodic):
        periodic = (True,) + periodic[1:]
    lower = np.array(draw(st.lists(st.sampled_from([0.0, -1.0, 3.7, -250.0]), min_size=dim, max_size=dim)))
    scale = draw(st.sampled_from([1e-3, 1.0, 37.0]))
    length = scale * np.array(draw(st.lists(st.sampled_from([1.0, 0.3, 2.5]), min_size=dim, max_size=dim)))
    box = PeriodicBox(lower=tuple(lower), upper=tuple(lower + length), periodic=periodic)
    n = draw(st.integers(0, N_MAX))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["uniform", "faces", "lattice"]))
    if kind == "lattice":                       # a lattice filling the box (cell centres)
        side = max(2, int(round(max(n, 8) ** (1.0 / dim))))
        k = rng.integers(0, side, size=(n, dim))
        x = lower + (k + 0.5) / side * length
    else:
        x = lower + rng.random((n, dim)) * length
        if kind == "faces" and n:               # exactly on the lower face, just below upper
            on = rng.random((n, dim)) < 0.2
            x = np.where(on, lower, x)
            top = rng.random((n, dim)) < 0.1
            x = np.where(top, np.nextafter(lower + length, -np.inf), x)
    # periodic axes need period >= 2 radius; non-periodic ones take any radius
    shortest = min(box.period[d] for d in range(dim) if periodic[d])
    radius = shortest * draw(st.sampled_from([0.5, 0.49, 0.3, 0.1, 0.03]))
    return x, radius, box


@SETTINGS
@given(periodic_clouds())
def test_periodic_cell_list_equals_all_pairs_and_twin(cloud):
    x, radius, box = cloud
    got = CellList(box=box).build(x, radius)
    ref = AllPairs(box=box).build(x, radius)
    np.testing.assert_array_equal(got.offsets, ref.offsets)
    np.testing.assert_array_equal(got.index, ref.index)
    assert ref.pairs() == dense_pairs(x, radius, box)
    for i in range(len(ref)):                   # sorted rows, no self
        row = ref.neighbours(i)
        assert np.all(np.diff(row) > 0) and i not in row


def test_pairs_across_the_seam_are_found_once():
    box = PeriodicBox(lower=(0.0, 0.0), upper=(1.0, 1.0), periodic=(True, False))
    x = np.array([[0.02, 0.5], [0.97, 0.5], [0.5, 0.5], [0.02, 0.99], [0.02, 0.01]])
    nl = CellList(box=box).build(x, 0.1)
    assert nl.pairs() == {(0, 1), (1, 0)}       # through x, never through y
    assert CellList(box=box).build(x, 0.5).n_pairs == AllPairs(box=box).build(x, 0.5).n_pairs


@pytest.mark.parametrize("cells", [1, 2, 3, 4, 7])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_periodic_grids_of_few_cells(cells, dim):
    """Grids with 1, 2, 3 cells along the periodic axes (the stencil must not visit a
    cell twice) and more (the wrapped end cells)."""
    rng = np.random.default_rng(cells + 10 * dim)
    box = PeriodicBox(lower=(0.0,) * dim, upper=(1.0,) * dim, periodic=(True,) * dim)
    radius = min(0.5, 1.0 / cells / (1 + 2e-5))
    x = rng.random((120, dim))
    ref = AllPairs(box=box).build(x, radius)
    got = CellList(box=box).build(x, radius)
    np.testing.assert_array_equal(got.offsets, ref.offsets)
    np.testing.assert_array_equal(got.index, ref.index)
    assert ref.pairs() == dense_pairs(x, radius, box)


def test_no_periodic_axis_is_the_plain_search():
    rng = np.random.default_rng(3)
    x = rng.random((200, 2))
    box = PeriodicBox(lower=(0.0, 0.0), upper=(1.0, 1.0), periodic=(False, False))
    a, b = CellList(box=box).build(x, 0.1), CellList().build(x, 0.1)
    np.testing.assert_array_equal(a.index, b.index)


def test_period_shorter_than_two_radii_raises():
    box = PeriodicBox(lower=(0.0,), upper=(1.0,), periodic=(True,))
    x = np.array([[0.1], [0.6]])
    for search in (CellList(box=box), AllPairs(box=box)):
        with pytest.raises(ValueError, match="shorter than 2 x the search radius"):
            search.build(x, 0.51)


def test_positions_outside_the_periodic_box_raise():
    box = PeriodicBox(lower=(0.0, 0.0), upper=(1.0, 1.0), periodic=(True, False))
    x = np.array([[0.1, 0.5], [1.2, 0.5]])
    with pytest.raises(ValueError, match="wrap them first"):
        CellList(box=box).build(x, 0.2)
    CellList(box=box).build(np.array([[0.1, 5.0], [0.9, -3.0]]), 0.2)   # y is free


def test_wrap_and_min_image_twin():
    box = PeriodicBox(lower=(-1.0, 0.0), upper=(1.0, 1.0), periodic=(True, False))
    x = np.array([[1.0, 0.5], [-1.5, 2.0], [3.25, -0.5], [-1e-17 - 1.0, 0.0]])
    box.wrap(x)
    assert np.all((x[:, 0] >= -1.0) & (x[:, 0] < 1.0))
    np.testing.assert_allclose(x[:3, 0], [-1.0, 0.5, -0.75])
    np.testing.assert_array_equal(x[:, 1], [0.5, 2.0, -0.5, 0.0])
    d = box.min_image(np.array([[1.9, 0.9], [-1.2, -0.9], [0.3, 0.0]]))
    np.testing.assert_allclose(d, [[-0.1, 0.9], [0.8, -0.9], [0.3, 0.0]])


# -- scenes ---------------------------------------------------------------------------------
def periodic_box(*, n=8, dx=0.1, periodic=(True, True), viscosity=0.0, alpha=0.0, gravity=None):
    """A box of n x n liquid particles filling a domain of side n dx."""
    raw = liquid_box(n=n, dx=dx, viscosity=viscosity, alpha=alpha, gravity=gravity)
    side = n * dx
    raw["domain"] = {"lower": [0.0, 0.0], "upper": [side, side], "periodic": list(periodic)}
    return raw


def channel(*, nx=8, ny=8, dx=0.1, viscosity=1.0, velocity=None):
    """Periodic in x, plates at y = 0 and y = ny dx."""
    raw = liquid_box(n=ny, dx=dx, viscosity=viscosity)
    lx, ly = nx * dx, ny * dx
    raw["domain"] = {"lower": [0.0, -ly], "upper": [lx, 2 * ly], "periodic": [True, False]}
    raw["phases"]["water"]["regions"] = [{"shape": "box", "lower": [0.0, 0.0], "upper": [lx, ly]}]
    raw["walls"] = {"model": "dummy-particles", "lower": [0.0, 0.0], "upper": [lx, ly], "open_top": False}
    if velocity:
        raw["walls"]["velocity"] = velocity
    return raw


def _twin(sim):
    """Dense minimum-image twin of continuity, pressure gradient and laminar viscosity."""
    F, s, k = sim.F, sim.scene, sim.plan.kernel
    dx = sim.box.min_image(F.x[:, None, :] - F.x[None, :, :])
    r = np.sqrt((dx**2).sum(-1))
    mask = (r > 0) & (r < k.support * s.h)
    rr = np.where(mask, r, 1.0)
    dW = np.where(mask, k.dWdr(rr, s.h, s.dimension), 0.0)
    grad = dW[..., None] * dx / rr[..., None]
    m, rho, p, v = F.m, F.rho, F.p, F.v
    vij = v[:, None, :] - v[None, :, :]
    drho = (m[None, :] * (vij * grad).sum(-1)).sum(1)
    pp = p[:, None] / rho[:, None] ** 2 + p[None, :] / rho[None, :] ** 2
    dv = -(m[None, :, None] * pp[..., None] * grad).sum(1)
    if len(F.mu):
        mu = F.mu[0]
        f = m[None, :] * 2 * mu / (rho[:, None] * rho[None, :]) * dW * rr / (rr**2 + 0.01 * s.h**2)
        dv += (f[..., None] * vij).sum(1)
    return drho, dv


@settings(deadline=None, max_examples=4)
@given(seed=st.integers(0, 2**31 - 1))
def test_periodic_rates_equal_minimum_image_twin(seed):
    sim = Simulation(scene_from_dict(periodic_box(viscosity=2.0)))
    rng = np.random.default_rng(seed)
    n = sim.n_fluid
    sim.F.x[:] += rng.uniform(-0.3, 0.3, size=sim.F.x.shape) * 0.1
    sim.wrap_positions()
    sim.F.v[:] = rng.normal(size=sim.F.v.shape)
    sim.F.rho[:] *= 1.0 + rng.uniform(-0.02, 0.02, size=n)
    sim.evaluate()
    drho, dv = _twin(sim)
    np.testing.assert_allclose(sim.R.drho, drho, rtol=0, atol=1e-11 * np.abs(drho).max())
    np.testing.assert_allclose(sim.R.dv, dv, rtol=0, atol=1e-11 * np.abs(dv).max())


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_uniform_lattice_in_periodic_box_has_equal_kernel_sums(dim):
    """Every particle of a lattice filling a fully periodic box sees the same neighbourhood:
    the same kernel sum sum_j V_j W_ij, and zero rates (also through the generated loops)."""
    n = {1: 16, 2: 9, 3: 7}[dim]
    raw = liquid_box(dim=dim, n=n, dx=0.1)
    raw["domain"] = {"lower": [0.0] * dim, "upper": [n * 0.1] * dim, "periodic": [True] * dim}
    raw["phases"]["water"]["velocity"] = [0.3] + [0.0] * (dim - 1)   # uniform drift
    sim = Simulation(scene_from_dict(raw))
    s, k, F = sim.scene, sim.plan.kernel, sim.F
    nl = sim.search.build(F.x, sim.plan.support_radius)
    rows = np.repeat(np.arange(sim.n), nl.counts())
    r = np.linalg.norm(sim.box.min_image(F.x[rows] - F.x[nl.index]), axis=1)
    sums = np.bincount(rows, weights=F.m[nl.index] / F.rho[nl.index] * k.W(r, s.h, dim), minlength=sim.n)
    sums += F.m / F.rho * k.W(np.zeros(1), s.h, dim)[0]
    np.testing.assert_allclose(sums, sums[0], rtol=1e-12)
    assert 0.97 < sums[0] < 1.03
    assert np.all(nl.counts() == nl.counts()[0])
    sim.evaluate()
    assert np.abs(sim.R.drho).max() < 1e-9 and np.abs(sim.R.dv).max() < 1e-9


def test_momentum_is_conserved_across_the_seam():
    """Pressure and viscous forces are pairwise antisymmetric through the seam too: the
    rates sum to zero and 40 steps of a drifting, perturbed box keep the total momentum
    while particles wrap around."""
    raw = periodic_box(viscosity=0.5, alpha=0.5)
    raw["phases"]["water"]["velocity"] = [3.0, -2.0]
    sim = Simulation(scene_from_dict(raw))
    rng = np.random.default_rng(5)
    sim.F.v[:] += rng.normal(size=sim.F.v.shape) * 0.5
    sim.F.rho[:] *= 1.0 + rng.uniform(-0.01, 0.01, size=sim.n)
    m = sim.F.m
    p0 = (m[:, None] * sim.F.v).sum(0)
    sim.evaluate()
    total = (m[:, None] * sim.R.dv).sum(0)
    assert np.all(np.abs(total) <= 1e-13 * (m[:, None] * np.abs(sim.R.dv)).sum(0))
    x0 = sim.F.x.copy()
    for _ in range(40):
        sim.step()
        sim.check()
    crossed = np.abs(sim.F.x - x0).max(axis=0)
    assert np.all(crossed > 0.5)               # some particles wrapped along x and y
    assert np.all((sim.F.x >= 0.0) & (sim.F.x < 0.8))
    p1 = (m[:, None] * sim.F.v).sum(0)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-12 * (m[:, None] * np.abs(sim.F.v)).sum())


def test_verlet_list_is_not_rebuilt_by_a_seam_crossing():
    sim = Simulation(scene_from_dict(periodic_box()))
    sim.F.x[0, 0] = 0.002                      # particle 0 next to the seam ...
    sim.evaluate()
    builds = sim.diag.builds
    sim.F.x[0, 0] = 0.798                      # ... steps 0.004 m across it
    sim.evaluate()
    assert sim.diag.builds == builds
    sim.F.x[0, 0] = 0.5                        # a real jump does rebuild
    sim.evaluate()
    assert sim.diag.builds == builds + 1


def test_non_periodic_scenes_generate_the_same_loops():
    sim = Simulation(scene_from_dict(liquid_box(viscosity=1.0, walls=True)))
    args = dict(dim=2, kernel_bodies=sim.plan.kernel.bodies(2), n_phases=2)
    plain = fused.generate(sim.plan.stages, **args)
    assert plain == fused.generate(sim.plan.stages, **args, period=np.zeros(2))
    assert "min_image" not in plain and sim.box is None
    wrapped = fused.generate(sim.plan.stages, **args, period=np.array([0.8, 0.0]))
    assert "min_image" in wrapped and "0.8)" in wrapped


def test_plan_reports_periodic_axes():
    plan = assemble(scene_from_dict(channel()))
    assert "Periodic along x (period 0.8 m)" in str(plan)
    assert plan.to_dict()["periodic"] == [True, False]
    assert "periodic" not in assemble(scene_from_dict(liquid_box())).to_dict()


# -- walls ----------------------------------------------------------------------------------
def test_channel_walls_span_the_period_and_have_no_layers_along_it():
    sim = Simulation(scene_from_dict(channel(velocity={"y_upper": [0.5, 0.0]})))
    lo, hi = sim.ranges[1]
    xw, vw = sim.F.x[lo:hi], sim.F.v[lo:hi]
    layers = sim.plan.boundary.layers
    assert len(xw) == 2 * layers * 8
    np.testing.assert_allclose(np.unique(xw[:, 0]), 0.05 + 0.1 * np.arange(8))
    assert np.all((xw[:, 1] < 0.0) | (xw[:, 1] > 0.8))
    np.testing.assert_array_equal(vw[xw[:, 1] > 0.8], [[0.5, 0.0]] * (layers * 8))
    np.testing.assert_array_equal(vw[xw[:, 1] < 0.0], 0.0)
    sim.evaluate()                              # the fluid rows see a uniform wall
    dv = sim.R.dv[:sim.n_fluid].reshape(8, 8, 2)   # (x, y) lattice order
    np.testing.assert_allclose(dv, dv[:1].repeat(8, axis=0), atol=1e-12 * np.abs(dv).max())


def test_moving_wall_enters_the_no_slip_velocity():
    """Adami's extrapolation vw = 2 v_w - sum_f v_f W / sum_f W with the side's velocity."""
    sim = Simulation(scene_from_dict(channel(velocity={"y_upper": [0.5, 0.0]})))
    sim.evaluate()
    lo, hi = sim.ranges[1]
    top = sim.F.x[lo:hi, 1] > 0.8
    reached = sim.R.sw[lo:hi] > 0
    vw = sim.F.vw[lo:hi]
    np.testing.assert_allclose(vw[top & reached], [[1.0, 0.0]] * int((top & reached).sum()))
    np.testing.assert_allclose(vw[~top & reached], 0.0)
    # the fluid row next to the moving plate is dragged along +x, the bottom row is not
    dv = sim.R.dv[:sim.n_fluid]
    y = sim.F.x[:sim.n_fluid, 1]
    assert np.all(dv[y > 0.7, 0] > 0) and np.allclose(dv[y < 0.1, 0], 0.0, atol=1e-12)


def test_check_ignores_periodic_axes_and_catches_the_others():
    sim = Simulation(scene_from_dict(periodic_box(periodic=(True, False))))
    sim.F.x[3, 0] = 0.0
    sim.check()
    sim.F.x[3, 1] = 0.9
    with pytest.raises(Exception, match="left the domain"):
        sim.check()


def test_probe_uses_the_minimum_image():
    sim = Simulation(scene_from_dict(periodic_box()))
    sim.F.v[:, 0] = np.where(sim.F.x[:, 0] < 0.4, 1.0, -1.0)
    sim.update_pressure()
    left, right = sim.probe([0.0, 0.4])["velocity"][0], sim.probe([0.8, 0.4])["velocity"][0]
    assert left == pytest.approx(right)         # the same point seen from both sides
    assert abs(left) < 1e-12                    # it averages both sides of the seam
    assert sim.probe([0.01, 0.4])["velocity"][0] == pytest.approx(-sim.probe([0.79, 0.4])["velocity"][0])


# -- scene keys -----------------------------------------------------------------------------
def _error(raw) -> str:
    with pytest.raises(SceneError) as exc:
        scene_from_dict(raw, source="s.toml")
    return str(exc.value)


def test_periodic_key_validation():
    raw = periodic_box()
    assert scene_from_dict(raw).periodic == (True, True)
    assert scene_from_dict(liquid_box()).periodic == (False, False)
    bad = copy.deepcopy(raw)
    bad["domain"]["periodic"] = [True]
    assert _error(bad) == ("s.toml: domain.periodic: expected a list of 2 booleans (true/false), "
                           "got [True]")
    bad["domain"]["periodic"] = ["yes", False]
    assert "domain.periodic: expected a list of 2 booleans" in _error(bad)


def test_wall_keys_with_periodic_axes():
    raw = channel()
    raw["walls"]["upper"] = [0.7, 0.8]
    assert "walls.lower: expected a tank spanning the periodic axis x like the domain (0..0.8)" in _error(raw)
    raw = periodic_box(periodic=(False, True))
    raw["walls"] = {"lower": [0.0, 0.0], "upper": [0.8, 0.8], "open_top": True}
    assert "walls.open_top: expected false (axis y is periodic: no top)" in _error(raw)
    raw = channel(velocity={"y_upper": [0.5, 0.1]})
    assert "walls.velocity.y_upper: expected a velocity tangential to the side (its y component 0)" in _error(raw)
    raw = channel(velocity={"x_lower": [0.0, 0.1]})
    assert "walls.velocity.x_lower: expected a wall side (axis x is periodic and has no walls)" in _error(raw)
    raw = channel(velocity={"top": [0.5, 0.0]})
    assert "walls.velocity.top: unknown key" in _error(raw)
    raw = channel(velocity={"y_upper": [0.5, 0.0]})
    raw["walls"]["open_top"] = True
    assert "walls.velocity.y_upper: expected a closed side" in _error(raw)
    w = scene_from_dict(channel(velocity={"y_upper": [0.5, 0.0], "y_lower": [0.0, 0.0]})).walls
    assert w.velocity == (("y_upper", (0.5, 0.0)),)
