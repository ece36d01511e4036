"""Validation against exact and experimental references (../shared/reference/README.md).

Default runs are coarse and short so the suite stays fast; the ``slow`` ones are the
full-length cases quoted in the closing notes (select them with ``-m slow``).
"""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.runner import run_scene
from sphkit.scene import load_scene
from sphkit.validation import dam_break, hydrostatic

RHO0, G, H = 1000.0, 9.81, 1.0        # hydrostatic-2d: 1 m of water
A = 1.0                               # dam-break-2d: column width [m]


def _hydrostatic(tmp_path, dx, t_end, extra=()):
    scene = load_scene("hydrostatic-2d", [f"numerics.dx={dx}", f"numerics.t_end={t_end}",
                                          "output.dt=0.5", *extra])
    summary = run_scene(scene, tmp_path / "hs")     # raises if a particle crosses a wall
    return summary, hydrostatic.history(summary.path, rho0=RHO0, g=G, H=H)


def test_hydrostatic_tank_stays_at_rest(tmp_path):
    summary, h = _hydrostatic(tmp_path, dx=0.05, t_end=5.0)
    assert summary.t == pytest.approx(5.0)
    e_pot = 0.5 * RHO0 * G * H**2 * 1.0            # potential energy scale per metre [J/m]
    assert h["kinetic"].max() < 1e-4 * e_pot         # spurious motion is small ...
    assert h["vmax"].max() < 0.02 * np.sqrt(G * H)   # ... and slow
    assert h["rms_deep"][-1] < 0.05                  # pressure within 5 % rho g H (rms)


@pytest.mark.slow
def test_hydrostatic_tank_100_free_fall_times(tmp_path):
    """100 sqrt(H/g) = 32 s at the scene's own resolution (dx = 0.02 m)."""
    summary, h = _hydrostatic(tmp_path, dx=0.02, t_end=32.0)
    e_pot = 0.5 * RHO0 * G * H**2
    late = h["time"] > 22.0
    assert h["kinetic"].max() < 1e-4 * e_pot
    assert h["kinetic"][late].max() < 0.1 * h["kinetic"].max()   # decays, does not grow
    assert h["rms_deep"][-1] < 0.03
    print(f"hydrostatic dx=0.02: {summary.steps} steps {summary.wall_seconds:.0f} s; "
          f"final rms {h['rms'][-1]:.4f} deep {h['rms_deep'][-1]:.4f} max {h['max'][-1]:.4f}; "
          f"KE max {h['kinetic'].max():.3e} final {h['kinetic'][-1]:.3e} J/m")


def _front_errors(tmp_path, dx, t_end):
    scene = load_scene("dam-break-2d", [f"numerics.dx={dx}", f"numerics.t_end={t_end}"])
    summary = run_scene(scene, tmp_path / f"db{dx}")
    T, Z = dam_break.front_history(summary.path, a=A, dx=dx)
    return summary, {name: dam_break.front_error(T, Z, ref, z_max=3.9)
                     for name, ref in dam_break.reference_curves().items()}


def test_dam_break_front_follows_experiments(tmp_path):
    summary, errors = _front_errors(tmp_path, dx=0.05, t_end=0.6)
    ko = errors["Koshizuka & Oka 1996"]
    mm = errors["Martin & Moyce 1952, a = 0.0572 m"]
    assert ko["n"] >= 6 and mm["n"] >= 3
    assert ko["mean_rel"] < 0.10 and mm["mean_rel"] < 0.12


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.04, 0.03, 0.02])
def test_dam_break_front_at_three_resolutions(tmp_path, dx):
    summary, errors = _front_errors(tmp_path, dx=dx, t_end=0.8)
    for name, e in errors.items():
        print(f"dam break dx={dx}: {name}: n={e['n']} mean |dZ| {e['mean_abs']:.3f} "
              f"max {e['max_abs']:.3f} rel {e['mean_rel']:.3f} bias {e['bias']:+.3f} "
              f"({summary.steps} steps, {summary.wall_seconds:.0f} s)")
    assert errors["Koshizuka & Oka 1996"]["mean_rel"] < 0.08
