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
