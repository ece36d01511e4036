"""The paper's literal choices as scene options (issue 18): the pressure smoothing form
(``pressure_smoothing_form``: "sphera", scaled by c0 dt/h, or "paper", eq. 7 as printed)
and the Shields density (``[phases.<bed>.erosion] shields_density``: "grain", or
"saturated", the paper's eq. 9 with rho^s = rho_sat). Defaults leave the plan as it was."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from sphkit.erosion.base import model_class
from sphkit.erosion.log_law import LogLaw, friction_velocity_body
from sphkit.erosion.model import Shields, shear_threshold_body
from sphkit.erosion.properties import SedimentProperties
from sphkit.erosion.shields import theta_cr_manenti_body
from sphkit.plan import assemble
from sphkit.scene import SceneError, load_scene, scene_from_dict
from sphkit.stages import MapStage
from sphkit.terms.smoothing import (PressureSmoothing, PressureSmoothingUnscaled,
                                    PressureSmoothingWalls, PressureSmoothingWallsUnscaled)

from scenes import sediment_tank


def _smoothing_ops(plan):
    stage = next(s for s in plan.stages if isinstance(s, MapStage) and s.name == "pressure smoothing")
    return [it.op for it in stage.items if isinstance(it.op, PressureSmoothing)]


def _model(scene, phase="bed"):
    e = scene.phase(phase).erosion
    return model_class(e.model).from_scene(e, scene)


# ---- defaults: the plan is the one without the keys ------------------------------------
@pytest.mark.parametrize("walls", [True, False])
def test_explicit_defaults_give_the_same_plan(walls):
    raw = sediment_tank(walls=walls)
    named = copy.deepcopy(raw)
    for p in ("water", "bed"):
        named["phases"][p]["pressure_smoothing_form"] = "sphera"
    named["phases"]["bed"]["erosion"]["shields_density"] = "grain"
    named["phases"]["bed"]["erosion"]["slope_law"] = "seminara"
    text = str(assemble(scene_from_dict(raw)))
    assert str(assemble(scene_from_dict(named))) == text
    assert "unscaled" not in text and "shields_density" not in text and "Shields density" not in text
    assert "slope_law" not in text and "paper's slope factors" not in text
    assert all(type(op) is PressureSmoothing for op in _smoothing_ops(assemble(scene_from_dict(raw))))


def test_flushing_defaults_keep_the_scaled_form_and_the_grain_density():
    scene = load_scene("flushing-2d")
    ops = _smoothing_ops(assemble(scene))
    assert len(ops) == 2 and all(type(op) is PressureSmoothingWalls for op in ops)
    dt = 9.8e-5
    for op in ops:
        assert op.params_at(dt)[0] == op.theta_p * op.c0 * dt / op.h
    m = _model(scene, "sediment")
    assert m.shields_density == "grain" and m.params()[2] == SedimentProperties().rho_grain


# ---- pressure smoothing form -----------------------------------------------------------
@pytest.mark.parametrize("walls, cls", [("semi-analytic", PressureSmoothingWallsUnscaled),
                                        ("dummy-particles", PressureSmoothingUnscaled)])
def test_paper_form_drops_the_c0_dt_over_h_factor(walls, cls):
    raw = sediment_tank()
    if walls == "semi-analytic":        # its own update class (the wall's share in S_i)
        raw["walls"] = {"model": "semi-analytic",
                        "polyline": [[0.4, 0.6], [0.0, 0.6], [0.0, 0.0], [0.4, 0.0], [0.4, 0.6]]}
    raw["phases"]["water"]["pressure_smoothing_form"] = "paper"
    plan = assemble(scene_from_dict(raw))
    ops = _smoothing_ops(plan)
    paper = [op for op in ops if type(op) is cls]
    scaled = [op for op in ops if type(op) is not cls]
    assert len(paper) == 1 and len(scaled) == 1            # the water only; the bed keeps its form
    for dt in (1e-5, 3e-4):
        p = paper[0].params_at(dt)
        assert p[0] == 0.2 and p[1:] == scaled[0].params_at(dt)[1:]
        assert scaled[0].params_at(dt)[0] == pytest.approx(0.2 * scaled[0].c0 * dt / scaled[0].h, rel=1e-15)
    text = str(plan)
    assert "unscaled, paper eq. 7 as printed" in text and "theta_p [dp_i" in text


@pytest.mark.parametrize("edit, message", [
    (lambda r: r["phases"]["water"].update(pressure_smoothing_form="printed"),
     "phases.water.pressure_smoothing_form: expected one of 'sphera', 'paper'"),
    (lambda r: r["phases"]["water"].update(pressure_smoothing_form=1),
     "phases.water.pressure_smoothing_form"),
    (lambda r: r["phases"]["water"].update(pressure_smoothing=0.0, pressure_smoothing_form="paper"),
     "phases.water.pressure_smoothing_form: expected no form without pressure smoothing"),
    (lambda r: r["phases"]["bed"]["erosion"].update(shields_density="dry"),
     "phases.bed.erosion.shields_density: expected one of 'grain', 'saturated'"),
    (lambda r: r["phases"]["bed"]["erosion"].update(shields_density=1750.0),
     "phases.bed.erosion.shields_density"),
    (lambda r: r["phases"]["bed"]["erosion"].update(slope_law="printed"),
     "phases.bed.erosion.slope_law: expected one of 'seminara', 'paper'"),
])
def test_bad_values_name_the_key(edit, message):
    raw = sediment_tank()
    edit(raw)
    with pytest.raises(SceneError, match=message.replace("(", r"\(").replace(")", r"\)")):
        scene_from_dict(raw)


def test_shields_rejects_an_unknown_density():
    with pytest.raises(ValueError, match="shields_density must be one of 'grain', 'saturated'"):
        Shields(shields_density="dry")


# ---- Shields density ---------------------------------------------------------------------
def test_saturated_density_gives_the_paper_eq9_threshold():
    """tau_c = theta_cr(Re*) (1750 - 1000) g d50 on a flat bed (k = 1), against the
    grain density's (rho_grain - 1000): same u*, same theta_cr."""
    raw = sediment_tank()
    raw["phases"]["bed"]["erosion"]["shields_density"] = "saturated"
    scene = scene_from_dict(raw)
    sat, grain = _model(scene), _model(scene_from_dict(sediment_tank()))
    s = sat.properties
    assert s.rho_sat == 1750.0 and sat.params()[2] == 1750.0
    assert grain.params()[2] == s.rho_grain == pytest.approx((1750.0 - 0.53 * 1000.0) / 0.47)
    assert sat.params()[:2] == grain.params()[:2] and sat.params()[3:] == grain.params()[3:]
    U, z, nu, rho = 0.3, 0.01, 1e-6, 1000.0
    u_star, _ = friction_velocity_body(U, z, nu, s.ks, np.asarray(LogLaw().params()))
    theta = theta_cr_manenti_body(u_star * s.d50 / nu)
    P_sat, P_grain = (np.asarray(m.params(), dtype=np.float64) for m in (sat, grain))
    tb_s, tc_s = shear_threshold_body(U, z, nu, rho, 0.0, 0.0, U, P_sat)
    tb_g, tc_g = shear_threshold_body(U, z, nu, rho, 0.0, 0.0, U, P_grain)
    assert tb_s == tb_g
    assert tc_s == pytest.approx(theta * (1750.0 - 1000.0) * s.g * s.d50, rel=1e-12)
    assert tc_g == pytest.approx(theta * (s.rho_grain - 1000.0) * s.g * s.d50, rel=1e-12)
    assert tc_s / tc_g == pytest.approx(750.0 / (s.rho_grain - 1000.0), rel=1e-12)
    # the onset speed falls with the threshold
    assert sat.critical_speed(z) < grain.critical_speed(z)


