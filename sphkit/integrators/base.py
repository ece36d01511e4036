"""The integrator contract and the helpers the schemes share.

An integrator advances the fluid rows ``[0, sim.n_fluid)`` of the state (x, v, rho, e) by
one time step, calling ``sim.evaluate()`` for the rates (R.dv, R.drho, R.de, R.xsph).
After every position update it calls ``sim.wrap_positions()`` (periodic axes), and after
every velocity update ``sim.after_velocity_update(tau, shift)``: an implicit update over
the time tau [s] that moves x by shift [s] times the change of v (sphkit.implicit).

Decay range. The viscous and wall-damping limits of the time step (sphkit.timestep) are
set for a scheme stable on dy/dt = -lambda y for lambda dt <= 2 (forward Euler, the
two-stage midpoint form of ``symplectic``) and are scaled by ``diffusion_range / 2``,
where ``diffusion_range`` is the largest lambda dt for which the scheme is stable on that
equation. Each scheme states and derives its own; tests/test_integrators.py checks it on
the real step code.

The stage updates are numba loops (sphkit/loops/steps.py, serial: memory bound and
short); a scheme with another update brings its own loop instead of a new case in a
shared one.
"""
from __future__ import annotations

from typing import ClassVar

import numpy as np

# Rates an integrator carries from one step to the next. A checkpoint of a scheme that
# ``reuses_rates`` holds these and every other rate field of the plan (what the runtimes
# derived in the last evaluation), so that a resumed run repeats the uninterrupted one.
CARRIED_RATES = ("dv", "drho", "de", "xsph")


class Integrator:
    """A time-stepping scheme. ``Simulation`` makes one instance per simulation
    (:meth:`from_scene`), so a scheme may keep state between steps in the instance; it
    then returns it from :meth:`state` (into checkpoints and the last good state) and
    takes it back in :meth:`load_state`.

    - ``name``: the scene's ``numerics.integrator``;
    - ``evaluations``: rate evaluations per step;
    - ``reuses_rates``: the step starts from the rates of the previous step (then
      checkpoints hold every rate field, ``Simulation._carried_rates``);
    - ``diffusion_range``: the largest lambda dt for which the scheme is stable on
      dy/dt = -lambda y (module docstring);
    - ``options``: the scheme's own ``numerics`` keys, ``{key: Checker.get keywords}``;
      the scene loader reads them and :meth:`from_scene` passes them to the constructor.
    """

    name: ClassVar[str] = ""
    evaluations: ClassVar[int] = 1
    reuses_rates: ClassVar[bool] = False
    diffusion_range: float = 2.0
    options: ClassVar[dict[str, dict]] = {}

    @classmethod
    def from_scene(cls, scene) -> "Integrator":
        return cls(**dict(getattr(scene, "integrator_options", ())))

    def step(self, sim, dt_max: float) -> float:
        """Advance sim by one step of at most dt_max [s]; return the step taken."""
        raise NotImplementedError

    def state(self, sim) -> dict[str, np.ndarray]:
        """Arrays the scheme carries between steps (copies), for checkpoints."""
        return {}

    def load_state(self, sim, arrays: dict) -> None:
        """Take back what :meth:`state` returned (a checkpoint without it: start afresh)."""


def _start_state(sim):
    """Buffers (x0, v0, rho0, e0) for the state at the start of a step, made once."""
    F, n = sim.F, sim.n_fluid
    buf = getattr(sim, "_start_buffers", None)
    if buf is None or len(buf[2]) != n:
        buf = (np.empty_like(F.x[:n]), np.empty_like(F.v[:n]), np.empty_like(F.rho[:n]),
               np.empty_like(F.e[:n]))
        sim._start_buffers = buf
    return buf


def _stage(sim, dt, update, tau, shift):
    """One stage: the numba ``update(n, dt, x, v, rho, e, dv, drho, de, xsph, x0, v0,
    rho0, e0)`` of the fluid rows, then the implicit update over tau x dt that moves x by
    shift x dt times the change of v (``sim.after_velocity_update``)."""
    F, R = sim.F, sim.R
    update(sim.n_fluid, dt, F.x, F.v, F.rho, F.e, R.dv, R.drho, R.de, R.xsph, *_start_state(sim))
    sim.after_velocity_update(tau * dt, shift * dt)   # e.g. backward Euler viscosity


def _held(sim):
    """The held mask over the fluid rows (bed grains, drained particles), or None."""
    return sim.held_masks()[0] if hasattr(sim, "held_masks") else None


def _hold_start(sim):
    """Particles held at a mid-step evaluation (a grain that joined the bed, a drained
    particle) are at rest over the whole step: their start velocity becomes the held one
    (zero), so the full step leaves them at their start positions. Otherwise a grain
    deposited at the mid-step evaluation would keep its start velocity through the full
    step, and with ``pec`` (no evaluation at the step start to zero it) for ever."""
    held = _held(sim)
    if held is not None:
        v0 = _start_state(sim)[1]
        v0[held] = sim.F.v[: sim.n_fluid][held]


def _clip(sim, dt_max: float) -> float:
    """The stable step, shortened to dt_max (to land on an output time) if need be."""
    dt = sim.time_step()
    if dt_max < dt:
        sim.diag.dt_limit = "output"
        return dt_max
    return dt
