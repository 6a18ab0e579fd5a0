"""The tick formatter and locator of :func:`powderbreak.plotting.figures.tidy`. Their own module,
importing matplotlib, so that :mod:`powderbreak.plotting.figures` can be imported without it;
classes at module level, so that a tidied figure can be pickled."""

from __future__ import annotations

import numpy as np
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
