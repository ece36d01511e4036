"""Tests of sphkit.neighbours: CellList against the AllPairs reference and a dense NumPy twin.

The contract under test: j is a neighbour of i iff j != i and
d2 = sum_d (x[i,d] - x[j,d])**2 (d ascending) < radius * radius, rows sorted ascending.
Sizes shrink under NUMBA_DISABLE_JIT=1, where the loops run as plain Python.
"""
from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sphkit.neighbours as nbmod
from sphkit.loops import cells
from sphkit.neighbours import AllPairs, CellList, NeighbourList, NeighbourSearch

JIT = not numba.config.DISABLE_JIT
N_MAX = 400 if JIT else 50
EXAMPLES = 60 if JIT else 12
SETTINGS = settings(
    deadline=None, max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow]
)


# -- helpers --------------------------------------------------------------------------------
def dense_pairs(x, radius) -> set[tuple[int, int]]:
    """NumPy twin: dense squared-distance matrix, summed over d ascending from 0.0."""
    x = np.asarray(x, dtype=np.float64)
    n, dim = x.shape
    d2 = np.zeros((n, n))
    for d in range(dim):
        diff = x[:, None, d] - x[None, :, d]
        d2 = d2 + diff * diff
    mask = d2 < radius * radius
    np.fill_diagonal(mask, False)
    i, j = np.nonzero(mask)
    return set(zip(i.tolist(), j.tolist()))


def check_structure(nl: NeighbourList, n: int) -> None:
    """CSR invariants: dtypes, shapes, sorted rows without self, symmetry."""
    assert len(nl) == n
    assert nl.offsets.dtype == np.int64 and nl.offsets.shape == (n + 1,)
    assert nl.index.dtype == np.int32 and nl.index.shape == (nl.offsets[-1],)
    assert nl.offsets[0] == 0 and np.all(np.diff(nl.offsets) >= 0)
    for i in range(n):
        row = nl.neighbours(i)
        assert np.all(np.diff(row) > 0), f"row {i} not strictly ascending: {row}"
        assert i not in row
        if row.size:
            assert 0 <= row[0] and row[-1] < n
    pairs = nl.pairs()
    assert all((j, i) in pairs for (i, j) in pairs), "relation not symmetric"


def assert_same(a: NeighbourList, b: NeighbourList) -> None:
    np.testing.assert_array_equal(a.offsets, b.offsets)
    np.testing.assert_array_equal(a.index, b.index)


