"""powderbreak: breakage of spray-dried powder in pneumatic conveying.

The physics core (``flow``, ``transport``, ``hertz``) is plain numpy/scipy; scenes and the
staged pipeline sit on top (``powderbreak.scenes``, ``powderbreak.pipeline``), with the
command line in ``powderbreak.cli``.
"""

from ._version import __version__

__all__ = ["__version__"]
