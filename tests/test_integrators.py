"""The time integrators: order of accuracy in dt, and the one-evaluation scheme ("pec")
against the two-evaluation symplectic scheme it shortens, including resume.

The order test runs a Taylor-Green vortex (20 x 20 particles, periodic, smooth) to
t = 0.1 s at fixed resolution with CFL numbers 0.2 and 0.1 and compares the velocities
with a CFL 0.025 symplectic run: halving dt divides the error by about 2^p."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphkit.io import open_run, read_checkpoint
from sphkit.runner import Runner
from sphkit.scene import load_scene
from sphkit.solver import Simulation

T_ORDER = 0.1


def _taylor_green(integrator, cfl):
    scene = load_scene("taylor-green-2d", ["numerics.dx=0.05", f"numerics.integrator={integrator}",
                                           f"numerics.cfl={cfl}"])
    sim = Simulation(scene)
    while sim.t < T_ORDER - 1e-14:
        sim.step(T_ORDER - sim.t)
    return sim


@pytest.fixture(scope="module")
def reference_velocity():
    sim = _taylor_green("symplectic", 0.025)
    return sim.F.v[: sim.n_fluid].copy()


@pytest.mark.parametrize("integrator, order", [("euler", 1), ("symplectic", 2), ("pec", 2),
                                               ("verlet", 2)])
def test_order_of_accuracy_in_dt(reference_velocity, integrator, order):
    errors = []
    for cfl in (0.2, 0.1):
        sim = _taylor_green(integrator, cfl)
        errors.append(np.abs(sim.F.v[: sim.n_fluid] - reference_velocity).max())
    ratio = errors[0] / errors[1]
    # measured: euler 2.5, symplectic 3.9, pec 4.0, verlet 4.1 (2^p = 2, 4, 4, 4)
    assert 0.75 * 2**order < ratio < 1.35 * 2**order, (errors, ratio)


def test_pec_evaluates_once_per_step():
    sim = _taylor_green("pec", 0.2)
    assert sim.diag.evaluations == sim.step_count + 1     # + the first step's own rates


def test_pec_follows_symplectic_on_the_dam_break():
    """Same steps, half the evaluations, the same flow to within a small fraction of its
    scale (the dam-break surge front and kinetic energy at t = 0.3 s, dx = 0.05 m)."""
    out = {}
    for integrator in ("symplectic", "pec"):
        sim = Simulation(load_scene("dam-break-2d", ["numerics.dx=0.05",
                                                     f"numerics.integrator={integrator}"]))
        while sim.t < 0.3 - 1e-12:
            sim.step(0.3 - sim.t)
        sim.check()
        out[integrator] = (sim.F.x[: sim.n_fluid, 0].max(), sim.kinetic_energy(), sim.diag.evaluations)
    (front_s, ke_s, ev_s), (front_p, ke_p, ev_p) = out["symplectic"], out["pec"]
    assert abs(front_p - front_s) < 0.02 * front_s
    assert abs(ke_p - ke_s) < 0.02 * ke_s
    assert ev_p < 0.55 * ev_s


def test_pec_resume_repeats_the_uninterrupted_run(tmp_path):
    """The predictor's rates are part of the state: they go into the checkpoint, so a
    resumed run is bit-identical to an uninterrupted one."""
    sets = ["numerics.dx=0.1", "numerics.t_end=0.02", "output.dt=0.01", "numerics.integrator=pec"]
    scene = load_scene("dam-break-2d", sets)
    Runner(scene, tmp_path / "split", t_end=0.01).run()
    Runner(scene, tmp_path / "split", resume=True).run()
    Runner(scene, tmp_path / "whole").run()
    a, sa = read_checkpoint(tmp_path / "split" / "checkpoint.h5")
    b, sb = read_checkpoint(tmp_path / "whole" / "checkpoint.h5")
    assert sa["step"] == sb["step"]
    for name in ("x", "v", "rho", "rate_dv", "rate_drho"):
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    with open_run(tmp_path / "whole") as run:
        assert run.attrs["evaluations"] == run.attrs["steps"] + 1


class _Decay:
    """A stand-in simulation whose only rate is dv/dt = -lambda v, stepped with a fixed dt:
    the integrators' decay range (``diffusion_range``) on the real step code."""

    def __init__(self, z):
        from sphkit.fields import allocate
        self.F, self.R = allocate(set(), 1, 1)
        self.F.v[0, 0] = 1.0
        self.n_fluid, self.lam, self.dt = 1, z, 1.0
        self.rates_current = False
        self.diag = type("Diag", (), {"dt_limit": ""})()

    def evaluate(self):
        self.R.dv[:] = -self.lam * self.F.v
        self.rates_current = True

    def time_step(self):
        return self.dt

    def wrap_positions(self):
        pass

    def after_velocity_update(self, tau, shift):
        pass


