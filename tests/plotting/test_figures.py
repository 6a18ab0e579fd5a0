"""Report figures: matplotlib's object API (pyplot never imported by library code), PNG at
≥ 150 dpi, SVG and PDF on request, and tick labels that read well."""

import struct

import numpy as np
import subprocess
import sys
import textwrap

import pytest

from powderbreak.plotting.figures import (FORMATS, PNG_DPI, layout_problems, minor_tick_places,
                                         new_figure, render, tidy)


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


def test_png_writer_draws_matplotlib_s_pixels_at_its_resolution():
    """The PNG render writes is matplotlib's own drawing: decoded (PIL, an independent
    reader), its pixels are those of savefig's PNG, alpha dropped (the figure is opaque), its
    resolution PNG_DPI; in at most a fifth more bytes than PIL's writer (adaptive filters,
    level 6) takes for this sparse panel (13 % more: white space is where row filters help;
    over the built-in scenes' 65 figures 0.4 % fewer)."""
    import io

    from PIL import Image

    from powderbreak.plotting.figures import png_bytes
    fig, ax = new_figure()
    ax.semilogy(np.linspace(0, 1, 50), np.exp(np.linspace(0, 9, 50)), "o-", label="data")
    ax.fill_between([0.2, 0.6], 1, 1e3, alpha=0.3)
    ax.legend()
    mine = Image.open(io.BytesIO(render(fig)["png"]))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=PNG_DPI)
    theirs = Image.open(io.BytesIO(buf.getvalue()))
    assert mine.mode == "RGB" and theirs.mode == "RGBA"
    assert np.all(np.asarray(theirs)[..., 3] == 255)
    np.testing.assert_array_equal(np.asarray(mine), np.asarray(theirs)[..., :3])
    assert mine.info["dpi"] == pytest.approx((PNG_DPI, PNG_DPI), abs=0.01)
    pil = io.BytesIO()
    theirs.convert("RGB").save(pil, format="png")
    assert len(png_bytes(np.asarray(mine), PNG_DPI)) <= 1.2 * len(pil.getvalue())
    # any picture round-trips, noise included
    noise = np.random.default_rng(1).integers(0, 256, (7, 5, 3), dtype=np.uint8)
    np.testing.assert_array_equal(np.asarray(Image.open(io.BytesIO(png_bytes(noise, 72)))),
                                  noise)
    with pytest.raises(ValueError, match=r"\(height, width, 3\) array of uint8, not float64"):
        png_bytes(noise / 255.0, 72)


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
        from powderbreak.report import report_scene
        scene = parse_scene('outputs = ["bulk_density", "critical_energy"]\\nfigures = true\\n'
                            '[sizes]\\ncount = 7\\n[drift]\\nfull_model_radii = [5e-6]\\n'
                            '[fracture_rate]\\nbreakage_model = "vogel_peukert"\\n')
        # one process, so that the figures are drawn here
        report_scene(scene, {str(tmp_path / 'out')!r}, progress=False, use_cache=False, jobs=1)
        assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
        assert "matplotlib" in sys.modules
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]


