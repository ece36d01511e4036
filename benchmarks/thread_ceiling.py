"""What two threads can give on this machine at all: a compute-bound numba ``prange`` loop
(a polynomial per element of a small array, no memory traffic to speak of) and a
memory-bound one (a gather through a random permutation of a 64 MiB array), each timed
with 1 and 2 threads (a fresh interpreter per count, best of 5).

    python benchmarks/thread_ceiling.py

A compute-bound ratio near 2 says the cores are independent, so a pair loop's 2-thread
speed-up below that is the loop's (memory bandwidth, imbalance), not the machine's.
"""
from __future__ import annotations

import os
import subprocess
import sys

CHILD = r"""
import time, numpy as np, numba
from numba import njit, prange

@njit(parallel=True, cache=False)
def compute(a, reps):
    out = 0.0
    for i in prange(a.size):
        x = a[i]
        s = 0.0
        for _ in range(reps):
            s = s * 0.999 + x * (1.0 + x * (0.5 + x * 0.25))
        out += s
    return out

@njit(parallel=True, cache=False)
def gather(a, perm):
    out = 0.0
    for i in prange(perm.size):
        out += a[perm[i]]
    return out

a = np.random.default_rng(0).random(4096)
big = np.random.default_rng(1).random(8 * 2**20)
perm = np.random.default_rng(2).permutation(big.size)
compute(a, 10); gather(big, perm)
tc, tg = [], []
for _ in range(5):
    t0 = time.perf_counter(); compute(a, 20000); tc.append(time.perf_counter() - t0)
    t0 = time.perf_counter(); gather(big, perm); tg.append(time.perf_counter() - t0)
print(min(tc), min(tg))
"""


def run(threads: int) -> tuple[float, float]:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), float(out[1])


def main():
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    from sphkit.study.docs import cpu_model
    one, two = run(1), run(2)
    print(f"{cpu_model()}, {os.cpu_count()} logical CPUs, load {os.getloadavg()[0]:.2f}")
    print("| loop | 1 thread [s] | 2 threads [s] | 2 / 1 |")
    print("|---|---|---|---|")
    for k, name in enumerate(("compute-bound (polynomial, 4096 elements)", "memory-bound (random gather, 64 MiB)")):
        print(f"| {name} | {one[k]:.3f} | {two[k]:.3f} | {one[k] / two[k]:.2f} |")


if __name__ == "__main__":
    main()
