"""Camera: 2D runs flat (x right, y up, looking down -z at the domain), 3D runs in an
oblique orbit view. The box framed is the scene's ``[domain]`` grown to hold the first
frame's particles (wall layers may lie outside the domain).

``setup_camera`` sets the server's initial camera (also the "reset view" target) for a
typical 16:10 window; ``fit_client`` refits a connected client to its actual window size,
leaving room for the GUI panel on the right.
"""
from __future__ import annotations

import math
import time

import numpy as np

FOV = math.radians(50.0)
PANEL_PX = 400          # width of viser's control panel ("large") plus its margin
MARGIN = 1.08           # the domain fills 1/MARGIN of the free view
SETTLE = 3.0            # s after connecting during which a new window size always refits


def domain_box(source, points: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    box = source.domain()
    if points is not None and len(points):
        lo, hi = points.min(axis=0).astype(np.float64), points.max(axis=0).astype(np.float64)
        box = (lo, hi) if box is None else (np.minimum(box[0], lo), np.maximum(box[1], hi))
    return box if box is not None else (np.zeros(3), np.ones(3))


def view(box, dim: int, width_px: int = 1280, height_px: int = 800):
    """(position, look_at, up) that frame ``box`` in a ``width_px`` x ``height_px`` window."""
    lo, hi = box
    centre, size = (lo + hi) / 2, hi - lo
    panel = PANEL_PX if width_px > 2 * PANEL_PX else 0
    free_aspect = (width_px - panel) / max(height_px, 1)
    if dim <= 2:
        w = max(size[0], 1e-9)
        h = max(size[1], 0.25 * w)             # 1D runs: a strip along x
        half = 0.5 * MARGIN * max(h, w / free_aspect)
        dist = half / math.tan(FOV / 2)
        shift = panel / 2 * (2 * half / max(height_px, 1))   # world units
        look = np.array([centre[0] + shift, centre[1], 0.0])
        return look + np.array([0.0, 0.0, dist]), look, np.array([0.0, 1.0, 0.0])
    radius = 0.5 * float(np.linalg.norm(size)) or 1.0
    dist = MARGIN * radius / math.sin(FOV / 2 * min(free_aspect, 1.0))
    direction = np.array([0.55, -0.7, 0.45]) / np.linalg.norm([0.55, -0.7, 0.45])
    return centre + dist * direction, centre, np.array([0.0, 0.0, 1.0])


def _apply(cam, position, look, up, dist) -> None:
    cam.fov = FOV
    cam.near, cam.far = dist * 1e-3, dist * 100.0
    cam.position = position      # a client camera moves its look_at along: set it last
    cam.look_at = look


def setup_camera(server, source, points: np.ndarray | None) -> None:
    box = domain_box(source, points)
    position, look, up = view(box, source.dim)
    server.scene.set_up_direction("+y" if source.dim <= 2 else "+z")
    server.initial_camera.up = up
    _apply(server.initial_camera, position, look, up, float(np.linalg.norm(position - look)))

    @server.on_client_connect
    def _(client) -> None:
        _ClientFit(client, box, source.dim)


class _ClientFit:
    """Fits one client's camera to its window; refits when the window size changes (the
    first size a client reports may precede its layout) unless the user moved the camera."""

    def __init__(self, client, box, dim: int):
        self.box, self.dim = box, dim
        self.size, self.pose = None, None
        self.t0 = time.monotonic()
        self.fit(client.camera)
        client.camera.on_update(self.fit)

    def _moved(self, cam) -> bool:
        if self.pose is None or time.monotonic() - self.t0 < SETTLE:
            return False
        tol = 1e-3 * float(np.linalg.norm(self.pose[0] - self.pose[1]))
        return not (np.allclose(cam.position, self.pose[0], atol=tol)
                    and np.allclose(cam.look_at, self.pose[1], atol=tol))

    def fit(self, cam) -> None:
        size = (cam.image_width, cam.image_height)
        if size == self.size or self._moved(cam):
            return
        self.size = size
        position, look, up = view(self.box, self.dim, *size)
        cam.up_direction = up
        _apply(cam, position, look, up, float(np.linalg.norm(position - look)))
        self.pose = (position, look)