def _drawn(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(PNG_DPI)
    canvas.draw()
    return canvas.get_renderer()


def _image(ax):
    import numpy as np
    return ax.pcolormesh(np.arange(4), np.arange(3), np.arange(6.0).reshape(2, 3))


def test_the_fixed_margins_hold_colorbars_twin_axes_and_rotated_labels():
    """Every kind of panel the stages draw fits its fixed margins: nothing is cut off or
    overlaps, so it is drawn once (no second layout)."""
    figures = []
    fig, axes = new_figure(ncols=3, width=4.2, colorbar="each")
    for ax in axes:
        ax.set_xscale("log")
        fig.colorbar(_image(ax), ax=ax, label="log10 collision / critical")
        ax.set_xlabel("radius a (µm)")
    axes[0].set_ylabel("radius α (µm)")
    figures.append(fig)
    fig, axes = new_figure(ncols=3, width=3.6, height=3.6, colorbar="shared")
    for ax in axes:
        img = _image(ax)
        ax.set_title("t/a = 0.02", fontsize=9)
    fig.colorbar(img, ax=axes, label="von Mises / p0", shrink=0.8)
    figures.append(fig)
    fig, ax = new_figure(right_axis=True)
    ax.semilogx([5, 500], [0.0, 1.0])
    ax.set_ylabel("fraction touching the wall")
    ax.twinx().set_ylabel("impacts per particle")
    figures.append(fig)
    fig, ax = new_figure(right_axis=True, margins={"bottom": 1.1})
    ax.plot(range(6), [0, 0, 0.017, 0.017, 0.035, 0.035], "o-")
    ax.set_xticks(range(6), ["inlet", "straight 1", "bend 1", "straight 2", "bend 2",
                             "straight 3"], rotation=45, ha="right", fontsize=7)
    ax.secondary_yaxis("right", functions=(lambda d: d / 3.77, lambda p: 3.77 * p))
    ax.set_title("inlet 376.9 kg/m³, outlet 377.0 kg/m³ (+0.01 %)", fontsize=9)
    figures.append(fig)
    for fig in figures:
        problems = []
        render(fig, problems=problems)
        assert problems == [] and fig.get_layout_engine() is None
        assert layout_problems(fig, _drawn(fig)) == []


def test_text_the_margins_cut_off_is_found_and_laid_out_again():
    """Tick labels too long for the left margin, a twin axis without room on the right, and
    a panel's labels running into its neighbour are found; render lays such a figure out
    again with constrained layout, which then fits."""
    from matplotlib.ticker import FuncFormatter
    fig, ax = new_figure()
    ax.plot([0, 1], [0, 1])
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.8f} (a long tick label)"))
    assert any("y axis is cut off" in p for p in layout_problems(fig, _drawn(fig)))
    problems = []
    render(fig, problems=problems)
    assert problems and fig.get_layout_engine() is not None
    assert layout_problems(fig, _drawn(fig)) == []

    fig, ax = new_figure()
    ax.plot([0, 1], [0, 1])
    ax.secondary_yaxis("right").set_ylabel("change (%)")
    assert any("cut off" in p for p in layout_problems(fig, _drawn(fig)))

    fig, (left, right) = new_figure(ncols=2)
    right.set_ylabel("a label\nover\nfour lines", fontsize=30)
    assert any("overlaps" in p for p in layout_problems(fig, _drawn(fig)))


def test_new_figure_refuses_what_it_cannot_lay_out():
    with pytest.raises(ValueError, match="colorbar = 'left'"):
        new_figure(colorbar="left")
    with pytest.raises(ValueError, match="no room inside the margins"):
        new_figure(width=0.9)
    with pytest.raises(ValueError, match="'bottm' is not one of left, bottom, top, right"):
        new_figure(margins={"bottm": 1.1})


def test_an_annotation_past_the_edge_or_into_a_neighbour_is_found():
    """Point labels (annotations) count as text: one running off the figure or into the next
    panel sends the figure to constrained layout, which keeps it inside."""
    fig, (left, right) = new_figure(ncols=2, width=4.0)
    for ax in (left, right):
        ax.plot([0, 1], [0, 1], "o-")
        ax.set_ylabel("max over approaches |a_c/a_c,Hertz − 1|")
    left.annotate("16 elements per a_c", (1, 1), xytext=(3, 3), textcoords="offset points",
                  fontsize=7)
    right.annotate("32 elements per a_c, far too long", (1, 0.5), xytext=(3, 3),
                   textcoords="offset points", fontsize=7)
    found = layout_problems(fig, _drawn(fig))
    assert any("cut off" in p and "text" in p for p in found), found
    assert any("overlaps" in p for p in found), found
    problems = []
    render(fig, problems=problems)
    assert problems and layout_problems(fig, _drawn(fig)) == []
    # the fixed spacing is released, or constrained layout would keep it as a minimum gap
    assert left.get_subplotspec().get_gridspec().wspace is None


