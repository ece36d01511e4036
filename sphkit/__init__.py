"""sphkit: weakly-compressible SPH, composed from small documented parts.

Scene (what exists) -> Plan (which terms run, in which order) -> Loops (numba).
See DESIGN notes in the repository README.
"""
from __future__ import annotations

import os as _os

# Numba's OpenMP layer with a passive wait policy: threads sleep at barriers instead of
# spinning, so 2 threads on a busy 2-core machine are not slower than 1 (measured, see
# benchmarks/RESULTS.md). Must be set before numba starts its thread pool.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
_os.environ.setdefault("NUMBA_THREADING_LAYER", "omp")

__version__ = "0.1.0"
