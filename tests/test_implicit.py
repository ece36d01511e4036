"""The implicit (backward Euler) viscous update of very viscous phases (sphkit.implicit)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphkit.kernels import kernel_from_name
from sphkit.plan import assemble
from sphkit.scene import SceneError, scene_from_dict
from sphkit.solver import Simulation
from sphkit.validation import poiseuille as pc

MU = 750.0


def _blob(*, implicit=True, second=False, dim=2):
    """A free square (cube) of very viscous fluid, optionally beside a water one."""
    lo, hi = [0.0] * dim, [0.08] + [0.06] * (dim - 1)
    phases = {"mud": {"kind": "liquid", "viscosity": MU,
                      "viscous_update": "implicit" if implicit else "explicit",
                      "eos": {"law": "linear", "rho0": 1750.0, "eps": 1.75e6},
                      "regions": [{"shape": "box", "lower": lo, "upper": [0.04] + hi[1:]}]}}
    if second:
        phases["water"] = {"kind": "liquid", "viscosity": 1e-3,
                           "eos": {"law": "linear", "rho0": 1000.0, "eps": 1e6},
                           "regions": [{"shape": "box", "lower": [0.04] + lo[1:], "upper": hi}]}
    else:
        phases["mud"]["regions"][0]["upper"] = hi
    return {"name": "blob", "dimension": dim,
            "domain": {"lower": [-0.1] * dim, "upper": [0.2] * dim},
            "numerics": {"dx": 0.01, "h_over_dx": 1.3, "kernel": "wendland-c2", "t_end": 1.0},
            "output": {"dt": 0.1}, "phases": phases}


def _dense_backward_euler(sim, rows, tau):
    """All-pairs NumPy twin: assemble (I - tau A) v' = v over rows and solve it."""
    F, n = sim.F, len(rows)
    k = kernel_from_name(sim.scene.kernel)
    h, dim = sim.scene.h, sim.scene.dimension
    A = np.zeros((n, n))
    for a, i in enumerate(rows):
        for b, j in enumerate(rows):
            if i == j:
                continue
            r = np.linalg.norm(F.x[i] - F.x[j])
            mu = 2 * F.mu[i] * F.mu[j] / (F.mu[i] + F.mu[j])
            K = F.m[j] * 2 * mu / (F.rho[i] * F.rho[j]) * k.dWdr(np.array([r]), h, dim)[0] * r / (r * r + 0.01 * h * h)
            A[a, b] -= K
            A[a, a] += K
    return np.linalg.solve(np.eye(n) - tau * A, F.v[rows])


def test_conjugate_gradients_solve_the_backward_euler_system():
    sim = Simulation(scene_from_dict(_blob()))
    rng = np.random.default_rng(1)
    sim.F.v[:] = rng.normal(size=sim.F.v.shape)
    sim.neighbour_list()
    rows = sim.runtime("implicit-viscosity").unknowns()
    assert len(rows) == sim.n_fluid
    tau = 20 * 0.125 * sim.scene.h ** 2 * 1750.0 / MU      # 20 x the explicit limit
    want = _dense_backward_euler(sim, rows, tau)
    iterations = sim.runtime("implicit-viscosity").solve(tau, 0.0)
    assert 1 < iterations < 100
    np.testing.assert_allclose(sim.F.v[rows], want, atol=1e-8, rtol=0)


def test_explicit_neighbours_are_left_to_the_rates():
    """Only pairs of two implicit phases are in the update; the mud-water pairs stay in
    the balance equations (their harmonic mean is < 2 mu_water)."""
    sim = Simulation(scene_from_dict(_blob(second=True)))
    sim.F.v[:] = 1.0
    sim.neighbour_list()
    mud = sim.runtime("implicit-viscosity").unknowns()
    water = np.setdiff1d(np.arange(sim.n_fluid), mud)
    sim.F.v[water] = -5.0
    sim.runtime("implicit-viscosity").solve(1.0, 0.0)           # a uniform mud velocity is a steady state
    np.testing.assert_allclose(sim.F.v[mud], 1.0, atol=1e-12)
    np.testing.assert_array_equal(sim.F.v[water], -5.0)
    mu = sim.runtime("implicit-viscosity").explicit_viscosity(sim.F.mu[: sim.n_fluid])
    assert mu[mud].max() == pytest.approx(2e-3) and mu[water].max() == pytest.approx(1e-3)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), stiffness=st.floats(0.1, 1e3))
