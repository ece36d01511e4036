"""Scene validation: every invalid scene is a SceneError naming the file, the key and what
was expected; ``--set`` overrides; the built-in scenes.

A scene is checked in two steps: ``scene_from_dict`` (types, ranges, names, unknown keys)
and the particle geometry (``phase_particles``: empty phases, phases outside the domain,
overlapping phases), which ``Simulation`` runs before anything is written. ``_validate``
runs both, as ``sphkit simulate`` does.
"""
from __future__ import annotations

import copy
import math
import tomllib

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings, strategies as st

from sphkit.plan import assemble
from sphkit.scene import SceneError, apply_overrides, builtin_scenes, load_scene, scene_from_dict
from sphkit.scene.geometry import phase_particles

from scenes import liquid_box, with_gas

SRC = "my-scene.toml"


def _base():
    """A valid scene touching every optional table: walls, gravity, output, gauges, AV."""
    raw = liquid_box(walls=True, gravity=(0.0, -9.81), alpha=0.1)
    raw["output"] = {"dt": 0.005, "gauge_dt": 0.001}
    raw["gauges"] = [{"name": "bottom", "position": [0.3, 0.05]}]
    return raw


def _validate(raw, source=SRC):
    scene = scene_from_dict(raw, source=source)
    phase_particles(scene)
    return scene


def _error(raw, source=SRC) -> str:
    with pytest.raises(SceneError) as info:
        _validate(raw, source)
    return str(info.value)


def _assert_names(msg, key, *expected, source=SRC):
    assert msg.startswith(f"{source}: "), msg
    assert key in msg, msg
    for what in expected:
        assert what in msg, msg


def _set(raw, path, value):
    """raw with the value at dotted ``path`` replaced (``regions[0]`` style indices)."""
    raw = copy.deepcopy(raw)
    node = raw
    parts = path.split(".")
    for part in parts[:-1]:
        name, _, index = part.partition("[")
        node = node[name]
        if index:
            node = node[int(index[:-1])]
    node[parts[-1]] = value
    return raw


def test_base_scene_is_valid():
    scene = _validate(_base())
    assert scene.source == SRC and scene.walls is not None and len(scene.gauges) == 1


