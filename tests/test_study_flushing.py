"""``sphkit study flushing``: the case's registration and resolution rewrite, the profile
comparison on synthetic profiles (hand-computed L1 / max / area), the ladder metrics of a
case without an exact solution, and (slow) a two-point study end to end."""
from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from sphkit.cli import main
from sphkit.scene.geometry import phase_particles
from sphkit.study.case import ValidationCase, cases, get_case
from sphkit.study.cases import flushing
from sphkit.study.runner import ladder_metrics, run_study

L = flushing.RESERVOIR[1]            # 0.41 m


def test_flushing_is_registered_and_compares_against_its_ladder():
    case = cases()["flushing"]
    assert case is get_case("flushing")
    assert case.compares_ladder and case.scene == "flushing-2d"
    assert case.dx_ladder == (0.02, 0.01, 0.005)
    assert case.primary in case.metrics
    assert f"t = {case.t_end:g} s" in case.title
    assert not ValidationCase.compares_ladder        # the default: an exact solution


@pytest.mark.parametrize("dx", [0.02, 0.01, 0.005])
def test_at_resolution_sets_dx_t_end_buffer_and_bed_top(dx):
    case = get_case("flushing")
    scene = case.build_scene(dx)
    assert scene.dx == dx and scene.t_end == case.t_end
    (outlet,) = scene.outlets
    assert outlet.buffer == pytest.approx(3 * dx)
    assert outlet.buffer > 2 * scene.h_over_dx * dx             # longer than the support
    water, sediment = scene.phases
    for phase in (water, sediment):                              # the buffer's regions follow
        assert phase.regions[1].upper[0] == pytest.approx(L + 3 * dx)
    assert all(r.upper[1] == pytest.approx(0.16) for r in sediment.regions)
    hole = [p for p in scene.walls.polyline if p[0] > L]            # the hole's floor and ceiling
    assert len(hole) == 2 and all(p[0] == pytest.approx(L + 6 * dx) for p in hole)
    (xw, _), (xs, _) = phase_particles(scene)                     # no overlap at any dx
    assert xs[:, 1].max() + dx / 2 == pytest.approx(0.16)         # bed surface 0.16 m
    assert xw[:, 1].min() - dx / 2 == pytest.approx(0.16)
    assert xw[:, 1].max() + dx / 2 == pytest.approx(0.8)          # water to 0.8 m
    assert case.build_scene(dx, ("numerics.t_end=2.5",)).t_end == 2.5


def test_at_resolution_keeps_the_default_scene_at_its_own_dx():
    """At dx = 0.01 m the rewrite changes only the bed's nominal top (0.165 -> 0.16 m,
    which the lattice rounds to anyway): the same particles as the scene as written."""
    case = get_case("flushing")
    raw, source, base = case.base_raw()
    from sphkit.scene import scene_from_dict
    plain = phase_particles(scene_from_dict(raw, source=source, base_dir=base))
    rewritten = phase_particles(case.build_scene(0.01))
    for (xa, va), (xb, vb) in zip(plain, rewritten):
        np.testing.assert_array_equal(xa, xb)
        np.testing.assert_array_equal(va, vb)


def test_profile_change_of_two_known_profiles():
    """a = 2 cm x / L on one column grid, b = 1 cm on another: |a - b| = 1 cm |2x/L - 1|,
    mean 0.5 cm over [0, L], max 1 cm (at both ends)."""
    xa = np.linspace(0.0, L, 17)
    xb = np.linspace(0.0, L, 42)
    ch = flushing.profile_change(xa, 0.02 * xa / L, xb, np.full_like(xb, 0.01))
    assert ch["l1_cm"] == pytest.approx(0.5, rel=1e-4)
    assert ch["max_cm"] == pytest.approx(1.0, rel=1e-12)
    same = flushing.profile_change(xa, 0.02 * xa / L, xb, 0.02 * xb / L)
    assert same["l1_cm"] == pytest.approx(0.0, abs=1e-12) and same["max_cm"] == pytest.approx(0.0, abs=1e-12)


