"""The assembler: Scene -> Plan.

A :class:`Plan` is plain data: the phases, the ordered stages of one rate evaluation,
the terms in each stage with the phase pairs they act on, and the fields to allocate.
Only the effects the scene calls for are assembled:

- the pair terms of the balance equations declare themselves from the two materials
  (:meth:`sphkit.terms.Term.declare`, registry :data:`sphkit.terms.BALANCE_TERMS`):
  laminar viscosity only between viscous phases, artificial viscosity only where alpha or
  beta > 0, the energy equation wherever the equation of state depends on e; a scene
  removes any of them by key and adds on-request ones (``[phases.<name>.terms]``),
- gravity only if g != 0,
- pressure smoothing / XSPH only for phases that ask for them,
- the viscosity switch (per-particle alpha, field ``alpha``, :mod:`sphkit.viscosity_switch`)
  only for phases that ask for it,
- wall stages only if the scene has walls,
- sediment stages (interface columns, bed pressure, bed held) only with a sediment phase,
  and the erosion criterion only if that phase is erodible (has an erosion table).

``print(plan)`` reads like the methods section of a paper; ``plan.to_json()`` is what
``sphkit plan --json`` prints and what the result file stores.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from .boundaries import make_boundary
from .erosion.bed import sediment_bed
from .outlets import outlets_of
from .fields import ALWAYS
from .implicit import ImplicitViscosity, implicit_phases
from .kernels import kernel_from_name
from .periodic import PeriodicBox
from .scene import Scene
from .stages import (EosOp, GatherStage, MapItem, MapStage, PairRule, RowStage, RuntimeStage,
                     SummationStage)
from .terms import BALANCE_TERMS, Gravity, Pair, PressureSmoothing, PressureSmoothingSum
from .terms.smoothing import UNSCALED
from .terms.cavitation import CavitationFloor
from .terms.grad_h import SummationDensity
from .viscosity_switch import viscosity_switch_of


@dataclass
class Plan:
    scene: Scene
    kernel: object
    phase_names: list[str]            # fluid phases, then "walls" if walls have particles
    n_fluid_phases: int
    boundary: object | None
    sediment: object | None = None    # a SedimentBed (sphkit.erosion.bed) or None
    implicit: object | None = None    # an ImplicitViscosity (sphkit.implicit) or None
    outlets: object | None = None     # an Outlets (sphkit.outlets) or None
    switch: object | None = None      # a ViscositySwitch (sphkit.viscosity_switch) or None
    stages: list = field(default_factory=list)
    fields: set[str] = field(default_factory=set)
    notes: list[str] = field(default_factory=list)    # choices the assembler made for the user

    @property
    def h(self) -> float:
        return self.scene.h

    @property
    def adaptive(self) -> bool:
        """Per-particle smoothing lengths (some phase has h = "adaptive")."""
        return any(p.adaptive for p in self.scene.phases)

    @property
    def grad_h(self) -> bool:
        """Per-particle smoothing lengths by grad-h SPH (the phases have h = "grad-h")."""
        return any(p.grad_h for p in self.scene.phases)

    @property
    def support_radius(self) -> float:
        return self.kernel.support * self.scene.h

    @property
    def box(self) -> PeriodicBox | None:
        """The domain with its periodic axes, or None if no axis is periodic."""
        s = self.scene
        if not any(s.periodic):
            return None
        return PeriodicBox(lower=s.lower, upper=s.upper, periodic=s.periodic)

    @property
    def runtimes(self) -> list:
        """The runtime components (sphkit.runtime), in the order they are bound: walls,
        sediment bed, outlets, implicit viscosity, viscosity switch."""
        return [c for c in (self.boundary, self.sediment, self.outlets, self.implicit, self.switch)
                if c is not None]

    @property
    def wall_phase(self) -> int | None:
        particles = self.boundary is not None and self.boundary.has_particles
        return self.n_fluid_phases if particles else None

    def terms(self):
        out = []
        for stage in self.stages:
            ops = [it.op for it in stage.items] if isinstance(stage, MapStage) else stage.terms
            out += [op for op in ops if all(op is not o for o in out)]
        return out

    def term_names(self) -> set[str]:
        return {getattr(t, "name") for t in self.terms()}

    # ---- presentation -------------------------------------------------------------
    def _phases(self, idx):
        return ", ".join(self.phase_names[i] for i in idx)

    def to_dict(self) -> dict:
        stages = []
        for stage in self.stages:
            if isinstance(stage, GatherStage):
                stages.append({
                    "name": stage.name, "kind": "gather", "targets": stage.targets,
                    "rules": [{"phases_i": [self.phase_names[i] for i in r.phases_i],
                               "phases_j": [self.phase_names[j] for j in r.phases_j],
                               "terms": [_term_dict(t) for t in r.terms]} for r in stage.rules]})
            elif isinstance(stage, RuntimeStage):
                stages.append({"name": stage.name, "kind": "runtime",
                               "runtime": stage.runtime.name, "action": stage.action,
                               "terms": [_term_dict(t) for t in stage.terms]})
            elif isinstance(stage, RowStage):
                stages.append({"name": stage.name, "kind": "rows", "targets": stage.targets, "blocks": [
                    {"guard": b.guard.name, "rules": [
                        {"phases": [self.phase_names[k] for k in r.phases],
                         "terms": [_term_dict(t) for t in r.terms]} for r in b.rules]}
                    for b in stage.blocks]})
            else:
                stages.append({
                    "name": stage.name, "kind": "map",
                    "items": [{"phases": [self.phase_names[i] for i in it.phases],
                               **_term_dict(it.op)} for it in stage.items]})
        s = self.scene
        return {
            "scene": s.name, "dimension": s.dimension,
            "kernel": self.kernel.name, "h": s.h, "h_over_dx": s.h_over_dx, "dx": s.dx,
            "support_radius": self.support_radius, "integrator": s.integrator, "cfl": s.cfl,
            "boundary": getattr(self.boundary, "name", None),
            **({"periodic": list(s.periodic)} if self.box else {}),
            **({"adaptive_h": {p.name: p.eta or s.h_over_dx for p in s.phases if p.adaptive}}
               if self.adaptive else {}),
            **({"h_scheme": "grad-h"} if self.grad_h else {}),
            "phases": self.phase_names, "stages": stages, "fields": sorted(self.fields),
            **({"updates": [_term_dict(self.implicit)]} if self.implicit is not None else {}),
            "notes": list(self.notes),
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def __str__(self) -> str:
        s = self.scene
        L = [f"Plan for scene '{s.name}' ({s.dimension}D)",
             f"  Kernel: {type(self.kernel).__name__}, h = {s.h_over_dx:g} dx = {s.h:.4g} m "
             f"(dx = {s.dx:g} m), support {self.kernel.support:g}h.",
             *([f"  Adaptive h for {', '.join(p.name for p in s.phases if p.adaptive)}: "
                f"h_i = eta (m_i/rho_i)^(1/{s.dimension}) with eta = "
                f"{', '.join(f'{p.eta or s.h_over_dx:g}' for p in s.phases if p.adaptive)}; "
                + ("summation density solved with h by Newton iteration, Omega_i corrections "
                   "[grad-h SPH: Springel & Hernquist 2002; Price 2012]." if self.grad_h else
                   "pair kernel (W(r, h_i) + W(r, h_j))/2 [Hernquist & Katz 1989].")]
               if self.adaptive else []),
             f"  Time integration: {s.integrator}, CFL {s.cfl:g}; dt limited by sound speed, "
             f"force{' and viscosity' if 'mu' in self.fields else ''}.",
             f"  Phases: {', '.join(self.phase_names)}"
             + (f"; walls: {self.boundary.name}" if self.boundary else "; no walls") + ".",
             *([f"  Periodic along {self.box.describe()}: minimum-image pair vectors."]
               if self.box else []),
             *[f"  Wall side {side} moves at {list(v)} m/s (tangential, constant)."
               for side, v in getattr(self.boundary, "velocity", ())],
             "  Each rate evaluation runs, in order:"]
        for k, stage in enumerate(self.stages, 1):
            L.append(f"  {k}. {stage.name}")
            if isinstance(stage, GatherStage):
                for r in stage.rules:
                    L.append(f"     for {self._phases(r.phases_i)} <- {self._phases(r.phases_j)}:")
                    L += [f"       - {_label(t)}: {t.describe()}" for t in r.terms]
            elif isinstance(stage, RuntimeStage):
                L += [f"     - {t.name}: {t.describe()}" for t in stage.terms]
            elif isinstance(stage, RowStage):
                for b in stage.blocks:
                    for r in b.rules:
                        L.append(f"     where {b.guard.name}, for {self._phases(r.phases)}:")
                        L += [f"       - {t.name}: {t.describe()}" for t in r.terms]
            else:
                for it in stage.items:
                    desc = f": {it.op.describe()}" if hasattr(it.op, "describe") else ""
                    L.append(f"     [{self._phases(it.phases)}] {it.op.name}{desc}")
        if self.implicit is not None:
            L.append("  After each velocity update of the integrator:")
            L.append(f"     - {self.implicit.name}: {self.implicit.describe()}")
        L.append(f"  Fields allocated: {', '.join(sorted(self.fields))}.")
        L += [f"  Note: {n}" for n in self.notes]
        return "\n".join(L)


def _label(t) -> str:
    """A term's name with its scene-file key (what ``[phases.<name>.terms]`` removes)."""
    key = getattr(t, "key", "")
    return f"{t.name} ({key})" if key else t.name


