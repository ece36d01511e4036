"""Hostile and careless scene input: every mistake of a scene at once, near misses named,
short echoes, unreadable files and odd ``--set`` values as messages (exit 2), never a
traceback."""
from __future__ import annotations

import copy

import pytest
import tomli_w
from click.testing import CliRunner

from sphkit.cli import main
from sphkit.scene import SceneError, builtin_scenes, load_scene, scene_from_dict
from sphkit.scene.errors import ECHO

from scenes import liquid_box

SRC = "my-scene.toml"


def _problems(raw, source=SRC, **kw) -> list[str]:
    with pytest.raises(SceneError) as info:
        scene_from_dict(raw, source=source, **kw)
    problems = info.value.problems
    assert all(p.startswith(f"{source}: ") for p in problems), problems
    assert str(info.value).splitlines()[: len(problems)] == problems
    return problems


def _one(problems, *parts) -> str:
    hits = [p for p in problems if all(s in p for s in parts)]
    assert len(hits) == 1, (parts, problems)
    return hits[0]


def _plan(*args):
    return CliRunner().invoke(main, ["plan", *map(str, args)])


def _exit2(result, *parts):
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert "Traceback" not in result.output
    for part in parts:
        assert part in result.output, result.output


def test_every_mistake_of_a_scene_is_reported_at_once():
    problems = _problems({"domain": {"lower": [0.0], "upper": [1.0]}, "gravty": {}})
    for key in ("name", "dimension", "numerics", "phases"):
        _one(problems, f"{SRC}: {key}: ", "missing")
    _one(problems, "gravty: unknown key", "did you mean 'gravity'?")
    assert len(problems) == 5, problems


def test_mistakes_in_several_tables_are_all_named():
    raw = liquid_box(walls=True)
    raw["numerics"]["cfl"] = "fast"
    raw["numerics"]["kernel"] = "gauss"
    raw["phases"]["water"]["viscosity"] = -1.0
    raw["phases"]["water"]["regions"][0]["upper"] = [0.6]
    raw["walls"]["open_top"] = 1
    raw["output"] = {"dt": 0.0}
    problems = _problems(raw)
    for key in ("numerics.cfl", "numerics.kernel", "phases.water.viscosity",
                "phases.water.regions[0].upper", "walls.open_top", "output.dt"):
        _one(problems, f"{SRC}: {key}: expected")
    assert len(problems) == 6, problems


def test_a_typo_next_to_a_missing_key_suggests_the_near_miss():
    raw = liquid_box()
    raw["numerics"]["ddx"] = raw["numerics"].pop("dx")
    problems = _problems(raw)
    assert "did you mean 'dx'?" in _one(problems, "numerics.ddx: unknown key")
    assert "numerics.ddx is given" in _one(problems, "numerics.dx: ", "missing")
    assert len(problems) == 2, problems


def test_a_wrong_dimension_is_reported_once():
    """Lengths of vectors depend on the dimension: a bad dimension does not make every
    vector wrong too."""
    raw = liquid_box()
    raw["dimension"] = 7
    problems = _problems(raw)
    assert problems == [f"{SRC}: dimension: expected 1, 2 or 3, got 7"]


def test_a_missing_table_does_not_report_its_keys():
    raw = liquid_box()
    del raw["numerics"]
    assert _problems(raw) == [f"{SRC}: numerics: expected a table, but this required table is missing"]


@pytest.mark.parametrize("path", ["name", "description", "numerics.kernel", "phases.water.eos.law",
                                  "phases.water.regions[0].shape", "huge-unknown-key-value"])
def test_huge_values_are_echoed_short(path):
    raw = liquid_box()
    node, *keys = [raw], *path.split(".")
    node = raw
    for key in path.split(".")[:-1]:
        name, _, index = key.partition("[")
        node = node[name] if not index else node[name][int(index[:-1])]
    node[path.split(".")[-1]] = "x" * 2_000_000 if path != "description" else 5
    problems = _problems(raw)
    assert all(len(p) < 3 * ECHO + 400 for p in problems), [len(p) for p in problems]


def test_huge_keys_are_echoed_short():
    raw = liquid_box()
    raw["numerics"]["k" * 1_000_000] = 1.0
    raw["phases"]["water"]["eos"]["e" * 1_000_000] = 1.0
    problems = _problems(raw)
    assert len(problems) == 2 and all(len(p) < 1000 for p in problems), [len(p) for p in problems]


@pytest.mark.parametrize("name", ["a/b", "", "..", "x\\y", "tab\there"])
def test_gauge_and_scene_names_that_cannot_name_a_file_are_refused(name):
    raw = liquid_box()
    raw["gauges"] = [{"name": name, "position": [0.1, 0.1]}]
    _one(_problems(raw), "gauges[0].name: expected a gauge name")
    raw = liquid_box()
    raw["name"] = name
    _one(_problems(raw), f"{SRC}: name: expected a scene name")


