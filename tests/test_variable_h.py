"""Per-particle smoothing length (sphkit.smoothing_length, docs/variable_h.md) and the
compatible energy equation (sphkit.terms.energy).

The pair loops with adaptive h against a dense NumPy twin of the kernel-averaged
equations; h_i = eta (m_i/rho_i)^(1/D); momentum and total energy conserved exactly by
the semi-discrete equations; fixed-h plans untouched by the adaptive code path; the
scene keys and their refusals; resume bit-identical with adaptive h.
"""
from __future__ import annotations

import copy
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sphkit.loops import fused
from sphkit.plan import assemble
from sphkit.scene import SceneError, load_scene, scene_from_dict
from sphkit.solver import Simulation

from scenes import assert_resume_bit_identical


def gas_blob(*, adaptive=True, eta=None, n=7, dx=0.1, kernel="quintic", second=False, alpha=1.0):
    """An isolated ideal-gas square (optionally a second, fixed-h, gas phase beside it)."""
    side = n * dx
    gas = {"kind": "gas", "eos": {"law": "ideal-gas", "gamma": 1.4, "rho0": 1.0, "e0": 2.5},
           "artificial_viscosity": {"alpha": alpha, "beta": 2.0 * alpha},
           "regions": [{"shape": "box", "lower": [0.0, 0.0], "upper": [side, side]}]}
    if adaptive:
        gas["h"] = "adaptive"
        if eta is not None:
            gas["eta"] = eta
    raw = {"name": "gas-blob", "dimension": 2,
           "domain": {"lower": [-4 * side, -4 * side], "upper": [5 * side, 5 * side]},
           "numerics": {"dx": dx, "h_over_dx": 1.3, "kernel": kernel, "t_end": 0.01},
           "phases": {"gas": gas}}
    if second:
        other = copy.deepcopy(gas)
        other.pop("h", None), other.pop("eta", None)
        other["regions"] = [{"shape": "box", "lower": [side, 0.0], "upper": [2 * side, side]}]
        other["eos"] = dict(other["eos"], e0=1.0)
        raw["phases"]["cold"] = other
    return raw


def _perturb(sim, seed, dx):
    """Random positions, velocities, densities (so that h varies by ~ +-15 %) and e."""
    rng = np.random.default_rng(seed)
    n = sim.n_fluid
    sim.F.x[:n] += rng.uniform(-0.2, 0.2, size=sim.F.x[:n].shape) * dx
    sim.F.v[:n] = rng.normal(size=sim.F.v[:n].shape)
    sim.F.rho[:n] *= 1.0 + rng.uniform(-0.3, 0.3, size=n)
    sim.F.e[:n] *= 1.0 + rng.uniform(-0.3, 0.3, size=n)


def _twin(sim):
    """Dense NumPy twin of continuity (the volume form across phases and in adaptive
    phases), momentum (pressure + AV with h_ij) and the compatible energy equation with the
    kernel average
    W_ij = (W(r, h_i) + W(r, h_j))/2."""
    F, s, k = sim.F, sim.scene, sim.plan.kernel
    n, dim = sim.n_fluid, s.dimension
    h = s.h * np.ones(n)
    for p, (lo, hi) in zip(s.phases, sim.ranges):
        if p.adaptive:
            h[lo:hi] = (p.eta or s.h_over_dx) * (F.m[lo:hi] / F.rho[lo:hi]) ** (1.0 / dim)
    x, v, m, rho = F.x[:n], F.v[:n], F.m[:n], F.rho[:n]
    e = F.e[:n]
    p = np.concatenate([ph.eos.pressure(rho[lo:hi], e[lo:hi]) for ph, (lo, hi) in zip(s.phases, sim.ranges)])
    c = np.concatenate([ph.eos.sound_speed(rho[lo:hi], e[lo:hi]) for ph, (lo, hi) in zip(s.phases, sim.ranges)])
    dx = x[:, None, :] - x[None, :, :]
    r = np.sqrt((dx**2).sum(-1))
    live = r > 0
    rr = np.where(live, r, 1.0)
    hi_, hj_ = h[:, None] * np.ones_like(rr), h[None, :] * np.ones_like(rr)
    dW = np.where(live, 0.5 * (k.dWdr(rr, hi_, dim) + k.dWdr(rr, hj_, dim)), 0.0)
    grad = dW[..., None] * dx / rr[..., None]
    vij = v[:, None, :] - v[None, :, :]
    vr = (vij * dx).sum(-1)
    alpha, beta = s.phases[0].alpha, s.phases[0].beta
    hij = 0.5 * (hi_ + hj_)
    mu = hij * vr / (rr**2 + 0.01 * hij**2)
    Pi = np.where(vr < 0, (-alpha * 0.5 * (c[:, None] + c[None, :]) * mu + beta * mu**2)
                  / (0.5 * (rho[:, None] + rho[None, :])), 0.0)
    pp = p[:, None] / rho[:, None] ** 2 + p[None, :] / rho[None, :] ** 2
    phase = F.phase[:n]
    adaptive = np.isin(phase, [k for k, ph in enumerate(s.phases) if ph.adaptive])
    mass_form = (phase[:, None] == phase[None, :]) & ~adaptive[:, None]   # else the volume form
    weight = np.where(mass_form, m[None, :], rho[:, None] * m[None, :] / rho[None, :])
    return {"h": h,
            "drho": (weight * (vij * grad).sum(-1)).sum(1),
            "dv": -(m[None, :, None] * (pp + Pi)[..., None] * grad).sum(1),
            "de": (m[None, :] * (p[:, None] / rho[:, None] ** 2 + 0.5 * Pi) * (vij * grad).sum(-1)).sum(1)}