def test_the_update_conserves_momentum_and_damps_without_overshoot(seed, stiffness):
    """m_i K_ij = m_j K_ji: total momentum is kept; backward Euler is L-stable, so the
    velocity spread shrinks at any stiffness and never changes sign."""
    sim = _cached_blob()
    rng = np.random.default_rng(seed)
    v = rng.normal(size=sim.F.v.shape)
    sim.F.v[:] = v
    m = sim.F.m[:, None]
    tau = stiffness * 0.125 * sim.scene.h ** 2 * 1750.0 / MU
    sim.runtime("implicit-viscosity").solve(tau, 0.0)
    p0, p1 = (m * v).sum(axis=0), (m * sim.F.v).sum(axis=0)
    np.testing.assert_allclose(p1, p0, atol=1e-8 * np.abs(m * v).sum())
    mean = p0 / m.sum()
    spread0, spread1 = np.abs(v - mean).max(), np.abs(sim.F.v - mean).max()
    assert spread1 < spread0


_BLOB = []


def _cached_blob():
    if not _BLOB:
        sim = Simulation(scene_from_dict(_blob()))
        sim.neighbour_list()
        _BLOB.append(sim)
    return _BLOB[0]


def test_a_stiff_mode_is_gone_in_one_step():
    """At 1000x the explicit limit one step leaves < 1 % of a checkerboard velocity."""
    sim = _cached_blob()
    x = sim.F.x
    dx = sim.scene.dx
    sign = (-1.0) ** (np.floor(x[:, 0] / dx) + np.floor(x[:, 1] / dx))
    sim.F.v[:] = 0.0
    sim.F.v[:, 0] = sign
    tau = 1000 * 0.125 * sim.scene.h ** 2 * 1750.0 / MU
    sim.runtime("implicit-viscosity").solve(tau, 0.0)
    assert np.abs(sim.F.v).max() < 0.01


@pytest.mark.parametrize("walls, linf", [("dummy-particles", 0.015), ("semi-analytic", 0.045)])
def test_poiseuille_with_the_implicit_update_keeps_its_accuracy_at_the_cfl_step(walls, linf):
    """Morris's channel, 20 particles across, t = 0.5 s. Measured Linf: dummy walls 1.06 %
    implicit against 1.09 % explicit, semi-analytic 3.80 % against 3.80 %, in 310 steps
    against 948 (the CFL step is 3x the viscous one)."""
    raw = pc.scene_dict("poiseuille", 20, walls=walls)
    raw["phases"]["water"]["viscous_update"] = "implicit"
    sim = Simulation(scene_from_dict(raw))
    while sim.t < 0.5 * (1 - 1e-12):
        sim.step(0.5 - sim.t)
        sim.check()
    sim.t = 0.5
    e = pc.profile_errors(sim, "poiseuille")
    assert e["linf"] < linf
    assert sim.diag.dominant_limit == "cfl"
    assert sim.step_count < 0.4 * 948


def test_couette_with_a_moving_wall_reaches_the_linear_profile():
    """The wall's velocity enters the update (dummy vw). Measured Linf 0.07 % at 0.5 s."""
    raw = pc.scene_dict("couette", 20)
    raw["phases"]["water"]["viscous_update"] = "implicit"
    sim = Simulation(scene_from_dict(raw))
    while sim.t < 0.5 * (1 - 1e-12):
        sim.step(0.5 - sim.t)
    sim.t = 0.5
    assert pc.profile_errors(sim, "couette")["linf"] < 0.002


def test_plan_lists_the_update_and_drops_the_implicit_pairs():
    plan = assemble(scene_from_dict(_blob(second=True)))
    d = plan.to_dict()
    assert [u["name"] for u in d["updates"]] == ["laminar viscosity, implicit (backward Euler)"]
    assert d["updates"][0]["params"]["phases"] == ["mud"]
    for stage in d["stages"]:
        for rule in stage.get("rules", []):
            names = {t["name"] for t in rule["terms"]}
            if rule["phases_i"] == ["mud"] and rule["phases_j"] == ["mud"]:
                assert "laminar viscosity" not in names
            if "water" in rule["phases_j"]:
                assert "laminar viscosity" in names
    assert "After each velocity update" in str(plan)
    assert "updates" not in assemble(scene_from_dict(_blob(implicit=False))).to_dict()


def test_an_implicit_update_needs_a_viscosity():
    raw = _blob()
    raw["phases"]["mud"]["viscosity"] = 0.0
    with pytest.raises(SceneError, match=r"phases\.mud.*viscous_update.*expected 'explicit'"):
        scene_from_dict(raw)
    raw = _blob()
    raw["phases"]["mud"]["viscous_update"] = "semi"
    with pytest.raises(SceneError, match="viscous_update"):
        scene_from_dict(raw)
