"""Benchmark: frictionless contact, error against run time (P1/P2, refinement, edge-resolved
against node-wise), over whole load curves, and the default correction table (cold on one and
on two workers, interleaved, and cached).

    python tests/benchmarks/bench_contact.py [--repeats 3] [--out reports/benchmarks]

Writes contact.md, contact.csv and contact.png. Errors are against Hertz for a solid sphere
on a rigid plane at a_c/a = 0.01 (P at the approach; a_c and p0 at the computed force).
"""

from __future__ import annotations

import statistics
import tempfile
import time

import numpy as np

from powderbreak import hertz as hz
from powderbreak.fem.contact import sphere_on_plane
from powderbreak.fem.correction import build_table, correction_table
from powderbreak.studies.timing import benchmark_arguments

NU = 0.3
E_PLANE = 1 / (1 - NU**2)
HERTZ_TENSION_C = (3 / (1 - 2 * NU)) ** 5          # C of the tension criterion on a half-space

#: the landed code's figures before the edge-resolved contact (2026-12-14 morning)
PREVIOUS = {"worst_ac_8": 3.38e-2, "solid_c_8": 0.994, "table_cold": 10.3,
            "tension_c_range": (0.64, 1.09)}
#: the previous session's table (skfem's facets by np.unique over index columns, each
#: contact-edge disc solved more than once, its root bisected below round-off)
LAST_SESSION = {"table_one": 6.5, "table_two": 3.5}


def hertz_errors(st):
    a = float(hz.contact_radius(st.force, 1.0, E_PLANE))
    return (abs(st.contact_radius / a - 1),
            abs(st.peak_pressure / float(hz.peak_pressure(st.force, a)) - 1))


def one(order, n, method, ac=0.01):
    t0 = time.perf_counter()
    problem = sphere_on_plane((ac,), poisson=NU, order=order, elements_per_contact=n,
                              method=method)
    t1 = time.perf_counter()
    st = problem.solve(ac**2)
    t2 = time.perf_counter()
    p = float(hz.contact_force(ac**2, 1.0, E_PLANE))
    radius_error, peak_error = hertz_errors(st)
    return dict(order=order, elements_per_contact=n, method=method,
                unknowns=problem.body1.problem.n_dofs, candidates=len(problem.r),
                setup_seconds=t1 - t0, solve_seconds=t2 - t1, force_error=abs(st.force / p - 1),
                radius_error=radius_error, peak_error=peak_error, iterations=st.iterations)


def load_curve_worst(n, method, ac=0.01, points=19):
    """Worst a_c and p0 errors over approaches whose contact radius runs from 0.6 to 1.0 of
    the design radius, on one mesh (wherever the edge falls between nodes)."""
    problem = sphere_on_plane((ac,), elements_per_contact=n, candidate_factor=1.8,
                              method=method)
    errors = [hertz_errors(problem.solve(a**2)) for a in np.linspace(0.6, 1.0, points) * ac]
    return np.max(errors, axis=0)


def median_row(runs):
    row = dict(runs[-1])
    row["setup_seconds"] = statistics.median(r["setup_seconds"] for r in runs)
    row["solve_seconds"] = statistics.median(r["solve_seconds"] for r in runs)
    return row


