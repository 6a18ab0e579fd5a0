"""Report figures: matplotlib's object API (pyplot never imported by library code), PNG at
≥ 150 dpi, SVG and PDF on request, and tick labels that read well."""

import struct
import subprocess
import sys
import textwrap

import pytest

from powderbreak.report.figures import FORMATS, PNG_DPI, new_figure, render, tidy


def _png_size(data: bytes):
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_png_resolution_and_vector_formats():
    fig, ax = new_figure(width=5.0, height=4.0)
    ax.plot([1, 2, 3], [415.90, 415.91, 415.93])
    files = render(fig, FORMATS)
    assert PNG_DPI >= 150
    assert _png_size(files["png"]) == (5 * PNG_DPI, 4 * PNG_DPI)
    assert files["svg"].lstrip().startswith(b"<?xml") and b"<svg" in files["svg"]
    assert files["pdf"].startswith(b"%PDF")
    assert b"<dc:date>" not in files["svg"] and b"/CreationDate" not in files["pdf"]
    with pytest.raises(ValueError, match="'eps' is not one of png, svg, pdf"):
        render(fig, ("eps",))


def test_no_offset_on_linear_axes():
    """A bulk density of 415.9 kg/m³ reads as such, not as +4.159e2 and steps of 0.005."""
    fig, ax = new_figure()
    ax.plot([0, 1, 2], [415.900, 415.905, 415.910])
    tidy(ax)
    fig.canvas.draw()
    labels = [t.get_text().replace("$\\mathdefault{", "").rstrip("}$")
              for t in ax.get_yticklabels() if t.get_text()]
    assert ax.yaxis.get_offset_text().get_text() == ""
    assert labels and all(415.89 <= float(lab) <= 415.92 and "e" not in lab
                          for lab in labels), labels


def test_short_log_axes_get_plain_numbers_and_long_ones_no_minor_labels():
    fig, (short, long) = new_figure(ncols=2)
    short.loglog([0.02, 0.2], [0.2, 1.0])
    long.loglog([1e-6, 1e-2], [1.0, 10.0])
    tidy(short, long)
    fig.canvas.draw()
    shown = [t.get_text() for t in short.get_xticklabels()
             if t.get_text() and short.get_xlim()[0] <= t.get_position()[0] <= short.get_xlim()[1]]
    assert {"0.02", "0.05", "0.1", "0.2"} <= set(shown), shown
    minor = [t.get_text() for t in long.xaxis.get_minorticklabels() if t.get_text()]
    assert minor == []


def test_library_code_never_imports_pyplot(tmp_path):
    """A full scene with figures, a fit report and a sweep plot draw without pyplot, so a
    user's interactive session and backend are never touched."""
    code = textwrap.dedent(f"""
        import sys
        from powderbreak.scenes import parse_scene
        from powderbreak.pipeline import run_scene
        scene = parse_scene('outputs = ["bulk_density", "critical_energy"]\\nfigures = true\\n'
                            '[sizes]\\ncount = 7\\n[drift]\\nfull_model_radii = [5e-6]\\n'
                            '[fracture_rate]\\nbreakage_model = "vogel_peukert"\\n')
        # one process, so that the figures are drawn here
        run_scene(scene, {str(tmp_path / 'out')!r}, progress=False, use_cache=False, jobs=1)
        assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
        assert "matplotlib" in sys.modules
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