@pytest.mark.parametrize("kernel,second", [("quintic", False), ("wendland-c2", True)])
@settings(deadline=None, max_examples=4)
@given(seed=st.integers(0, 2**31 - 1))
def test_adaptive_pair_loops_equal_numpy_twin(kernel, second, seed):
    sim = Simulation(scene_from_dict(gas_blob(kernel=kernel, second=second)))
    _perturb(sim, seed, 0.1)
    sim.evaluate()
    twin = _twin(sim)
    n = sim.n_fluid
    np.testing.assert_allclose(sim.F.h[:n], twin["h"], rtol=1e-14)
    assert np.ptp(twin["h"]) > 0.1 * sim.scene.h            # h does vary
    for name in ("drho", "dv", "de"):
        got, expected = getattr(sim.R, name)[:n], twin[name]
        scale = np.abs(expected).max()
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-11 * scale, err_msg=name)


def test_h_follows_eta_and_the_density():
    sim = Simulation(scene_from_dict(gas_blob(eta=1.7, second=True)))
    lo, hi = sim.ranges[0]
    lo2, hi2 = sim.ranges[1]
    sim.F.rho[lo:hi] = np.linspace(0.2, 3.0, hi - lo)
    sim.evaluate()
    np.testing.assert_allclose(sim.F.h[lo:hi], 1.7 * (sim.F.m[lo:hi] / sim.F.rho[lo:hi]) ** 0.5, rtol=1e-15)
    assert np.all(sim.F.h[lo2:hi2] == sim.scene.h)           # the fixed phase keeps the scene's h


def test_eta_defaults_to_h_over_dx_so_that_h_starts_at_the_scene_h():
    sim = Simulation(scene_from_dict(gas_blob()))
    np.testing.assert_allclose(sim.F.h[: sim.n_fluid], sim.scene.h, rtol=1e-12)


@settings(deadline=None, max_examples=5)
@given(seed=st.integers(0, 2**31 - 1))
def test_momentum_and_energy_conserved_by_the_rates_with_adaptive_h(seed):
    """sum_i m_i dv_i = 0 and d/dt sum m (e + v^2/2) = 0 to round-off (semi-discrete)."""
    sim = Simulation(scene_from_dict(gas_blob(second=True)))
    _perturb(sim, seed, 0.1)
    sim.evaluate()
    F, R, n = sim.F, sim.R, sim.n_fluid
    m, dv = F.m[:n], R.dv[:n]
    assert np.all(np.abs((m[:, None] * dv).sum(0)) <= 1e-13 * (m[:, None] * np.abs(dv)).sum(0))
    kinetic = (m * (F.v[:n] * dv).sum(1)).sum()
    internal = (m * R.de[:n]).sum()
    assert abs(kinetic + internal) <= 1e-12 * (np.abs(m * (F.v[:n] * dv).sum(1)).sum()
                                               + np.abs(m * R.de[:n]).sum())


def _total_energy(sim):
    n, F = sim.n_fluid, sim.F
    return float(np.sum(F.m[:n] * (F.e[:n] + 0.5 * np.einsum("ij,ij->i", F.v[:n], F.v[:n]))))


