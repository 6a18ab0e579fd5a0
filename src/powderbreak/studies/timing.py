"""Timing helpers shared by the convergence study and the benchmarks."""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path


def median_time(fn, repeats=3):
    """(median seconds over ``repeats`` calls of ``fn``, the last call's result)."""
    times, out = [], None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def benchmark_arguments(doc: str, argv=None, repeats=3, out="reports/benchmarks"):
    """Parse ``--repeats`` and ``--out`` for a benchmark script; the folder is created."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=repeats)
    ap.add_argument("--out", default=out)
    args = ap.parse_args(argv)
    args.out = Path(args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    return args
