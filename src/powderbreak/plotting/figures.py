"""Figures for reports: matplotlib's object API (no pyplot, no global backend), one place
that sets resolution, formats and tick hygiene.

Library code builds a :class:`matplotlib.figure.Figure` directly, so drawing never touches
pyplot's global state (a user's interactive session, a backend already chosen) and a figure
is freed by garbage collection alone.
"""

from __future__ import annotations

import io
import re

import numpy as np

#: The formats a figure can be written in; PNG always, vector formats on request.
FORMATS = ("png", "svg", "pdf")

#: PNG resolution (dots per inch): journals ask for at least 150; 160 keeps a 5.5-inch figure
#: at 880 pixels, sharp on screen and in print.
PNG_DPI = 160


#: A log axis spanning more than this many decades has minor ticks only at its unlabelled
#: decades (:func:`tidy`).
WIDE_LOG_SPAN = 4

#: Room around the panels (inch) when the layout is fixed: tick labels and an axis label on
#: the left and below, a title above, a little on the right.
MARGINS = {"left": 0.8, "bottom": 0.6, "top": 0.4, "right": 0.2}
#: Room a colorbar's ticks and label take to the right of its panel(s), or a second y axis
#: (twinx) on the right (inch); the bar itself is taken from the panel, as matplotlib does.
SIDE_AXIS = 0.85


def new_figure(ncols: int = 1, width: float = 5.5, height: float = 3.8, nrows: int = 1, *,
               colorbar: str | None = None, right_axis: bool = False,
               margins: dict | None = None, **subplot_kw):
    """A new (Figure, axes) pair; ``width`` and ``height`` (inch) are per panel.

    The panels sit in fixed margins (:data:`MARGINS`, inch; ``margins`` overrides some of
    them, e.g. a deeper bottom under rotated tick labels) with room on the right for a
    colorbar (``colorbar="each"``: one per panel, ``"shared"``: one for all) or a second y
    axis (``right_axis``). A fixed layout draws once, where matplotlib's constrained layout
    measures every text twice before it draws (two thirds of a figure's time); :func:`render`
    checks that nothing is cut off or overlaps and lays out with constrained layout where
    something is.
    """
    from matplotlib.figure import Figure
    if colorbar not in (None, "each", "shared"):
        raise ValueError(f"colorbar = {colorbar!r}: use None, 'each' or 'shared'")
    unknown = sorted(set(margins or {}) - set(MARGINS))
    if unknown:
        raise ValueError(f"margins: {unknown[0]!r} is not one of {', '.join(MARGINS)}")
    m = {**MARGINS, **(margins or {})}
    side = SIDE_AXIS if (colorbar or right_axis) else 0.0
    between_cols = m["left"] + m["right"] + (side if colorbar == "each" else 0.0)
    between_rows = m["bottom"] + m["top"]
    fig_w, fig_h = width * ncols, height * nrows
    right = m["right"] + side
    panel_w = (fig_w - m["left"] - right - (ncols - 1) * between_cols) / ncols
    panel_h = (fig_h - m["bottom"] - m["top"] - (nrows - 1) * between_rows) / nrows
    if panel_w <= 0 or panel_h <= 0:
        raise ValueError(f"a {width:g} × {height:g} inch panel leaves no room inside the "
                         "margins")
    grid = {"left": m["left"] / fig_w, "right": 1 - right / fig_w,
            "bottom": m["bottom"] / fig_h, "top": 1 - m["top"] / fig_h,
            "wspace": between_cols / panel_w, "hspace": between_rows / panel_h}
    import matplotlib
    fig = Figure(figsize=(fig_w, fig_h))
    # titles at the panel's top: matplotlib's own placement measures both axes again for
    # every title at every drawing (a quarter of the figures' time); render() raises a title
    # that would meet its panel's ×10ⁿ multiplier
    with matplotlib.rc_context({"axes.titley": 1.0}):
        axes = fig.subplots(nrows, ncols, gridspec_kw=grid, **subplot_kw)
    return fig, axes


