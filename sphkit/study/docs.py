"""Regenerate ``docs/accuracy.md`` (and ``docs/img/*.png``, ``docs/data/*.csv``):

    python -m sphkit.study.docs [--out docs/accuracy.md] [--work runs/accuracy] [--workers N]

Every built-in case over its ``dx_ladder``, for its default scene and for each value of
its ``docs_vary`` items taken one at a time (one axis per item, not their product),
all on one dask cluster; finished points are cached in ``--work``, so a second call only
re-renders the page unless the code changed. The page states the machine, the date,
the load and the wall time the regeneration took.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import time
from importlib import metadata
from pathlib import Path

from . import report
from .cache import code_version
from .case import cases
from .cases import PENDING
from .runner import available_cores, parse_vary, plan, run_studies


def docs_variants(case) -> list[tuple[str, ...]]:
    """The default scene, then each docs_vary value that changes the scene."""
    base = case.build_scene(case.dx_ladder[0]).text
    out: list[tuple[str, ...]] = [()]
    for key, values in parse_vary(case.docs_vary):
        for v in values:
            var = (f"{key}={v}",)
            if case.build_scene(case.dx_ladder[0], var).text != base:
                out.append(var)
    return out


def cpu_model() -> str:
    """The CPU's model name and its widest vector extension, e.g. "AMD EPYC (AVX2, no
    AVX-512)": the pair loops' gathers pay off on AVX-512 much more than on AVX2."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return "unknown CPU"
    model = next((l.split(":", 1)[1].strip() for l in lines if l.startswith("model name")), "unknown CPU")
    flags = set(next((l.split(":", 1)[1].split() for l in lines if l.startswith("flags")), []))
    vector = ("AVX-512" if "avx512f" in flags else "AVX2, no AVX-512" if "avx2" in flags
              else "no AVX2")
    return f"{model} ({vector})"


def machine() -> str:
    cpu = cpu_model()
    try:
        mem = next(int(l.split()[1]) for l in Path("/proc/meminfo").read_text().splitlines()
                   if l.startswith("MemTotal")) / 2**20
    except (OSError, StopIteration):
        mem = math.nan
    vers = ", ".join(f"{p} {metadata.version(p)}" for p in ("numpy", "numba", "distributed"))
    return (f"{cpu}, {available_cores()} cores available, {mem:.1f} GiB RAM, Linux {platform.release()}, "
            f"Python {platform.python_version()}, {vers}")


def configuration(scene) -> str:
    ph = scene.phases[0]
    walls = f"{scene.walls.model} walls" if scene.walls else "no walls"
    return (f"kernel {scene.kernel}, h = {scene.h_over_dx:g} dx, {scene.integrator} integrator, "
            f"CFL {scene.cfl:g}, {walls}, artificial viscosity alpha = {ph.alpha:g}, beta = {ph.beta:g}"
            + (f", pressure smoothing {ph.pressure_smoothing:g}" if ph.pressure_smoothing else "")
            + (f", XSPH {ph.xsph:g}" if ph.xsph else ""))


def _default(rows):
    return [r for r in rows if r["variant"] == "default"]


def meaning(case, rows) -> str:
    """What the fitted rate of the default configuration means for choosing dx."""
    d = [r for r in _default(rows) if r["status"] == "completed"
         and math.isfinite(r["metrics"].get(case.primary, math.nan))]   # (a ladder case's finest has none)
    dx = [r["dx"] for r in d]
    e = [r["metrics"][case.primary] for r in d]
    p, r2 = report.fit_rate(dx, e), report.r_squared(dx, e)
    s = report.fit_rate(dx, [r.get("step_s", math.nan) for r in d])
    if not math.isfinite(p):
        return "No rate: fewer than two default runs have a finite error."
    cost = f"halving dx costs about {2 ** -s:.1f}x the time stepping" if math.isfinite(s) else ""
    lo, hi = min(e), max(e)
    return _primary_meaning(case, p, r2, s, cost, dx, lo, hi) + _others(case, d)


def _others(case, d) -> str:
    """The rates of the secondary metrics, when they tell a different story."""
    dx = [r["dx"] for r in d]
    parts = []
    for name in case.metrics:
        if name == case.primary:
            continue
        p = report.fit_rate(dx, [r["metrics"].get(name, math.nan) for r in d])
        if math.isfinite(p):
            parts.append(f"`{name}` ~ dx^{p:.2f}")
    return f" Other metrics: {', '.join(parts)}." if parts else ""


