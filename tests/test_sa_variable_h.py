"""Semi-analytic walls with per-particle h (phases with h = "adaptive").

The runtime reads the flat-wall tables of the scene's h at zeta h/h_i and scales them
(sphkit.boundaries.sa_rows); these tests hold the result against the quadrature of the
whole wall at each row's own h_i, on the tabulated and the quadrature paths, with the
element grid grown past its first radius, and check a gas at rest in a closed box.
"""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.boundaries.sa_integrals import mesh_integrals, polyline_integrals
from sphkit.kernels import kernel_from_name
from sphkit.scene import scene_from_dict
from sphkit.solver import Simulation

from scenes import assert_resume_bit_identical


def gas_box(dim=2, n=8, dx=0.1, adaptive=True):
    """Ideal gas filling a closed box of n^dim particles, semi-analytic walls."""
    side = n * dx
    gas = {"kind": "gas", "eos": {"law": "ideal-gas", "gamma": 1.4, "rho0": 1.0, "e0": 2.5},
           "artificial_viscosity": {"alpha": 1.0, "beta": 2.0},
           "regions": [{"shape": "box", "lower": [0.0] * dim, "upper": [side] * dim}]}
    if adaptive:
        gas["h"] = "adaptive"
    return {"name": "gas-box", "dimension": dim,
            "domain": {"lower": [-0.5 * side] * dim, "upper": [1.5 * side] * dim},
            "numerics": {"dx": dx, "h_over_dx": 1.3, "kernel": "quintic", "t_end": 0.01},
            "phases": {"gas": gas},
            "walls": {"model": "semi-analytic", "lower": [0.0] * dim, "upper": [side] * dim,
                      "open_top": False, "order": 8}}


def _evaluate_with_density(raw, factor):
    """A simulation whose densities are rho0 times ``factor`` (so h_i = h rho0/rho_i)^(1/D)),
    evaluated once."""
    sim = Simulation(scene_from_dict(raw))
    n = sim.n_fluid
    sim.F.rho[:n] *= factor(sim.F.x[:n])
    sim.evaluate()
    return sim


def _check_rows(sim, rows):
    w = sim.runtime("walls")
    g, k = w.geometry, kernel_from_name(sim.scene.kernel)
    x, hs = sim.F.x, sim.F.h
    for i in rows:
        h = hs[i]
        if x.shape[1] == 2:
            ref = polyline_integrals(x[i], g.A, g.B, g.N, h, k, order=8)
        else:
            ref = mesh_integrals(x[i], g.T, g.N, h, k, order=8)
        assert w.omega[i] == pytest.approx(ref.omega, abs=1e-5), i
        assert np.allclose(w.G[i], ref.grad, atol=1e-5 / h), i
        assert np.allclose(w.M[i], ref.moment, atol=1e-5), i
        assert w.L[i] == pytest.approx(ref.lap, abs=1e-5 / h**2), i


@pytest.mark.parametrize("dim", [2, 3])
def test_integrals_with_per_particle_h_match_the_quadrature_at_h_i(dim):
    """Densities varied by -40 % .. +60 % across the box (h_i over a range of 1.5x in 2D,
    1.3x in 3D): every row's integrals (tabulated flat walls, 3D right-angled edges from
    the edge table, corners by quadrature) agree with the quadrature of the whole wall
    at the row's own h_i."""
    n = 8 if dim == 2 else 5
    raw = gas_box(dim=dim, n=n)
    side = n * 0.1
    sim = _evaluate_with_density(raw, lambda x: 0.6 + x[:, 0] / side)
    hs = sim.F.h[: sim.n_fluid]
    assert hs.max() / hs.min() > (1.5 if dim == 2 else 1.25)
    _check_rows(sim, range(sim.n_fluid))


def test_element_grid_grows_with_the_largest_support():
    """A corner of the gas at a tenth of the density (h_i 3.2x the scene's h): the grid
    of candidate elements is rebuilt for R 1.25^k and the far rows still see every
    element within their support."""
    raw = gas_box(n=8)
    sim = _evaluate_with_density(raw, lambda x: np.where((x[:, 0] > 0.5) & (x[:, 1] > 0.5), 0.1, 1.0))
    w = sim.runtime("walls")
    reach = w.R / sim.scene.h * sim.F.h[: sim.n_fluid].max()
    assert w.grid_radius >= reach > 3 * w.R
    assert w.grid_radius < 1.25 * reach
    _check_rows(sim, range(sim.n_fluid))


