"""Benchmark: BLAS threads in the small dense and many-right-hand-side kernels — the
correction table (contact set-up and active set) and the population balance (256 bins, 20
bends) — with the package's internal one-thread limit and without it, idle and beside two busy
background processes (each a multithreaded matrix product loop).

    python tests/benchmarks/bench_threads.py [--repeats 3] [--out reports/benchmarks]

Variants interleaved A B A B in one process; medians. Writes threads.md.
"""

from __future__ import annotations

import os
import time

import numpy as np

from powderbreak import _threads
from powderbreak import population as pb
from powderbreak.studies.timing import background_load, benchmark_arguments


def _table():
    from powderbreak.fem.correction import build_table
    build_table(0.3)


def _population():
    n = 256
    x = np.geomspace(1e-12, 1e-9, n)
    K = np.random.default_rng(0).uniform(0, 1, (n, n)) * 1e-4
    K = 0.5 * (K + K.T)
    N0 = np.exp(-((np.log(x) - np.log(1e-10)) ** 2)) / x
    N0 = N0 / (N0 @ x)
    segs = [item for i in range(20) for item in ((f"s{i}", 0.25), (f"b{i}", 0.04))]
    pb.integrate(x, N0, pb.binary_uniform(), lambda k, N: (K @ N) * 50 if k % 2 else 0 * N,
                 segs, rtol=1e-6, jacobian=lambda k, N: K * 50 if k % 2 else 0 * K)


def _time(fn, enabled):
    os.environ[_threads.SWITCH] = "on" if enabled else "off"
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(argv=None):
    args = benchmark_arguments(__doc__, argv, repeats=3)
    lines = ["# BLAS threads in the small kernels", "",
             f"Medians of {args.repeats} interleaved runs (s); 'limited' is the package's default "
             "(one BLAS thread inside these kernels), 'library default' lets OpenBLAS use its "
             "threads.", "", "| kernel | load | limited | library default | ratio |",
             "|---|---|---|---|---|"]
    for load in ("idle", "two busy processes"):
        try:
            with background_load(0 if load == "idle" else 2, work="matmul"):
                for name, fn in (("correction table (6 curves)", _table),
                                 ("population balance, 256 bins, 20 bends", _population)):
                    on, off = [], []
                    for _ in range(args.repeats):
                        on.append(_time(fn, True))
                        off.append(_time(fn, False))
                    a, b = float(np.median(on)), float(np.median(off))
                    lines.append(f"| {name} | {load} | {a:.3g} | {b:.3g} | {b / a:.2f} |")
        finally:
            os.environ.pop(_threads.SWITCH, None)
    (args.out / "threads.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