def main(argv=None):
    args = benchmark_arguments(__doc__, argv)
    out = args.out
    rows = []
    for order in (1, 2):
        for n in (2.0, 4.0, 8.0, 16.0):
            rows.append(median_row([one(order, n, "edge") for _ in range(args.repeats)]))
            print(rows[-1])
    curve = {(n, m): load_curve_worst(n, m) for n in (4.0, 8.0, 16.0) for m in ("edge", "nodal")}
    # the table: one worker against two, interleaved (A B A B), cold each time
    times = {1: [], "auto": []}
    for _ in range(args.repeats):
        for workers in times:
            t0 = time.perf_counter()
            table = build_table(NU, workers=workers)
            times[workers].append(time.perf_counter() - t0)
    with tempfile.TemporaryDirectory() as cache:
        correction_table(NU, cache_dir=cache)
        warm = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            correction_table(NU, cache_dir=cache)
            warm.append(time.perf_counter() - t0)
    solid = {c: np.asarray(table.values[c])[-1, 0] for c in table.values}
    keys = list(rows[0])
    (out / "contact.csv").write_text(",".join(keys) + "\n" + "\n".join(
        ",".join(f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k]) for k in keys)
        for r in rows) + "\n")
    lines = ["# Frictionless contact: error against run time", "",
             f"Solid sphere on a rigid plane, a_c/a = 0.01, ν = {NU}; median of {args.repeats} "
             "runs. The edge-resolved solve (fem/contact.py): the node-wise active set, then "
             "the pressure on the disc in the functions of a smooth frictionless edge, a_c the "
             "root of the flat-punch coefficient. Setup = mesh, stiffness, factorisation and the "
             "surface compliance (one block solve); solve = one approach, reusing it.", "",
             "| P | elements per a_c | unknowns | surface dofs | setup (ms) | solve (ms) | "
             "P error | a_c error | p0 error | active-set iterations |", "|" + "---|" * 10]
    lines += [f"| {r['order']} | {r['elements_per_contact']:g} | {r['unknowns']} | {r['candidates']} "
              f"| {r['setup_seconds'] * 1e3:.0f} | {r['solve_seconds'] * 1e3:.2f} | "
              f"{r['force_error']:.2e} | {r['radius_error']:.2e} | {r['peak_error']:.2e} | "
              f"{r['iterations']} |" for r in rows]
    lines += ["", "The P error includes the finite-sphere effect (+0.38 % at a_c/a = 0.01, a "
              "model difference from the half-space, not a discretisation error).", "",
              "## Over a load curve (what to quote)", "",
              "19 approaches on one mesh, a_c from 0.6 to 1.0 of the design radius, P2; the "
              "worst error over the curve. The node-wise solution puts the edge halfway between "
              "the last node in contact and the first free one; the edge-resolved one is what "
              "the package uses.", "",
              "| elements per a_c | worst a_c error, edge-resolved | worst a_c error, "
              "node-wise | worst p0 error, edge-resolved |", "|---|---|---|---|"]
    lines += [f"| {n:g} | {curve[n, 'edge'][0]:.2e} | {curve[n, 'nodal'][0]:.2e} | "
              f"{curve[n, 'edge'][1]:.2e} |" for n in (4.0, 8.0, 16.0)]
    lines += ["", f"Target: ≤ 3e-3 at 8 elements per a_c; previously {PREVIOUS['worst_ac_8']:.2e}.",
              "",
              "## Correction table (default grid: 6 walls × 9 strengths × 3 criteria)", "",
              f"Cold (computed), median of {args.repeats} interleaved runs: "
              f"{statistics.median(times[1]):.1f} s on one worker, "
              f"{statistics.median(times['auto']):.1f} s on two (the default on two cores). "
              f"Cached (read from disk): median {statistics.median(warm) * 1e3:.1f} ms. "
              f"Target ≤ 5 s cold; last session {LAST_SESSION['table_one']} s on one worker and "
              f"{LAST_SESSION['table_two']} s on two (before: the meshes' facets found by "
              "np.unique over index columns, now by one integer key per facet; every "
              "contact-edge disc solved twice at the bracket and again at the root, and the "
              f"root bisected below round-off); landed {PREVIOUS['table_cold']} s (one worker, node-wise "
              "contact, coarser mesh between the design radii).", "",
              "Solid sphere, 8 elements per a_c, over the table's strengths σ_f/E* = 1e-4 … 1e-2 "
              "(a_c/a up to 0.008):", "",
              f"- pressure criterion, C (Hertz: 1): {solid['pressure'].min():.4f} … "
              f"{solid['pressure'].max():.4f} (target 1 ± 0.001; previously "
              f"{PREVIOUS['solid_c_8']}); the lowest values are at the largest a_c/a, the "
              "finite sphere's own −0.09 % (0.9987 with 32 elements per a_c);",
              f"- tension criterion, C over the half-space value {HERTZ_TENSION_C:.0f}: "
              + ", ".join(f"{x:.3f}" for x in solid["tension"][np.isfinite(solid["tension"])]
                          / HERTZ_TENSION_C)
              + " (rising smoothly with a_c/a: the finite sphere's edge tension falls below "
              "the half-space's, 9 % at a_c/a = 0.01; previously "
              f"{PREVIOUS['tension_c_range'][0]}–{PREVIOUS['tension_c_range'][1]} of it, "
              "scattered);",
              f"- von Mises criterion, C: {solid['von_mises'].min():.3f} … "
              f"{solid['von_mises'].max():.3f} (half-space: (1/0.620)^5 = 10.9)."]
    (out / "contact.md").write_text("\n".join(lines) + "\n")
    from powderbreak.plotting.figures import new_figure, save, tidy
    fig, ax = new_figure(width=6.0, height=4.2)
    for order in (1, 2):
        sub = [r for r in rows if r["order"] == order]
        tt = [r["setup_seconds"] + r["solve_seconds"] for r in sub]
        ax.loglog(tt, [r["radius_error"] for r in sub], "o-", label=f"P{order} a_c error")
        ax.loglog(tt, [r["peak_error"] for r in sub], "s--", label=f"P{order} p0 error")
    ax.set_xlabel("setup + solve (s)")
    ax.set_ylabel("relative error against Hertz at the design point")
    ax.legend(fontsize=8)
    tidy(ax)
    save(fig, out / "contact.png")


if __name__ == "__main__":
    main()