def test_fixed_h_rows_of_an_adaptive_plan_take_the_scenes_h():
    """A fixed-h phase has the same wall integrals whether the phase above it takes
    h = 'adaptive' or 'fixed'."""
    sims = []
    for mode in ("fixed", "adaptive"):
        raw = gas_box(adaptive=False)
        raw["walls"]["upper"] = [0.8, 1.0]
        raw["phases"]["top"] = {"kind": "gas", "h": mode,
                                "eos": {"law": "ideal-gas", "gamma": 1.4, "rho0": 1.0, "e0": 2.5},
                                "regions": [{"shape": "box", "lower": [0.0, 0.8], "upper": [0.8, 1.0]}]}
        sim = Simulation(scene_from_dict(raw))
        sim.F.rho[: sim.n_fluid] *= 1.0 + 0.3 * np.sin(7.0 * sim.F.x[: sim.n_fluid, 0])
        sim.evaluate()
        sims.append(sim)
    fixed, mixed = sims
    rows = np.flatnonzero(fixed.F.phase[: fixed.n_fluid] == 0)
    assert np.ptp(mixed.F.h[: mixed.n_fluid]) > 0.1 * mixed.scene.h       # the top phase varies
    assert np.all(mixed.F.h[rows] == mixed.scene.h)
    a, b = fixed.runtime("walls"), mixed.runtime("walls")
    for name in ("omega", "G", "M", "L", "TLn", "KG"):
        assert np.array_equal(getattr(a, name)[rows], getattr(b, name)[rows]), name


def _rest_history(adaptive):
    """Gas at rest in a closed box, 200 steps: (max |v|/c, E/E0 - 1) after 50 and 200."""
    sim = Simulation(scene_from_dict(gas_box(n=8, adaptive=adaptive)))
    n, F = sim.n_fluid, sim.F

    def energy():
        return float(np.sum(F.m[:n] * (F.e[:n] + 0.5 * np.sum(F.v[:n] ** 2, axis=1))))

    e0, out = energy(), []
    for k in range(1, 201):
        sim.step()
        if k in (50, 200):
            out.append((float(np.abs(F.v[:n]).max() / F.c[:n].max()), energy() / e0 - 1.0))
    assert len(sim.runtime("walls").penetrations(F.x[:n], sim.scene.dx)) == 0
    return out


def test_gas_at_rest_in_a_closed_box_behaves_as_with_fixed_h():
    """Uniform gas in a closed semi-analytic box, 200 steps (5.5 s, ~4 sound crossings):
    with adaptive h the speeds (~1e-3 c) and the energy settle as with fixed h
    (both lose ~0.26 % in the first 50 steps, as the wall's share of the support meets
    the gas, then hold to 1e-4)."""
    fixed, adaptive = _rest_history(False), _rest_history(True)
    for (v, e), (v_f, e_f) in zip(adaptive, fixed):
        assert v < 1e-3 or v <= 1.1 * v_f
        assert abs(e) <= 1.1 * abs(e_f)
    assert abs(adaptive[1][1] - adaptive[0][1]) < 1e-4


def test_resume_is_bit_identical_with_adaptive_h_and_walls(tmp_path):
    """A gas square expanding into the empty half of a closed box (h grows at its edge,
    so the element grid is rebuilt as the run goes): stopped half-way and resumed, the
    frames are the same bits as the run straight through."""
    raw = gas_box(n=8)
    raw["walls"]["upper"] = [1.6, 1.6]
    raw["domain"] = {"lower": [-0.4, -0.4], "upper": [2.0, 2.0]}
    raw["numerics"]["t_end"] = 0.6
    raw["output"] = {"dt": 0.15}
    scene = scene_from_dict(raw)
    assert_resume_bit_identical(scene, tmp_path, 0.3, 5)
    sim = Simulation(scene)
    while sim.t < 0.6:
        sim.step()
    assert sim.runtime("walls").grid_radius > sim.runtime("walls").R      # the grid grew
