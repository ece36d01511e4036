"""The 1D gas | Tait-water Riemann problem (scene gas-water-1d: Manenti et al.'s TNT
products at 2.8 GPa against water, gamma_W = 7, h = 1.3 dx, alpha 0.2, beta 10) against
the exact solution: plateau pressure between the contact and the liquid shock, and the
liquid shock position, with both energy forms of the gas.

Measured (benchmarks/results/GAS_WATER_1D.md, t = 20 us): plateau error -0.13 % / -0.10 %
/ -0.01 % at dx = 0.5 / 0.25 / 0.125 mm (both forms within 0.006 % of each other); over
t = 12.5-30 us at dx = 0.5 mm it stays within -0.12 % to -0.33 % (post-shock ringing).
The shock lags by a constant 1.34-1.50 dx (a start-up offset: the problem has no length
scale but dx, so the error in metres halves with dx).  At dx = 1 mm the band holds 43
particles with a 7 % ringing scatter and the plateau error moves between -0.16 % and
-1.4 % in time: too coarse for a bound, recorded only."""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.eos import Tait
from sphkit.validation import gas_water
from sphkit.validation.riemann_gas_liquid import Gas, Liquid, sample, star_state

FORMS = list(gas_water.ENERGY_FORMS)


def test_scene_states_are_the_explosion_scenes():
    """The scene's states: TNT products p = (gamma - 1) rho0 e0 = 2.797 GPa, water at rest;
    the symmetric form replaces the gas's energy equation."""
    from sphkit.plan import assemble

    gas, liquid = gas_water.exact_states(gas_water.scene())
    assert gas.p == pytest.approx(0.4 * 1630.0 * 4.29e6, rel=1e-14) and gas.rho == 1630.0
    assert (liquid.eos.rho0, liquid.eos.c0, liquid.eos.gamma, liquid.p) == (1000.0, 1500.0, 7.0, 0.0)
    names = assemble(gas_water.scene(energy="symmetric")).term_names()
    assert "energy equation (symmetric)" in names and "energy equation" not in names
    with pytest.raises(ValueError, match="energy"):
        gas_water.scene(energy="entropy")


def test_measure_on_the_exact_solution():
    """Sampled at particle positions, the exact solution gives a plateau equal to p*
    and a shock within the spacing of the exact one (the half-way crossing of a jump
    between two particles lies between them)."""
    gas = Gas(1630.0, 0.0, 0.4 * 1630.0 * 4.29e6, 1.4)
    liquid = Liquid(Tait(rho0=1000.0, c0=1500.0, gamma=7.0), 1000.0)
    t, dx = 2e-5, 2.5e-4
    x = np.arange(-0.05, 0.08, dx) + 0.37 * dx
    _, _, p, w = sample(gas, liquid, x, t)
    m = gas_water.measure(x, p, x < w["contact"], t, 1.3 * dx, dx, gas, liquid)
    assert m["plateau_error"] == pytest.approx(0.0, abs=1e-14)
    assert m["gas_plateau_error"] == pytest.approx(0.0, abs=1e-14)
    assert abs(m["shock_error_dx"]) < 1.0
    assert m["p_star"] == star_state(gas, liquid).p


@pytest.mark.parametrize("energy", FORMS)
def test_plateau_and_shock_at_half_a_millimetre(energy):
    """dx = 0.5 mm, 360 particles, ~500 steps: plateau within 0.5 % of p* (measured
    -0.13 %, -0.12 to -0.33 % over 12.5-30 us), the gas's star pressure within 0.3 %
    (measured +0.005 %), the shock behind the exact one by less than 2 dx (1.38 dx)."""
    r = gas_water.run(gas_water.scene(5e-4, energy))
    assert r["t"] == pytest.approx(2e-5)
    assert abs(r["plateau_error"]) < 5e-3
    assert abs(r["gas_plateau_error"]) < 3e-3
    assert -2.0 < r["shock_error_dx"] < 0.0


@pytest.mark.parametrize("mode", ["adaptive", "grad-h"])
def test_variable_h_gas_beside_fixed_h_water(mode):
    """The gas with per-particle h beside the fixed-h Tait water, dx = 0.5 mm
    (benchmarks/results/GAS_WATER_1D.md, session 12): the same bounds as with one h.
    Measured: adaptive plateau +0.11 %, gas -0.22 %, shock -1.47 dx; grad-h -0.20 %,
    +0.29 %, -1.44 dx (at 0.125 mm: grad-h -0.026 % and +0.079 %, converging)."""
    r = gas_water.run(gas_water.scene(5e-4, "compatible", [f"phases.gas.h={mode}"]))
    assert r["t"] == pytest.approx(2e-5)
    assert abs(r["plateau_error"]) < 5e-3
    assert abs(r["gas_plateau_error"]) < 5e-3
    assert -2.0 < r["shock_error_dx"] < 0.0


