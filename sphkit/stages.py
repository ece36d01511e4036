"""Stage descriptions: plain data shared by the assembler (:mod:`sphkit.plan`) and the
code generator (:mod:`sphkit.loops.fused`). No numerics here.

- :class:`GatherStage`: for each target particle i (fluid or walls), sum over neighbours j;
  each :class:`PairRule` says which terms act when phase(i) and phase(j) are in its sets.
  :class:`SummationStage`: one the grad-h iteration runs (sphkit.grad_h).
- :class:`MapStage`: per-particle operations over phase ranges (particle terms, EOS).
- :class:`RowStage`: for each target row i, blocks of per-row terms under a guard on a
  field of row i (e.g. a wall within the support), each block's terms in phase rules
  (the wall terms of semi-analytic walls).
- :class:`RuntimeStage`: an action of a runtime component (:mod:`sphkit.runtime`: wall
  integrals, the sediment bed, outlets), run by its bound runtime.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class PairRule:
    phases_i: tuple[int, ...]
    phases_j: tuple[int, ...]
    terms: tuple[Any, ...]


@dataclass(frozen=True)
class GatherStage:
    name: str
    targets: str                 # "fluid" (less the held rows: Simulation.gather_rows) or "walls"
    rules: tuple[PairRule, ...]
    zero: tuple[str, ...]        # Rates fields cleared before the stage

    @property
    def terms(self):
        return [t for r in self.rules for t in r.terms]


@dataclass(frozen=True)
class SummationStage(GatherStage):
    """The neighbour sums of grad-h SPH's summation density (a gather stage): the solver
    hands it to the density-h iteration (:mod:`sphkit.grad_h`), which runs it over the
    rows not yet converged, instead of running it once."""


@dataclass(frozen=True)
class EosOp:
    """p, c from rho (direction "pressure") or rho, c from p (direction "density")."""

    eos: Any
    direction: str = "pressure"

    @property
    def name(self):
        what = "p, c from rho" if self.direction == "pressure" else "rho, c from p"
        return f"{type(self.eos).__name__}: {what}"

    def params_at(self, dt):
        return tuple(float(a) for a in self.eos.params())

    def describe(self):
        """The law's constants as name = value pairs (SI units)."""
        values = ", ".join(f"{k} = {v:.6g}" for k, v in zip(self.eos.param_names, self.eos.params()))
        return values


@dataclass(frozen=True)
class MapItem:
    phases: tuple[int, ...]
    op: Any                      # a particle Term or an EosOp


@dataclass(frozen=True)
class MapStage:
    name: str
    items: tuple[MapItem, ...]


@dataclass(frozen=True)
class RowGuard:
    """The condition ``field[i] op value`` (op "<" or ">") under which a row's block of
    terms runs; the value is a parameter of the generated loop, not a constant of it."""

    field: str
    op: str
    value: float

    def __post_init__(self):
        if self.op not in ("<", ">"):
            raise ValueError(f"RowGuard op must be '<' or '>', got {self.op!r}")

    @property
    def name(self):
        return f"{self.field} {self.op} {self.value:g}"

    def params_at(self, dt):
        return (float(self.value),)


@dataclass(frozen=True)
class RowRule:
    phases: tuple[int, ...]      # the phases of row i the terms act on
    terms: tuple[Any, ...]       # per-row terms: body(P, a_i, b_i, ...) over their reads


@dataclass(frozen=True)
class RowBlock:
    guard: RowGuard
    rules: tuple[RowRule, ...]


@dataclass(frozen=True)
class RowStage:
    """A parallel loop over the target rows ("fluid": the moving fluid rows, as for a
    gather stage); per row, each block whose guard holds adds its phase's terms."""

    name: str
    targets: str
    blocks: tuple[RowBlock, ...]

    @property
    def terms(self):
        out = []
        for b in self.blocks:
            for r in b.rules:
                out += [t for t in r.terms if all(t is not o for o in out)]
        return out


@dataclass(frozen=True, eq=False)
class RuntimeStage:
    """An action of a runtime component (:mod:`sphkit.runtime`): the solver calls
    ``run(action, F, R)`` of the runtime bound from ``runtime``; ``terms`` describe the
    equations it applies (for the plan). The code generator skips it."""

    name: str
    runtime: Any                 # the RuntimeComponent (plan level) whose runtime runs it
    action: str
    terms: tuple[Any, ...]
