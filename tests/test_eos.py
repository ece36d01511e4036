"""Tests for sphkit.eos: round trips, numba/NumPy agreement, thermodynamic sound speed,
the numbers quoted by Manenti et al., and validation messages."""
from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphkit.eos import (
    EOS_TYPES,
    JWL,
    EquationOfState,
    IdealGas,
    LinearWeaklyCompressible,
    MieGruneisen,
    StiffenedGas,
    Tait,
    eos_from_dict,
)

N_STATES = 8


# --------------------------------------------------------------------------------------
# strategies: a law with physical parameters and N_STATES physical states (rho, e)
# --------------------------------------------------------------------------------------

def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda x: 10.0**x)


def states(draw, lo: float, hi: float, log: bool = False) -> np.ndarray:
    elem = log_uniform(lo, hi) if log else st.floats(lo, hi)
    return np.array(draw(st.lists(elem, min_size=N_STATES, max_size=N_STATES)))


@st.composite
def linear_case(draw):
    eos = LinearWeaklyCompressible(
        rho0=draw(log_uniform(1.0, 1e4)),
        eps=draw(log_uniform(1e3, 1e10)),
        p0=draw(st.floats(-1e5, 1e6)),
    )
    rho = eos.rho0 * (1.0 + states(draw, -0.5, 0.5))
    return eos, rho, np.zeros(N_STATES)


@st.composite
def tait_case(draw):
    eos = Tait(
        rho0=draw(log_uniform(1.0, 1e4)),
        c0=draw(log_uniform(10.0, 2000.0)),
        gamma=draw(st.floats(1.0, 10.0)),
        p0=draw(st.floats(0.0, 1e5)),
    )
    rho = eos.rho0 * states(draw, 0.7, 1.3)
    return eos, rho, np.zeros(N_STATES)


@st.composite
def ideal_gas_case(draw):
    eos = IdealGas(
        gamma=draw(st.floats(1.01, 3.0)),
        rho0=draw(log_uniform(1e-3, 2e3)),
        e0=draw(log_uniform(1e3, 1e8)),
    )
    return eos, states(draw, 1e-3, 1e4, log=True), states(draw, 1e2, 1e8, log=True)


@st.composite
def stiffened_gas_case(draw):
    gamma = draw(st.floats(1.1, 7.0))
    p_inf = draw(st.one_of(st.just(0.0), log_uniform(1e5, 2e9)))
    rho0 = draw(log_uniform(1.0, 2000.0))
    e0 = p_inf / rho0 * (1.0 + draw(st.floats(0.01, 1.0))) + draw(log_uniform(1e3, 1e7))
    eos = StiffenedGas(gamma=gamma, p_inf=p_inf, rho0=rho0, e0=e0)
    rho = rho0 * states(draw, 0.5, 2.0)
    # pressures from just above -0.9 p_inf (tension) to 10 GPa, so that c^2 > 0
    p = -0.9 * p_inf + states(draw, 1e3, 1e10, log=True)
    e = (p + gamma * p_inf) / ((gamma - 1.0) * rho)
    return eos, rho, e


@st.composite
def jwl_case(draw):
    eos = JWL(
        rho0=draw(st.floats(1000.0, 1900.0)),
        A=draw(log_uniform(1e11, 1e12)),
        B=draw(log_uniform(1e9, 1e10)),
        R1=draw(st.floats(3.5, 5.0)),
        R2=draw(st.floats(0.8, 1.5)),
        omega=draw(st.floats(0.2, 0.4)),
        e0=draw(log_uniform(1e6, 1e7)),
    )
    rho = eos.rho0 * states(draw, 0.05, 2.5)
    return eos, rho, states(draw, 1e4, 1e7, log=True)


