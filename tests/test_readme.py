"""The README's examples are tests: its scene parses and plans, its Python snippet runs."""

import re
from pathlib import Path

import numpy as np
import pytest

from powderbreak.pipeline import plan_scene
from powderbreak.scenes import parse_scene

README = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")


def _blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def test_two_commands_near_the_top():
    bash = _blocks("bash")
    assert bash[0].strip() == "python3 -m pip install . && powderbreak run"
    assert bash[1].strip() == 'python3 -m pip install -e ".[test]" && python3 -m pytest'
    ci = (Path(__file__).parents[1] / ".ci" / "run").read_text()
    assert bash[1].strip() in ci


def test_readme_scene_is_valid():
    (toml,) = _blocks("toml")
    scene = parse_scene(toml)
    assert scene.name == "fast_conveying"
    assert plan_scene(scene).order == ("flow", "drift", "hertz", "inlet_psd", "line_transport",
                                       "wall_impact", "energy_regime")
    assert "stress_depth" in plan_scene(scene).skipped


@pytest.mark.slow
def test_readme_python_snippets_run(default_correction_table, monkeypatch):
    """The README's snippets run and give the numbers it states; the correction table comes
    from the session's disk cache (built once by the fixture), never from a module global an
    earlier test left, so the test takes the same time alone and in the suite."""
    first, second, _ = _blocks("python")
    namespace = {}
    exec(compile(first, "README.md", "exec"), namespace)
    corrected = eval(second.strip(), namespace)
    p = namespace["p"]
    base = namespace["hertz"].critical_energy(50e-6, 50e-6, p.material)
    assert float(base) == pytest.approx(3.37e-22, rel=2e-3)        # the README's (5.8)
    e_star = float(namespace["hertz"].effective_modulus_from_pair(p.material))
    wall = 1.0 if p.structure.kind == "solid" else p.structure.wall_thickness_ratio
    c = default_correction_table.correction(wall, p.material.contact_yield_stress / e_star)
    assert float(corrected / base) == pytest.approx(c, rel=1e-12)
    sol = namespace["sol"]
    # the README says the SI solution is in SI: the force in N (5.2), stresses in Pa at
    # depths in m, the solver's units one attribute away
    assert sol.force == pytest.approx(2 / 3 * 3.141592653589793 * (0.5e-6) ** 2 * 5e5, rel=1e-3)
    vm = sol.axis_stress([0.0, 0.25e-6]).von_mises()
    assert 0.1 * 5e5 < vm.max() < 2 * 5e5
    np.testing.assert_allclose(sol.nondimensional.axis_stress([0.0, 0.005]).von_mises() * 5e5,
                               vm, rtol=1e-12)


def test_readme_finite_strain_snippet_runs():
    """The README's finite-strain snippet runs: a shell of t/a = 0.2 pressed to 15 % strain,
    its force rising, softer than a solid sphere (Hertz's force at the last approach)."""
    import numpy as np

    from powderbreak import hertz
    *_, third = _blocks("python")
    namespace = {}
    exec(compile(third, "README.md", "exec"), namespace)
    levels = namespace["path"].levels
    force = np.array([lv.force for lv in levels])
    assert np.all(np.diff(force) > 0)
    assert force[-1] < float(hertz.contact_force(0.15, 1.0, 1 / (1 - 0.3**2)))


def test_calibration_commands_are_the_tested_ones():
    """The README's calibration commands are the ones the calibration tests run."""
    assert 'powderbreak fit synthetic_plant --holdout "30 m/s"' in README
    assert "powderbreak compression synthetic_agglomerates" in README
    tests = (Path(__file__).parent / "calibration" / "test_campaign_fit.py").read_text()
    assert '["fit", "synthetic_plant", "--holdout", "30 m/s"' in tests


def test_readme_size_distribution_example_reads(tmp_path):
    """The CSV the README documents is read as it says: five classes summing to 100 %."""
    import numpy as np

    from powderbreak.psd_files import read_size_distribution
    (csv,) = _blocks("csv")
    path = tmp_path / "psd.csv"
    path.write_text(csv, encoding="utf-8")
    m = read_size_distribution(path)
    assert m.form.startswith("canonical")
    # upper class bounds in µm → metres; cumulative fraction from the class shares
    np.testing.assert_allclose(m.edges[1:], [10e-6, 20e-6, 50e-6, 100e-6, 200e-6])
    np.testing.assert_allclose(m.cumulative[1:], [0.005, 0.05, 0.35, 0.8, 1.0])


def test_readme_layout_table_matches_the_tree():
    """Every path the Layout table names exists, every module and package of the package is
    named, and each sits in the layer tests/test_layering.py declares for it."""
    from test_layering import LAYERS, layer
    text = README
    table = text[text.index("## Layout"):text.index("## Where the report is corrected")]
    root = Path(__file__).parents[1]
    named = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or not cells[1].startswith("`"):
            continue
        paths = re.findall(r"`([^`]+)`", cells[1])
        first = Path(paths[0])
        for p in paths:
            path = Path(p) if "/" in p.rstrip("/") or p.endswith("/") else first.parent / p
            assert (root / path).exists(), f"README Layout names {path}, which is not there"
            named[path.as_posix().rstrip("/")] = cells[0]
    package = root / "src" / "powderbreak"
    for entry in package.iterdir():
        if entry.name.startswith(("__", ".")) or not (entry.suffix == ".py" or entry.is_dir()):
            continue
        key = (entry.relative_to(root)).as_posix()
        assert key in named, f"README Layout does not name {key}"
        module = entry.stem if entry.suffix == ".py" else entry.name
        assert named[key] == LAYERS[layer(module)][0], (key, named[key])


def test_the_default_scene_draws_what_the_readme_says():
    """The figures of the default scene's answers, 11 of its stages' 20 (the README), each of
    the others named in the scene's comment."""
    from powderbreak.pipeline.questions import QUESTIONS
    from powderbreak.scenes import load_scene
    scene = load_scene("infant_formula")
    order = plan_scene(scene).order
    every = [f for s in order for f in scene.stages[s].figure_names]
    answered = {q.name for s in order for q in scene.stages[s].answers}
    shown = {f for q in QUESTIONS.values() if q.name in answered for f in q.figures}
    assert set(scene.figure_names) == shown
    assert f"({len(scene.figure_names)} of its stages' {len(every)})" in " ".join(README.split())
    left_out = [f for f in every if not scene.draws(f)]
    assert len(left_out) == 9 and all(f in scene.text for f in left_out)
