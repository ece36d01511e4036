"""The sediment bed of a scene: plan entries and the per-simulation runtime.

A scene with a ``kind = "sediment"`` phase gets, from :func:`sediment_bed`, a
:class:`SedimentBed` that adds :class:`~sphkit.stages.SedimentStage` s to the plan:

1. ``erosion criterion (Shields)`` (only for an erodible phase, i.e. one with an
   ``[erosion]`` table; right after the equation of state, before the wall stages):
   exposed grains whose partner's shear beats the threshold become eroded; eroded grains
   on the bed whose partner's shear does not are deposited. From here on the held rows
   (the bed) are known: the wall integrals and the pair sums leave them out
   (``Simulation.gather_rows``), and a grain eroded here gets its wall terms at once;
2. ``sediment interface`` (after the pressure smoothing): columns of side 2h,
   hidden/exposed/eroded states and partners (:mod:`sphkit.erosion.interface`); every
   bed (hidden or exposed) grain gets the bed pressure of eq. 13, its density from its
   equation of state, and velocity zero;
3. ``bed grains held`` (last stage): d rho/dt, dv/dt (and XSPH) of bed grains set to zero,
   so the integrator keeps their positions: they act as boundary particles for the fluid.

Eroded grains move through the same balance equations as the water, with the phase's
viscosity (750 Pa s in the paper) in the laminar term and its own linear EOS.
The runtime keeps the int32 ``state`` per fluid-range particle (FLUID = -1 for other
phases) and the bed profile (bed top per column) recorded at every output frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..outlets import inside_outlets
from ..stages import SedimentStage
from ..terms.base import Term
from . import interface as itf
from .log_law import LogLaw
from .model import Shields

__all__ = ["SedimentBed", "SedimentRuntime", "sediment_bed"]


# ---- plan entries (descriptions with JSON-able parameters) -----------------------------
@dataclass(frozen=True, kw_only=True)
class BedInterface(Term):
    width: float
    tolerance: float
    name = "bed interface (columns)"
    kind = "sediment"
    equation = ("per column of side 2h: highest bed grain z_top, lowest fluid particle b; "
                "exposed = bed grains within tol of z_top with a fluid partner above within 2h")
    reference = "paper sec. 2.3; SPHERA CalcVarLength, Shields (sediment_model.md 1-2)"

    def describe(self):
        return f"{super().describe()}; width {self.width:g} m, tol {self.tolerance:g} m"


@dataclass(frozen=True, kw_only=True)
class BedPressure(Term):
    name = "bed pressure (lithostatic)"
    kind = "sediment"
    equation = ("bed grains: p = p_b + rho_b g (z_b - z_s) + rho_sat g (z_s - z), z_s = z_top + dx/2, "
                "rho from the EOS, v = 0")
    reference = "paper eq. 13"


@dataclass(frozen=True, kw_only=True)
class ShieldsCriterion(Term):
    curve: str
    d50: float
    ks: float
    rho_grain: float
    phi_deg: float
    slope: bool
    log_law: str
    name = "erosion criterion (Shields)"
    kind = "sediment"
    equation = Shields.equation
    reference = Shields.reference

    def describe(self):
        return (f"{super().describe()}; curve {self.curve!r}, d50 = {self.d50:g} m, k_s = "
                f"{self.ks:g} m, rho_grain = {self.rho_grain:.1f} kg/m3, phi = {self.phi_deg:g} deg, "
                f"slope factors {'on' if self.slope else 'off'}, log law {self.log_law!r}")


@dataclass(frozen=True, kw_only=True)
class BedHold(Term):
    name = "bed grains held"
    kind = "sediment"
    equation = "bed grains: d rho/dt = 0, dv/dt = 0 (positions kept; boundary for the fluid)"
    reference = "paper sec. 2.3"


# ---- the model -------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True, eq=False)
class SedimentBed:
    """Sediment phases (indices) of a scene and the erosion model of the erodible one."""

    phases: tuple[int, ...]
    model: Shields | None            # None: a non-erodible bed
    eroding_phase: int               # index of the liquid whose shear erodes (-1: none)
    width: float                     # column side 2h [m]
    tolerance: float                 # exposed band below the bed top [m]
    log_law: str = "default"

    @property
    def erodible(self) -> bool:
        return self.model is not None

    def criterion_term(self):
        m = self.model
        s = m.properties
        return ShieldsCriterion(curve=m.curve, d50=s.d50, ks=s.ks, rho_grain=s.rho_grain,
                                phi_deg=s.angle_of_repose_deg, slope=m.slope, log_law=self.log_law)

    def erosion_stages(self):
        """Stages before the wall integrals: which grains move in this evaluation is
        decided first, so that the wall integrals and the pair sums are computed for the
        moving particles only (a grain eroded here gets its wall terms at once)."""
        if not self.erodible:
            return []
        return [SedimentStage("erosion criterion (Shields)", "erosion", (self.criterion_term(),))]

    def interface_stages(self):
        """Stages after the pressure smoothing (which must not change the bed grains'
        lithostatic pressure) and before the balance equations."""
        return [SedimentStage("sediment interface", "interface",
                              (BedInterface(width=self.width, tolerance=self.tolerance), BedPressure()))]

    def hold_stages(self):
        """Stages after every rate."""
        return [SedimentStage("bed grains held", "hold", (BedHold(),))]

    def bind(self, sim) -> "SedimentRuntime":
        return SedimentRuntime(self, sim)


def sediment_bed(scene, h: float):
    """The SedimentBed of a scene, or None if it has no sediment phase."""
    idx = tuple(k for k, p in enumerate(scene.phases) if p.kind == "sediment")
    if not idx:
        return None
    erodible = [k for k in idx if scene.phases[k].erosion is not None]
    if len(erodible) > 1:
        names = ", ".join(scene.phases[k].name for k in erodible)
        raise NotImplementedError(f"{scene.source}: one erodible sediment phase per scene is "
                                  f"supported, got {names}")
    model, fluid, law = None, -1, "default"
    if erodible:
        e = scene.phases[erodible[0]].erosion
        law = e.log_law
        model = Shields(properties=e.properties, curve=e.curve, slope=e.slope,
                        law=LogLaw.sphera() if law == "sphera" else LogLaw())
        fluid = [p.name for p in scene.phases].index(e.fluid)
    tol = (2.0 if scene.dimension == 2 else 4.0) * h
    return SedimentBed(phases=idx, model=model, eroding_phase=fluid, width=2.0 * h,
                       tolerance=tol, log_law=law)


# ---- the runtime -------------------------------------------------------------------------
class SedimentRuntime:
    """Per-simulation state of the bed: grain states, columns, partners, profile."""

    def __init__(self, model: SedimentBed, sim):
        s = sim.scene
        self.model, self.sim = model, sim
        self.n = n = sim.n_fluid
        self.dim = d = s.dimension
        self.h = s.h
        self.sediment = np.zeros(n, dtype=np.bool_)
        self.rho_sat = np.zeros(n)
        for k in model.phases:
            lo, hi = sim.ranges[k]
            self.sediment[lo:hi] = True
            self.rho_sat[lo:hi] = s.phases[k].eos.rho0
        self.state = np.full(n, itf.FLUID, dtype=np.int32)
        self.state[self.sediment] = itf.HIDDEN
        self._new = np.empty(n, dtype=np.int32)
        self.partner = np.full(n, itf.NO_PARTNER, dtype=np.int64)
        self.ratio = np.zeros(n)                 # tau_b / tau_c of the last test
        self.col = np.zeros(n, dtype=np.int64)
        hd = d - 1                               # horizontal axes
        self.lo = np.asarray(s.lower[:hd], dtype=np.float64)
        self.ncol = np.array([max(1, math.ceil((s.upper[a] - s.lower[a]) / model.width - 1e-9))
                              for a in range(hd)] + [1] * (2 - hd), dtype=np.int64)
        nc = int(np.prod(self.ncol[:hd]))
        self.inv_w = 1.0 / model.width
        self.top_bed = np.full(nc, -np.inf)
        self.top_fluid = np.full(nc, -np.inf)
        self.low_fluid = np.full(nc, -1, dtype=np.int64)
        self.normals = np.zeros((nc, d))
        self.p_bed = np.zeros(n)
        self.g = -float(s.gravity[-1]) if s.gravity else 0.0
        self.P = (np.asarray(model.model.params(), dtype=np.float64) if model.erodible
                  else np.zeros(1))
        self.nu_default = model.model.properties.nu_w if model.erodible else 1e-6
        self.profile_rows: list[str] = []       # CSV rows "time,x[,y],z_bed" at frames
        self._classified = False                 # partners of the current positions known
        # initial states and bed pressure (p of the fluid from its density first)
        sim.update_pressure()
        sim._neighbour_list()
        self._interface(sim.F)

    # ---- actions -------------------------------------------------------------------
    def run(self, action, F, R):
        if action == "erosion":
            # partners and normals of the current positions (so that only the states
            # persist between evaluations: a resumed run repeats an uninterrupted one)
            self._partners(F)
            itf.erosion_test(F.x, F.v, F.rho, F.mu, self.state, self.col, self.normals,
                             self.partner, self.n, self.P, self.nu_default, self._new, self.ratio)
            if self.sim.scene.outlets:
                # no deposition inside an outlet box (SPHERA keeps the state of grains
                # near an open section): a deposit there is held, so it would never drain
                # and would block the outlet's buffer
                moving = (self.state == itf.ERODED) & inside_outlets(self.sim.scene, F.x[: self.n])
                self._new[moving] = itf.ERODED
            # no grain changed state: the interface stage (same positions) would find the
            # same columns, states and partners, so it reuses them
            self._classified = bool(np.array_equal(self.state, self._new))
            self.state[:] = self._new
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

    def _partners(self, F):
        """Columns, states hidden/exposed, partners and normals of the current positions."""
        n, nl = self.n, self.sim.neighbours
        itf.column_index(F.x, self.lo, self.inv_w, self.ncol, n, self.col)
        itf.column_extremes(F.x, self.state, self.col, n, self.top_bed, self.low_fluid, self.top_fluid)
        itf.classify(F.x, self.state, self.col, self.top_bed, self.sediment, n, nl.offsets, nl.index,
                     2.0 * self.h, self.model.tolerance, self._new, self.partner)
        self.state[:] = self._new
        itf.column_extremes(F.x, self.state, self.col, n, self.top_bed, self.low_fluid, self.top_fluid)
        itf.column_normals(self.top_bed, self.ncol, self.inv_w, self.normals)

    def _interface(self, F):
        n = self.n
        if not self._classified:
            self._partners(F)
        self._classified = False
        itf.bed_pressure(F.x, F.p, F.rho, self.state, self.col, self.top_bed, self.low_fluid, n,
                         self.g, self.rho_sat, 0.5 * self.sim.scene.dx, self.p_bed)
        scene = self.sim.scene
        for k in self.model.phases:
            lo, hi = self.sim.ranges[k]
            s = self.state[lo:hi]
            bed = lo + np.flatnonzero((s == itf.HIDDEN) | (s == itf.EXPOSED))
            if len(bed) == 0:
                continue
            eos = scene.phases[k].eos
            p = self.p_bed[bed]
            F.p[bed] = p
            F.rho[bed] = eos.density(p)
            F.c[bed] = eos.sound_speed(F.rho[bed])
            F.v[bed] = 0.0

    # ---- queries ---------------------------------------------------------------------
    def bed_mask(self) -> np.ndarray:
        return (self.state == itf.HIDDEN) | (self.state == itf.EXPOSED)

    def bed_indices(self) -> np.ndarray:
        return np.flatnonzero(self.bed_mask())

    def counts(self) -> dict[str, int]:
        s = self.state[self.sediment]
        return {name: int(np.sum(s == k)) for k, name in itf.STATE_NAMES.items() if k != itf.FLUID}

    def point_state(self, n_total: int) -> np.ndarray:
        """int32 state of every particle (FLUID for other phases and walls)."""
        out = np.full(n_total, itf.FLUID, dtype=np.int32)
        out[: self.n] = self.state
        return out

    def column_centres(self) -> np.ndarray:
        """(ncolumns, D-1) horizontal centres of the columns [m]."""
        hd = self.dim - 1
        w = self.model.width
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
