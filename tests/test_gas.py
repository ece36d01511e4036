"""Gas dynamics: Sod's shock tube against the exact Riemann solver, and the detonated
charge expanding into vacuum (energy conservation, monotone acceleration)."""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.io import open_run
from sphkit.runner import run_scene
from sphkit.scene import load_scene
from sphkit.validation import riemann, sod


def test_exact_riemann_solver_matches_toro_sod_values():
    s = riemann.star_state(sod.LEFT, sod.RIGHT, 1.4)
    assert (s.p, s.u, s.rho_left, s.rho_right) == pytest.approx((0.30313, 0.92745, 0.42632, 0.26557), abs=5e-6)
    w = riemann.wave_positions(sod.LEFT, sod.RIGHT, 1.4, 0.2, 0.5)
    assert (w["head"], w["tail"], w["contact"], w["shock"]) == pytest.approx(
        (0.26336, 0.48595, 0.68549, 0.85043), abs=5e-6)


def test_exact_riemann_solver_conserves_across_the_shock():
    """Rankine-Hugoniot: mass flux through the right shock is continuous."""
    s = riemann.star_state(sod.LEFT, sod.RIGHT, 1.4)
    S = riemann.wave_positions(sod.LEFT, sod.RIGHT, 1.4, 1.0, 0.0)["shock"]
    rr, ur, _ = sod.RIGHT
    assert s.rho_right * (s.u - S) == pytest.approx(rr * (ur - S), rel=1e-12)


def _sod(tmp_path, dx):
    summary = run_scene(load_scene("sod-1d", [f"numerics.dx={dx}"]), tmp_path / f"sod{dx}")
    return summary, sod.run_errors(summary.path)


def test_sod_shock_tube_l1_errors(tmp_path):
    summary, e = _sod(tmp_path, 0.005)
    assert summary.t == pytest.approx(0.2)
    assert e["rho"] < 0.010 and e["u"] < 0.025 and e["p"] < 0.013   # measured 0.0075, 0.018, 0.0099


@pytest.mark.slow
def test_sod_converges_with_resolution(tmp_path):
    rows = []
    for dx in (0.01, 0.005, 0.0025, 0.00125):
        summary, e = _sod(tmp_path, dx)
        rows.append((dx, e, summary))
        print(f"sod dx={dx}: L1 rho {e['rho']:.4f} u {e['u']:.4f} p {e['p']:.4f}; "
              f"{summary.fluid_particles} particles, {summary.steps} steps, {summary.wall_seconds:.1f} s")
    for (_, coarse, _), (_, fine, _) in zip(rows, rows[1:]):
        assert fine["rho"] < 0.7 * coarse["rho"] and fine["p"] < 0.7 * coarse["p"]   # ~first order


def test_charge_in_vacuum_conserves_energy(tmp_path):
    summary = run_scene(load_scene("explosion-vacuum-2d", ["numerics.t_end=3.0e-5"]), tmp_path / "vac")
    with open_run(summary.path) as run:
        energy, vrms = [], []
        for k in range(run.n_frames):
            f = run.frame(k)
            m = f["mass"].astype(float)
            v2 = np.sum(f["velocity"].astype(float) ** 2, axis=1)
            energy.append(np.sum(m * (f["internal_energy"] + 0.5 * v2)))
            vrms.append(np.sqrt(np.sum(m * v2) / m.sum()))
            assert np.all(np.isfinite(f["pressure"]))
    energy = np.array(energy)
    assert abs(energy[-1] / energy[0] - 1) < 1e-3          # symplectic + energy equation
    assert np.all(np.diff(vrms) > 0)                       # internal energy keeps turning kinetic
    assert vrms[-1] < np.sqrt(2 * 4.29e6)                  # bounded by sqrt(2 e0) = 2929 m/s
