"""The line scenes end to end: which regime breaks particles, and the wall-impact switch."""

import json

import pytest

from powderbreak.cli import main
from powderbreak.pipeline import run_scene
from powderbreak.scenes import parse_scene


def summary(name, tmp_path):
    out = tmp_path / name
    assert main(["run", name, "--out", str(out), "--quiet"]) == 0
    return json.loads((out / "summary.json").read_text())


@pytest.mark.slow
def test_report_regime_breaks_almost_nothing_and_plant_regime_breaks_measurably(tmp_path):
    report, plant = summary("report_regime", tmp_path), summary("plant_regime", tmp_path)
    for s in (report, plant):
        assert all(c["passed"] for c in s["checks"])
        assert [x["name"] for x in s["stages_run"]][-3:] == ["fracture_rate", "psd_evolution",
                                                             "bulk_density"]
    r_rep = report["results"]
    r_pl = plant["results"]
    assert abs(r_rep["bulk_density"]["bulk_density_change_percent"]["value"]) < 0.1
    assert r_rep["fracture_rate"]["max_selection_rate"]["value"] == 0.0     # collisions: none
    assert r_pl["bulk_density"]["bulk_density_change_percent"]["value"] > 2.0
    assert r_pl["psd_evolution"]["d43_change"]["value"] < -0.05
    # why: the energy ratio to the critical energy
    assert r_pl["energy_regime"]["ratio_median"]["value"] > 1e3 * r_rep["energy_regime"]["ratio_median"]["value"]
    assert {"psd_along_line.png", "diameters_along_line.png", "bulk_density.png",
            "fracture_rate.png"} <= set(plant["figures"])


def _scene(extra):
    return parse_scene('outputs = ["fracture_rate"]\nfigures = false\n' + extra)


def test_wall_term_is_off_at_small_upsilon_and_dominant_at_large(tmp_path):
    small = run_scene(_scene("[sizes]\nmin = 5e-6\nmax = 2e-5\ncount = 6\n"
                             "[drift]\nfull_model_radii = [5e-6]\n"), write=False, progress=False)
    large = run_scene(_scene("[sizes]\ncount = 11\n[drift]\nfull_model_radii = [5e-6]\n"
                             "[fracture_rate]\nbreakage_model = \"vogel_peukert\"\n"),
                      write=False, progress=False)
    assert small.results["fracture_rate"].quantities["wall_term"].value == "off"
    assert "collisions dominate" in small.results["fracture_rate"].notes[0]
    assert large.results["fracture_rate"].quantities["wall_term"].value == "on"
    assert "Wall impacts dominate the breakage for radii ≥" in large.results["fracture_rate"].notes[0]


def test_line_without_bends_breaks_nothing(tmp_path):
    scene = parse_scene('outputs = ["bulk_density"]\nfigures = false\n[sizes]\ncount = 9\n'
                        '[drift]\nfull_model_radii = [5e-6]\n'
                        '[[parameters.line.segments]]\nkind = "straight"\nlength = 20.0\n')
    run = run_scene(scene, write=False, progress=False)
    assert abs(run.results["bulk_density"].quantities["bulk_density_change"].value) < 1e-9
    assert any("No bends" in n for n in run.results["fracture_rate"].notes)