#: a symbol with a subscript as the labels write it in plain text: one Latin or Greek letter,
#: "_", one to three letters or digits, and no word around it (so option names such as
#: vp_f_mat are left alone)
_SUBSCRIPT = re.compile(r"(?<![\w$\\])([A-Za-zα-ωΑ-Ω])_([A-Za-z0-9]{1,3})(?![\w$])")


def subscripts(text: str) -> str:
    """Plain-text subscripts as matplotlib's mathtext draws them: "a_c/a" → "$a_\\mathrm{c}$/a",
    "σ_f / E*" → "$σ_\\mathrm{f}$ / E*" (text already in $…$ is left as it is)."""
    if "$" in text:
        return text
    return _SUBSCRIPT.sub(lambda m: f"${m.group(1)}_\\mathrm{{{m.group(2)}}}$", text)


def _render_subscripts(ax) -> None:
    """Every label, title and legend entry of a panel with its subscripts drawn."""
    for label in (ax.xaxis.label, ax.yaxis.label, ax.title):
        text = label.get_text()
        if text:
            label.set_text(subscripts(text))
    legend = ax.get_legend()
    if legend is not None:
        for t in legend.get_texts():
            t.set_text(subscripts(t.get_text()))


def tidy(*axes) -> None:
    """Readable ticks on every axis: no offset on linear axes (a bulk density reads 415.9, not
    +4.159e2 plus steps of 0.005), and no minor tick labels on log axes (they collide
    when a decade is short); subscripts written as a_c drawn as subscripts; unlabelled
    minor ticks drawn as one line of tick marks a side (:func:`_minor_ticks_as_marks`)."""
    from matplotlib.ticker import (FixedLocator, FuncFormatter, LogFormatterSciNotation,
                                   LogLocator, NullFormatter, NullLocator, ScalarFormatter)

    from ._ticks import InView, PlainTicks
    for ax in axes:
        _render_subscripts(ax)
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            if scale == "linear":
                if type(axis.get_major_formatter()) is ScalarFormatter:
                    axis.set_major_formatter(PlainTicks(useOffset=False, useMathText=True))
            elif scale == "log":
                lo, hi = sorted(ax.get_xlim() if axis is ax.xaxis else ax.get_ylim())
                if lo > 0 and hi / lo < 100:
                    # under two decades the powers of ten alone leave an axis with one or no
                    # number: label a few round values as plain numbers instead
                    axis.set_major_locator(FixedLocator(_round_log_ticks(lo, hi)))
                    axis.set_major_formatter(FuncFormatter(plain_number))
                elif (type(axis.get_major_formatter()) is LogFormatterSciNotation
                      and getattr(axis.get_transform(), "base", None) == 10):
                    axis.set_major_formatter(FuncFormatter(power_of_ten_label))
                # the minor labels matplotlib adds on short spans collide: none
                axis.set_minor_formatter(NullFormatter())
                if lo > 0 and hi / lo > 10.0**WIDE_LOG_SPAN:
                    # eight minor ticks a decade over many decades merge into a grey band
                    # (and cost a tick object each, a third of such a figure's drawing):
                    # minor ticks only at the decades left without a label
                    axis.set_minor_locator(LogLocator(base=10.0, subs=(1.0,), numticks=99))
                # a log axis's locators reach a decade below the view and two above: only
                # the ticks in view (their labels do not depend on the others)
                for locator, setter in ((axis.get_major_locator(), axis.set_major_locator),
                                        (axis.get_minor_locator(), axis.set_minor_locator)):
                    if not isinstance(locator, (InView, NullLocator)):
                        setter(InView(locator))
    _minor_ticks_as_marks(axes)


