"""Every generated loop against a slow, obviously-correct NumPy twin.

The twins sum over all pairs with dense (N, N) arrays and the NumPy kernels/EOS; the
loops use the cell list, the generated code and the numba bodies. Randomised states
(hypothesis) make sure every branch (approaching/receding pairs, phases) is exercised.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sphkit.scene import scene_from_dict
from sphkit.solver import Simulation

from scenes import liquid_box, with_gas


def _perturb(sim, seed, *, dx):
    rng = np.random.default_rng(seed)
    n = sim.n_fluid
    sim.F.x[:n] += rng.uniform(-0.2, 0.2, size=sim.F.x[:n].shape) * dx
    sim.F.v[:n] = rng.normal(size=sim.F.v[:n].shape)
    sim.F.rho[:n] *= 1.0 + rng.uniform(-0.02, 0.02, size=n)
    if len(sim.F.e):
        sim.F.e[:n] *= 1.0 + rng.uniform(-0.3, 0.3, size=n)


def _pairs(sim):
    """Dense geometry of all pairs: dx_ij, r, W, dW/dr and the in-support mask."""
    F, s, k = sim.F, sim.scene, sim.plan.kernel
    x = F.x
    dx = x[:, None, :] - x[None, :, :]
    r = np.sqrt((dx**2).sum(-1))
    mask = (r > 0) & (r < k.support * s.h)
    rr = np.where(mask, r, 1.0)
    W = np.where(mask, k.W(rr, s.h, s.dimension), 0.0)
    dW = np.where(mask, k.dWdr(rr, s.h, s.dimension), 0.0)
    return dx, rr, mask, W, dW


def _twin_rates(sim):
    """Continuity, momentum (pressure + AV + laminar), XSPH and energy, summed densely."""
    F, s = sim.F, sim.scene
    dx, r, mask, W, dW = _pairs(sim)
    n, h = sim.n_fluid, s.h
    m, rho, p, c, v = F.m, F.rho, F.p, F.c, F.v
    vij = v[:, None, :] - v[None, :, :]
    vr = (vij * dx).sum(-1)
    grad = dW[..., None] * dx / r[..., None]                           # grad_i W_ij
    out = {}
    out["drho"] = (m[None, :] * (vij * grad).sum(-1)).sum(1)
    pp = p[:, None] / rho[:, None] ** 2 + p[None, :] / rho[None, :] ** 2
    dv = -(m[None, :, None] * pp[..., None] * grad).sum(1)
    ph = s.phases[0]
    alpha, beta = ph.alpha, ph.beta
    mu = h * vr / (r**2 + 0.01 * h * h)
    Pi = np.where(vr < 0, (-alpha * 0.5 * (c[:, None] + c[None, :]) * mu + beta * mu**2)
                  / (0.5 * (rho[:, None] + rho[None, :])), 0.0)
    dv += -(m[None, :, None] * Pi[..., None] * grad).sum(1)
    if len(F.mu):
        mui, muj = F.mu[:, None], F.mu[None, :]
        mubar = np.where(mui + muj > 0, 2 * mui * muj / np.where(mui + muj > 0, mui + muj, 1), 0)
        f = m[None, :] * 2 * mubar / (rho[:, None] * rho[None, :]) * dW * r / (r**2 + 0.01 * h * h)
        dv += (f[..., None] * vij).sum(1)
    if s.gravity and any(s.gravity):
        dv += np.asarray(s.gravity)
    out["dv"] = dv
    if ph.xsph:
        f = ph.xsph * m[None, :] / (0.5 * (rho[:, None] + rho[None, :])) * W
        out["xsph"] = -(f[..., None] * vij).sum(1)          # eps sum m_j/rhobar W (v_j - v_i)
    return {k: a[:n] for k, a in out.items()}


def _eos_twin(sim):
    F = sim.F
    for k, phase in enumerate(sim.scene.phases):
        lo, hi = sim.ranges[k]
        e = F.e[lo:hi] if phase.eos.needs_energy else None
        yield slice(lo, hi), phase.eos.pressure(F.rho[lo:hi], e), phase.eos.sound_speed(F.rho[lo:hi], e)


CASES = {
    "inviscid": dict(alpha=0.0),
    "artificial viscosity": dict(alpha=0.3, beta=1.0),
    "laminar": dict(viscosity=5.0),
    "xsph + gravity": dict(xsph=0.4, gravity=(0.0, -9.81), alpha=0.1),
    "3D all": dict(dim=3, n=4, alpha=0.2, beta=0.5, viscosity=2.0, gravity=(0.0, 0.0, -9.81)),
    "1D cubic": dict(dim=1, n=12, alpha=0.5, beta=1.0, kernel="cubic"),
    "quintic": dict(alpha=0.2, kernel="quintic"),
}


@pytest.mark.parametrize("case", list(CASES))
@settings(deadline=None, max_examples=6)
@given(seed=st.integers(0, 2**31 - 1))
def test_balance_equations_equal_numpy_twin(case, seed):
    raw = liquid_box(**CASES[case])
    sim = Simulation(scene_from_dict(raw))
    _perturb(sim, seed, dx=raw["numerics"]["dx"])
    sim.evaluate()
    for sl, p, c in _eos_twin(sim):
        np.testing.assert_allclose(sim.F.p[sl], p, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(sim.F.c[sl], c, rtol=1e-12)
    twin = _twin_rates(sim)
    n = sim.n_fluid
    for name, expected in twin.items():
        got = getattr(sim.R, name)[:n]
        scale = np.abs(expected).max() + 1e-300
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-11 * scale, err_msg=name)


@settings(deadline=None, max_examples=5)
@given(seed=st.integers(0, 2**31 - 1))
def test_momentum_is_conserved_to_round_off(seed):
    """Pressure + artificial viscosity are pairwise antisymmetric: sum_i m_i dv_i = 0."""
    raw = liquid_box(alpha=0.5, beta=1.0, n=8)
    sim = Simulation(scene_from_dict(raw))
    _perturb(sim, seed, dx=raw["numerics"]["dx"])
    sim.evaluate()
    m, dv = sim.F.m, sim.R.dv
    total = (m[:, None] * dv).sum(0)
    scale = (m[:, None] * np.abs(dv)).sum(0)
    assert np.all(np.abs(total) <= 1e-13 * scale)


@settings(deadline=None, max_examples=5)
@given(seed=st.integers(0, 2**31 - 1))
def test_total_energy_rate_vanishes_with_gas(seed):
    """With the energy equation, d/dt sum m (e + v^2/2) = 0 exactly (semi-discrete)."""
    raw = with_gas(liquid_box(n=8, alpha=0.0), center=[0.4, 0.4], radius=0.25)
    raw["phases"].pop("water")
    raw["phases"]["gas"]["regions"] = [{"shape": "box", "lower": [0, 0], "upper": [0.8, 0.8]}]
    sim = Simulation(scene_from_dict(raw))
    _perturb(sim, seed, dx=0.1)
    sim.evaluate()
    F, R = sim.F, sim.R
    kinetic = (F.m * (F.v * R.dv).sum(1)).sum()
    internal = (F.m * R.de).sum()
    assert abs(kinetic + internal) <= 1e-12 * (abs(kinetic) + abs(internal))


def test_dummy_walls_equal_numpy_twin():
    """Adami et al. (2012) wall pressure and no-slip velocity from the fluid around them."""
    raw = liquid_box(gravity=(0.0, -9.81), walls=True, viscosity=1.0, alpha=0.1)
    sim = Simulation(scene_from_dict(raw))
    _perturb(sim, 7, dx=0.1)
    sim.evaluate()
    F, n = sim.F, sim.n_fluid
    dx, r, mask, W, dW = _pairs(sim)
    Wwf = W[n:, :n]
    s = Wwf.sum(1)
    g = np.asarray(sim.scene.gravity)
    p_expected = np.where(s > 0, ((Wwf * F.p[None, :n]).sum(1)
                                  + ((Wwf * F.rho[None, :n])[..., None] * dx[n:, :n]).sum(1) @ g)
                          / np.where(s > 0, s, 1), 0.0)
    assert (s > 0).sum() > 10
    np.testing.assert_allclose(F.p[n:], p_expected, rtol=1e-12, atol=1e-9)
    vw = np.where(s[:, None] > 0, -(Wwf[..., None] * F.v[None, :n]).sum(1) / np.where(s > 0, s, 1)[:, None], 0.0)
    np.testing.assert_allclose(F.vw[n:], vw, rtol=1e-12, atol=1e-12)
    eos = sim.scene.phases[0].eos
    np.testing.assert_allclose(F.rho[n:], eos.density(F.p[n:]), rtol=1e-12)


def test_wall_rows_far_from_the_fluid_are_left_out_without_changing_anything():
    """The dummy-wall stages sum over fluid neighbours only, so Simulation.gather_rows
    leaves out the wall particles without a fluid particle in their list (most of the
    dam-break tank): every field and rate is bit-identical to an evaluation over all
    wall rows."""
    from sphkit.scene import load_scene
    sims = [Simulation(load_scene("dam-break-2d", ["numerics.dx=0.05"])) for _ in range(2)]
    sims[1]._walls_read_walls = True            # the general case: every wall row
    for sim in sims:
        for _ in range(3):
            sim.step()
    near, every = sims[0].gather_rows("walls"), sims[1].gather_rows("walls")
    assert len(every) == sims[0].n - sims[0].n_fluid and 0 < len(near) < 0.5 * len(every)
    for name in ("x", "v", "rho", "p", "vw"):
        assert np.array_equal(getattr(sims[0].F, name), getattr(sims[1].F, name)), name
    for name in ("drho", "dv", "sw", "swp", "swr"):
        assert np.array_equal(getattr(sims[0].R, name), getattr(sims[1].R, name)), name


def test_pressure_smoothing_equals_numpy_twin():
    raw = liquid_box(smoothing=0.2, alpha=0.1)
    sim = Simulation(scene_from_dict(raw))
    _perturb(sim, 3, dx=0.1)
    sim.dt_prev = 1e-3
    F, n = sim.F, sim.n_fluid
    eos, h = sim.scene.phases[0].eos, sim.scene.h
    p0 = eos.pressure(F.rho.copy())
    dx, r, mask, W, dW = _pairs(sim)
    V = F.m / F.rho
    k = sim.plan.kernel
    w0 = k.sigma(2) / h**2 * float(k.W(np.array([0.0]), 1.0, 2)[0] / k.sigma(2))
    S = (V[None, :] * W).sum(1) + V * w0
    dp = (V[None, :] * W * (p0[None, :] - p0[:, None])).sum(1)
    theta = 0.2 * eos.reference_sound_speed() * 1e-3 / h
    p_expected = p0 + theta * (dp + (0.0 - p0) * (1 - S))
    sim.evaluate()
    np.testing.assert_allclose(F.p[:n], p_expected[:n], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(F.rho[:n], eos.density(p_expected[:n]), rtol=1e-12)


def test_pressure_smoothing_next_to_semi_analytic_walls_equals_numpy_twin():
    """The wall-aware form (sphkit.terms.smoothing): neighbours' pressures shifted
    hydrostatically to x_i, the wall's share Omega_i in the support, and only a
    support deficit (free surface) pulls towards p_ref."""
    from sphkit.scene import load_scene
    scene = load_scene("hydrostatic-2d", ["walls.model=semi-analytic", "numerics.dx=0.1",
                                          "phases.water.pressure_smoothing=0.2"])
    sim = Simulation(scene)
    _perturb(sim, 5, dx=0.1)
    sim.dt_prev = 1e-3
    F, n = sim.F, sim.n_fluid
    eos, h = sim.scene.phases[0].eos, sim.scene.h
    p0 = eos.pressure(F.rho.copy())
    dx, r, mask, W, dW = _pairs(sim)
    V = F.m / F.rho
    k = sim.plan.kernel
    w0 = float(k.W(np.array([0.0]), h, 2)[0])
    g = np.array([0.0, -9.81])
    S = (V[None, :] * W).sum(1) + V * w0
    shifted = p0[None, :] + F.rho[None, :] * (dx @ g) - p0[:, None]     # p_j + rho_j g.(x_i - x_j) - p_i
    dp = (V[None, :] * W * shifted).sum(1)
    sim.evaluate()
    omega = sim.R.om[:n].copy()
    assert omega.max() > 0.3 and omega.min() == 0.0      # walls next to some particles only
    theta = 0.2 * eos.reference_sound_speed() * 1e-3 / h
    p_expected = p0 + theta * (dp + (0.0 - p0) * np.maximum(0.0, 1 - S - omega))
    np.testing.assert_allclose(F.p[:n], p_expected[:n], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(F.rho[:n], eos.density(p_expected[:n]), rtol=1e-12)


def test_results_do_not_depend_on_thread_count():
    import numba
    raw = liquid_box(alpha=0.2, viscosity=1.0, gravity=(0.0, -9.81), walls=True, n=10)
    out = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        sim = Simulation(scene_from_dict(raw))
        _perturb(sim, 11, dx=0.1)
        for _ in range(3):
            sim.step()
        out.append(sim.F.x.copy())
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert np.array_equal(out[0], out[1])
