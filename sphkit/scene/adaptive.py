"""Scene keys of the per-particle smoothing length (``[phases.<name>] h``, ``eta``).

``h = "adaptive"``: the phase's smoothing length follows its integrated density,
h_i = eta (m_i / rho_i)^(1/D), with kernel-averaged pair terms (sphkit.smoothing_length;
docs/variable_h.md). ``h = "grad-h"``: grad-h SPH, the summation density
rho_i = sum_j m_j W(r_ij, h_i) solved together with h_i = eta (m_i / rho_i)^(1/D) and the
Omega_i corrections (Springel & Hernquist 2002; Price 2012; sphkit.grad_h). eta [-]
defaults to the scene's ``numerics.h_over_dx`` (on the initial lattice, where
m_i / rho_i = dx^D, the integrated-density scheme's h_i is then the scene's h).
``h = "fixed"`` (default): the scene's h.

Semi-analytic walls take an adaptive phase's h_i in its wall integrals and terms
(sphkit.boundaries.sa_runtime). Refused with per-particle h (the loader names the phase
and the key): dummy-particle walls (their layers are built for one h), pressure
smoothing, laminar viscosity and delta-SPH (their h-dependent parameters are per plan,
not per pair). With grad-h also: walls of either model (the summation density of a row
near a wall would need the wall's share of the support, Omega_i) and the viscosity
switch (its source term reads d rho/dt, which grad-h phases do not integrate). A grad-h
phase may sit beside phases of the other schemes: its summation density sums over every
fluid neighbour, and the pairs across take the grad-h pressure gradient and energy
equation with Omega = 1 at the other end (sphkit.terms.grad_h).
"""
from __future__ import annotations

from .errors import Checker

MODES = ("fixed", "adaptive", "grad-h")


def smoothing_length(c: Checker) -> dict:
    """The phase's ``h`` and ``eta`` keys as Phase values (h_mode, eta; eta 0: default)."""
    mode = c.get("h", str, "fixed", choices=MODES)
    eta = c.get("eta", float, 0.0, positive=True)
    if c.has("eta") and mode not in ("adaptive", "grad-h"):
        c.error("eta", "no eta with h = 'fixed' (eta is the factor of h = 'adaptive' or 'grad-h')", eta)
    return {"h_mode": mode or "fixed", "eta": eta or 0.0}


def check_adaptive(top: Checker, phases, walls) -> None:
    """Refuse what does not work with per-particle h, naming the phase and the key."""
    for p in phases:
        if p is None:
            continue
        where, mode = f"phases.{p.name}", p.h_mode
        if mode == "fixed":
            continue
        if walls is not None and (mode == "grad-h" or walls.model != "semi-analytic"):
            why = ("its summation density has no wall share" if mode == "grad-h" else
                   f"{walls.model} walls are built for the scene's one h")
            top.problems.add(f"{where}.h", f"expected 'fixed' or 'adaptive' with semi-analytic walls "
                                           f"({mode!r} with {walls.model} walls: {why}), got {mode!r}")
        if p.pressure_smoothing > 0:
            top.problems.add(f"{where}.pressure_smoothing", f"expected 0 with h = {mode!r} (the smoothing "
                                                             "uses the scene's h)")
        if p.viscosity > 0:
            top.problems.add(f"{where}.viscosity", f"expected 0 with h = {mode!r} (laminar "
                                                   "viscosity uses the scene's h)")
        if "delta-sph" in p.terms_add:
            top.problems.add(f"{where}.terms.add.delta-sph", f"expected no delta-SPH with h = "
                                                             f"{mode!r} (it uses the scene's h)")
        if mode == "grad-h" and "artificial-viscosity-signal" in p.terms_add:
            top.problems.add(f"{where}.terms.add.artificial-viscosity-signal",
                             "expected no signal-velocity viscosity with h = 'grad-h' (the grad-h "
                             "energy equation carries the Monaghan viscosity's heating)")
        if mode == "grad-h" and "viscosity-switch" in p.terms_add:
            top.problems.add(f"{where}.terms.add.viscosity-switch",
                             "expected no viscosity switch with h = 'grad-h' (its source term reads "
                             "d rho/dt, which a grad-h phase does not integrate)")
