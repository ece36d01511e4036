"""Benchmark the dam-break-2d scene against PySPH's dam_break_2d (a script, not a test).

    python benchmarks/bench_dam_break.py --pysph-python /path/to/venv/bin/python

For dx = 0.04, 0.03, 0.02 m (``--dx``), the integrators (``--integrators``: euler,
symplectic and pec by default) and 1 and 2
numba threads (``--threads``) it runs sphkit's built-in ``dam-break-2d`` to ``--t-end``
(default 0.5 s), each run in its own subprocess:

* a *cold* run with a fresh, empty ``SPHKIT_CACHE_DIR`` and ``NUMBA_CACHE_DIR`` (nothing
  compiled yet; it stops at ``--cold-t-end``, it is only there for the time to the first
  step and the peak memory of compilation), then
* a *warm* run with the same (now populated) caches, to ``--t-end``: steps, wall time,
  particle-steps/s, time to the first step, peak memory.

Both caches are redirected: without ``NUMBA_CACHE_DIR`` the numba loops of ``sphkit/``
(e.g. ``sphkit/loops/cells.py``) would be cached in the package's ``__pycache__`` and a
"cold" run would not be cold.

Definitions (the same for sphkit and PySPH):

* particle-steps/s = fluid particles x (steps - 1) / (time from the end of the first step
  to the end of the last), from time stamps taken after every step (sphkit: the runner's
  progress callback; PySPH: a ``post_step`` hook). The first step carries the compilation
  or cache load, and neither code's set-up is inside the interval. Before 2026-12-14
  sphkit's figure was :attr:`sphkit.runner.RunSummary.particle_steps_per_second`, whose
  wall time also counts the set-up and frame 0, and sphkit wrote the scene's frames every
  0.02 s: at dx = 0.03 m 1.4 s of a 4.8 s run were neither steps nor in PySPH's figure.
  The old figure is still recorded as ``run_particle_steps_per_s``. sphkit writes frames at t = 0
  and at the end only (``output.dt = t_end``, also for the gauges), like PySPH's run with
  ``--pfreq 1000000``;
* time to first step = from the launch of the subprocess (``time.time()`` in the parent
  just before ``Popen``) to the end of the first time step: interpreter start, imports,
  scene and particles, code generation, compilation or cache load, first step;
* peak memory = ``ru_maxrss`` of the subprocess, from ``os.wait4`` (for PySPH's cold run
  this includes the C++ compiler processes it waits for);
* CPU = user + system time of the subprocess (less sensitive to other load than wall time);
* load = ``/proc/loadavg`` (1, 5, 15 min) just before the launch and just after the exit.

PySPH (``--pysph-python``: a Python in which ``import pysph`` works, e.g. a venv with
``pip install pysph``): ``pysph.examples.dam_break_2d`` with its default scheme (WCSPH,
PEC integrator, Wendland quintic, adaptive dt), ``--dx DX --tf T_END --pfreq 1000000 -d
TMP -q``, serial and with ``--openmp`` and ``OMP_NUM_THREADS=2`` (once with OpenMP's default
wait policy, whose spinning threads can be ~100x slower on a loaded machine, so those runs
stop after ``--pysph-omp-max-steps`` steps; once with ``OMP_WAIT_POLICY=PASSIVE``, which
sphkit set for itself until 2026-12-13; it now sets ``GOMP_SPINCOUNT=30000``,
``sphkit/__init__.py``), driven in-process through
``DamBreak2D().run(argv)`` (exactly what ``python -m pysph.examples.dam_break_2d ARGV``
does, minus its matplotlib post-processing) with a ``post_step`` hook that time-stamps
the steps. ``HOME`` points to a folder of this benchmark (PySPH compiles into
``~/.pysph``): the first, cold run of each mode compiles, the others reuse it.
The stock example builds its particles with the module constants of dx = 0.03
(h = 0.039 m, m = 0.9 kg whatever ``--dx``), so ``--pysph-fixed`` (default on) also runs a
variant that only resets ``h = 1.3 dx`` and ``m = 1000 dx^2`` on the particle arrays.

A run that goes unstable (``SimulationError``) or passes ``--time-budget`` seconds of time
stepping is recorded with the steps it did (its status says which); particle-steps/s is
then over those steps. ``--repeat N`` repeats every warm run (the ratio table gives best
and median); the parent also records a sha1 of ``sphkit/**/*.py`` per run, since others
may edit the package while the benchmark runs.

Results: ``--results DIR`` (default ``benchmarks/results``) gets ``dam_break_2d.json``
(everything), ``dam_break_2d.csv`` (one row per run) and ``dam_break_2d.md`` (tables);
``--profile`` adds a cProfile (sorted by tottime) of one warm run per ``--profile-threads``
(``dam_break_2d_profile_<N>t.txt``) and its split by where the time goes.
"""
from __future__ import annotations