@pytest.mark.slow
def test_convergence_with_both_energy_forms():
    """dx = 0.5, 0.25, 0.125 mm with each energy form: the plateau within 0.5 % at every
    resolution and within 0.1 % at the finest (measured -0.13, -0.10, -0.01 %); the shock
    error in metres at least 1/0.6 times smaller per halving of dx (measured 0.50, 0.48:
    first order, a constant ~1.4 dx lag); the two forms' plateaus within 0.02 % of each
    other (measured <= 0.006 %: the gas's pressure work differs only at the contact)."""
    dxs = (5e-4, 2.5e-4, 1.25e-4)
    rows = {form: [gas_water.run(gas_water.scene(dx, form)) for dx in dxs] for form in FORMS}
    for form, rs in rows.items():
        for r in rs:
            print(f"{form} dx {r['dx']:.3g}: plateau {100 * r['plateau_error']:+.3f} %, gas "
                  f"{100 * r['gas_plateau_error']:+.3f} %, shock {r['shock_error_dx']:+.2f} dx, "
                  f"{r['particles']} particles, {r['steps']} steps, {r['stepping_seconds']:.1f} s")
            assert abs(r["plateau_error"]) < 5e-3 and abs(r["gas_plateau_error"]) < 3e-3
        assert abs(rs[-1]["plateau_error"]) < 1e-3
        assert abs(rs[-1]["plateau_error"]) < abs(rs[0]["plateau_error"])
        for coarse, fine in zip(rs, rs[1:]):
            assert abs(fine["shock_error"]) < 0.6 * abs(coarse["shock_error"])
    for a, b in zip(*rows.values()):
        assert abs(a["plateau_error"] - b["plateau_error"]) < 2e-4


@pytest.mark.parametrize("h_over_d", [0.8, 0.87, 1.3, 2.0])
def test_lattice_pressure_factor_is_the_pair_sum_across_a_point(h_over_d):
    """R = (momentum per unit time through a point of a uniform lattice) / p, by the
    explicit double sum over particles left and right of the point, m = rho D, p = 1 Pa,
    rho = 1 kg/m3; R -> 1 when h/D is large."""
    from sphkit.kernels import QuinticSpline

    k, D = QuinticSpline(), 1e-3
    h = h_over_d * D
    xs = (np.arange(-12, 12) + 0.5) * D
    left, right = xs[xs < 0], xs[xs > 0]
    r = right[None, :] - left[:, None]
    flux = np.sum(D * D * 2.0 * np.abs(k.dWdr(r, h, 1)))
    assert gas_water.lattice_pressure_factor(k, h, D) == pytest.approx(flux, rel=1e-13)
    assert gas_water.lattice_pressure_factor(k, 4.0 * D, D) == pytest.approx(1.0, abs=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize("h_over_dx", [1.3, 2.0])
def test_plateau_offset_across_the_contact_is_the_lattice_flux_error(h_over_dx):
    """gamma_W = 1.4 (the crown scene's other water; the gas expands to a spacing of
    1.63 dx): the gas's and the water's plateaus differ by the ratio of their lattice
    momentum fluxes R_water / R_gas (sphkit.validation.gas_water), 1.0099 at h = 1.3 dx
    (measured 1.0097: gas +0.66 %, water -0.30 %, at every dx) and 0.9989 at h = 2 dx
    (measured 0.9982), to within 0.15 %.  This is the known offset of the fixed-h scene
    at this density ratio, not a bound: a scheme that removes it (h following the gas's
    spacing) should change this test."""
    scene = gas_water.scene(1.25e-4, sets=["phases.water.eos.gamma=1.4",
                                           f"numerics.h_over_dx={h_over_dx}"])
    r = gas_water.run(scene)
    measured = (1.0 + r["gas_plateau_error"]) / (1.0 + r["plateau_error"])
    predicted = gas_water.contact_pressure_ratio(scene)
    print(f"h = {h_over_dx} dx: plateaus gas {100 * r['gas_plateau_error']:+.3f} %, water "
          f"{100 * r['plateau_error']:+.3f} %; ratio {measured:.5f}, predicted {predicted:.5f}")
    assert measured == pytest.approx(predicted, abs=1.5e-3)


def test_run_file_metrics(tmp_path):
    """The same measure from a run file written by the runner (`sphkit simulate
    gas-water-1d`), with the scene read back from the file: dx = 0.5 mm as above."""
    from sphkit.runner import run_scene

    summary = run_scene(gas_water.scene(5e-4), tmp_path / "gw")
    m = gas_water.run_metrics(summary.path)
    assert m["t"] == pytest.approx(2e-5) and m["dx"] == 5e-4
    assert abs(m["plateau_error"]) < 5e-3 and -2.0 < m["shock_error_dx"] < 0.0
    assert gas_water.main([str(summary.path)]) == 0