@st.composite
def mie_gruneisen_case(draw):
    eos = MieGruneisen(
        rho0=draw(log_uniform(500.0, 2e4)),
        c0=draw(log_uniform(100.0, 6000.0)),
        s=draw(st.floats(1.0, 2.2)),
        gamma0=draw(st.floats(0.0, 1.0)),
        e0=draw(log_uniform(1e2, 1e6)),
    )
    # compression mu = rho/rho0 - 1 away from the branch point mu = 0 (where the law is
    # only C1, so central differences across it are first order)
    mu = st.one_of(st.floats(-0.3, -1e-3), st.floats(1e-3, 0.6))
    mu = np.array(draw(st.lists(mu, min_size=N_STATES, max_size=N_STATES)))
    return eos, eos.rho0 * (1.0 + mu), states(draw, 1e2, 1e6, log=True)


CASES = {
    "linear": linear_case(),
    "tait": tait_case(),
    "ideal-gas": ideal_gas_case(),
    "stiffened-gas": stiffened_gas_case(),
    "jwl": jwl_case(),
    "mie-gruneisen": mie_gruneisen_case(),
}
LAWS = list(CASES)


def body_map(body, x: np.ndarray, e: np.ndarray, params: tuple) -> np.ndarray:
    return np.array([body(float(xi), float(ei), params) for xi, ei in zip(x, e)])


# --------------------------------------------------------------------------------------
# properties
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("law", LAWS)
@settings(deadline=None, max_examples=60)
@given(data=st.data())
def test_round_trip_density_of_pressure(law, data):
    eos, rho, e = data.draw(CASES[law])
    p = eos.pressure(rho, e)
    np.testing.assert_allclose(eos.density(p, e), rho, rtol=1e-10, atol=0)
    params = eos.params()
    back = body_map(eos.density_body, body_map(eos.pressure_body, rho, e, params), e, params)
    np.testing.assert_allclose(back, rho, rtol=1e-10, atol=0)


@pytest.mark.parametrize("law", LAWS)
@settings(deadline=None, max_examples=60)
@given(data=st.data())
def test_numba_bodies_equal_numpy_twins(law, data):
    eos, rho, e = data.draw(CASES[law])
    params = eos.params()
    p = eos.pressure(rho, e)
    np.testing.assert_allclose(body_map(eos.pressure_body, rho, e, params), p, rtol=1e-12)
    np.testing.assert_allclose(
        body_map(eos.sound_speed_body, rho, e, params), eos.sound_speed(rho, e), rtol=1e-12
    )
    np.testing.assert_allclose(
        body_map(eos.density_body, p, e, params), eos.density(p, e), rtol=1e-12
    )


@pytest.mark.parametrize("law", LAWS)
@settings(deadline=None, max_examples=60)
@given(data=st.data())
def test_sound_speed_is_thermodynamic_derivative(law, data):
    """c^2 = (dp/drho)_e + p/rho^2 (dp/de)_rho by central differences (second term
    absent for barotropic laws)."""
    eos, rho, e = data.draw(CASES[law])
    h = 1e-5
    dp_drho = (eos.pressure(rho * (1 + h), e) - eos.pressure(rho * (1 - h), e)) / (2 * h * rho)
    c2 = dp_drho
    if eos.needs_energy:
        dp_de = (eos.pressure(rho, e * (1 + h)) - eos.pressure(rho, e * (1 - h))) / (2 * h * e)
        c2 = c2 + eos.pressure(rho, e) / rho**2 * dp_de
    assert np.all(c2 > 0)
    np.testing.assert_allclose(eos.sound_speed(rho, e), np.sqrt(c2), rtol=1e-6)


@pytest.mark.parametrize("law", LAWS)
@settings(deadline=None, max_examples=30)
@given(data=st.data())
def test_params_layout_and_reference_sound_speed(law, data):
    eos, _, _ = data.draw(CASES[law])
    params = eos.params()
    assert len(params) == len(type(eos).param_names)
    assert all(type(x) is float for x in params)
    e0 = getattr(eos, "e0", 0.0)
    assert eos.reference_sound_speed() == pytest.approx(
        eos.sound_speed_body(eos.rho0, e0, params), rel=1e-12
    )


