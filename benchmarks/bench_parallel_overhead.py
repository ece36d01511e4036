"""Cost of one numba ``prange`` launch for a tiny per-particle map (a script, not a test).

    python benchmarks/bench_parallel_overhead.py [--repeat 2000]

sphkit's map stages (equation of state, dummy wall state, gravity) do a few flops per
particle over 1e3-1e4 particles inside ``@njit(parallel=True)``; this measures what such a
call costs per call, parallel (numba's OpenMP layer, as sphkit uses it) against serial,
with 1 and 2 threads and OpenMP's default and PASSIVE wait policy, each case in its own
subprocess (the thread count and wait policy are fixed when the thread pool starts).
Tait equation of state p = B ((rho / rho0)^7 - 1), c = c0 (rho / rho0)^3, as sphkit.
Prints the median and best time per call in microseconds.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

SIZES = (1250, 2500, 5000, 20000)


def worker(repeat: int) -> None:
    import numpy as np
    from numba import njit, prange

    @njit(cache=False)
    def _eos_row(i, rho, p, c):
        r = rho[i] / 1000.0
        r3 = r * r * r
        p[i] = 559795.0 * (r3 * r3 * r - 1.0)
        c[i] = 62.6 * r3

    @njit(parallel=True, cache=False)
    def eos_parallel(rho, p, c):
        for i in prange(rho.size):
            _eos_row(i, rho, p, c)

    @njit(cache=False)
    def eos_serial(rho, p, c):
        for i in range(rho.size):
            _eos_row(i, rho, p, c)

    out = {}
    for n in SIZES:
        rho = 1000.0 + np.random.default_rng(0).random(n)
        p, c = np.empty(n), np.empty(n)
        for name, fn in (("parallel", eos_parallel), ("serial", eos_serial)):
            fn(rho, p, c)
            ts = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                fn(rho, p, c)
                ts.append(time.perf_counter() - t0)
            out[f"{name}-{n}"] = (1e6 * statistics.median(ts), 1e6 * min(ts))
    print("RESULT " + json.dumps(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2000)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        worker(a.repeat)
        return
    with open("/proc/loadavg") as f:
        print("load average:", f.read().split()[:3])
    print(f"{'threads':>7} {'wait policy':>11} {'N':>6} {'parallel med/best [us]':>24} "
          f"{'serial med/best [us]':>22}")
    for nt in (1, 2):
        for policy in ("default", "PASSIVE"):
            env = dict(os.environ, NUMBA_NUM_THREADS=str(nt), NUMBA_THREADING_LAYER="omp")
            env.pop("OMP_WAIT_POLICY", None)
            if policy != "default":
                env["OMP_WAIT_POLICY"] = policy
            res = subprocess.run([sys.executable, __file__, "--worker", "--repeat", str(a.repeat)],
                                 env=env, capture_output=True, text=True)
            line = [x for x in res.stdout.splitlines() if x.startswith("RESULT ")]
            if not line:
                print(nt, policy, "failed:", res.stderr[-500:])
                continue
            r = json.loads(line[0][7:])
            for n in SIZES:
                pm, pb = r[f"parallel-{n}"]
                sm, sb = r[f"serial-{n}"]
                print(f"{nt:>7} {policy:>11} {n:>6} {pm:>12.1f} / {pb:<9.1f} {sm:>11.1f} / {sb:<9.1f}")
    with open("/proc/loadavg") as f:
        print("load average:", f.read().split()[:3])


if __name__ == "__main__":
    main()