def minor_tick_places(axis) -> np.ndarray:
    """The places (data coordinates, sorted) where an axis's minor ticks are drawn now: by
    its marks once :func:`tidy` made them (:class:`~powderbreak.plotting._ticks.MinorTickMarks`),
    else matplotlib's minor tick locations in view."""
    from ._ticks import MinorTickMarks, in_view
    marks = [line for line in axis.axes.get_lines()
             if isinstance(line, MinorTickMarks) and line.tick_axis is axis and line.active()]
    if marks:
        return np.unique(marks[0].places())
    places = np.asarray(axis.get_minorticklocs(), float)
    return np.sort(places[in_view(axis, places)])


def _minor_ticks_as_marks(axes) -> None:
    """Each axis's unlabelled minor ticks as the marks of one line a side instead of a tick
    object each: matplotlib makes three lines and two texts for every tick (0.7 ms apiece, a
    third of the default scene's figure time, nine in ten of them minor ticks of log axes).
    The marks (:class:`~powderbreak.plotting._ticks.MinorTickMarks`) take the axis's minor
    locator, which is then a NullLocator, and work out their places and look as matplotlib
    would, each time they are drawn. Left as matplotlib's ticks: an axis with minor labels,
    a panel with a grid (matplotlib draws ticks and gridlines axis by axis), and an axis
    shared with a panel that is not among ``axes`` or does not qualify (axes that share an
    axis share its locator)."""
    from matplotlib.ticker import NullFormatter, NullLocator

    from ._ticks import MinorTickMarks
    tidied = {id(ax) for ax in axes}

    def gridded(ax):
        return any(tick.gridline.get_visible() for a in (ax.xaxis, ax.yaxis)
                   for tick in (a.get_major_ticks(1)[0], a.get_minor_ticks(1)[0]))

    def qualifies(ax, name):
        axis = getattr(ax, f"{name}axis")
        return (id(ax) in tidied and not gridded(ax)
                and isinstance(axis.get_minor_formatter(), NullFormatter))

    done = set()
    for ax in axes:
        for name in ("x", "y"):
            axis = getattr(ax, f"{name}axis")
            locator = axis.get_minor_locator()
            if id(axis.minor) in done or isinstance(locator, NullLocator):
                continue
            done.add(id(axis.minor))
            siblings = getattr(ax, f"get_shared_{name}_axes")().get_siblings(ax)
            if not all(qualifies(other, name) for other in siblings):
                continue
            null = NullLocator()
            axis.set_minor_locator(null)             # the siblings' too: one ticker
            for other in siblings:
                other_axis = getattr(other, f"{name}axis")
                for line in [m for m in other.get_lines() if isinstance(m, MinorTickMarks)
                             and m.tick_axis is other_axis]:
                    line.remove()                    # marks a later minorticks_on undid
                for side in ("tick1line", "tick2line"):
                    other.add_artist(MinorTickMarks(other_axis, locator, null, side))


_SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def plain_number(value, _position=None) -> str:
    """A tick label as the shortest plain number, "0.02" (a module-level function, so that
    a tidied figure pickles)."""
    return f"{value:g}"


def power_of_ten_label(value, _position=None) -> str:
    """A log axis's tick label as plain text: "10⁻⁵", "2×10³" (what matplotlib writes as
    mathtext, $10^{-5}$; mathtext parses each new label, about 10 ms apiece: 0.7 s of the
    default scene's figures)."""
    import math
    if not value > 0 or not math.isfinite(value):
        return ""
    exponent = math.floor(math.log10(value) + 1e-9)
    mantissa = value / 10.0**exponent
    power = "10" + str(exponent).translate(_SUPERSCRIPTS)
    return power if abs(mantissa - 1) < 1e-9 else f"{mantissa:.3g}×{power}"