def test_params_length_fixed_per_class():
    assert {len(LinearWeaklyCompressible(rho0=1.0, eps=2.0).params()),
            len(LinearWeaklyCompressible(rho0=1.0, eps=2.0, p0=3.0).params())} == {3}
    assert len(Tait(rho0=1000, c0=30).params()) == len(Tait(rho0=1, c0=3, gamma=2, p0=5).params())


def test_bodies_callable_from_jitted_loop():
    """The plan's generated loops call the bodies from nopython code with a float tuple."""

    @numba.njit
    def apply(body, rho, e, params):
        out = np.empty_like(rho)
        for i in range(rho.shape[0]):
            out[i] = body(rho[i], e[i], params)
        return out

    laws = [
        LinearWeaklyCompressible(rho0=1000.0, eps=1e6),
        Tait(rho0=1000.0, c0=30.0),
        IdealGas(rho0=1630.0, e0=4.29e6),
        StiffenedGas(gamma=4.4, p_inf=6e8, rho0=1000.0, e0=7.8e5),
        JWL.tnt_liu2003(),
        MieGruneisen.water(),
    ]
    for eos in laws:
        rho = eos.rho0 * np.linspace(0.9, 1.1, 5)
        e = np.full(5, getattr(eos, "e0", 0.0))
        np.testing.assert_allclose(
            apply(eos.pressure_body, rho, e, eos.params()), eos.pressure(rho, e), rtol=1e-12
        )


# --------------------------------------------------------------------------------------
# the paper's numbers (Manenti et al.) and literature constants
# --------------------------------------------------------------------------------------

def test_linear_water_sound_speed():
    eos = LinearWeaklyCompressible(rho0=1000.0, eps=1.0e6)
    assert round(eos.reference_sound_speed(), 2) == 31.62
    assert float(eos.sound_speed(1200.0)) == pytest.approx(31.6227766, rel=1e-9)
    assert float(eos.pressure(1001.0)) == pytest.approx(1000.0, rel=1e-12)


def test_linear_from_sound_speed():
    eos = LinearWeaklyCompressible.from_sound_speed(rho0=1000.0, c0=40.0, p0=1e5)
    assert eos == LinearWeaklyCompressible(rho0=1000.0, eps=1.6e6, p0=1e5)
    assert eos.reference_sound_speed() == pytest.approx(40.0, rel=1e-14)


def test_ideal_gas_detonated_tnt():
    eos = IdealGas(gamma=1.4, rho0=1630.0, e0=4.29e6)
    p0 = float(eos.pressure(eos.rho0, eos.e0))
    assert f"{p0:.4g}" == "2.797e+09"
    c0 = eos.reference_sound_speed()
    assert c0 == pytest.approx(1550.0, rel=1e-3)
    u = 2.0 * c0 / (eos.gamma - 1.0)
    assert f"{u:.3g}" == "7.75e+03"
    assert eos.vacuum_front_speed() == pytest.approx(u, rel=1e-14)


def test_jwl_tnt_constants():
    eos = JWL.tnt_liu2003()
    assert (eos.rho0, eos.A, eos.B, eos.R1, eos.R2, eos.omega) == (
        1630.0, 3.712e11, 3.231e9, 4.15, 0.95, 0.30)
    assert eos.rho0 * eos.e0 == pytest.approx(7.0e9, rel=1e-14)
    # p at rest: the three terms of the law evaluated by hand
    a = 3.712e11 * (1 - 0.3 / 4.15) * math.exp(-4.15)
    b = 3.231e9 * (1 - 0.3 / 0.95) * math.exp(-0.95)
    assert float(eos.pressure(1630.0, eos.e0)) == pytest.approx(a + b + 0.3 * 7.0e9, rel=1e-13)


