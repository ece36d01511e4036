"""Results file writer: one VTKHDF temporal PolyData file (``run.vtkhdf``) per run.

Contract
--------
The file is valid VTKHDF 2.x temporal PolyData (layout and HDF5 settings:
:mod:`sphkit.io.layout`), readable by ParaView >= 5.12 and VTK's ``vtkHDFReader``: every
frame (time step) is one partition of N points with one vertex cell per point; N may change
from frame to frame. A frame without particles is allowed (its vertex offsets are padded so
that VTK >= 9.4, which locates offsets differently from the spec formula, still reads later
frames right). VTK shows a run with one frame as static data, and reports an error for a run
with no frame yet. Beside it, the ``/sphkit`` group holds what VTK does not know: the scene
TOML text, the plan JSON, units, per-frame ``time``/``dt``/``step``, run totals (attributes),
gauges, text tables, and the wall geometry (:mod:`sphkit.io.walls`, also written to a VTKHDF
file of its own beside the run for ParaView).

Crash and live-reading guarantee
--------------------------------
The writer never keeps the HDF5 file open between calls: each ``write_frame`` opens the file
(append mode), writes, and closes it, in three flushed phases:

1. bulk data (points, point data, vertex cells, per-partition counts, ``/sphkit/frames``,
   buffered gauge samples) beyond the committed counters;
2. the per-step offsets in ``/VTKHDF/Steps`` and the gauge sample counts;
3. the commit: attribute ``/VTKHDF/Steps@NSteps``.

Readers trust ``NSteps`` (and drop any trailing frame whose offsets are inconsistent), so a
run killed (``kill -9``) between writes keeps every frame whose ``write_frame`` returned,
bit-identical, and a viewer reading while the run writes sees a consistent prefix of frames.
Limit: a kill *during* the few milliseconds of an HDF5 flush can leave the library's
metadata half-written; the frames are then usually still readable but this is not
guaranteed. Frames survive a process kill, not a power loss (no fsync per frame).
Gauge samples are buffered in memory and written with the next frame (or on ``close``), so
a kill loses the samples taken since the last frame. There must be one writer only (the
runner holds :class:`sphkit.io.lock.RunLock` on the folder).

Failed writes (full disk)
-------------------------
A write that fails (``ENOSPC``, ``EFBIG`` beyond ``RLIMIT_FSIZE``, any ``OSError``) happens
before the commit of phase 3, so the file keeps its last committed frame; the writer raises
:class:`RunWriteError` (naming the file and what failed) and refuses every later call,
including the gauge flush of ``close``, so that nothing else touches the file. Reopening it
with :meth:`RunWriter.resume` cuts the uncommitted rows away. Each frame stores the CRC-32
of its bytes (``/sphkit/frames/crc32``), checked by the reader.
"""
from __future__ import annotations

import gc
import io
import json
import os
import sys
from contextlib import contextmanager

import numpy as np

from .layout import (FORMAT_VERSION, LIBVER, POINT_CHUNK, RESERVED_ATTRS, STEP_CHUNK, TOPOLOGIES,
                     VTKHDF_VERSION,
                     attr_value, check_point_fields, coerce_field, create_layout, frame_crc,
                     open_h5, put, session, vertex_offsets_start, write_text)
from .gauges import GaugeBuffer
from .resume import truncate_run
from .space import RunWriteError, check_room, repair_eof
from .walls import WallData, check_walls, walls_path, write_group, write_vtkhdf

GAUGE_BUFFER_MAX = 4096  # buffered gauge samples that force a write even without a frame