def _term_dict(t) -> dict:
    if isinstance(t, EosOp):
        return {"name": t.name, "law": type(t.eos).__name__,
                "params": dict(zip(t.eos.param_names, t.eos.params()))}
    params = {k: v for k, v in vars(t).items()}
    return {"name": t.name, "equation": t.equation, "reference": t.reference,
            "params": {k: (list(v) if isinstance(v, tuple) else v) for k, v in params.items()}}


def balance_terms(a, b, h, g=(), adaptive=False) -> tuple:
    """The pair terms acting on fluid phase a from phase b (None: dummy wall particles),
    in registry order: each registered term declares itself from the two materials, less
    the ones phase a's scene table removes, plus the on-request ones it adds;
    ``adaptive``: the plan has per-particle smoothing lengths (grad-h SPH at the end
    of the pair whose phase takes it; :class:`~sphkit.terms.base.Pair`)."""
    pair = Pair(a=a, b=b, h=h, g=tuple(g), adaptive=adaptive,
                grad_h=b is not None and getattr(a, "grad_h", False),
                grad_h_b=b is not None and getattr(b, "grad_h", False))
    terms = []
    for cls in BALANCE_TERMS:
        options = a.terms_add.get(cls.key)
        if cls.key in a.terms_remove or (cls.on_request and options is None):
            continue
        term = cls.declare(pair, options or {})
        if term is not None:
            terms.append(term)
    return tuple(terms)