# --------------------------------------------------------------------------------------
# unknown keys, wrong types, bad ranges, unknown names: (path, value, key in message, ...)
# --------------------------------------------------------------------------------------
REGION = "phases.water.regions[0]"
INVALID = {
    # unknown keys, at every level
    "unknown top-level key": ("gravty", {"g": [0.0, -9.81]}, "gravty", "unknown key"),
    "unknown numerics key": ("numerics.dxx", 0.1, "numerics.dxx", "unknown key", "dx"),
    "unknown phase key": ("phases.water.viscosty", 1.0, "phases.water.viscosty", "unknown key"),
    "unknown region key": (f"{REGION}.centre", [0.0, 0.0], f"{REGION}.centre", "unknown key"),
    "unknown walls key": ("walls.layer", 3, "walls.layer", "unknown key"),
    "unknown output key": ("output.frame_dt", 0.1, "output.frame_dt", "unknown key"),
    "unknown AV key": ("phases.water.artificial_viscosity.gamma", 1.0,
                       "phases.water.artificial_viscosity.gamma", "unknown key"),
    "unknown gauge key": ("gauges[0].quantity", "p", "gauges[0].quantity", "unknown key"),
    "unknown eos key": ("phases.water.eos.c", 20.0, "phases.water.eos", "'c'"),
    # wrong types
    "string for a number": ("numerics.dx", "0.1", "numerics.dx", "expected a number", "'0.1'"),
    "bool for a number": ("numerics.t_end", True, "numerics.t_end", "expected a number", "True"),
    "list for a number": ("numerics.cfl", [0.2], "numerics.cfl", "expected a number"),
    "bool for an eos number": ("phases.water.eos.c0", True, "phases.water.eos.c0", "number"),
    "float for an integer": ("dimension", 2.0, "dimension", "expected an integer"),
    "bool for an integer": ("walls.layers", True, "walls.layers", "expected an integer"),
    "number for a bool": ("walls.open_top", 1, "walls.open_top", "true or false"),
    "number for a string": ("numerics.kernel", 3, "numerics.kernel", "expected a string"),
    "string for a table": ("numerics", "fine", "numerics", "expected a table"),
    "table for a list": ("gauges", {"name": "a"}, "gauges", "expected a list"),
    "short domain vector": ("domain.lower", [0.0], "domain.lower", "a list of 2 numbers"),
    "long gravity vector": ("gravity.g", [0.0, 0.0, -9.81], "gravity.g", "a list of 2 numbers"),
    "short region corner": (f"{REGION}.upper", [0.6], f"{REGION}.upper", "a list of 2 numbers"),
    "string in a vector": (f"{REGION}.lower", ["0", 0.0], f"{REGION}.lower", "a list of 2 numbers"),
    "bool in a vector": ("walls.lower", [True, 0.0], "walls.lower", "a list of 2 numbers"),
    "short gauge position": ("gauges[0].position", [0.1], "gauges[0].position", "a list of 2"),
    "short initial velocity": ("phases.water.velocity", [1.0], "phases.water.velocity", "a list of 2"),
    # zero / negative / out-of-range sizes
    "zero dx": ("numerics.dx", 0.0, "numerics.dx", "> 0"),
    "negative dx": ("numerics.dx", -0.1, "numerics.dx", "> 0", "-0.1"),
    "zero t_end": ("numerics.t_end", 0, "numerics.t_end", "> 0"),
    "negative t_end": ("numerics.t_end", -1.0, "numerics.t_end", "> 0"),
    "zero h/dx": ("numerics.h_over_dx", 0.0, "numerics.h_over_dx", "> 0"),
    "cfl above one": ("numerics.cfl", 1.5, "numerics.cfl", "(0, 1]", "1.5"),
    "zero cfl": ("numerics.cfl", 0.0, "numerics.cfl", "> 0"),
    "NaN cfl": ("numerics.cfl", math.nan, "numerics.cfl", "> 0"),
    "zero output dt": ("output.dt", 0.0, "output.dt", "> 0"),
    "negative gauge dt": ("output.gauge_dt", -1e-3, "output.gauge_dt", "> 0"),
    "negative viscosity": ("phases.water.viscosity", -1.0, "phases.water.viscosity", ">= 0"),
    "negative alpha": ("phases.water.artificial_viscosity.alpha", -0.1,
                       "phases.water.artificial_viscosity.alpha", ">= 0"),
    "xsph above one": ("phases.water.xsph", 1.5, "phases.water.xsph", "[0, 1]"),
    "smoothing above one": ("phases.water.pressure_smoothing", 2.0,
                            "phases.water.pressure_smoothing", "[0, 1]"),
    "negative layers": ("walls.layers", -1, "walls.layers", "0..1000"),
    "too many layers": ("walls.layers", 100000, "walls.layers", "0..1000", "100000"),
    "dimension 4": ("dimension", 4, "dimension", "1, 2 or 3"),
    "box upper == lower": (f"{REGION}.upper", [0.0, 0.6], f"{REGION}.upper", "> lower"),
    "box upper < lower": (f"{REGION}.upper", [0.6, -0.1], f"{REGION}.upper", "> lower"),
    "domain upper < lower": ("domain.upper", [-1.0, 1.0], "domain.upper", "> lower"),
    "tank upper <= lower": ("walls.upper", [0.0, 0.9], "walls.upper", "> lower"),
    "negative eos sound speed": ("phases.water.eos.c0", -20.0, "phases.water.eos", "c0", "> 0"),
    # unknown names
    "unknown kernel": ("numerics.kernel", "gaussian", "numerics.kernel", "one of", "'wendland-c2'",
                       "'gaussian'"),
    "unknown integrator": ("numerics.integrator", "rk4", "numerics.integrator", "one of",
                           "'symplectic'", "'rk4'"),
    "unknown search": ("numerics.neighbour_search", "kd-tree", "numerics.neighbour_search", "one of"),
    "unknown EOS law": ("phases.water.eos.law", "murnaghan", "phases.water.eos", "'murnaghan'",
                        "'tait'"),
    "unknown phase kind": ("phases.water.kind", "solid", "phases.water.kind", "'liquid'", "'gas'"),
    "unknown region shape": (f"{REGION}.shape", "star", f"{REGION}.shape", "'box'", "'circle'"),
    "unknown initial state": ("phases.water.initial", "moving", "phases.water.initial", "'rest'"),
    "unknown wall model": ("walls.model", "mirror", "walls.model", "'dummy-particles'"),
    "unknown wall fluid": ("walls.fluid", "oil", "walls.fluid", "'water'", "'oil'"),
    # scene-level consistency
    "gas with a barotropic EOS": ("phases.water.kind", "gas", "phases.water.eos",
                                  "energy-dependent", "'tait'"),
    "duplicate gauge names": ("gauges", [{"name": "p1", "position": [0.1, 0.1]},
                                         {"name": "p1", "position": [0.2, 0.1]}],
                              "gauges", "unique gauge names"),
    "tank above the domain": ("walls.upper", [0.6, 5.0], "walls.", "tank inside the domain"),
    "tank left of the domain": ("walls.lower", [-5.0, 0.0], "walls.", "tank inside the domain"),
    "no phases": ("phases", {}, "phases", "at least one phase"),
    "no regions": ("phases.water.regions", [], "phases.water.regions", "at least one region"),
    "region not a table": ("phases.water.regions", [3], f"{REGION}", "expected a table"),
}