def test_tait_reference_values():
    eos = Tait(rho0=1000.0, c0=30.0, gamma=7.0, p0=1e5)
    assert eos.B == pytest.approx(1000.0 * 900.0 / 7.0)
    assert float(eos.pressure(1000.0)) == pytest.approx(1e5, rel=1e-15)
    assert eos.reference_sound_speed() == pytest.approx(30.0, rel=1e-15)
    flat = Tait(rho0=1000.0, c0=30.0, gamma=1.0)
    np.testing.assert_allclose(flat.sound_speed([800.0, 1200.0]), 30.0, rtol=1e-14)


def test_tait_small_deviation_precision():
    """WCSPH works at |rho/rho0 - 1| ~ 1e-3..1e-8: p - p0 keeps full relative precision."""
    eos = Tait(rho0=1000.0, c0=30.0, gamma=7.0, p0=0.0)
    for d in (1e-4, 1e-6, 1e-8, -1e-8):
        exact = eos.B * (7 * d + 21 * d**2 + 35 * d**3 + 35 * d**4)
        rho = 1000.0 + 1000.0 * d
        d_repr = (rho - 1000.0) / 1000.0  # the deviation actually represented by rho
        exact *= d_repr / d
        assert float(eos.pressure(rho)) == pytest.approx(exact, rel=1e-12)
        assert eos.pressure_body(rho, 0.0, eos.params()) == pytest.approx(exact, rel=1e-12)
        p, c = eos.state_body(rho, 0.0, np.asarray(eos.params()))   # the gamma = 7 products
        assert p == pytest.approx(exact, rel=1e-12)
        assert c == pytest.approx(30.0 * (1.0 + d_repr) ** 3, rel=1e-14)


def test_stiffened_gas_reduces_to_ideal_gas():
    sg = StiffenedGas(gamma=1.4, p_inf=0.0, rho0=1.2, e0=2.1e5)
    ig = IdealGas(gamma=1.4, rho0=1.2, e0=2.1e5)
    rho = np.array([0.5, 1.2, 3.0])
    e = np.array([1e5, 2e5, 3e5])
    np.testing.assert_allclose(sg.pressure(rho, e), ig.pressure(rho, e), rtol=1e-14)
    np.testing.assert_allclose(sg.sound_speed(rho, e), ig.sound_speed(rho, e), rtol=1e-14)


def test_stiffened_gas_water():
    eos = StiffenedGas(gamma=4.4, p_inf=6e8, rho0=1000.0, e0=(1e5 + 4.4 * 6e8) / (3.4 * 1000))
    assert float(eos.pressure(1000.0, eos.e0)) == pytest.approx(1e5, rel=1e-9)
    assert eos.reference_sound_speed() == pytest.approx(math.sqrt(4.4 * (1e5 + 6e8) / 1000))


# --------------------------------------------------------------------------------------
# edge behaviour
# --------------------------------------------------------------------------------------

def test_ideal_gas_negative_energy_clamped():
    eos = IdealGas(rho0=1.0, e0=1e5)
    assert float(eos.pressure(1.0, -5.0)) == 0.0
    assert float(eos.sound_speed(1.0, -5.0)) == 0.0
    assert eos.pressure_body(1.0, -5.0, eos.params()) == 0.0
    assert eos.sound_speed_body(1.0, -5.0, eos.params()) == 0.0


@pytest.mark.parametrize(
    "eos, p, e",
    [
        (LinearWeaklyCompressible(rho0=1000.0, eps=1e6), -2e6, 0.0),
        (Tait(rho0=1000.0, c0=30.0), -2e5, 0.0),
        (IdealGas(rho0=1.0, e0=1e5), -1.0, 1e5),
        (IdealGas(rho0=1.0, e0=1e5), 1e5, -1.0),
        (StiffenedGas(gamma=4.4, p_inf=6e8, rho0=1000.0, e0=1e6), -3e9, 1e6),
        (JWL.tnt_liu2003(), -1e6, 1e6),
        (JWL.tnt_liu2003(), 1e15, 1e6),
        (MieGruneisen.water(), -2.3e9, 0.0),       # below the tension limit -rho0 c0^2
        (MieGruneisen.water(), float("nan"), 0.0),
    ],
)
def test_density_without_solution(eos, p, e):
    with pytest.raises(ValueError, match="no positive density"):
        eos.density(p, e)
    assert math.isnan(eos.density_body(p, e, eos.params()))


