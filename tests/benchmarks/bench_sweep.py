"""Benchmark: a 16-variant sweep with finite-element stages, 1 vs 2 local workers, and the
Dask LocalCluster path against the process pool (cold caches each time).

    python tests/benchmarks/bench_sweep.py [--out reports/benchmarks]

The variants share the depth check (stress_depth), which is computed once before the fan-out.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from powderbreak.scenes import parse_scene
from powderbreak.studies.sweep import dask_executor, run_sweep

SCENE = """outputs = ["fem_stress", "stress_depth"]
figures = false
[fem_stress]
wall_thickness_ratios = [0.4]
write_vtu = false
[stress_depth]
walls = [0.4, 0.1]
contact_over_thickness = [0.05, 0.2]
"""
VARY = {"fem_stress.contact_radius": [0.004, 0.006, 0.008, 0.01, 0.015, 0.02, 0.03, 0.04],
        "fem_stress.support": ["inertia", "compression"]}
OUTPUTS = ["fem_stress.max_shear", "stress_depth.limit_t0.1"]


def timed(**kw):
    with tempfile.TemporaryDirectory() as cache:
        t0 = time.perf_counter()
        result = run_sweep(parse_scene(SCENE), VARY, OUTPUTS, cache_dir=cache, **kw)
        return time.perf_counter() - t0, result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="reports/benchmarks")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    t1, r1 = timed(jobs=1)
    rows.append(("process pool, 1 worker (in process)", t1))
    t2, r2 = timed(jobs=2)
    rows.append(("process pool, 2 workers", t2))
    t_start = time.perf_counter()
    executor, close = dask_executor(None, 2)
    t_cluster = time.perf_counter() - t_start
    try:
        t3, r3 = timed(executor=executor)
    finally:
        close()
    rows.append((f"Dask LocalCluster, 2 workers (+{t_cluster:.1f} s to start the cluster)", t3))
    same = [{k: v for k, v in r.items() if k != "traceback"} for r in r1.rows] == \
           [{k: v for k, v in r.items() if k != "traceback"} for r in r3.rows]
    lines = ["# Sweep: 16 variants with finite-element stages", "",
             f"Varied: {', '.join(VARY)}; shared stages computed once: "
             f"{', '.join(r1.shared_stages)}. Cold cache for every run.", "",
             "| executor | seconds |", "|---|---|"] + [f"| {n} | {t:.1f} |" for n, t in rows]
    lines += ["", f"Speed-up with 2 workers: {t1 / t2:.2f}; Dask against the pool: {t3 / t2:.2f}× "
              f"the time. Same table from every executor: {same}. Failed variants: "
              f"{len(r1.failed())}."]
    (out / "sweep.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
