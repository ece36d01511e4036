"""Small scene tables for tests (plain dicts, as read from TOML)."""
from __future__ import annotations

import copy


def liquid_box(*, dim=2, dx=0.1, n=6, viscosity=0.0, alpha=0.0, beta=0.0, xsph=0.0,
               smoothing=0.0, gravity=None, walls=False, kernel="wendland-c2", t_end=0.01,
               integrator="symplectic", eos=None):
    """A box of n^dim liquid particles (side n dx), optionally inside dummy walls."""
    side = n * dx
    lower, upper = [0.0] * dim, [side] * dim
    phase = {"kind": "liquid",
             "eos": eos or {"law": "tait", "rho0": 1000.0, "c0": 20.0, "gamma": 7.0},
             "regions": [{"shape": "box", "lower": lower, "upper": upper}]}
    if viscosity:
        phase["viscosity"] = viscosity
    if alpha or beta:
        phase["artificial_viscosity"] = {"alpha": alpha, "beta": beta}
    if xsph:
        phase["xsph"] = xsph
    if smoothing:
        phase["pressure_smoothing"] = smoothing
    raw = {"name": "test-box", "dimension": dim,
           "domain": {"lower": [-side] * dim, "upper": [2 * side] * dim},
           "numerics": {"dx": dx, "h_over_dx": 1.3, "kernel": kernel, "t_end": t_end,
                        "integrator": integrator},
           "phases": {"water": phase}}
    if gravity is not None:
        raw["gravity"] = {"g": list(gravity)}
    if walls:
        raw["walls"] = {"model": "dummy-particles", "lower": lower,
                        "upper": [side] * (dim - 1) + [1.5 * side], "open_top": True}
    return raw


def with_gas(raw, *, center, radius):
    """Add an ideal-gas disc phase (e.g. a detonated charge) to a scene table."""
    raw = copy.deepcopy(raw)
    raw["phases"]["gas"] = {
        "kind": "gas", "eos": {"law": "ideal-gas", "gamma": 1.4, "rho0": 1.0, "e0": 2.5},
        "artificial_viscosity": {"alpha": 1.0, "beta": 2.0},
        "regions": [{"shape": "circle", "center": list(center), "radius": radius}]}
    return raw


def sediment_tank(*, dx=0.02, width=0.4, bed=0.1, water=0.2, erosion=True, walls=True,
                  gravity=-9.81, velocity=0.0, integrator="symplectic", t_end=0.5,
                  water_viscosity=1e-3, dim=2, depth=0.06):
    """Still (or uniformly moving) water over a flat saturated sediment bed (paper Table 1
    materials), in a dummy-particle tank (``walls``) or free in a large domain; 3D scenes
    (``dim=3``) are ``depth`` thick along y, the vertical is the last axis."""
    def v(x, y, z):
        return [x, z] if dim == 2 else [x, y, z]
    raw = {"name": "sediment-tank", "dimension": dim,
           "domain": {"lower": v(-0.2, -0.2, -0.2), "upper": v(width + 0.2, depth + 0.2, bed + water + 0.5)},
           "numerics": {"dx": dx, "h_over_dx": 1.25, "kernel": "wendland-c2", "t_end": t_end,
                        "integrator": integrator, "cfl": 0.25},
           "gravity": {"g": v(0.0, 0.0, gravity)},
           "phases": {
               "water": {"kind": "liquid", "eos": {"law": "linear", "rho0": 1000.0, "eps": 1.0e6},
                         "viscosity": water_viscosity, "artificial_viscosity": {"alpha": 0.2},
                         "pressure_smoothing": 0.2, "initial": "hydrostatic",
                         "velocity": v(velocity, 0.0, 0.0),
                         "regions": [{"shape": "box", "lower": v(0.0, 0.0, bed),
                                      "upper": v(width, depth, bed + water)}]},
               "bed": {"kind": "sediment", "eos": {"law": "linear", "rho0": 1750.0, "eps": 1.75e6},
                       "viscosity": 750.0, "artificial_viscosity": {"alpha": 0.2},
                       "pressure_smoothing": 0.2,
                       "regions": [{"shape": "box", "lower": v(0.0, 0.0, 0.0), "upper": v(width, depth, bed)}]}}}
    if erosion:
        raw["phases"]["bed"]["erosion"] = {"model": "shields", "curve": "manenti"}
    if walls:
        raw["walls"] = {"model": "dummy-particles", "lower": v(0.0, 0.0, 0.0),
                        "upper": v(width, depth, bed + water + 0.3), "fluid": "water"}
    return raw


def draining_tank(*, dx=0.02, discharge=0.02, buffer=0.06, t_end=0.5):
    """Water 0.24 m deep in a 0.3 m wide tank with semi-analytic walls and an opening of
    the right wall 0.02 <= z <= 0.08 m, drained at the prescribed ``discharge`` [m2/s]
    through a buffer ``buffer`` long (filled with water at the start)."""
    return {
        "name": "draining-tank", "dimension": 2,
        "domain": {"lower": [-0.1, -0.1], "upper": [0.6, 0.5]},
        "numerics": {"dx": dx, "h_over_dx": 1.25, "kernel": "wendland-c2", "t_end": t_end,
                     "integrator": "symplectic", "cfl": 0.25},
        "gravity": {"g": [0.0, -9.81]},
        "phases": {"water": {
            "kind": "liquid", "eos": {"law": "linear", "rho0": 1000.0, "eps": 1.0e6},
            "viscosity": 1e-3, "artificial_viscosity": {"alpha": 0.2}, "initial": "hydrostatic",
            "regions": [{"shape": "box", "lower": [0.0, 0.0], "upper": [0.3, 0.24]},
                        {"shape": "box", "lower": [0.3, 0.02], "upper": [0.3 + buffer, 0.08]}]}},
        "walls": {"model": "semi-analytic",
                  "polyline": [[0.3, 0.08], [0.3, 0.4], [0.0, 0.4], [0.0, 0.0], [0.3, 0.0], [0.3, 0.02]]},
        "outlets": [{"name": "gate", "lower": [0.3, 0.0], "upper": [0.6, 0.1],
                     "discharge": discharge, "direction": [1.0, 0.0], "buffer": buffer}],
    }


def assert_resume_bit_identical(scene, tmp_path, t_split, n_frames,
                                fields=("points", "velocity", "density", "internal_energy")):
    """Run ``scene`` straight through and stopped at ``t_split`` then resumed: the same
    frame times (``n_frames`` of them) and the same bits in ``fields`` of every frame."""
    import numpy as np

    from sphkit.io import open_run
    from sphkit.runner import Runner
    Runner(scene, tmp_path / "straight").run()
    Runner(scene, tmp_path / "split", t_end=t_split).run()
    Runner(scene, tmp_path / "split", resume=True).run()
    with open_run(tmp_path / "straight") as a, open_run(tmp_path / "split") as b:
        assert a.times.tolist() == b.times.tolist() and a.n_frames == n_frames
        for k in range(a.n_frames):
            fa, fb = a.frame(k), b.frame(k)
            for name in fields:
                assert np.array_equal(fa[name], fb[name]), (k, name)
