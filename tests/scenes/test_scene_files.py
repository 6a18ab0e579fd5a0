"""Scene parsing: the bad-scene corpus, built-in scenes, overrides and defaults."""

import dataclasses
import math
import re
from pathlib import Path

import pytest

from powderbreak.cli import main
from powderbreak.errors import SceneError
from powderbreak.scenes import builtin_scene_names, load_scene, parse_scene

BAD = sorted((Path(__file__).parent / "bad").glob("*.toml"))


def _expected(path: Path) -> str:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# expect: "), f"{path.name} must say what it expects"
    return first[len("# expect: "):]


def test_corpus_is_not_empty():
    assert len(BAD) >= 15


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scene_gives_clear_error(path):
    with pytest.raises(SceneError) as err:
        load_scene(path)
    assert re.search(_expected(path), str(err.value)), str(err.value)


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scene_on_the_command_line_writes_nothing(path, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("powderbreak: error:")
    assert len(err.strip().splitlines()) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_missing_scene_file(tmp_path):
    with pytest.raises(SceneError, match="no such file and no built-in scene.*infant_formula"):
        load_scene(tmp_path / "nope.toml")
    with pytest.raises(SceneError, match=r"did you mean 'infant_formula'\?"):
        load_scene("infant_formul")


@pytest.mark.parametrize("name", builtin_scene_names())
def test_builtin_scenes_parse(name):
    scene = load_scene(name)
    assert scene.name == name and scene.outputs


def test_overrides_and_line_replacement():
    scene = parse_scene("""
outputs = ["flow"]
[parameters]
set = "report_table3"
material.young_modulus = 1e9
conditions.particle_speed = 20.0
line.pipe_radius = 0.025
[[parameters.line.segments]]
kind = "bend"
curvature_radius = 0.5
angle_deg = 45
[sizes]
count = 5
[drift]
drag = "schiller_naumann"
full_model_radii = [1e-5]
""")
    p = scene.parameters
    assert p.material.young_modulus == 1e9 and p.material.poisson_ratio == 0.3
    assert p.conditions.particle_speed == 20.0 and p.line.pipe_radius == 0.025
    assert len(p.line.segments) == 1 and p.line.segments[0].angle == pytest.approx(math.pi / 4)
    assert scene.options["drift"].drag == "schiller_naumann"
    assert scene.options["drift"].full_model_radii == (1e-5,)
    assert scene.options["wall_impact"].start_depth == 3.0      # defaults in one place
    assert len(scene.sizes.radii()) == 5
    assert scene.sizes.radii()[0] == pytest.approx(5e-6)        # from the parameter set


def test_outputs_are_deduplicated_in_order():
    scene = parse_scene('outputs = ["flow", "critical_energy", "flow"]')
    assert scene.outputs == ("flow", "critical_energy")


def test_sizes_with_an_explicit_unit_and_bare_si():
    um = parse_scene('outputs = ["inlet_psd"]\n[sizes]\nmin_um = 5\nmax_um = 500\ncount = 3\n'
                     '[inlet_psd]\nmedian_diameter_um = 150\n')
    si = parse_scene('outputs = ["inlet_psd"]\n[sizes]\nmin = 5e-6\nmax = 5e-4\ncount = 3\n'
                     '[inlet_psd]\nmedian_diameter = 1.5e-4\n')
    assert um.sizes == si.sizes
    assert um.options["inlet_psd"] == si.options["inlet_psd"]
    computed = parse_scene('outputs = ["line_transport"]\n[parameters]\nset = "report_table3"\n'
                           'conditions.particle_speed = "computed"\nconditions.solids_mass_flow = 0.2\n')
    c = computed.parameters.conditions
    assert c.particle_speed is None and c.solids_mass_flow == 0.2 and c.mass_loading is None


# --- valid inputs that were once refused, and files named by a scene -------------------------

def test_a_scene_file_with_a_bom_and_an_awkward_name_loads(tmp_path):
    from powderbreak.scenes import load_scene
    path = tmp_path / "Linie 3 Trocknung ä.toml"
    path.write_bytes(b"\xef\xbb\xbf" + 'outputs = ["critical_energy"]\nfigures = false\n'.encode())
    scene = load_scene(path)
    assert scene.name == "Linie_3_Trocknung_a"          # a safe output folder name


def test_a_solid_structure_over_the_hollow_parameter_set():
    scene = parse_scene('outputs = ["corrected_energy"]\n[parameters.structure]\n'
                        'kind = "solid"\n')
    s = scene.parameters.structure
    assert s.kind == "solid" and s.wall_thickness_ratio is None


PSD = "size_um,volume_percent\n10,5\n20,15\n50,40\n100,30\n200,10\n"


def test_a_size_file_is_read_from_the_scene_folder_and_its_content_keys_the_cache(
        tmp_path, monkeypatch):
    from powderbreak.pipeline import run_scene
    from powderbreak.scenes import load_scene
    study = tmp_path / "study"
    study.mkdir()
    (study / "psd.csv").write_bytes(b"\xef\xbb\xbf" + PSD.encode())     # Excel's CSV UTF-8
    (study / "scene.toml").write_text('outputs = ["inlet_psd"]\nfigures = false\n'
                                      '[inlet_psd]\ndistribution = "csv"\n'
                                      'csv_file = "psd.csv"\n', encoding="utf-8")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)                         # run from another folder
    cache = tmp_path / "cache"
    d50 = lambda run: run.results["inlet_psd"].quantities["inlet_d50"].value
    first = run_scene(load_scene(study / "scene.toml"), cache_dir=cache, progress=False)
    again = run_scene(load_scene(study / "scene.toml"), cache_dir=cache, progress=False)
    assert again.cached["inlet_psd"] and d50(again) == d50(first)
    (study / "psd.csv").write_text(PSD.replace("50,40\n100,30", "50,20\n100,50"),
                                   encoding="utf-8")
    edited = run_scene(load_scene(study / "scene.toml"), cache_dir=cache, progress=False)
    assert not edited.cached["inlet_psd"] and d50(edited) > d50(first)
    uncached = run_scene(load_scene(study / "scene.toml"), use_cache=False, progress=False)
    assert d50(uncached) == d50(edited)


