"""Large arrays without transparent huge pages.

numpy asks the kernel for transparent huge pages on every large array (``madvise``). Where
the kernel then defragments memory to find one at the first touch (``defrag = madvise``, the
usual setting, on a machine up for long beside other programs), each new array stalls: on
this machine the first assembly of a 39k-unknown stiffness took 0.6 s against 0.06 s for the
same call again; the correction table's six load curves take 9.4 s with the advice and 7.4 s
without, the default scene 13.4 s and 12.1 s, its system time 3.3 s and 1.8 s
(reports/benchmarks/memory.md). powderbreak's arrays live for one kernel
call each, so small pages cost it nothing measurable. The command line, :func:`run_scene`,
the correction table's builder and every pool worker run with the advice off
(:func:`small_pages`); numpy's own setting is restored on the way out. ``NUMPY_MADVISE_HUGEPAGE=1`` is not overridden outside these.
"""

from __future__ import annotations

import contextlib

#: The environment variable that switches the advice off ("off"), for a benchmark that
#: measures its effect: read at each use (and seen by pool workers), it changes speed only.
SWITCH = "POWDERBREAK_SMALL_PAGES"


def enabled() -> bool:
    """Whether powderbreak turns the advice off (:data:`SWITCH` is not "off")."""
    import os
    return os.environ.get(SWITCH, "on").strip().lower() != "off"


def _setter():
    """numpy's switch of the huge-page advice (numpy ≥ 1.20), or None where it has none."""
    for module in ("numpy._core.multiarray", "numpy.core.multiarray"):
        try:
            return __import__(module, fromlist=["_set_madvise_hugepage"])._set_madvise_hugepage
        except (ImportError, AttributeError):
            continue
    return None


def advise_small_pages() -> bool | None:
    """Turn numpy's huge-page advice off for the rest of this process; returns the previous
    setting (None: nothing was changed)."""
    setter = _setter() if enabled() else None
    return None if setter is None else bool(setter(False))


@contextlib.contextmanager
def small_pages():
    """numpy's huge-page advice off inside the block, as it was after it."""
    previous = advise_small_pages()
    try:
        yield
    finally:
        if previous is not None:
            _setter()(previous)
