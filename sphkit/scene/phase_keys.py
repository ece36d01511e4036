"""Scene keys of a phase that select physics: ``[phases.<name>.terms]`` (the balance terms
added or removed by key) and ``cavitation_pressure`` (the liquid's pressure floor,
:mod:`sphkit.terms.cavitation`)."""
from __future__ import annotations

from .errors import Checker, Invalid


def terms_table(c: Checker, phase: dict | None = None) -> dict:
    """``[phases.<name>.terms]``: ``remove = [keys]`` of registered balance terms, and
    ``[phases.<name>.terms.add.<key>]`` tables (options of on-request terms), whose values
    each term checks (:meth:`~sphkit.terms.Term.check_options`, with ``phase``: the
    phase's keys read so far, e.g. its artificial viscosity alpha and beta)."""
    from ..terms import BALANCE_TERMS
    from ..terms.base import SIGNAL_KEY, SWITCH_KEY
    keys = {cls.key: cls for cls in BALANCE_TERMS}
    known = ", ".join(repr(k) for k in keys)
    remove = c.get("remove", list, [])
    ok = True
    for k, key in enumerate(remove):
        if not isinstance(key, str) or key not in keys:
            c.error(f"remove[{k}]", f"the key of a balance term ({known})", key)
            ok = False
    add = {}
    if c.has("add"):
        a = c.sub("add")
        for key in a.table:
            cls = keys.get(key)
            if cls is None or not cls.on_request:
                wanted = ", ".join(repr(k) for k, t in keys.items() if t.on_request) or "none"
                a.error(key, f"the key of a term a scene can add ({wanted})", key)
                a.used.add(key)
                ok = False
                continue
            o = a.sub(key)
            add[key] = {name: o.get(name, float, None) for name in cls.options if o.has(name)}
            ok = ok and None not in add[key].values()
            o.known |= set(cls.options)
            if None not in add[key].values():
                for name, expected in cls.check_options(add[key], phase or {}).items():
                    if name:
                        o.error(name, expected, add[key].get(name, "its default"))
                    else:
                        a.error(key, expected, "phase " + ", ".join(
                            f"{k} = {v!r}" for k, v in (phase or {}).items()))
                    ok = False
            o.done()
        if SWITCH_KEY in add and SIGNAL_KEY in add:
            a.error(SIGNAL_KEY, "either the viscosity switch or the "
                    "signal-velocity viscosity, not both (each replaces the Monaghan viscosity)",
                    "both")
            ok = False
        a.done()
    c.done()
    if not ok:
        raise Invalid("terms")          # reported above; the phase is not built
    return {"terms_add": add, "terms_remove": tuple(remove)}


def check_cavitation(c: Checker, kind, eos, p_cav: float) -> None:
    """A liquid's pressure floor lies at or below its pressure at rest (else it lifts the
    rest state)."""
    rest = float(eos.pressure(eos.rho0, getattr(eos, "e0", 0.0)))
    if kind != "liquid":
        c.error("cavitation_pressure", "no cavitation limit (it is for kind = 'liquid')", kind)
    elif not p_cav <= rest:
        c.error("cavitation_pressure", f"a pressure at or below the law's pressure at rest, "
                                       f"{rest:g} Pa", p_cav)
