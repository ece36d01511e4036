"""Sedov-Taylor blast, 2D cylindrical, against the similarity solution (sedov-2d)."""
from __future__ import annotations

import numpy as np

from ...scene.geometry import lattice
from ...validation import sedov
from ..case import ValidationCase, register

E_BLAST = 1.0              # blast energy of the scene [J/m]
N_DEPOSIT_DX = 2.0         # deposit disc radius in units of dx (12 lattice particles)


def deposit_count(dx: float, radius: float) -> int:
    """Lattice particles of a circle region of this radius at the origin (the scene rule)."""
    x = lattice((-radius, -radius), (radius, radius), dx)
    return int(np.count_nonzero(np.linalg.norm(x, axis=1) < radius))


@register
class SedovBlast(ValidationCase):
    name = "sedov"
    title = "Sedov-Taylor blast, 2D cylindrical (gamma 1.4, E = 1 J/m, t = 0.1 s)"
    scene = "sedov-2d"
    dx_ladder = (0.02, 0.01, 0.005)
    primary = "shock_radius_error"
    metrics = {"shock_radius_error": "|R_mid / R(t) - 1|, R_mid where the binned density (bins dx) "
                                     "falls through half-way between its maximum and rho0",
               "peak_radius_error": "|R_peak / R(t) - 1|, R_peak the centre of the densest bin",
               "rho_l1": "mean |rho - rho_exact| over r < 1.5 R, over the post-shock 6 rho0",
               "deposit_energy": "energy m (e + v^2/2) of the deposit particles over the total",
               "deposit_energy_exact": "the same for the innermost exact mass equal to the deposit's",
               "min_internal_energy": "smallest e over all particles and frames [J/kg]"}
    reference = ("similarity solution (sphkit.validation.sedov: quadratures of the Sedov ODEs, "
                 "alpha = 0.98407, xi0 = 1.00402, R(0.1 s) = 0.3175 m)")
    docs_vary = ("phases.*.h=adaptive,grad-h",)
    notes = ("Fixed h = 1.3 dx (variants: the kernel-averaged adaptive h and grad-h SPH, "
             "docs/variable_h.md), artificial conductivity (Price 2008); the deposit is the 12 "
             "lattice particles within 2 dx of the centre "
             "(e0 = E / (12 rho0 dx^2)). The mid-height radius is biased outward and the peak "
             "inward by a fraction of the shock width (sphkit/validation/radial.py).")

    def at_resolution(self, raw, dx):
        """Deposit disc of radius 2 dx with e0 = E / (N rho0 dx^2); ambient ring from it."""
        raw["numerics"]["dx"] = dx
        rd = N_DEPOSIT_DX * dx
        blast, ambient = raw["phases"]["blast"], raw["phases"]["ambient"]
        blast["regions"][0]["radius"] = rd
        ambient["regions"][0]["inner"] = rd
        rho0 = blast["eos"]["rho0"]
        blast["eos"]["e0"] = E_BLAST / (deposit_count(dx, rd) * rho0 * dx * dx)
        return raw

    def error(self, run_path, scene):
        blast, ambient = scene.phases[0], scene.phases[1]
        eos = ambient.eos
        p_amb = (eos.gamma - 1.0) * eos.rho0 * eos.e0
        e = sedov.run_errors(run_path, center=(0.0, 0.0), E=E_BLAST, rho0=eos.rho0, gamma=eos.gamma,
                             bin_width=scene.dx, deposit_phase=0, p_ambient=p_amb)
        return {"shock_radius_error": abs(e["shock_radius_error"]),
                "peak_radius_error": abs(e["peak_radius_error"]), "rho_l1": e["rho_l1"],
                "deposit_energy": e["deposit_energy"], "deposit_energy_exact": e["deposit_energy_exact"],
                "min_internal_energy": e["min_internal_energy"]}