def test_profile_change_holds_the_end_columns_flat():
    """A profile is linear between column centres and flat beyond the end ones. a = 0;
    b = 1 cm at x = 0.1 m, 3 cm at 0.3 m: |a - b| is 1 cm on [0, 0.1], 1-3 cm on [0.1, 0.3],
    3 cm on [0.3, L]: mean (0.1 x 1 + 0.2 x 2 + 0.11 x 3) / 0.41 = 2.0244 cm, max 3 cm."""
    ch = flushing.profile_change([0.05, 0.3], [0.0, 0.0], [0.1, 0.3], [0.01, 0.03])
    assert ch["l1_cm"] == pytest.approx(0.83 / 0.41, rel=1e-3) and ch["max_cm"] == pytest.approx(3.0)


def test_eroded_area_counts_lowering_only():
    """delta = 1 cm sin(2 pi x / L): the lowering half has area 1 cm L / pi; the raised
    half (deposition) does not count."""
    x = np.linspace(0.0, L, 400)
    area = flushing.eroded_area(x, 0.01 * np.sin(2 * np.pi * x / L))
    assert area == pytest.approx(0.01 * L / math.pi, rel=1e-4)


def _row(dx, delta, status="completed", variant="default"):
    x = np.linspace(0.0, L, 9)
    return {"dx": dx, "variant": variant, "status": status, "metrics": {"eroded_area_cm2": 1.0},
            "ladder_data": {"x": x.tolist(), "delta": [delta] * len(x)}}


def test_ladder_metrics_compare_each_point_with_the_next_finer():
    case = get_case("flushing")
    rows = [_row(0.02, 0.04), _row(0.01, 0.01), _row(0.005, 0.02), _row(0.01, 0.0, variant="other")]
    out = ladder_metrics(case, rows)
    by = {(r["variant"], r["dx"]): r for r in out}
    coarse, mid, fine = by["default", 0.02], by["default", 0.01], by["default", 0.005]
    assert coarse["metrics"]["profile_change_l1_cm"] == pytest.approx(3.0)      # 4 cm vs 1 cm
    assert coarse["metrics"]["profile_change_max_cm"] == pytest.approx(3.0)
    assert coarse["metrics"]["eroded_area_change"] == pytest.approx(3.0)        # V 4x
    assert coarse["compared_with_dx"] == 0.01
    assert mid["metrics"]["profile_change_l1_cm"] == pytest.approx(1.0)         # 1 cm vs 2 cm
    assert mid["metrics"]["eroded_area_change"] == pytest.approx(0.5)
    assert "profile_change_l1_cm" not in fine["metrics"]                         # the finest
    assert "profile_change_l1_cm" not in by["other", 0.01]["metrics"]             # alone in its variant
    assert all("profile_change_l1_cm" not in r["metrics"] for r in rows)          # inputs untouched


def test_ladder_metrics_skip_a_failed_neighbour():
    case = get_case("flushing")
    out = ladder_metrics(case, [_row(0.02, 0.03), _row(0.01, 0.0, status="failed"), _row(0.005, 0.01)])
    assert out[0]["compared_with_dx"] == 0.005
    assert out[0]["metrics"]["profile_change_l1_cm"] == pytest.approx(2.0)
    assert "profile_change_l1_cm" not in out[1]["metrics"]


def test_ladder_metrics_leave_other_cases_alone():
    rows = [_row(0.02, 0.04), _row(0.01, 0.01)]
    assert ladder_metrics(get_case("sod"), rows) is rows


def test_study_t_end_option_is_checked():
    res = CliRunner().invoke(main, ["study", "flushing", "--t-end", "0"])
    assert res.exit_code == 2 and "--t-end" in res.output