def test_old_bulk_density_options_say_where_they_moved():
    """Every former option of the bulk-density stage that is a property of the powder now is
    an error naming the old key, its new place and the line to write there; writing that line
    in [parameters.powder] gives the same value."""
    from powderbreak.parameter_sets import PARAMETER_SETS
    from powderbreak.stages.bulk_density import MOVED_OPTIONS
    powder = PARAMETER_SETS["report_table3"].powder
    # every powder field but the primary and vacuole sizes, which came in with the agglomerate
    # fragments and the air their cracks open
    assert set(MOVED_OPTIONS) == ({f.name for f in dataclasses.fields(powder)}
                                  - {"primary_diameter", "vacuole_diameter"})
    for old, new in MOVED_OPTIONS.items():
        value = getattr(powder, old) * 0.9
        with pytest.raises(SceneError) as err:
            parse_scene(f'outputs = ["bulk_density"]\n[bulk_density]\n{old} = {value!r}\n')
        msg = str(err.value)
        assert msg.startswith(f"bulk_density.{old}: no longer an option") and new in msg, msg
        line = re.search(r"write `(.+?)` in a \[(.+?)\] table", msg)
        assert line and line.group(2) == "parameters.powder", msg
        scene = parse_scene(f'outputs = ["bulk_density"]\n[{line.group(2)}]\n{line.group(1)}\n')
        assert getattr(scene.parameters.powder, old) == value
    with pytest.raises(SceneError, match=r"bulk_density.cohesion_m: no longer an option.*"
                                         r"parameters.powder.cohesion_m"):
        parse_scene('outputs = ["flow"]\nbulk_density.cohesion_m = 2.0\n')   # even unplanned


def test_powder_overrides_reach_the_parameter_set():
    scene = parse_scene('outputs = ["bulk_density"]\n[parameters]\nset = "report_table3"\n'
                        'powder.solid_density = 1500.0\npowder.occluded_air = 1e-4\n')
    p = scene.parameters.powder
    assert (p.solid_density, p.occluded_air, p.monosized_packing) == (1500.0, 1e-4, 0.30)
    with pytest.raises(SceneError, match=r"parameters.powder.occluded_air = -1e-05: allowed "
                                         r"range \[0, 0.01\]"):
        parse_scene('outputs = ["bulk_density"]\n[parameters.powder]\noccluded_air = -1e-5\n')


def test_a_size_file_with_volume_wider_than_the_pipe_is_refused_at_check(tmp_path):
    """A measured class wider than the pipe holding volume is no particle that can be
    conveyed (a unit slip in the file, most often): refused when the scene is read, with the
    share of the volume; the same file below the pipe's width is read."""
    (tmp_path / "big.csv").write_text("size_um,volume_percent\n100,20\n200,30\n2000000,50\n")
    (tmp_path / "fine.csv").write_text("size_um,volume_percent\n100,20\n200,30\n2000,50\n")
    scene = ('outputs = ["inlet_psd"]\n[inlet_psd]\ndistribution = "csv"\n'
             'csv_file = "{}"\n')
    (tmp_path / "big.toml").write_text(scene.format("big.csv"))
    (tmp_path / "fine.toml").write_text(scene.format("fine.csv"))
    with pytest.raises(SceneError, match=r"big\.csv'?: 16\.3 % of the volume lies in classes "
                                         r"wider than the pipe \(diameter 0\.1 m\)"):
        load_scene(tmp_path / "big.toml")
    assert load_scene(tmp_path / "fine.toml").outputs == ("inlet_psd",)


def test_a_changed_scene_keeps_the_listed_figures_its_stages_still_draw():
    """A variant (a sweep's, a fit's) that no longer runs a listed figure's stage is a valid
    scene: the list keeps what the new plan draws, or none; a list the changes set is kept."""
    from powderbreak.scenes.model import with_changes
    default = load_scene("infant_formula")
    hertz = with_changes(default, {"outputs": ["critical_energy"]})
    assert hertz.figure_names == ("hertz_axis_stress",)
    assert hertz.parsed["figures"] == ["hertz_axis_stress"]
    flow = with_changes(default, {"outputs": ["flow"]})
    assert flow.figures is False and flow.figure_names is None
    with pytest.raises(SceneError, match="figures\\[0\\] = 'bulk_density': a figure of stage"):
        with_changes(default, {"outputs": ["flow"], "figures": ["bulk_density"]})
