"""Sediment flushing (flushing-2d): the eroded bed profile, converged against the next
finer resolution of the ladder (no exact solution).

The profile is the lowering of the bed, delta(x) = z_s(x, 0) - z_s(x, t_end) [m], from the
run's ``bed_profile.csv`` (:func:`sphkit.validation.flushing.bed_profile`: the centre of
the highest bed grain per interface column, columns 2h wide; the bed surface z_s lies
dx/2 above it, and the dx/2 cancels in delta). Per point: the eroded area of the section
V = int_0^L max(delta, 0) dx [m^2: the eroded volume per metre of width] and the deepest
lowering. Between a
point and the next finer one (both profiles interpolated linearly onto one 1 mm grid over
the reservoir 0 <= x <= L):

    L1  = (1/L) int_0^L |delta_dx - delta_dx/2| dx        [cm]
    max = max_x |delta_dx - delta_dx/2|                   [cm]

Richardson-style: if the profile converges like dx^p, so do these changes per halving.

Resolution rewrite (``at_resolution``), so that only dx differs along the ladder:
* the bed top is 0.16 m at every dx (the scene's 0.165 m rounds to 0.16 m on its own
  dx = 0.01 m lattice; at dx = 0.005 m the bed's top row would overlap the water's);
* the outlet buffer is 3 dx long (the scene's 0.03 m at dx = 0.01 m), so it exceeds the
  kernel support 2.5 dx at every dx; its water and bed regions follow, and the hole
  through the right wall (the scene's 0.06 m) is twice the buffer's length.
At dx = 0.02 m the reservoir (0.41 m) holds 20.5 columns: the last column sits 1.5 dx
from the right wall, not dx/2.
"""
from __future__ import annotations

import numpy as np

from ...validation.flushing import bed_profile
from ..case import ValidationCase, register

RESERVOIR = (0.0, 0.41)     # [m] the tank between its walls (the outlet at x = 0.41 m)
BED_TOP = 0.16              # [m]
BUFFER_DX = 3.0             # outlet buffer length in units of dx
GRID = 1.0e-3               # [m] spacing of the common grid the profiles are compared on
CM = 100.0


def lowering(run_path, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """(x, delta) [m]: bed lowering z_bed(0) - z_bed(t_end) of the reservoir's columns
    (centres 0 < x < 0.41 m: the outlet buffer's columns are left out; a column whose bed
    is gone entirely is not in the table either)."""
    x0, z0 = bed_profile(run_path, 0.0)
    x1, z1 = bed_profile(run_path, t_end)
    keep = (x1 > RESERVOIR[0]) & (x1 < RESERVOIR[1])
    if not keep.any():
        raise ValueError(f"{run_path}: no bed column in the reservoir at t = {t_end:g} s")
    return x1[keep], np.interp(x1[keep], x0, z0) - z1[keep]


def _on_grid(x, d, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    xs = np.arange(lo, hi + 0.5 * GRID, GRID)
    return xs, np.interp(xs, np.asarray(x, float), np.asarray(d, float))


def eroded_area(x, delta, lo: float = RESERVOIR[0], hi: float = RESERVOIR[1]) -> float:
    """int_lo^hi max(delta, 0) dx [m^2 per metre of width] (trapezoid on the 1 mm grid)."""
    xs, d = _on_grid(x, delta, lo, hi)
    return float(np.trapezoid(np.maximum(d, 0.0), xs))


def profile_change(x_a, d_a, x_b, d_b, lo: float = RESERVOIR[0], hi: float = RESERVOIR[1]) -> dict:
    """L1 (mean over [lo, hi]) and max of |d_a - d_b| [cm], both on the 1 mm grid."""
    xs, a = _on_grid(x_a, d_a, lo, hi)
    _, b = _on_grid(x_b, d_b, lo, hi)
    diff = np.abs(a - b) * CM
    return {"l1_cm": float(np.trapezoid(diff, xs) / (hi - lo)), "max_cm": float(diff.max())}


@register
class Flushing(ValidationCase):
    name = "flushing"
    t_end = 8.0
    title = f"Sediment flushing, eroded bed profile (2D, t = {t_end:g} s of the paper's 11 s)"
    scene = "flushing-2d"
    dx_ladder = (0.02, 0.01, 0.005)
    primary = "profile_change_l1_cm"
    metrics = {"profile_change_l1_cm": "mean |delta_dx - delta_dx/2| over the reservoir [cm], "
                                       "delta the bed lowering, against the next finer dx",
               "profile_change_max_cm": "max |delta_dx - delta_dx/2| [cm], against the next finer dx",
               "eroded_area_change": "|V_dx / V_dx/2 - 1|, V the eroded area, against the next finer dx",
               "eroded_area_cm2": "V = int max(delta, 0) dx over the reservoir [cm^2]: eroded volume per unit width",
               "max_lowering_cm": "max delta [cm]"}
    reference = "the next finer resolution of the ladder (no exact solution)"
    compares_ladder = True
    notes = (f"t_end = {t_end:g} s so that dx = 0.005 m fits in a study (the full 11 s costs "
             "408 s at dx = 0.01 m on one quiet core, 41 min under load, benchmarks/RESULTS.md; "
             "dx = 0.005 m costs ~4-8x that); ask for longer with "
             "--t-end T (or --set numerics.t_end=T). The finest point has no finer neighbour: its change "
             "metrics are blank. Bed top 0.16 m and outlet buffer 3 dx at every dx.")

    def at_resolution(self, raw, dx):
        raw["numerics"]["dx"] = dx
        buffer = BUFFER_DX * dx
        x_out = RESERVOIR[1]
        for name in ("water", "sediment"):
            for region in raw["phases"][name]["regions"]:
                if region["lower"][0] >= x_out - 1e-12:           # the outlet buffer's part
                    region["upper"][0] = x_out + buffer
                if name == "sediment":
                    region["upper"][1] = BED_TOP
        raw["outlets"][0]["buffer"] = buffer
        for point in raw["walls"]["polyline"]:                    # the hole through the wall:
            if point[0] > x_out + 1e-12:                          # twice the buffer's length
                point[0] = x_out + 2.0 * buffer
        return raw

    def error(self, run_path, scene):
        x, d = lowering(run_path, scene.t_end)
        return {"eroded_area_cm2": eroded_area(x, d) * CM * CM, "max_lowering_cm": float(d.max()) * CM}

    def ladder_data(self, run_path, scene) -> dict:
        x, d = lowering(run_path, scene.t_end)
        return {"x": x.tolist(), "delta": d.tolist()}

    def compare(self, data, finer) -> dict[str, float]:
        ch = profile_change(data["x"], data["delta"], finer["x"], finer["delta"])
        va = eroded_area(data["x"], data["delta"])
        vb = eroded_area(finer["x"], finer["delta"])
        return {"profile_change_l1_cm": ch["l1_cm"], "profile_change_max_cm": ch["max_cm"],
                "eroded_area_change": abs(va / vb - 1.0) if vb > 0 else float("nan")}