@pytest.mark.parametrize("case", list(INVALID))
def test_invalid_scene_names_file_key_and_expectation(case):
    path, value, key, *expected = INVALID[case]
    raw = _set(_base(), path, value)
    msg = _error(raw)
    _assert_names(msg, key, *expected)


def test_missing_required_keys():
    for path in ("name", "dimension"):
        raw = _base()
        del raw[path]
        _assert_names(_error(raw), path, "required key is missing")
    for section, key in (("numerics", "dx"), ("numerics", "t_end"), ("domain", "lower")):
        raw = _base()
        del raw[section][key]
        _assert_names(_error(raw), f"{section}.{key}", "required key is missing")
    raw = _base()
    del raw["phases"]["water"]["eos"]["law"]
    _assert_names(_error(raw), "phases.water.eos", "'law'")


@pytest.mark.parametrize("table", ["domain", "numerics", "phases"])
def test_missing_required_tables(table):
    raw = _base()
    del raw[table]
    _assert_names(_error(raw), table, "required table is missing")


def test_circle_and_ring_sizes():
    circle = {"shape": "circle", "center": [0.3, 0.3], "radius": 0.2}
    for radius in (0.0, -0.2):
        raw = _set(_base(), "phases.water.regions", [{**circle, "radius": radius}])
        _assert_names(_error(raw), f"{REGION}.radius", "> 0")
    raw = _set(_base(), "phases.water.regions",
               [{**circle, "shape": "ring", "inner": 0.2}])
    _assert_names(_error(raw), f"{REGION}.inner", "< radius")
    for key in ("n_radial", "n_tangential"):
        polar = {**circle, "layout": "polar", "n_radial": 4, "n_tangential": 8, key: 0}
        raw = _set(_base(), "phases.water.regions", [polar])
        _assert_names(_error(raw), f"{REGION}.{key}", "> 0")
    raw = _set(_base(), "phases.water.regions",
               [{**circle, "layout": "polar", "n_radial": 4, "n_tangential": 8}])
    assert len(_validate(raw).phases[0].regions) == 1


@pytest.mark.parametrize("missing", ["n_radial", "n_tangential"])
def test_polar_layout_without_counts(missing):
    polar = {"shape": "circle", "center": [0.3, 0.3], "radius": 0.2, "layout": "polar",
             "n_radial": 4, "n_tangential": 8}
    del polar[missing]
    raw = _set(_base(), "phases.water.regions", [polar])
    _assert_names(_error(raw), f"{REGION}.{missing}", "expected")


# --------------------------------------------------------------------------------------
# geometry: outside the domain, overlaps, empty phases
# --------------------------------------------------------------------------------------
def test_phase_outside_domain():
    raw = _set(_base(), f"{REGION}.upper", [0.6, 1.5])   # domain upper is 1.2
    _assert_names(_error(raw), "phases.water.regions", "inside the domain", "outside")


def test_overlapping_phases():
    raw = _base()
    raw["phases"]["oil"] = copy.deepcopy(raw["phases"]["water"])
    raw["phases"]["oil"]["regions"] = [{"shape": "box", "lower": [0.2, 0.2], "upper": [0.5, 0.5]}]
    msg = _error(raw)
    _assert_names(msg, ".regions", "do not overlap", "water", "oil")


def test_adjacent_phases_do_not_overlap():
    raw = _base()
    raw["phases"]["water"]["regions"] = [{"shape": "box", "lower": [0.0, 0.0], "upper": [0.6, 0.3]}]
    raw["phases"]["oil"] = copy.deepcopy(raw["phases"]["water"])
    raw["phases"]["oil"]["regions"] = [{"shape": "box", "lower": [0.0, 0.3], "upper": [0.6, 0.6]}]
    _validate(raw)