def test_isolated_gas_blob_conserves_energy_and_expands_with_growing_h():
    """A hot square expanding into vacuum: energy drift of the time integration only, and
    the outer particles' h grows with their falling density."""
    sim = Simulation(scene_from_dict(gas_blob(n=8)))
    e0 = _total_energy(sim)
    for _ in range(60):
        sim.step()
        sim.check()
    assert abs(_total_energy(sim) / e0 - 1) < 1e-3
    assert np.max(sim.F.h[: sim.n_fluid]) > 1.3 * sim.scene.h
    assert np.all(sim.F.e[: sim.n_fluid] > 0)


def test_no_pair_within_the_support_is_missing_from_the_verlet_list():
    """After the blob has expanded (h grown, list reused), the list holds every pair with
    r < kappa max(h_i, h_j)."""
    sim = Simulation(scene_from_dict(gas_blob(n=8)))
    for _ in range(40):
        sim.step()
        sim.evaluate()
        nl, F, n = sim.neighbours, sim.F, sim.n
        r = np.linalg.norm(F.x[:, None, :] - F.x[None, :, :], axis=-1)
        need = (r < sim.plan.kernel.support * np.maximum(F.h[:, None], F.h[None, :])) & (r > 0)
        for i in range(n):
            listed = set(nl.index[nl.offsets[i]:nl.offsets[i + 1]].tolist())
            assert set(np.flatnonzero(need[i]).tolist()) <= listed


@given(seed=st.integers(0, 2**31 - 1), periodic=st.booleans())
@settings(max_examples=25, deadline=None)
def test_keep_within_reach_equals_numpy_twin(seed, periodic):
    """The list filter keeps exactly the pairs with d2 < max(reach_i, reach_j)^2 (minimum
    image along a periodic axis), rows sorted, on random points and reaches."""
    from sphkit.loops.cells import keep_within_reach
    from sphkit.neighbours import AllPairs
    from sphkit.periodic import PeriodicBox
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 60))
    x = rng.uniform(0.0, 1.0, size=(n, 2))
    reach = rng.uniform(0.05, 0.45, size=n)
    box = PeriodicBox(lower=(0.0, 0.0), upper=(1.0, 1.0), periodic=(True, False)) if periodic else None
    period = np.array([1.0, 0.0]) if periodic else np.zeros(2)
    full = AllPairs(box=box).build(x, reach.max())
    offsets, index = keep_within_reach(full.offsets, full.index, x, reach, period)
    d = x[:, None, :] - x[None, :, :]
    if periodic:
        d[..., 0] -= np.round(d[..., 0])
    d2 = np.sum(d * d, axis=-1)
    want = (d2 < np.maximum(reach[:, None], reach[None, :]) ** 2) & ~np.eye(n, dtype=bool)
    for i in range(n):
        assert index[offsets[i]:offsets[i + 1]].tolist() == np.flatnonzero(want[i]).tolist()


def test_verlet_list_keeps_only_the_pairs_within_the_particles_reach():
    """A dense core inside a rarefied ring (h 2.8x there): the list holds the pairs with
    r < max(R_i, R_j), R_k = (1 + GROWTH) kappa h_k + SKIN kappa max h, and no more, so the
    core particles do not carry every pair within the largest h."""
    from sphkit.smoothing_length import GROWTH, SKIN
    sim = Simulation(scene_from_dict(gas_blob(n=20)))
    n = sim.n_fluid
    r0 = np.linalg.norm(sim.F.x[:n] - sim.F.x[:n].mean(axis=0), axis=1)
    sim.F.rho[:n][r0 > 1.05] /= 8.0                 # h = eta (m/rho)^(1/2): 2.8x there
    sim.evaluate()
    nl, F, k = sim.neighbours, sim.F, sim.plan.kernel.support
    r = np.linalg.norm(F.x[:, None, :] - F.x[None, :, :], axis=-1)
    R = (1.0 + GROWTH) * k * F.h + SKIN * k * F.h.max()
    want = (r < np.maximum(R[:, None], R[None, :])) & (r > 0)
    assert nl.n_pairs == int(want.sum())
    for i in range(sim.n):
        assert nl.neighbours(i).tolist() == np.flatnonzero(want[i]).tolist()
    fixed_radius = ((r < (1.0 + GROWTH + SKIN) * k * F.h.max()) & (r > 0)).sum()
    assert nl.n_pairs < 0.5 * fixed_radius


def _source(plan):
    k, dim = plan.kernel, plan.scene.dimension
    return fused.generate(plan.stages, dim=dim, kernel_bodies=k.bodies(dim),
                          n_phases=len(plan.phase_names), adaptive=plan.adaptive)


