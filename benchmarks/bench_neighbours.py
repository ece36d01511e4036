"""Benchmark CellList.build on 2D square lattices (a script, not a test).

    python benchmarks/bench_neighbours.py [--repeat 30]

For lattices of 1e4 and 1e5 particles (spacing dx = 0.01 m, radius 2.6 dx, i.e. ~20
neighbours per particle) and 1 and 2 numba threads, prints the time per build in ms
(best and median of ``--repeat`` timed builds, after one warm-up build that also compiles
or loads the cached loops). A second table uses the same lattice with the particle order
shuffled, which is what a simulation looks like after particles have moved.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numba  # noqa: E402
import numpy as np  # noqa: E402

from sphkit.neighbours import CellList  # noqa: E402


def lattice(nx: int, ny: int, dx: float) -> np.ndarray:
    """(nx*ny, 2) positions of an nx x ny square lattice of spacing dx [m], x fastest."""
    gx, gy = np.meshgrid(np.arange(nx) * dx, np.arange(ny) * dx, indexing="xy")
    return np.ascontiguousarray(np.stack([gx.ravel(), gy.ravel()], axis=1))


def time_builds(search: CellList, x: np.ndarray, radius: float, repeat: int) -> list[float]:
    search.build(x, radius)  # warm-up (compilation / cache load)
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        search.build(x, radius)
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30, help="timed builds per case")
    args = parser.parse_args()

    dx = 0.01
    radius = 2.6 * dx
    search = CellList()
    cases = [("1e4", 100, 100), ("1e5", 400, 250)]
    threads = [t for t in (1, 2) if t <= numba.config.NUMBA_NUM_THREADS]
    rng = np.random.default_rng(0)
    print(f"numba {numba.__version__}, threading layer: ", end="")
    search.build(lattice(4, 4, dx), radius)
    print(f"{numba.threading_layer()}, max threads {numba.config.NUMBA_NUM_THREADS}")
    print(f"{'case':<18}{'N':>8}{'threads':>9}{'best ms':>10}{'median ms':>11}{'pairs/N':>9}")
    for order in ("raster", "shuffled"):
        for label, nx, ny in cases:
            x = lattice(nx, ny, dx)
            if order == "shuffled":
                x = x[rng.permutation(len(x))]
            nl = search.build(x, radius)
            for t in threads:
                numba.set_num_threads(t)
                ms = time_builds(search, x, radius, args.repeat)
                print(
                    f"{label + ' ' + order:<18}{len(x):>8}{t:>9}{min(ms):>10.2f}"
                    f"{statistics.median(ms):>11.2f}{nl.n_pairs / len(nl):>9.1f}"
                )
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


if __name__ == "__main__":
    main()