def test_energy_required():
    for eos in (IdealGas(rho0=1.0, e0=1e5), JWL.tnt_liu2003(),
                StiffenedGas(gamma=2.0, p_inf=1e5, rho0=1.0, e0=1e6)):
        for method in (eos.pressure, eos.sound_speed, eos.density):
            with pytest.raises(ValueError, match="specific internal energy"):
                method(1.0)


def test_vectorised_shapes_and_flags():
    eos = JWL.tnt_liu2003()
    rho = np.linspace(200.0, 2000.0, 12).reshape(3, 4)
    assert eos.pressure(rho, 4e6).shape == (3, 4)
    assert eos.sound_speed(rho, np.full((3, 4), 4e6)).shape == (3, 4)
    assert eos.density(eos.pressure(rho, 4e6), 4e6).shape == (3, 4)
    assert np.ndim(Tait(rho0=1000.0, c0=30.0).pressure(1000.0)) == 0
    assert {k: v.needs_energy for k, v in EOS_TYPES.items()} == {
        "linear": False, "tait": False, "ideal-gas": True, "stiffened-gas": True, "jwl": True,
        "mie-gruneisen": True}


def test_frozen_and_repr():
    eos = Tait(rho0=1000, c0=30)
    with pytest.raises(dataclasses.FrozenInstanceError):
        eos.c0 = 40.0  # type: ignore[misc]
    assert repr(eos) == "Tait(rho0=1000.0, c0=30.0, gamma=7.0, p0=0.0)"
    with pytest.raises(TypeError):
        EquationOfState(rho0=1.0)  # abstract


# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------

GOOD = {
    LinearWeaklyCompressible: dict(rho0=1000.0, eps=1e6, p0=0.0),
    Tait: dict(rho0=1000.0, c0=30.0, gamma=7.0, p0=0.0),
    IdealGas: dict(gamma=1.4, rho0=1630.0, e0=4.29e6),
    StiffenedGas: dict(gamma=4.4, p_inf=6e8, rho0=1000.0, e0=1e6),
    JWL: dict(rho0=1630.0, A=3.712e11, B=3.231e9, R1=4.15, R2=0.95, omega=0.3, e0=4e6),
    MieGruneisen: dict(rho0=1000.0, c0=1480.0, s=1.9, gamma0=0.5, e0=0.0),
}
BAD = [
    (LinearWeaklyCompressible, "rho0", 0.0),
    (LinearWeaklyCompressible, "eps", -1.0),
    (LinearWeaklyCompressible, "p0", float("nan")),
    (Tait, "c0", 0.0),
    (Tait, "gamma", 0.0),
    (Tait, "gamma", -7.0),
    (Tait, "rho0", float("inf")),
    (Tait, "p0", "1e5"),
    (IdealGas, "gamma", 1.0),
    (IdealGas, "e0", 0.0),
    (IdealGas, "rho0", True),
    (StiffenedGas, "p_inf", -1.0),
    (StiffenedGas, "gamma", 0.5),
    (StiffenedGas, "e0", 1e5),  # below p_inf / rho0 = 6e5 J/kg
    (JWL, "A", 0.0),
    (JWL, "B", -1.0),
    (JWL, "R1", 0.0),
    (JWL, "R2", -0.95),
    (JWL, "omega", 0.0),
    (JWL, "e0", -1.0),
    (MieGruneisen, "rho0", 0.0),
    (MieGruneisen, "c0", 0.0),
    (MieGruneisen, "s", 0.0),
    (MieGruneisen, "gamma0", -0.1),
    (MieGruneisen, "gamma0", 3.8),  # 2 s: the Hugoniot part would turn negative
    (MieGruneisen, "e0", -1e7),     # c^2 = c0^2 + gamma0^2 e0 < 0 at rest
    (MieGruneisen, "e0", float("inf")),
]