def test_linear_tick_labels_are_plain_text_and_a_multiplier_stays_mathtext():
    """Plain labels spare mathtext a parse per label; an axis of 1e-7 values still reads its
    power of ten as ×10⁻⁷."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    fig, ax = new_figure()
    ax.plot([0, 1, 2], [1e-7, 2e-7, 3e-7])
    tidy(ax)
    FigureCanvasAgg(fig).draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert labels and not any("$" in lab for lab in labels), labels
    assert "10^{−7}" in ax.yaxis.get_offset_text().get_text()


def test_axis_regions_are_what_matplotlib_measures():
    """The layout check's axis boxes, read from the drawn ticks, equal matplotlib's own
    Axis.get_tightbbox to 0.01 px on log, linear (with a ×10ⁿ multiplier), rotated, twin,
    secondary and colorbar axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from powderbreak.plotting.figures import _all_axes, _axis_region
    fig, axes = new_figure(ncols=3, width=4.0, colorbar="shared")
    axes[0].loglog(np.geomspace(1e-6, 1e-2, 9), np.geomspace(1, 1e3, 9))
    axes[0].twinx().plot([1e-6, 1e-2], [3e-7, 9e-7])
    axes[1].plot([0, 1, 2], [1e-7, 2e-7, 3e-7])
    axes[1].tick_params(axis="x", labelrotation=45)
    axes[1].secondary_xaxis("top", functions=(lambda v: 2 * v, lambda v: v / 2))
    fig.colorbar(_image(axes[2]), ax=list(axes), label="C / C(solid)")
    tidy(*fig.axes)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    compared = 0
    for ax in _all_axes(fig):
        for axis in (ax.xaxis, ax.yaxis):
            mine, theirs = _axis_region(axis, renderer), axis.get_tightbbox(renderer)
            if theirs is None or theirs.width == 0:
                assert mine is None or mine.width == 0
                continue
            np.testing.assert_allclose(mine.bounds, theirs.bounds, atol=0.01)
            compared += 1
    assert compared >= 8


def _tick_panels():
    fig, axes = new_figure(ncols=3, width=4.0, colorbar="shared")
    axes[0].loglog(np.geomspace(1.3e-5, 8e-3, 9), np.geomspace(2, 7e3, 9), "o-")  # < 4 decades
    axes[0].twinx().semilogy([1e-6, 1e-2], [3e-7, 9e-4])
    axes[1].plot([0.1, 1.3, 2.2], [1e-7, 2e-7, 3e-7])
    axes[1].minorticks_on()
    axes[2].semilogx([0.02, 0.2], [0.2, 1.0])
    fig.colorbar(_image(axes[2]), ax=list(axes), label="C / C(solid)")
    return fig


def test_ticks_outside_the_view_are_not_made_and_the_drawing_is_unchanged(monkeypatch):
    """tidy's locators keep only the log axes' ticks in view: the PNG is byte-identical to
    the one drawn with every location matplotlib's locators give, with fewer tick objects
    made; linear axes keep all their locations (their label precision depends on them)."""
    from powderbreak.plotting import _ticks
    png = render(_tick_panels())["png"]
    fig = _tick_panels()
    render(fig)

    def made(figure):                      # on the log axes, where InView acts
        return sum(len(a.minorTicks) + len(a.majorTicks)
                   for ax in figure.axes for a in (ax.xaxis, ax.yaxis)
                   if a.get_scale() == "log")
    assert not isinstance(fig.axes[1].yaxis.get_major_locator(), _ticks.InView)
    monkeypatch.setattr(_ticks.InView, "__call__", lambda self: self.inner())
    fig_all = _tick_panels()
    assert render(fig_all)["png"] == png
    assert made(fig) < 0.8 * made(fig_all), (made(fig), made(fig_all))


