"""Benchmark: the fracture-rate kernel on 256 bins, the population balance through a 20-bend
line with 100 bins, and error against run time for the grid size (Ziff–McGrady, S = x).

    python tests/benchmarks/bench_population.py [--repeats 5] [--out reports/benchmarks]

Targets (issue): kernel ≤ 10 ms on 256 bins; 20 bends with 100 bins ≤ 1 s; 256 bins
through 20 bends ≤ 0.3 s beside two busy processes (issue 12). Medians of
``--repeats`` runs, all variants in one process; writes population.md and population.png.
"""

from __future__ import annotations

import warnings

import numpy as np

from powderbreak import collisions as co
from powderbreak import hertz as hz
from powderbreak import population as pb
from powderbreak import transport as tr
from powderbreak.errors import StokesRangeWarning
from powderbreak.parameter_sets import PARAMETER_SETS
from powderbreak.studies.timing import background_load, benchmark_arguments, median_time


def main(argv=None):
    args = benchmark_arguments(__doc__, argv, repeats=5)
    out = args.out
    warnings.simplefilter("ignore", StokesRangeWarning)
    p = PARAMETER_SETS["report_table3"]
    lines = ["# Collision statistics and population balance: run time", ""]
    a = np.geomspace(5e-6, 5e-4, 256)
    v = tr.drift_velocity(a, 300.0, 1.81e-5, 1.0, 20.0)
    ec = hz.critical_energy(a[:, None], a[None, :], p.material)
    rel = co.terminal_drift_relative_speeds(v, 0.04)
    rows = []
    for name, kw in (("threshold", {}), ("weibull", {}), ("vogel_peukert", {"f_mat": 10.0})):
        model = co.breakage_model(name, **kw)
        t, _ = median_time(lambda: co.collision_statistics(a, rel, 300.0, ec, model), args.repeats)
        rows.append((name, t))
    lines += ["## Fracture-rate kernel, 256 bins (pair matrices and breakage integral)", "",
              "| model | ms |", "|---|---|"] + [f"| {n} | {t * 1e3:.2f} |" for n, t in rows]
    reference = {}
    rows = [_line(100, "ROS34PW2", 1e-6, "idle", args.repeats, p, reference)[0]]
    timings = {}
    for load in ("idle", "busy"):
        with background_load(2 if load == "busy" else 0):
            for method, rtol in (("ROS34PW2", 1e-6), ("ROS34PW2", 1e-4), ("BDF", 1e-6)):
                row, t = _line(256, method, rtol, load, args.repeats, p, reference)
                rows.append(row)
                timings[method, rtol, load] = t
    lines += ["", "## Population balance, 20 bends (and 20 straight runs)", "",
              "The default atol (1e-9 of the volume per bin); the error is "
              "Σ x_i |N_i − N_i,ref| / Σ x_i N_i,ref at the outlet against BDF at rtol 1e-11, "
              "atol 1e-15; 'busy' beside two busy background processes (one core each). "
              "Variants one after another in one process, medians of "
              f"{args.repeats}.", "",
              "| bins | method | rtol | load | ms (median) | error | volume drift "
              "| rate evaluations | broken fraction |",
              "|---|---|---|---|---|---|---|---|---|", *rows, "",
              "ROS34PW2 (the default) is a Rosenbrock–W method whose stages are triangular "
              "solves; a step rewrites only the diagonal of its column-scaled stage matrix "
              "(population.integrate). BDF is scipy's, with the full Jacobian factorised by "
              "dense LU.", "",
              f"Target (issue 12): 256 bins through 20 bends ≤ 0.3 s under load. Measured: "
              f"ROS34PW2 {timings['ROS34PW2', 1e-6, 'busy']:.2f} s busy at rtol 1e-6 (its "
              "error a tenth of BDF's), "
              f"{timings['ROS34PW2', 1e-4, 'busy']:.2f} s at rtol 1e-4 (BDF's error at "
              f"1e-6); BDF {timings['BDF', 1e-6, 'busy']:.2f} s busy, "
              f"{timings['BDF', 1e-6, 'idle']:.2f} s idle. Before: ROS34PW2 0.38 s busy at rtol "
              "1e-6, 0.24 s idle, when each step formed the whole stage matrix (the previous "
              "run of this benchmark); 0.40 s idle with BDF (the run before); 13.4 s with "
              "OpenBLAS's default threads (5–25 s), as filed."]
    from powderbreak.studies.convergence import population
    conv = population(max(1, args.repeats // 2))
    lines += ["", "## Error against run time, Ziff–McGrady S = x, n0 = e^-x, t = 1", "",
              "The largest error of the cumulative number above each cell edge, over M0 (the "
              "first cell left out: it keeps the volume of the fragments below the first pivot, "
              "not their number, which is what made the total M0 converge at order 1.5).", "",
              "| bins | ms | error |", "|---|---|---|"]
    lines += [f"| {r['knob']} | {r['seconds'] * 1e3:.1f} | {r['error']:.2e} |" for r in conv]
    bins = [int(r["knob"].split()[0]) for r in conv]
    rate = -np.polyfit(np.log(bins), np.log([r["error"] for r in conv]), 1)[0]
    lines += ["", f"Observed order in the number of bins: {rate:.2f} (second order expected)."]
    (out / "population.md").write_text("\n".join(lines) + "\n")
    from powderbreak.plotting.figures import new_figure, save, tidy
    fig, ax = new_figure(width=5.5, height=4.0)
    ax.loglog([r["seconds"] for r in conv], [r["error"] for r in conv], "o-")
    for n, r in zip(bins, conv):
        ax.annotate(str(n), (r["seconds"], r["error"]), fontsize=8)
    ax.set_xlabel("run time (s)")
    ax.set_ylabel("max |N(>x) − N_exact(>x)| / M0")
    ax.set_title("fixed pivot, binary uniform, S = x")
    tidy(ax)
    save(fig, out / "population.png")
    print("\n".join(lines))


def _line(n, method, rtol, load, repeats, p, reference):
    """The 20-bend line on n bins (Vogel–Peukert, drift relative speeds) with ``method`` at
    ``rtol``: a table row and the median time. ``reference`` keeps the tight solve per n."""
    a = np.geomspace(5e-6, 5e-4, n)
    x = 4 / 3 * np.pi * a**3
    stats = co.collision_statistics(
        a, co.terminal_drift_relative_speeds(tr.drift_velocity(a, 300.0, 1.81e-5, 2.0, 20.0),
                                             0.04),
        300.0, hz.critical_energy(a[:, None], a[None, :], p.material),
        co.breakage_model("vogel_peukert", f_mat=10.0))
    from powderbreak import psd
    n0 = psd.number_from_volume(a, psd.lognormal_volume(a, 2e-4, 1.6), 0.005)
    segs = [item for i in range(20) for item in ((f"straight {i}", 0.25), (f"bend {i}", 0.04))]
    KI = stats.kernel * stats.breakage

    def line(**options):
        return pb.integrate(x, n0, pb.binary_uniform(),
                            lambda k, N: KI @ N if k % 2 else np.zeros_like(N), segs,
                            jacobian=lambda k, N: KI if k % 2 else np.zeros_like(KI),
                            **options)
    t, state = median_time(lambda: line(rtol=rtol, method=method), repeats)
    if n not in reference:      # the outlet against a solve 10^5 times tighter
        reference[n] = line(rtol=1e-11, atol=1e-15, method="BDF")
    ref = reference[n].number[-1]
    error = np.abs(state.number[-1] - ref) @ x / (ref @ x)
    row = (f"| {n} | {method} | {rtol:.0e} | {load} | {t * 1e3:.0f} | {error:.1e} | "
           f"{abs(state.volume[-1] / state.volume[0] - 1):.1e} | "
           f"{state.nfev} | {state.broken_fraction()[-1]:.3f} |")
    return row, t


if __name__ == "__main__":
    main()