def _primary_meaning(case, p, r2, s, cost, dx, lo, hi) -> str:
    """No power law (R^2 < 0.7), converging (p > 0.2), diverging (p < -0.2), or flat."""
    if math.isfinite(r2) and r2 < 0.7:
        return (f"The error does not follow a power of dx over this ladder (fit p = {p:.2f}, R^2 = {r2:.2f}): "
                f"it stays between {lo:.3g} and {hi:.3g} from dx = {max(dx):g} to {min(dx):g}, so a finer "
                f"dx buys no reliable accuracy here and the coarse end gives an error of the same size "
                f"for a fraction of the time ({cost}).")
    if p > 0.2:
        return (f"Error ~ dx^{p:.2f}: halving dx divides `{case.primary}` by about {2 ** p:.1f}; {cost}. "
                f"To halve the error, make dx {2 ** (1 / p):.2f}x smaller"
                + (f", which costs about {2 ** (-s / p):.1f}x the time." if math.isfinite(s) else "."))
    if p < -0.2:
        return (f"The error grows as dx shrinks (p = {p:.2f}): finer particles do not bring this metric "
                f"closer to the reference over this ladder, so what remains is a model error, not a "
                f"resolution error; choose dx for the flow features you need ({cost}).")
    return (f"The error hardly changes with dx (p = {p:.2f}, from {hi:.3g} to {lo:.3g}): it is set by "
            f"something other than the resolution over this ladder, so the coarsest dx gives the same "
            f"answer for a fraction of the time ({cost}).")


def _ratio(a, b) -> str:
    return f"{a:.3g} against {b:.3g} ({a / b:.2g}x)" if b else f"{a:.3g} against {b:.3g}"


def compare(case, rows) -> list[str]:
    """One line per variant: errors and time against the default at the finest dx both ran."""
    base = {r["dx"]: r for r in _default(rows) if r["status"] == "completed"}
    names = report.metric_names(rows, case)
    lines = []
    for variant, rs in report.by_variant(rows).items():
        if variant == "default":
            continue
        failed = [x for x in rs if x["status"] != "completed"]
        why = ""
        if failed:
            f = failed[0]
            where = ", ".join(f"{x['dx']:g}" for x in failed)
            why = (f"{f['status']} at dx = {where} "
                   f"(at dx = {f['dx']:g}: {f.get('message', '').split(';')[0].split(' (step')[0]})")
        ok = [r for r in rs if r["status"] == "completed" and r["dx"] in base]
        if not ok:
            lines.append(f"- **{variant}**: no completed run; {why}.")
            continue
        r = min(ok, key=lambda r: r["dx"])
        b = base[r["dx"]]
        errs = "; ".join(f"`{n}` {_ratio(r['metrics'][n], b['metrics'][n])}" for n in names
                         if n in r["metrics"] and n in b["metrics"])
        lines.append(f"- **{variant}** at dx = {r['dx']:g}: {errs}; time stepping [s] "
                     f"{_ratio(r['step_s'], b['step_s'])}" + (f"; {why}" if why else "") + ".")
    return lines