def test_a_phase_named_like_the_walls_is_refused():
    raw = liquid_box(walls=True)
    raw["phases"]["walls"] = raw["phases"].pop("water")
    raw["walls"]["fluid"] = "walls"
    _one(_problems(raw), "phases.walls: expected a phase name")


# --------------------------------------------------------------------------------------
# files that cannot be read
# --------------------------------------------------------------------------------------
GOOD = tomli_w.dumps(liquid_box())
BAD_BYTES = {
    "latin-1": GOOD.replace("test-box", "caf\u00e9").encode("latin-1"),
    "utf-16": GOOD.encode("utf-16"),
    "utf-32": GOOD.encode("utf-32"),
    "lone continuation byte": b"name = \"\x80\"\n",
    "truncated sequence": GOOD.encode() + b"\xe2\x82",
    "overlong encoding": b"name = \"\xc0\xaf\"\n",
    "surrogate": b"name = \"\xed\xa0\x80\"\n",
    "binary": bytes(range(256)),
}


@pytest.mark.parametrize("case", list(BAD_BYTES))
def test_non_utf8_files_are_named_with_the_line(tmp_path, case):
    path = tmp_path / "scene.toml"
    path.write_bytes(BAD_BYTES[case])
    with pytest.raises(SceneError, match=rf"{path}: line \d+: not UTF-8 text"):
        load_scene(str(path))
    _exit2(_plan(path), str(path), "not UTF-8")


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert load_scene(str(path)).name == "test-box"


@pytest.mark.parametrize("text", ["x = " + "[" * 2000 + "]" * 2000,
                                  "x = " + "{a = " * 2000 + "1" + "}" * 2000,
                                  "".join(f"[{'.'.join(['a'] * k)}]\n" for k in range(1, 60))])
def test_deeply_nested_files_are_refused(tmp_path, text):
    path = tmp_path / "deep.toml"
    path.write_text(text)
    with pytest.raises(SceneError, match=rf"{path}: .*nested"):
        load_scene(str(path))
    _exit2(_plan(path), "nested")


def test_deeply_nested_dicts_are_refused():
    raw = liquid_box()
    node = raw["phases"]["water"]
    for _ in range(5000):
        node["x"] = {}
        node = node["x"]
    _one(_problems(raw), "nested")


def test_a_directory_is_not_a_scene(tmp_path):
    (tmp_path / "d.toml").mkdir()
    for path in (tmp_path, tmp_path / "d.toml"):
        with pytest.raises(SceneError, match="is a directory"):
            load_scene(str(path))
        _exit2(_plan(path), "is a directory")