@st.composite
def clouds(draw, n_max=N_MAX):
    """(x, radius) for 1D/2D/3D clouds of several kinds, from a seeded generator."""
    n = draw(st.integers(0, n_max))
    dim = draw(st.integers(1, 3))
    kind = draw(st.sampled_from(["uniform", "clustered", "duplicates", "lattice", "flat"]))
    seed = draw(st.integers(0, 2**32 - 1))
    scale = draw(st.sampled_from([1e-3, 1.0, 37.0]))
    offset = draw(st.sampled_from([0.0, 1.0, -250.0, 1e6]))
    rng = np.random.default_rng(seed)
    if kind == "uniform":
        x = rng.random((n, dim)) * scale
    elif kind == "clustered":  # a few tight blobs plus a sparse background
        centres = rng.random((rng.integers(1, 5), dim)) * scale
        member = rng.integers(0, len(centres), n)
        x = centres[member] + rng.normal(size=(n, dim)) * scale * 10.0 ** rng.uniform(-4, -1)
        far = rng.random(n) < 0.1
        x[far] = rng.random((int(far.sum()), dim)) * scale
    elif kind == "duplicates":  # many exactly coincident points
        base = rng.random((max(1, n // 4), dim)) * scale
        x = base[rng.integers(0, len(base), n)]
    elif kind == "lattice":  # integer lattice points (many on cell faces), subsampled
        side = max(1, int(round(n ** (1.0 / dim))) + 1)
        x = rng.integers(0, side, size=(n, dim)).astype(np.float64) * scale
    else:  # "flat": zero extent in all but one dimension
        x = np.zeros((n, dim))
        x[:, 0] = rng.random(n) * scale
    x = x + offset
    if kind == "lattice":
        radius = scale * draw(st.sampled_from([0.5, 1.0, 1.0000001, math.sqrt(2.0), 2.0, 2.6]))
    else:
        radius = scale * 10.0 ** draw(st.floats(-2.5, 0.3))
    return x, radius


# -- equivalence ------------------------------------------------------------------------------
@SETTINGS
@given(clouds())
def test_cell_list_equals_all_pairs_and_dense_twin(cloud):
    x, radius = cloud
    got = CellList().build(x, radius)
    ref = AllPairs().build(x, radius)
    assert_same(got, ref)
    check_structure(got, len(x))
    assert got.pairs() == dense_pairs(x, radius)


@SETTINGS
@given(clouds(), st.sampled_from([1, 7, 64]))
def test_chunked_transpose_sorts_rows_for_any_chunking(cloud, chunks):
    """The row-sorting transpose gives the same result for any number of chunks."""
    x, radius = cloud
    ref = AllPairs().build(x, radius)
    n = len(ref)
    if n == 0:
        return
    # unsorted rows: reverse every row of the reference
    rows = ref.index.copy()
    for i in range(n):
        rows[ref.offsets[i] : ref.offsets[i + 1]] = rows[ref.offsets[i] : ref.offsets[i + 1]][::-1]
    bounds = np.unique(np.linspace(0, n, chunks + 1).astype(np.int64))
    bounds = np.concatenate([[0], bounds[1:-1], [n], [n]]).astype(np.int64)  # + empty chunk
    cursor = np.empty((bounds.size - 1, n), np.int64)
    cells.transpose_cursors(ref.offsets, rows, bounds, cursor)
    index = np.empty_like(rows)
    cells.transpose_rows(ref.offsets, rows, bounds, cursor, index)
    np.testing.assert_array_equal(index, ref.index)


def test_random_clouds_each_dimension_larger():
    """A few larger clouds (more cells, longer rows) per dimension."""
    rng = np.random.default_rng(7)
    n = 1500 if JIT else 300
    for dim, radius in [(1, 0.01), (2, 0.06), (3, 0.15)]:
        x = rng.random((n, dim))
        got = CellList().build(x, radius)
        assert_same(got, AllPairs().build(x, radius))
        assert got.pairs() == dense_pairs(x, radius)


# -- exact boundaries ---------------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("radius", [1.0, 1.0000001, math.sqrt(2.0), math.sqrt(3.0), 2.0])
def test_integer_lattice_exact(dim, radius):
    """Integer lattice: d2 is an exact integer, so the expected set is known exactly."""
    side = {1: 12, 2: 7, 3: 4}[dim]
    grid = np.stack(np.meshgrid(*[np.arange(side)] * dim, indexing="ij"), -1).reshape(-1, dim)
    x = grid.astype(np.float64)
    r2 = radius * radius
    expected = {
        (i, j)
        for i in range(len(grid))
        for j in range(len(grid))
        if i != j and int(((grid[i] - grid[j]) ** 2).sum()) < r2
    }
    for search in (CellList(), AllPairs()):
        got = search.build(x, radius)
        check_structure(got, len(x))
        assert got.pairs() == expected
    # strictness: radius exactly 1 excludes the lattice neighbours at distance 1
    if radius == 1.0:
        assert expected == set()
    if radius == 1.0000001:
        assert all(int(((grid[i] - grid[j]) ** 2).sum()) == 1 for i, j in expected)
        assert len(expected) == 2 * dim * side ** (dim - 1) * (side - 1)


def test_strict_inequality_1d_and_3d():
    r = 0.5  # r*r = 0.25 exactly
    below = np.nextafter(r, 0.0)
    # 10.75- minus 10.25 is exact (Sterbenz): 0.5 - ulp(10.75) < r
    x = np.array([[0.0], [r], [10.25], [np.nextafter(10.75, 0.0)]])
    for search in (CellList(), AllPairs()):
        assert search.build(x, r).pairs() == {(2, 3), (3, 2)}
    x3 = np.array([[0.0, 0.0, 0.0], [0.3, 0.4, 0.0], [0.0, 0.3, 0.4], [0.0, 0.0, below]])
    # |x1| = |x2| = 0.5 only in real arithmetic; the contract is the float d2 < r*r
    assert CellList().build(x3, r).pairs() == dense_pairs(x3, r)
    assert (0, 3) in CellList().build(x3, r).pairs()


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_points_on_and_next_to_cell_faces(dim):
    """Coordinates at multiples of the cell side h, one ulp either side, and at h - radius
    offsets, so that pairs straddle cell faces at distances just below/above radius."""
    radius = 0.7
    h = radius * (1.0 + nbmod._CELL_SLACK)
    base = np.arange(6) * h
    line = np.concatenate(
        [base, np.nextafter(base, -np.inf), np.nextafter(base, np.inf), base + radius,
         base + np.nextafter(radius, 0.0), base - radius + h]
    )
    rng = np.random.default_rng(dim)
    x = np.stack([rng.choice(line, 150) for _ in range(dim)], axis=1)
    got = CellList().build(x, radius)
    assert_same(got, AllPairs().build(x, radius))
    assert got.pairs() == dense_pairs(x, radius)


# -- small and degenerate inputs -------------------------------------------------------------
@pytest.mark.parametrize("search", [CellList(), AllPairs()], ids=["cells", "allpairs"])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_empty_single_and_trivial(search, dim):
    for n in (0, 1):
        nl = search.build(np.zeros((n, dim)), 1.0)
        assert len(nl) == n and nl.offsets.tolist() == [0] * (n + 1) and nl.index.size == 0
        assert nl.index.dtype == np.int32 and nl.pairs() == set()
    two = np.zeros((2, dim))
    assert search.build(two, 1e-300).pairs() == set()  # r*r underflows to 0
    assert search.build(two, 0.0).pairs() == set()
    assert search.build(two, 1e-3).pairs() == {(0, 1), (1, 0)}  # duplicates
    x = np.random.default_rng(0).random((20, dim)) * 1e3
    full = {(i, j) for i in range(20) for j in range(20) if i != j}
    assert search.build(x, math.inf).pairs() == full


def test_input_conversion():
    rng = np.random.default_rng(1)
    x = rng.random((60, 3))
    ref = AllPairs().build(x[::2, :2].copy(), 0.2)
    assert_same(CellList().build(x[::2, :2], 0.2), ref)  # non-contiguous view
    assert_same(CellList().build(x[::2, :2].tolist(), 0.2), ref)  # nested lists
    xi = rng.integers(0, 5, size=(40, 2))
    assert_same(CellList().build(xi, 1.5), AllPairs().build(xi.astype(float), 1.5))


# -- errors --------------------------------------------------------------------------------------
@pytest.mark.parametrize("search", [CellList(), AllPairs()], ids=["cells", "allpairs"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_raises_naming_first_particle(search, bad):
    x = np.random.default_rng(2).random((10, 2))
    x[7, 1] = bad
    x[9, 0] = bad
    with pytest.raises(FloatingPointError, match=r"particle 7\b"):
        search.build(x, 0.3)


def test_too_large_spread_raises_value_error():
    x = np.array([[0.0], [0.5], [1e9]])
    with pytest.raises(ValueError, match="spread too far") as err:
        CellList().build(x, 1e-3)
    assert "1e+09" in str(err.value)  # names the extent
    cube = np.array([[0.0, 0.0, 0.0], [1e3, 1e3, 1e3]])  # 1e9 cells > 5e7
    with pytest.raises(ValueError, match="spread too far"):
        CellList().build(cube, 1.0)
    square = np.array([[0.0, 0.0], [20.0, 20.0]])
    with pytest.raises(ValueError, match="max_cells = 100"):
        CellList(max_cells=100).build(square, 1.0)
    assert CellList(max_cells=1000).build(square, 1.0).pairs() == set()
    with pytest.raises(ValueError, match="spread too far"):  # extent overflows to inf
        CellList().build(np.array([[-1e308], [1e308]]), 1.0)
    # AllPairs has no grid: it answers the same cloud
    assert AllPairs().build(x, 1e-3).pairs() == set()


def test_bad_arguments():
    with pytest.raises(ValueError):
        CellList().build(np.zeros(5), 1.0)
    with pytest.raises(ValueError):
        CellList().build(np.zeros((5, 4)), 1.0)
    with pytest.raises(ValueError):
        CellList().build(np.zeros((5, 2)), -1.0)
    with pytest.raises(ValueError):
        CellList().build(np.zeros((5, 2)), math.nan)
    with pytest.raises(ValueError):
        CellList(max_cells=0)
    with pytest.raises(TypeError):
        NeighbourSearch()  # abstract
    with pytest.raises(ValueError):
        NeighbourList(offsets=np.array([0, 2], np.int64), index=np.zeros(1, np.int32))


# -- threads --------------------------------------------------------------------------------------
@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
def test_same_result_with_1_and_2_threads(monkeypatch):
    monkeypatch.setattr(nbmod, "_PARALLEL_TRANSPOSE_MIN", 0)  # exercise chunked transpose
    rng = np.random.default_rng(3)
    n = 4000 if JIT else 300
    clouds_ = [
        (rng.random((n, 2)), 0.04),
        (rng.random((n, 3)), 0.1),
        (np.round(rng.random((n, 1)) * 50) / 50, 0.05),  # duplicates
    ]
    before = numba.get_num_threads()
    try:
        for x, radius in clouds_:
            results = {}
            for threads in (1, 2):
                numba.set_num_threads(threads)
                results[threads] = (CellList().build(x, radius), AllPairs().build(x, radius))
            assert_same(results[1][0], results[2][0])
            assert_same(results[1][1], results[2][1])
            assert_same(results[1][0], results[1][1])
    finally:
        numba.set_num_threads(before)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 120), keep=st.floats(0.0, 1.0))
def test_a_list_over_some_rows_expands_to_the_whole_set(seed, n, keep):
    """Built over a subset (drained particles left out) and expanded: the pairs are those
    of the whole set among the kept rows, the other rows have none."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, size=(n, 2))
    rows = np.flatnonzero(rng.uniform(size=n) < keep)
    full = AllPairs().build(x, 0.2).pairs()
    got = CellList().build(x[rows], 0.2).expanded(rows, n)
    kept = set(rows.tolist())
    assert len(got) == n
    assert got.pairs() == {(i, j) for i, j in full if i in kept and j in kept}
    for i in range(n):
        assert (np.diff(got.neighbours(i)) > 0).all()