def _round_log_ticks(lo: float, hi: float, most: int = 5) -> list:
    """Round values (1, 2, 5 × 10^k; finer mantissas on a short span) inside [lo, hi] for a
    log axis, at most ``most`` of them, evenly thinned."""
    import math
    for mantissas in ((1, 2, 5), (1, 1.5, 2, 3, 4, 5, 6, 7, 8, 9)):
        ticks = [m * 10.0**k for k in range(math.floor(math.log10(lo)) - 1,
                                            math.ceil(math.log10(hi)) + 1)
                 for m in mantissas if lo * (1 - 1e-9) <= m * 10.0**k <= hi * (1 + 1e-9)]
        if len(ticks) >= 2:
            break
    step = max(1, math.ceil(len(ticks) / most))
    return ticks[::step]


def mark_synthetic(fig, label: str) -> None:
    """Mark every panel of a figure made from synthetic data (a label that says so): a light
    "SYNTHETIC" across each panel, which no crop or copy of the figure loses."""
    if "synthetic" not in (label or "").lower():
        return
    for ax in fig.axes:
        ax.text(0.5, 0.5, "SYNTHETIC", transform=ax.transAxes, ha="center", va="center",
                rotation=25, fontsize=22, color="#b00020", alpha=0.13, zorder=0)


class FigureDefectWarning(UserWarning):
    """A rendered figure still has text that overlaps or is cut off, or a marker its frame
    cuts, after :func:`render` laid it out again."""


