"""Gauge plots: `sphkit gauges RUN` draws every gauge's series and labels its peak."""
from __future__ import annotations

import numpy as np
from click.testing import CliRunner

from sphkit.cli import main
from sphkit.io import open_run
from sphkit.plots import plot_gauges
from sphkit.runner import run_scene
from sphkit.scene import load_scene


def test_gauge_plot_labels_the_peaks(tmp_path):
    scene = load_scene("hydrostatic-2d", ["numerics.dx=0.1", "numerics.t_end=0.2", "output.dt=0.1"])
    summary = run_scene(scene, tmp_path / "run")
    peaks = plot_gauges(summary.path, tmp_path / "g.png", time_unit=1.0, unit_label="s")
    png = (tmp_path / "g.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    with open_run(summary.path) as run:
        series = run.gauges()
    assert set(peaks) == {"bottom", "middle"}
    for name, (t, value) in peaks.items():
        assert value == np.nanmax(series[name]["pressure"])
    # the bottom gauge sits deeper, so its hydrostatic peak is larger
    assert peaks["bottom"][1] > peaks["middle"][1] > 0
    result = CliRunner().invoke(main, ["gauges", str(tmp_path / "run"), "--time-unit", "s"])
    assert result.exit_code == 0, result.output
    assert "bottom" in result.output and (tmp_path / "run" / "gauges.png").exists()
