"""The command line, called as main([...])."""

import json
from pathlib import Path

import pytest

from scene_texts import light_line

from powderbreak.cli import main
from powderbreak.scenes import load_scene
from powderbreak.stages import STAGES


def test_scenes_lists_builtins(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    assert "infant_formula" in out and "critical_energy" in out


def test_plan_prints_stages_and_reasons_and_runs_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "critical_energy"]) == 0
    out = capsys.readouterr().out
    assert "1. hertz: provides requested output 'critical_energy'" in out
    assert "flow: skipped, not needed for the requested outputs" in out
    assert list(tmp_path.iterdir()) == []


def test_check_validates_only(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["check", "infant_formula"]) == 0
    assert "valid" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


def test_check_and_plan_say_a_scene_runs_its_own_sweep_too(capsys):
    """plant_long_line's plan is 8 stages and then six variants: both commands say so."""
    for command in ("check", "plan"):
        assert main([command, "plant_long_line"]) == 0
        out = capsys.readouterr().out
        assert ("then its [sweep]: 6 variants over parameters.conditions.air_speed (20.0, 25.0, "
                "30.0); parameters.conditions.mass_loading (2.0, 8.0), gathering") in out
    assert main(["check", "plant_regime"]) == 0
    assert "[sweep]" not in capsys.readouterr().out


def test_bad_command_line_is_a_clear_error(capsys):
    assert main(["bogus"]) == 2
    assert "invalid choice: 'bogus'" in capsys.readouterr().err
    assert main(["run", "--nope"]) == 2
    assert main(["--help"]) == 0


def test_run_default_output_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "critical_energy", "--quiet"]) == 0
    summary = json.loads((tmp_path / "reports" / "critical_energy" / "summary.json").read_text())
    assert [s["name"] for s in summary["stages_run"]] == ["hertz"]
    assert "stress_depth" in [s["name"] for s in summary["stages_skipped"]]
    e = summary["results"]["hertz"]["critical_energy_pair"]
    assert e["unit"] == "J" and e["value"] == pytest.approx(3.373e-22, rel=1e-3)
    assert summary["versions"]["numpy"]
    assert "report.html" in capsys.readouterr().out


