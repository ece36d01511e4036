"""Grad-h SPH (h = "grad-h"; sphkit.grad_h, sphkit.terms.grad_h, docs/variable_h.md).

The density-h Newton iteration converges (rho the summation at h_i, h_i and
eta (m_i/rho_i)^(1/D) consistent to the tolerance) on a random perturbed lattice and from
a poor start; the pair sums (rho, Omega, momentum, energy) against a dense NumPy twin;
momentum and total energy conserved by the semi-discrete equations, momentum over steps;
a uniform periodic lattice gives the lattice sums of the kernel (Omega ~ 1); the scene
keys' refusals; resume bit-identical.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sphkit.grad_h import TOL
from sphkit.plan import assemble
from sphkit.scene import SceneError, scene_from_dict
from sphkit.solver import Simulation

from scenes import assert_resume_bit_identical
from test_variable_h import gas_blob


def grad_h_blob(**kw):
    raw = gas_blob(adaptive=False, **kw)
    for p in raw["phases"].values():
        p["h"] = "grad-h"
    return raw


def _perturb_positions(sim, seed, dx, amplitude=0.25):
    rng = np.random.default_rng(seed)
    n = sim.n_fluid
    sim.F.x[:n] += rng.uniform(-amplitude, amplitude, size=sim.F.x[:n].shape) * dx
    sim.F.v[:n] = rng.normal(size=sim.F.v[:n].shape)
    sim.F.e[:n] *= 1.0 + rng.uniform(-0.3, 0.3, size=n)
    sim.rates_current = False


def _kernel_sums(sim, h):
    """Dense rho_i = sum_j m_j W(r_ij, h_i) (j = i included) and
    Omega_i = 1 + h_i/(D rho_i) sum_j m_j dW(r_ij, h_i)/dh_i at the given h."""
    F, k, dim, n = sim.F, sim.plan.kernel, sim.scene.dimension, sim.n_fluid
    d = F.x[:n, None, :] - F.x[None, :n, :]
    r = np.sqrt((d**2).sum(-1))
    hi = h[:, None] * np.ones_like(r)
    W = k.W(r, hi, dim)
    dWdh = -(dim * W + r * k.dWdr(r, hi, dim)) / hi
    m = F.m[:n]
    rho = (m[None, :] * W).sum(1)
    return rho, 1.0 + h / (dim * rho) * (m[None, :] * dWdh).sum(1)


def _twin(sim):
    """Dense NumPy twin of the grad-h rates at the simulation's h (field h)."""
    F, s, k = sim.F, sim.scene, sim.plan.kernel
    n, dim = sim.n_fluid, s.dimension
    h = F.h[:n].copy()
    rho, omega = _kernel_sums(sim, h)
    x, v, m, e = F.x[:n], F.v[:n], F.m[:n], F.e[:n]
    eos = s.phases[0].eos
    p, c = eos.pressure(rho, e), eos.sound_speed(rho, e)
    d = x[:, None, :] - x[None, :, :]
    r = np.sqrt((d**2).sum(-1))
    live = r > 0
    rr = np.where(live, r, 1.0)
    hi, hj = h[:, None] * np.ones_like(rr), h[None, :] * np.ones_like(rr)
    gi = np.where(live, k.dWdr(rr, hi, dim), 0.0)[..., None] * d / rr[..., None]
    gj = np.where(live, k.dWdr(rr, hj, dim), 0.0)[..., None] * d / rr[..., None]
    gbar = 0.5 * (gi + gj)
    vij = v[:, None, :] - v[None, :, :]
    vr = (vij * d).sum(-1)
    alpha, beta = s.phases[0].alpha, s.phases[0].beta
    hij = 0.5 * (hi + hj)
    mu = hij * vr / (rr**2 + 0.01 * hij**2)
    Pi = np.where(vr < 0, (-alpha * 0.5 * (c[:, None] + c[None, :]) * mu + beta * mu**2)
                  / (0.5 * (rho[:, None] + rho[None, :])), 0.0)
    A = p / (omega * rho**2)
    dv = -(m[None, :, None] * (A[:, None, None] * gi + A[None, :, None] * gj + Pi[..., None] * gbar)).sum(1)
    de = (m[None, :] * (A[:, None] * (vij * gi).sum(-1) + 0.5 * Pi * (vij * gbar).sum(-1))).sum(1)
    return {"rho": rho, "omega": omega, "dv": dv, "de": de}