@pytest.mark.parametrize("name, options", [("euler", {}), ("symplectic", {}), ("pec", {}),
                                           ("verlet", {}), ("verlet", {"verlet_steps": 1}),
                                           ("verlet", {"verlet_steps": 2}),
                                           ("verlet", {"verlet_steps": 7})])
def test_decay_range(name, options):
    from sphkit.integrators import INTEGRATORS
    k = INTEGRATORS[name](**options).diffusion_range
    for z, decays in ((0.95 * k, True), (1.05 * k, False)):
        integrator = INTEGRATORS[name](**options)       # one per simulation (Verlet has state)
        sim = _Decay(z)
        for _ in range(280):                            # a multiple of 1, 2, 7 and 40 steps
            integrator.step(sim, np.inf)
        assert (abs(sim.F.v[0, 0]) < 1.0) == decays, (name, z, sim.F.v[0, 0])


def test_verlet_decay_range_is_its_cycle_amplification():
    """The closed form of the cycle factor against the recurrence it solves (NumPy twin),
    and the decay range as the edge of |factor| < 1."""
    from sphkit.integrators.verlet import amplification, decay_range
    for steps in (1, 2, 3, 10, 40, 41):
        for z in (1e-3, 0.05, 0.3, 1.2):
            prev, y = 1.0, 1.0 - z                     # the correction, then leapfrog
            for _ in range(steps - 1):
                prev, y = y, prev - 2 * z * y
            assert amplification(z, steps) == pytest.approx(y, rel=1e-9, abs=1e-12)
        k = decay_range(steps)
        assert abs(amplification(0.999 * k, steps)) < 1.0 < abs(amplification(1.001 * k, steps))
        zs = np.linspace(1e-4, k * 0.999, 500)
        assert all(abs(amplification(z, steps)) < 1.0 for z in zs)
    assert decay_range(1) == pytest.approx(2.0) and decay_range(2) == pytest.approx(1.0)


class _Spring(_Decay):
    """A unit harmonic oscillator x'' = -x from x = 1, v = 0, stepped with a fixed dt."""

    def __init__(self, dt):
        super().__init__(0.0)
        self.F.x[0, 0], self.F.v[0, 0], self.dt = 1.0, 0.0, dt

    def evaluate(self):
        self.R.dv[:] = -self.F.x
        self.rates_current = True


def _spring_error(integrator, dt, t_end=2.0):
    sim = _Spring(dt)
    for _ in range(round(t_end / dt)):
        integrator.step(sim, np.inf)
    return max(abs(sim.F.x[0, 0] - np.cos(t_end)), abs(sim.F.v[0, 0] + np.sin(t_end)))


@pytest.mark.parametrize("steps, order", [(10**9, 2), (40, 2), (2, 2), (41, 1), (5, 1), (1, 1)])
def test_verlet_order_on_a_harmonic_oscillator(steps, order):
    """Halving dt divides the error by about 2^p. Second order without corrections (only
    the first step is one) and with corrections every even number of steps; first order
    with an odd number: a correction's O(dt^2) velocity error is carried by one of the
    two interleaved leapfrog sequences, which the next correction discards if it restarts
    from the other one. Measured ratios (dt = 0.01 / 0.005): 4.0, 3.96, 4.0 / 2.05, 1.99,
    2.0; the first-order error is ~1/N of forward Euler's."""
    from sphkit.integrators import Verlet
    e1, e2 = (_spring_error(Verlet(verlet_steps=steps), dt) for dt in (0.01, 0.005))
    ratio = e1 / e2
    assert 0.85 * 2**order < ratio < 1.15 * 2**order, (e1, e2, ratio)


class _VaryingSpring(_Spring):
    """The oscillator with a step that varies smoothly, as the adaptive one does."""

    def __init__(self, dt):
        super().__init__(dt)
        self.t = 0.0

    def time_step(self):
        return self.dt * (1.0 + 0.5 * np.sin(3.0 * self.t))