@pytest.mark.slow
def test_default_scene_end_to_end(tmp_path, capsys):
    """`powderbreak run` with no scene runs infant_formula: every stage, figures, tables."""
    out = tmp_path / "if"
    assert main(["run", "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["scene"] == "infant_formula"
    assert [x["name"] for x in s["stages_run"]] == ["flow", "drift", "hertz", "stress_depth",
                                                    "corrected_energy", "inlet_psd",
                                                    "line_transport", "wall_impact",
                                                    "energy_regime", "fracture_rate",
                                                    "psd_evolution", "bulk_density"]
    assert all(c["passed"] for c in s["checks"]) and len(s["checks"]) >= 6
    r = s["results"]
    assert r["flow"]["reynolds_number"]["value"] == pytest.approx(1.989e4, rel=1e-3)
    assert r["hertz"]["contact_radius_ratio"]["value"] == pytest.approx(2.4e-4, rel=0.02)
    assert r["energy_regime"]["ratio_median"]["value"] > 1e3
    # the report's hollow particles meet the criterion (C ≈ 1 at small strain): a value
    assert "C = E_c/E_r = " in s["answers"]["critical_energy"]
    # the 500 µm particle departs from the leading order, and the report says so
    assert any("depart" in n for n in s["notes"]["drift"])
    # with the finite-Reynolds drag its Re_p ≤ 48 needs, the default scene has nothing to
    # warn about its own choices
    assert not any("StokesRangeWarning" in w for ws in s["warnings"].values() for w in ws)
    html = (out / "report.html").read_text()
    md = (out / "report.md").read_text()
    # report.html is self-contained: every figure embedded; report.md links the files
    for fig in s["figures"]:
        assert (out / fig).stat().st_size > 1000 and f"]({fig})" in md
        assert f'src="{fig}"' not in html
    assert html.count('src="data:image/png;base64,') >= len(s["figures"])
    # the figures the scene lists, and the others of its stages named as left out
    scene = load_scene("infant_formula")
    assert s["figures"] == [f"{f}.png" for st in s["stages_run"]
                            for f in STAGES[st["name"]].figure_names if scene.draws(f)]
    assert len(s["figures"]) == 11 and len(s["figures_left_out"]) == 9
    for csv in s["tables"].values():        # the tables are linked from the report
        assert f'href="{csv}"' in html and f"]({csv})" in md
    assert "bulk_density_change_percent" in r["bulk_density"]
    # one answer per scene: the breakage of a bend counts the wall impacts too
    fr = r["fracture_rate"]
    assert fr["wall_breakage_per_bend"]["value"] > 0
    assert fr["breakage_per_bend"]["value"] >= max(fr["wall_breakage_per_bend"]["value"],
                                                   fr["collision_breakage_per_bend"]["value"])
    assert r["psd_evolution"]["broken_fraction"]["value"] >= fr["breakage_per_bend"]["value"]
    assert r["line_transport"]["max_impact_speed_ratio"]["value"] <= 1.0
    # the corrected critical energy of Table 3's hollow particles is close to the solid one
    c = r["corrected_energy"]
    assert c["correction_pressure"]["value"] / c["correction_pressure_solid"]["value"] == \
        pytest.approx(1.0, abs=0.01)
    # the depth check answers the report's §5.2 for the scene's particles
    assert any("inside the safe side" in n for n in s["notes"]["stress_depth"])
    for csv in s["tables"].values():
        assert (out / csv).read_text().count("\n") >= 2
    assert (out / "report.md").read_text().startswith("# powderbreak report: infant_formula")
    # a second run comes from the cache, and every figure held its fixed margins
    from powderbreak.report import report_scene
    run = report_scene(scene, out, progress=False).run
    assert run.figures_relaid == {}
    s2 = json.loads((out / "summary.json").read_text())
    assert all(x["cached"] for x in s2["stages_run"])
    assert s2["results"] == s["results"]


def test_mesh_command_writes_a_mesh_a_scene_can_use(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["mesh", "--contact-radius", "0.02", "--section", "half"]) == 0
    written = tmp_path / "meshes" / "solid_half_ac0.02.vtu"
    assert written.is_file()
    scene = tmp_path / "s.toml"
    scene.write_text('outputs = ["fem_stress"]\nfigures = false\n[fem_stress]\n'
                     'contact_radius = 0.02\nwall_thickness_ratios = [0.4]\n'
                     'mesh_file = "solid_half_ac0.02.vtu"\nwrite_vtu = false\n')
    assert main(["run", str(scene), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    # the solid was solved on the mesh read from the file: P2 vectors have two unknowns per
    # vertex and per edge of that mesh, and the hollow sphere (meshed by the stage) differs
    from powderbreak.fem.meshes import read_mesh
    mesh = read_mesh(written).mesh
    on_file = 2 * (mesh.p.shape[1] + mesh.facets.shape[1])
    results = summary["results"]["fem_stress"]
    assert results["solid_unknowns"]["value"] == on_file
    assert results["hollow_t0.4_unknowns"]["value"] != on_file
    assert main(["mesh", "--contact-radius", "0.02", "--wall", "1.5"]) == 2
    assert "wall_thickness (t/a) = 1.5" in capsys.readouterr().err


def test_convergence_command(tmp_path, capsys):
    out = tmp_path / "conv"
    assert main(["convergence", "--study", "transport", "--study", "population", "--repeats", "1",
                 "--out", str(out)]) == 0
    data = json.loads((out / "convergence.json").read_text())
    assert set(data["studies"]) == {"transport", "population"}
    errors = [r["error"] for r in data["studies"]["population"]["rows"]]
    assert errors == sorted(errors, reverse=True)           # finer grids, smaller errors
    assert (out / "convergence.png").stat().st_size > 1000
    assert main(["convergence", "--repeats", "0", "--out", str(out)]) == 2
    assert "--repeats 0: allowed 1 or more" in capsys.readouterr().err
    # a report quotes the study only when given it, for the kernels of the stages that ran
    scene = tmp_path / "line.toml"
    scene.write_text(light_line("line"))
    for extra, quoted in (([], False), (["--convergence", str(out)], True)):
        report = tmp_path / f"report-{quoted}"
        assert main(["run", str(scene), "--out", str(report), "--quiet"] + extra) == 0
        md = (report / "report.md").read_text()
        assert ("From the convergence study" in md) is quoted
        assert ("No convergence study was given" in md) is not quoted
        assert (report / "convergence.png").is_file() is quoted
    # a folder without a study: a clear error before anything runs, nothing written
    assert main(["run", str(scene), "--out", str(tmp_path / "none"), "--quiet",
                 "--convergence", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"convergence folder {str(tmp_path)!r}: no readable convergence.json" in err
    assert not (tmp_path / "none").exists()


@pytest.mark.parametrize("argv, prog", [
    (["run", "--jobs", "0"], "powderbreak run"),
    (["run", "--bogus"], "powderbreak run"),
    (["sweep", "infant_formula", "--bogus"], "powderbreak sweep"),
    (["--bogus"], "powderbreak"),
])
def test_usage_errors_name_their_command_once_and_its_help(argv, prog, capsys):
    """One line, the (sub)command named once as its prefix, and the help of the command the
    option belongs to (an unknown option of run points to 'powderbreak run --help')."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{prog}: error: ") and len(err.splitlines()) == 1
    assert err.count("powderbreak") == 2 and err.endswith(f"(see '{prog} --help')")


def test_a_reader_that_stops_early_gets_no_broken_pipe_message():
    """``powderbreak scenes | head -1``: the reader has gone (here before the first line, so
    that the write always fails); the command ends quietly (exit 0, nothing on stderr), as
    any Unix tool does."""
    import os
    import subprocess
    import sys
    read, write = os.pipe()
    os.close(read)
    proc = subprocess.run([sys.executable, "-m", "powderbreak", "scenes"], stdout=write,
                          stderr=subprocess.PIPE, timeout=120, check=False)
    os.close(write)
    assert proc.returncode == 0 and not proc.stderr.decode().strip(), proc.stderr.decode()


def test_run_reports_the_whole_command_time_beside_the_stages(tmp_path, capsys):
    """The printed time runs from the command line's start to the report written (the scene
    load, the imports and the writing included), so it is never below the stages' time."""
    import re
    import time

    from powderbreak.cli import STARTED
    assert main(["run", "critical_energy", "--out", str(tmp_path / "r"), "--cache-dir",
                 str(tmp_path / "c"), "--quiet"]) == 0
    elapsed = time.perf_counter() - STARTED
    m = re.search(r"in ([\d.]+) s \(stages ([\d.]+) s\)", capsys.readouterr().out)
    assert m and float(m.group(2)) <= float(m.group(1)) <= elapsed + 0.01