class RunWriter:
    """Append frames and gauge samples to a run's ``run.vtkhdf`` (see module docstring).

    ``RunWriter(path, dim=..., scene_text=..., plan_json=..., units=..., point_fields=...)``
    creates a new file (``FileExistsError`` if it exists, unless ``overwrite=True``);
    ``RunWriter.resume(path, n_frames=k)`` reopens one. ``point_fields`` maps name ->
    (dtype, ncomponents), e.g. ``{"velocity": (np.float32, 3), "phase": (np.int32, 1)}``.
    ``walls``: the wall geometry (:class:`~sphkit.io.walls.WallData`, e.g. from
    :func:`sphkit.io.wall_source.plan_walls`), stored in ``/sphkit/walls`` and in the ParaView
    file :func:`~sphkit.io.walls.walls_path`; None: the scene has no wall geometry (a stale
    walls file of that name is removed). Not thread-safe; one writer per file.
    """

    def __init__(self, path, *, dim: int, scene_text: str, plan_json: str,
                 units: dict[str, str], point_fields: dict[str, tuple[np.dtype, int]],
                 overwrite: bool = False, compression: str | None = None,
                 walls: WallData | None = None):
        path = os.fspath(path)
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        if compression not in (None, "gzip"):
            raise ValueError(f"compression must be None or 'gzip', got {compression!r}")
        fields = check_point_fields(point_fields)
        if walls is not None:
            check_walls(walls, dim)
        json.loads(plan_json)  # must be valid JSON: the reader parses it
        if os.path.exists(path) and not overwrite:
            raise FileExistsError(f"{path} exists; refusing to overwrite it (pass overwrite=True)")
        parent = os.path.dirname(os.path.abspath(path))
        os.makedirs(parent, exist_ok=True)
        # Build the empty layout under a temporary name so that `path` never holds half a layout.
        tmp = path + ".creating"
        try:
            with open_h5(tmp, "w") as f:
                create_layout(f, dim, scene_text, plan_json, dict(units), fields, compression)
                write_group(f["sphkit"], walls)
            write_vtkhdf(walls_path(path), walls)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise
        self._init_state(path, dim, fields, n_frames=0, n_points=0, n_offsets=0,
                         last_start=-1, gauges={})

    # -- construction helpers ---------------------------------------------------------------
    def _init_state(self, path, dim, fields, *, n_frames, n_points, n_offsets, last_start,
                    gauges):
        self.path = path
        self.dim = dim
        self.point_fields = fields
        self._n_frames = n_frames          # committed frames (NSteps)
        self._n_points = n_points          # points in all committed frames
        self._n_offsets = n_offsets        # entries of Vertices/Offsets in committed frames
        self._last_start = last_start      # first point of the last committed frame (-1: none)
        self._gauges = GaugeBuffer(dim, gauges)    # committed on disk + buffered samples
        self._closed = False
        self._failed: RunWriteError | None = None
        self.library_failed = False       # an HDF5 write failed (not only the room check)
        # a new chunk of each per-point dataset may be allocated by any frame
        row = 12 + 16 + sum(d.itemsize * c for d, c in fields.values())
        self._chunk_bytes = POINT_CHUNK * row

    @classmethod
    def resume(cls, path, *, n_frames: int) -> "RunWriter":
        """Reopen a run for appending, keeping exactly its first ``n_frames`` frames.

        Frames after them, and gauge samples later than the time of frame ``n_frames - 1``
        (all samples if ``n_frames == 0``), are removed. The frame count is committed first,
        so a kill during the truncation still leaves a consistent file.
        ``ValueError`` if the file holds fewer than ``n_frames`` frames.
        """
        path = os.fspath(path)
        if not os.path.isfile(path):
            raise FileNotFoundError(f"no run file at {path}")
        self = cls.__new__(cls)
        try:
            repair_eof(path)            # a write that failed (full disk) may have cut the file
            with session(path) as f:
                state = truncate_run(f, n_frames)
        except ValueError:
            raise
        except Exception as exc:        # a damaged file: h5py raises OSError, KeyError, ...
            from .reader import RunFileError
            raise RunFileError(f"cannot resume {path}: the file is damaged "
                               f"({type(exc).__name__}: {exc})") from exc
        self._init_state(path, state["dim"], state["fields"], n_frames=n_frames,
                         n_points=state["n_points"], n_offsets=state["n_offsets"],
                         last_start=state["last_start"], gauges=state["gauges"])
        return self

    # -- public API -----------------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        """Number of frames committed to the file."""
        return self._n_frames

    def write_frame(self, *, time: float, step: int, dt: float, points: np.ndarray,
                    fields: dict[str, np.ndarray]) -> None:
        """Append one frame. ``points`` is (N, dim); ``fields`` must hold exactly the declared
        point fields, each (N,) or (N, ncomponents) (a 3-component field may be given as
        (N, 2) in 2D and is padded with zeros). ``ValueError`` naming the field otherwise.
        Buffered gauge samples are written in the same session. Returns once committed.
        """
        self._check_open()
        pts, data = self._validate_frame(points, fields)
        n, p0, count = self._n_frames, self._n_points, pts.shape[0]
        o0, c0, pad = vertex_offsets_start(n, self._n_offsets, self._last_start)
        offsets = np.concatenate([np.zeros(pad, np.int64), np.arange(count + 1, dtype=np.int64)])
        crc = frame_crc(pts, data.values())
        grow = self._growth(n, p0, count)
        with self._guard(f"writing frame {n} (t = {time:.6g} s)", grow), session(self.path) as f:
            root, steps, meta = f["VTKHDF"], f["VTKHDF/Steps"], f["sphkit"]
            # phase 1: bulk data, beyond what the committed counters reference
            put(root["Points"], p0, pts)
            for name, arr in data.items():
                put(root["PointData"][name], p0, arr)
            put(root["NumberOfPoints"], n, [count])
            verts = root["Vertices"]
            put(verts["Offsets"], o0, offsets)
            put(verts["Connectivity"], p0, np.arange(count, dtype=np.int64))
            put(verts["NumberOfCells"], n, [count])
            put(verts["NumberOfConnectivityIds"], n, [count])
            for topo in TOPOLOGIES[1:]:
                g = root[topo]
                put(g["Offsets"], n, [0])   # one (empty) partition per step
                put(g["NumberOfCells"], n, [0])
                put(g["NumberOfConnectivityIds"], n, [0])
            frames = meta["frames"]
            put(frames["time"], n, [time])
            put(frames["dt"], n, [dt])
            put(frames["step"], n, [step])
            if "crc32" in frames:
                put(frames["crc32"], n, [crc])
            self._gauges.write_data(meta["gauges"])
            f.flush()
            # phase 2: per-step offsets and gauge counts
            put(steps["Values"], n, [time])
            put(steps["PartOffsets"], n, [n])
            put(steps["NumberOfParts"], n, [1])
            put(steps["PointOffsets"], n, [p0])
            put(steps["CellOffsets"], n, [[c0, 0, 0, 0]])
            put(steps["ConnectivityIdOffsets"], n, [[p0, 0, 0, 0]])
            for name in data:
                put(steps["PointDataOffsets"][name], n, [p0])
            self._gauges.commit_counts(meta["gauges"])
            f.flush()
            # phase 3: commit
            steps.attrs["NSteps"] = np.int64(n + 1)
        self._n_frames, self._n_points = n + 1, p0 + count
        self._n_offsets, self._last_start = o0 + offsets.size, p0

    def append_gauge(self, name: str, *, position, time: float,
                     values: dict[str, float | np.ndarray]) -> None:
        """Buffer one gauge sample (:meth:`GaugeBuffer.add`); written with the next
        frame, on ``close``, or once GAUGE_BUFFER_MAX samples are buffered."""
        self._check_open()
        if self._gauges.add(name, position=position, time=time, values=values) >= GAUGE_BUFFER_MAX:
            self._flush_gauges()

    def set_attrs(self, **attrs) -> None:
        """Set run totals (``steps``, ``particles``, ``wall_seconds``, ...) as ``/sphkit``
        attributes: numbers, strings or 1-D numeric lists. Opens the file: call it at frame
        cadence or at the end, not every step."""
        self._check_open()
        clean = {}
        for key, value in attrs.items():
            if key in RESERVED_ATTRS:
                raise ValueError(f"attribute {key!r} is reserved")
            clean[key] = attr_value(key, value)
        with self._guard("writing the run totals"), session(self.path) as f:
            for key, value in clean.items():
                f["sphkit"].attrs[key] = value

    def set_text(self, name: str, text: str) -> None:
        """Store or replace the UTF-8 text dataset ``/sphkit/tables/<name>`` (e.g. a CSV
        table such as the bed profile). Opens the file: call it at frame cadence."""
        self._check_open()
        if not isinstance(name, str) or not name or "/" in name:
            raise ValueError(f"table name {name!r} is not allowed")
        with self._guard(f"writing table {name}", len(text.encode())), session(self.path) as f:
            write_text(f["sphkit"].require_group("tables"), name, text)

    def close(self) -> None:
        """Write buffered gauge samples; the writer is unusable afterwards. Idempotent."""
        if self._closed:
            return
        self._closed = True
        if self._failed is None:
            self._flush_gauges()

    def __enter__(self) -> "RunWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals ------------------------------------------------------------------------
    def _check_open(self):
        if self._closed:
            raise ValueError(f"RunWriter for {self.path} is closed")
        if self._failed is not None:
            raise RunWriteError(self.path, "writing after a failed write", None)

    @property
    def failed(self) -> RunWriteError | None:
        """The failed write that stopped the writer, or None."""
        return self._failed

    def _growth(self, n, p0, count) -> int:
        """Bytes frame ``n`` of ``count`` points starting at point ``p0`` may add to the
        file: the new chunks of the per-point datasets (uncompressed chunks are allocated
        whole), and of the per-frame datasets when ``n`` starts a chunk of them."""
        def chunks(rows):
            return -(-rows // POINT_CHUNK)
        new_chunks = chunks(p0 + count + n + 1) - chunks(p0 + n)
        grow = max(new_chunks, 0) * self._chunk_bytes
        if n % STEP_CHUNK == 0:
            grow += STEP_CHUNK * 8 * (40 + len(self.point_fields))
        return grow

    @contextmanager
    def _guard(self, what: str, grow: int = 0):
        """Check that ``grow`` bytes (plus a chunk of every growing dataset) fit, then turn
        an ``OSError`` (or the ``RuntimeError`` h5py raises for a failed flush) of the block
        into ``RunWriteError``; the writer stops."""
        try:
            check_room(self.path, grow)
        except OSError as exc:                    # nothing written: the file is intact
            self._failed = RunWriteError(self.path, what, exc)
            raise self._failed from exc
        # h5py prints (to sys.stderr and the unraisable hook) every object it fails to close
        # after a failed write: captured here, shown only if the block succeeds
        hook, unraisable, stderr = sys.unraisablehook, [], sys.stderr
        sys.unraisablehook, sys.stderr = unraisable.append, io.StringIO()
        try:
            yield
        except RunWriteError:
            raise
        except (OSError, RuntimeError) as exc:
            self._failed = RunWriteError(self.path, what, exc)
            self.library_failed = True
            exc.__traceback__ = None          # release the failed h5py objects now,
            gc.collect()                      # while their complaints are captured
            raise self._failed from exc
        finally:
            captured = sys.stderr.getvalue()
            sys.unraisablehook, sys.stderr = hook, stderr
            if self._failed is None:
                stderr.write(captured)
                for record in unraisable:
                    hook(record)

    def _validate_frame(self, points, fields):
        pts = np.asarray(points)
        if pts.ndim != 2 or pts.shape[1] != self.dim or pts.dtype.kind not in "fiu":
            raise ValueError(f"points: expected a real (N, {self.dim}) array, "
                             f"got shape {pts.shape} dtype {pts.dtype}")
        count = pts.shape[0]
        out_pts = np.zeros((count, 3), dtype=np.float32)
        out_pts[:, :self.dim] = pts
        missing = sorted(set(self.point_fields) - set(fields))
        extra = sorted(set(fields) - set(self.point_fields))
        if missing or extra:
            raise ValueError(f"point fields: missing {missing}, unexpected {extra}")
        data = {}
        for name, (dtype, ncomp) in self.point_fields.items():
            data[name] = coerce_field(name, fields[name], dtype, ncomp, count, self.dim)
        return out_pts, data

    def _flush_gauges(self):
        if not self._gauges.buffered:
            return
        with self._guard("writing gauge samples"), session(self.path) as f:
            meta = f["sphkit"]
            self._gauges.write_data(meta["gauges"])
            f.flush()
            self._gauges.commit_counts(meta["gauges"])


__all__ = ["RunWriter", "RunWriteError", "FORMAT_VERSION", "VTKHDF_VERSION", "LIBVER", "open_h5"]