def test_verlet_stays_second_order_with_a_varying_step():
    """v^{n+1} = v^{n-1} + (dt_{n-1} + dt_n) a^n keeps the leapfrog second order when the
    step varies smoothly (no corrections after the first step; compared at the time
    reached, so that no step is clipped). With 2 dt_n instead each step errs by
    (dt_n - dt_{n-1}) a: measured ratio 2.0 and a 40x larger error; this form 4.0."""
    from sphkit.integrators import Verlet
    errors = []
    for dt in (0.01, 0.005):
        integrator, sim = Verlet(verlet_steps=10**9), _VaryingSpring(dt)
        while sim.t < 2.0:
            sim.t += integrator.step(sim, np.inf)
        errors.append(max(abs(sim.F.x[0, 0] - np.cos(sim.t)), abs(sim.F.v[0, 0] + np.sin(sim.t))))
    assert 0.85 * 4 < errors[0] / errors[1] < 1.15 * 4, errors


class _Bed(_Decay):
    """Two rows under a unit acceleration (and unit density rate); row 1 is held (at rest,
    rates zeroed, as a bed grain) during the steps in ``held_steps``."""

    def __init__(self, held_steps, dt=0.1):
        from sphkit.fields import allocate
        self.F, self.R = allocate(set(), 2, 1)
        self.F.rho[:] = 1.0
        self.n_fluid, self.dt, self.held_steps, self.k = 2, dt, held_steps, 0
        self.held = np.zeros(2, dtype=bool)
        self.rates_current = False
        self.diag = type("Diag", (), {"dt_limit": ""})()

    def held_masks(self):     # as the bed's: the state the last evaluation classified
        return self.held.copy(), np.zeros(2, dtype=bool)

    def evaluate(self):
        self.R.dv[:], self.R.drho[:] = 1.0, 1.0
        self.held = np.array([False, self.k in self.held_steps])
        if self.held[1]:
            self.F.v[1] = 0.0                        # deposited: at rest, no rates
            self.R.dv[1], self.R.drho[1] = 0.0, 0.0

    def step(self, integrator):
        integrator.step(self, np.inf)
        self.k += 1


def test_verlet_held_rows_stay_at_rest_and_released_rows_start_with_euler():
    """A held row keeps its velocity (0), position and density through the Verlet steps
    (not the state of the step before), and a released one takes v = dt a on its first
    step (not 2 dt a); under a constant acceleration both forms are then exact, as for the
    free row."""
    from sphkit.integrators import Verlet
    integrator, sim = Verlet(verlet_steps=10**9), _Bed(held_steps=range(5, 10))
    dt = sim.dt
    for _ in range(5):
        sim.step(integrator)
    sim.step(integrator)                              # step 5: row 1 deposited
    x_held, rho_held = sim.F.x[1, 0], sim.F.rho[1]
    for _ in range(4):
        sim.step(integrator)
        assert (sim.F.v[1, 0], sim.F.x[1, 0], sim.F.rho[1]) == (0.0, x_held, rho_held)
    for k in range(1, 4):                             # released at step 10
        sim.step(integrator)
        assert sim.F.v[1, 0] == pytest.approx(k * dt, rel=1e-12)
        assert sim.F.x[1, 0] == pytest.approx(x_held + 0.5 * (k * dt) ** 2, rel=1e-12)
        assert sim.F.rho[1] == pytest.approx(rho_held + k * dt, rel=1e-12)
    assert sim.F.v[0, 0] == pytest.approx(13 * dt, rel=1e-12)
    assert sim.F.x[0, 0] == pytest.approx(0.5 * (13 * dt) ** 2, rel=1e-12)


VERLET = ["numerics.dx=0.1", "numerics.t_end=0.02", "output.dt=0.01", "numerics.integrator=verlet",
          "numerics.verlet_steps=7"]