import argparse
import csv
import datetime
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SCENE = "dam-break-2d"
RESULT_TAG = "BENCH-RESULT "


# ---------------------------------------------------------------------------------------
# machine and load
# ---------------------------------------------------------------------------------------
def loadavg() -> list[float]:
    with open("/proc/loadavg") as f:
        return [float(v) for v in f.read().split()[:3]]


def machine_info() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem_kib = 0
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                mem_kib = int(line.split()[1])
    except OSError:
        pass
    versions = {}
    from importlib import metadata
    for pkg in ("numpy", "numba", "sphkit"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "cpu_model": cpu,
        "logical_cpus": os.cpu_count(),
        "cpus_available": len(os.sched_getaffinity(0)),
        "memory_gib": round(mem_kib / 2**20, 1),
        "kernel": platform.release(),
        "python": platform.python_version(),
        **versions,
    }


# ---------------------------------------------------------------------------------------
# running one subprocess
# ---------------------------------------------------------------------------------------
def run_child(cmd: list[str], env: dict, log: Path, timeout: float) -> dict:
    """Run ``cmd``; return its parsed result line plus launch-side measurements."""
    load_before = loadavg()
    with open(log, "w") as out:
        t_launch = time.time()
        proc = subprocess.Popen(cmd + ["--launch-time", repr(t_launch)], env=env,
                                stdout=out, stderr=subprocess.STDOUT, cwd=REPO)
        timer = threading.Timer(timeout, proc.kill)
        timer.start()
        try:
            _, status, ru = os.wait4(proc.pid, 0)
        finally:
            timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)
        t_exit = time.time()
    load_after = loadavg()
    rec = {"returncode": proc.returncode, "process_wall_s": t_exit - t_launch,
           "cpu_s": ru.ru_utime + ru.ru_stime, "max_rss_mib": ru.ru_maxrss / 1024.0,
           "load_before": load_before, "load_after": load_after, "log": str(log)}
    text = log.read_text(errors="replace")
    for line in reversed(text.splitlines()):
        if line.startswith(RESULT_TAG):
            rec.update(json.loads(line[len(RESULT_TAG):]))
            break
    else:
        rec["error"] = "\n".join(text.splitlines()[-25:]) or f"exit code {proc.returncode}"
    if proc.returncode != 0 and "error" not in rec:
        rec["error"] = f"exit code {proc.returncode}"
    return rec


