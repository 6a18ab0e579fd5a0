"""Benchmark: numpy's transparent-huge-page advice against small pages
(powderbreak._memory), on the correction table's six load curves in one process and on the
default scene cold, each run in a fresh process, the two variants interleaved A B A B.

    python tests/benchmarks/bench_memory.py [--repeats 3] [--out reports/benchmarks]

Writes memory.md: medians, with user and system CPU seconds of the scene runs (the kernel's
page work shows as system time), and the machine's huge-page settings.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from powderbreak.studies.timing import benchmark_arguments

TABLE = """
import time
import os
os.environ["POWDERBREAK_SMALL_PAGES"] = {switch!r}
from powderbreak import _memory
from powderbreak._threads import blas_threads
from powderbreak.fem import correction as C
with _memory.small_pages(), blas_threads(1):
    t0 = time.perf_counter()
    for t in C.DEFAULT_WALLS:
        C._curve((t, 1.0, tuple(C.DEFAULT_STRENGTHS), 0.3, 2, True))
print(time.perf_counter() - t0)
"""

SCENE = """
import sys
import os
os.environ["POWDERBREAK_SMALL_PAGES"] = {switch!r}
from powderbreak import _memory
from powderbreak.cli import main
sys.exit(main(["run", "--out", {out!r}, "--cache-dir", {cache!r}, "--quiet", "--jobs", "2"]))
"""


def _children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime, r.ru_stime


def _run(code: str) -> tuple[float, float, float, str]:
    """(wall, user, system) seconds of a fresh process running ``code``, and its output."""
    u0, s0 = _children_cpu()
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout
    wall = time.perf_counter() - t0
    u1, s1 = _children_cpu()
    return wall, u1 - u0, s1 - s0, out


def _setting(name):
    try:
        return Path(f"/sys/kernel/mm/transparent_hugepage/{name}").read_text().strip()
    except OSError:
        return "unknown"


def main(argv=None):
    args = benchmark_arguments(__doc__, argv)
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for enabled in (True, False):
                table = float(_run(TABLE.format(switch="on" if enabled else "off"))[3])
                rows.setdefault(("table", enabled), []).append((table, None, None))
                out, cache = f"{tmp}/o{i}{enabled}", f"{tmp}/c{i}{enabled}"
                wall, user, system, _ = _run(SCENE.format(switch="on" if enabled else "off", out=out, cache=cache))
                rows.setdefault(("scene", enabled), []).append((wall, user, system))
                summary = json.loads(Path(out, "summary.json").read_text())
                print(i, enabled, f"table {table:.2f} s, scene {wall:.1f} s",
                      f"({len(summary['stages_run'])} stages)")

    def med(key, k):
        return statistics.median(r[k] for r in rows[key])

    lines = ["# Huge pages: numpy's advice against small pages", "",
             f"Fresh processes, {args.repeats} interleaved runs of each variant, medians. "
             "'small pages' is the package's default (`powderbreak._memory`); 'huge-page "
             "advice' is numpy's own. This machine: transparent_hugepage "
             f"enabled `{_setting('enabled')}`, defrag `{_setting('defrag')}`.", "",
             "| what | small pages (s) | huge-page advice (s) | ratio |", "|---|---|---|---|"]
    for key, label in (("table", "correction table, 6 load curves, one process"),
                       ("scene", "default scene cold, `--jobs 2`, wall")):
        a, b = med((key, True), 0), med((key, False), 0)
        lines.append(f"| {label} | {a:.2f} | {b:.2f} | {b / a:.2f} |")
    for k, label in ((1, "user CPU"), (2, "system CPU")):
        a, b = med(("scene", True), k), med(("scene", False), k)
        lines.append(f"| default scene cold, {label} | {a:.2f} | {b:.2f} | {b / a:.2f} |")
    (args.out / "memory.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
