"""Matplotlib set-up for stage figures, imported only when a figure is drawn."""

from __future__ import annotations


def figure(ncols: int = 1, width: float = 5.5, height: float = 3.8):
    """A new (figure, axes) pair on the non-interactive Agg backend."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height), constrained_layout=True)
    return fig, axes


def micrometres(radii):
    """Radii (m) as µm for axis labels."""
    return 1e6 * radii