def test_a_linear_axis_with_one_tick_in_view_keeps_its_labels():
    """The reviewer's case: one major tick in view of MultipleLocator(0.2) reads "1.0" with
    the precision matplotlib gives it, and its minor ticks stay."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.ticker import MultipleLocator
    fig, ax = new_figure()
    ax.plot([0, 1], [0.95, 1.05])
    ax.set_ylim(0.93, 1.07)
    ax.yaxis.set_major_locator(MultipleLocator(0.2))
    ax.minorticks_on()
    tidy(ax)
    FigureCanvasAgg(fig).draw()
    lo, hi = ax.get_ylim()
    shown = [t.get_text() for t in ax.get_yticklabels() if lo <= t.get_position()[1] <= hi]
    assert shown == ["1.0"]
    assert any(lo <= v <= hi for v in minor_tick_places(ax.yaxis))


def test_log_axes_of_another_base_keep_matplotlib_s_labels():
    fig, ax = new_figure()
    ax.plot([1, 1024], [1, 2])
    ax.set_xscale("log", base=2)
    tidy(ax)
    assert type(ax.xaxis.get_major_formatter()).__name__ == "LogFormatterSciNotation"


def test_a_tidied_figure_pickles():
    """Short and long log axes and a linear one: the formatters and locators tidy sets are
    module-level, so the figure pickles (and comes back drawing the same labels)."""
    import pickle

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    fig, (short, long, linear) = new_figure(ncols=3)
    short.loglog([0.02, 0.2], [0.2, 1.0])
    long.loglog([1e-6, 1e-2], [1.0, 10.0])
    linear.plot([0, 1], [1e-7, 3e-7])
    render(fig)
    back = pickle.loads(pickle.dumps(fig))
    FigureCanvasAgg(back).draw()
    assert [t.get_text() for t in back.axes[0].get_xticklabels()] == \
        [t.get_text() for t in short.get_xticklabels()]


def test_log_tick_labels_are_plain_powers_of_ten():
    """A long log axis reads 10⁻⁶ … 10⁻² in plain text (superscript digits), not mathtext."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from powderbreak.plotting.figures import power_of_ten_label
    fig, ax = new_figure()
    ax.loglog([1e-6, 1e-2], [1.0, 10.0])
    tidy(ax)
    FigureCanvasAgg(fig).draw()
    lo, hi = ax.get_xlim()
    labels = [t.get_text() for t in ax.get_xticklabels()
              if t.get_text() and lo <= t.get_position()[0] <= hi]
    assert {"10⁻⁶", "10⁻⁴", "10⁻²"} <= set(labels), labels
    assert not any("$" in lab for lab in labels)
    assert [power_of_ten_label(v) for v in (1e3, 2.5e-7, 1.0, 0.0, 999.9999999999)] == \
        ["10³", "2.5×10⁻⁷", "10⁰", "", "10³"]


@pytest.mark.parametrize("ncols", [1, 2])
def test_a_panel_colorbar_figure_that_does_not_fit_still_renders_whole(ncols):
    """Constrained layout cannot place a colorbar made beside one panel of the fixed grid;
    render then keeps the grid and grows the image to hold the long labels (nothing is cut
    off in the PNG it writes)."""
    import io

    from matplotlib.image import imread
    from matplotlib.ticker import FuncFormatter
    fig, axes = new_figure(ncols=ncols, width=4.0, colorbar="each")
    for ax in np.atleast_1d(axes):
        fig.colorbar(_image(ax), ax=ax, label="C / C(solid)")
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.6f} (a long label)"))
    problems, defects = [], []
    png = render(fig, problems=problems, defects=defects)["png"]
    assert problems[-1] == "constrained layout failed: the image grew to hold the text"
    # the grown image holds every text, but the second panel's long labels still reach
    # into the first panel's colorbar: the final check says so, and only then
    assert (any("overlaps <colorbar>" in d for d in defects) == (ncols == 2)), defects
    assert not any("cut off" in d for d in defects), defects
    height, width = imread(io.BytesIO(png)).shape[:2]
    box = fig.get_tightbbox(_drawn(fig))            # inches; the labels start left of 0
    assert box.x0 < 0
    # the image is the box of every text, with the 0.05 inch pad on each side
    assert abs(width - (box.width + 0.1) * PNG_DPI) <= 2
    assert abs(height - (box.height + 0.1) * PNG_DPI) <= 2


def test_plain_text_subscripts_are_drawn_as_subscripts():
    """"a_c" and "σ_f" in labels, titles and legends become mathtext subscripts when a figure
    is rendered; option names (vp_f_mat) and text already in $…$ are left alone."""
    from powderbreak.plotting.figures import new_figure, render, subscripts
    assert subscripts("depth z/a_c") == r"depth z/$a_\mathrm{c}$"
    assert subscripts("σ_f / E*") == r"$σ_\mathrm{f}$ / E*"
    assert subscripts("vp_f_mat = 10") == "vp_f_mat = 10"
    assert subscripts(r"$a_c$ given") == r"$a_c$ given"
    fig, ax = new_figure()
    ax.plot([1, 2], [1, 2], label="t_w = 2")
    ax.set_xlabel("r/a_c")
    ax.set_title("σ_f / E* = 0.36")
    ax.legend()
    render(fig)
    assert ax.get_xlabel() == r"r/$a_\mathrm{c}$" and ax.get_title().startswith("$σ_")
    assert ax.get_legend().get_texts()[0].get_text() == r"$t_\mathrm{w}$ = 2"


