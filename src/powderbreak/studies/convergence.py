r"""Error against run time for the numerical kernels a scene uses, so a user can pick a
resolution for a needed accuracy:

* ``fe_stress`` — the Hertz-loaded solid sphere (P2, graded), max shear on the axis against
  the Huber value 0.310 p0 (ν = 0.3, a_c/a = 1e-4, where the finite-sphere effect is 1e-4);
* ``fe_zone`` — the same, the largest error of σ_r and σ_z on the axis at 1–3 a_c (the zone
  where stresses are reported), over p0;
* ``contact`` — the sphere on a rigid plane, the worst contact-radius error against Hertz over
  a load curve on one mesh;
* ``contact_peak`` — the same load curve, the worst peak-pressure error;
* ``transport`` — the bend-transport ODE (a = 50 µm), exit state against a tight reference;
* ``population`` — the fixed-pivot breakage equation, Ziff & McGrady's S = x, the cumulative
  number at t = 1 (second order);
* ``tracking_step`` — particles followed through a bend, against an independent Radau solve;
* ``tracking_entry`` — the entry-point quadrature of the bend tracking against a fine rule.

Each point is the median of ``repeats`` runs. The result is a plain dict (also written as
convergence.json), with a Markdown table and a log–log plot per study.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from .timing import median_time

STUDY_STAGES = {"fe_stress": ("fem_stress", "stress_depth"), "fe_zone": ("stress_depth",),
                "contact": ("corrected_energy",), "contact_peak": ("corrected_energy",),
                "transport": ("drift",), "population": ("psd_evolution",),
                "tracking_step": ("line_transport",), "tracking_entry": ("line_transport",)}


def fe_stress(repeats):
    from .. import hertz as hz
    from ..fem.hertz_loading import HertzProblem
    from ..fem.meshes import sphere_section
    from ..fem.stress import smooth_peak
    ac, rows = 1e-4, []
    d = np.linspace(0, 2 * ac, 801)
    for n in (2.0, 4.0, 8.0, 16.0):
        def solve():
            sol = HertzProblem(sphere_section((ac,), 1.0, "half", elements_per_contact=n),
                               0.3).solve(ac)
            return sol.problem.n_dofs, smooth_peak(d, sol.axis_stress(d).max_shear(), 0.25 * ac)[0]
        t, (dofs, value) = median_time(solve, repeats)
        rows.append({"knob": f"{n:g} elements per a_c ({dofs} unknowns)", "seconds": t,
                     "error": abs(value / hz.HUBER_MAX_SHEAR - 1)})
    return rows


def fe_zone(repeats):
    """The axis stress at 1–3 a_c against Huber (a_c/a = 1e-4): the mesh is graded as
    max(a_c, d)/n out to 3 a_c, so this zone converges with n too."""
    from .. import hertz as hz
    from ..fem.hertz_loading import HertzProblem
    from ..fem.meshes import sphere_section
    ac, rows = 1e-4, []
    d = np.linspace(ac, 3 * ac, 201)
    sig_r, sig_z = hz.huber_axis_stress(d, ac, 1.0, 0.3)
    for n in (4.0, 8.0, 16.0, 32.0):
        def solve():
            sol = HertzProblem(sphere_section((ac,), 1.0, "half", elements_per_contact=n),
                               0.3).solve(ac)
            s = sol.axis_stress(d)
            return sol.problem.n_dofs, max(np.abs(s.sigma_r - sig_r).max(),
                                           np.abs(s.sigma_z - sig_z).max())
        t, (dofs, err) = median_time(solve, repeats)
        rows.append({"knob": f"{n:g} elements per a_c ({dofs} unknowns)", "seconds": t,
                     "error": float(err)})
    return rows


def _contact_curve(quantity, repeats):
    """Sphere on a rigid plane meshed for a_c/a = 0.01, solved at 9 approaches whose Hertz
    contact radius runs from 0.6 to 1.0 of it: the worst error of a_c or p0 against Hertz at
    the computed force over the whole load curve (wherever the edge falls between nodes)."""
    from .. import hertz as hz
    from ..fem.contact import sphere_on_plane
    ac, rows = 0.01, []
    e_star = float(hz.plane_strain_modulus(1.0, 0.3))   # a sphere on a rigid plane
    targets = np.linspace(0.6, 1.0, 9) * ac
    for n in (2.0, 4.0, 8.0, 16.0):
        def solve():
            problem = sphere_on_plane((ac,), elements_per_contact=n, candidate_factor=1.8)
            worst = 0.0
            for a in targets:
                st = problem.solve(a**2)
                a_h = float(hz.contact_radius(st.force, 1.0, e_star))
                got, want = ((st.contact_radius, a_h) if quantity == "contact_radius" else
                             (st.peak_pressure, float(hz.peak_pressure(st.force, a_h))))
                worst = max(worst, abs(got / want - 1))
            return worst
        t, err = median_time(solve, repeats)
        rows.append({"knob": f"{n:g} elements per a_c (9 approaches)", "seconds": t,
                     "error": err})
    return rows


def contact(repeats):
    return _contact_curve("contact_radius", repeats)


def contact_peak(repeats):
    return _contact_curve("peak_pressure", repeats)


def transport(repeats):
    from .. import transport as tr
    args = (5e-5, 300.0, 1.81e-5, 0.05, 1.0, np.pi / 2, 0.75)
    ref = tr.solve_bend_transport(*args, method="Radau", rtol=1e-12, atol=1e-15)
    rows = []
    for rtol in (1e-3, 1e-5, 1e-7, 1e-9):
        t, traj = median_time(lambda: tr.solve_bend_transport(*args, rtol=rtol, atol=rtol * 1e-3),
                               repeats)
        rows.append({"knob": f"rtol {rtol:.0e} ({traj.method})", "seconds": t,
                     "error": abs(traj.xi[-1] - ref.xi[-1]) / abs(ref.xi[-1] - ref.xi[0])})
    return rows


def population(repeats):
    """Ziff & McGrady's S = x, n0 = e^{−x}, t = 1: the largest error of the cumulative number
    above each cell edge against the exact (1 + t) e^{−x(1+t)}, over M0. The first cell is left
    out: it keeps the volume of the fragments below the first pivot (not their number), which
    is what made the total M0 converge at only order 1.5."""
    from .. import population as pb
    rows = []
    t = 1.0
    for n in (25, 50, 100, 200):
        edges = np.geomspace(1e-4, 40.0, n + 1)
        x = np.sqrt(edges[1:] * edges[:-1])
        start = np.exp(-edges[:-1]) - np.exp(-edges[1:])
        tm, st = median_time(lambda: pb.integrate(x, start, pb.binary_uniform(),
                                                   lambda k, N: x, [("t", t)], rtol=1e-10),
                             repeats)
        m0 = 2.0 * (np.exp(-2 * edges[0]) - np.exp(-2 * edges[-1]))
        exact = (1 + t) * (np.exp(-edges[:-1] * (1 + t)) - np.exp(-edges[-1] * (1 + t)))
        above = np.cumsum(st.number[-1][::-1])[::-1]
        rows.append({"knob": f"{n} bins", "seconds": tm,
                     "error": float(np.max(np.abs(above[1:] - exact[1:])) / m0)})
    return rows


def _plant_bend():
    from .. import tracking as tk
    bend = tk.BendGeometry(0.025, 0.5, np.pi / 2)
    gas = tk.BendGas(25 / 0.8166, 1.81e-5, 1.2, secondary_speed=5.6)
    return tk, bend, gas


def tracking_step(repeats):
    """Bend tracking (ETD2 step) against an independent Radau solve: the largest relative
    error of the first-contact time and normal speed, 5, 50 and 500 µm from 15 entry points."""
    tk, bend, gas = _plant_bend()
    a = np.array([5e-6, 5e-5, 5e-4])
    rule = tk.EntryRule(1, 2)
    s, theta, _, _ = rule.points()
    inside = np.nonzero(s < 1)[0]
    ref = {}
    for i, ai in enumerate(a):
        r0 = np.sqrt(s) * (0.025 - ai) * (1 - 1e-9)
        for p in inside:
            ref[i, p] = tk.first_contact_radau(ai, 1124.0, gas, bend, 20.0,
                                               (r0[p] * np.cos(theta[p]), r0[p] * np.sin(theta[p])))
    rows = []
    for n in (4, 8, 16, 32, 64):
        t, res = median_time(lambda: tk.track_bend(a, 1124.0, gas, bend, 20.0, rule=rule,
                                                   step_length=0.025 / n), repeats)
        err = 0.0
        first = res.impacts["order"] == 1
        for (i, p), (t_ref, vn_ref) in ref.items():
            if not np.isfinite(t_ref):
                continue
            err = max(err, abs(res.first_contact_time[i, p] / t_ref - 1))
            sel = first & (res.impacts["size"] == i) & (res.impacts["entry"] == p)
            if sel.any():
                err = max(err, abs(res.impacts["normal_speed"][sel][0] / vn_ref - 1))
        rows.append({"knob": f"{n} steps per pipe radius", "seconds": t, "error": err})
    return rows


def tracking_entry(repeats):
    """Entry-point quadrature: the hit fraction and impacts per particle of 7 sizes against
    the rule of level (5, 5) (1089 entry points), largest absolute difference."""
    tk, bend, gas = _plant_bend()
    a = np.geomspace(5e-6, 5e-4, 7)
    fine = tk.track_bend(a, 1124.0, gas, bend, 20.0, rule=tk.EntryRule(5, 5),
                         step_length=0.025 / 16)
    want = np.concatenate([fine.hit_fraction(), fine.impacts_per_particle()])
    rows = []
    for level in (1, 2, 3, 4):
        rule = tk.EntryRule(level, level)
        t, res = median_time(lambda: tk.track_bend(a, 1124.0, gas, bend, 20.0, rule=rule,
                                                   step_length=0.025 / 16), repeats)
        got = np.concatenate([res.hit_fraction(), res.impacts_per_particle()])
        rows.append({"knob": f"level {level} ({len(rule.points()[0])} entry points)",
                     "seconds": t, "error": float(np.max(np.abs(got - want)))})
    return rows


STUDIES = {"fe_stress": fe_stress, "fe_zone": fe_zone, "contact": contact,
           "contact_peak": contact_peak, "transport": transport,
           "population": population, "tracking_step": tracking_step,
           "tracking_entry": tracking_entry}
DESCRIPTIONS = {
    "fe_stress": "FE stress (P2 graded): max-shear error against Huber, a_c/a = 1e-4",
    "fe_zone": "FE stress (P2 graded): largest axis σ_r, σ_z error at 1–3 a_c over p0",
    "contact": "contact: worst a_c error against Hertz over 9 approaches on one mesh "
               "(a_c/a 0.006–0.01)",
    "contact_peak": "contact: worst p0 error against Hertz over the same 9 approaches",
    "transport": "bend transport ODE, a = 50 µm: relative exit error against rtol 1e-12",
    "population": "population balance (fixed pivot): cumulative number error, Ziff–McGrady "
                  "S = x, t = 1",
    "tracking_step": "bend tracking (ETD2): first-contact time and speed against Radau",
    "tracking_entry": "bend tracking: entry quadrature, hit fraction and impacts per particle "
                      "against 1089 entry points",
}


def run_convergence(out_dir="reports/convergence", repeats=3, studies=tuple(STUDIES),
                    progress=lambda it, **kw: it) -> dict:
    """Run the studies and write convergence.json, convergence.md and convergence.png."""
    from .._files import atomic_directory
    result = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in progress(studies, desc="convergence", unit="study"):
            result[name] = {"description": DESCRIPTIONS[name], "stages": STUDY_STAGES[name],
                            "rows": STUDIES[name](repeats)}
    out_dir = Path(out_dir)
    with atomic_directory(out_dir) as tmp:
        (tmp / "convergence.json").write_text(json.dumps({"repeats": repeats, "studies": result},
                                                         indent=2) + "\n")
        lines = ["# Error against run time", "", f"Median of {repeats} runs per point.", ""]
        for name, study in result.items():
            lines += [f"## {study['description']}", "", "| resolution | seconds | error |",
                      "|---|---|---|"]
            lines += [f"| {r['knob']} | {r['seconds']:.4g} | {r['error']:.2e} |" for r in study["rows"]]
            lines.append("")
        (tmp / "convergence.md").write_text("\n".join(lines))
        plot(result, tmp / "convergence.png")
    return result


#: what each study's error is: the norm and what it is relative to (the figure's y labels)
ERROR_MEASURES = {
    "fe_stress": "|τ_max/p0 − 0.310| / 0.310",
    "fe_zone": "max over 1–3 a_c |σ − σ_Huber| / p0",
    "contact": "max over approaches |a_c/a_c,Hertz − 1|",
    "contact_peak": "max over approaches |p0/p0,Hertz − 1|",
    "transport": "|ξ_exit − ξ_ref| / |Δξ_ref|",
    "population": "max_x |N(>x) − N_exact(>x)| / M0",
    "tracking_step": "max over entries, sizes of rel. error (t₁, v_n)",
    "tracking_entry": "max over sizes |Δ hit fraction|, |Δ impacts|",
}


def plot(result, path, formats=("png",)):
    """One panel per study: error (its norm on the y axis) against the median run time."""
    from ..plotting.figures import new_figure, save
    n = len(result)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = new_figure(ncols=cols, nrows=rows, width=4.0, height=3.4, squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    for ax, (name, study) in zip(axes.ravel(), result.items()):
        rows = study["rows"]
        ax.loglog([r["seconds"] for r in rows], [max(r["error"], 1e-16) for r in rows], "o-")
        for r in rows:
            ax.annotate(r["knob"].split(" (")[0], (r["seconds"], max(r["error"], 1e-16)),
                        fontsize=6, xytext=(3, 3), textcoords="offset points")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("run time (s, median)")
        ax.set_ylabel(ERROR_MEASURES.get(name, "error"), fontsize=7)
    return save(fig, path, formats)
