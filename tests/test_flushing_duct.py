"""The flushing scenes with a bottom-outlet duct (flushing-duct-2d, -3d; issue 18 item 1):
the particles their headers count, the bed carried on through the intake, and short runs
in which the water and the eroded bed go down the duct and out at its far end."""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.scene import load_scene
from sphkit.solver import Simulation

L, DUCT_END, FLOOR, ROOF = 0.41, 0.61, 0.10, 0.20      # reservoir length, duct [m]
WALLS_END = DUCT_END + 0.06     # floor and roof run on past the buffer's start (scene header)
BUFFER = 0.03
DX = 0.01


def _expected_counts():
    """(all particles, bed grains) of one 2D section from the header's geometry: the
    reservoir's 41 columns of 16 bed + 64 water rows; the duct's and buffer's 23 columns
    of 6 bed rows (0.10..0.16 m) and 4 water rows (0.16..0.20 m)."""
    cols_res = round(L / DX)
    cols_duct = round((DUCT_END + BUFFER - L) / DX)
    bed_rows, water_rows = 16, round((0.8 - 0.16) / DX)
    duct_bed, duct_water = round((0.16 - FLOOR) / DX), round((ROOF - 0.16) / DX)
    bed = cols_res * bed_rows + cols_duct * duct_bed
    return bed + cols_res * water_rows + cols_duct * duct_water, bed


def _duct_rows(x, vertical):
    return (x[:, 0] > L) & (x[:, 0] < DUCT_END), x[:, vertical]


def test_flushing_duct_2d_counts_and_plan():
    """3510 particles (the header's count, +6.4 % over the paper's 3300), every bed
    grain held at t = 0, the duct's contents between its floor and roof."""
    sim = Simulation(load_scene("flushing-duct-2d"))
    n, bed = _expected_counts()
    assert sim.n == sim.n_fluid == n == 3510
    counts = sim.runtime("sediment").counts()
    assert counts["hidden"] + counts["exposed"] == bed and counts["eroded"] == counts["drained"] == 0
    x = sim.F.x[: sim.n_fluid]
    duct, z = _duct_rows(x, 1)
    assert duct.sum() == 20 * 10
    assert (z[duct] > FLOOR).all() and (z[duct] < ROOF).all()
    sed = sim.runtime("sediment").sediment
    assert (z[duct & sed] < 0.165).all() and (z[duct & ~sed] > 0.16).all()
    names = {s.name for s in sim.plan.stages}
    assert {"erosion criterion (Shields)", "bed grains held", "drained particles held",
            "semi-analytic wall integrals"} <= names
    o = sim.runtime("outlets")
    assert o.outlets[0].lower[0] == DUCT_END and o.in_buffer.sum() == 3 * 4   # the buffer's water


def test_flushing_duct_2d_smoke():
    """300 steps (29 ms): nothing through the walls, nothing leaves the duct through its
    floor or roof, the outflow erodes the bed, mass balance to round-off; the buffer at the
    duct's far end moves out along +x."""
    sim = Simulation(load_scene("flushing-duct-2d"))
    for _ in range(300):
        sim.step()
        sim.check()
    o = sim.runtime("outlets")
    assert abs(o.mass_in_domain() + o.drained_mass() - o.initial_mass) < 1e-13 * o.initial_mass
    assert np.isfinite(sim.F.p).all() and np.isfinite(sim.F.v).all()
    x = sim.F.x[: sim.n_fluid]
    duct, z = _duct_rows(x, 1)
    assert (z[duct] > FLOOR).all() and (z[duct] < ROOF).all()
    assert sim.runtime("sediment").counts()["eroded"] > 0
    b = o.in_buffer
    assert b.any() and o.buffer_speed[0] > 0 and np.all(sim.F.v[: sim.n_fluid][b, 0] == o.buffer_speed[0])
    # water in the duct flows out of the reservoir (mean speed along +x)
    water = ~sim.runtime("sediment").sediment
    assert sim.F.v[: sim.n_fluid][duct & water & ~b, 0].mean() > 0.0


def test_flushing_duct_3d_counts():
    """3 layers of the 2D section (3 x 3510 particles), the duct's floor and roof in the
    wall mesh, run on from flushing-3d's hole to 0.06 m past the buffer's start."""
    sim = Simulation(load_scene("flushing-duct-3d"))
    n, bed = _expected_counts()
    assert sim.n == sim.n_fluid == 3 * n
    counts = sim.runtime("sediment").counts()
    assert counts["hidden"] + counts["exposed"] == 3 * bed
    x = sim.F.x[: sim.n_fluid]
    duct, z = _duct_rows(x, 2)
    assert duct.sum() == 3 * 200 and (z[duct] > FLOOR).all() and (z[duct] < ROOF).all()
    g = sim.runtime("walls").geometry
    for level, normal in ((FLOOR, 1.0), (ROOF, -1.0)):      # two triangles each, normals into the duct
        on = np.all(np.isclose(g.T[:, :, 2], level), axis=1) & (g.T[:, :, 0].min(axis=1) >= L - 1e-12)
        assert on.sum() == 2 and np.allclose(g.N[on], [0.0, 0.0, normal])
        assert np.isclose(g.T[on][:, :, 0].max(), WALLS_END)


@pytest.mark.slow
def test_flushing_duct_3d_to_0_2_s(tmp_path):
    """The 3D duct case to 0.2 s (~2000 steps, ~11 min on one busy core): it completes
    (no particle through a wall: the runner stops on one), the mass balance closes, the
    drained volume V_d follows q0 t within the buffer's volume V_b (sphkit.outlets pulls
    V_d towards q0 t over tau = V_b / q0 = 0.15 s, so during the start-up the lag is at
    most q0 tau = V_b; measured at 0.2 s: 4.21e-5 against q0 t = 4.74e-5 m3, V_b =
    3.6e-5 m3), and nothing leaves the duct through its floor or roof."""
    from sphkit.io import open_run
    from sphkit.runner import Runner
    from sphkit.validation.flushing import mass_balance_error, outlet_history
    summary = Runner(load_scene("flushing-duct-3d", ["numerics.t_end=0.2"]), tmp_path).run()
    assert summary.t == pytest.approx(0.2)
    hist = outlet_history(tmp_path / "run.vtkhdf", "bottom-outlet")
    assert mass_balance_error(hist) < 1e-12
    sim = Simulation(load_scene("flushing-duct-3d"))
    o = sim.runtime("outlets")
    v_b = float(np.sum(sim.F.m[: sim.n_fluid][o.in_buffer] / 1000.0))    # the buffer's water at t = 0
    assert abs(hist["volume"][-1] - 2.37e-4 * 0.2) < v_b
    with open_run(tmp_path / "run.vtkhdf") as run:
        f = run.frame(-1)
    x = f["points"][f["mass"] > 0].astype(np.float64)
    duct, z = _duct_rows(x, 2)
    assert (z[duct] > FLOOR).all() and (z[duct] < ROOF).all()