def render(fig, formats=("png",), *, problems: list | None = None,
           defects: list | None = None) -> dict[str, bytes]:
    """The figure's bytes in each of ``formats`` (subset of :data:`FORMATS`); axes are tidied
    first. Vector formats carry no creation date.

    The figure is drawn once at :data:`PNG_DPI`, and the PNG is that drawing. Should any text
    then be cut off at the figure's edge or overlap another panel (:func:`layout_problems`:
    long tick labels in a fixed layout), the figure is laid out again by constrained layout
    and redrawn (where constrained layout cannot place the grid, the fixed layout stays and
    the image grows to a tight bounding box instead); what forced it is appended to
    ``problems`` when a list is given (a figure that needs it deserves more room in
    :func:`new_figure`).

    The final drawing is checked again (:func:`layout_problems`, :func:`clipped_markers`):
    what is still wrong is appended to ``defects``, or, without a list, warned about
    (:class:`FigureDefectWarning`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image            # matplotlib's own dependency
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise ValueError(f"figure format {unknown[0]!r} is not one of {', '.join(FORMATS)}")
    tidy(*fig.axes)
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(PNG_DPI)
    canvas.draw()
    if _raise_titles(fig, canvas.get_renderer()):
        canvas.draw()
    found = layout_problems(fig, canvas.get_renderer()) if fig.get_layout_engine() is None else []
    grow = None                     # a tight bounding box: the canvas grows to hold the text
    if found:
        if problems is not None:
            problems.extend(found)
        released = _release_margins(fig)
        fig.set_layout_engine("constrained")
        try:
            canvas.draw()
        except (ZeroDivisionError, ValueError, FloatingPointError):
            # constrained layout cannot place some grids (a colorbar made beside one panel
            # of the fixed grid has zero-height rows): keep the fixed grid, and let the
            # image grow to hold every text instead
            fig.set_layout_engine("none")
            for grid, values in released:
                grid.update(**values)
            canvas.draw()
            grow = {"bbox_inches": "tight", "pad_inches": 0.05}
            if problems is not None:
                problems.append("constrained layout failed: the image grew to hold the text")
    renderer = canvas.get_renderer()
    remaining = (layout_problems(fig, renderer) if found or fig.get_layout_engine() is not None
                 else [])
    if grow is not None:                 # the image grows to hold what the edge cut off
        remaining = [p for p in remaining if "cut off at the figure's edge" not in p]
    remaining += clipped_markers(fig)
    if defects is not None:
        defects.extend(remaining)
    elif remaining:
        import warnings
        warnings.warn(f"figure {_figure_name(fig)}: " + "; ".join(remaining),
                      FigureDefectWarning, stacklevel=2)
    out = {}
    for f in formats:
        buf = io.BytesIO()
        if f == "png" and grow is None:
            # the drawing above (savefig would draw it again), without its alpha channel:
            # the figure is opaque, and RGB deflates faster than RGBA into a tenth fewer
            # bytes (PIL drops the channel in a fifth of numpy's time)
            width, height = canvas.get_width_height(physical=True)
            rgba = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(), "raw",
                                    "RGBA", 0, 1)
            rgb = np.frombuffer(rgba.convert("RGB").tobytes(), np.uint8)
            buf.write(png_bytes(rgb.reshape(height, width, 3), PNG_DPI))
        else:
            metadata = {"png": None, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[f]
            fig.savefig(buf, format=f, dpi=PNG_DPI, metadata=metadata, **(grow or {}))
        out[f] = buf.getvalue()
    return out


#: zlib's level for the PNGs: with no row filter, 4 writes a report's figures in as many
#: bytes as PIL's PNG writer (adaptive filters, level 6) in two fifths of its time
PNG_COMPRESSION = 4


def png_bytes(rgb, dpi: float) -> bytes:
    """An (height, width, 3) image of bytes as a PNG file: 8-bit RGB, every row unfiltered
    (a plot is runs of a few colours, which deflate finds as they are: row filters, which
    suit photographs, only cost time here), deflated at :data:`PNG_COMPRESSION`, with its
    resolution ``dpi`` (dots per inch) in a pHYs chunk."""
    import struct
    import zlib
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3 or 0 in rgb.shape:
        raise ValueError(f"a PNG needs an (height, width, 3) array of uint8, not "
                         f"{rgb.dtype} of shape {rgb.shape}")
    height, width = rgb.shape[:2]
    rows = np.hstack([np.zeros((height, 1), np.uint8), rgb.reshape(height, 3 * width)])

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data)))
    per_metre = round(dpi / 0.0254)
    return b"".join([b"\x89PNG\r\n\x1a\n",
                     chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)),
                     chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),
                     chunk(b"IDAT", zlib.compress(rows.tobytes(), PNG_COMPRESSION)),
                     chunk(b"IEND", b"")])


def _figure_name(fig) -> str:
    """A figure's name for a message: its first panel's label or title, else "(untitled)"."""
    for ax in fig.axes:
        for text in (ax.get_label(), ax.get_title(), ax.get_xlabel()):
            if text and not text.startswith("<"):
                return repr(text[:40])
    return "(untitled)"


def clipped_markers(fig, tolerance: float = 0.5) -> list[str]:
    """The markers drawn in part: a marker of a line or a scatter whose panel's frame (or,
    unclipped, the figure's edge) cuts it, though part of it shows. A marker wholly outside
    the view is hidden by the axis limits, not cut, and is not reported. Of a drawn figure
    (the places are display pixels); ``tolerance`` in pixels."""
    from matplotlib.collections import PathCollection
    px = fig.dpi / 72.0                              # pixels per point
    found = []

    def cut(name, what, centres, radii, clip_box):
        centres = np.asarray(centres, float).reshape(-1, 2)
        radii = np.broadcast_to(np.asarray(radii, float), centres.shape[:1])
        ok = np.all(np.isfinite(centres), axis=1)
        centres, radii = centres[ok], radii[ok]
        if centres.size == 0:
            return
        lo = np.array([clip_box.x0, clip_box.y0]) - tolerance
        hi = np.array([clip_box.x1, clip_box.y1]) + tolerance
        shows = np.all((centres + radii[:, None] > lo) & (centres - radii[:, None] < hi), axis=1)
        whole = np.all((centres - radii[:, None] >= lo) & (centres + radii[:, None] <= hi),
                       axis=1)
        n = int(np.count_nonzero(shows & ~whole))
        if n:
            where = "the panel's frame" if clip_box is not fig.bbox else "the figure's edge"
            found.append(f"{name}: {n} marker{'s' if n > 1 else ''} of {what} cut by {where}")

    for i, ax in enumerate(_all_axes(fig)):
        if not ax.get_visible():
            continue
        name = ax.get_label() or f"axes {i}"
        for line in ax.get_lines():
            marker = line.get_marker()
            if not line.get_visible() or marker in (None, "", " ", "None", "none"):
                continue
            x, y = (np.asarray(v, float) for v in line.get_data())
            centres = line.get_transform().transform(np.column_stack([x, y]))
            radius = (line.get_markersize() + line.get_markeredgewidth()) / 2 * px
            box = ax.bbox if line.get_clip_on() else fig.bbox
            cut(name, f"line {line.get_label()!r}", centres, radius, box)
        for coll in ax.collections:
            if not (isinstance(coll, PathCollection) and coll.get_visible()
                    and len(coll.get_offsets())):
                continue
            centres = coll.get_offset_transform().transform(coll.get_offsets())
            sizes = coll.get_sizes() if len(coll.get_sizes()) else [36.0]
            widths = coll.get_linewidths() if len(coll.get_linewidths()) else [0.0]
            radius = (np.sqrt(np.asarray(sizes, float)) / 2
                      + np.asarray(widths, float)[:1] / 2) * px
            if radius.size not in (1, len(centres)):
                radius = radius[:1]
            box = ax.bbox if coll.get_clip_on() else fig.bbox
            cut(name, f"scatter {coll.get_label()!r}", centres, radius, box)
    return found


def _release_margins(fig) -> list:
    """Hand the panels' grids back to a layout engine: the fixed margins and spacings of
    :func:`new_figure` would otherwise be kept by constrained layout as minimum gaps.
    Returns (grid, its former values) to restore them."""
    grids = {id(g): g for g in (ax.get_subplotspec().get_topmost_subplotspec().get_gridspec()
                                for ax in fig.axes if ax.get_subplotspec() is not None)}
    keys = ("left", "right", "bottom", "top", "wspace", "hspace")
    released = [(grid, {k: getattr(grid, k) for k in keys}) for grid in grids.values()]
    for grid in grids.values():
        grid.update(**dict.fromkeys(keys))
    return released


def layout_problems(fig, renderer, tolerance: float = 1.0) -> list[str]:
    """What a drawn figure's layout gets wrong: a panel's tick labels, axis labels, title or
    legend cut off at the figure's edge, or reaching into another panel (its frame or its
    texts). A twin axis shares its panel's frame and may overlap it; ``tolerance`` in
    pixels."""
    edge = fig.bbox.padded(tolerance)
    panels, problems = [], []
    for i, ax in enumerate(_all_axes(fig)):
        if not ax.get_visible():
            continue
        name = ax.get_label() or f"axes {i}"
        texts = _text_regions(ax, renderer)
        panels.append((name, ax, texts))
        for what, box in texts:
            if not (edge.x0 <= box.x0 and box.x1 <= edge.x1
                    and edge.y0 <= box.y0 and box.y1 <= edge.y1):
                problems.append(f"{name}: the {what} is cut off at the figure's edge")
    for k, (name, ax, texts) in enumerate(panels):
        for other_name, other, other_texts in panels[k + 1:]:
            if np.allclose(ax.bbox.bounds, other.bbox.bounds) or other in ax.child_axes:
                continue                       # a twin or a secondary axis: one frame
            for (what, box), (other_what, other_box) in (
                    [(t, (f"frame", other.bbox)) for t in texts]
                    + [((f"frame", ax.bbox), t) for t in other_texts]
                    + [(t, u) for t in texts for u in other_texts]):
                inner = other_box.padded(-tolerance)
                if inner.width > 0 and inner.height > 0 and box.overlaps(inner):
                    problems.append(f"{name}'s {what} overlaps {other_name}'s {other_what}")
    return problems


def _all_axes(fig) -> list:
    """The figure's axes with their secondary axes (children, not in ``fig.axes``)."""
    found = []

    def add(ax):
        found.append(ax)
        for child in ax.child_axes:
            add(child)
    for ax in fig.axes:
        add(ax)
    return found


