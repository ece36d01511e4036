"""The paper's detonated charge expanding into vacuum: front speed and energy drift."""
from __future__ import annotations

from ...validation import vacuum
from ..case import ValidationCase, register


@register
class VacuumExpansion(ValidationCase):
    name = "vacuum"
    title = "Gas charge expanding into vacuum (2D polar charge, t = 60 us)"
    scene = "explosion-vacuum-2d"
    dx_ladder = (0.01, 0.005, 0.0025)
    primary = "front_speed_error"
    metrics = {"front_speed_error": "|u_front - 2 c0/(gamma - 1)| / (2 c0/(gamma - 1)), "
                                    "u_front of the outermost particle over the last frame interval",
               "energy_drift": "|E(t_end)/E(0) - 1|, E = sum m (e + v^2/2)"}
    reference = "centred rarefaction into vacuum: front speed 2 c0/(gamma - 1) = 7750 m/s"
    notes = ("Adaptive h (the scene's default). The continuum front has zero density; the "
             "outermost SPH particle carries a finite mass, so the particle front lags "
             "2 c0/(gamma - 1) (README: 2696 m/s at dx = 5 mm, 1969 m/s with fixed h). "
             "The energy drift measures the time integration. dx = 1.25 mm (19,200 particles) "
             "took about 2 minutes per run here and is left out of the default ladder.")
    docs_vary = ("numerics.integrator=symplectic,euler", "phases.charge.h=adaptive,fixed,grad-h")

    def at_resolution(self, raw, dx):
        """Polar layout: n_radial = R/dx particles across the radius, 3x as many around."""
        raw["numerics"]["dx"] = dx
        for phase in raw["phases"].values():
            for region in phase["regions"]:
                if region.get("layout") == "polar":
                    n = max(1, round(region["radius"] / dx))
                    region["n_radial"], region["n_tangential"] = n, 3 * n
        return raw

    def error(self, run_path, scene):
        gas = scene.phases[0]
        eos = gas.eos
        u_ref = vacuum.front_speed_reference(eos.gamma, eos.rho0, eos.e0)
        e = vacuum.run_errors(run_path, center=gas.regions[0].center, u_ref=u_ref)
        return {"front_speed_error": e["front_speed_error"], "energy_drift": e["energy_drift"]}
