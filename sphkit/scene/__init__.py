"""Scenes: a plain description of what exists (no numerics).

Built from a TOML file (:func:`load_scene`) or from a dict in Python (:func:`scene_from_dict`);
validated on construction, with errors that name the file, the key and what was expected.
"""
from .errors import SceneError
from .load import builtin_scenes, load_scene, resolve_scene, scene_from_dict, apply_overrides
from .model import Gauge, Phase, Region, Scene, Walls

__all__ = [
    "SceneError", "Scene", "Phase", "Region", "Walls", "Gauge", "load_scene",
    "scene_from_dict", "builtin_scenes", "resolve_scene", "apply_overrides",
]