def _text_regions(ax, renderer) -> list:
    """(what, display box) of each axis' tick labels with its label, the title, the legend
    and the texts (annotations) of an axes."""
    regions = []
    for what, axis in (("x axis", ax.xaxis), ("y axis", ax.yaxis)):
        box = _axis_region(axis, renderer) if axis.get_visible() else None
        if box is not None and box.width > 0:
            regions.append((what, box))
    for title in _titles(ax):
        regions.append(("title", title.get_window_extent(renderer)))
    legend = ax.get_legend()
    if legend is not None and legend.get_visible():
        regions.append(("legend", legend.get_window_extent(renderer)))
    for text in ax.texts:                # annotations and texts placed in the panel
        if text.get_visible() and text.get_text():
            regions.append((f"text {text.get_text()[:20]!r}", text.get_window_extent(renderer)))
    return regions


def _titles(ax) -> list:
    """A panel's shown titles (centre, left, right): its own Text children that are not
    among its placed texts, found through the public ``get_children``."""
    from matplotlib.text import Text
    placed = {id(t) for t in ax.texts}
    return [c for c in ax.get_children() if isinstance(c, Text) and id(c) not in placed
            and c.get_text() and c.get_visible()]


def _raise_titles(fig, renderer, gap: float = 2.0) -> bool:
    """Raise each title that meets the ×10ⁿ multiplier of its panel's y axis (or of a twin's)
    to ``gap`` pixels above it, as matplotlib's automatic placement would; whether any
    moved (the figure must then be drawn again)."""
    moved = False
    for ax in fig.axes:
        multipliers = [other.yaxis.offsetText.get_window_extent(renderer)
                       for other in fig.axes
                       if np.allclose(other.bbox.bounds, ax.bbox.bounds)
                       and other.yaxis.offsetText.get_visible()
                       and other.yaxis.offsetText.get_text()]
        for title in _titles(ax) if multipliers else ():
            box = title.get_window_extent(renderer)
            if any(box.overlaps(m) for m in multipliers):
                top = max(m.y1 for m in multipliers)
                x, y = title.get_position()
                title.set_position((x, y + (top + gap - box.y0) / ax.bbox.height))
                moved = True
    return moved


