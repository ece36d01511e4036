"""The signal-velocity artificial viscosity (Monaghan 1997; sphkit.terms.viscosity_signal):
the pair term against a NumPy twin with exact momentum and energy conservation, with
fixed and per-particle h; its plan (it replaces the Monaghan viscosity only between
phases that both ask for it); Sod's tube against the exact solution; the scene keys'
errors."""
from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sphkit.plan import assemble
from sphkit.runner import run_scene
from sphkit.scene import SceneError, load_scene, scene_from_dict
from sphkit.solver import Simulation
from sphkit.validation import sod

from test_variable_h import _perturb, gas_blob

KEY = "artificial-viscosity-signal"


def _with_signal(raw, phases, **options):
    raw = copy.deepcopy(raw)
    for name in phases:
        raw["phases"][name].setdefault("terms", {}).setdefault("add", {})[KEY] = dict(options)
    return raw


def _twin(sim, alpha, beta):
    """Dense NumPy twin: dv_i = -sum_j m_j Pi_ij grad_i W_ij, de_i = sum_j m_j Pi_ij/2
    v_ij . grad_i W_ij, Pi_ij = -alpha (c_i + c_j - beta w_ij) w_ij / (rho_i + rho_j) for
    w_ij = v_ij . x_ij / r < 0 (kernel averaged over h_i, h_j with per-particle h)."""
    F, k, dim, n = sim.F, sim.plan.kernel, sim.scene.dimension, sim.n_fluid
    h = F.h[:n] if sim.smoothing.adaptive else np.full(n, sim.scene.h)
    x, v, m, rho, c = F.x[:n], F.v[:n], F.m[:n], F.rho[:n], F.c[:n]
    dx = x[:, None] - x[None]
    r = np.linalg.norm(dx, axis=-1)
    rr = np.where(r > 0, r, 1.0)
    one = np.ones_like(rr)
    dW = np.where(r > 0, 0.5 * (k.dWdr(rr, h[:, None] * one, dim) + k.dWdr(rr, h[None, :] * one, dim)), 0.0)
    vr = np.einsum("ijd,ijd->ij", v[:, None] - v[None], dx)
    w = vr / rr
    pi = np.where(w < 0, -alpha * (c[:, None] + c[None] - beta * w) * w / (rho[:, None] + rho[None]), 0.0)
    f = m[None, :] * pi * dW / rr
    return -(f[..., None] * dx).sum(1), 0.5 * (f * vr).sum(1)


@settings(deadline=None, max_examples=4)
@given(seed=st.integers(0, 2**31 - 1), adaptive=st.booleans())
def test_signal_viscosity_equals_numpy_twin_and_conserves_momentum_and_energy(seed, adaptive):
    """Random state: the rates with the signal viscosity less those without artificial
    viscosity equal the twin (alpha = 1, beta = 2.5), and sum m dv = 0,
    sum m (v . dv + de) = 0 for the viscous part, to round-off."""
    runs = []
    for raw in (_with_signal(gas_blob(adaptive=adaptive), ["gas"], beta=2.5),
                gas_blob(adaptive=adaptive, alpha=0.0)):
        sim = Simulation(scene_from_dict(raw))
        _perturb(sim, seed, 0.1)
        sim.evaluate()
        runs.append(sim)
    on, off = runs
    n = on.n_fluid
    dv, de = on.R.dv[:n] - off.R.dv[:n], on.R.de[:n] - off.R.de[:n]
    twin_dv, twin_de = _twin(on, 1.0, 2.5)
    assert np.abs(twin_dv).max() > 0 and np.abs(twin_de).max() > 0
    np.testing.assert_allclose(dv, twin_dv, rtol=0, atol=1e-10 * np.abs(on.R.dv[:n]).max())
    np.testing.assert_allclose(de, twin_de, rtol=0, atol=1e-10 * np.abs(on.R.de[:n]).max())
    m, v = on.F.m[:n], on.F.v[:n]
    assert np.abs((m[:, None] * dv).sum(0)).max() <= 1e-12 * np.abs(m[:, None] * dv).sum()
    work = m * (np.einsum("id,id->i", v, dv) + de)
    assert abs(work.sum()) <= 1e-12 * np.abs(m * de).sum()