def assemble(scene: Scene) -> Plan:
    """Build the plan of a scene: only the terms, stages and fields it needs."""
    kernel = kernel_from_name(scene.kernel)
    h = scene.h
    phases = list(scene.phases)
    nfp = len(phases)
    names = [p.name for p in phases]
    boundary = make_boundary(scene, kernel.support * h) if scene.walls is not None else None
    if boundary is not None and boundary.has_particles:
        names.append("walls")
    plan = Plan(scene=scene, kernel=kernel, phase_names=names, n_fluid_phases=nfp, boundary=boundary)
    plan.sediment = sediment_bed(scene, h)
    implicit = implicit_phases(scene)
    if implicit:
        plan.implicit = ImplicitViscosity(phases=tuple(names[k] for k in implicit), indices=implicit, h=h)
    fluid = tuple(range(nfp))
    everyone = tuple(range(len(names)))

    grad_h = tuple(k for k, p in enumerate(phases) if p.grad_h)
    if grad_h:
        plan.stages.append(SummationStage("summation density", "fluid",
                                          (PairRule(grad_h, fluid, (SummationDensity(),)),),
                                          zero=("rsum", "hsum")))
    eos_items = []
    for k, p in enumerate(phases):
        eos_items.append(MapItem((k,), EosOp(p.eos, "pressure")))
        if p.cavitation_pressure is not None:
            eos_items.append(MapItem((k,), CavitationFloor(p_cav=p.cavitation_pressure)))
    plan.stages.append(MapStage("equation of state", tuple(eos_items)))
    if plan.sediment is not None:
        plan.stages += plan.sediment.erosion_stages()
    if boundary is not None:
        ref = names.index(scene.walls.fluid)
        plan.stages += boundary.stages(wall_phase=nfp, fluid_phases=fluid, eos=phases[ref].eos,
                                       gravity=scene.gravity,
                                       no_slip=any(p.viscosity > 0 for p in phases))

    smoothed = [k for k, p in enumerate(phases) if p.pressure_smoothing > 0]
    if smoothed and boundary is not None and not boundary.supports_pressure_smoothing:
        plan.notes.append(
            f"pressure smoothing of {', '.join(names[k] for k in smoothed)} is switched off: "
            f"with {boundary.name} walls it made the tank at rest unstable in our tests "
            f"(sphkit/boundaries/semi_analytic.py)")
        smoothed = []
    if smoothed:
        w0 = kernel.sigma(scene.dimension) / h**scene.dimension * kernel.bodies(scene.dimension)[0](0.0)
        sums, update = (boundary.smoothing_terms(scene.gravity) if boundary is not None
                        else (PressureSmoothingSum(), PressureSmoothing))
        plan.stages.append(GatherStage("pressure smoothing sums", "fluid",
                                       (PairRule(tuple(smoothed), everyone, (sums,)),),
                                       zero=("sw", "sp")))
        items = []
        for k in smoothed:
            p = phases[k]
            form = UNSCALED[update] if p.pressure_smoothing_form == "paper" else update
            items.append(MapItem((k,), form(
                theta_p=p.pressure_smoothing, c0=p.eos.reference_sound_speed(), h=h, w0=w0)))
            items.append(MapItem((k,), EosOp(p.eos, "density")))
        plan.stages.append(MapStage("pressure smoothing", tuple(items)))

    if plan.sediment is not None:
        plan.stages += plan.sediment.interface_stages()

    rules = []
    adaptive = any(p.adaptive for p in phases)
    for k, a in enumerate(phases):
        by_terms: dict[tuple, list[int]] = {}
        extra = boundary.fluid_pair_terms(scene.gravity) if boundary is not None else ()
        for j, b in enumerate(phases):
            by_terms.setdefault(balance_terms(a, b, h, scene.gravity, adaptive) + extra, []).append(j)
        if boundary is not None and boundary.has_particles:
            by_terms.setdefault(balance_terms(a, None, h, scene.gravity), []).append(nfp)
        for terms, js in by_terms.items():
            rules.append(PairRule((k,), tuple(js), terms))
    rules = _merge_i(rules)
    zero = ["drho", "dv"]            # the rates every integrator reads, then what terms write
    zero += sorted({f for r in rules for t in r.terms for f in t.writes} - set(zero))
    plan.stages.append(GatherStage("balance equations", "fluid", tuple(rules), zero=tuple(zero)))
    if boundary is not None:
        plan.stages += boundary.rate_stages(phases, scene=scene, kernel=kernel)

    if any(a != 0.0 for a in scene.gravity):
        g = Gravity(g=tuple(scene.gravity))
        plan.stages.append(MapStage("body forces", (MapItem(fluid, g),)))
    if plan.sediment is not None:
        plan.stages += plan.sediment.hold_stages()
    plan.outlets = outlets_of(scene)
    if plan.outlets is not None:
        plan.stages += plan.outlets.stages()
    plan.switch = viscosity_switch_of(scene)       # last: it reads the complete d rho/dt
    if plan.switch is not None:
        plan.stages += plan.switch.stages()

    used = set(ALWAYS)
    for t in plan.terms():
        used |= set(getattr(t, "reads", ())) | set(getattr(t, "writes", ()))
    if any(p.eos.needs_energy for p in phases):
        used |= {"e", "de"}
    if any(p.viscosity > 0 for p in phases):
        used.add("mu")
    if adaptive:
        used.add("h")
    if grad_h:
        used.add("omega")
    plan.fields |= used
    return plan


def _merge_i(rules):
    """Merge rules that differ only in phase i (same j-set, same terms)."""
    merged: dict[tuple, list[int]] = {}
    for r in rules:
        merged.setdefault((r.phases_j, r.terms), []).extend(r.phases_i)
    return [PairRule(tuple(i), j, t) for (j, t), i in merged.items()]