def _axis_region(axis, renderer):
    """The display box of a drawn axis: its tick labels in view, its label and its offset
    text. This is what ``Axis.get_tightbbox`` measures, read from the ticks the drawing left
    set instead of updating them again and measuring every empty minor label (15 ms an
    axes, half the layout check's time)."""
    from matplotlib.transforms import Bbox

    from ._ticks import in_view
    boxes = []
    for ticks, locations in ((axis.majorTicks, axis.get_majorticklocs()),
                             (axis.minorTicks, axis.get_minorticklocs())):
        labels = [(tick, label) for tick in ticks[:len(locations)]
                  for label in (tick.label1, tick.label2)
                  if label.get_visible() and label.get_text()]
        if not labels:
            continue
        shown = in_view(axis, [tick.get_loc() for tick, _ in labels])
        boxes += [label.get_window_extent(renderer)
                  for (_, label), keep in zip(labels, shown) if keep]
    for text in (axis.label, axis.offsetText):
        if text.get_visible() and text.get_text():
            boxes.append(text.get_window_extent(renderer))
    return Bbox.union(boxes) if boxes else None


def save(fig, path, formats=("png",)) -> list:
    """Write the figure next to ``path`` (its stem) in each format; returns the paths."""
    from pathlib import Path
    path = Path(path)
    written = []
    for f, content in render(fig, formats).items():
        p = path.with_suffix(f".{f}")
        p.write_bytes(content)
        written.append(p)
    return written


def micrometres(radii):
    """Radii (m) as µm for axis labels."""
    return 1e6 * radii