def render(studies, *, elapsed: float, started: str, load: tuple, workers: int, threads: int,
           command: str, computed: int | None = None, rendered: str = "") -> str:
    """The page. ``elapsed``, ``started``, ``load``, ``computed``: of the invocation that
    computed the points; ``rendered``: when this (cached) re-render ran, if it differs."""
    rows = [r for st in studies for r in st.rows]
    n_points = len({r["key"] for r in rows})
    if computed is None:
        computed = len({r["key"] for r in rows if not r["cached"]})
    busy = sum(r.get("process_s", 0.0) for r in {r["key"]: r for r in rows}.values())
    distinct = list({r["key"]: r for r in rows if r["status"] != "failed"}.values())
    cpu_share = (sum(r.get("cpu_s", 0.0) for r in distinct)
                 / max(sum(r.get("process_s", 0.0) for r in distinct), 1e-9))
    stamps = sorted(r["finished_utc"] for r in rows if r.get("finished_utc"))
    measured = f"{stamps[0]} to {stamps[-1]}" if stamps else started
    out = [
        "# What accuracy costs in time",
        "",
        "Every built-in validation case of `sphkit study`, run over a resolution ladder and a few "
        "variants (kernel, smoothing length, integrator, pressure smoothing), with its error against a solution "
        "computed in the project (exact or experimental). Regenerate this page, its plots "
        "(`docs/img/`) and tables (`docs/data/`) with",
        "",
        f"    {command}",
        "",
        f"**Measured** {measured} on {machine()}; {workers} dask workers x {threads} numba "
        f"thread, each run in its own process. The {n_points} runs took {busy / 60:.1f} min of "
        f"process time in all; the regeneration that measured them (started {started}) took "
        f"{elapsed / 60:.1f} min wall, "
        f"computing {computed} runs and reading {n_points - computed} from the cache; 1-min load "
        f"average {load[0]:.2f} before, {load[1]:.2f} after. The machine is shared: the runs' CPU "
        f"time was {cpu_share:.0%} of their wall time, so wall times are inflated by other people's "
        f"work and noisy (the CSVs in `docs/data/` also hold each run's CPU time, the steadier "
        f"measure). Code version `{code_version()}`."
        + (f" Page re-rendered from the cache {rendered}." if rendered else ""),
        "",
        "**Reading the tables.** Each point first runs a 2-step *warm-up* (set-up, code "
        "generation, numba compilation or cache load), then the timed run: *wall* runs from "
        "building the scene to the end; *to 1st step* is its set-up and first step; "
        "*stepping* = wall - to 1st step is the time the plot and the time rates use (a point "
        "stepping for less than 5 s is timed up to 3 times: the median, with the range and "
        "count in brackets); a finer point stepping faster than a coarser one is flagged "
        "under its table; "
        "particle-steps/s = fluid particles x (steps - 1) / stepping; peak RSS = `ru_maxrss` of "
        "the run's process. Rates: error ~ dx^p (p > 0: converges; p ~ 1: first order) and "
        "error ~ time^q (q < 0: more time, less error), least-squares slopes in log-log.",
        "",
        "## Summary (default configuration of each case)",
        "",
        "| case | error metric | p (vs dx) | q (vs time) | error at finest dx | stepping there [s] "
        "| what it means |",
        "|---|---|---|---|---|---|---|",
    ]
    for st in studies:
        c, rows = st.case, st.rows
        rt = report.rates(rows, c.primary).get("default", {})
        d = [r for r in _default(rows) if r["status"] == "completed" and c.primary in r["metrics"]]
        fin = min(d, key=lambda r: r["dx"]) if d else None
        out.append(f"| [{c.name}](#{c.name}) | `{c.primary}` | {report._fmt(rt.get('dx'), '.2f')} | "
                   f"{report._fmt(rt.get('time'), '.2f')} | "
                   + (f"{fin['metrics'][c.primary]:.3g} (dx = {fin['dx']:g})" if fin else "–") + " | "
                   + (f"{fin['step_s']:.1f}" if fin else "–") + f" | {meaning(c, rows)} |")
    for name, why in PENDING.items():
        out.append(f"| {name} | – | – | – | – | – | pending: {why} |")
    for st in studies:
        c, rows = st.case, st.rows
        scene = c.build_scene(c.dx_ladder[0])
        vary = " ".join(f"`--vary {v}`" for v in c.docs_vary)
        vary = f" (variants here: {vary}, one axis at a time)" if vary else ""
        out += ["", f'<a id="{c.name}"></a>', f"## {c.title}", "",
                f"`sphkit study {c.name}`{vary} · scene "
                f"`{c.scene if isinstance(c.scene, str) else '(dict)'}` · reference: {c.reference}.", "",
                f"Default configuration: {configuration(scene)}.", ""]
        out += [f"- `{k}`: {v}" for k, v in c.metrics.items()]
        if c.notes:
            out += ["", c.notes]
        out += ["", f"![{c.name}: error against time](img/{c.name}.png)", "",
                report.markdown(rows, c), f"**What it means.** {meaning(c, rows)}", ""]
        cmp_lines = compare(c, rows)
        if cmp_lines:
            out += ["**Variants** (against the default):", "", *cmp_lines, ""]
    out += ["## Adding a case", "",
            "One module in `sphkit/study/cases/` with one class (it registers itself; the "
            "page, `sphkit study --list` and the CLI pick it up), and its entry removed from "
            "`PENDING` in `sphkit/study/cases/__init__.py` if it was listed there. A sketch "
            "(the real channel cases, with their run-file metrics, are in "
            "`sphkit/study/cases/poiseuille.py`):", "",
            "```python",
            "from ...validation import poiseuille            # the reference solution, in the project",
            "from ..case import ValidationCase, register",
            "",
            "@register",
            "class Poiseuille(ValidationCase):",
            '    name, title, scene = "poiseuille", "Poiseuille flow", "poiseuille-2d"',
            "    dx_ladder, t_end = (1e-4, 5e-5, 2.5e-5), 0.2",
            '    primary, metrics = "u_l2", {"u_l2": "L2 error of u(y) against the series solution"}',
            '    reference = "Morris, Fox & Zhu (1997) series solution"',
            '    docs_vary = ("numerics.kernel=cubic,quintic",)',
            "",
            "    def error(self, run_path, scene):",
            '        return {"u_l2": poiseuille.run_errors(run_path)["u_l2"]}',
            "```", "",
            "A case without an exact solution converges against its own ladder: it sets "
            "`compares_ladder = True` and implements `ladder_data(run_path, scene)` (what a point "
            "keeps of its run, e.g. a profile) and `compare(data, finer)` (metrics of a point "
            "against the next finer dx of its variant); the finest point has none of those "
            "metrics (`sphkit/study/cases/flushing.py`).", "",
            "## Not measured yet", "",
            *[f"- **{n}**: {why}." for n, why in PENDING.items()],
            "- **Wall model** on this page: `walls.model = \"semi-analytic\"` is a scene choice now; "
            "its comparisons with dummy particles are measured by "
            "`benchmarks/walls_hydrostatic.py` (tanks at rest, `benchmarks/results/WALLS_RESULTS.md`) "
            "and `benchmarks/validate_channel_walls.py` (Poiseuille/Couette, "
            "`benchmarks/results/CHANNEL_WALLS.md`), not yet as `--vary` variants here.", ""]
    return "\n".join(out)


