"""Term contract.

A *pair term* gives the contribution of neighbour j to particle i. Its numba body is a pure
function of scalars and small tuples (no arrays, so no allocation or reference counting
in the inner loop):

    body(dx, r, w, dw, P, a_i, a_j, b_i, b_j, ...) -> contribution(s)

- ``dx``: the tuple x_i - x_j [m] (length D), ``r`` = |dx| > 0 [m],
- ``w`` = W(r, h) [1/m^D], ``dw`` = dW/dr [1/m^(D+1)], so grad_i W_ij = dw dx / r,
- ``P``: the term's parameters, a float64 array from :meth:`Term.params`,
- then the values at i and at j of each field named in ``reads``, in that order
  (vector fields as D-tuples),

and returns one value per field in ``writes`` (a tuple if there are several). The loop
sums the contributions over j and adds them to row i only (gather): race-free, and the
same answer for any thread count.

A *particle term* has ``body(P, a_i, b_i, ...)`` over its ``reads`` and returns the values
of its ``writes``, which are added (``mode = "add"``) or assigned (``mode = "set"``).

Terms hold no loops: loops live in :mod:`sphkit.loops`. Every body has a NumPy twin in
the tests.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar


@dataclass(frozen=True, kw_only=True)
class Term:
    """Base of all rate terms (pair or particle)."""

    name: ClassVar[str] = "term"
    kind: ClassVar[str] = "pair"          # "pair" or "particle"
    mode: ClassVar[str] = "add"           # particle terms: "add" to or "set" the writes
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    body: ClassVar[Any] = None            # numba dispatcher
    equation: ClassVar[str] = ""          # one line for `sphkit plan`
    reference: ClassVar[str] = ""

    def params(self) -> tuple[float, ...]:
        """Flat float parameters handed to the body (empty tuple allowed)."""
        return ()

    def params_at(self, dt: float) -> tuple[float, ...]:
        """Parameters for a step of size dt [s]; most terms do not depend on it."""
        return self.params()

    def describe(self) -> str:
        ref = f" [{self.reference}]" if self.reference else ""
        return f"{self.equation}{ref}"