def test_study_t_end_option_sets_every_run_s_end_time(monkeypatch):
    """--t-end T comes after the --set items, so it is the end time of every scene."""
    from sphkit.study import runner
    from sphkit.study.case import StudyError
    seen = {}

    def fake_run_study(case, dxs, vary, sets, **kwargs):
        seen["t_end"] = {case.build_scene(dx, sets).t_end for dx in dxs}
        raise StudyError("stopped by the test")

    monkeypatch.setattr(runner, "run_study", fake_run_study)
    res = CliRunner().invoke(main, ["study", "flushing", "--set", "numerics.t_end=3", "--t-end", "0.25"])
    assert res.exit_code == 2 and "stopped by the test" in res.output
    assert seen["t_end"] == {0.25}


@pytest.mark.slow
def test_two_point_flushing_study_end_to_end(tmp_path):
    """dx = 0.02 and 0.01 m to t = 0.05 s (~20 s with warm numba caches)."""
    study = run_study("flushing", (0.02, 0.01), sets=("numerics.t_end=0.05",), out=tmp_path,
                      workers=1, repeats=1, log=lambda line: None)
    coarse, fine = sorted(study.rows, key=lambda r: -r["dx"])
    assert coarse["status"] == fine["status"] == "completed"
    assert fine["t_reached"] == pytest.approx(0.05)
    assert coarse["compared_with_dx"] == 0.01
    assert math.isfinite(coarse["metrics"]["profile_change_l1_cm"])
    assert coarse["metrics"]["profile_change_max_cm"] >= coarse["metrics"]["profile_change_l1_cm"]
    assert "profile_change_l1_cm" not in fine["metrics"]
    assert len(fine["ladder_data"]["x"]) == len(fine["ladder_data"]["delta"]) > 10


def test_accuracy_page_renders_a_ladder_case_whose_finest_point_has_no_change():
    """docs.render on made-up flushing rows: the change per halving falls 2x per halving
    (p = 1) and the finest point, which has no finer neighbour, is left out of the fit."""
    from sphkit.study import docs
    from sphkit.study.runner import Study
    case = get_case("flushing")
    rows = []
    for dx in (0.02, 0.01, 0.005):
        rows.append({"case": "flushing", "variant": "default", "dx": dx, "key": f"d{dx}",
                     "status": "completed", "fluid_particles": int(0.33 / dx**2),
                     "particles": int(0.33 / dx**2), "steps": int(100 / dx), "wall_s": 10.0,
                     "first_step_s": 0.5, "step_s": 1e-3 / dx**3, "cpu_s": 5.0,
                     "particle_steps_per_s": 1e5, "peak_rss_mib": 200.0, "t_reached": case.t_end,
                     "cached": True, "process_s": 12.0, "finished_utc": "2026-01-01 00:00 UTC",
                     "metrics": {"eroded_area_cm2": 100.0, "max_lowering_cm": 10.0},
                     "ladder_data": {"x": [0.0, L], "delta": [0.0, 20.0 * dx]}})
    rows = ladder_metrics(case, rows)       # delta = 20 dx x / L: changes 10 dx x / L, mean 5 dx
    assert rows[0]["metrics"]["profile_change_l1_cm"] == pytest.approx(5 * 0.02 * 100, rel=1e-3)
    assert rows[1]["metrics"]["profile_change_l1_cm"] == pytest.approx(5 * 0.01 * 100, rel=1e-3)
    page = docs.render([Study(case, rows=rows)], elapsed=60.0, started="2026-01-01 00:00 UTC",
                       load=(1.0, 1.5), workers=1, threads=1, command="python -m sphkit.study.docs")
    assert "| [flushing](#flushing) | `profile_change_l1_cm` | 1.00 | -0.33 |" in page
    assert "(dx = 0.01) |" in page                          # the finest point with a change
    assert "halving dx divides `profile_change_l1_cm` by about 2.0" in page
    assert "nan" not in page.lower()