@pytest.mark.parametrize("kernel", ["quintic", "wendland-c2", "cubic"])
@settings(deadline=None, max_examples=3)
@given(seed=st.integers(0, 2**31 - 1))
def test_newton_iteration_converges_on_a_perturbed_lattice(kernel, seed):
    sim = Simulation(scene_from_dict(grad_h_blob(kernel=kernel)))
    _perturb_positions(sim, seed, 0.1)
    sim.evaluate()
    F, n, dim = sim.F, sim.n_fluid, sim.scene.dimension
    rho, omega = _kernel_sums(sim, F.h[:n])
    np.testing.assert_allclose(F.rho[:n], rho, rtol=1e-12)        # rho is the summation at h_i
    np.testing.assert_allclose(F.omega[:n], omega, rtol=1e-12, atol=1e-12)
    h_eta = 1.3 * (F.m[:n] / F.rho[:n]) ** (1.0 / dim)
    assert np.all(np.abs(F.h[:n] / h_eta - 1.0) <= 1.01 * TOL * np.maximum(omega, 1.0))
    assert np.ptp(F.h[:n]) > 0.2 * sim.scene.h                   # h does vary (edge, perturbation)


def test_newton_iteration_converges_from_a_poor_start_to_the_same_h():
    sim = Simulation(scene_from_dict(grad_h_blob()))
    _perturb_positions(sim, 7, 0.1)
    sim.evaluate()
    n = sim.n_fluid
    h, passes = sim.F.h[:n].copy(), sim.smoothing.iteration.iterations
    sim.F.h[:n] *= np.random.default_rng(1).uniform(0.6, 1.6, n)
    sim.evaluate()
    assert sim.smoothing.iteration.iterations > passes
    np.testing.assert_allclose(sim.F.h[:n], h, rtol=3 * TOL)


def test_dW_dh_of_the_generated_loops_is_the_derivative_of_the_kernel():
    """dW/dh = -(D W + r dW/dr)/h against a central difference in h, every kernel."""
    from sphkit.kernels import KERNELS
    r = np.linspace(0.01, 3.2, 200)
    for name, cls in KERNELS.items():
        k = cls()
        for dim in k.dims():
            h, eps = 1.1, 1e-6
            fd = (k.W(r, h * (1 + eps), dim) - k.W(r, h * (1 - eps), dim)) / (2 * eps * h)
            exact = -(dim * k.W(r, h, dim) + r * k.dWdr(r, h, dim)) / h
            np.testing.assert_allclose(exact, fd, rtol=0, atol=1e-7 * np.abs(exact).max(), err_msg=name)


@pytest.mark.parametrize("kernel", ["quintic", "wendland-c2"])
@settings(deadline=None, max_examples=3)
@given(seed=st.integers(0, 2**31 - 1))
def test_grad_h_pair_sums_equal_numpy_twin(kernel, seed):
    sim = Simulation(scene_from_dict(grad_h_blob(kernel=kernel, second=True)))
    _perturb_positions(sim, seed, 0.1)
    sim.evaluate()
    twin, n = _twin(sim), sim.n_fluid
    np.testing.assert_allclose(sim.F.rho[:n], twin["rho"], rtol=1e-12)
    np.testing.assert_allclose(sim.F.omega[:n], twin["omega"], rtol=1e-12)
    assert np.ptp(twin["omega"]) > 0.05                                  # Omega does vary
    for name in ("dv", "de"):
        got, expected = getattr(sim.R, name)[:n], twin[name]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-11 * np.abs(expected).max(), err_msg=name)
    assert np.all(sim.R.drho[:n] == 0.0)                                  # rho is not integrated


