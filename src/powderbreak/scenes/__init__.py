"""Scenes: a study described in a TOML file, parsed into typed, validated dataclasses, and
the variants of a scene (a sweep's grid, a fit's trials) built the same way."""

from .model import (Scene, SizeGrid, SweepSpec, Variant, build_variants, builtin_scene_names,
                    check_outputs, load_scene, output_names, parse_scene, parse_values,
                    scene_data, scene_from_data, with_changes)

__all__ = ["Scene", "SizeGrid", "SweepSpec", "Variant", "build_variants", "builtin_scene_names",
           "check_outputs", "load_scene", "output_names", "parse_scene", "parse_values",
           "scene_data", "scene_from_data", "with_changes"]
