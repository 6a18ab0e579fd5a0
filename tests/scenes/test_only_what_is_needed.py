"""Every built-in scene plans only what its outputs need, and imports only what it plans:
no scikit-fem or meshio without a finite-element stage, no matplotlib without figures."""

import os
import subprocess
import sys
import textwrap

import pytest

from powderbreak.pipeline import plan_scene
from powderbreak.scenes import builtin_scene_names, load_scene
from powderbreak.stages import STAGES

HEAVY = ("skfem", "meshio", "matplotlib")


def _needs_fem(plan):
    return any(STAGES[n].heavy_imports for n in plan.order)


@pytest.mark.parametrize("name", builtin_scene_names())
def test_plan_is_the_closure_of_the_outputs(name):
    scene = load_scene(name)
    plan = plan_scene(scene)
    provided = {out for n in plan.order for out in STAGES[n].provides}
    assert set(scene.outputs) <= provided
    # nothing planned that no requested output depends on: drop any stage and some output of
    # the scene, or a requirement of a planned stage (with the scene's options: e.g. the
    # finite-element energy of fracture_rate needs corrected_energy), goes missing
    for stage in plan.order:
        rest = {out for n in plan.order if n != stage for out in STAGES[n].provides}
        needed = set(scene.outputs) | {r for n in plan.order if n != stage
                                       for r in plan.requires[n]}
        assert not needed <= rest, f"{stage} is planned but not needed"
    assert set(plan.skipped) == set(STAGES) - set(plan.order)


LIGHT = [n for n in builtin_scene_names() if not _needs_fem(plan_scene(load_scene(n)))]


@pytest.mark.slow
@pytest.mark.parametrize("name", LIGHT)
def test_light_scenes_import_no_finite_elements(name, tmp_path):
    """Run cold without figures (the stages import no finite elements and no matplotlib),
    then with figures from the same cache (drawing them imports matplotlib, still no finite
    elements): each in a fresh process. On 9 sizes: what a stage imports does not depend on
    the grid, and the scenes' own grids are run by tests/scenes/test_line_scenes.py."""
    for figures in (False, True):
        code = textwrap.dedent(f"""
            import sys
            from powderbreak.scenes import load_scene, with_changes
            from powderbreak.report import report_scene
            # the scene's own sweep (tests/scenes/test_plant_line.py) is not what is checked:
            # a changed scene has none
            scene = with_changes(load_scene({name!r}), {{"figures": {figures},
                                                        "sizes.count": 9}}, source="test")
            # one process, so that what the stages and figures import is imported here
            run = report_scene(scene, {str(tmp_path / 'out')!r}, progress=False, jobs=1).run
            assert tuple(run.results) == run.plan.order, (tuple(run.results), run.plan.order)
            assert all(run.cached.values()) is {figures}, run.cached   # the second: warm
            print("IMPORTED", sorted(m for m in {HEAVY!r} if m in sys.modules))
        """)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env={**os.environ, "POWDERBREAK_CACHE": str(tmp_path / "cache")})
        assert out.returncode == 0, out.stderr[-3000:]
        expected = ["matplotlib"] if figures else []
        assert f"IMPORTED {expected}" in out.stdout, (figures, out.stdout)
