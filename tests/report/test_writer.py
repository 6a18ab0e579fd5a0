"""The report writer: CSV tables at full precision (nan as an empty cell), linked from the
report; figures in the formats a scene asks for; report.html self-contained."""

import csv
import json
import math
import re

import numpy as np
import pytest

from powderbreak.pipeline.stage import Table
from powderbreak.report import report_scene
from powderbreak.report.tables import csv_cell, write_table
from powderbreak.scenes import parse_scene


def test_csv_round_trips_every_float(tmp_path):
    rng = np.random.default_rng(1)
    values = np.concatenate([rng.normal(415.9, 1e-3, 20), [1e-300, -2.5e-17, 415.90000000000003,
                                                           np.nan]])
    path = tmp_path / "t.csv"
    write_table(path, Table({"rho": values, "i": np.arange(len(values))}, {"rho": "kg/m³"},
                             "test"))
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")     # the BOM Excel needs for µ, ³
    with path.open(encoding="utf-8-sig") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["rho (kg/m³)", "i (1)"]           # a count: dimension one
    read = [float(r[0]) if r[0] else math.nan for r in rows[1:]]
    np.testing.assert_array_equal(np.array(read), values)        # bit for bit, nan as nan
    assert rows[-1][0] == ""                                     # nan: an empty cell
    assert csv_cell(np.float32(0.1)) == repr(float(np.float32(0.1)))
    assert csv_cell(True) == "True" and csv_cell(np.int64(3)) == "3" and csv_cell("x") == "x"


SCENE = """outputs = ["bulk_density"]
figures = true
figure_formats = ["svg", "pdf"]
[sizes]
count = 7
[drift]
full_model_radii = [5e-6]
[fracture_rate]
breakage_model = "vogel_peukert"
"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "report"
    report_scene(parse_scene(SCENE), out, progress=False)
    return out


def test_figures_in_the_requested_formats_beside_png(report):
    s = json.loads((report / "summary.json").read_text())
    stems = {f.rsplit(".", 1)[0] for f in s["figures"]}
    for stem in stems:
        for ext in ("png", "svg", "pdf"):
            assert (report / f"{stem}.{ext}").is_file(), (stem, ext)
    md = (report / "report.md").read_text()
    assert "[SVG](bulk_density.svg)" in md and "[PDF](bulk_density.pdf)" in md


def test_the_bulk_density_table_keeps_its_change(report):
    """Rounded to 4 digits every row read 415.9 and the change was lost."""
    with (report / "bulk_density_bulk_density.csv").open(encoding="utf-8-sig") as fh:
        rows = list(csv.reader(fh))
    col = rows[0].index(next(h for h in rows[0] if h.startswith("bulk_density")))
    rho = np.array([float(r[col]) for r in rows[1:]])
    s = json.loads((report / "summary.json").read_text())
    change = s["results"]["bulk_density"]["bulk_density_change"]["value"]
    assert rho[-1] - rho[0] == pytest.approx(change, rel=1e-9)
    assert change > 0


#: the units the reports write: SI symbols, "1" for dimension one, the contact's own a and
#: p0, "%" (powderbreak.units); "" only for text, flags and choices
_SI = re.compile(r"^(1|a|p0|%|(kg|m|s|Pa|J|N|K|mol|°|µm)([²³]|\^-?\d)?"
                 r"([ /·(]*(kg|m|s|Pa|J|N|K|mol)([²³])?\)?)*|1/\(?[a-z³ ]+\)?)$")


def test_one_vocabulary_of_units_in_summary_and_csv_headers(report):
    """Every number in summary.json (results and inputs) and every numeric CSV column has a
    unit of the vocabulary: never "–", an empty unit or a quantity's name (σ_f/E*, a_c/t)
    for a number, and "" only for text, flags and choices."""
    from powderbreak.units import is_number
    s = json.loads((report / "summary.json").read_text())
    entries = [v for stage in s["results"].values() for v in stage.values()]
    entries += s["inputs"]["parameters"] + s["inputs"]["options"]
    for e in entries:
        numeric = e["value"] is None or is_number(e["value"])
        assert (e["unit"] != "") == numeric, e
        assert not numeric or _SI.match(e["unit"]), e
    for path in report.glob("*.csv"):
        with path.open(encoding="utf-8-sig") as fh:
            header, *rows = list(csv.reader(fh))
        for k, name in enumerate(header):
            cells = [r[k] for r in rows if r[k] not in ("", "inf", "-inf", "nan")]
            numeric = bool(cells) and all(_is_float(c) for c in cells)
            unit = re.fullmatch(r".* \((.+)\)", name)
            assert (unit is not None) == numeric, (path.name, name)
            assert unit is None or _SI.match(unit.group(1)), (path.name, name)


def _is_float(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def test_report_html_embeds_figures_and_links_tables(report):
    html = (report / "report.html").read_text()
    s = json.loads((report / "summary.json").read_text())
    assert 'src="data:image/png;base64,' in html and '<img src="bulk_density.png"' not in html
    for csv_file in s["tables"].values():
        assert f'href="{csv_file}"' in html


def test_a_bad_figure_format_is_refused():
    from powderbreak.errors import SceneError
    with pytest.raises(SceneError, match=r"figure_formats\[0\] = 'jpg': allowed 'png', 'svg', 'pdf'"):
        parse_scene(SCENE.replace('["svg", "pdf"]', '["jpg"]'))


def test_the_report_says_what_the_scene_changed_of_its_parameter_set():
    """The set's description tells of its own line (50 mm, three bends); a scene with another
    line says so beside it, and a scene that changes nothing says nothing."""
    from powderbreak.report.writer import _changed_groups
    base = '[parameters]\nset = "infant_formula_agglomerates"\n'
    assert _changed_groups(parse_scene('outputs = ["flow"]\n' + base).parameters) == ""
    mine = parse_scene('outputs = ["flow"]\n' + base + '[parameters.line]\npipe_radius = 0.04\n'
                       '[parameters.conditions]\nair_speed = 20.0\n')
    assert _changed_groups(mine.parameters) == (
        " This scene changes the set's line and conditions: its own values are in the inputs below.")


def test_the_command_is_recorded_as_one_would_type_it_again():
    """The program is ``powderbreak`` whether it ran as the script or as ``python -m``, whose
    __main__.py path is this machine's; another program is kept as it is."""
    from powderbreak.report.writer import command_line
    args = ["run", "infant_formula", "--out", "r"]
    assert command_line(["/opt/venv/bin/powderbreak", *args]) == ["powderbreak", *args]
    assert command_line(["/tmp/x/src/powderbreak/__main__.py", *args]) == ["powderbreak", *args]
    assert command_line(["/usr/bin/pytest", "-q"]) == ["/usr/bin/pytest", "-q"]
    assert command_line(["/tmp/other/__main__.py", "x"]) == ["/tmp/other/__main__.py", "x"]


