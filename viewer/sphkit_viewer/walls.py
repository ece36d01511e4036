"""Walls: the wall particles (phase ``"walls"``) drawn grey in their own point cloud.

The wall cloud is re-sent only when the wall particles move, so a replay pushes one point
cloud (the fluid) per frame. Hook for later: ``add_scene_geometry`` will draw the walls'
meshes and polylines from the scene (``[walls]`` boxes, STL meshes) once the scene exposes
them; the particles stay available as a toggle.
"""
from __future__ import annotations

import numpy as np

from .colors import WALL_GREY


def add_scene_geometry(scene_api, scene: dict) -> list:
    """HOOK: add wall meshes/polylines described by ``scene`` (the parsed scene TOML) to
    ``scene_api`` under ``/walls/geometry`` and return their handles. Not implemented yet:
    walls are shown by their particles only."""
    return []


class Walls:
    """The grey wall-particle cloud plus (later) the scene's wall geometry."""

    def __init__(self, scene_api, scene: dict):
        self.scene_api = scene_api
        self.cloud = None
        self._points: np.ndarray | None = None
        self.geometry = add_scene_geometry(scene_api, scene)

    def update(self, points: np.ndarray, *, point_size: float, visible: bool) -> None:
        """Show ``points`` (N, 3) as the wall particles (sent only if they changed)."""
        if self.cloud is None:
            if not len(points):
                return
            self.cloud = self.scene_api.add_point_cloud(
                "/walls/particles", points, colors=WALL_GREY, point_size=point_size,
                point_shape="circle", precision="float32", point_shading="flat")
            self._points = points.copy()
        elif self._points is None or not np.array_equal(points, self._points):
            self.cloud.points = points
            self._points = points.copy()
        self.cloud.point_size = point_size
        self.cloud.visible = visible and len(points) > 0