def test_the_layout_check_sees_left_and_right_titles_through_the_public_api():
    """A left title long enough to reach into the next panel is found (the check reads the
    titles among the panel's public children, no private attribute), and a short one is not;
    the tick formatter and the check use no private matplotlib names."""
    from pathlib import Path

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from powderbreak.plotting.figures import layout_problems, new_figure
    for title, found in (("a", False), ("a left title far too long " * 4, True)):
        fig, (ax, ax2) = new_figure(ncols=2, width=3.0)
        ax.set_title(title, loc="left")
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        problems = layout_problems(fig, canvas.get_renderer())
        assert any("title" in p for p in problems) == found, problems
    report = Path(__file__).parents[2] / "src" / "powderbreak" / "report"
    text = "".join(p.read_text(encoding="utf-8") for p in report.glob("*.py"))
    for private in ("_left_title", "_right_title", "_set_format", "._format"):
        assert private not in text, private


@pytest.mark.parametrize("loc", ["left", "center"])
def test_a_title_is_raised_above_its_panel_s_multiplier(loc):
    """Titles stand at the panel's top without matplotlib's automatic placement; one that
    would meet the y axis's ×10⁻⁷ multiplier is raised clear of it (by the 2 px gap), and
    one on a panel without a multiplier stays where matplotlib puts it (y = 1)."""
    fig, (ax, plain) = new_figure(ncols=2)
    ax.plot([0, 1, 2], [1e-7, 2e-7, 3e-7])
    plain.plot([0, 1, 2], [1.0, 2.0, 3.0])
    for panel in (ax, plain):
        panel.set_title("a title as wide as the panel, over its multiplier", loc=loc)
    render(fig)
    renderer = fig.canvas.get_renderer()
    multiplier = ax.yaxis.offsetText.get_window_extent(renderer)
    title = ax.title if loc == "center" else ax.get_children()[
        [id(c) for c in ax.get_children()].index(id(_left_title_of(ax)))]
    box = title.get_window_extent(renderer)
    assert multiplier.width > 0 and box.y0 >= multiplier.y1 + 1.0
    plain_title = _left_title_of(plain) if loc == "left" else plain.title
    assert plain_title.get_position()[1] == 1.0


def _left_title_of(ax):
    """The left title, through the public API: the Text child at x = 0 (left-aligned)."""
    from matplotlib.text import Text
    return next(c for c in ax.get_children() if isinstance(c, Text) and c not in ax.texts
                and c.get_ha() == "left" and c.get_text())


def test_wide_log_axes_have_minor_ticks_only_at_unlabelled_decades():
    """Over more than four decades the minor ticks are the decades without a label (none
    between them); a short log axis keeps its eight a decade."""
    from powderbreak.plotting.figures import WIDE_LOG_SPAN
    fig, (wide, short) = new_figure(ncols=2)
    wide.loglog([1e-9, 1e1], [1.0, 10.0])
    short.loglog([1.0, 1e3], [1.0, 10.0])
    render(fig)
    assert WIDE_LOG_SPAN == 4
    minor = minor_tick_places(wide.xaxis)
    assert minor.size and np.allclose(np.log10(minor), np.round(np.log10(minor)))
    majors = set(np.round(np.log10(wide.xaxis.get_majorticklocs())).astype(int))
    assert not majors & set(np.round(np.log10(minor)).astype(int))
    short_minor = minor_tick_places(short.xaxis)
    assert np.count_nonzero((short_minor > 10) & (short_minor < 100)) == 8


