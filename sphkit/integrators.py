"""Time integrators and the adaptive time step.

Both act on the fluid rows of the state and call ``sim.evaluate(dt)`` for rates; after
every position update ``sim.wrap_positions()`` brings particles back into the domain
along periodic axes (a no-op without them).

Time step (Monaghan 1992; Morris et al. 1997 for the viscous limit), each a minimum over
the fluid particles that move (see :func:`time_step_limits`):

    dt_cfl   = C h / max(c_i + |v_i|)
    dt_force = 0.25 sqrt(h / max |a_i|)
    dt_visc  = 0.125 h^2 / max(mu_i / rho_i)
    dt_wall  = 1 / max gamma_i     (semi-analytic walls: gamma_i the rate at which the wall's
                                    artificial viscosity damps the normal velocity, so that
                                    one step cannot reverse it; see SemiAnalyticRuntime)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def time_step_limits(sim) -> dict[str, float]:
    """The limits over the particles whose motion is integrated. Bed grains (hidden and
    exposed) and drained particles are held, so they enter none of them (the bed grains
    carry the eroded-state viscosity, 750 Pa s in the flushing scenes, which would
    otherwise set dt_visc from the first step); outlet-buffer particles have a prescribed
    velocity, so they enter only the CFL limit (their density is integrated)."""
    F, R, n, h = sim.F, sim.R, sim.n_fluid, sim.plan.h
    held, prescribed = sim.held_masks()
    speed = np.sqrt(np.einsum("ij,ij->i", F.v[:n], F.v[:n]))
    signal = F.c[:n] + speed
    if held is not None:
        signal = signal[~held]
        free = ~(held | prescribed)
    fastest = float(np.max(signal, initial=0.0))          # 0 only if every particle is held
    limits = {"cfl": sim.plan.scene.cfl * h / fastest if fastest > 0 else np.inf}
    a2 = np.einsum("ij,ij->i", R.dv[:n], R.dv[:n])
    if held is not None:
        a2 = a2[free]
    a = float(np.sqrt(np.max(a2, initial=0.0)))
    if a > 0:
        limits["force"] = 0.25 * np.sqrt(h / a)
    if len(F.mu):
        nu = F.mu[:n] / F.rho[:n]
        nu = float(np.max(nu[free] if held is not None else nu, initial=0.0))
        if nu > 0:
            limits["viscous"] = 0.125 * h * h / nu
    damping = getattr(sim.wall, "damping_rate", None)
    if damping is not None:
        gam = damping(F)
        if held is not None:
            gam = gam[free]
        gmax = float(np.max(gam, initial=0.0))
        if gmax > 0:
            limits["wall-av"] = 1.0 / gmax
    return limits


def _clip(sim, dt_max: float) -> float:
    """The stable step, shortened to dt_max (to land on an output time) if need be."""
    dt = sim.time_step()
    if dt_max < dt:
        sim.diag.dt_limit = "output"
        return dt_max
    return dt


@dataclass(frozen=True, kw_only=True)
class ForwardEuler:
    """The paper's first-order explicit scheme (semi-implicit Euler):

        v^{n+1} = v^n + dt a^n,  x^{n+1} = x^n + dt (v^{n+1} + dv_xsph),
        rho^{n+1} = rho^n + dt drho^n,  e^{n+1} = e^n + dt de^n.
    One rate evaluation per step. The density and velocity are both advanced with rates of
    step n, so acoustic modes are amplified every step (forward Euler on a wave system);
    the paper pairs this scheme with pressure smoothing (theta_p = 0.2), which damps them.
    Measured on dam-break-2d (dx = 0.04): without smoothing particles cross the wall at
    t = 0.06 s (CFL 0.25), 0.27 s (CFL 0.1); with theta_p = 0.2 the run is stable to 0.8 s."""

    name = "euler"
    evaluations = 1

    def step(self, sim, dt_max: float) -> float:
        F, R, n = sim.F, sim.R, sim.n_fluid
        sim.evaluate()
        dt = _clip(sim, dt_max)
        F.v[:n] += dt * R.dv[:n]
        F.x[:n] += dt * (F.v[:n] + R.xsph[:n] if len(R.xsph) else F.v[:n])
        sim.wrap_positions()
        F.rho[:n] += dt * R.drho[:n]
        if len(F.e):
            F.e[:n] += dt * R.de[:n]
        return dt


@dataclass(frozen=True, kw_only=True)
class Symplectic:
    """Second-order symplectic predictor-corrector (Monaghan 2005; Kajtar & Monaghan 2008):

        half step:  v* = v + dt/2 a(n),  x* = x + dt/2 v,  rho* = rho + dt/2 drho(n)
        full step:  v' = v + dt a(*),    x' = x + dt (v + v')/2,  rho' = rho + dt drho(*)
    (plus XSPH and energy the same way). Two rate evaluations per step."""

    name = "symplectic"
    evaluations = 2

    def step(self, sim, dt_max: float) -> float:
        F, R, n = sim.F, sim.R, sim.n_fluid
        sim.evaluate()
        dt = _clip(sim, dt_max)
        x0, v0, rho0 = F.x[:n].copy(), F.v[:n].copy(), F.rho[:n].copy()
        e0 = F.e[:n].copy() if len(F.e) else None
        adv = v0 + R.xsph[:n] if len(R.xsph) else v0
        F.v[:n] += 0.5 * dt * R.dv[:n]
        F.x[:n] += 0.5 * dt * adv
        F.rho[:n] += 0.5 * dt * R.drho[:n]
        if e0 is not None:
            F.e[:n] += 0.5 * dt * R.de[:n]
        sim.wrap_positions()
        sim.evaluate()
        F.v[:n] = v0 + dt * R.dv[:n]
        adv = 0.5 * (v0 + F.v[:n]) + (R.xsph[:n] if len(R.xsph) else 0.0)
        F.x[:n] = x0 + dt * adv
        sim.wrap_positions()
        F.rho[:n] = rho0 + dt * R.drho[:n]
        if e0 is not None:
            F.e[:n] = e0 + dt * R.de[:n]
        return dt


INTEGRATORS = {"euler": ForwardEuler, "symplectic": Symplectic}
