"""The HTML report in a real browser (headless Chromium): it renders, every figure loads, and
the key numbers appear. Skipped, with the reason, only where no Chromium is installed
(.ci/run installs Debian's package when it is missing)."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from powderbreak.report.writer import fmt

REPORT = Path(__file__).parents[2] / "reports" / "infant_formula"
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no Chromium on this machine "
                                "(.ci/run installs Debian's chromium package when apt works)")


def rendered_dom(html: Path, tmp_path) -> str:
    cmd = [BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
           "--virtual-time-budget=10000", "--dump-dom", html.resolve().as_uri()]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout


def test_committed_default_report_renders_with_all_figures(tmp_path):
    summary = json.loads((REPORT / "summary.json").read_text())
    dom = rendered_dom(REPORT / "report.html", tmp_path)
    total = int(re.search(r'data-images-total="(\d+)"', dom).group(1))
    loaded = int(re.search(r'data-images-loaded="(\d+)"', dom).group(1))
    assert total == (REPORT / "report.html").read_text().count("<img ")
    assert total >= len(summary["figures"]) > 10 and loaded == total
    assert "Answers to the source report's questions" in dom
    r = summary["results"]
    for stage, key in (("hertz", "critical_energy_pair"), ("flow", "reynolds_number"),
                       ("bulk_density", "outlet_bulk_density"),
                       ("corrected_energy", "correction_pressure")):
        assert fmt(r[stage][key]["value"]) in dom, (stage, key)


def test_a_broken_figure_is_detected(tmp_path):
    copy = tmp_path / "report.html"
    html = (REPORT / "report.html").read_text()
    start = html.index('src="data:image/png;base64,') + len('src="data:image/png;base64,')
    copy.write_text(html[:start] + "bm90IGEgcG5n" + html[html.index('"', start):])   # "not a png"
    dom = rendered_dom(copy, tmp_path)
    total = int(re.search(r'data-images-total="(\d+)"', dom).group(1))
    loaded = int(re.search(r'data-images-loaded="(\d+)"', dom).group(1))
    assert loaded == total - 1


def test_report_html_alone_shows_every_figure(tmp_path):
    """Self-contained: report.html copied without its folder still shows all figures."""
    alone = tmp_path / "alone" / "report.html"
    alone.parent.mkdir()
    shutil.copyfile(REPORT / "report.html", alone)
    dom = rendered_dom(alone, tmp_path)
    total = int(re.search(r'data-images-total="(\d+)"', dom).group(1))
    loaded = int(re.search(r'data-images-loaded="(\d+)"', dom).group(1))
    assert total > 10 and loaded == total


OTHERS = ["plant_regime", "plant_air_speed", "fits/synthetic_plant",
          "compression/synthetic_agglomerates"]


@pytest.mark.parametrize("name", OTHERS)
def test_every_committed_report_renders_with_all_figures(name, tmp_path):
    """The line reports, the fit report and the compression report: every figure loads."""
    folder = REPORT.parent / name
    summary = json.loads((folder / "summary.json").read_text())
    dom = rendered_dom(folder / "report.html", tmp_path)
    total = int(re.search(r'data-images-total="(\d+)"', dom).group(1))
    loaded = int(re.search(r'data-images-loaded="(\d+)"', dom).group(1))
    assert total == (folder / "report.html").read_text().count("<img ") >= 1
    assert loaded == total and set(summary["figures"]) <= {p.name for p in folder.iterdir()}


def test_a_fresh_report_renders_with_all_figures(tmp_path):
    """A report written now by this code (a light line scene), not only the committed ones:
    every figure loads and the summary's numbers are on the page."""
    from powderbreak.report import report_scene
    from powderbreak.scenes import parse_scene
    from scene_texts import light_line
    scene = parse_scene(light_line("fresh", figures=True))
    out = tmp_path / "fresh"
    report_scene(scene, out, progress=False)
    summary = json.loads((out / "summary.json").read_text())
    dom = rendered_dom(out / "report.html", tmp_path)
    total = int(re.search(r'data-images-total="(\d+)"', dom).group(1))
    loaded = int(re.search(r'data-images-loaded="(\d+)"', dom).group(1))
    assert total == (out / "report.html").read_text().count("<img ")
    assert total >= len(summary["figures"]) >= 5 and loaded == total
    # the table of contents: every entry leads to a heading of the page; each figure once
    toc = re.search(r'<nav class="toc">(.*?)</nav>', dom, re.S).group(1)
    anchors = re.findall(r'href="#([^"]+)"', toc)
    assert len(anchors) >= 8 and all(f'id="{a}"' in dom for a in anchors)
    shown = re.findall(r'<figure id="fig-([^"]+)"', dom)
    assert len(shown) == len(set(shown)) == total
    shot = tmp_path / "page.png"
    cmd = [BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
           f"--user-data-dir={tmp_path / 'profile2'}", "--window-size=1400,2400",
           "--virtual-time-budget=10000", f"--screenshot={shot}", (out / "report.html").as_uri()]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and shot.stat().st_size > 20_000, done.stderr[-2000:]
    r = summary["results"]["bulk_density"]
    for key in ("inlet_bulk_density", "outlet_bulk_density"):
        assert fmt(r[key]["value"]) in dom, key
