"""Semi-analytic walls at the edges of an opening (flushing-2d's bottom outlet).

The wall integrals count as wall (V') every ray that has entered the solid through an
element. At the open end of a zero-thickness wall with fluid behind it (the outlet buffer)
that region is both wall and particles: the kernel sum sum_j V_j W_ij + Omega_i of the
rows beside the end exceeds 1, and a particle that slips behind the end is invisible to the
wall check while its neighbours' integrals count it twice. flushing-2d's +4e-12 CFL twin
lost an eroded grain through the wall that way at 4.598 s (benchmarks/RESULTS.md). The
opening is therefore a hole through a wall of finite thickness (floor and ceiling along
the buffer) and the outlet box is the hole's section.
"""
from __future__ import annotations

import numpy as np
import pytest

from sphkit.boundaries.sa_integrals import polyline_elements, polyline_integrals
from sphkit.kernels import kernel_from_name
from sphkit.scene import load_scene, scene_from_dict
from sphkit.solver import Simulation, SimulationError


def _scene():
    return load_scene("flushing-2d")


def _lattice(dx, hole_lo, hole_hi, x_wall, top):
    """Lattice centres filling the reservoir (x < x_wall) and the hole through the wall."""
    g = np.arange(0.5 * dx, top, dx)
    X, Z = np.meshgrid(g, g, indexing="ij")
    p = np.c_[X.ravel(), Z.ravel()]
    res = p[p[:, 0] < x_wall]
    hole = p[(p[:, 0] > x_wall) & (p[:, 0] < x_wall + 0.03) & (p[:, 1] > hole_lo) & (p[:, 1] < hole_hi)]
    return np.vstack([res, hole])


def test_kernel_sum_with_the_wall_is_one_at_the_opening_edges():
    """sum_j V_j W_ij + Omega_i (Omega from the full SA integral of the scene's polyline) at
    every lattice point within the support of the opening's two edges. A flat wall gives
    0.998-1.022 on this lattice (h = 1.25 dx), a 90-degree solid corner up to 1.035; the
    zero-thickness wall ends gave 0.81 (hole rows over the void behind the end) to 1.05
    (rows beside the end, which count the hole's particles as wall too)."""
    s = _scene()
    h = s.h
    k = kernel_from_name(s.kernel)
    R = k.support * h
    x_wall = 0.41
    pts = _lattice(s.dx, 0.10, 0.20, x_wall, 0.5)
    a, b, n = polyline_elements(s.walls.polyline, closed=s.walls.closed)
    V = s.dx ** 2
    fills = []
    for x0 in pts:
        if min(np.hypot(*(x0 - (x_wall, 0.10))), np.hypot(*(x0 - (x_wall, 0.20)))) >= R:
            continue
        om = polyline_integrals(x0, a, b, n, h, k).omega
        r = np.linalg.norm(pts - x0, axis=1)
        fills.append(om + V * np.sum(k.W(r, h, 2)))
    fills = np.array(fills)
    assert len(fills) > 20
    assert np.all(np.abs(fills - 1.0) < 0.04), (fills.min(), fills.max())


def test_no_outlet_box_reaches_behind_the_wall():
    sim = Simulation(_scene())
    assert not [t for t in sim.notices if "reaches behind the wall" in t]


def test_an_outlet_box_past_the_wall_end_is_noticed():
    """The check itself: a box that extends 0.01 m below the opening (flushing-2d before)."""
    d = {"name": "open-end", "dimension": 2,
         "domain": {"lower": [-0.1, -0.1], "upper": [0.5, 0.4]},
         "numerics": {"dx": 0.02, "h_over_dx": 1.25, "t_end": 0.01},
         "phases": {"water": {"kind": "liquid", "eos": {"law": "linear", "rho0": 1000.0, "eps": 1e6},
                              "regions": [{"shape": "box", "lower": [0.0, 0.0], "upper": [0.2, 0.2]}]}},
         "walls": {"model": "semi-analytic",
                   "polyline": [[0.2, 0.10], [0.2, 0.3], [0.0, 0.3], [0.0, 0.0], [0.2, 0.0], [0.2, 0.04]]},
         "outlets": [{"name": "gate", "lower": [0.2, 0.02], "upper": [0.5, 0.12]}]}
    sim = Simulation(scene_from_dict(d))
    notes = [t for t in sim.notices if "reaches behind the wall" in t]
    assert len(notes) == 1 and "'gate'" in notes[0]
    d["outlets"][0].update(lower=[0.2, 0.04], upper=[0.5, 0.10])
    d["walls"]["polyline"] = [[0.26, 0.10], [0.2, 0.10], [0.2, 0.3], [0.0, 0.3], [0.0, 0.0],
                              [0.2, 0.0], [0.2, 0.04], [0.26, 0.04]]
    assert not [t for t in Simulation(scene_from_dict(d)).notices if "reaches behind" in t]


