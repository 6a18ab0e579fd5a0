"""The documentation builds: Sphinx on docs/ with warnings as errors, as in the README.

The build runs in a subprocess (Sphinx's own deprecation warnings are not the suite's
errors), on one process, offline (no intersphinx), into a temporary folder. It imports every
documented module, so a docstring that numpydoc or docutils cannot read fails here with the
file and line.
"""

import html
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

for _module in ("sphinx", "numpydoc", "myst_parser"):
    pytest.importorskip(_module, reason=f"{_module} is in the test extra: "
                        "pip install -e '.[test]'")

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"


def test_docs_build_with_warnings_as_errors(tmp_path):
    out = tmp_path / "html"
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-j", "1", "-q",
           "-b", "html", "-d", str(tmp_path / "doctrees"), str(DOCS), str(out)]
    start = time.perf_counter()
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
    elapsed = time.perf_counter() - start
    assert result.returncode == 0, (f"the Sphinx build failed (exit {result.returncode}, "
                                    f"{elapsed:.1f} s); its warnings:\n{result.stderr}"
                                    f"\n{result.stdout}")
    pages = {p.relative_to(out).as_posix() for p in out.rglob("*.html")}
    for page in ("index.html", "usage.html", "model.html", "api/index.html",
                 "api/powderbreak.hertz.html", "api/powderbreak.fem.contact.html"):
        assert page in pages, f"{page} missing from the built site"
    usage = _text(out / "usage.html")
    assert "powderbreak run plant_air_speed" in usage and 'name = "fast_conveying"' in usage
    hertz = _text(out / "api" / "powderbreak.hertz.html")
    assert "critical_energy" in hertz and "Parameters" in hertz       # numpydoc sections


def _text(page):
    """A built page's text, tags removed (highlighted code is split into spans)."""
    return html.unescape(re.sub(r"<[^>]+>", "", page.read_text(encoding="utf-8")))
