"""The report writer: CSV tables at full precision (nan as an empty cell), linked from the
report; figures in the formats a scene asks for; report.html self-contained."""

import csv
import json
import math
import re
from pathlib import Path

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


@pytest.mark.parametrize("with_exchange", [True, False], ids=["exchange", "two_renames"])
def test_ctrl_c_in_the_clean_up_says_the_new_report_is_written(tmp_path, monkeypatch,
                                                              with_exchange):
    """A Ctrl-C after the new folder has replaced the old one (while the previous report is
    removed) is InterruptedAfterWriting, a KeyboardInterrupt naming the target, and the
    command line says the new report is complete (it said the previous one was left); a
    Ctrl-C before the replacement stays a plain KeyboardInterrupt and leaves the previous."""
    from powderbreak.cli import _interrupted
    from powderbreak.errors import InterruptedAfterWriting
    from powderbreak.report import writer
    target = tmp_path / "out"

    def write(text):
        with writer.atomic_directory(target) as tmp:
            (tmp / "summary.json").write_text(text)
    write("previous")
    if not with_exchange:
        from powderbreak import _files
        monkeypatch.setattr(_files, "exchange", lambda a, b: False)
    real = writer.shutil.rmtree

    def interrupted(path, *a, **k):           # Ctrl-C while the set-aside folder goes
        real(path, *a, **k)
        if Path(path).name.startswith((".out.tmp-", ".out.old-")):
            raise KeyboardInterrupt
    monkeypatch.setattr(writer.shutil, "rmtree", interrupted)
    with pytest.raises(KeyboardInterrupt) as info:     # (a bare one would stop pytest)
        write("new")
    assert isinstance(info.value, InterruptedAfterWriting), repr(info.value)
    assert info.value.target == str(target)
    assert (target / "summary.json").read_text() == "new"
    assert _interrupted([], info.value) == 130

    def before_replacing(path):                # the report's own files, then Ctrl-C
        raise KeyboardInterrupt
    monkeypatch.setattr(writer.shutil, "rmtree", real)
    with pytest.raises(KeyboardInterrupt) as info:
        with writer.atomic_directory(target) as tmp:
            (tmp / "summary.json").write_text("newer")
            before_replacing(tmp)
    assert not isinstance(info.value, InterruptedAfterWriting)
    assert (target / "summary.json").read_text() == "new"


def test_the_interrupt_messages(capsys, tmp_path):
    """Before any report of the command is in place, the previous one is left; after it (the
    exception says so, or the command's record of its writes does: a Ctrl-C while the
    summary prints), the new one is complete. The record is the command's own: a write
    outside its block, or in an earlier block, is not in it."""
    from powderbreak.cli import _interrupted
    from powderbreak.errors import InterruptedAfterWriting
    from powderbreak.report import writer
    with writer.atomic_directory(tmp_path / "before") as tmp:     # no command: not recorded
        (tmp / "summary.json").write_text("{}")
    with writer.recording_writes() as earlier:
        with writer.atomic_directory(tmp_path / "earlier") as tmp:
            (tmp / "summary.json").write_text("{}")
    assert earlier == [str(tmp_path / "earlier")]
    with writer.recording_writes() as written:
        assert _interrupted(written, KeyboardInterrupt()) == 130
        assert "previous report is left as it was" in capsys.readouterr().err
        assert _interrupted(written, InterruptedAfterWriting("reports/x")) == 130
        err = capsys.readouterr().err
        assert "reports/x holds the new report, complete" in err and "previous" not in err
        with writer.atomic_directory(tmp_path / "out") as tmp:
            (tmp / "summary.json").write_text("{}")
        assert written == [str(tmp_path / "out")]
        assert _interrupted(written, KeyboardInterrupt()) == 130
        assert f"{tmp_path / 'out'} holds the new report, complete" in capsys.readouterr().err


def test_a_ctrl_c_inside_the_replacement_is_raised_after_it():
    """The replacement and its record are one step: a SIGINT that arrives inside is raised
    as the block ends, with numpy's threads running (a signal mask lets them take it, and
    Python raised it inside the block at the next release of the lock: the sleep here)."""
    import os
    import signal
    import time
    from powderbreak._files import _interrupts_deferred
    np.ones((300, 300)) @ np.ones((300, 300))          # BLAS threads started
    inside = []
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with _interrupts_deferred():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                inside.append("finished")
    finally:
        signal.signal(signal.SIGINT, before)
    assert inside == ["finished"]


def test_summary_is_strict_json_with_null_for_what_does_not_exist(report):
    """No NaN or Infinity tokens (which strict JSON readers refuse) and no numbers written
    as strings: a value that does not exist is null; the schema is versioned."""
    def refuse(token):
        raise AssertionError(f"summary.json holds {token}")
    text = (report / "summary.json").read_text(encoding="utf-8")
    s = json.loads(text, parse_constant=refuse)
    assert s["schema_version"] == 2
    values = [q["value"] for stage in s["results"].values() for q in stage.values()]
    values += [c[k] for c in s["checks"] for k in ("error", "tolerance", "rate")]
    assert not any(isinstance(v, str) and v.lower() in ("nan", "inf", "-inf") for v in values)
    assert any(c["rate"] is None for c in s["checks"])          # checks without a rate: null
