"""Point fields a frame can be coloured by.

Options are derived from the frame's arrays: a scalar field by its name (``pressure``), a
vector field by its magnitude (``|velocity|``) and its components (``velocity x``). Integer
fields (``phase``, a ``state`` field, ``id``) are categorical when they take few values.
"""
from __future__ import annotations

import numpy as np

PREFERRED = ("pressure", "|velocity|", "density", "phase", "internal_energy")
MAX_CATEGORIES = 12  # an integer field with more distinct values is coloured continuously
AXES = "xyz"


def color_options(frame: dict[str, np.ndarray], dim: int = 3) -> list[str]:
    """The colour-by choices for a frame, most useful first."""
    opts = []
    for name, arr in frame.items():
        if name == "points":
            continue
        if arr.ndim == 2:
            opts.append(f"|{name}|")
            opts += [f"{name} {AXES[c]}" for c in range(min(arr.shape[1], max(dim, 1), 3))]
        else:
            opts.append(name)
    first = [o for o in PREFERRED if o in opts]
    return first + [o for o in opts if o not in first]


def _parse(option: str) -> tuple[str, str | int | None]:
    if option.startswith("|") and option.endswith("|"):
        return option[1:-1], "magnitude"
    name, _, axis = option.rpartition(" ")
    if name and axis in AXES:
        return name, AXES.index(axis)
    return option, None


def values(frame: dict[str, np.ndarray], option: str) -> np.ndarray:
    """The per-point values of ``option`` (float64; integer fields keep their dtype)."""
    name, part = _parse(option)
    if name not in frame:
        raise KeyError(f"no field {name!r} in this frame (fields: {sorted(frame)})")
    arr = frame[name]
    if part == "magnitude":
        return np.sqrt(np.einsum("ij,ij->i", arr, arr, dtype=np.float64))
    if isinstance(part, int):
        return arr[:, part].astype(np.float64)
    if arr.ndim == 2:                      # a vector option asked for without a part
        return np.sqrt(np.einsum("ij,ij->i", arr, arr, dtype=np.float64))
    return arr if arr.dtype.kind in "iu" else arr.astype(np.float64)


def is_integer(frame: dict[str, np.ndarray], option: str) -> bool:
    name, part = _parse(option)
    return part is None and name in frame and frame[name].dtype.kind in "iu"
