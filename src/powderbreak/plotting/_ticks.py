"""The tick formatter and locator of :func:`powderbreak.plotting.figures.tidy`. Their own module,
importing matplotlib, so that :mod:`powderbreak.plotting.figures` can be imported without it;
classes at module level, so that a tidied figure can be pickled."""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import Locator, ScalarFormatter

_MATHTEXT = "$\\mathdefault{"


class PlainTicks(ScalarFormatter):
    """A :class:`~matplotlib.ticker.ScalarFormatter` whose tick labels are plain text and
    whose ×10ⁿ multiplier (when an axis needs one) is mathtext: mathtext parses and lays out
    every label it is given, an eighth of the default scene's figure time for labels like
    "0.5" (3.8 → 3.3 s). Through the public ``__call__`` only: the label matplotlib makes,
    unwrapped from its mathtext."""

    def __call__(self, x, pos=None):
        label = super().__call__(x, pos)
        if label.startswith(_MATHTEXT) and label.endswith("}$"):
            return label[len(_MATHTEXT):-2]
        return label


def in_view(axis, locations) -> np.ndarray:
    """Which ``locations`` (data coordinates) lie in the axis's view: matplotlib's own test
    of a tick being in view, in the scale's coordinates with a slack of 1e-10 of the view."""
    scale = axis.get_transform()
    with np.errstate(invalid="ignore", divide="ignore"):
        lo, hi = sorted(scale.transform(np.asarray(axis.get_view_interval(), float)))
        where = scale.transform(np.asarray(locations, float))
    slack = 1e-10 * (hi - lo)
    return (where >= lo - slack) & (where <= hi + slack)


class InView(Locator):
    """Another locator's ticks, only those in view, where at least two are. matplotlib makes
    a tick object (three lines, two texts) for every location before it drops those outside
    the view, and a log axis's locators reach a decade below the view and two above it. For
    log axes, whose labels do not depend on the other locations, the drawing is unchanged
    (the default scene's PNGs are byte-identical). Not for linear axes: a ScalarFormatter
    takes its label precision from every location, in view or not, and a minor locator
    between majors needs two of them."""

    def __init__(self, inner: Locator):
        self.inner = inner

    def set_axis(self, axis):
        super().set_axis(axis)
        self.inner.set_axis(axis)

    def __call__(self):
        locations = np.asarray(self.inner(), float)
        if self.axis is None or locations.size == 0:
            return locations
        shown = locations[in_view(self.axis, locations)]
        return shown if len(shown) >= 2 else locations

    def tick_values(self, vmin, vmax):
        return self.inner.tick_values(vmin, vmax)

    def nonsingular(self, v0, v1):
        return self.inner.nonsingular(v0, v1)

    def view_limits(self, vmin, vmax):
        return self.inner.view_limits(vmin, vmax)

    def set_params(self, **kwargs):
        self.inner.set_params(**kwargs)


#: The gid of the lines that draw an axis's minor tick marks (:class:`MinorTickMarks`),
#: followed by the axis's name ("x", "y").
MINOR_MARKS = "powderbreak-minor-ticks"


class MinorTickMarks(Line2D):
    """One side's (``side``: "tick1line" or "tick2line") minor ticks of an axis, drawn as the
    markers of one line: at each drawing, the places matplotlib would give them (the minor
    ``locator``'s locations, those on major ticks left out, those in view) in the look of the
    axis's minor ticks (its template tick: marker, size, width, colour, transform, so that
    tick_params and a moved spine apply). Draws only while the axis's minor locator is
    ``null`` (the NullLocator that took the locator's place: minorticks_on gives the ticks
    back to matplotlib) and the axis is shown."""

    def __init__(self, axis, locator, null, side):
        super().__init__([], [], linestyle="none")
        self.tick_axis, self.locator, self.null, self.side = axis, locator, null, side
        self.set(gid=f"{MINOR_MARKS} {axis.axis_name}", label="_minor ticks", clip_on=False,
                 in_layout=False, zorder=axis.get_zorder())

    def active(self) -> bool:
        axis = self.tick_axis
        return (axis.get_minor_locator() is self.null and axis.get_visible()
                and axis.axes.axison)

    def places(self) -> np.ndarray:
        """The minor ticks' places (data coordinates), as matplotlib's Axis would find them
        (``get_minorticklocs``, then the ticks in view)."""
        axis = self.tick_axis
        minor = np.asarray(self.locator(), float)
        if axis.remove_overlapping_locs and minor.size:
            transform = axis.get_transform()
            major = transform.transform(np.asarray(axis.get_majorticklocs(), float))
            lo, hi = sorted(transform.transform(np.asarray(axis.get_view_interval(), float)))
            on_major = np.isclose(transform.transform(minor)[:, None], major[None, :],
                                  atol=(hi - lo) * 1e-5, rtol=0).any(axis=1)
            minor = minor[~on_major]
        return minor[in_view(axis, minor)]

    def draw(self, renderer):
        if not self.active():
            return
        axis = self.tick_axis
        template = getattr(axis.get_minor_ticks(1)[0], self.side)
        places = self.places()
        if not template.get_visible() or places.size == 0:
            return
        self.update_from(template)
        self.set(label="_minor ticks", clip_on=False, linestyle="none")
        on_x = axis is axis.axes.xaxis
        at = np.full(places.shape, (template.get_ydata() if on_x else template.get_xdata())[0],
                     float)
        self.set_data(*((places, at) if on_x else (at, places)))
        super().draw(renderer)