def source_fingerprint() -> str:
    """sha1 of every ``sphkit/**/*.py`` (others may edit the package during a benchmark)."""
    import hashlib
    h = hashlib.sha1()
    for f in sorted((REPO / "sphkit").rglob("*.py")):
        h.update(str(f.relative_to(REPO)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:12]


def fresh_env(**extra) -> dict:
    env = dict(os.environ)
    for k in ("SPHKIT_CACHE_DIR", "NUMBA_CACHE_DIR", "NUMBA_NUM_THREADS", "OMP_NUM_THREADS",
              "OMP_WAIT_POLICY", "GOMP_SPINCOUNT"):
        env.pop(k, None)
    env.update({k: str(v) for k, v in extra.items()})
    return env


# ---------------------------------------------------------------------------------------
# workers (run in the subprocess)
# ---------------------------------------------------------------------------------------
def sphkit_worker(a) -> None:
    t_start = time.time()
    import numba
    from sphkit.runner import Runner
    from sphkit.scene import load_scene
    t_import = time.time()
    # Output as PySPH's run (--pfreq 1000000): frames at t = 0 and t_end only, and no
    # gauge samples in between.
    sets = [f"numerics.dx={a.dx}", f"numerics.integrator={a.integrator}",
            f"numerics.t_end={a.t_end}", f"output.dt={a.t_end}", f"output.gauge_dt={a.t_end}"]
    scene = load_scene(SCENE, sets)
    runner = Runner(scene, a.out, t_end=a.t_end, overwrite=True)
    t_setup = time.time()
    first: dict = {}
    last: dict = {}

    class OutOfTime(Exception):
        pass

    def progress(t, t_end, steps, dt, limit):
        last["t"] = time.perf_counter()
        if not first:
            first["t"] = time.time()
            first["perf"] = last["t"]
            first["cpu"] = time.process_time()
        elif a.time_budget and (time.perf_counter() - runner._t0 - runner.compile_seconds
                                > a.time_budget):
            raise OutOfTime

    runner.progress = progress
    prof = None
    if a.profile:
        import cProfile       # numba dispatchers show up in it under their Python names
        prof = cProfile.Profile()
        prof.enable()
    from sphkit.runner import RunSummary
    from sphkit.solver import SimulationError
    status = "completed"
    try:
        summary = runner.run()
    except (SimulationError, OutOfTime) as exc:     # keep the timing of the steps done
        sim = runner.sim
        status = (f"stopped by --time-budget {a.time_budget:g} s" if isinstance(exc, OutOfTime)
                  else "unstable: " + str(exc).splitlines()[0])
        summary = RunSummary(path=runner.run_path, steps=sim.step_count, frames=runner.frames,
                             particles=sim.n, fluid_particles=sim.n_fluid,
                             wall_seconds=time.perf_counter() - runner._t0,
                             compile_seconds=runner.compile_seconds, t=sim.t,
                             dt_limit=sim.diag.dt_limit)
    cpu_end = time.process_time()
    if prof is not None:
        prof.disable()
        prof.dump_stats(a.profile)
    sim = runner.sim
    out = {
        "status": status, "sphkit_source": source_fingerprint(),
        "fluid": summary.fluid_particles, "total": summary.particles, "steps": summary.steps,
        "t_reached": summary.t, "wall_s": summary.wall_seconds,
        "first_step_s": summary.compile_seconds,
        "particle_steps_per_s": summary.fluid_particles * max(summary.steps - 1, 0)
        / max(last["t"] - first["perf"], 1e-12),
        "run_particle_steps_per_s": summary.particle_steps_per_second,
        "particle_steps_per_cpu_s": summary.fluid_particles * max(summary.steps - 1, 0)
        / max(cpu_end - first["cpu"], 1e-12),
        "evaluations": sim.diag.evaluations, "neighbour_builds": sim.diag.builds,
        "dt_limit": summary.dt_limit, "frames": summary.frames,
        "interpreter_start_s": t_start - a.launch_time, "import_s": t_import - t_start,
        "setup_s": t_setup - t_import,
        "time_to_first_step_s": first["t"] - a.launch_time,
        "numba_threads": numba.get_num_threads(),
        "threading_layer": numba.threading_layer(),
        "generated_module": sim.module.__file__,
        "stages": [s.name for s in sim.plan.stages],
    }
    print(RESULT_TAG + json.dumps(out), flush=True)


def pysph_worker(a) -> None:
    t_start = time.time()
    import pysph
    from pysph.examples import dam_break_2d as example
    t_import = time.time()
    stamps: list[float] = []
    cpu: list[float] = []
    t_solve = [0.0]
    fix = a.pysph_variant == "fixed"

    class Bench(example.DamBreak2D):
        def create_particles(self):
            arrays = super().create_particles()
            if fix:          # the example uses the module's h and m (dx = 0.03) at any --dx
                for pa in arrays:
                    pa.h[:] = self.h
                    pa.m[:] = self.dx ** 2 * example.ro
            return arrays

        def post_step(self, solver):
            now = time.perf_counter()
            if not stamps:
                cpu.append(time.process_time())
            stamps.append(now)
            if a.time_budget and now - t_solve[0] > a.time_budget:
                solver.max_steps = solver.count       # ends the solver's loop

    app = Bench(fname="dam_break_2d")
    argv = ["--dx", repr(a.dx), "--tf", repr(a.t_end), "--pfreq", "1000000",
            "-d", a.out, "-q"] + (["--openmp"] if a.openmp else [])
    argv += ["--max-steps", str(a.max_steps)] if a.max_steps else []
    app.setup(argv)
    t_setup = time.time()
    t0 = t_solve[0] = time.perf_counter()
    app.solve()
    t1 = time.perf_counter()
    cpu_end = time.process_time()
    first_wall = time.time() - (time.perf_counter() - stamps[0])
    counts = {pa.name: pa.get_number_of_particles() for pa in app.particles}
    fl = counts.get("fluid", 0)
    steps = app.solver.count
    run_s = t1 - t0
    first_step_s = stamps[0] - t0
    h = app.particles[0].h
    out = {
        "fluid": fl, "total": sum(counts.values()), "steps": steps, "t_reached": app.solver.t,
        "wall_s": run_s, "first_step_s": first_step_s,
        "particle_steps_per_s": fl * max(steps - 1, 0) / max(stamps[-1] - stamps[0], 1e-12),
        "particle_steps_per_cpu_s": fl * max(steps - 1, 0) / max(cpu_end - cpu[0], 1e-12),
        "status": "completed" if app.solver.t >= a.t_end - 1e-9 else
        ("stopped by --max-steps" if a.max_steps and steps >= a.max_steps
         else f"stopped by --time-budget {a.time_budget:g} s"),
        "interpreter_start_s": t_start - a.launch_time, "import_s": t_import - t_start,
        "setup_s": t_setup - t_import, "time_to_first_step_s": first_wall - a.launch_time,
        "pysph_version": pysph.__version__, "argv": argv, "variant": a.pysph_variant,
        "h_fluid_min": float(h.min()), "h_fluid_max": float(h.max()),
        "m_fluid": float(app.particles[0].m[0]), "integrator": type(app.solver.integrator).__name__,
        "kernel": type(app.solver.kernel).__name__, "scheme": app.options.scheme,
    }
    print(RESULT_TAG + json.dumps(out), flush=True)


# ---------------------------------------------------------------------------------------
# the benchmark (parent)
# ---------------------------------------------------------------------------------------
def fmt(v, spec):
    return "-" if v is None else format(v, spec)


def sphkit_runs(args, work: Path, records: list, dx: float) -> None:
    for integ in args.integrators:
        for nt in args.threads:
            tag = f"sphkit-dx{dx}-{integ}-{nt}t"
            cache = work / "cache" / tag
            shutil.rmtree(cache, ignore_errors=True)
            cache.mkdir(parents=True)
            env = fresh_env(SPHKIT_CACHE_DIR=cache, NUMBA_CACHE_DIR=cache / "numba",
                            NUMBA_NUM_THREADS=nt, OMP_NUM_THREADS=nt)
            phases = [("cold", args.cold_t_end)] if args.cold else []
            phases += [("warm", args.t_end)] * args.repeat
            for phase, t_end in phases:
                cmd = [sys.executable, __file__, "--worker", "sphkit", "--dx", str(dx),
                       "--integrator", integ, "--t-end", repr(t_end),
                       "--time-budget", repr(args.time_budget),
                       "--out", str(work / "runs" / f"{tag}-{phase}")]
                rec = run_child(cmd, env, work / "logs" / f"{tag}-{phase}.log", args.timeout)
                rec.update(code="sphkit", dx=dx, integrator=integ, threads=nt, phase=phase,
                           repeat=sum(1 for q in records if q["code"] == "sphkit" and
                                      q["phase"] == phase and q["dx"] == dx and
                                      q["integrator"] == integ and q["threads"] == nt),
                           t_end=t_end, command=shlex.join(cmd),
                           env={"NUMBA_NUM_THREADS": nt, "OMP_NUM_THREADS": nt,
                                "SPHKIT_CACHE_DIR": str(cache),
                                "NUMBA_CACHE_DIR": str(cache / "numba")})
                records.append(rec)
                shutil.rmtree(work / "runs" / f"{tag}-{phase}", ignore_errors=True)
                print(f"{tag:32s} {phase}: " + (rec.get("error", "").splitlines()[-1:] or [
                    f"{rec['status']}, steps {rec['steps']}, wall {rec['wall_s']:.1f} s, "
                    f"{rec['particle_steps_per_s']:.3g} p-steps/s, first step after "
                    f"{rec['time_to_first_step_s']:.1f} s, {rec['max_rss_mib']:.0f} MiB, "
                    f"load {rec['load_before'][0]:.2f}->{rec['load_after'][0]:.2f}"])[0],
                      flush=True)


def pysph_runs(args, work: Path, records: list, dx: float) -> None:
    # (mode, --openmp, OMP_NUM_THREADS, extra environment); "openmp-passive" uses the
    # OpenMP wait policy that sphkit sets for itself (sphkit/__init__.py).
    fixed = ["fixed"] if args.pysph_fixed else []
    # The default (spinning) OpenMP wait policy can be ~10-100x slower on a loaded machine:
    # those runs stop after --pysph-omp-max-steps steps (particle-steps/s is per step).
    modes = [("serial", False, 1, {}, ["stock"] + fixed, 0),
             ("openmp", True, 2, {}, ["stock"], args.pysph_omp_max_steps),
             ("openmp-passive", True, 2, {"OMP_WAIT_POLICY": "PASSIVE"}, ["stock"] + fixed, 0)]
    for mode, openmp, nt, extra, variants, max_steps in modes:
        if mode not in args.pysph_modes:
            continue
        home = work / "pysph-home" / ("serial" if not openmp else "openmp")
        env = fresh_env(HOME=home, OMP_NUM_THREADS=nt, **extra)
        plan = []
        if not home.exists():            # the first run of a compiled module: cold
            home.mkdir(parents=True)
            plan = [("cold", "stock", dx, args.cold_t_end)]
        plan += [("warm", v, dx, args.t_end) for _ in range(args.repeat) for v in variants]
        for phase, variant, dx, t_end in plan:
            tag = f"pysph-dx{dx}-{variant}-{mode}"
            out = work / "runs" / f"{tag}-{phase}"
            cmd = [args.pysph_python, __file__, "--worker", "pysph", "--dx", str(dx),
                   "--t-end", repr(t_end), "--time-budget", repr(args.time_budget),
                   "--out", str(out), "--pysph-variant", variant]
            cmd += ["--openmp"] if openmp else []
            cmd += ["--max-steps", str(max_steps)] if max_steps and phase == "warm" else []
            rec = run_child(cmd, env, work / "logs" / f"{tag}-{phase}.log", args.timeout)
            rec.update(code="pysph", dx=dx, integrator="PEC", variant=variant, threads=nt,
                       repeat=sum(1 for q in records if q["code"] == "pysph" and
                                  q["phase"] == phase and q["dx"] == dx and
                                  q.get("variant") == variant and q.get("mode") == mode),
                       mode=mode, phase=phase, t_end=t_end, command=shlex.join(cmd),
                       env={"OMP_NUM_THREADS": nt, "HOME": str(home), **extra})
            records.append(rec)
            shutil.rmtree(out, ignore_errors=True)
            print(f"{tag:32s} {phase}: " + (rec.get("error", "").splitlines()[-1:] or [
                f"{rec['status']}, steps {rec['steps']}, wall {rec['wall_s']:.1f} s, "
                f"{rec['particle_steps_per_s']:.3g} p-steps/s, first step after "
                f"{rec['time_to_first_step_s']:.1f} s, {rec['max_rss_mib']:.0f} MiB, "
                f"load {rec['load_before'][0]:.2f}->{rec['load_after'][0]:.2f}"])[0], flush=True)


def profile_run(args, work: Path, results: Path, nt: int) -> dict:
    """cProfile of one warm run; returns the split of its time by where it is spent."""
    import pstats
    dx, integ = args.profile_dx, args.profile_integrator
    cache = work / "cache" / f"sphkit-dx{dx}-{integ}-{nt}t"
    if not cache.exists():
        cache = work / "cache" / "profile"
        cache.mkdir(parents=True, exist_ok=True)
    env = fresh_env(SPHKIT_CACHE_DIR=cache, NUMBA_CACHE_DIR=cache / "numba",
                    NUMBA_NUM_THREADS=nt, OMP_NUM_THREADS=nt)
    recs = []
    for phase in (("warm-up",) if not any(cache.glob("*.py")) else ()) + ("profiled",):
        pfile = work / f"profile_{nt}t.pstats"
        cmd = [sys.executable, __file__, "--worker", "sphkit", "--dx", str(dx), "--integrator",
               integ, "--t-end", repr(args.t_end), "--out", str(work / "runs" / "profile")]
        if phase == "profiled":
            cmd += ["--profile-out", str(pfile)]
        rec = run_child(cmd, env, work / "logs" / f"profile-{nt}t-{phase}.log", args.timeout)
        rec.update(command=shlex.join(cmd), phase=phase, dx=dx, integrator=integ, threads=nt)
        recs.append(rec)
        shutil.rmtree(work / "runs" / "profile", ignore_errors=True)
    rec = recs[-1]
    if "error" in rec:
        return {"error": rec["error"], "record": rec}
    st = pstats.Stats(str(pfile))
    txt = work / f"profile_{nt}t.txt"
    with open(txt, "w") as f:
        st.stream = f
        st.sort_stats("tottime").print_stats(35)
    top = txt.read_text()
    results.mkdir(parents=True, exist_ok=True)
    (results / f"dam_break_2d_profile_{nt}t.txt").write_text(top)

    # Book every function's own time on a group; a builtin (NumPy, C) on its callers' groups.
    gen_dir = str(Path(rec["generated_module"]).parent)

    def group(key):
        fname = key[0]
        if fname.startswith(gen_dir):
            return "generated stage_k (numba)"
        if fname.endswith(os.path.join("loops", "cells.py")):
            return "neighbour search loops (cells.py, numba)"
        if fname.endswith(os.path.join("loops", "steps.py")):
            return "step updates and checks (steps.py, numba)"
        if fname.endswith("threads.py"):
            return "solver.py (Python+NumPy)"
        if fname.endswith("neighbours.py"):
            return "neighbour search glue (neighbours.py)"
        if fname.endswith("integrators.py"):
            return "integrators.py (Python+NumPy)"
        if fname.endswith("solver.py"):
            return "solver.py (Python+NumPy)"
        if fname.endswith("runner.py") or os.sep + "io" + os.sep in fname:
            return "runner.py + io (frames, checkpoints, gauges)"
        if os.sep + "boundaries" + os.sep in fname:
            return "boundaries/ (wall penetration check)"
        if "numba" in fname or "llvmlite" in fname:
            return "numba internals (dispatch, cache load)"
        return None

    raw = st.stats
    totals: dict[str, float] = {}

    def book(key, amount, path=()):
        """Own time of ``key`` on its group; library code (NumPy, h5py, builtins) on the
        groups of its callers, in proportion to the time each caller spent in it (a
        caller already on the path, i.e. recursion, is not followed again)."""
        g = group(key)
        if g is None:
            callers = {c: v for c, v in (raw[key][4] if key in raw else {}).items()
                       if c not in path and c != key}
            weight = sum(c[3] for c in callers.values())
            if len(path) < 12 and weight > 0 and amount > 1e-6:
                for ckey, c in callers.items():
                    book(ckey, amount * c[3] / weight, path + (key,))
                return
            g = "other"
        totals[g] = totals.get(g, 0.0) + amount

    per_func: dict[str, list] = {}
    for key, (cc, nc, tt, ct, callers) in raw.items():
        book(key, tt)
        g = group(key)
        if g and g.startswith(("generated", "neighbour search loops")):
            f = per_func.setdefault(key[2], [0, 0.0])
            f[0] += nc
            f[1] += tt
    total = sum(totals.values())
    return {"record": recs, "total_s": total, "groups": dict(sorted(totals.items(), key=lambda kv: -kv[1])),
            "numba_functions": dict(sorted(per_func.items(), key=lambda kv: -kv[1][1])),
            "top": top}


def write_outputs(args, meta: dict, records: list, profs: list, results: Path) -> None:
    results.mkdir(parents=True, exist_ok=True)
    doc = {**meta, "records": records,
           "profiles": [{k: v for k, v in p.items() if k != "top"} for p in profs]}
    (results / "dam_break_2d.json").write_text(json.dumps(doc, indent=1, default=str))
    cols = ["code", "status", "variant", "mode", "dx", "integrator", "threads", "phase", "t_end", "fluid",
            "total", "steps", "t_reached", "wall_s", "first_step_s", "particle_steps_per_s",
            "particle_steps_per_cpu_s",
            "time_to_first_step_s", "setup_s", "cpu_s", "max_rss_mib", "process_wall_s",
            "load_before", "load_after", "evaluations", "neighbour_builds", "returncode",
            "error", "command"]
    with open(results / "dam_break_2d.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in records:
            w.writerow({k: (" ".join(map(str, r[k])) if isinstance(r.get(k), list) else r.get(k))
                        for k in cols})
    (results / "dam_break_2d.md").write_text(markdown(meta, records, profs))


def _load(r):
    return f"{r['load_before'][0]:.2f} -> {r['load_after'][0]:.2f}"


def markdown(meta: dict, records: list, profs: list) -> str:
    m = meta["machine"]
    L = [f"Date: {meta['date']}  ",
         f"Machine: {m['cpu_model']}, {m['logical_cpus']} logical CPUs ({m['cpus_available']} "
         f"available), {m['memory_gib']} GiB RAM, Linux {m['kernel']}, Python {m['python']}, "
         f"numpy {m['numpy']}, numba {m['numba']}  ",
         f"Command: `{meta['command']}` (in `{meta['cwd']}`)  ",
         f"Load average (1 min) at start / end of the benchmark: {meta['load_start'][0]:.2f} / "
         f"{meta['load_end'][0]:.2f}; duration {meta['duration_s']:.0f} s  ",
         f"sphkit sources (sha1 of sphkit/**/*.py): {meta['sphkit_source_start']} at the start, "
         f"{meta['sphkit_source_end']} at the end; seen by the runs: "
         + ", ".join(sorted({r['sphkit_source'] for r in records if r.get('sphkit_source')})), ""]
    sk = [r for r in records if r["code"] == "sphkit"]
    key = lambda r: (r["dx"], r["integrator"], r["threads"])  # noqa: E731
    cold = {key(r): r for r in sk if r["phase"] == "cold"}
    warm = [r for r in sk if r["phase"] == "warm"]
    integrators = list(dict.fromkeys(r["integrator"] for r in sk))
    L += ["### sphkit", "",
          "| dx [m] | integrator | threads | fluid | total | steps | wall [s] | particle-steps/s "
          "| particle-evaluations/s | particle-steps per CPU-s | CPU [s] | first step cold [s] | first step warm [s] "
          "| peak RSS cold / warm [MiB] | load 1-min before -> after (warm run) |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in warm:
        c = cold.get(key(r), {})
        if "error" in r:
            L.append(f"| {r['dx']} | {r['integrator']} | {r['threads']} | failed: "
                     f"{r['error'].splitlines()[-1]} |||||||||||")
            continue
        steps = str(r["steps"])
        if c and c.get("generated_module") != r.get("generated_module"):
            steps += " (sources changed after the cold run: recompiled)"
        if r.get("status", "completed").startswith("unstable"):
            steps += f" (**unstable at t = {r['t_reached']:.4g} s**)"
        elif r.get("status", "completed") != "completed":
            steps += f" (stopped at t = {r['t_reached']:.4g} s by the time budget)"
        L.append(f"| {r['dx']} | {r['integrator']} | {r['threads']} | {r['fluid']} | {r['total']} "
                 f"| {steps} | {r['wall_s']:.1f} | {r['particle_steps_per_s']:.3g} "
                 f"| {r['particle_steps_per_s'] * r['evaluations'] / r['steps']:.3g} "
                 f"| {r['particle_steps_per_cpu_s']:.3g} "
                 f"| {r['cpu_s']:.1f} | {fmt(c.get('time_to_first_step_s'), '.1f')} "
                 f"({fmt(c.get('first_step_s'), '.1f')}) | {r['time_to_first_step_s']:.2f} "
                 f"({r['first_step_s']:.2f}) | {fmt(c.get('max_rss_mib'), '.0f')} / "
                 f"{r['max_rss_mib']:.0f} | {_load(r)} |")
    L += ["", "First step: from the launch of the process to the end of step 1 (in brackets: "
          "the first step alone, as `RunSummary.compile_seconds`). Particle-evaluations/s: "
          "particle-steps/s x rate evaluations per step (euler 1, pec 1, symplectic 2).", ""]
    py = [r for r in records if r["code"] == "pysph"]
    if py:
        L += ["### PySPH", "",
              "| dx [m] | variant | mode | fluid | total | h [m] | steps | wall (solve) [s] "
              "| particle-steps/s | particle-steps per CPU-s | CPU [s] | first step from launch [s] "
              "| peak RSS [MiB] | load before -> after |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in py:
            if "error" in r:
                L.append(f"| {r['dx']} | {r['variant']} | {r['mode']} {r['phase']} | failed: "
                         f"{r['error'].splitlines()[-1]} |||||||||||")
                continue
            note = f" (cold, t_end {r['t_end']})" if r["phase"] == "cold" else ""
            if r["phase"] == "warm" and r["t_reached"] < r["t_end"] - 1e-9:
                note = f" (stopped at t = {r['t_reached']:.3g} s)"
            L.append(f"| {r['dx']} | {r['variant']}{note} "
                     f"| {r['mode']} | {r['fluid']} | {r['total']} | {r['h_fluid_max']:.4g} "
                     f"| {r['steps']} | {r['wall_s']:.1f} | {r['particle_steps_per_s']:.3g} "
                     f"| {r['particle_steps_per_cpu_s']:.3g} "
                     f"| {r['cpu_s']:.1f} | {r['time_to_first_step_s']:.1f} "
                     f"(setup {r['setup_s']:.1f}) | {r['max_rss_mib']:.0f} | {_load(r)} |")
        L += ["", "### sphkit / PySPH particle-steps/s", "",
              "sphkit with 1 numba thread against PySPH serial, with 2 threads against PySPH "
              "`--openmp` (OMP_NUM_THREADS=2). With repeats: ratio of the best runs (ratio of "
              "the medians in brackets); n = runs of sphkit / PySPH.", "",
              "| dx [m] | PySPH variant | PySPH mode | PySPH particle-steps/s (best) | "
              + " | ".join(f"sphkit {i} / PySPH" for i in integrators) + " | "
              + " | ".join(f"ratio per CPU-s, {i}" for i in integrators) + " |",
              "|---|---|---|---|" + "---|" * (2 * len(integrators))]
        import statistics

        def pool(recs, field):
            v = [q[field] for q in recs if "error" not in q and field in q]
            return (max(v), statistics.median(v), len(v)) if v else None
        seen = set()
        for r in py:
            k = (r["dx"], r["variant"], r["mode"])
            if r["phase"] != "warm" or k in seen:
                continue
            seen.add(k)
            same = [q for q in py if q["phase"] == "warm" and (q["dx"], q["variant"], q["mode"]) == k]
            ref, ref_cpu = pool(same, "particle_steps_per_s"), pool(same, "particle_steps_per_cpu_s")
            if ref is None:
                continue
            vals, cpu_vals = [], []
            for integ in integrators:
                mine = [q for q in warm if (q["dx"], q["integrator"], q["threads"]) ==
                        (r["dx"], integ, r["threads"])]
                s, c = pool(mine, "particle_steps_per_s"), pool(mine, "particle_steps_per_cpu_s")
                vals.append("-" if s is None else f"{s[0] / ref[0]:.2f} ({s[1] / ref[1]:.2f}; "
                            f"n = {s[2]}/{ref[2]})")
                cpu_vals.append("-" if c is None else f"{c[0] / ref_cpu[0]:.2f}")
            L.append(f"| {r['dx']} | {r['variant']} | {r['mode']} | {ref[0]:.3g} | "
                     + " | ".join(vals + cpu_vals) + " |")
    for prof in profs:
        if "groups" not in prof:
            L += ["", f"Profile failed: {prof.get('error', '?')}"]
            continue
        L += ["", f"### Profile, {prof['record'][-1]['threads']} thread(s)", "", f"cProfile of a warm run (dx = {prof['record'][-1]['dx']}, "
              f"{prof['record'][-1]['integrator']}, {prof['record'][-1]['threads']} threads), "
              f"{prof['total_s']:.1f} s profiled:", "", "| where | s | share |", "|---|---|---|"]
        for g, t in prof["groups"].items():
            L.append(f"| {g} | {t:.2f} | {100 * t / prof['total_s']:.1f} % |")
        L += ["", "| numba function | calls | s | ms per call |", "|---|---|---|---|"]
        for g, (n, t) in prof["numba_functions"].items():
            L.append(f"| {g} | {n} | {t:.2f} | {1e3 * t / max(n, 1):.3f} |")
    return "\n".join(L) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dx", type=float, nargs="+", default=[0.04, 0.03, 0.02])
    p.add_argument("--t-end", type=float, default=0.5, help="end time of the timed runs [s]")
    p.add_argument("--cold-t-end", type=float, default=0.02, help="end time of the cold runs [s]")
    p.add_argument("--integrators", nargs="+", default=["euler", "symplectic", "pec"])
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--pysph-python", default=None, help="a Python that can import pysph")
    p.add_argument("--no-pysph-fixed", dest="pysph_fixed", action="store_false",
                   help="skip the PySPH runs with h and m set for the actual dx")
    p.add_argument("--pysph-omp-max-steps", type=int, default=400,
                   help="step cap of the PySPH --openmp runs with the default wait policy (0: none)")
    p.add_argument("--pysph-modes", nargs="+", default=["serial", "openmp", "openmp-passive"],
                   choices=["serial", "openmp", "openmp-passive"])
    p.add_argument("--repeat", type=int, default=1, help="warm runs per case (tables: each run; "
                   "ratios: best and median over the repeats)")
    p.add_argument("--no-cold", dest="cold", action="store_false", help="skip the cold runs")
    p.add_argument("--profile", action="store_true", help="also cProfile one warm sphkit run")
    p.add_argument("--profile-dx", type=float, default=0.02)
    p.add_argument("--profile-integrator", default="symplectic")
    p.add_argument("--profile-threads", type=int, nargs="+", default=[2])
    p.add_argument("--results", type=Path, default=HERE / "results")
    p.add_argument("--work", type=Path, default=None, help="scratch folder (default: a temp dir)")
    p.add_argument("--keep", action="store_true", help="keep the scratch folder")
    p.add_argument("--timeout", type=float, default=900.0, help="per run, then killed [s]")
    p.add_argument("--time-budget", type=float, default=100.0,
                   help="a run stops after this many seconds of time stepping (0: none); "
                        "particle-steps/s is then over the steps done")
    # worker mode
    p.add_argument("--worker", choices=["sphkit", "pysph"], help=argparse.SUPPRESS)
    p.add_argument("--integrator", default="symplectic", help=argparse.SUPPRESS)
    p.add_argument("--out", default=None, help=argparse.SUPPRESS)
    p.add_argument("--launch-time", type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument("--openmp", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--max-steps", type=int, default=0, help=argparse.SUPPRESS)
    p.add_argument("--pysph-variant", default="stock", help=argparse.SUPPRESS)
    p.add_argument("--profile-out", dest="profile_file", default=None, help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.worker:
        a.dx = a.dx[0]
        a.profile = a.profile_file
        if a.worker == "sphkit":
            sphkit_worker(a)
        else:
            pysph_worker(a)
        return

    t0 = time.time()
    work = a.work or Path(tempfile.mkdtemp(prefix="bench_dam_break_"))
    (work / "logs").mkdir(parents=True, exist_ok=True)
    meta = {"date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "command": shlex.join([Path(sys.executable).name] + sys.argv), "cwd": os.getcwd(),
            "python_executable": sys.executable, "machine": machine_info(),
            "load_start": loadavg(), "t_end": a.t_end, "cold_t_end": a.cold_t_end,
            "scene": SCENE, "work": str(work), "sphkit_source_start": source_fingerprint()}
    print(f"scratch: {work}; load {meta['load_start']}", flush=True)
    records: list = []
    for dx in a.dx:         # sphkit and PySPH at one dx close in time (the load drifts)
        sphkit_runs(a, work, records, dx)
        if a.pysph_python:
            pysph_runs(a, work, records, dx)
    profs = [profile_run(a, work, a.results, nt) for nt in a.profile_threads] if a.profile else []
    meta["load_end"] = loadavg()
    meta["sphkit_source_end"] = source_fingerprint()
    meta["duration_s"] = time.time() - t0
    write_outputs(a, meta, records, profs, a.results)
    print((a.results / "dam_break_2d.md").read_text())
    for prof in profs:
        print(prof.get("top", "")[:5000])
    if not a.keep and a.work is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