def test_empty_phase():
    raw = _set(_base(), "phases.water.regions",
               [{"shape": "box", "lower": [0.3, 0.3], "upper": [0.35, 0.35]}])   # dx = 0.1
    _assert_names(_error(raw), "phases.water.regions", "at least one particle", "dx = 0.1")
    raw = _set(_base(), "phases.water.regions",
               [{"shape": "circle", "center": [0.3, 0.3], "radius": 0.04}])
    _assert_names(_error(raw), "phases.water.regions", "at least one particle")


def test_gas_phase_needs_energy_dependent_eos():
    raw = with_gas(_base(), center=[0.3, 0.75], radius=0.1)
    scene = _validate(raw)
    assert scene.phase("gas").eos.needs_energy
    for law in ({"law": "tait", "rho0": 1.0, "c0": 300.0, "gamma": 1.4},
                {"law": "linear", "rho0": 1.0, "c0": 300.0}):
        bad = _set(raw, "phases.gas.eos", law)
        _assert_names(_error(bad), "phases.gas.eos", "energy-dependent", repr(law["law"]))


# --------------------------------------------------------------------------------------
# errors name the file when read from TOML
# --------------------------------------------------------------------------------------
def test_errors_from_a_file_name_the_file(tmp_path):
    raw = _set(_base(), "numerics.dx", -0.1)
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(raw))
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    _assert_names(str(info.value), "numerics.dx", "> 0", source=str(path))

    path.write_text('name = "x"\ndimension = \n')
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    assert str(info.value).startswith(f"{path}: not valid TOML"), str(info.value)

    with pytest.raises(SceneError, match="no such scene file"):
        load_scene(str(tmp_path / "missing.toml"))
    with pytest.raises(SceneError, match="not a file and not a built-in scene.*dam-break-2d"):
        load_scene("no-such-scene")


def test_geometry_errors_from_a_file_name_the_file(tmp_path):
    raw = _set(_base(), f"{REGION}.upper", [0.6, 1.5])
    path = tmp_path / "outside.toml"
    path.write_text(tomli_w.dumps(raw))
    scene = load_scene(str(path))
    with pytest.raises(SceneError) as info:
        phase_particles(scene)
    _assert_names(str(info.value), "phases.water.regions", "inside the domain", source=str(path))


# --------------------------------------------------------------------------------------
# property tests
# --------------------------------------------------------------------------------------
POSITIVE = ["numerics.dx", "numerics.t_end", "numerics.h_over_dx", "numerics.cfl",
            "output.dt", "output.gauge_dt", "phases.water.eos.c0", "phases.water.eos.rho0"]
NONNEG = ["phases.water.viscosity", "phases.water.xsph", "phases.water.pressure_smoothing",
          "phases.water.artificial_viscosity.alpha", "phases.water.artificial_viscosity.beta"]
NUMERIC = POSITIVE + NONNEG + ["phases.water.eos.gamma"]
non_positive = st.one_of(st.floats(max_value=0.0, allow_nan=False), st.integers(max_value=0))
negative = st.one_of(st.floats(max_value=-1e-300, allow_nan=False), st.integers(max_value=-1))
not_a_number = st.one_of(st.booleans(), st.text(max_size=6), st.lists(st.floats(), max_size=3),
                         st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
                         st.none().map(lambda _: {"law": "tait"}))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(POSITIVE), value=non_positive)
def test_non_positive_values_for_positive_keys(key, value):
    msg = _error(_set(_base(), key, value))
    if key.startswith("phases.water.eos"):   # EOS messages: "<file>: phases.water.eos: Tait: c0 ..."
        _assert_names(msg, "phases.water.eos", key.rsplit(".", 1)[1])
        assert "> 0" in msg or (math.isinf(value) and "finite" in msg), msg
    else:
        _assert_names(msg, key, "> 0")


@settings(max_examples=40, deadline=None)
@given(key=st.sampled_from(NONNEG), value=negative)
def test_negative_values_for_non_negative_keys(key, value):
    _assert_names(_error(_set(_base(), key, value)), key, ">= 0")


@settings(max_examples=60, deadline=None)
@given(key=st.sampled_from(NUMERIC), value=not_a_number)
def test_non_numbers_for_numeric_keys(key, value):
    msg = _error(_set(_base(), key, value))
    section = key.rsplit(".", 1)[0] if key.startswith("phases.water.eos") else key
    _assert_names(msg, section, "number")


