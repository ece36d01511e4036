"""The per-simulation runtime of the sediment bed (:class:`SedimentRuntime`).

It implements the runtime protocol (:mod:`sphkit.runtime`) for the stages of
:class:`~sphkit.erosion.bed.SedimentBed`:

- ``run("erosion" | "interface" | "hold", F, R)``: the erosion test of the scene's
  erosion model (:mod:`sphkit.erosion.criterion`), the interface columns, states and bed
  pressure (:mod:`sphkit.erosion.interface`), and the held bed grains' zero rates;
- ``after_step(F, t)``: the bed grains' density made that of the pressure the step used
  (the held grains' zero rates would bring back the density of the step's start), so the
  frames write the bed pressure of eq. 13 as the dynamics used it;
- ``held()``: the bed grains (hidden or exposed) over the fluid rows;
- ``state()`` / ``load_state()``: the int32 grain states, for a model with per-grain
  state (``grain_field``) its accumulator and last rate, and with an avalanche rule the
  bins' lock times;
- ``point_fields()`` / ``point_values(n)``: ``state`` (int32: -1 fluid, 0 hidden,
  1 exposed, 2 eroded, 3 drained), ``shear_ratio`` (tau_b/tau_c of the last test, 0
  for grains not tested) and the model's accumulator;
- ``tables(t)`` / ``restore_tables(texts, t)``: ``bed_profile.csv``, the bed top of
  every column holding bed grains at each frame.

Per-grain state of a model (e.g. the eroded depth of van Rijn's pick-up model): the
erosion test returns d acc/dt of every exposed grain; at the first evaluation of each
step acc += rate dt_prev, with the rate of the last evaluation of the step before
(left-point rule for ``euler``, the half-step rate for ``symplectic`` and ``pec``).
Only the states, the accumulator and the rates persist between evaluations (partners
and columns are recomputed from the positions), so a resumed run repeats an
uninterrupted one.
"""
from __future__ import annotations

import math

import numpy as np

from ..outlets import inside_outlets
from ..runtime import Runtime
from . import interface as itf
from .avalanche import slide
from .criterion import erosion_test_for

__all__ = ["SedimentRuntime", "PROFILE_TABLE"]

PROFILE_TABLE = "bed_profile.csv"


