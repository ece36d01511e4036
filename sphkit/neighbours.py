"""Fixed-radius neighbour search: who is within ``radius`` of whom.

Contract (every :class:`NeighbourSearch`): for positions ``x`` (N, D), D in {1, 2, 3},
[m], and a radius [m], particle ``j`` is a neighbour of ``i`` iff ``j != i`` and the
squared distance, evaluated in float64 exactly as

    d2 = sum_d (x[i, d] - x[j, d])**2      (d ascending, starting from 0.0)

satisfies ``d2 < radius * radius`` (strict; both products in float64). Duplicate points
are neighbours of each other.

Periodic axes: a search built with ``box=PeriodicBox(...)`` (:mod:`sphkit.periodic`)
replaces ``x[i, d] - x[j, d]`` along each periodic axis by its minimum image, so every
pair is found once, through the seam if that is shorter. Positions along a periodic axis
must lie in [lower, upper] of the box (the solver wraps them) and the period must be at
least 2 x radius (so that at most one image is within reach); otherwise ``ValueError``.
Without a box, or with no periodic axis in it, the search is exactly the non-periodic one.
The result is a CSR :class:`NeighbourList`; every row is sorted ascending, so the output
is deterministic, independent of the number of threads and identical between
:class:`CellList` and the :class:`AllPairs` reference.

Errors: a non-finite coordinate raises ``FloatingPointError`` naming the first bad
particle; a cell grid larger than ``CellList.max_cells`` raises ``ValueError`` (a
neighbour is never dropped silently).

The numba loops live in :mod:`sphkit.loops.cells`.
"""
from __future__ import annotations

import abc
import math
from dataclasses import dataclass

import numba
import numpy as np

from sphkit.loops import cells
from sphkit.periodic import PeriodicBox

__all__ = ["NeighbourList", "NeighbourSearch", "AllPairs", "CellList"]

# Cells are (1 + _CELL_SLACK) * radius wide. The slack absorbs the rounding of the cell
# coordinate floor((x - lo) * (1 / h)) (relative error ~3 ulp, i.e. < 7e-16 * n_d cells),
# so two particles that pass the d2 < radius**2 test always land in the same or adjacent
# cells as long as a grid dimension has fewer than ~1.5e10 cells; _MAX_CELLS_LIMIT keeps
# it so.
_CELL_SLACK = 1e-5
_MAX_CELLS_LIMIT = 2**33
_PARALLEL_TRANSPOSE_MIN = 100_000  # pairs; below this, one thread sorts the rows


@dataclass(frozen=True, eq=False)
class NeighbourList:
    """Neighbours in compressed sparse row form.

    ``offsets``: int64 (N+1,), ``offsets[0] == 0``, non-decreasing.
    ``index``: int32 (int64 if N >= 2**31), shape (offsets[-1],). The neighbours of
    particle ``i`` are ``index[offsets[i]:offsets[i+1]]``, sorted ascending, never ``i``.
    """

    offsets: np.ndarray
    index: np.ndarray

    def __post_init__(self):
        if self.offsets.ndim != 1 or self.offsets.size < 1 or self.index.ndim != 1:
            raise ValueError("NeighbourList needs 1-D offsets (N+1,) and a 1-D index")
        if self.index.size != self.offsets[-1]:
            raise ValueError(
                f"index has {self.index.size} entries but offsets[-1] = {self.offsets[-1]}"
            )

    @classmethod
    def empty(cls, n: int) -> "NeighbourList":
        """A list of ``n`` particles without any neighbour."""
        return cls(offsets=np.zeros(n + 1, np.int64), index=np.empty(0, _index_dtype(n)))

    def __len__(self) -> int:
        """Number of particles N (rows), not of pairs."""
        return self.offsets.size - 1

    @property
    def n_pairs(self) -> int:
        """Number of directed pairs (i, j), i.e. ``offsets[-1]``."""
        return int(self.offsets[-1])

    def counts(self) -> np.ndarray:
        """Number of neighbours of every particle, int64 (N,)."""
        return np.diff(self.offsets)

    def neighbours(self, i: int) -> np.ndarray:
        """Sorted neighbour indices of particle ``i`` (a view into ``index``)."""
        return self.index[self.offsets[i] : self.offsets[i + 1]]

    def expanded(self, rows: np.ndarray, n: int) -> "NeighbourList":
        """This list, built over the particles ``rows`` (increasing indices) of a set of
        ``n``, as a list over all ``n``: the other particles have no neighbour and are
        nobody's. Neighbours stay sorted ascending (``rows`` is increasing)."""
        counts = np.zeros(n + 1, np.int64)
        counts[np.asarray(rows) + 1] = self.counts()
        return NeighbourList(offsets=np.cumsum(counts),
                             index=np.asarray(rows, dtype=_index_dtype(n))[self.index])

    def pairs(self) -> set[tuple[int, int]]:
        """All directed pairs ``(i, j)`` as a set of Python ints (for tests; O(pairs))."""
        rows = np.repeat(np.arange(len(self), dtype=np.int64), self.counts())
        return set(zip(rows.tolist(), self.index.tolist()))