@settings(max_examples=40, deadline=None)
@given(axis=st.integers(0, 1), lower=st.floats(-0.5, 0.5), gap=st.floats(0.0, 2.0),
       where=st.sampled_from(["domain", "walls", REGION]))
def test_boxes_with_upper_not_above_lower(axis, lower, gap, where):
    raw = _base()
    lo = [0.0, 0.0] if where != "domain" else [-0.6, -0.6]
    lo[axis] = lower
    up = [0.6, 0.9] if where != "domain" else [1.2, 1.2]
    up[axis] = lower - gap
    raw = _set(_set(raw, f"{where}.lower", lo), f"{where}.upper", up)
    _assert_names(_error(raw), f"{where}.upper", "> lower")


@settings(max_examples=30, deadline=None)
@given(t_end=st.floats(1e-6, 1e6), cfl=st.floats(1e-3, 1.0))
def test_positive_values_are_accepted(t_end, cfl):
    raw = _base()
    del raw["output"]
    raw["numerics"].update(t_end=t_end, cfl=cfl)
    scene = _validate(raw)
    assert scene.t_end == t_end and scene.cfl == cfl
    assert scene.output_dt == pytest.approx(t_end / 50) and scene.gauge_dt == pytest.approx(t_end / 1000)


@pytest.mark.parametrize("key,value", [("numerics.t_end", math.inf), ("numerics.dx", math.inf),
                                       ("numerics.h_over_dx", math.inf), ("output.dt", math.inf),
                                       ("phases.water.velocity", [math.nan, 0.0]),
                                       ("gravity.g", [0.0, -math.inf])])
def test_non_finite_values_are_rejected(key, value):
    _assert_names(_error(_set(_base(), key, value)), key, "expected")


def test_unknown_key_message_lists_the_optional_keys():
    raw = _base()
    raw["gravty"] = raw.pop("gravity")
    msg = _error(raw)
    _assert_names(msg, "gravty", "unknown key")
    for known in ("gravity", "output", "walls", "gauges"):
        assert known in msg.split("known here:")[1], msg


# --------------------------------------------------------------------------------------
# --set overrides
# --------------------------------------------------------------------------------------
def test_overrides_parse_toml_values():
    raw = apply_overrides(_base(), [
        "numerics.dx=0.05", "numerics.t_end = 1e-2", "dimension=2", "walls.open_top=false",
        "phases.water.velocity=[1, -2.5]", "numerics.kernel=cubic", 'description="a b = c"',
        "name=bare-word", "gauges=[{name = 'g', position = [0.1, 0.2]}]",
    ], SRC)
    assert raw["numerics"]["dx"] == 0.05 and isinstance(raw["numerics"]["dx"], float)
    assert raw["numerics"]["t_end"] == 0.01
    assert raw["dimension"] == 2 and isinstance(raw["dimension"], int)
    assert raw["walls"]["open_top"] is False
    assert raw["phases"]["water"]["velocity"] == [1, -2.5]
    assert raw["numerics"]["kernel"] == "cubic"
    assert raw["description"] == "a b = c"
    assert raw["name"] == "bare-word"
    assert raw["gauges"] == [{"name": "g", "position": [0.1, 0.2]}]
    scene = _validate(raw)
    assert scene.dx == 0.05 and scene.kernel == "cubic" and scene.walls.open_top is False
    assert scene.phases[0].velocity == (1.0, -2.5)


def test_overrides_do_not_modify_the_input():
    raw = _base()
    before = copy.deepcopy(raw)
    apply_overrides(raw, ["numerics.dx=0.05", "new.table.key=1"], SRC)
    assert raw == before


def test_overrides_create_nested_tables():
    raw = apply_overrides(_base(), ["phases.water.artificial_viscosity.beta=2",
                                    "phases.oil.eos.law=tait", "a.b.c.d=[1, 2]"], SRC)
    assert raw["phases"]["water"]["artificial_viscosity"] == {"alpha": 0.1, "beta": 2}
    assert raw["phases"]["oil"] == {"eos": {"law": "tait"}}
    assert raw["a"] == {"b": {"c": {"d": [1, 2]}}}