def test_a_folder_named_like_a_built_in_scene_means_the_built_in_one(tmp_path, monkeypatch):
    """``sphkit simulate dam-break-2d`` from a folder holding ``dam-break-2d/`` (a run's
    output folder) loads the built-in scene; another folder is still not a scene."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dam-break-2d").mkdir()
    (tmp_path / "my-scene").mkdir()
    assert load_scene("dam-break-2d").name == "dam-break-2d"
    with pytest.raises(SceneError, match="is a directory"):
        load_scene("my-scene")


def test_unreadable_names(tmp_path):
    for name in ("x" * 5000, "a\0b", "x" * 5000 + ".toml"):
        _exit2(_plan(name), "error:")


# --------------------------------------------------------------------------------------
# --set
# --------------------------------------------------------------------------------------
def test_a_line_break_in_a_set_value_is_refused_not_cut():
    for value in ("0.01\nnumerics.t_end = 5", "abc\ndef"):
        with pytest.raises(SceneError, match="expected one TOML value"):
            load_scene("dam-break-2d", [f"numerics.dx={value}"])
        _exit2(_plan("dam-break-2d", "--set", f"numerics.dx={value}"), "numerics.dx")
    scene = load_scene("dam-break-2d", ["gravity.g=[0.0,\n -9.0]"])       # one TOML value
    assert scene.gravity == (0.0, -9.0)


def test_a_typo_in_a_set_key_says_it_came_from_set():
    path = str(builtin_scenes()["dam-break-2d"])
    for item, key in (("numerics.ddx=0.05", "numerics.ddx"), ("solver.threads=2", "solver"),
                      ("phases.water.eos.gama=7", "phases.water.eos")):
        with pytest.raises(SceneError) as info:
            load_scene("dam-break-2d", [item])
        line = _one(info.value.problems, f"{path}: {key}")
        assert f"(from --set {item})" in line, line
    with pytest.raises(SceneError) as info:
        load_scene("dam-break-2d", ["numerics.dx=-1"])
    assert "(from --set numerics.dx=-1)" in str(info.value)


def test_a_valid_scene_with_a_bad_set_value_reports_only_that(tmp_path):
    raw = copy.deepcopy(liquid_box())
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(raw))
    with pytest.raises(SceneError) as info:
        load_scene(str(path), ["numerics.cfl=2", "phases.water.xsph=[1]"])
    assert len(info.value.problems) == 2, info.value.problems


# --------------------------------------------------------------------------------------
# property: independent mistakes are each named once, whatever their combination
# --------------------------------------------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402

MISTAKES = {   # key -> (table path, key, bad value); no mistake here depends on another
    "description": ((), "description", 3),
    "numerics.cfl": (("numerics",), "cfl", 2.0),
    "numerics.kernel": (("numerics",), "kernel", "gauss"),
    "numerics.integrator": (("numerics",), "integrator", 4),
    "numerics.ddx": (("numerics",), "ddx", 0.1),
    "output.dt": (("output",), "dt", -1.0),
    "output.gauge_dt": (("output",), "gauge_dt", "x" * 10_000),
    "gravity.g": (("gravity",), "g", [0.0]),
    "phases.water.viscosity": (("phases", "water"), "viscosity", -1.0),
    "phases.water.xsph": (("phases", "water"), "xsph", 7.0),
    "phases.water.initial": (("phases", "water"), "initial", "hot"),
    "phases.water.eos.law": (("phases", "water", "eos"), "law", "steam"),
    "phases.water.regions[0].upper": (("phases", "water", "regions", 0), "upper", [0.6]),
    "walls.open_top": (("walls",), "open_top", "yes"),
    "walls.slip": (("walls",), "slip", "sticky"),
    "walls.layerz": (("walls",), "layerz", 3),
    "gauges[0].name": (("gauges", 0), "name", "a/b"),
    "gauges[0].position": (("gauges", 0), "position", [1.0, "x"]),
    "domain.periodic": (("domain",), "periodic", [1, 0]),
}


@settings(max_examples=60, deadline=None)
@given(keys=st.sets(st.sampled_from(sorted(MISTAKES)), min_size=1, max_size=8))
def test_independent_mistakes_are_each_named_once(keys):
    raw = liquid_box(walls=True, gravity=(0.0, -9.81))
    raw["output"] = {"dt": 0.005}
    raw["gauges"] = [{"name": "g", "position": [0.1, 0.1]}]
    for key in keys:
        table, name, value = MISTAKES[key]
        node = raw
        for part in table:
            node = node[part]
        node[name] = value
    problems = _problems(raw)
    for key in keys:
        _one(problems, f"{SRC}: {key}: ")
    assert len(problems) == len(keys), (keys, problems)


@pytest.mark.parametrize("target", ["/dev/zero", "."])
def test_files_named_by_a_scene_must_be_regular_files(target):
    raw = liquid_box()
    raw["phases"]["water"]["regions"] = [{"shape": "file", "path": target}]
    _one(_problems(raw), "regions[0].path: expected a regular file")
    raw = liquid_box(walls=True)
    del raw["walls"]["lower"], raw["walls"]["upper"]
    raw["walls"].update(model="semi-analytic", file=target)
    _one(_problems(raw), "walls.file: expected a regular file")


def test_a_periodic_axis_shorter_than_two_search_radii_is_refused_at_load():
    """Found by the fuzzer: the neighbour search refused it after the run file was written."""
    from sphkit import budget, smoothing_length
    from sphkit.scene import load
    assert load.VERLET_SKIN == smoothing_length.SKIN == budget.SKIN
    scene = load_scene("couette-2d")
    from sphkit.kernels import KERNELS
    radius = (1 + smoothing_length.SKIN) * KERNELS[scene.kernel].support * scene.h_over_dx * scene.dx
    period = scene.upper[0] - scene.lower[0]
    limit = scene.dx * period / (2 * radius)            # the largest dx the period allows
    with pytest.raises(SceneError, match=r"domain.upper: expected a period along axis x of at least "
                                         r"2 x the search radius"):
        load_scene("couette-2d", [f"numerics.dx={limit * 1.01}"])
    assert load_scene("couette-2d", [f"numerics.dx={limit * 0.99}"]).dx == limit * 0.99


def test_long_values_in_messages_from_other_modules_are_cut():
    """An initial-field expression is checked by sphkit.scene.initial, whose message
    echoes it: the Problems list cuts long runs of it too."""
    raw = liquid_box()
    raw["phases"]["water"]["regions"][0]["fields"] = {"pressure": "x" * 100_000}
    problems = _problems(raw)
    assert len(problems) == 1 and len(problems[0]) < 1000, [len(p) for p in problems]
    assert "fields.pressure" in problems[0] and "(100002 characters)" in problems[0]   # the quoted value
