"""powderbreak: breakage of spray-dried powder in pneumatic conveying.

The physics core (``flow``, ``transport``, ``hertz``) is plain numpy/scipy; scenes and the
staged pipeline sit on top (``powderbreak.scenes``, ``powderbreak.pipeline``), with the
command line in ``powderbreak.cli``.
"""

__version__ = "0.1.0"
