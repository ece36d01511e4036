"""How many numba threads the rate evaluations use, chosen while the run goes.

A parallel loop ends when its slowest thread ends. On a machine whose cores are busy with
other work, one of two threads is often descheduled, and a 2-thread evaluation then takes
longer than a 1-thread one (measured on the 2-core benchmark machine at load 1.3: 4.36
against 3.68 ms per step; ``benchmarks/RESULTS.md``). No fixed setting is right for both
a quiet and a busy machine, so :class:`ThreadTuner` measures instead: every ``period``
evaluations it times ``window`` of them (each from its start to the next one's, so the
rest of the step counts too) with each candidate thread count, taking the candidates in
blocks of two (only the second is timed) in rounds forwards and backwards (1, 1, 2, 2,
2, 2, 1, 1, ...), and runs the next period with the faster one (the median decides, so
a neighbour list rebuild inside a window does not). Not all of one candidate, then all
of the other: then a load that rose during the trials was charged to the later
candidate (tests/test_threads.py). More threads must be faster by ``margin`` (10 %) to
be chosen: on a busy machine a 2-thread trial is sometimes quick by luck of the
scheduler, and a period run with 2 threads there is slow (dam-break-2d with another job
on one core, before the margin: 2 of 12 two-thread runs were 23 % and 33 % slower than
with 1 thread; benchmarks/RESULTS.md). When the trials choose what they chose last
time, the next period is twice as long (up to ``max_period``): on a busy machine the
2-thread trials are the slow part of a run, and a steady choice needs re-measuring less
often; for the same reason the trials end after one round when more threads were over
twice as slow in every trial.

Every parallel loop writes only its own rows, so the results do not depend on the
thread count; the dam break of tests/test_threads.py is bit-identical with 1 and 2
threads, and two identical flushing-2d runs in one process agree to the bit (they did
not while the per-particle loops had fast-math: sphkit/loops/fused.py, JIT_MAP).

``NUMBA_NUM_THREADS`` caps the count as usual; with 1 (or ``SPHKIT_THREAD_TUNING=0``, which
keeps numba's setting) there is nothing to tune.
"""
from __future__ import annotations

import os
import statistics
import time

import numba


class ThreadTuner:
    """Alternates between measuring and running: ``window`` timed evaluations per candidate
    (interleaved), then a period of evaluations with the fewest threads whose median time
    is within ``margin`` of the fastest: ``period`` evaluations, doubled (up to
    ``max_period``) each time the trials repeat their choice. The first ``warmup``
    evaluations (compilation, cache loading) are not timed."""

    def __init__(self, candidates: tuple[int, ...], period: int = 400, window: int = 6,
                 warmup: int = 3, max_period: int | None = None, margin: float = 0.1,
                 clock=time.perf_counter, apply=numba.set_num_threads):
        self.candidates = tuple(dict.fromkeys(candidates))
        self._clock, self._apply = clock, apply
        self.period, self.window, self.warmup, self.margin = period, window, warmup, margin
        self.max_period = 8 * period if max_period is None else max_period
        self.choice = self.candidates[-1]
        self.history: list[tuple[int, dict[int, float]]] = []   # (evaluation, median s per count)
        self._count = 0
        self._k = 0                       # position in the current measure-then-run cycle
        self._run = period                # evaluations of the current cycle's run
        self._times: dict[int, list[float]] = {}
        self._t0 = 0.0
        self._current = None

    @classmethod
    def from_environment(cls) -> "ThreadTuner | None":
        top = numba.config.NUMBA_NUM_THREADS
        if top <= 1 or os.environ.get("SPHKIT_THREAD_TUNING", "1") == "0":
            return None
        return cls((1, top))

    @property
    def _trials(self) -> int:
        return 2 * len(self.candidates) * self.window

    def _threads_for(self, k: int) -> int:
        """Thread count for the k-th evaluation of the current cycle: during the trials the
        candidates in blocks of two evaluations, in rounds forwards and backwards in turn
        (1, 1, 2, 2, 2, 2, 1, 1, ...), so that a load that changes steadily while they run
        weighs on every candidate alike; then the choice. Only the second evaluation of a
        block is timed: the first after a change of count pays for the change (each
        thread's share of the rows is in the other core's cache; in a one-off timing on the
        quiet machine the 2-thread steps right after a 1-thread one were no faster than
        1-thread steps, while a period with 2 threads ran 1.3x faster)."""
        c = len(self.candidates)
        if k < self._trials:
            r, j = divmod(k // 2, c)
            return self.candidates[j if r % 2 == 0 else c - 1 - j]
        return self.choice

    def start(self):
        """Before an evaluation: book the time since the previous start (that evaluation
        and the rest of its step: stage updates, checks, output), choose at the end of the
        trials, then set the thread count for this one. The rest of the step counts: on
        dam-break-2d at dx = 0.04 m the evaluation alone was 12 % faster with 2 threads,
        the whole step 33 % (a one-off timing, 2026-12-14)."""
        now = self._clock()
        if self._current is not None:
            self._book(now - self._t0)
        warm = self._count >= self.warmup
        if warm and self._k == 0:
            self._times = {c: [] for c in self.candidates}
        n = self._threads_for(self._k) if warm else self.choice
        if n != self._current:
            self._apply(n)
            self._current = n
        self._t0 = now

    def _book(self, elapsed: float):
        self._count += 1
        if self._count <= self.warmup:
            return
        k = self._k
        if k < self._trials:
            if k % 2 == 1:                          # the second of its block
                self._times[self._current].append(elapsed)
            if k == 4 * len(self.candidates) - 1 and self._others_far_slower():
                k = self._trials - 1                # the rest of the trials would be wasted
            if k == self._trials - 1:
                self._choose()
        self._k = 0 if k + 1 >= self._trials + self._run else k + 1

    def _others_far_slower(self) -> bool:
        """After one round forwards and backwards: is every trial with more threads over
        twice as slow as every trial with the fewest? (With another job on one core a
        2-thread evaluation took 2-30x a 1-thread one, depending on the spin count; the
        trials are then most of what 2 threads cost a run.)"""
        few = self._times[min(self.candidates)]
        return all(min(t) > 2.0 * max(few) for c, t in self._times.items()
                   if c != min(self.candidates))

    def _choose(self):
        med = {c: statistics.median(t) for c, t in self._times.items() if t}
        best = min(med.values())
        new = min(c for c, t in med.items() if t <= (1.0 + self.margin) * best)
        repeated = bool(self.history) and new == self.choice
        self._run = min(2 * self._run, self.max_period) if repeated else self.period
        self.choice = new
        self.history.append((self._count - 1, med))
