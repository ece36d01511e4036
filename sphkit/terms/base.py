"""Term contract.

A *pair term* gives the contribution of neighbour j to particle i. Its numba body is a pure
function of scalars and small tuples (no arrays, so no allocation or reference counting
in the inner loop):

    body(dx, r, <kernel values>, P, a_i, a_j, b_i, b_j, ...) -> contribution(s)

- ``dx``: the tuple x_i - x_j [m] (length D), ``r`` = |dx| > 0 [m],
- the kernel values the term names in :attr:`Term.kernel`, in that order; default
  ``("w", "dw")``: ``w`` = W_ij [1/m^D], ``dw`` = dW_ij/dr [1/m^(D+1)] of the pair's
  symmetric kernel (the plan's one h, or with per-particle h the kernel average
  (W(r, h_i) + W(r, h_j))/2), so grad_i W_ij = dw dx / r. With per-particle h a term may
  instead name the one-sided values ``w_i`` = W(r, h_i), ``dw_i`` = dW(r, h_i)/dr,
  ``w_j``, ``dw_j`` (with h_j) and ``dwdh_i`` = dW(r, h_i)/dh_i [1/m^(D+1)] (grad-h SPH,
  :mod:`sphkit.terms.grad_h`); with one h these equal ``w`` and ``dw``,
- ``P``: the term's parameters, a float64 array from :meth:`Term.params`,
- then the values at i and at j of each field named in ``reads``, in that order
  (vector fields as D-tuples),

and returns one value per field in ``writes`` (a tuple if there are several). The loop
sums the contributions over j and adds them to row i only (gather): race-free, and the
same answer for any thread count.

A *particle term* has ``body(P, a_i, b_i, ...)`` over its ``reads`` and returns the values
of its ``writes``, which are added (``mode = "add"``) or assigned (``mode = "set"``).

Which pair terms act between two phases is declared by the terms themselves:
:meth:`Term.declare` looks at the two materials (:class:`Pair`) and returns the term with
its parameters, or None. The assembler (:mod:`sphkit.plan`) asks every class of
:data:`sphkit.terms.BALANCE_TERMS` in turn, so a new term is one new module plus one
entry there. A scene removes a term by its ``key`` (``[phases.<name>.terms] remove``) and
adds an ``on_request`` term with its ``options`` (``[phases.<name>.terms.add.<key>]``).

Terms hold no loops: loops live in :mod:`sphkit.loops`. Every body has a NumPy twin in
the tests.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

SWITCH_KEY = "viscosity-switch"     # the scene key of the artificial-viscosity switch
SIGNAL_KEY = "artificial-viscosity-signal"      # ... of the signal-velocity viscosity


@dataclass(frozen=True)
class Pair:
    """Who interacts: particles of fluid phase ``a`` (the rows i) with neighbours of phase
    ``b`` (a scene :class:`~sphkit.scene.Phase`; None for dummy wall particles); ``h`` the
    smoothing length [m]; ``g`` the scene's gravity [m/s2] (D components, () if none);
    ``adaptive``: the plan has per-particle h (field ``h``; sphkit.smoothing_length), so
    a term that needs a length takes h_ij = (h_i + h_j)/2 from it instead of ``h``;
    ``grad_h``: the rows (phase a) take grad-h SPH (sphkit.grad_h) and b is a fluid
    phase; ``grad_h_b``: the neighbours (phase b) do. A pair with either takes the grad-h
    pressure gradient and energy equation, with Omega = 1 at a row of another scheme."""

    a: Any
    b: Any
    h: float
    g: tuple = ()
    adaptive: bool = False
    grad_h: bool = False
    grad_h_b: bool = False

    @property
    def any_grad_h(self) -> bool:
        """Either end takes grad-h SPH."""
        return self.grad_h or self.grad_h_b

    @property
    def wall(self) -> bool:
        return self.b is None

    @property
    def across(self) -> bool:
        """Between two different fluid phases."""
        return self.b is not None and self.b is not self.a

    @property
    def interface(self) -> bool:
        """Across a water-sediment interface."""
        return self.across and "sediment" in (self.a.kind, self.b.kind)

    @property
    def switched(self) -> bool:
        """Both fluid phases asked for the artificial-viscosity switch (key
        ``viscosity-switch``, :mod:`sphkit.terms.viscosity_switch`): the pair's viscosity
        then takes per-particle alpha_i (field ``alpha``) instead of the constant alpha, in
        the momentum and in the energy equation. Against wall particles: never."""
        return (not self.wall and SWITCH_KEY in getattr(self.a, "terms_add", {})
                and SWITCH_KEY in getattr(self.b, "terms_add", {}))

    @property
    def signal(self) -> bool:
        """Both fluid phases asked for the signal-velocity viscosity (key
        ``artificial-viscosity-signal``, :mod:`sphkit.terms.viscosity_signal`), which then
        replaces the Monaghan (1992) one in the momentum and in the energy equation."""
        return (not self.wall and SIGNAL_KEY in getattr(self.a, "terms_add", {})
                and SIGNAL_KEY in getattr(self.b, "terms_add", {}))

    @property
    def alpha(self) -> float:
        """Artificial-viscosity alpha of the pair: the mean of both phases' (a's at a wall)."""
        return self.a.alpha if self.wall else 0.5 * (self.a.alpha + self.b.alpha)

    @property
    def beta(self) -> float:
        return self.a.beta if self.wall else 0.5 * (self.a.beta + self.b.beta)


@dataclass(frozen=True, kw_only=True)
class Term:
    """Base of all rate terms (pair or particle)."""

    name: ClassVar[str] = "term"
    key: ClassVar[str] = ""               # its name in scene files (add / remove)
    on_request: ClassVar[bool] = False    # True: only where a scene adds it
    options: ClassVar[dict[str, str]] = {}   # what a scene may set when adding it: meaning
    kind: ClassVar[str] = "pair"          # "pair" or "particle"
    mode: ClassVar[str] = "add"           # particle terms: "add" to or "set" the writes
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    kernel: ClassVar[tuple[str, ...]] = ("w", "dw")   # pair terms: the kernel values the body takes
    body: ClassVar[Any] = None            # numba dispatcher
    equation: ClassVar[str] = ""          # one line for `sphkit plan`
    reference: ClassVar[str] = ""

    @classmethod
    def declare(cls, pair: Pair, options: dict) -> "Term | None":
        """The term acting on ``pair.a`` from ``pair.b`` with its parameters, or None
        where the materials do not call for it; ``options`` are the scene's values when
        it added the term (empty otherwise). Default: never (not a balance term)."""
        return None

    @classmethod
    def check_options(cls, options: dict, phase: dict) -> dict[str, str]:
        """Problems with the values a scene gave when it added the term: {option: what
        was expected} ("" for the term's table as a whole); ``phase``: the phase's own
        keys read by the loader (``alpha``, ``beta``: its artificial viscosity). The
        scene loader reports each under the option's dotted key. Default: none."""
        return {}

    def params(self) -> tuple[float, ...]:
        """Flat float parameters handed to the body (empty tuple allowed)."""
        return ()

    def params_at(self, dt: float) -> tuple[float, ...]:
        """Parameters for a step of size dt [s]; most terms do not depend on it."""
        return self.params()

    def parameters(self) -> dict[str, Any]:
        """The term's parameters by name (its dataclass fields), for the plan."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def describe(self) -> str:
        """The equation, its reference and the parameters' values."""
        ref = f" [{self.reference}]" if self.reference else ""
        values = ", ".join(f"{k} = {_fmt(v)}" for k, v in self.parameters().items())
        return f"{self.equation}{ref}" + (f"; {values}" if values else "")


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, tuple):
        return "(" + ", ".join(_fmt(a) for a in v) + ")"
    return repr(v) if isinstance(v, str) else str(v)
