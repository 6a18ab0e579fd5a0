"""Scenes: a study described in a TOML file, parsed into typed, validated dataclasses."""

from .model import (Scene, SizeGrid, builtin_scene_names, load_scene, parse_scene,
                    scene_from_data)

__all__ = ["Scene", "SizeGrid", "builtin_scene_names", "load_scene", "parse_scene",
           "scene_from_data"]
