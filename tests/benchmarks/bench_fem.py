"""Benchmark: error against unknowns and run time of the Hertz-loaded sphere (P1 vs P2,
graded vs uniform refinement), and the sparse solvers available here.

    python tests/benchmarks/bench_fem.py [--repeats 3] [--out reports/benchmarks]

Errors: max shear on the axis and σ_z on the axis (z ≤ 5 a_c) against Huber and against a
converged FE reference (at a_c/a = 0.05 the finite sphere differs from the half-space by a
model error of order a_c/a, so the discretisation error is the one against the reference),
and the energy-norm error estimated from the strain energy against the finest mesh. Times are
medians of ``--repeats`` runs of the whole solve (mesh, assembly, factorisation, solve,
recovery), all variants in one process.
"""

from __future__ import annotations


import numpy as np

from powderbreak import hertz as hz
from powderbreak.fem.hertz_loading import HertzProblem
from powderbreak.fem.linsolve import available_solvers
from powderbreak.fem.meshes import refine_uniformly, sphere_section
from powderbreak.fem.stress import smooth_peak
from powderbreak.studies.timing import benchmark_arguments, median_time

NU = 0.3
HUBER_MAX_SHEAR = 0.310020


def build(ac, order, kind, level, solver="auto"):
    if kind == "graded":
        sphere = sphere_section((ac,), 1.0, "half", elements_per_contact=2.0 * 2**level)
    else:
        base = sphere_section((ac,), 1.0, "half", elements_per_contact=1.0, fine_zone=0.0,
                              growth=1.0, max_size=0.09)
        sphere = refine_uniformly(base, level)
    problem = HertzProblem(sphere, NU, order, "inertia", solver=solver)
    return problem, problem.solve(ac)


def measure(sol, ac):
    d = np.linspace(0.0, 2 * ac, 801)
    shear, depth = smooth_peak(d, sol.axis_stress(d).max_shear(), 0.25 * ac)
    z = np.linspace(0.0, 5 * ac, 201)
    return shear, depth, sol.axis_stress(z).sigma_z, sol.energy()


def study(ac, repeats, variants):
    ref_problem, ref_sol = build(ac, 2, "graded", 4)          # n = 32 elements per a_c
    ref_shear, _, ref_sz, ref_energy = measure(ref_sol, ac)
    z = np.linspace(0.0, 5 * ac, 201)
    _, huber_sz = hz.huber_axis_stress(z, ac, 1.0, NU)
    rows = []
    for order, kind, levels in variants:
        for level in levels:
            seconds, (problem, sol) = median_time(lambda: build(ac, order, kind, level), repeats)
            shear, depth, sz, energy = measure(sol, ac)
            rows.append(dict(
                contact_radius=ac, order=order, refinement=kind, level=level,
                unknowns=problem.n_dofs, seconds=seconds,
                max_shear_error_huber=abs(shear / HUBER_MAX_SHEAR - 1),
                max_shear_error_ref=abs(shear / ref_shear - 1),
                depth_error_huber=abs(depth / ac / 0.481 - 1),
                sigma_z_error_huber=float(np.abs(sz - huber_sz).max()),
                sigma_z_error_ref=float(np.abs(sz - ref_sz).max()),
                energy_error_ref=float(np.sqrt(abs(energy - ref_energy) / ref_energy))))
            r = rows[-1]
            print(f"a_c={ac:g} P{order} {kind:7s} level {level}: {r['unknowns']:7d} dofs "
                  f"{seconds * 1e3:8.1f} ms  shear err {r['max_shear_error_huber']:.2e} (Huber) "
                  f"{r['max_shear_error_ref']:.2e} (ref)  energy {r['energy_error_ref']:.2e}")
    return rows, ref_problem.n_dofs


def solver_rows(ac, repeats):
    rows = []
    problem, _ = build(ac, 2, "graded", 2)
    kff = problem.K[problem.free][:, problem.free]
    from powderbreak.fem.linsolve import factorize
    rhs = np.ones(kff.shape[0])
    for name in available_solvers():
        seconds, solve = median_time(lambda: factorize(kff, name)[0], repeats)
        t_solve, _ = median_time(lambda: solve(rhs), repeats)
        rows.append(dict(solver=name, unknowns=kff.shape[0], factor_seconds=seconds,
                         solve_seconds=t_solve))
    return rows


def main(argv=None):
    args = benchmark_arguments(__doc__, argv)
    out = args.out
    graded = [(1, "graded", range(0, 5)), (2, "graded", range(0, 4))]
    # uniform meshes resolve a_c/a = 0.05 (three elements across it) from level 2 on
    uniform = [(1, "uniform", range(2, 5)), (2, "uniform", range(2, 4))]
    rows, ref_small = study(1e-4, args.repeats, graded)
    more, ref_big = study(0.05, args.repeats, graded + uniform)
    rows += more
    solvers = solver_rows(0.01, args.repeats)
    keys = list(rows[0])
    (out / "fem_hertz.csv").write_text(",".join(keys) + "\n" + "\n".join(
        ",".join(f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k]) for k in keys)
        for r in rows) + "\n")
    _markdown(rows, solvers, out / "fem_hertz.md", args.repeats, (ref_small, ref_big))
    _plot(rows, out / "fem_hertz.png")


