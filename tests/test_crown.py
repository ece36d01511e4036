"""The underwater charge in a rigid box (explosion-crown-2d) at a resolution CI affords:
the GPa end of "hard cases stay numerically stable".

At dx = 0.01 m (about 470 particles, 150-300 steps) both gamma_W = 7 and gamma_W = 1.4 must
run to 0.2 ms with nothing non-finite and every particle inside the box, and the wall gauge
must see the reflected shock. gamma_W = 1.4 used to lose water through the wall at
0.082 ms (issue 4): the wall lacked the quadratic (beta) part of the artificial viscosity
(sphkit.boundaries.sa_beta). The stiffer water (gamma_W = 7) must give the higher, earlier
reflected peak (Manenti et al. sec. 5.2).
"""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.runner import run_scene
from sphkit.scene import load_scene
from sphkit.validation.crown import energy_history, gauge_peaks

DX = 0.01


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for gamma in (7.0, 1.4):
        scene = load_scene("explosion-crown-2d", [f"numerics.dx={DX}", f"phases.water.eos.gamma={gamma}"])
        summary = run_scene(scene, tmp_path_factory.mktemp(f"crown-{gamma}"), overwrite=True)
        out[gamma] = scene, summary
    return out


@pytest.mark.parametrize("gamma", [7.0, 1.4])
def test_crown_runs_to_0_2_ms_inside_the_box(runs, gamma):
    scene, summary = runs[gamma]
    assert summary.t == pytest.approx(2.0e-4)      # no particle through a wall, nothing non-finite
    peaks = gauge_peaks(summary.path)
    wall = peaks["transverse-wall"]
    # The water reaches the wall and the reflected peak is GPa-scale (paper: ~1 GPa at
    # ~0.07 ms). Measured at dx = 0.01 with the scene's adaptive h for the charge:
    # gamma_W = 7 1.99 GPa at 0.090 ms, gamma_W = 1.4 0.93 GPa at 0.098 ms (fixed h: 2.00 GPa
    # at 0.088 ms, 0.94 GPa at 0.097 ms; dx = 0.005: 3.3 GPa at 0.087 ms, 1.8 GPa at 0.098 ms).
    assert 0.05e-3 < wall["t_peak"] < 0.12e-3
    assert 0.5e9 < wall["peak"] < 10e9
    hist = energy_history(summary.path, water_phase=1, water_eos=scene.phase("water").eos)
    assert np.all(np.isfinite(hist["total"]))
    # Mechanical energy only falls (AV and XSPH in the liquid, which stores no heat):
    assert hist["total"][-1] < hist["total"][0]


def test_stiffer_water_gives_the_higher_earlier_reflected_peak(runs):
    stiff = gauge_peaks(runs[7.0][1].path)["transverse-wall"]
    soft = gauge_peaks(runs[1.4][1].path)["transverse-wall"]
    assert stiff["peak"] > 1.3 * soft["peak"]
    assert stiff["t_peak"] < soft["t_peak"]