@pytest.mark.parametrize("z", [0.095, 0.0905])
def test_a_particle_behind_the_wall_below_the_opening_is_reported(z):
    """A free particle put just behind the right wall, below the opening's lower edge (the
    twin's grain was at z = 0.088 m; the buffer particles that pulled it were at 0.091):
    the wall check must stop the run (the old outlet box, from z = 0.09 m, let it pass)."""
    sim = Simulation(_scene())
    water = sim.plan.phase_names.index("water")
    i = int(np.flatnonzero(sim.F.phase[: sim.n_fluid] == water)[0])
    sim.F.x[i] = (0.4105, z)
    with pytest.raises(SimulationError, match="went through a wall"):
        sim.check()


def test_the_bed_pressure_reference_is_not_a_buffer_particle():
    """column_references: the lowest fluid particle above the bed top that is not
    prescribed (an outlet buffer's particle: its pressure answers the imposed velocity);
    a column with a bed but no free fluid takes the nearest column's."""
    from sphkit.erosion import interface as itf
    # columns of width 1: column 0 a bed grain, a buffer particle just above it and water
    # higher up; column 1 a bed grain with only a buffer particle above; column 2 nothing
    x = np.array([[0.5, 0.0], [0.5, 0.5], [0.5, 2.0], [1.5, 0.0], [1.5, 0.5]])
    state = np.array([itf.HIDDEN, itf.ERODED, itf.FLUID, itf.HIDDEN, itf.FLUID], dtype=np.int32)
    col = np.zeros(5, dtype=np.int64)
    ncol = np.array([3, 1], dtype=np.int64)
    itf.column_index(x, np.zeros(1), 1.0, ncol, 5, col)
    top, low, topf = np.empty(3), np.empty(3, dtype=np.int64), np.empty(3)
    itf.column_extremes(x, state, col, 5, top, low, topf)
    assert low.tolist() == [1, 4, -1]                   # the buffer particles, as before
    skip = np.array([False, True, False, False, True])
    itf.column_references(x, state, col, 5, top, skip, ncol, low)
    assert low.tolist() == [2, 2, -1]
    p = np.array([0.0, -9.0e4, 1.0e3, 0.0, 6.0e4])      # buffer particles' spikes
    out = np.zeros(5)
    itf.bed_pressure(x, np.zeros((5, 2)), p, np.full(5, 1000.0), state, col, top, low, 5, 9.81,
                     np.full(5, 1750.0), 0.05, out)
    water = 1.0e3 + 1000.0 * 9.81 * (2.0 - 0.05)          # p_b + rho g (z_b - z_s)
    assert out[0] == pytest.approx(water + 1750.0 * 9.81 * 0.05)
    assert out[3] == pytest.approx(out[0])


@pytest.mark.parametrize("name", ["flushing-2d", "flushing-3d", "flushing-duct-2d", "flushing-duct-3d"])
def test_the_flushing_outlet_boxes_stay_in_the_hole(name):
    """Every flushing scene: the outlet box samples no point on a wall's solid side
    (sphkit.boundaries.sa_runtime.outlets_behind_walls, the check Simulation runs)."""
    from sphkit.boundaries import make_boundary
    from sphkit.boundaries import wall_geometry as wg
    from sphkit.boundaries.sa_runtime import outlets_behind_walls
    s = load_scene(name)
    R = kernel_from_name(s.kernel).support * s.h
    geometry = make_boundary(s, R).geometry
    assert outlets_behind_walls(s, geometry, wg.ElementGrid.build(geometry, R)) == []
