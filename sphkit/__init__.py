"""sphkit: weakly-compressible SPH, composed from small documented parts.

Scene (what exists) -> Plan (which terms run, in which order) -> Loops (numba).
See DESIGN notes in the repository README.
"""
from __future__ import annotations

import os as _os

# Numba's OpenMP layer (GNU libgomp), whose threads spin a while at the end of a parallel
# loop and then sleep. How long they spin decides both cases of a 2-core machine:
# - quiet: sleeping at once (OMP_WAIT_POLICY=PASSIVE, sphkit's setting until session 6)
#   made each parallel loop wait ~85 us to wake the other thread (an empty prange: 85
#   against 1.7 us), and flushing-2d took 3.4-3.5 ms a step on 2 threads against 2.2-2.3
#   without it (benchmarks/results/FLUSHING.md);
# - busy (another job on one core): with libgomp's default, 300,000 spins (~16 ms with
#   PAUSE at ~140 cycles), the spinning threads kept competing with that job long after a
#   parallel loop, and dam-break-2d ran 2-8x slower on 2 threads than on 1 in spite of the
#   thread tuner (sphkit.threads), whose 1-thread trials the spinning slowed as well.
# GOMP_SPINCOUNT = 30,000 (~1.5 ms) keeps the quiet speed (bench_dam_break.py, dx = 0.03 m,
# pec, 2 threads: 4.89e6 particle-steps/s, 4.77e6 with the default) and on the busy
# machine 2 threads ran at 0.91-1.10 of 1 thread's speed (one case 0.77), against
# 0.14-0.65 with the default (benchmarks/RESULTS.md, 2026-12-14). Set GOMP_SPINCOUNT or OMP_WAIT_POLICY to override; both must be
# set before numba starts its thread pool.
_os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")
_os.environ.setdefault("GOMP_SPINCOUNT", "30000")

__version__ = "0.1.0"