@dataclass(frozen=True, kw_only=True)
class NeighbourSearch(abc.ABC):
    """Abstract fixed-radius neighbour search (contract: module docstring).

    :meth:`build` validates the input and handles the trivial cases; subclasses
    implement :meth:`_search` for N >= 2 finite particles and ``radius**2 > 0``.
    ``box``: the domain with its periodic axes (None: no axis is periodic).
    """

    box: PeriodicBox | None = None

    @property
    def periodic(self) -> bool:
        return self.box is not None and self.box.any

    def _periods(self, dim: int) -> np.ndarray:
        """(3,) float64: the period of each axis, 0.0 where it is not periodic."""
        per = np.zeros(3)
        if self.periodic:
            if len(self.box.periodic) != dim:
                raise ValueError(f"the periodic box is {len(self.box.periodic)}D, the positions {dim}D")
            per[:dim] = self.box.period
        return per

    def _check_periodic(self, radius, lo, hi):
        """Positions inside the box and periods >= 2 radius along periodic axes."""
        for d in self.box.axes:
            a, b = self.box.lower[d], self.box.upper[d]
            if b - a < 2.0 * radius:
                raise ValueError(
                    f"periodic axis {d}: the period {b - a:.6g} m is shorter than 2 x the search "
                    f"radius {radius:.6g} m; make the domain longer along this axis or dx smaller")
            if lo[d] < a or hi[d] > b:
                raise ValueError(
                    f"periodic axis {d}: positions span [{lo[d]:.6g}, {hi[d]:.6g}] but must lie in "
                    f"the box [{a:.6g}, {b:.6g}] (wrap them first: PeriodicBox.wrap)")

    def build(self, x: np.ndarray, radius: float) -> NeighbourList:
        """Neighbour list of positions ``x`` (N, D) [m] for ``radius`` [m] (>= 0).

        ``x`` is converted with ``np.ascontiguousarray(x, dtype=float64)``. Raises
        ``FloatingPointError`` if a coordinate is NaN or infinite (naming the first such
        particle) and ``ValueError`` for a bad shape or radius.
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.ndim != 2 or not 1 <= x.shape[1] <= 3:
            raise ValueError(f"positions must have shape (N, D) with D in 1..3, got {x.shape}")
        radius = float(radius)
        if not radius >= 0.0:
            raise ValueError(f"radius must be >= 0, got {radius}")
        bad, lo, hi = cells.bounding_box(x)
        if bad >= 0:
            raise FloatingPointError(
                f"particle {bad} has a non-finite coordinate: x[{bad}] = {x[bad].tolist()}"
            )
        n = x.shape[0]
        r2 = radius * radius
        if self.periodic and n > 0:
            self._periods(x.shape[1])
            self._check_periodic(radius, lo, hi)
        if n < 2 or r2 == 0.0:  # no pair, or nothing can satisfy d2 < r2
            return NeighbourList.empty(n)
        return self._search(x, radius, r2, lo, hi)

    @abc.abstractmethod
    def _search(self, x, radius, r2, lo, hi) -> NeighbourList:
        """Neighbours of finite ``x`` (N >= 2, C-contiguous float64), ``r2 = radius**2 > 0``;
        ``lo``/``hi`` (D,) are the per-dimension bounds of ``x``."""


@dataclass(frozen=True, kw_only=True)
class AllPairs(NeighbourSearch):
    """O(N**2) reference: tests every pair (serial numba loops). For tests and small N."""

    def _search(self, x, radius, r2, lo, hi) -> NeighbourList:
        n, dim = x.shape
        per = self._periods(dim)[:dim].copy()
        counts = np.empty(n, np.int64)
        cells.all_pairs_count(x, r2, per, counts)
        offsets = _offsets(counts)
        index = np.empty(offsets[-1], _index_dtype(n))
        cells.all_pairs_fill(x, r2, per, offsets, index)
        return NeighbourList(offsets=offsets, index=index)


@dataclass(frozen=True, kw_only=True)
class CellList(NeighbourSearch):
    """Uniform cell grid over the particles' bounding box, cells (1 + 1e-5) * radius wide.

    Each build: bounding box, cell id per particle, counting sort by cell, then two
    ``prange`` passes over particles (count, fill) scanning the 3**(D-1) strips of
    adjacent cells, then a transpose that sorts all rows (see :mod:`sphkit.loops.cells`).
    Cost O(N * candidates + cells); memory O(N + pairs + cells).

    ``max_cells``: largest admissible grid (cells, 8 bytes each). Particles spread wider
    than that relative to ``radius`` raise ``ValueError``.

    Periodic axes: the grid spans the box along them (floor(period / cell) cells, the
    last one wider) and its stencil wraps; the passes are then the ``*_periodic`` loops.
    """

    max_cells: int = 50_000_000

    def __post_init__(self):
        if not 1 <= self.max_cells <= _MAX_CELLS_LIMIT:
            raise ValueError(f"max_cells must be in [1, 2**33], got {self.max_cells}")

    def _search(self, x, radius, r2, lo, hi) -> NeighbourList:
        n, dim = x.shape
        h = radius * (1.0 + _CELL_SLACK)
        inv_h = 1.0 / h  # finite: r2 > 0 implies radius > 1e-162
        shape = [1, 1, 1]
        per = self._periods(dim)
        lo = lo.copy()
        for d in range(dim):
            if per[d] > 0.0:                    # the grid tiles the period exactly
                lo[d] = self.box.lower[d]
                shape[d] = max(1, math.floor(per[d] * inv_h))
                if shape[d] >= self.max_cells:
                    raise self._too_far(lo, hi, radius, f"periodic dimension {d} alone needs {shape[d]}")
                continue
            cells_d = (float(hi[d]) - float(lo[d])) * inv_h  # same arithmetic as cell_ids
            if not math.isfinite(cells_d) or cells_d >= self.max_cells:
                raise self._too_far(lo, hi, radius, f"dimension {d} alone needs {cells_d:.3g}")
            shape[d] = math.floor(cells_d) + 1
        n0, n1, n2 = shape
        ncells = n0 * n1 * n2
        if ncells > self.max_cells:
            raise self._too_far(lo, hi, radius, f"the grid {n0} x {n1} x {n2} needs {ncells}")

        cell = np.empty(n, np.int64)
        cells.cell_ids(x, lo, inv_h, n0, n1, n2, cell)
        start = np.empty(ncells + 1, np.int64)
        order = np.empty(n, np.int64)
        xs = np.empty((3, n), np.float64)
        cell_sorted = np.empty(n, np.int64)
        cells.bin_particles(x, cell, ncells, start, order, xs, cell_sorted)

        counts = np.empty(n, np.int64)
        if self.periodic:
            cells.cell_count_periodic(xs, order, cell_sorted, start, n0, n1, n2, dim, r2, per, counts)
        else:
            cells.cell_count(xs, order, cell_sorted, start, n0, n1, n2, dim, r2, counts)
        offsets = _offsets(counts)
        rows = np.empty(offsets[-1], _index_dtype(n))
        if self.periodic:
            cells.cell_fill_periodic(xs, order, cell_sorted, start, n0, n1, n2, dim, r2, per, offsets, rows)
        else:
            cells.cell_fill(xs, order, cell_sorted, start, n0, n1, n2, dim, r2, offsets, rows)
        return NeighbourList(offsets=offsets, index=_sorted_rows(offsets, rows))

    def _too_far(self, lo, hi, radius, detail) -> ValueError:
        box = ", ".join(f"[{a:.6g}, {b:.6g}]" for a, b in zip(lo.tolist(), hi.tolist()))
        extent = ", ".join(f"{b - a:.6g}" for a, b in zip(lo.tolist(), hi.tolist()))
        return ValueError(
            f"particles spread too far for a cell list: bounding box {box} "
            f"(extent {extent}) with radius {radius:.6g}; {detail} cells, "
            f"max_cells = {self.max_cells}. Check for runaway particles, or raise max_cells."
        )


def _index_dtype(n: int):
    return np.int32 if n < 2**31 else np.int64


def _offsets(counts: np.ndarray) -> np.ndarray:
    offsets = np.empty(counts.size + 1, np.int64)
    offsets[0] = 0
    np.cumsum(counts, out=offsets[1:])
    return offsets


def _sorted_rows(offsets: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """The rows of a symmetric neighbour relation, each sorted ascending, by transposition
    (see :mod:`sphkit.loops.cells`): one chunk of particles (about equal pairs) per numba
    thread. The result does not depend on the number of chunks."""
    n = offsets.size - 1
    n_pairs = int(offsets[-1])
    chunks = numba.get_num_threads() if n_pairs >= _PARALLEL_TRANSPOSE_MIN else 1
    bounds = np.searchsorted(offsets, (n_pairs * np.arange(chunks + 1)) // chunks)
    bounds = bounds.astype(np.int64)
    bounds[0], bounds[-1] = 0, n
    if chunks == 1:
        cursor = offsets[:-1].reshape(1, n).copy()
    else:
        cursor = np.empty((chunks, n), np.int64)
        cells.transpose_cursors(offsets, rows, bounds, cursor)
    index = np.empty_like(rows)
    cells.transpose_rows(offsets, rows, bounds, cursor, index)
    return index