def test_verlet_resume_repeats_the_uninterrupted_run(tmp_path):
    """Verlet's state (v, rho of the step before, steps since the correction) goes into the
    checkpoint: a run stopped mid-cycle and resumed is bit-identical to an uninterrupted
    one (the resume path of a killed run, tests/test_runner.py)."""
    scene = load_scene("dam-break-2d", VERLET)
    Runner(scene, tmp_path / "split", t_end=0.01).run()
    middle, _ = read_checkpoint(tmp_path / "split" / "checkpoint.h5")
    assert middle["integrator_since_correction"][0] != 0       # stopped mid-cycle
    Runner(scene, tmp_path / "split", resume=True).run()
    Runner(scene, tmp_path / "whole").run()
    a, sa = read_checkpoint(tmp_path / "split" / "checkpoint.h5")
    b, sb = read_checkpoint(tmp_path / "whole" / "checkpoint.h5")
    assert sa["step"] == sb["step"]
    for name in ("x", "v", "rho", "integrator_v_prev", "integrator_rho_prev",
                 "integrator_since_correction", "integrator_dt_prev"):
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    with open_run(tmp_path / "whole") as run:
        assert run.attrs["evaluations"] == run.attrs["steps"]


def test_verlet_state_is_needed_to_resume():
    """The control: a state without Verlet's arrays resumes with a correction, another run."""
    scene = load_scene("dam-break-2d", VERLET)
    whole, part = Simulation(scene), Simulation(scene)
    for _ in range(12):
        whole.step()
        part.step()
    arrays, clock = part.state()
    for keep in (True, False):
        sim = Simulation(scene)
        sim.load_state(arrays if keep else {k: a for k, a in arrays.items()
                                            if not k.startswith("integrator_")}, clock)
        for _ in range(5):
            sim.step()
        if keep:
            continue_whole = [whole.step() for _ in range(5)]
            assert sim.step_count == whole.step_count and continue_whole
            np.testing.assert_array_equal(sim.F.v, whole.F.v)
        else:
            assert not np.array_equal(sim.F.v, whole.F.v)


def test_verlet_restore_good_takes_back_its_state():
    sim = Simulation(load_scene("dam-break-2d", VERLET))
    for _ in range(3):
        sim.step()
    sim.save_good()
    before = {k: a.copy() for k, a in sim.integrator.state(sim).items()}
    for _ in range(2):
        sim.step()
    sim.restore_good()
    after = sim.integrator.state(sim)
    assert before.keys() == after.keys()
    for k in before:
        np.testing.assert_array_equal(before[k], after[k], err_msg=k)


def test_verlet_follows_symplectic_on_the_dam_break():
    """The same steps (the CFL limit rules), one evaluation each, the same flow to within a
    small fraction of its scale (surge front and kinetic energy at t = 0.3 s, dx = 0.05 m;
    measured: front 1.713278 m against 1.713281 m, KE 4639.0 J/m against 4638.9 J/m)."""
    out = {}
    for integrator in ("symplectic", "verlet"):
        sim = Simulation(load_scene("dam-break-2d", ["numerics.dx=0.05",
                                                     f"numerics.integrator={integrator}"]))
        while sim.t < 0.3 - 1e-12:
            sim.step(0.3 - sim.t)
        sim.check()
        out[integrator] = (sim.F.x[: sim.n_fluid, 0].max(), sim.kinetic_energy(), sim.step_count,
                           sim.diag.evaluations)
    (front_s, ke_s, n_s, _), (front_v, ke_v, n_v, ev_v) = out["symplectic"], out["verlet"]
    assert abs(front_v - front_s) < 0.02 * front_s
    assert abs(ke_v - ke_s) < 0.02 * ke_s
    assert abs(n_v - n_s) <= 0.02 * n_s and ev_v == n_v


def test_verlet_with_the_implicit_viscous_update():
    """Couette flow with the implicit viscosity (tau = 2 dt, dt at a correction) reaches the
    linear profile as the symplectic scheme does (tests/test_implicit.py)."""
    from sphkit.scene import scene_from_dict
    from sphkit.validation import poiseuille as pc
    raw = pc.scene_dict("couette", 20)
    raw["phases"]["water"]["viscous_update"] = "implicit"
    raw["numerics"]["integrator"] = "verlet"
    sim = Simulation(scene_from_dict(raw))
    while sim.t < 0.5 * (1 - 1e-12):
        sim.step(0.5 - sim.t)
        sim.check()
    sim.t = 0.5
    assert pc.profile_errors(sim, "couette")["linf"] < 0.002
    assert sim.diag.dominant_limit == "cfl"