def test_markers_cut_by_the_frame_or_the_edge_are_found_and_warned_about():
    """A marker centred on the axis limit is drawn in half: found, for lines and scatters,
    and warned about when no list is given; the same markers drawn whole (clip_on=False, or
    inside the view) or wholly outside the view (hidden by the limits) are not."""
    from powderbreak.plotting.figures import FigureDefectWarning, clipped_markers
    fig, ax = new_figure()
    ax.plot([0.0, 0.5, 1.0], [0.0, 0.5, 1.0], "o", label="edge")
    ax.scatter([1.0], [0.5], s=40, label="dots")
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(-0.5, 1.5)
    defects = []
    render(fig, defects=defects)
    assert any("2 markers of line 'edge' cut by the panel's frame" in d for d in defects)
    assert any("1 marker of scatter 'dots'" in d for d in defects), defects
    with pytest.warns(FigureDefectWarning, match="cut by the panel's frame"):
        render(fig)
    fig, ax = new_figure()
    ax.plot([0.0, 0.5, 1.0], [0.0, 0.5, 1.0], "o", clip_on=False)
    ax.plot([0.5], [5.0], "s")                   # outside the view: hidden, not cut
    ax.scatter([0.5], [0.5], s=40)
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(-0.5, 1.5)
    defects = []
    render(fig, defects=defects)
    assert defects == []
    fig.canvas.draw()
    assert clipped_markers(fig) == []


def test_text_still_overlapping_after_the_relayout_is_a_defect():
    """An annotation over the neighbouring panel that constrained layout leaves where it is
    (out of the layout) stays there after the relayout: the final check reports it."""
    fig, (ax, other) = new_figure(ncols=2)
    ax.annotate("a note far into the next panel", (0.9, 0.5), xycoords="axes fraction",
                xytext=(1.4, 0.5), textcoords="axes fraction").set_in_layout(False)
    defects = []
    render(fig, defects=defects)
    assert any("overlaps" in d for d in defects), defects


def _marked_panels():
    """Log axes of every kind the marks must draw as matplotlib does: a twin, a colorbar, two
    panels sharing an axis, ticks pointing in on all four sides, a linear axis with minor
    ticks on."""
    fig, axes = new_figure(ncols=3, width=4.0, colorbar="shared", sharey=False)
    for ax in axes[:2]:
        ax.loglog(np.geomspace(2e-5, 7e-3, 9), np.geomspace(2, 7e3, 9), "o-")
    axes[0].twinx().semilogy([1e-6, 1e-2], [3e-7, 9e-4])
    axes[2].semilogx([3e-5, 5e-3], [0.2, 1.3])
    axes[2].sharex(axes[1])
    axes[1].tick_params(which="both", direction="in", top=True, right=True, length=5)
    axes[2].minorticks_on()
    fig.colorbar(_image(axes[2]), ax=list(axes), label="C / C(solid)")
    return fig


def test_minor_ticks_drawn_as_marks_are_matplotlib_s_own_ticks(monkeypatch):
    """The marks that stand for the minor ticks draw the very PNG matplotlib's own tick
    objects draw (byte for byte), with at most one minor tick object an axis (the template
    of the marks' look) instead of one a tick."""
    from powderbreak.plotting import figures
    fig = _marked_panels()
    png = render(fig)["png"]
    monkeypatch.setattr(figures, "_minor_ticks_as_marks", lambda axes: None)
    own = _marked_panels()
    assert render(own)["png"] == png

    def minor_objects(figure):
        return [len(a.minorTicks) for ax in figure.axes for a in (ax.xaxis, ax.yaxis)]
    assert max(minor_objects(fig)) <= 1
    assert sum(minor_objects(own)) > 10 * sum(minor_objects(fig)), minor_objects(own)
    # the places are matplotlib's: its minor locations in view, those of majors left out
    for ax_mark, ax_own in zip(fig.axes, own.axes):
        for axis, theirs in ((ax_mark.xaxis, ax_own.xaxis), (ax_mark.yaxis, ax_own.yaxis)):
            np.testing.assert_array_equal(minor_tick_places(axis), minor_tick_places(theirs))


def _pixels(png):
    import io

    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def _relaid_log():
    fig, ax = new_figure(width=3.1, height=2.6)      # long y labels: laid out again
    ax.semilogx([1, 1e4], [123456780.0, 123456789.0])
    return fig


def _relaid_linear():
    fig, ax = new_figure(width=3.2, height=2.6)
    ax.plot([0, 1], [123456780.0, 123456789.0])
    ax.minorticks_on()
    return fig


def _equal_aspect():                                 # the view widens when drawn
    fig, ax = new_figure()
    ax.loglog([1, 1e2], [1, 1e2])
    ax.set_aspect("equal", adjustable="datalim")
    return fig