def _markdown(rows, solvers, path, repeats, refs):
    lines = ["# Hertz-loaded sphere: error against unknowns and run time", "",
             f"Solid sphere, ν = {NU}, one contact balanced by inertia. Median of {repeats} runs "
             "of the whole solve (mesh, assembly, factorisation, solve, stress recovery). "
             f"Reference: P2 graded, 32 elements per a_c ({refs[0]} and {refs[1]} unknowns).", "",
             "| a_c/a | P | mesh | level | unknowns | ms | max shear err (Huber) | "
             "max shear err (ref) | depth err (Huber) | σ_z err (Huber) | σ_z err (ref) | "
             "energy err (ref) |", "|" + "---|" * 12]
    for r in rows:
        lines.append(f"| {r['contact_radius']:g} | {r['order']} | {r['refinement']} | {r['level']} | "
                     f"{r['unknowns']} | {r['seconds'] * 1e3:.1f} | {r['max_shear_error_huber']:.2e} | "
                     f"{r['max_shear_error_ref']:.2e} | {r['depth_error_huber']:.2e} | "
                     f"{r['sigma_z_error_huber']:.2e} | {r['sigma_z_error_ref']:.2e} | "
                     f"{r['energy_error_ref']:.2e} |")
    ok = [r for r in rows if r["contact_radius"] == 1e-4 and r["max_shear_error_huber"] < 0.01
          and r["depth_error_huber"] < 0.03 and r["sigma_z_error_huber"] < 0.02]
    if ok:
        best = min(ok, key=lambda r: r["seconds"])
        lines += ["", "Cheapest variant meeting the issue's criteria at a_c/a = 1e-4 (max shear "
                  "within 1 %, its depth within 3 %, σ_z on the axis within 2 % of p0, all "
                  f"against Huber): P{best['order']} {best['refinement']} level {best['level']}, "
                  f"{best['unknowns']} unknowns in {best['seconds'] * 1e3:.0f} ms, mesh "
                  "generation included."]
    uni = [r for r in rows if r["refinement"] == "uniform"]
    if uni:
        u = min(uni, key=lambda r: r["max_shear_error_ref"])
        g = [r for r in rows if r["refinement"] == "graded" and r["contact_radius"] == 0.05
             and r["max_shear_error_ref"] <= u["max_shear_error_ref"]]
        if g:
            g0 = min(g, key=lambda r: r["unknowns"])
            lines += ["", f"At a_c/a = 0.05 uniform refinement needs {u['unknowns']} unknowns "
                      f"({u['seconds'] * 1e3:.0f} ms) for a max-shear error of "
                      f"{u['max_shear_error_ref']:.1e}; the graded mesh reaches it with "
                      f"{g0['unknowns']} ({g0['seconds'] * 1e3:.0f} ms)."]
    lines += ["", "## Sparse solvers (P2 graded, a_c/a = 0.01)", "",
              "| solver | unknowns | factorise (ms) | solve (ms) |", "|---|---|---|---|"]
    lines += [f"| {s['solver']} | {s['unknowns']} | {s['factor_seconds'] * 1e3:.1f} | "
              f"{s['solve_seconds'] * 1e3:.2f} |" for s in solvers]
    lines += ["", "`solver=\"auto\"` takes SuperLU, the fastest here at these sizes. "
              "The factorisation is reused across load cases (the depth check solves every "
              "contact radius of a wall on one factorisation), so only the solve column recurs.",
              "Only the solvers installed when this ran are listed; PARDISO (pypardiso) and "
              "CHOLMOD (scikit-sparse) can be chosen where installed."]
    path.write_text("\n".join(lines) + "\n")


def _plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3), constrained_layout=True)
    groups = sorted({(r["contact_radius"], r["order"], r["refinement"]) for r in rows})
    for ac, order, kind in groups:
        sub = [r for r in rows if (r["contact_radius"], r["order"], r["refinement"]) == (ac, order, kind)]
        label = f"a_c/a={ac:g} P{order} {kind}"
        style = "o-" if kind == "graded" else "s--"
        axes[0].loglog([r["unknowns"] for r in sub], [r["max_shear_error_ref"] for r in sub], style, label=label)
        axes[1].loglog([r["seconds"] for r in sub], [r["max_shear_error_ref"] for r in sub], style, label=label)
        axes[2].loglog([r["unknowns"] for r in sub], [max(r["energy_error_ref"], 1e-8) for r in sub], style, label=label)
    axes[0].set_xlabel("unknowns")
    axes[1].set_xlabel("median run time (s)")
    axes[2].set_xlabel("unknowns")
    for ax in axes[:2]:
        ax.set_ylabel("max-shear error against the FE reference")
        ax.axhline(0.01, color="k", ls=":", lw=1)
    axes[2].set_ylabel("energy-norm error against the finest mesh")
    axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
