"""Numba inner loops of sphkit.

Project rule: ``prange`` (parallel loops) lives only in this package. Each module here
holds plain ``@njit`` kernels over arrays; the public classes that validate inputs and
own the contracts live one level up (e.g. ``sphkit.neighbours`` over ``loops.cells``).
"""