def _terms(plan):
    """{(phase i, phase j): {term name: equation}} of the balance stage."""
    out = {}
    for stage in plan.to_dict()["stages"]:
        for rule in stage.get("rules", []):
            for i in rule["phases_i"]:
                for j in rule["phases_j"]:
                    out[(i, j)] = {t["name"]: t["equation"] for t in rule["terms"]}
    return out


def test_it_replaces_the_monaghan_viscosity_only_where_both_phases_ask():
    both = _terms(assemble(load_scene("sod-1d", [f"phases.*.terms.add.{KEY}.beta=3"])))
    for pair in (("left", "left"), ("left", "right"), ("right", "right")):
        terms = both[pair]
        assert "artificial viscosity (signal velocity)" in terms
        assert "viscous heating (signal velocity)" in terms
        assert "Monaghan artificial viscosity" not in terms
        assert terms["energy equation"].endswith("(+ the viscous heating term)")    # the work alone
    one = _terms(assemble(load_scene("sod-1d", [f"phases.left.terms.add.{KEY}.beta=3"])))
    assert "artificial viscosity (signal velocity)" in one[("left", "left")]
    assert "Monaghan artificial viscosity" in one[("left", "right")]
    assert "Monaghan artificial viscosity" in one[("right", "right")]
    assert "signal velocity" not in str(assemble(load_scene("sod-1d")))


def test_sods_tube_matches_the_exact_solution_as_the_monaghan_viscosity_does(tmp_path):
    """dx = 0.005 (200 particles in the window 0 <= x <= 1), t = 0.2: L1 errors of rho,
    u, p within 1.25x of the Monaghan (1992) viscosity's with the scene's alpha = 1
    (measured, signal / Monaghan: rho 0.00786 / 0.00762, u 0.0191 / 0.0177, p 0.0104 /
    0.0101)."""
    errs = {}
    for label, sets in (("signal", [f"phases.*.terms.add.{KEY}.beta=3"]), ("monaghan", [])):
        scene = load_scene("sod-1d", ["numerics.dx=0.005", *sets])
        summary = run_scene(scene, tmp_path / label, overwrite=True)
        errs[label] = sod.run_errors(summary.path)
        print(label, {k: round(v, 5) for k, v in errs[label].items()})
    for q in ("rho", "u", "p"):
        assert errs["signal"][q] < 1.25 * errs["monaghan"][q]


@pytest.mark.parametrize("change, match", [
    (lambda raw: raw["phases"]["gas"]["terms"]["add"][KEY].update(beta=-1.0),
     rf"phases\.gas\.terms\.add\.{KEY}\.beta: expected a number >= 0"),
    (lambda raw: raw["phases"]["gas"].update(artificial_viscosity={"alpha": 0.0, "beta": 0.0}),
     rf"phases\.gas\.terms\.add\.{KEY}: expected a phase with artificial_viscosity alpha > 0"),
    (lambda raw: raw["phases"]["gas"]["terms"]["add"].update({"viscosity-switch": {}}),
     rf"phases\.gas\.terms\.add\.{KEY}: expected either the viscosity switch or the signal"),
    (lambda raw: raw["phases"]["gas"].update(h="grad-h"),
     rf"phases\.gas\.terms\.add\.{KEY}: expected no signal-velocity viscosity with h = 'grad-h'"),
])
def test_bad_scenes_name_the_key(change, match):
    raw = _with_signal(gas_blob(adaptive=False), ["gas"])
    change(raw)
    with pytest.raises(SceneError, match=match):
        scene_from_dict(raw)
