"""Simulation: particles + plan + compiled loops + runtimes, advanced in time.

Python loops over stages and time steps; numba loops over particles. The runtimes of the
plan (walls, sediment bed, outlets, implicit updates: :mod:`sphkit.runtime`) are bound
once and reached only through their protocol: the solver never asks which one it has. A
run that goes non-finite or loses particles through a wall stops with
:class:`SimulationError`, after restoring (and, in the runner, writing) the last good
state.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import SimulationError
from .integrators import INTEGRATORS
from .loops import fused, steps
from .neighbours import AllPairs, CellList
from .particles import initial_particles
from .plan import Plan, assemble
from .scene import Scene
from .smoothing_length import SmoothingLength
from .stages import GatherStage, MapStage, RowStage, RuntimeStage, SummationStage
from .threads import ThreadTuner
from .verlet import VerletList
from .timestep import time_step_limits

__all__ = ["Simulation", "SimulationError", "Diagnostics"]


def _params(slots, dt):
    """Parameters of each op as float64 arrays (numba's parfors take arrays, not tuples)."""
    return tuple(np.asarray(op.params_at(dt), dtype=np.float64).reshape(-1) for op in slots)


def _depends_on_dt(op) -> bool:
    """True if the op overrides params_at (its parameters change with the time step)."""
    from .terms.base import Term
    return isinstance(op, Term) and type(op).params_at is not Term.params_at


STATE = ("x", "v", "rho", "e")      # what a checkpoint must hold (the rest is derived)
DT_COLLAPSE = 1e-6                  # a step this much shorter than the first one means blow-up


@dataclass
class Diagnostics:
    dt_limit: str = ""
    evaluations: int = 0
    builds: int = 0
    limit_steps: dict = field(default_factory=dict)   # steps limited by each criterion

    @property
    def dominant_limit(self) -> str:
        physical = {k: n for k, n in self.limit_steps.items() if k != "output"}
        return max(physical, key=physical.get) if physical else self.dt_limit


class Simulation:
    """A scene assembled into a plan, with its particles and compiled loops."""

    def __init__(self, scene: Scene, plan: Plan | None = None):
        self.scene = scene
        self.plan = plan or assemble(scene)
        self.integrator = INTEGRATORS[scene.integrator].from_scene(scene)
        self.box = self.plan.box          # None unless some axis is periodic
        search = CellList if scene.neighbour_search == "cell-list" else AllPairs
        self.search = search(box=self.box)
        self.notices: list[str] = list(self.plan.notes)   # repairs, choices: the CLI prints them
        parts = initial_particles(self.plan)
        self.F, self.R, self.ranges = parts.F, parts.R, parts.ranges
        self.n, self.n_fluid = parts.n, parts.n_fluid
        self.runtimes: list = []          # bound below, once the loops are compiled
        self.wrap_positions()
        self.ids = np.arange(self.n, dtype=np.int64)
        self._period = (np.zeros(scene.dimension) if self.box is None
                        else np.asarray(self.box.period, dtype=np.float64))
        self._fluid_rows = np.arange(self.n_fluid, dtype=np.int64)
        energy = [k for k, ph in enumerate(scene.phases) if ph.eos.needs_energy]
        self._energy_rows = np.isin(self.F.phase[: self.n_fluid], energy) if energy else np.zeros(0, np.bool_)
        self._wall_rows = np.arange(self.n_fluid, self.n, dtype=np.int64)
        fluid_phases = set(range(self.plan.n_fluid_phases))
        self._walls_read_walls = any(not set(rule.phases_j) <= fluid_phases
                                     for stage in self.plan.stages
                                     if isinstance(stage, GatherStage) and stage.targets != "fluid"
                                     for rule in stage.rules)
        self._near_fluid = (None, None)
        dim, k = scene.dimension, self.plan.kernel
        self.smoothing = SmoothingLength(self.plan, self.F, self.ranges)
        self.verlet = VerletList(self.search, self.smoothing, self._period, self.n)
        source = fused.generate(self.plan.stages, dim=dim, kernel_bodies=k.bodies(dim),
                                n_phases=len(self.plan.phase_names),
                                period=None if self.box is None else self.box.period,
                                adaptive=self.smoothing.adaptive)
        self.module = fused.load(source)
        self._slots = fused.param_slots(self.plan.stages)
        # Parameters are built once; only ops whose parameters depend on dt (pressure
        # smoothing) are rebuilt at every evaluation.
        self._pp = [_params(slots, 0.0) for slots in self._slots]
        self._dt_dependent = [any(_depends_on_dt(op) for op in slots) for slots in self._slots]
        self._eos_stage = next(k for k, st in enumerate(self.plan.stages) if isinstance(st, MapStage))
        # grad-h: h is state (the start of the next density-h iteration), so checkpoints
        # and the last good state carry it.
        self._state = STATE + (("h",) if self.smoothing.grad_h else ())
        self.t, self.step_count, self.dt_prev = 0.0, 0, 0.0
        self.diag = Diagnostics()
        # True while R holds the rates of the last evaluation and the state has not been
        # replaced since (the "pec" integrator's predictor reuses them). After changing
        # F by hand, set it to False or call evaluate().
        self.rates_current = False
        self.threads = ThreadTuner.from_environment()    # None: numba's own setting
        self._dt_first = 0.0
        for component in self.plan.runtimes:   # in plan order; each may use the earlier ones
            self.runtimes.append(component.bind(self))
        self._bound = {id(c): rt for c, rt in zip(self.plan.runtimes, self.runtimes)}
        self.save_good()

    # ---- rates ---------------------------------------------------------------------
    def evaluate(self):
        """One rate evaluation: neighbours, then every stage of the plan in order."""
        F, R, plan = self.F, self.R, self.plan
        if self.threads is not None:
            self.threads.start()
        self.smoothing.update(F)
        nl = self.neighbour_list()
        dt = self.dt_prev
        for k, (stage, slots) in enumerate(zip(plan.stages, self._slots)):
            if isinstance(stage, RuntimeStage):
                self._bound[id(stage.runtime)].run(stage.action, F, R)
                continue
            fn = getattr(self.module, f"stage_{k}")
            PP = _params(slots, dt) if self._dt_dependent[k] else self._pp[k]
            if isinstance(stage, RowStage):
                fn(self.gather_rows(stage.targets), F, R, PP)
            elif isinstance(stage, SummationStage):      # grad-h: rho and h solved together
                self.smoothing.iteration.solve(self, fn, PP)
                nl = self.neighbour_list()
            elif isinstance(stage, GatherStage):
                for name in stage.zero:
                    getattr(R, name)[:] = 0.0
                fn(self.gather_rows(stage.targets), nl.offsets, nl.index, F, R, PP,
                   *self.smoothing.kernel_args)
            else:
                fn(F, R, PP, self.ranges)
        self.diag.evaluations += 1
        self.rates_current = True

    def gather_rows(self, targets: str) -> np.ndarray:
        """Rows a gather stage computes: the wall particles, or the fluid rows less the
        held ones (bed grains, drained particles). Their rates are zeroed by the hold
        stages and a bed grain's pressure is set by the interface stage after the
        smoothing sums, so their sums would be thrown away; left out, they also leave the
        threads an even share of the rows with work (a bed is one block of rows)."""
        if targets != "fluid":
            return self._wall_rows_near_fluid()
        held, _ = self.held_masks()
        return self._fluid_rows if held is None else np.flatnonzero(~held)

    def _wall_rows_near_fluid(self) -> np.ndarray:
        """The wall rows with a fluid particle in their Verlet list, if the wall stages
        sum over fluid neighbours only (dummy walls' extrapolation): the other rows' sums
        are zero, as the stage leaves them. In a dam break most wall particles are far
        from the water; the list of these rows is made once per list build."""
        nl = self.neighbours
        if nl is None or self._walls_read_walls:
            return self._wall_rows
        if self._near_fluid[0] is not nl:
            start, stop = nl.offsets[self._wall_rows], nl.offsets[self._wall_rows + 1]
            near = np.zeros(len(self._wall_rows), dtype=np.bool_)
            some = stop > start
            near[some] = nl.index[start[some]] < self.n_fluid     # rows are sorted ascending
            self._near_fluid = (nl, self._wall_rows[near])
        return self._near_fluid[1]

    @property
    def neighbours(self):
        """The current Verlet list (a NeighbourList; None before the first evaluation)."""
        return self.verlet.pairs

    def neighbour_list(self):
        """The Verlet list (:mod:`sphkit.verlet`), rebuilt when some pair within the
        support could be missing from it."""
        if not self.verlet.holds(self.F):
            self._build_neighbours(self.F.x.copy(), self._active_rows())
            self.diag.builds += 1
        return self.verlet.pairs

    def _build_neighbours(self, x_built, active, support=None, h_built=None):
        """Build the Verlet list (:meth:`VerletList.build`), the old one freed first."""
        self._near_fluid = (None, None)
        self.verlet.build(x_built, active, self.F, support, h_built)

    def _active_rows(self):
        """Rows in the neighbour search, or None for all: the runtimes' inactive rows
        (drained particles) are left out."""
        inactive = None
        for rt in self.runtimes:
            rows = rt.inactive()
            if rows is not None:
                inactive = rows.copy() if inactive is None else inactive | rows
        if inactive is None:
            return None
        keep = np.ones(self.n, dtype=np.bool_)
        keep[: self.n_fluid] = ~inactive
        return np.flatnonzero(keep)

    def update_pressure(self):
        """Recompute p, c from rho (the equation-of-state stage), e.g. before writing a frame."""
        k = self._eos_stage
        PP = self._pp[k] if not self._dt_dependent[k] else _params(self._slots[k], self.dt_prev)
        getattr(self.module, f"stage_{k}")(self.F, self.R, PP, self.ranges)

    def held_masks(self):
        """(held, prescribed) masks over the fluid rows, or (None, None) if every particle
        moves freely: held = not integrated (bed grains, drained particles), prescribed =
        velocity set by a runtime (outlet buffer)."""
        held = prescribed = None
        for rt in self.runtimes:
            h, p = rt.held(), rt.prescribed()
            if h is not None:
                held = h.copy() if held is None else held | h
            if p is not None:
                prescribed = p.copy() if prescribed is None else prescribed | p
        if held is None and prescribed is None:
            return None, None
        none = np.zeros(self.n_fluid, dtype=np.bool_)
        return (none if held is None else held), (none if prescribed is None else prescribed)

    def after_velocity_update(self, tau: float, shift: float) -> None:
        """Hook of the integrators after each velocity update: the runtimes' implicit
        updates over the stage time tau [s], moving x by shift [s] times the change of v."""
        for rt in self.runtimes:
            rt.after_velocity_update(tau, shift)

    def runtime(self, key: str):
        """The bound runtime with this key ("walls", "sediment", "outlets",
        "implicit-viscosity"), or None: for users and tests, never for the solver."""
        return next((rt for rt in self.runtimes if rt.key == key), None)

    def time_step(self) -> float:
        limits = time_step_limits(self)
        self.diag.dt_limit = min(limits, key=limits.get)
        return limits[self.diag.dt_limit]

    def wrap_positions(self):
        """Move particles back into [lower, upper) along periodic axes (after every
        position update of the integrators); nothing to do without periodic axes."""
        if self.box is not None:
            self.box.wrap(self.F.x)

    # ---- stepping and checks -----------------------------------------------------
    def step(self, dt_max: float = np.inf) -> float:
        dt = self.integrator.step(self, dt_max)
        for rt in self.runtimes:
            rt.after_step(self.F, self.t + dt)
        self.diag.limit_steps[self.diag.dt_limit] = self.diag.limit_steps.get(self.diag.dt_limit, 0) + 1
        if self.step_count == 0 or self._dt_first == 0.0:
            self._dt_first = dt
        self.t += dt
        self.step_count += 1
        self.dt_prev = dt
        return dt

    def check(self):
        """Raise SimulationError if a fluid particle is non-finite, has rho <= 0, a
        non-finite pressure or (energy phases) e < 0, if the step collapsed, or if a
        particle went through a wall or left the domain. The runner keeps the state before
        the step, which passed these checks, as the last good state."""
        n, F = self.n_fluid, self.F
        field, _ = steps.first_non_finite(n, F.x, F.v, F.rho)
        if field >= 0:
            name = ("x", "v", "rho")[field]
            bad = ~np.isfinite(getattr(F, name)[:n].reshape(n, -1)).all(axis=1)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise SimulationError(
                    f"{int(bad.sum())} particles have non-finite {name} at t = {self.t:.6g} s "
                    f"(step {self.step_count}); first: id {i} ({self.plan.phase_names[F.phase[i]]}) "
                    f"last near x = {self._good['x'][i].tolist()}")
        self._check_state()
        if self.dt_prev < DT_COLLAPSE * self._dt_first and self.diag.dt_limit != "output":
            speed = np.linalg.norm(F.v[:n], axis=1)
            i = int(np.argmax(speed))
            raise SimulationError(
                f"the time step collapsed to {self.dt_prev:.3g} s (limited by {self.diag.dt_limit}; "
                f"the first step was {self._dt_first:.3g} s) at t = {self.t:.6g} s (step {self.step_count}); "
                f"fastest particle id {i} at x = {F.x[i].tolist()} with |v| = {speed[i]:.3g} m/s, "
                f"rho = {F.rho[i]:.4g}")
        out, what = None, "went through a wall"
        for rt in self.runtimes:
            rows = rt.crossings(F.x[:n], self.scene.dx)
            if rows is not None:
                out = rows if out is None else np.union1d(out, rows)
        if out is not None:
            for rt in self.runtimes:          # past an opening: not through a wall
                out = out[~rt.passable(F.x[:n], out)]
        else:
            lo, up = np.asarray(self.scene.lower), np.asarray(self.scene.upper)
            outside = (F.x[:n] < lo) | (F.x[:n] > up)
            if self.box is not None:       # nobody leaves along a periodic axis
                outside[:, list(self.box.axes)] = False
            out = np.flatnonzero(outside.any(axis=1))
            what = "left the domain"
        if len(out):
            i = int(out[0])
            raise SimulationError(
                f"{len(out)} particles {what} at t = {self.t:.6g} s (step {self.step_count}); "
                f"first: id {i} at x = {F.x[i].tolist()}, v = {F.v[i].tolist()}")

    def _check_state(self):
        """Density, pressure and internal energy of the fluid rows (:meth:`check`)."""
        n, F = self.n_fluid, self.F
        kind, i = steps.first_unphysical(n, F.rho, F.p, F.e, self._energy_rows)
        if kind < 0:
            return
        rho, p, e = F.rho[:n], F.p[:n], F.e[:n] if len(F.e) else np.zeros(n)
        bad = (~(rho > 0) if kind == 0 else ~np.isfinite(p) if kind == 1 else
               ~np.isfinite(e) if kind == 2 else self._energy_rows & (e < 0))
        what = ["density rho <= 0", "non-finite pressure", "non-finite internal energy",
                "internal energy e < 0"][kind]
        value = f"rho = {rho[i]:.4g} kg/m3" + (f", e = {e[i]:.4g} J/kg" if len(F.e) else "") + \
            f", p = {p[i]:.4g} Pa"
        raise SimulationError(
            f"{int(bad.sum())} particles have {what} at t = {self.t:.6g} s (step {self.step_count}); "
            f"first: id {i} ({self.plan.phase_names[F.phase[i]]}) at x = {F.x[i].tolist()} with "
            f"{value}")

    def save_good(self):
        self._good = {k: getattr(self.F, k).copy() for k in self._state}
        self._good_runtimes = [rt.snapshot() for rt in self.runtimes]
        self._good_clock = (self.t, self.step_count, self.dt_prev)
        self._good_integrator = self.integrator.state(self)

    def restore_good(self):
        for k, a in self._good.items():
            getattr(self.F, k)[:] = a
        for rt, snap in zip(self.runtimes, self._good_runtimes):
            rt.restore(snap)
        self.t, self.step_count, self.dt_prev = self._good_clock
        self.integrator.load_state(self, self._good_integrator)
        self.rates_current = False

    # ---- state for checkpoints ------------------------------------------------------
    def state(self) -> tuple[dict, dict]:
        arrays = {k: getattr(self.F, k).copy() for k in self._state}
        for rt in self.runtimes:
            arrays.update(rt.state())
        if self.integrator.reuses_rates and self.rates_current:
            for k in self._carried_rates():
                arrays[f"rate_{k}"] = getattr(self.R, k).copy()
        arrays.update(self.integrator.state(self))
        arrays.update(self.verlet.arrays())
        return arrays, {"t": self.t, "step": self.step_count, "dt_prev": self.dt_prev,
                        "dt_first": self._dt_first}

    def _carried_rates(self) -> tuple[str, ...]:
        """The rate fields a checkpoint holds for an integrator that reuses the last
        evaluation (pec): every rate field of the plan, not only the integrated ones
        (CARRIED_RATES), since the next step also reads what the runtimes derived in that
        evaluation (the semi-analytic wall's integrals set its time-step limit and its
        implicit viscous blocks)."""
        return tuple(k for k in self.R._fields if getattr(self.R, k).size)

    def load_state(self, arrays: dict, clock: dict):
        for k in self._state:
            if arrays[k].shape != getattr(self.F, k).shape:
                raise ValueError(f"checkpoint field {k} has shape {arrays[k].shape}, "
                                 f"expected {getattr(self.F, k).shape}")
            getattr(self.F, k)[:] = arrays[k]
        for rt in self.runtimes:
            rt.load_state(arrays, float(clock["t"]))
        self.integrator.load_state(self, arrays)
        self.rates_current = False
        carried = self._carried_rates()
        if self.integrator.reuses_rates and all(f"rate_{k}" in arrays for k in carried):
            for k in carried:
                getattr(self.R, k)[:] = arrays[f"rate_{k}"]
            self.rates_current = True
        self.t, self.step_count, self.dt_prev = float(clock["t"]), int(clock["step"]), float(clock["dt_prev"])
        self._dt_first = float(clock.get("dt_first", 0.0))
        self._near_fluid = (None, None)
        self.verlet.load(arrays, self.F)
        self.update_pressure()        # p and c, as after the frame the checkpoint was written at

    # ---- observables ------------------------------------------------------------------
    def kinetic_energy(self) -> float:
        n = self.n_fluid
        return 0.5 * float(np.sum(self.F.m[:n] * np.einsum("ij,ij->i", self.F.v[:n], self.F.v[:n])))

    def probe(self, position) -> dict[str, np.ndarray | float]:
        """Shepard-interpolated fluid pressure, velocity and density at a point (gauge)."""
        return self.smoothing.probe(self, position)
