"""Timing helpers shared by the convergence study and the benchmarks."""

from __future__ import annotations

import argparse
import contextlib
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


def _spin(stop):
    while not stop.is_set():
        sum(range(10000))


def _matmul(stop):
    import numpy as np
    a = np.random.default_rng(0).uniform(size=(600, 600))
    while not stop.is_set():
        a = (a @ a) / 600.0


@contextlib.contextmanager
def background_load(processes=2, work="spin"):
    """Run ``processes`` busy background processes for the duration of the block: 'spin'
    (a pure-Python loop, one core each) or 'matmul' (a multithreaded matrix product loop,
    which competes for BLAS threads too). The load of the benchmarks' "busy" rows."""
    import multiprocessing
    target = {"spin": _spin, "matmul": _matmul}[work]
    stop = multiprocessing.Event()
    workers = [multiprocessing.Process(target=target, args=(stop,), daemon=True)
               for _ in range(processes)]
    for w in workers:
        w.start()
    if workers:
        time.sleep(0.5)         # let them take their cores before the timing starts
    try:
        yield
    finally:
        stop.set()
        for w in workers:
            w.join()