@settings(deadline=None, max_examples=5)
@given(seed=st.integers(0, 2**31 - 1))
def test_momentum_and_energy_conserved_by_the_grad_h_rates(seed):
    """sum_i m_i dv_i = 0 and sum_i m_i (v_i . dv_i + de_i) = 0 to round-off."""
    sim = Simulation(scene_from_dict(grad_h_blob(second=True)))
    _perturb_positions(sim, seed, 0.1)
    sim.evaluate()
    F, R, n = sim.F, sim.R, sim.n_fluid
    m, dv = F.m[:n], R.dv[:n]
    assert np.all(np.abs((m[:, None] * dv).sum(0)) <= 1e-13 * (m[:, None] * np.abs(dv)).sum(0))
    kinetic, internal = m * (F.v[:n] * dv).sum(1), m * R.de[:n]
    assert abs(kinetic.sum() + internal.sum()) <= 1e-12 * (np.abs(kinetic).sum() + np.abs(internal).sum())


@pytest.mark.parametrize("other", ["fixed", "adaptive"])
def test_grad_h_beside_another_scheme_conserves_momentum_and_energy(other):
    """A grad-h gas beside a gas of the other schemes (the second phase, colder): the
    rates conserve momentum and total energy to round-off (the grad-h pair force, with
    Omega = 1 at the other end, is antisymmetric and its work goes to both energy
    equations), the grad-h rows' density is the sum over both phases and the other
    phase keeps its continuity equation."""
    raw = grad_h_blob(second=True)
    raw["phases"]["cold"]["h"] = other
    sim = Simulation(scene_from_dict(raw))
    _perturb_positions(sim, 3, 0.1)
    n, F = sim.n_fluid, sim.F
    F.rho[:n] *= 1.0 + 0.2 * np.sin(9.0 * F.x[:n, 1])     # the other phase's own density
    sim.evaluate()
    R = sim.R
    m, dv = F.m[:n], R.dv[:n]
    assert np.all(np.abs((m[:, None] * dv).sum(0)) <= 1e-13 * (m[:, None] * np.abs(dv)).sum(0))
    kinetic, internal = m * (F.v[:n] * dv).sum(1), m * R.de[:n]
    assert abs(kinetic.sum() + internal.sum()) <= 1e-12 * (np.abs(kinetic).sum() + np.abs(internal).sum())
    gas = F.phase[:n] == 0
    rho, _ = _kernel_sums(sim, F.h[:n])
    np.testing.assert_allclose(F.rho[:n][gas], rho[gas], rtol=1e-5)
    assert np.all(F.omega[:n][~gas] == 1.0) and np.any(R.drho[:n][~gas] != 0.0)
    assert np.all(R.drho[:n][gas] == 0.0)


def _shuffled_blob_to(t_end, cfl):
    raw = grad_h_blob(n=8)
    raw["numerics"]["cfl"] = cfl
    sim = Simulation(scene_from_dict(raw))
    _perturb_positions(sim, 5, 0.1, amplitude=0.1)
    n, F = sim.n_fluid, sim.F
    F.v[:n] *= 0.2                                   # a shuffle, slower than the expansion
    P0, scale = (F.m[:n, None] * F.v[:n]).sum(0), (F.m[:n, None] * np.abs(F.v[:n])).sum(0)
    E0 = np.sum(F.m[:n] * (F.e[:n] + 0.5 * (F.v[:n] ** 2).sum(1)))
    while sim.t < t_end:
        sim.step()
        sim.check()
    P = (F.m[:n, None] * F.v[:n]).sum(0)
    E = np.sum(F.m[:n] * (F.e[:n] + 0.5 * (F.v[:n] ** 2).sum(1)))
    return sim, np.abs(P - P0) / scale, E / E0 - 1


def test_momentum_conserved_over_steps_and_energy_to_second_order_in_dt():
    """Momentum to round-off over the steps; the total-energy error is the symplectic
    integrator's, falling as dt^2 (measured: -1.5e-3 at CFL 0.25, -4.1e-4 at 0.125, to
    t = 0.6 s; the semi-discrete rates conserve it exactly, test above)."""
    sim, dP, dE = _shuffled_blob_to(0.3, 0.25)
    _, dP2, dE2 = _shuffled_blob_to(0.3, 0.125)
    assert np.all(dP <= 1e-13) and np.all(dP2 <= 1e-13)
    assert abs(dE2) < 0.3 * abs(dE) and abs(dE) < 1e-2
    n = sim.n_fluid
    assert np.max(sim.F.h[:n]) > 1.3 * sim.scene.h and np.all(sim.F.e[:n] > 0)


