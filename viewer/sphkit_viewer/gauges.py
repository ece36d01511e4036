"""Gauge time series in the GUI (a uPlot chart) with a vertical marker at the current time.

The chart has three series: time, the chosen gauge quantity (a vector quantity is shown by
its magnitude) and the marker, two points at the current time spanning the y range. uPlot
breaks on NaN only when it auto-ranges, so both scales are set explicitly; NaN samples (a dry
gauge) then leave gaps. Long series are thinned to ``MAX_POINTS`` samples.
"""
from __future__ import annotations

import threading

import numpy as np

MAX_POINTS = 2000


def _series(rec: dict, quantity: str) -> np.ndarray:
    y = np.asarray(rec[quantity], dtype=np.float64)
    return np.linalg.norm(y, axis=1) if y.ndim == 2 else y


def _scaled_label(quantity: str, peak: float) -> tuple[str, float]:
    """Label and divisor that keep the axis numbers short (uPlot's y axis is narrow)."""
    if not 1e-2 <= peak < 1e4:
        exp = int(np.floor(np.log10(peak) / 3) * 3) if peak > 0 else 0
    else:
        exp = 0
    if exp == 0:
        return quantity, 1.0
    return f"{quantity} [x 1e{exp}]", 10.0 ** exp


class GaugePlot:
    """Gauge selector + chart; ``reload(gauges)`` on new data, ``set_time(t)`` per frame."""

    def __init__(self, gui, gauges: dict):
        self.gui = gui
        self._lock = threading.RLock()     # called from the render loop and GUI callbacks
        self.data: dict = {}
        self.t = 0.0
        self.note = gui.add_markdown("No gauges in this run.")
        self.gauge = gui.add_dropdown("gauge", ("-",), visible=False)
        self.quantity = gui.add_dropdown("quantity", ("-",), visible=False)
        zeros = np.zeros(2)
        self.plot = gui.add_uplot((np.array([0.0, 1.0]), zeros, zeros),
                                  ({"label": "t [s]"}, {"label": "-"}, {"label": "now"}),
                                  aspect=1.6, visible=False)
        self.gauge.on_update(lambda _: self._select())
        self.quantity.on_update(lambda _: self._draw())
        self.reload(gauges)

    def reload(self, gauges: dict) -> None:
        with self._lock:
            self._reload(gauges)

    def _reload(self, gauges: dict) -> None:
        self.data = gauges
        if not gauges:
            return
        self.note.visible = False
        self.gauge.visible = self.quantity.visible = True
        names = tuple(gauges)
        if tuple(self.gauge.options) != names:
            self.gauge.options = names
        self._select()

    def _select(self) -> None:
        with self._lock:
            self._select_locked()

    def _select_locked(self) -> None:
        rec = self.data.get(self.gauge.value)
        if rec is None:
            return
        qs = tuple(q for q in rec if q not in ("position", "time"))
        if qs and tuple(self.quantity.options) != qs:
            self.quantity.options = qs
            if "pressure" in qs:
                self.quantity.value = "pressure"
        self._draw()

    def set_time(self, t: float) -> None:
        self.t = float(t)
        self._draw()

    def _draw(self) -> None:
        with self._lock:
            self._draw_locked()

    def _draw_locked(self) -> None:
        rec = self.data.get(self.gauge.value)
        if rec is None or self.quantity.value not in rec:
            return
        t = np.asarray(rec["time"], dtype=np.float64)
        y = _series(rec, self.quantity.value)
        if len(t) > MAX_POINTS:
            stride = -(-len(t) // MAX_POINTS)
            t, y = t[::stride], y[::stride]
        finite = y[np.isfinite(y)]
        if len(t) == 0 or finite.size == 0:
            self.note.content = f"Gauge {self.gauge.value}: no finite {self.quantity.value} samples yet."
            self.note.visible = True
            self.plot.visible = False
            return
        self.note.visible = False
        label, scale = _scaled_label(self.quantity.value, float(np.abs(finite).max()))
        y, finite = y / scale, finite / scale
        lo, hi = float(finite.min()), float(finite.max())
        pad = 0.05 * (hi - lo) if hi > lo else max(abs(hi) * 0.05, 1e-12)
        lo, hi = lo - pad, hi + pad
        i = int(np.searchsorted(t, self.t))
        x = np.insert(t, [i, i], self.t)
        ys = np.insert(y, [i, i], np.nan)
        marker = np.full(len(x), np.nan)
        marker[i], marker[i + 1] = lo, hi
        xr = [float(min(t[0], self.t)), float(max(t[-1], self.t, t[0] + 1e-12))]
        scales = {"x": {"time": False, "auto": False, "range": xr},
                  "y": {"auto": False, "range": [lo, hi]}}
        series = ({"label": "t [s]"},
                  {"label": label, "stroke": "#1f77b4", "width": 1.5},
                  {"label": "now", "stroke": "#d62728", "width": 2})
        self.plot.data = (x, ys, marker)
        if self.plot.scales != scales:
            self.plot.scales = scales
        if tuple(self.plot.series) != series:
            self.plot.series = series
        self.plot.title = f"gauge {self.gauge.value}"
        self.plot.visible = True
