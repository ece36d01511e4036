"""sphkit: weakly-compressible SPH, composed from small documented parts.

Scene (what exists) -> Plan (which terms run, in which order) -> Loops (numba).
See DESIGN notes in the repository README.
"""
from __future__ import annotations

import os as _os

# Numba's OpenMP layer with OpenMP's own wait policy (threads spin a while at the end of
# a parallel loop, then sleep). sphkit used to set OMP_WAIT_POLICY=PASSIVE (sleep at
# once), for a busy machine; on the quiet 2-core machine that made each parallel loop
# wait ~85 us to wake the other thread (an empty prange: 85 against 1.7 us), and
# flushing-2d took 3.4-3.5 ms a step on 2 threads against 2.2-2.3 ms without it
# (session 6, benchmarks/results/FLUSHING.md). On a busy machine the thread tuner
# (sphkit.threads) falls back to 1 thread when 2 are slower. Set OMP_WAIT_POLICY to
# override; the layer must be chosen before numba starts its thread pool.
_os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")

__version__ = "0.1.0"
