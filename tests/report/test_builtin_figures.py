"""Every figure of every built-in scene, drawn and checked: the final drawing of each has no
text cut off at the figure's edge or overlapping another panel, and no marker cut by its
frame (the render's own check: ``layout_problems`` and ``clipped_markers``).

The scenes that other tests run in full (the default scene, report_regime, plant_regime,
solid_sphere_check, hollow_particles) run as shipped, except that a scene listing its figures
draws every figure of its stages here: their stages (and figures) come from the session's
cache when those tests ran first, and fill it for them otherwise. The two sweeps
(plant_air_speed, plant_long_line) run at their air speeds' ends and the line's own loading,
on a coarser grid with the fewest tracked entries: the data behind the figures changes, not
what is drawn."""

import tomllib
import warnings
from importlib import resources

import pytest

from powderbreak.report import report_scene
from powderbreak.plotting.figures import FigureDefectWarning
from powderbreak.scenes import builtin_scene_names, scene_from_data

_LOADING = 2.0          # the conditions.mass_loading of the agglomerates' parameter set
_COARSE = {"sizes": {"count": 5},
           "line_transport": {"entry_level_radial": 1, "entry_level_angular": 1,
                              "steps_per_pipe_radius": 4}}
_REDUCED = {"plant_air_speed": _COARSE, "plant_long_line": _COARSE}


def _reduced(name: str) -> dict:
    text = (resources.files("powderbreak.scenes") / "builtin" / f"{name}.toml").read_text(
        encoding="utf-8")
    data = tomllib.loads(text)
    if isinstance(data.get("figures"), list):
        data["figures"] = True          # every figure its stages draw, not only its choice
    if name in _REDUCED:
        for table, values in _REDUCED[name].items():
            data.setdefault(table, {}).update(values)
        vary = data["sweep"]["vary"]
        speeds = vary["parameters.conditions.air_speed"]
        vary["parameters.conditions.air_speed"] = [speeds[0], speeds[-1]]
        vary["parameters.conditions.mass_loading"] = [_LOADING]
    return data


_WITH_FIGURES = [n for n in builtin_scene_names() if _reduced(n).get("figures", True)]


def test_every_built_in_scene_with_figures_is_covered():
    from powderbreak.parameter_sets import PARAMETER_SETS
    from powderbreak.pipeline import plan_scene
    from powderbreak.stages import STAGES
    assert {"infant_formula", "plant_regime", "plant_air_speed", "plant_long_line",
            "hollow_particles"} <= set(_WITH_FIGURES)
    # and so every figure of every stage, the default scene's left-out ones too
    scenes = [scene_from_data(_reduced(n), default_name=n) for n in _WITH_FIGURES]
    drawn = {f for sc in scenes for st in plan_scene(sc).order
             for f in STAGES[st].figure_names if sc.draws(f)}
    assert drawn == {f for st in STAGES.values() for f in st.figure_names}
    assert set(_REDUCED) <= set(_WITH_FIGURES)
    assert PARAMETER_SETS["infant_formula_agglomerates"].conditions.mass_loading == _LOADING


@pytest.mark.slow
@pytest.mark.parametrize("name", _WITH_FIGURES)
def test_every_figure_of_a_built_in_scene_is_drawn_whole(name, tmp_path):
    scene = scene_from_data(_reduced(name), source=f"built-in scene {name!r}, reduced",
                            default_name=name)
    with warnings.catch_warnings():
        # the sweep figures are written by the report (figures.save): a defect warns there
        warnings.simplefilter("error", FigureDefectWarning)
        run = report_scene(scene, tmp_path / name, progress=False).run
    written = sorted(p.name for p in (tmp_path / name).glob("*.png"))
    assert written, f"{name}: no figure written"
    assert run.figure_defects == {}, run.figure_defects