def test_summary_is_strict_json_with_null_for_what_does_not_exist(report):
    """No NaN or Infinity tokens (which strict JSON readers refuse) and no numbers written
    as strings: a value that does not exist is null; the schema is versioned."""
    def refuse(token):
        raise AssertionError(f"summary.json holds {token}")
    text = (report / "summary.json").read_text(encoding="utf-8")
    s = json.loads(text, parse_constant=refuse)
    assert s["schema_version"] == 3
    values = [q["value"] for stage in s["results"].values() for q in stage.values()]
    values += [c[k] for c in s["checks"] for k in ("error", "tolerance", "rate")]
    assert not any(isinstance(v, str) and v.lower() in ("nan", "inf", "-inf") for v in values)
    assert any(c["rate"] is None for c in s["checks"])          # checks without a rate: null


def test_the_report_names_the_figures_a_scene_leaves_out(tmp_path, report):
    out = tmp_path / "chosen"
    report_scene(parse_scene('outputs = ["critical_energy"]\nfigures = ["critical_energy_map"]'
                             '\n[sizes]\ncount = 3\n'), out, cache_dir=tmp_path / "c",
                 progress=False)
    s = json.loads((out / "summary.json").read_text())
    assert s["figures"] == ["critical_energy_map.png"]
    assert s["figures_left_out"] == ["hertz_axis_stress"]
    assert sorted(p.name for p in out.glob("*.png")) == ["critical_energy_map.png"]
    assert ("the scene's `figures` list leaves out 1 figure of its stages: hertz_axis_stress."
            in (out / "report.md").read_text())
    every = json.loads((report / "summary.json").read_text())    # figures = true
    assert every["figures_left_out"] == [] and every["figures"]
    assert "leaves out" not in (report / "report.md").read_text()


def test_a_listed_figure_with_nothing_to_show_is_named(tmp_path):
    """A straight line has no bend to draw: its listed bend figure is named as not drawn."""
    out = tmp_path / "straight"
    report_scene(parse_scene('outputs = ["line_transport"]\nfigures = ["solids_speed", '
                             '"bend_hits"]\n[sizes]\ncount = 3\n[[parameters.line.segments]]\n'
                             'kind = "straight"\nlength = 5.0\n'), out,
                 cache_dir=tmp_path / "c", progress=False)
    s = json.loads((out / "summary.json").read_text())
    assert s["figures"] == ["solids_speed.png"]
    assert s["figures_left_out"] == ["flow_profiles", "bend_impacts"]
    md = " ".join((out / "report.md").read_text().split())
    assert "leaves out 2 figures of its stages: flow_profiles, bend_impacts." in md
    assert "Listed but not drawn, since its stage has nothing for them to show" in md
    assert md.count("bend_hits") == 1
