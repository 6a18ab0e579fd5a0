"""A report folder records every input and reruns from itself (``powderbreak rerun``)."""

import json
from importlib import resources

from powderbreak.cli import main


def _summary(folder):
    return json.loads((folder / "summary.json").read_text(encoding="utf-8"))


def _same_run(a, b):
    """The results, every input and the checks, compared exactly (JSON values: floats at
    full precision)."""
    assert a["results"] == b["results"]
    assert a["inputs"] == b["inputs"]
    assert [c["error"] for c in a["checks"]] == [c["error"] for c in b["checks"]]


def test_a_builtin_scene_reruns_bit_for_bit_from_its_folder(tmp_path):
    """critical_energy: the folder holds the scene file as shipped, the summary every
    parameter and option with unit and source, the size grid and the schema; rerun into
    another folder without the cache gives the same results to the last bit."""
    first, again, cache = tmp_path / "first", tmp_path / "again", tmp_path / "cache"
    assert main(["run", "critical_energy", "--out", str(first), "--cache-dir", str(cache),
                 "--quiet"]) == 0
    shipped = (resources.files("powderbreak.scenes") / "builtin" / "critical_energy.toml")
    assert (first / "scene.toml").read_text(encoding="utf-8") == shipped.read_text(encoding="utf-8")
    s = _summary(first)
    assert s["schema_version"] == 3 and s["command"] and s["platform"]
    rows = {r["path"]: r for r in s["inputs"]["parameters"]}
    assert rows["material.young_modulus"]["unit"] == "Pa" and rows["material.young_modulus"]["source"]
    assert all(r["source"] for r in s["inputs"]["parameters"] + s["inputs"]["options"])
    assert {r["path"].split(".")[0] for r in s["inputs"]["options"]} == {"hertz"}
    assert len(s["inputs"]["sizes"]["radii"]) == s["inputs"]["sizes"]["count"]
    assert main(["rerun", str(first), "--out", str(again), "--no-cache", "--quiet"]) == 0
    _same_run(s, _summary(again))


def test_a_custom_scene_records_its_own_sources_and_reruns(tmp_path):
    """A scene's [sources] give the source of a parameter it changes and of an option it
    sets; a value changed without one says so (never the parameter set's source of the value
    it replaced); rerun in place reproduces the results."""
    scene = tmp_path / "line.toml"
    scene.write_text('outputs = ["critical_energy"]\nfigures = false\n'
                     '[parameters.material]\nyoung_modulus = 2.5e9\npoisson_ratio = 0.28\n'
                     '[hertz]\nreference_radius = 4e-5\n'
                     '[sources]\n"parameters.material.young_modulus" = "nanoindentation, lot 7"\n'
                     '"hertz.reference_radius" = "the plant\'s d50"\n', encoding="utf-8")
    out = tmp_path / "report"
    assert main(["run", str(scene), "--out", str(out), "--cache-dir", str(tmp_path / "c"),
                 "--quiet"]) == 0
    s = _summary(out)
    rows = {r["path"]: r for r in s["inputs"]["parameters"] + s["inputs"]["options"]}
    assert rows["material.young_modulus"]["value"] == 2.5e9
    assert rows["material.young_modulus"]["source"].endswith("nanoindentation, lot 7")
    assert "no source given" in rows["material.poisson_ratio"]["source"]
    assert rows["hertz.reference_radius"]["source"].endswith("the plant's d50")
    assert rows["hertz.reference_radius"]["unit"] == "m"
    assert "nanoindentation, lot 7" in (out / "report.md").read_text(encoding="utf-8")
    assert main(["rerun", str(out), "--no-cache", "--quiet"]) == 0
    _same_run(s, _summary(out))


def test_rerun_refuses_a_folder_that_records_no_scene(tmp_path, capsys):
    """No summary, or one of schema 1 (no inputs): exit 2 and one line naming the folder."""
    assert main(["rerun", str(tmp_path)]) == 2
    assert "no summary.json" in capsys.readouterr().err
    (tmp_path / "summary.json").write_text('{"scene": "x"}', encoding="utf-8")
    assert main(["rerun", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "records no scene" in err and len(err.strip().splitlines()) == 1


def test_report_folders_honour_the_umask_and_the_cache_stays_private(tmp_path):
    """Under umask 022 the report folder is 0755 and its files 0644 (a colleague or a web
    server can read them), under 077 0700 and 0600; the cache folder is 0700 and its
    entries 0600 whatever the umask."""
    import os
    import stat
    previous = os.umask(0o022)
    try:
        for mask, folder_mode, file_mode in ((0o022, 0o755, 0o644), (0o077, 0o700, 0o600)):
            os.umask(mask)
            out, cache = tmp_path / f"r{mask:o}", tmp_path / f"c{mask:o}"
            assert main(["run", "critical_energy", "--out", str(out), "--cache-dir", str(cache),
                         "--quiet"]) == 0
            assert stat.S_IMODE(out.stat().st_mode) == folder_mode
            assert {stat.S_IMODE(p.stat().st_mode) for p in out.iterdir()} == {file_mode}
            assert stat.S_IMODE(cache.stat().st_mode) == 0o700
            entries = [p for p in cache.rglob("*") if p.is_file()]
            assert entries and {stat.S_IMODE(p.stat().st_mode) for p in entries} == {0o600}
    finally:
        os.umask(previous)


def test_bundle_is_one_zip_whose_links_resolve_once_unpacked(tmp_path):
    """run --bundle writes <out>.zip beside the folder: every file of the report under the
    folder's name, so that each link of report.html (tables, scene) finds its file once the
    zip is unpacked anywhere else."""
    import re
    import zipfile
    out = tmp_path / "rep"
    assert main(["run", "critical_energy", "--out", str(out), "--cache-dir",
                 str(tmp_path / "c"), "--quiet", "--bundle"]) == 0
    archive = tmp_path / "rep.zip"
    with zipfile.ZipFile(archive) as zf:
        names = set(zf.namelist())
        assert {f"rep/{p.name}" for p in out.iterdir()} == names
        zf.extractall(tmp_path / "elsewhere")
    page = (tmp_path / "elsewhere" / "rep" / "report.html").read_text(encoding="utf-8")
    links = [h for h in re.findall(r'href="([^"#]+)"', page) if "://" not in h]
    assert links and all((tmp_path / "elsewhere" / "rep" / h).is_file() for h in links)