@pytest.mark.parametrize("cls, key, value", BAD)
def test_validation_names_the_key(cls, key, value):
    cls(**GOOD[cls])
    with pytest.raises(ValueError, match=rf"\b{key}\b"):
        cls(**{**GOOD[cls], key: value})


def test_from_sound_speed_validation():
    with pytest.raises(ValueError, match=r"\bc0\b"):
        LinearWeaklyCompressible.from_sound_speed(rho0=1000.0, c0=0.0)


WHERE = "scene.toml: phases.water.eos"


@pytest.mark.parametrize("law, cls", list(EOS_TYPES.items()))
def test_eos_from_dict_round_trip(law, cls):
    eos = eos_from_dict({"law": law, **GOOD[cls]}, WHERE)
    assert eos == cls(**GOOD[cls])


def test_eos_from_dict_examples():
    d = {"law": "tait", "rho0": 1000, "c0": 30, "gamma": 7}
    assert eos_from_dict(d, WHERE) == Tait(rho0=1000.0, c0=30.0, gamma=7.0)
    lin = eos_from_dict({"law": "linear", "rho0": 1000, "c0": 40}, WHERE)
    assert lin == LinearWeaklyCompressible(rho0=1000.0, eps=1.6e6)


@pytest.mark.parametrize(
    "d, words",
    [
        ({"rho0": 1000, "c0": 30}, ["'law'", "missing"]),
        ({"law": "van-der-waals", "rho0": 1000}, ["'van-der-waals'", "unknown law", "'tait'"]),
        ({"law": 3}, ["unknown law", "'law'"]),
        ({"law": "tait", "rho0": 1000, "c0": 30, "gama": 7}, ["'gama'", "unknown key", "'gamma'"]),
        ({"law": "tait", "rho0": 1000}, ["'c0'", "missing key"]),
        ({"law": "jwl", "rho0": 1630, "A": 1e11, "B": 1e9, "R1": 4, "R2": 1, "omega": 0.3},
         ["'e0'", "missing key"]),
        ({"law": "tait", "rho0": 1000, "c0": -30}, ["c0", "> 0"]),
        ({"law": "ideal-gas", "rho0": 0, "e0": 1e6}, ["rho0", "> 0"]),
        ({"law": "tait", "rho0": "1000", "c0": 30}, ["'rho0'", "number"]),
        ({"law": "linear", "rho0": 1000, "eps": 1e6, "c0": 30}, ["'eps'", "'c0'"]),
        ([("law", "tait")], ["table"]),
    ],
)
def test_eos_from_dict_errors(d, words):
    with pytest.raises(ValueError) as info:
        eos_from_dict(d, WHERE)
    msg = str(info.value)
    assert msg.startswith(WHERE)
    for w in words:
        assert w in msg


@settings(deadline=None, max_examples=50)
@given(rho_ratio=st.floats(0.5, 2.0), c0=st.floats(1.0, 1e4),
       gamma=st.one_of(st.floats(1.0, 8.0), st.just(7.0)))
def test_tait_fused_state_bodies_equal_separate_bodies(rho_ratio, c0, gamma):
    eos = Tait(rho0=1000.0, c0=c0, gamma=gamma)
    P = np.asarray(eos.params())
    rho = 1000.0 * rho_ratio
    p, c = Tait.state_body(rho, 0.0, P)
    assert p == pytest.approx(Tait.pressure_body(rho, 0.0, P), rel=1e-12, abs=1e-9)
    assert c == pytest.approx(Tait.sound_speed_body(rho, 0.0, P), rel=1e-12)
    r2, c2 = Tait.density_state_body(p, 0.0, P)
    assert r2 == pytest.approx(Tait.density_body(p, 0.0, P), rel=1e-12)
    assert c2 == pytest.approx(Tait.sound_speed_body(r2, 0.0, P), rel=1e-12)