def _last_computing_run(work: Path, this: dict) -> dict:
    """The invocation that computed points: this one, or (when everything came from the
    cache) the last one recorded in ``work/docs-run.json``, so a re-render keeps the
    measured wall time and load instead of reporting a 0-minute cached pass."""
    path = work / "docs-run.json"
    if this["computed"] == 0 and path.exists():
        return json.loads(path.read_text())
    work.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(this))
    return this


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sphkit.study.docs", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/accuracy.md")
    ap.add_argument("--work", default="runs/accuracy", help="study folder (cache of finished points)")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of a short point")
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--cases", nargs="*", default=None, help="subset of the built-in cases")
    a = ap.parse_args(argv)
    out = Path(a.out)
    selected = [c for n, c in cases().items() if a.cases is None or n in a.cases]
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    requests = [(c, plan(c, c.dx_ladder, threads=a.threads, out=a.work, variant_list=docs_variants(c)))
                for c in selected]
    studies = run_studies(requests, out=a.work, scheduler=a.scheduler, workers=a.workers,
                          threads=a.threads, repeats=a.repeats, log=lambda line: print(line, flush=True))
    elapsed = time.perf_counter() - t0
    workers = a.workers or max(1, available_cores() // a.threads)
    run = _last_computing_run(Path(a.work), dict(
        started=started, elapsed=elapsed, load=[load0, os.getloadavg()[0]], workers=workers,
        threads=a.threads, computed=sum(s.computed for s in studies)))
    for st in studies:
        report.plot(st.rows, out.parent / "img" / f"{st.case.name}.png", st.case)
        report.write_csv(st.rows, out.parent / "data" / f"{st.case.name}.csv", st.case)
    out.write_text(render(studies, elapsed=run["elapsed"], started=run["started"], load=run["load"],
                          workers=run["workers"], threads=run["threads"], computed=run["computed"],
                          rendered="" if run["started"] == started else started,
                          command="python -m sphkit.study.docs"))
    print(f"wrote {out} ({elapsed:.0f} s, {sum(s.computed for s in studies)} points computed, "
          f"{sum(s.cached for s in studies)} from the cache)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