def test_fixed_h_plans_do_not_contain_the_adaptive_kernel():
    def has(src, name):
        return re.search(rf"\b{name}\b", src) is not None
    fixed = _source(assemble(load_scene("dam-break-2d")))
    assert not has(fixed, "F_h") and not has(fixed, "ih_j") and "q = r * inv_h" in fixed
    gas = _source(assemble(load_scene("explosion-vacuum-2d", ["phases.charge.h=fixed"])))
    assert not has(gas, "F_h") and has(gas, "_energy_pair") and not has(gas, "_energy_pair_h")
    adaptive = _source(assemble(load_scene("explosion-vacuum-2d", ["phases.charge.h=adaptive"])))
    assert "ih_j = 1.0 / h_j" in adaptive and "q = r * inv_h" not in adaptive
    assert has(adaptive, "_energy_pair_h") and has(adaptive, "_artificial_viscosity_pair_h")


def test_fixed_h_results_unchanged_by_an_unused_adaptive_key():
    """h = 'fixed' written out is the default: the same source and the same rates."""
    a = Simulation(scene_from_dict(gas_blob(adaptive=False)))
    raw = gas_blob(adaptive=False)
    raw["phases"]["gas"]["h"] = "fixed"
    b = Simulation(scene_from_dict(raw))
    assert _source(a.plan) == _source(b.plan) and len(a.F.h) == 0
    a.evaluate(), b.evaluate()
    assert np.array_equal(a.R.dv, b.R.dv) and np.array_equal(a.R.de, b.R.de)


@pytest.mark.parametrize("key,value,match", [
    ("walls", None, r"phases\.gas\.h: expected 'fixed' or 'adaptive' with semi-analytic walls "
                    r"\('adaptive' with dummy-particles walls"),
    ("viscosity", 1.0, r"phases\.gas\.viscosity: expected 0 with h = 'adaptive'"),
    ("pressure_smoothing", 0.1, r"phases\.gas\.pressure_smoothing: expected 0"),
    ("eta_fixed", None, r"phases\.gas\.eta: expected no eta with h = 'fixed'"),
    ("h", "variable", r"phases\.gas\.h"),
])
def test_scene_refuses_what_adaptive_h_cannot_do(key, value, match):
    raw = gas_blob()
    gas = raw["phases"]["gas"]
    if key == "walls":
        raw["walls"] = {"model": "dummy-particles", "lower": [0.0, 0.0], "upper": [0.7, 1.0], "fluid": "gas"}
    elif key == "eta_fixed":
        gas["h"], gas["eta"] = "fixed", 1.2
    else:
        gas[key] = value
    with pytest.raises(SceneError, match=match):
        scene_from_dict(raw)


def test_resume_is_bit_identical_with_adaptive_h(tmp_path):
    raw = gas_blob(n=8)
    raw["numerics"]["t_end"] = 0.02
    raw["output"] = {"dt": 0.005}
    assert_resume_bit_identical(scene_from_dict(raw), tmp_path, 0.01, 5)


def test_compatible_energy_keeps_an_expanding_particle_on_its_adiabat():
    """With the compatible form and the mass form of continuity (fixed h),
    de_i/dt = p_i/rho_i^2 drho_i/dt exactly when Pi = 0: e follows the particle's adiabat."""
    sim = Simulation(scene_from_dict(gas_blob(adaptive=False, alpha=0.0)))
    _perturb(sim, 3, 0.1)
    sim.evaluate()
    F, R, n = sim.F, sim.R, sim.n_fluid
    expected = F.p[:n] / F.rho[:n] ** 2 * R.drho[:n]
    np.testing.assert_allclose(R.de[:n], expected, rtol=1e-12, atol=1e-14 * np.abs(expected).max())


def test_adaptive_phase_integrates_the_volume_form_of_continuity():
    names = assemble(scene_from_dict(gas_blob(second=True))).to_dict()["stages"][1]["rules"]
    by_pair = {(r["phases_i"][0], r["phases_j"][0]): {t["name"] for t in r["terms"]} for r in names}
    assert "continuity (volume form, across phases)" in by_pair[("gas", "gas")]
    assert "continuity" in by_pair[("cold", "cold")]


def test_symmetric_energy_form_on_request():
    raw = gas_blob(adaptive=False)
    raw["phases"]["gas"]["terms"] = {"remove": ["energy"], "add": {"energy-symmetric": {}}}
    plan = assemble(scene_from_dict(raw))
    assert "energy equation (symmetric)" in plan.term_names() and "energy equation" not in plan.term_names()