def test_override_wildcard_sets_every_table_at_its_level():
    base = _base()
    base["phases"]["air"] = {"eos": {"law": "ideal-gas"}}
    raw = apply_overrides(base, ["phases.*.h=grad-h", "phases.*.eos.gamma=1.4"], SRC)
    assert [raw["phases"][n]["h"] for n in ("water", "air")] == ["grad-h", "grad-h"]
    assert raw["phases"]["air"]["eos"]["gamma"] == 1.4
    assert raw["phases"]["water"]["eos"]["gamma"] == 1.4
    for item in ("phases.*=1", "nothing.*.a=1"):
        with pytest.raises(SceneError, match=r"'\*' must stand for existing tables"):
            apply_overrides(_base(), [item], SRC)
    with pytest.raises(SceneError, match=r"--set numerics.dx.\*.a: dx is not a table"):
        apply_overrides(_base(), ["numerics.dx.*.a=1"], SRC)


def test_override_creating_an_unknown_key_is_rejected():
    for item, key in (("numerics.dtx=0.1", "numerics.dtx"), ("solver.threads=2", "solver"),
                      ("phases.water.eos.gama=7", "phases.water.eos"),
                      ("walls.open=true", "walls.open")):
        raw = apply_overrides(_base(), [item], SRC)
        msg = _error(raw)
        _assert_names(msg, key, "unknown")


def test_override_errors():
    with pytest.raises(SceneError, match=r"my-scene.toml: --set 'numerics.dx': expected key=value"):
        apply_overrides(_base(), ["numerics.dx"], SRC)
    with pytest.raises(SceneError, match="my-scene.toml: --set numerics.dx.x: dx is not a table"):
        apply_overrides(_base(), ["numerics.dx.x=1"], SRC)
    with pytest.raises(SceneError, match="gauges is not a table"):
        apply_overrides(_base(), ["gauges.name=x"], SRC)


def test_overrides_through_load_scene():
    scene = load_scene("dam-break-2d", ["numerics.dx=0.05", "numerics.t_end=0.02",
                                        "phases.water.viscosity=1e-3", "gravity.g=[0.0, -1.0]"])
    assert scene.dx == 0.05 and scene.t_end == 0.02 and scene.gravity == (0.0, -1.0)
    assert scene.phase("water").viscosity == 1e-3
    assert tomllib.loads(scene.text)["numerics"]["dx"] == 0.05       # stored text has the value
    with pytest.raises(SceneError) as info:
        load_scene("dam-break-2d", ["numerics.dx=-1"])
    _assert_names(str(info.value), "numerics.dx", "> 0",
                  source=str(builtin_scenes()["dam-break-2d"]))


toml_values = st.one_of(
    st.integers(-10**12, 10**12), st.floats(allow_nan=False), st.booleans(),
    st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=12),
    st.lists(st.floats(-1e6, 1e6), max_size=4),
)


@settings(max_examples=80, deadline=None)
@given(value=toml_values, keys=st.lists(st.from_regex(r"[a-z_][a-z0-9_-]{0,8}", fullmatch=True),
                                        min_size=1, max_size=3))
def test_overrides_round_trip_toml_values(value, keys):
    text = tomli_w.dumps({"v": value})[len("v = "):].strip()
    raw = apply_overrides({"x": {}}, [f"x.{'.'.join(keys)}={text}"], SRC)
    node = raw["x"]
    for k in keys[:-1]:
        node = node[k]
    got = node[keys[-1]]
    assert got == value and type(got) is type(value)


@settings(max_examples=40, deadline=None)
@given(word=st.from_regex(r"[a-z][a-z-]{0,10}[a-z]", fullmatch=True).filter(
    lambda w: w not in ("true", "false", "inf", "nan")))
def test_bare_words_are_strings(word):
    assert apply_overrides({}, [f"k={word}"], SRC) == {"k": word}


# --------------------------------------------------------------------------------------
# built-in scenes
# --------------------------------------------------------------------------------------
def test_builtin_scenes_load_and_assemble():
    scenes = builtin_scenes()
    assert {"dam-break-2d", "hydrostatic-2d"} <= set(scenes)
    for name, path in scenes.items():
        scene = load_scene(name)
        assert scene.name == name and scene.source == str(path)
        assert scene.description
        plan = assemble(scene)
        parts = phase_particles(scene, plan.boundary.keep_inside if plan.boundary else None)
        assert all(len(x) > 0 for x, _ in parts)
        assert plan.phase_names[: len(scene.phases)] == [p.name for p in scene.phases]
        assert load_scene(str(path)).raw == scene.raw        # by path as by name
        # the stored text reproduces the scene
        again = scene_from_dict(tomllib.loads(scene.text), source=scene.source,
                                base_dir=scene.base_dir)
        assert again == scene
