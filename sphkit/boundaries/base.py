"""BoundaryModel contract.

A wall model tells the assembler three things:

- ``particles(dx, dim)``: wall particles to append after the fluid (positions, volumes);
  a model without particles (semi-analytic walls) returns empty arrays;
- ``stages(...)``: stages run before the fluid rates (e.g. extrapolating wall pressure);
- ``fluid_terms(...)``: which pair terms act between a fluid particle and the wall.

and the solver one: ``penetrations(x)``, the fluid particles that went through it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class BoundaryModel:
    name = "boundary"

    def particles(self, dx: float, dim: int) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def stages(self, *, wall_phase: int, fluid_phases, eos, gravity, no_slip: bool):
        raise NotImplementedError

    def fluid_terms(self, fluid_terms: list) -> list:
        raise NotImplementedError

    def penetrations(self, x: np.ndarray, dx: float) -> np.ndarray:
        """Indices of fluid particles (rows of x) on the wrong side of a wall; dx [m] is
        the particle spacing."""
        raise NotImplementedError
