"""Which particles a frame shows and in which colours (pure functions of a frame)."""
from __future__ import annotations

import numpy as np

from . import colors, fields


def masks(frame, phases: list[str], shown: dict[str, bool], wall_code: int | None):
    """(fluid, walls) boolean masks: ``fluid`` = not walls and of a phase switched on in
    ``shown`` (phase name -> bool; codes without a name are shown)."""
    n = len(frame["points"])
    phase = frame.get("phase")
    if phase is None:
        return np.ones(n, bool), np.zeros(n, bool)
    on = np.ones(max(len(phases), int(phase.max(initial=0)) + 1), bool)
    for code, name in enumerate(phases):
        on[code] = shown.get(name, True)
    walls = phase == wall_code if wall_code is not None else np.zeros(n, bool)
    return on[np.clip(phase, 0, len(on) - 1)] & ~walls, walls


def paint(frame, mask, option: str, *, cmap: str, value_range=None, units=None,
          category_name=str) -> tuple[np.ndarray, str, tuple[float, float] | None]:
    """Colours of the ``mask``-ed particles by ``option``: (rgb (M, 3) uint8, legend HTML,
    range used or None for a categorical field). ``value_range`` None: the frame's range."""
    vals = fields.values(frame, option)[mask]
    if fields.is_integer(frame, option):
        codes = np.unique(vals)
        if len(codes) <= fields.MAX_CATEGORIES:
            entries = [(category_name(int(c)), colors.category_color(c)) for c in codes]
            return colors.map_categorical(vals), colors.legend_categorical(option, entries), None
    lo, hi = value_range if value_range is not None else colors.finite_range(vals)
    unit = (units or {}).get(option.strip("|").split(" ")[0], "")
    label = f"{option} [{unit}]" if unit and unit != "-" else option
    return (colors.map_continuous(vals, lo, hi, cmap),
            colors.legend_continuous(label, lo, hi, cmap), (lo, hi))