def test_uniform_periodic_lattice_gives_the_kernel_lattice_sums_and_omega_near_one():
    dx, side = 0.1, 1.6
    raw = grad_h_blob(dx=dx)
    raw["domain"] = {"lower": [0.0, 0.0], "upper": [side, side], "periodic": [True, True]}
    raw["phases"]["gas"]["regions"] = [{"shape": "box", "lower": [0.0, 0.0], "upper": [side, side]}]
    sim = Simulation(scene_from_dict(raw))
    sim.evaluate()
    F, n, k = sim.F, sim.n_fluid, sim.plan.kernel
    h = float(F.h[0])
    assert np.ptp(F.h[:n]) <= 1e-12 * h and np.ptp(F.omega[:n]) <= 1e-12
    # the lattice sums at that h over the images (the kernel's support is < the box)
    a = np.arange(-5, 6) * dx
    gx, gy = np.meshgrid(a, a)
    r = np.hypot(gx, gy).ravel()
    m = F.m[0]
    rho = m * k.W(r, h, 2).sum()
    omega = 1.0 + h / (2 * rho) * m * (-(2 * k.W(r, h, 2) + r * k.dWdr(r, h, 2)) / h).sum()
    np.testing.assert_allclose(F.rho[:n], rho, rtol=1e-12)
    np.testing.assert_allclose(F.omega[:n], omega, rtol=1e-10)
    assert abs(omega - 1.0) < 1e-3 and abs(rho * dx * dx / m - 1.0) < 1e-3
    np.testing.assert_allclose(h, 1.3 * (m / rho) ** 0.5, rtol=TOL)
    assert np.abs(sim.R.dv[:n]).max() <= 1e-10 * F.p[0] / (F.rho[0] * h)   # uniform: no force


@pytest.mark.parametrize("change,match", [
    (lambda raw: raw.update(walls={"model": "dummy-particles", "lower": [0.0, 0.0], "upper": [0.7, 1.0],
                                   "fluid": "gas"}), r"phases\.gas\.h: expected 'fixed' or 'adaptive' with semi-analytic"),
    (lambda raw: raw.update(walls={"model": "semi-analytic", "lower": [0.0, 0.0], "upper": [0.7, 1.0],
                                   "fluid": "gas"}),
     r"phases\.gas\.h: .*'grad-h' with semi-analytic walls: its summation density has no wall share"),
    (lambda raw: raw["phases"]["gas"].update(terms={"add": {"viscosity-switch": {}}}),
     r"phases\.gas\.terms\.add\.viscosity-switch: expected no viscosity switch"),
])
def test_scene_refuses_what_grad_h_cannot_do(change, match):
    raw = grad_h_blob(second=True)
    change(raw)
    with pytest.raises(SceneError, match=match):
        scene_from_dict(raw)


def test_symmetric_energy_form_refused_with_grad_h():
    raw = grad_h_blob()
    raw["phases"]["gas"]["terms"] = {"remove": ["energy"], "add": {"energy-symmetric": {}}}
    with pytest.raises(ValueError, match="'energy-symmetric' has no grad-h form"):
        assemble(scene_from_dict(raw))


def test_grad_h_plan_has_no_continuity_and_sums_the_density_first():
    plan = assemble(scene_from_dict(grad_h_blob(second=True)))
    names = plan.term_names()
    assert "summation density" in names and "pressure gradient (grad-h)" in names
    assert not any(t.startswith("continuity") for t in names) and "pressure gradient" not in names
    assert plan.stages[0].name == "summation density" and plan.stages[1].name == "equation of state"


def test_resume_is_bit_identical_with_grad_h(tmp_path):
    raw = grad_h_blob(n=8)
    raw["numerics"]["t_end"] = 0.02
    raw["output"] = {"dt": 0.005}
    assert_resume_bit_identical(scene_from_dict(raw), tmp_path, 0.01, 5)