def _shared_one_gridded():
    fig, axes = new_figure(ncols=2, sharex=True)
    for ax in axes:
        ax.loglog([1, 1e3], [1, 50])
    axes[0].grid(which="minor", axis="x")
    return fig


def _axis_off():
    fig, (ax, off) = new_figure(ncols=2)
    ax.loglog([1, 1e3], [1, 50])
    off.loglog([1, 1e3], [1, 50])
    off.set_axis_off()
    return fig


def _log_panel():
    fig, ax = new_figure()
    ax.loglog([1, 1e3], [1, 50])
    return fig


@pytest.mark.parametrize("build, change", [
    (_relaid_log, None), (_relaid_linear, None), (_equal_aspect, None),
    (_shared_one_gridded, None), (_axis_off, None),
    (_log_panel, lambda ax: ax.tick_params(which="minor", color="red", length=6)),
    (_log_panel, lambda ax: ax.set_xlim(3, 300)),
    (_log_panel, lambda ax: ax.minorticks_off()),
    (_log_panel, lambda ax: ax.minorticks_on()),
    (_log_panel, lambda ax: ax.spines["bottom"].set_position(("outward", 12))),
], ids=["relaid log", "relaid linear", "equal aspect", "shared, one gridded", "axis off",
        "tick_params after", "xlim after", "minorticks_off after", "minorticks_on after",
        "spine moved after"])
def test_marks_follow_what_the_drawing_does(monkeypatch, build, change):
    """A review's cases where marks placed once would go wrong: a panel resized by the second
    layout (other majors), a view set by the aspect at drawing, a shared axis of which one
    panel has a grid, an axis switched off, and changes made after a first render and then
    rendered again. The marks work out their places and look at each drawing: the pixels are
    matplotlib's own ticks'."""
    from powderbreak.plotting import figures

    def rendered():
        fig = build()
        render(fig, defects=[])
        if change is not None:
            change(fig.axes[0])
        return render(fig, defects=[])["png"]
    png = rendered()
    monkeypatch.setattr(figures, "_minor_ticks_as_marks", lambda axes: None)
    np.testing.assert_array_equal(_pixels(png), _pixels(rendered()))


def test_axes_with_minor_labels_or_grids_keep_their_ticks_and_tidy_is_idempotent():
    """A panel with a grid, or a linear axis whose minor ticks are labelled, keeps
    matplotlib's tick objects; a panel tidied on its own leaves the axis it shares with an
    untidied one alone; a figure rendered twice has its marks once (a line a side)."""
    from matplotlib.ticker import FuncFormatter

    from powderbreak.plotting._ticks import MinorTickMarks
    fig, (gridded, labelled, plain) = new_figure(ncols=3)
    for ax in (gridded, plain):
        ax.loglog([1.0, 1e3], [1.0, 10.0])
        ax.set_xlim(1.0, 1e3)
    gridded.grid(axis="y")
    labelled.plot([0.0, 1.0], [0.0, 1.0])
    labelled.minorticks_on()
    labelled.yaxis.set_minor_formatter(FuncFormatter(plain_label))
    render(fig)
    render(fig)

    def marks(ax):
        return sorted((m.tick_axis.axis_name, m.side) for m in ax.get_lines()
                      if isinstance(m, MinorTickMarks))
    assert marks(plain) == [("x", "tick1line"), ("x", "tick2line"), ("y", "tick1line"),
                            ("y", "tick2line")]
    assert marks(gridded) == [] and len(gridded.xaxis.minorTicks) > 5
    assert marks(labelled) == [("x", "tick1line"), ("x", "tick2line")]
    assert len(labelled.yaxis.minorTicks) > 5
    assert len(minor_tick_places(plain.xaxis)) == 24               # 2…9 in three decades
    shared, (one, other) = new_figure(ncols=2, sharex=True)
    for ax in (one, other):
        ax.loglog([1.0, 1e3], [1.0, 10.0])
    tidy(one)
    assert not any(m.tick_axis is one.xaxis for m in marks_of(one))
    assert len(minor_tick_places(other.xaxis)) > 10


def marks_of(ax):
    from powderbreak.plotting._ticks import MinorTickMarks
    return [m for m in ax.get_lines() if isinstance(m, MinorTickMarks)]


def plain_label(value, _position=None):
    return f"{value:g}"
