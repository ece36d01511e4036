"""The gauge samples of a run file: ``/sphkit/gauges/<name>`` (attrs ``position`` and
``n_samples``; growable datasets ``time`` and one per quantity).

A :class:`GaugeBuffer` holds the samples given since the last write. The writer
(:class:`sphkit.io.vtkhdf.RunWriter`) appends them in two phases inside its own HDF5
session: :meth:`GaugeBuffer.write_data` puts the samples beyond the committed counts,
:meth:`GaugeBuffer.commit_counts` then raises ``n_samples``. A reader trusts only the
first ``n_samples`` rows, so a write cut between the phases leaves the gauges as they
were committed (the file's kill -9 guarantee, module docstring of sphkit.io.vtkhdf).
"""
from __future__ import annotations

import numpy as np

from .layout import growable, put


class GaugeBuffer:
    """Samples of the gauges of one run (dimension ``dim``) not yet on disk, and what is
    on disk: ``committed`` maps name -> {"position", "shapes", "n"} (read back by
    :func:`sphkit.io.resume.truncate_run` when a run resumes)."""

    def __init__(self, dim: int, committed: dict):
        self.dim = dim
        self._gauges = committed              # name -> {"position", "shapes", "n"[, "new"]}
        self._buffer: dict[str, dict] = {}    # name -> {"time": [...], "values": {q: [...]}}
        self.buffered = 0

    def add(self, name: str, *, position, time: float, values: dict) -> int:
        """Buffer one sample; returns the number of buffered samples.

        ``position`` (dim or 3 floats) is stored from the first sample and must not change;
        ``values`` maps quantity -> scalar or vector and must keep the same keys and shapes.
        """
        if not isinstance(name, str) or not name or "/" in name:
            raise ValueError(f"gauge name {name!r} is not allowed")
        pos = np.zeros(3)
        given = np.asarray(position, dtype=np.float64).ravel()
        if given.size not in (self.dim, 3):
            raise ValueError(f"gauge {name!r}: position must have {self.dim} or 3 components")
        pos[:given.size] = given
        vals = {}
        for q, v in values.items():
            if not isinstance(q, str) or not q or "/" in q or q == "time":
                raise ValueError(f"gauge {name!r}: quantity name {q!r} is not allowed")
            arr = np.asarray(v, dtype=np.float64)
            if arr.ndim > 1:
                raise ValueError(f"gauge {name!r}: quantity {q!r} must be a scalar or a 1-D vector")
            vals[q] = arr
        shapes = {q: a.shape for q, a in vals.items()}
        info = self._gauges.get(name)
        if info is None:
            self._gauges[name] = info = {"position": pos, "shapes": shapes, "n": 0, "new": True}
        if not np.allclose(info["position"], pos, rtol=1e-12, atol=0.0):
            raise ValueError(f"gauge {name!r}: position changed from {info['position']} to {pos}")
        if shapes != info["shapes"]:
            raise ValueError(f"gauge {name!r}: quantities {shapes} differ from {info['shapes']}")
        buf = self._buffer.setdefault(name, {"time": [], "values": {q: [] for q in vals}})
        buf["time"].append(float(time))
        for q, a in vals.items():
            buf["values"][q].append(a)
        self.buffered += 1
        return self.buffered

    def write_data(self, groups) -> None:
        """Append the buffered samples beyond the committed counts into ``groups``
        (``/sphkit/gauges``), creating new gauges' groups; nothing is committed here."""
        for name, buf in self._buffer.items():
            info = self._gauges[name]
            if info.pop("new", False) or name not in groups:
                g = groups.require_group(name)
                g.attrs["position"] = info["position"]
                g.attrs["n_samples"] = np.int64(0)
                if "time" not in g:
                    growable(g, "time", np.float64)
                for q, shape in info["shapes"].items():
                    if q not in g:
                        growable(g, q, np.float64, ncomp=shape[0] if shape else 1)
            g = groups[name]
            n = info["n"]
            put(g["time"], n, buf["time"])
            for q, rows in buf["values"].items():
                put(g[q], n, np.stack(rows))

    def commit_counts(self, groups) -> None:
        """Raise each written gauge's ``n_samples`` (the commit) and empty the buffer."""
        for name, buf in self._buffer.items():
            info = self._gauges[name]
            info["n"] += len(buf["time"])
            groups[name].attrs["n_samples"] = np.int64(info["n"])
        self._buffer.clear()
        self.buffered = 0