class SedimentRuntime(Runtime):
    """Per-simulation state of the bed: grain states, columns, partners, profile."""

    key = "sediment"

    def __init__(self, bed, sim):
        s = sim.scene
        self.bed, self.sim = bed, sim
        self.n = n = sim.n_fluid
        self.dim = d = s.dimension
        self.h = s.h
        self.sediment = np.zeros(n, dtype=np.bool_)
        self.rho_sat = np.zeros(n)
        for k in bed.phases:
            lo, hi = sim.ranges[k]
            self.sediment[lo:hi] = True
            self.rho_sat[lo:hi] = s.phases[k].eos.rho0
        self.grain_state = np.full(n, itf.FLUID, dtype=np.int32)
        self.grain_state[self.sediment] = itf.HIDDEN
        self._new = np.empty(n, dtype=np.int32)
        self.partner = np.full(n, itf.NO_PARTNER, dtype=np.int64)
        self.ratio = np.zeros(n)                 # tau_b / tau_c of the last test
        self.col = np.zeros(n, dtype=np.int64)
        hd = d - 1                               # horizontal axes
        self.lo = np.asarray(s.lower[:hd], dtype=np.float64)
        self.ncol = np.array([max(1, math.ceil((s.upper[a] - s.lower[a]) / bed.width - 1e-9))
                              for a in range(hd)] + [1] * (2 - hd), dtype=np.int64)
        nc = int(np.prod(self.ncol[:hd]))
        self.inv_w = 1.0 / bed.width
        self.top_bed = np.full(nc, -np.inf)
        self.top_fluid = np.full(nc, -np.inf)
        self.low_fluid = np.full(nc, -1, dtype=np.int64)
        self.normals = np.zeros((nc, d))
        self.p_bed = np.zeros(n)
        self.g = -float(s.gravity[-1]) if s.gravity else 0.0
        m = bed.model
        self.P = np.asarray(m.params(), dtype=np.float64) if m is not None else np.zeros(1)
        self.nu_default = m.properties.nu_w if m is not None else 1e-6
        self._test = erosion_test_for(type(m)) if m is not None else None
        self.field = m.grain_field if m is not None else None
        self.acc = np.zeros(n) if self.field else None       # the model's per-grain state
        self.rate = np.zeros(n) if self.field else None      # its d/dt at the last test
        self._step_counted = -1                  # step whose acc += rate dt is done
        self.profile_rows: list[str] = []       # CSV rows "time,x[,y],z_bed" at frames
        self._classified = False                 # partners of the current positions known
        self.slides = 0                          # grains moved by the avalanche rule
        if bed.avalanche is not None:
            self._init_avalanche(bed.avalanche, s)
        # initial states and bed pressure (p of the fluid from its density first)
        sim.update_pressure()
        sim.neighbour_list()
        self._interface(sim.F)

    # ---- actions -------------------------------------------------------------------
    def run(self, action, F, R):
        if action == "erosion":
            self._erosion(F)
        elif action == "interface":
            self._interface(F)
        elif action == "hold":
            bed = self.bed_indices()
            R.dv[bed] = 0.0
            R.drho[bed] = 0.0
            if len(R.xsph):
                R.xsph[bed] = 0.0
        else:
            raise KeyError(f"unknown sediment action {action!r}")

    def _erosion(self, F):
        # partners and normals of the current positions
        self._partners(F)
        extra = ()
        if self.field:
            if self.sim.step_count != self._step_counted:
                self.acc += self.rate * self.sim.dt_prev
                self._step_counted = self.sim.step_count
            extra = (self.acc, self.rate)
        self._test(F.x, F.v, F.rho, F.mu, self.grain_state, self.col, self.normals, self.partner,
                   self.n, self.P, self.nu_default, self._new, self.ratio, *extra)
        if self.sim.scene.outlets:
            # no deposition inside an outlet box (SPHERA keeps the state of grains near an
            # open section): a deposit there is held, so it would never drain and would
            # block the outlet's buffer
            moving = (self.grain_state == itf.ERODED) & inside_outlets(self.sim.scene, F.x[: self.n])
            self._new[moving] = itf.ERODED
        # no grain changed state: the interface stage (same positions) would find the
        # same columns, states and partners, so it reuses them
        self._classified = bool(np.array_equal(self.grain_state, self._new))
        self.grain_state[:] = self._new

    def _partners(self, F):
        """Columns, states hidden/exposed, partners and normals of the current positions."""
        n, nl, st = self.n, self.sim.neighbours, self.grain_state
        itf.column_index(F.x, self.lo, self.inv_w, self.ncol, n, self.col)
        itf.column_extremes(F.x, st, self.col, n, self.top_bed, self.low_fluid, self.top_fluid)
        itf.classify(F.x, st, self.col, self.top_bed, self.sediment, n, nl.offsets, nl.index,
                     2.0 * self.h, self.bed.tolerance, self._new, self.partner)
        st[:] = self._new
        itf.column_extremes(F.x, st, self.col, n, self.top_bed, self.low_fluid, self.top_fluid)
        _, prescribed = self.sim.held_masks()
        if prescribed is not None and prescribed.any():   # the bed pressure's references
            itf.column_references(F.x, st, self.col, n, self.top_bed, prescribed, self.ncol,
                                  self.low_fluid)
        itf.column_normals(self.top_bed, self.ncol, self.inv_w, self.normals)

    def _interface(self, F):
        n = self.n
        if not self._classified:
            self._partners(F)
        self._classified = False
        itf.bed_pressure(F.x, F.v, F.p, F.rho, self.grain_state, self.col, self.top_bed, self.low_fluid,
                         n, self.g, self.rho_sat, 0.5 * self.sim.scene.dx, self.p_bed)
        self._impose_bed_pressure(F)

    def _impose_bed_pressure(self, F):
        """Bed grains: p = p_bed of the last interface stage, rho from the phase's EOS, v = 0."""
        scene = self.sim.scene
        for k in self.bed.phases:
            lo, hi = self.sim.ranges[k]
            s = self.grain_state[lo:hi]
            bed = lo + np.flatnonzero((s == itf.HIDDEN) | (s == itf.EXPOSED))
            if len(bed) == 0:
                continue
            eos = scene.phases[k].eos
            p = self.p_bed[bed]
            F.p[bed] = p
            F.rho[bed] = eos.density(p)
            F.c[bed] = eos.sound_speed(F.rho[bed])
            F.v[bed] = 0.0

    # ---- slope failure (sphkit.erosion.avalanche) -------------------------------------
    def _init_avalanche(self, rule, s):
        hd = self.dim - 1
        dx = s.dx
        self._av_lo = np.asarray(s.lower[:hd], dtype=np.float64)
        self._av_nb = np.array([max(1, math.ceil((s.upper[a] - s.lower[a]) / dx - 1e-9))
                                for a in range(hd)], dtype=np.int64)
        nbin = int(np.prod(self._av_nb))
        self._av_next = np.full(nbin, -np.inf)    # time before which a bin takes no part
        self._av_z, self._av_top, self._av_site = np.empty(nbin), np.empty(nbin, np.int64), np.empty(nbin, np.int64)
        self._av_m = max(1, int(round(rule.window / dx)))
        self._av_tan = math.tan(math.radians(rule.phi_deg))
        self._av_lock = dx / rule.rate if rule.rate > 0.0 else 0.0
        movable = self.sediment.copy()
        if self.bed.eroding_phase >= 0:
            lo, hi = self.sim.ranges[self.bed.eroding_phase]
            movable[lo:hi] = True
        self._av_movable = movable               # bed grains and the eroding liquid

    def _avalanche(self, F, t):
        movable = self._av_movable
        if self.sim.scene.outlets:
            movable = movable & ~inside_outlets(self.sim.scene, F.x[: self.n])
        pairs = slide(F.x, self.grain_state, movable, self.n, self._av_lo, self.sim.scene.dx,
                      self._av_nb, self._av_m, self._av_tan, t, self._av_lock, self._av_next,
                      self._av_z, self._av_top, self._av_site)
        if len(pairs) == 0:
            return
        self.slides += len(pairs)
        self._classified = False
        w = pairs[:, 1]
        lo, hi = self.sim.ranges[self.bed.eroding_phase]
        eos = self.sim.scene.phases[self.bed.eroding_phase].eos
        assert np.all((w >= lo) & (w < hi))
        up = F.x[w, self.dim - 1] - F.x[pairs[:, 0], self.dim - 1]      # the water's rise [m]
        p = eos.pressure(F.rho[w]) - F.rho[w] * self.g * up
        F.p[w] = p
        F.rho[w] = eos.density(p)
        F.c[w] = eos.sound_speed(F.rho[w])

    # ---- protocol hooks --------------------------------------------------------------
    def after_step(self, F, t: float) -> None:
        """The bed grains keep the pressure of the step's last evaluation, and the density
        of that pressure: the integrator, seeing d rho/dt = 0, has put back the density
        of the start of the step. The next step (its first stages read p from rho) and
        the frames (which write p from rho) then see the pressure the step used. Then,
        with an avalanche rule, the over-steep slopes fail (sphkit.erosion.avalanche)."""
        self._impose_bed_pressure(F)
        if self.bed.avalanche is not None:
            self._avalanche(F, t)

    def held(self) -> np.ndarray:
        """Bed grains (hidden or exposed) over the fluid rows: not integrated."""
        return self.bed_mask()

    def removed(self, rows: np.ndarray) -> None:
        """Grains an outlet drained (sphkit.outlets) are in the state DRAINED."""
        self.grain_state[rows] = itf.DRAINED

    def state(self) -> dict[str, np.ndarray]:
        """The checkpoint arrays: grain states and the model's accumulator and rates."""
        out = {"sediment_state": self.grain_state.copy()}
        if self.bed.avalanche is not None:
            out["sediment_avalanche_next"] = self._av_next.copy()
        if self.field:
            out[f"sediment_{self.field}"] = self.acc.copy()
            out[f"sediment_{self.field}_rate"] = self.rate.copy()
        return out

    def load_state(self, arrays: dict, t: float) -> None:
        self.grain_state[:] = arrays["sediment_state"]
        if self.bed.avalanche is not None:
            self._av_next[:] = arrays["sediment_avalanche_next"]
        if self.field:
            self.acc[:] = arrays[f"sediment_{self.field}"]
            self.rate[:] = arrays[f"sediment_{self.field}_rate"]
        self._step_counted = -1                  # the loaded clock's step is not counted yet
        self._classified = False

    def point_fields(self) -> dict[str, tuple]:
        f = {"state": (np.int32, 1)}             # -1 fluid, 0 hidden, 1 exposed, 2 eroded, 3 drained
        if self.bed.erodible:
            f["shear_ratio"] = (np.float32, 1)   # tau_b / tau_c of the last test (0: not tested)
        if self.field:
            f[self.field] = (np.float32, 1)      # the model's per-grain state
        return f

    def point_values(self, n: int) -> dict[str, np.ndarray]:
        out = {"state": self.point_state(n)}
        if self.bed.erodible:
            out["shear_ratio"] = self._padded(self.ratio, n)
        if self.field:
            out[self.field] = self._padded(self.acc, n)
        return out

    def tables(self, t: float) -> dict[str, str]:
        self.record_profile(t)
        return {PROFILE_TABLE: self.profile_csv()}

    def restore_tables(self, texts: dict[str, str], t: float) -> None:
        """Keep the profile rows recorded up to time t [s] (a resumed run)."""
        text = texts.get(PROFILE_TABLE)
        if text is None:
            return
        lines = text.strip().splitlines()[1:]
        self.profile_rows[:] = [r for r in lines if float(r.split(",")[0]) <= t * (1 + 1e-12)]

    # ---- queries ---------------------------------------------------------------------
    def bed_mask(self) -> np.ndarray:
        return (self.grain_state == itf.HIDDEN) | (self.grain_state == itf.EXPOSED)

    def bed_indices(self) -> np.ndarray:
        return np.flatnonzero(self.bed_mask())

    def counts(self) -> dict[str, int]:
        s = self.grain_state[self.sediment]
        return {name: int(np.sum(s == k)) for k, name in itf.STATE_NAMES.items() if k != itf.FLUID}

    def point_state(self, n_total: int) -> np.ndarray:
        """int32 state of every particle (FLUID for other phases and walls)."""
        out = np.full(n_total, itf.FLUID, dtype=np.int32)
        out[: self.n] = self.grain_state
        return out

    def _padded(self, a: np.ndarray, n_total: int) -> np.ndarray:
        out = np.zeros(n_total)
        out[: self.n] = a
        return out

    def column_centres(self) -> np.ndarray:
        """(ncolumns, D-1) horizontal centres of the columns [m]."""
        hd = self.dim - 1
        w = self.bed.width
        cx = self.lo[0] + (np.arange(self.ncol[0]) + 0.5) * w
        if hd == 1:
            return cx[:, None]
        cy = self.lo[1] + (np.arange(self.ncol[1]) + 0.5) * w
        X, Y = np.meshgrid(cx, cy, indexing="xy")
        return np.stack([X.ravel(), Y.ravel()], axis=1)

    def profile_header(self) -> str:
        return ",".join(["time"] + ["x", "y"][: self.dim - 1] + ["z_bed"])

    def record_profile(self, t: float) -> None:
        """Append the bed top of every column holding bed grains at time t [s]."""
        centres = self.column_centres()
        for c in np.flatnonzero(np.isfinite(self.top_bed)):
            self.profile_rows.append(",".join([f"{t:.9g}"] + [f"{a:.9g}" for a in centres[c]]
                                              + [f"{self.top_bed[c]:.9g}"]))

    def profile_csv(self) -> str:
        """The bed profile at the recorded times: CSV "time,x[,y],z_bed" (columns with a
        bed; z_bed is the centre height of the column's highest bed grain [m])."""
        return "\n".join([self.profile_header()] + self.profile_rows) + "\n"