# ---- the stage loops against NumPy twins -------------------------------------------------
def _twin_update(kind, n, dt, dt2, S, R, start):
    """NumPy: the update of rows [0, n) of S = (x, v, rho, e) as the loops' docstrings say."""
    x, v, rho, e = (a.copy() for a in S)
    dv, drho, de, xsph = R
    s = xsph[:n] if len(xsph) else 0.0
    x0, v0, rho0, e0 = (a.copy() for a in start)
    sl = slice(0, n)
    fields = [(rho, rho0, drho)] + ([(e, e0, de)] if len(e) else [])
    if kind == "half":
        x0[sl], v0[sl] = x[sl], v[sl]
        x[sl] += 0.5 * dt * (v[sl] + s)
        v[sl] += 0.5 * dt * dv[sl]
        for a, a0, da in fields:
            a0[sl] = a[sl]
            a[sl] += 0.5 * dt * da[sl]
    elif kind == "full":
        v[sl] = v0[sl] + dt * dv[sl]
        x[sl] = x0[sl] + dt * (0.5 * (v0[sl] + v[sl]) + s)
        for a, a0, da in fields:
            a[sl] = a0[sl] + dt * da[sl]
    elif kind == "euler":
        v[sl] += dt * dv[sl]
        x[sl] += dt * (v[sl] + s)
        for a, _, da in fields:
            a[sl] += dt * da[sl]
    else:                                     # verlet: start = (unused, v1, rho1, e1)
        vn = v[sl].copy()
        x[sl] += dt * (vn + s) + 0.5 * dt * dt * dv[sl]
        v[sl] = v0[sl] + dt2 * dv[sl]
        v0[sl] = vn
        for a, a0, da in fields:
            an = a[sl].copy()
            a[sl] = a0[sl] + dt2 * da[sl]
            a0[sl] = an
    return (x, v, rho, e), (x0, v0, rho0, e0)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 3), st.integers(0, 7), st.booleans(), st.booleans(),
       st.sampled_from(["half", "full", "euler", "verlet"]), st.integers(0, 2**31))
def test_stage_loops_match_their_numpy_twins(dim, n, energy, xsph, kind, seed):
    from sphkit.integrators.verlet import verlet_update
    from sphkit.loops import steps
    rng = np.random.default_rng(seed)
    rows = n + 2                                # rows beyond n are left alone
    S = [rng.normal(size=(rows, dim)), rng.normal(size=(rows, dim)), rng.normal(size=rows),
         rng.normal(size=rows if energy else 0)]
    R = [rng.normal(size=(rows, dim)), rng.normal(size=rows), rng.normal(size=rows if energy else 0),
         rng.normal(size=(rows, dim)) if xsph else np.zeros((0, dim))]
    start = [rng.normal(size=a.shape) for a in S]
    dt, dt2 = 0.1 * rng.random() + 1e-3, 0.2 * rng.random() + 1e-3
    want, want_start = _twin_update(kind, n, dt, dt2, S, R, start)
    got, got_start = [a.copy() for a in S], [a.copy() for a in start]
    if kind == "verlet":
        verlet_update(n, dt, dt2, *got, *R, *got_start[1:])
    else:
        {"half": steps.half_step, "full": steps.full_step, "euler": steps.euler_step}[kind](
            n, dt, *got, *R, *got_start)
    for a, b in zip(got + got_start, list(want) + list(want_start)):
        np.testing.assert_array_equal(a, b)


def test_a_schemes_own_scene_keys():
    """numerics.verlet_steps comes from the registry entry (Integrator.options): read for
    verlet, checked, and refused with another scheme."""
    from sphkit.integrators import INTEGRATORS
    from sphkit.scene import SceneError
    scene = load_scene("dam-break-2d", ["numerics.integrator=verlet", "numerics.verlet_steps=8"])
    assert dict(scene.integrator_options) == {"verlet_steps": 8}
    assert INTEGRATORS["verlet"].from_scene(scene).verlet_steps == 8
    assert dict(load_scene("dam-break-2d", ["numerics.integrator=verlet"]).integrator_options) == \
        {"verlet_steps": 40}
    with pytest.raises(SceneError, match=r"numerics\.verlet_steps.*integer > 0"):
        load_scene("dam-break-2d", ["numerics.integrator=verlet", "numerics.verlet_steps=0"])
    with pytest.raises(SceneError, match=r"numerics\.verlet_steps.*'pec'.*'verlet'"):
        load_scene("dam-break-2d", ["numerics.verlet_steps=8"])
