"""The thread tuner: it picks the faster thread count from timed trials, re-measures every
period, and the results of a run do not depend on the count it picks."""
import numba
import numpy as np
import pytest

from sphkit.scene import load_scene
from sphkit.solver import Simulation
from sphkit.threads import ThreadTuner


class FakeMachine:
    """A clock on which an evaluation with n threads takes cost[n] seconds."""

    def __init__(self, cost, switch=0.0):
        self.cost, self.now, self.threads, self.log = cost, 0.0, None, []
        self.switch = switch              # extra seconds for the evaluation after a change

    def clock(self):
        return self.now

    def apply(self, n):
        if self.threads is not None and n != self.threads:
            self.now += self.switch
        self.threads = n

    def evaluate(self, tuner):
        """One evaluation: its time is booked at the next one's start."""
        tuner.start()
        self.now += self.cost[self.threads]
        self.log.append(self.threads)


TRIALS = [1, 1, 2, 2, 2, 2, 1, 1]      # blocks of two, rounds forwards and backwards


def test_tuner_keeps_the_faster_count_and_re_measures():
    m = FakeMachine({1: 1.0, 2: 1.5})                       # a busy machine: 2 threads lose
    tuner = ThreadTuner((1, 2), period=10, window=2, warmup=1, clock=m.clock, apply=m.apply)
    for _ in range(1 + 8 + 10):
        m.evaluate(tuner)
    assert m.log == [2] + TRIALS + [1] * 10
    assert tuner.choice == 1 and tuner.history == [(8, {1: 1.0, 2: 1.5})]
    m.cost = {1: 1.0, 2: 0.6}                               # the machine became quiet
    for _ in range(8 + 10):
        m.evaluate(tuner)
    assert m.log[19:] == TRIALS + [2] * 10
    assert tuner.choice == 2


def test_only_the_second_evaluation_of_a_block_is_timed():
    """The first evaluation after a change of thread count pays for the change (here 5 s,
    e.g. each thread's rows in the other core's cache): it does not decide."""
    m = FakeMachine({1: 1.0, 2: 0.8}, switch=5.0)
    tuner = ThreadTuner((1, 2), period=5, window=2, warmup=0, clock=m.clock, apply=m.apply)
    for _ in range(9):
        m.evaluate(tuner)
    assert m.log[:8] == TRIALS
    assert [k for k, _ in tuner.history] == [7] and tuner.choice == 2
    assert tuner.history[0][1] == pytest.approx({1: 1.0, 2: 0.8})


def test_a_steady_choice_is_re_measured_less_often():
    """The period doubles while the trials repeat their choice (4, 8, then the cap 10) and
    falls back to 4 when the choice changes."""
    m = FakeMachine({1: 1.0, 2: 1.5})
    tuner = ThreadTuner((1, 2), period=4, window=1, warmup=0, max_period=10,
                        clock=m.clock, apply=m.apply)
    for _ in range(48):
        m.evaluate(tuner)
    assert [k for k, _ in tuner.history] == [3, 11, 23, 37] and tuner.choice == 1
    assert m.log[:12] == [1, 1, 2, 2] + [1] * 4 + [1, 1, 2, 2]
    m.cost = {1: 1.0, 2: 0.5}
    for _ in range(13):             # the 61st start books the 60th evaluation
        m.evaluate(tuner)
    assert [k for k, _ in tuner.history] == [3, 11, 23, 37, 51, 59] and tuner.choice == 2
    assert m.log[48:60] == [1, 1, 2, 2] + [2] * 4 + [1, 1, 2, 2]


def test_more_threads_must_win_by_the_margin():
    """5 % faster is within the scheduler's luck on a busy machine: 1 thread stays; 20 %
    faster is not."""
    for cost, choice in (({1: 1.0, 2: 0.95}, 1), ({1: 1.0, 2: 0.8}, 2)):
        m = FakeMachine(cost)
        tuner = ThreadTuner((1, 2), period=5, window=2, warmup=0, clock=m.clock, apply=m.apply)
        for _ in range(9):          # an evaluation's time is booked at the next start
            m.evaluate(tuner)
        assert len(tuner.history) == 1 and tuner.choice == choice, cost


def test_trials_end_early_when_more_threads_are_far_slower():
    m = FakeMachine({1: 1.0, 2: 3.0})                      # another job holds one core
    tuner = ThreadTuner((1, 2), period=10, window=6, warmup=0, clock=m.clock, apply=m.apply)
    for _ in range(8 + 10 + 8):
        m.evaluate(tuner)
    assert m.log == TRIALS + [1] * 10 + TRIALS
    assert tuner.history[0] == (7, {1: 1.0, 2: 3.0}) and tuner.choice == 1


def test_median_ignores_one_slow_evaluation():
    m = FakeMachine({1: 1.0, 2: 0.8})
    tuner = ThreadTuner((1, 2), period=5, window=3, warmup=0, clock=m.clock, apply=m.apply)
    for k in range(13):
        if k == 8:              # e.g. a neighbour-list rebuild in the timed evaluation k = 7
            m.now += 10.0
        m.evaluate(tuner)
    assert len(tuner.history) == 1 and tuner.choice == 2


def test_a_load_rising_during_the_trials_does_not_decide():
    """2 threads take 0.9 s, 1 thread 1.0 s, while another job's load makes every
    evaluation 0.3 s slower than the one before. With all the 1-thread trials first or
    simply alternating blocks (1, 1, 2, 2, 1, 1, 2, 2) the 2-thread trials come later and
    lose; in rounds forwards and backwards they win."""
    m = FakeMachine({})
    tuner = ThreadTuner((1, 2), period=5, window=3, warmup=0, clock=m.clock, apply=m.apply)
    for k in range(13):
        m.cost = {1: 1.0 + 0.3 * k, 2: 0.9 + 0.3 * k}      # the rising load
        m.evaluate(tuner)
    assert m.log[:12] == TRIALS + [1, 1, 2, 2]
    assert len(tuner.history) == 1 and tuner.choice == 2


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
def test_results_do_not_depend_on_the_thread_count():
    """Switching the count every other evaluation (the trials' blocks of two, period 1)
    gives the same bits as one thread."""
    sets = ["numerics.dx=0.08", "numerics.integrator=pec"]
    runs = []
    for tuner in (ThreadTuner((1, 2), period=1, window=1, warmup=0), None):
        sim = Simulation(load_scene("dam-break-2d", sets))
        sim.threads = tuner
        if tuner is None:
            numba.set_num_threads(1)
        for _ in range(60):
            sim.step()
        runs.append((sim.F.x.copy(), sim.F.v.copy(), sim.F.rho.copy()))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)


def test_two_identical_runs_in_one_process_agree_to_the_bit():
    """The second of two identical simulations in one process ends in the same bits as
    the first (flushing-2d, 300 steps: held grains, erosion, outlet, walls). They used to
    differ by 3e-16: a per-particle loop compiled with fast-math rounded differently in
    its vector body and its scalar fallback, and which one ran depended on where the
    arrays lay in memory (sphkit/loops/fused.py, JIT_MAP)."""
    runs = []
    for _ in range(2):
        sim = Simulation(load_scene("flushing-2d"))
        for _ in range(300):
            sim.step()
        runs.append((sim.F.x.copy(), sim.F.v.copy(), sim.F.p.copy()))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)