def test_saturated_density_shows_in_the_plan():
    raw = sediment_tank()
    raw["phases"]["bed"]["erosion"]["shields_density"] = "saturated"
    text = str(assemble(scene_from_dict(raw)))
    assert "shields_density = 'saturated'" in text and "the paper's eq. 9 as printed" in text


# ---- slope law -----------------------------------------------------------------------------
def test_paper_slope_law_is_the_product_of_the_papers_factors():
    """slope_law = "paper": tau_c = k_beta(beta) k_gamma(gamma) tau_c0 (the reference
    README's factors); equal to Seminara's combined k where gamma = 0 (every 2D bed), and
    different where both angles are non-zero."""
    from sphkit.erosion.slope import k_beta_body, k_gamma_body
    seminara, paper = Shields(), Shields(slope_law="paper")
    phi = seminara.properties.phi
    flat = np.asarray(Shields(slope=False).params())
    U, z, nu, rho = 0.3, 0.01, 1e-6, 1000.0
    tau_c0 = shear_threshold_body(U, z, nu, rho, 0.0, 0.0, U, flat)[1]
    P, Q = np.asarray(paper.params()), np.asarray(seminara.params())
    for beta, gamma in ((0.2, 0.0), (-0.3, 0.0), (0.1, 0.25), (-0.2, 0.3), (0.0, 0.4)):
        got = shear_threshold_body(U, z, nu, rho, beta, gamma, U, P)[1]
        assert got == pytest.approx(k_beta_body(beta, phi) * k_gamma_body(gamma, phi) * tau_c0, rel=1e-14)
        if gamma == 0.0:
            assert got == pytest.approx(shear_threshold_body(U, z, nu, rho, beta, gamma, U, Q)[1], rel=1e-14)
    ours = shear_threshold_body(U, z, nu, rho, 0.1, 0.25, U, Q)[1]
    assert ours != pytest.approx(shear_threshold_body(U, z, nu, rho, 0.1, 0.25, U, P)[1], rel=1e-3)
    plan = str(assemble(load_scene("flushing-3d", ["phases.sediment.erosion.slope_law=paper"])))
    assert "the paper's slope factors k_beta k_gamma" in plan and "slope_law = 'paper'" in plan
