"""Benchmark: the bend-transport ODE (4.10–4.11) for a = 5, 50, 500 µm with every solve_ivp
method at a ladder of tolerances: error against a tight reference versus run time.

Run on demand (not part of the test suite):

    python tests/benchmarks/bench_transport.py [--repeats 5] [--out reports/benchmarks]

Writes transport_ode.csv, transport_ode.md and transport_ode.png. Times are medians of
``--repeats`` runs; all variants are measured in the same process, one after another.
"""

from __future__ import annotations

import warnings

import numpy as np

from powderbreak import transport as tr
from powderbreak.errors import StokesRangeWarning
from powderbreak.studies.timing import benchmark_arguments, median_time

RADII = (5e-6, 5e-5, 5e-4)
METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
CASE = dict(density=300.0, gas_viscosity=1.81e-5, pipe_radius=0.05, curvature_radius=1.0,
            angle=np.pi / 2, particle_speed=0.75)


def solve(a, method, rtol):
    return tr.solve_bend_transport(a, method=method, rtol=rtol, atol=rtol * 1e-3, n_output=2, **CASE)


def exit_error(traj, ref):
    """Relative error of the exit state: max of |Δt_end|/t_end and |Δξ_end|/|ξ_end − ξ0|."""
    dt = abs(traj.t[-1] - ref.t[-1]) / ref.t[-1]
    dxi = abs(traj.xi[-1] - ref.xi[-1]) / abs(ref.xi[-1] - ref.xi[0])
    return max(dt, dxi)


def main(argv=None):
    args = benchmark_arguments(__doc__, argv, repeats=5)
    out = args.out
    warnings.simplefilter("ignore", StokesRangeWarning)   # 500 µm is outside Stokes, on purpose
    rows = []
    for a in RADII:
        ref = solve(a, "Radau", 1e-12)
        check = solve(a, "DOP853", 1e-12)
        ref_spread = exit_error(check, ref)
        for method in METHODS:
            for rtol in RTOLS:
                seconds, traj = median_time(lambda: solve(a, method, rtol), args.repeats)
                rows.append(dict(radius_um=round(a * 1e6, 6), method=method, rtol=rtol,
                                 seconds=seconds, nfev=traj.nfev,
                                 error=exit_error(traj, ref), reference_spread=ref_spread))
                print(f"a={a * 1e6:5.0f} µm {method:6s} rtol={rtol:.0e}: "
                      f"{rows[-1]['seconds'] * 1e3:8.2f} ms, nfev {traj.nfev:6d}, "
                      f"error {rows[-1]['error']:.2e}")
    keys = list(rows[0])
    (out / "transport_ode.csv").write_text(
        ",".join(keys) + "\n" + "\n".join(",".join(f"{r[k]:.6g}" if isinstance(r[k], float)
                                                   else str(r[k]) for k in keys) for r in rows) + "\n")
    _markdown(rows, out / "transport_ode.md", args.repeats)
    _plot(rows, out / "transport_ode.png")


def _markdown(rows, path, repeats):
    lines = ["# Bend-transport ODE: error against run time", "",
             f"Median of {repeats} runs per variant; error = relative error of the bend-exit "
             "state against Radau at rtol = 1e-12 (cross-checked against DOP853 at 1e-12: "
             "'reference spread').", ""]
    for a in RADII:
        sub = [r for r in rows if r["radius_um"] == round(a * 1e6, 6)]
        lines += [f"## a = {a * 1e6:g} µm (reference spread {sub[0]['reference_spread']:.1e})", "",
                  "| method | rtol | ms | nfev | error |", "|---|---|---|---|---|"]
        lines += [f"| {r['method']} | {r['rtol']:.0e} | {r['seconds'] * 1e3:.2f} | {r['nfev']} | "
                  f"{r['error']:.2e} |" for r in sub]
        best = {}
        for r in sub:
            if r["error"] <= 1e-6 and (r["method"] not in best or r["seconds"] < best[r["method"]]["seconds"]):
                best[r["method"]] = r
        if best:
            fastest = min(best.values(), key=lambda r: r["seconds"])
            lines += ["", f"Fastest to an error ≤ 1e-6: {fastest['method']} at rtol "
                      f"{fastest['rtol']:.0e} ({fastest['seconds'] * 1e3:.2f} ms).", ""]
    stiff = {r["method"]: r["seconds"] for r in rows
             if r["radius_um"] == round(RADII[0] * 1e6, 6) and r["rtol"] == 1e-8}
    lines += ["## Conclusion", "",
              f"At a = {RADII[0] * 1e6:g} µm the problem is stiff: at rtol = 1e-8, DOP853 takes "
              f"{stiff['DOP853'] / stiff['Radau']:.0f}× and RK45 {stiff['RK45'] / stiff['Radau']:.0f}× "
              "the time of Radau. `method=\"auto\"` therefore takes Radau when the drag rate times "
              f"the bend time exceeds {tr.STIFF_RATIO:g}, and DOP853 otherwise; LSODA, which "
              "switches by itself, is the fastest here at loose tolerances.", ""]
    path.write_text("\n".join(lines) + "\n")


def _plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(RADII), figsize=(15, 4.2), constrained_layout=True)
    for ax, a in zip(axes, RADII):
        for method in METHODS:
            sub = [r for r in rows if r["radius_um"] == round(a * 1e6, 6) and r["method"] == method]
            ax.loglog([r["seconds"] for r in sub], [max(r["error"], 1e-16) for r in sub], "o-",
                      label=method, ms=4)
        ax.set_title(f"a = {a * 1e6:g} µm")
        ax.set_xlabel("median run time (s)")
        ax.set_ylabel("relative error at the bend exit")
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
