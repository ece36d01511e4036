"""sphkit: weakly-compressible SPH, composed from small documented parts.

Scene (what exists) -> Plan (which terms run, in which order) -> Loops (numba).
See DESIGN notes in the repository README.
"""
from __future__ import annotations

import os as _os

# Numba's OpenMP layer (GNU libgomp), whose threads spin a while at the end of a parallel
# loop and then sleep. How long they spin decides both cases of a 2-core machine:
# - quiet: threads that sleep at once (OMP_WAIT_POLICY=PASSIVE) make each parallel loop
#   wait tens of microseconds to wake the other thread, a large share of a short loop;
# - busy (another job on one core): with libgomp's default of 300,000 spins (~16 ms), the
#   spinning threads keep competing with that job long after a parallel loop, so 2
#   threads run several times slower than 1 (and slow the thread tuner's trials too).
# GOMP_SPINCOUNT = 30,000 (~1.5 ms) keeps the quiet speed and on the busy machine keeps 2
# threads near 1 thread's speed (benchmarks/RESULTS.md has the figures). Set
# GOMP_SPINCOUNT or OMP_WAIT_POLICY to override; both must be set before numba starts
# its thread pool.
_os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")
_os.environ.setdefault("GOMP_SPINCOUNT", "30000")

__version__ = "0.1.0"

from . import compile_cache as _compile_cache

_compile_cache.configure(__version__)    # numba's cache, one folder per source version
