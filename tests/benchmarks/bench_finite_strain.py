"""Benchmark: the finite-strain targets of issue 22 on two cores.

    python tests/benchmarks/bench_finite_strain.py [--repeats 5] [--out reports/benchmarks]

1. A finite-strain compression curve of a hollow sphere (t/a = 0.2) to δ/a = 0.3, with the
   compression table's settings (fem.compression.compression_path: 14 levels from 3e-4, a_c/4
   elements, fields): target ≤ 3 s. Each repeat builds its mesh afresh (the in-process memo
   and the disk cache cleared), so the figure is a cold call's; the first call of the
   process, which also imports scikit-fem and compiles nothing else, is reported apart.
2. The correction table with its finite-strain part (fem.correction, finite=True: six linear
   and six finite-strain curves on two worker processes), cold in a fresh cache, then read
   from the cache: target ≤ 60 s cold.
3. The compression table (ten walls to δ/a = 0.3), cold and cached, for the record.
4. A two-sphere finite-strain curve (fem.finite_pair, α/a = 0.5), cold, for the record.

Medians of ``--repeats`` runs for (1); the tables once cold and ``--repeats`` times cached.
The load average before and after is written beside.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time

from powderbreak.studies.timing import benchmark_arguments


def _fresh_meshes():
    from powderbreak.fem import meshes
    meshes.MESHES.clear()


def main(argv=None):
    args = benchmark_arguments(__doc__, argv, repeats=5)
    from powderbreak.cache import using_cache
    from powderbreak.fem.compression import DEFAULT_DISPLACEMENTS, compression_path, \
        compression_table
    from powderbreak.fem.correction import correction_table
    load_before = os.getloadavg()
    lines = ["# Finite strain: a compression curve and the tables (issue 22)", ""]
    # 1. the curve
    times = []
    first = None
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeats + 1):
            _fresh_meshes()
            with using_cache(os.path.join(tmp, f"c{k}"), True):
                t0 = time.perf_counter()
                curve, stopped, _ = compression_path(0.2, 0.3, DEFAULT_DISPLACEMENTS)
                dt = time.perf_counter() - t0
            if k == 0:
                first = dt
            else:
                times.append(dt)
    curve_median = statistics.median(times)
    lines += [f"1. Compression curve, t/a = 0.2, δ/a = 3e-4 … 0.3 ({len(DEFAULT_DISPLACEMENTS)} "
              f"levels, fields), a cold call (mesh built, no cache): median "
              f"**{curve_median:.2f} s** over {args.repeats} (min {min(times):.2f}, max "
              f"{max(times):.2f}); the process's first call {first:.2f} s (imports). Target "
              f"≤ 3 s: {'met' if curve_median <= 3 else 'NOT met'}. The curve reached "
              f"δ/a = {2 * curve.approach[-1]:.2f}" + (f" ({stopped})" if stopped else "") + "."]
    # 2. the correction table
    with tempfile.TemporaryDirectory() as tmp:
        _fresh_meshes()
        t0 = time.perf_counter()
        table = correction_table(0.3, cache_dir=tmp, finite=True)
        cold = time.perf_counter() - t0
        cached = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            correction_table(0.3, cache_dir=tmp, finite=True)
            cached.append(time.perf_counter() - t0)
    stopped = {w: c["stopped"] for (w, _), c in table.finite_curves.items() if c["stopped"]}
    lines += ["", f"2. Correction table with its finite-strain part (walls {table.walls}, "
              f"σ_f/E* {table.strengths[0]:g} … {table.strengths[-1]:g}), cold in a fresh cache "
              f"on two workers: **{cold:.1f} s** (target ≤ 60 s: "
              f"{'met' if cold <= 60 else 'NOT met'}); read from the cache: median "
              f"{statistics.median(cached):.3f} s. Finite-strain curves ending early: "
              + ("; ".join(f"t/a = {w:g}: {why}" for w, why in stopped.items()) or "none") + "."]
    # 3. the compression table
    with tempfile.TemporaryDirectory() as tmp:
        _fresh_meshes()
        t0 = time.perf_counter()
        compression_table(0.3, cache_dir=tmp)
        cold_c = time.perf_counter() - t0
        t0 = time.perf_counter()
        compression_table(0.3, cache_dir=tmp)
        cached_c = time.perf_counter() - t0
    lines += ["", f"3. Compression table (ten walls to δ/a = 0.3), cold on two workers: "
              f"{cold_c:.1f} s; cached {cached_c:.3f} s."]
    # 4. a two-sphere curve, for the record
    import numpy as np

    from powderbreak.fem.finite_pair import two_spheres_finite
    pair_times = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(2):
            _fresh_meshes()
            with using_cache(os.path.join(tmp, f"p{k}"), True):
                t0 = time.perf_counter()
                pair = two_spheres_finite((0.01, 0.05, 0.15, 0.3), 0.5, candidate_factor=1.4,
                                          elements_per_contact=6)
                path = pair.solve(np.geomspace(1e-4, 0.12, 16), fields=True)
                pair_times.append(time.perf_counter() - t0)
    lines += ["", f"4. Two-sphere finite-strain curve (solid, α/a = 0.5 (a/α = 2), a_c/6 "
              f"elements, 16 levels to z/a = 0.12, fields, the contact search at every "
              f"level), cold: {min(pair_times):.1f} s (of 2; {len(path.levels)} levels, "
              f"{path.stats.get('iterations', 0)} Newton iterations); for the record."]
    load_after = os.getloadavg()
    lines += ["", f"Load average (1/5/15 min) before {' '.join(f'{x:.2f}' for x in load_before)}, "
              f"after {' '.join(f'{x:.2f}' for x in load_after)}; {os.cpu_count()} cores."]
    text = "\n".join(lines) + "\n"
    (args.out / "finite_strain.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
