"""Stage ``wall_impact``: can particles strike the pipe wall hard enough to break? (§3, §9)

The report's §3 analysis — Υ per particle size for case (i) axial flow round a bend (3.6)
and case (ii) secondary flow (3.7), and the boundary-layer toy problem (3.3–3.5) — beside the
impacts of the particles followed through the first bend (stage ``line_transport``), which
hold at any Stokes number. The toy problem is a small-Stokes theory: it starts a particle at
its drift speed, which exceeds the particle's own speed once ε^{1/2}Υ^{1/2} > 1; there it is
not solved and the bounded trajectories answer alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import transport as tr
from ..hertz import sphere_mass
from ..pipeline.stage import Check, FigureSpec, Quantity, Stage, StageResult, Table, option
from . import STAGES

DEAN_DEFINITIONS = {"mean_speed": "dean_mean_speed", "pressure_gradient": "dean_pressure_gradient",
                    "reynolds": "dean_reynolds"}


@dataclass(frozen=True)
class WallImpactOptions:
    dean: str = option("mean_speed", choices=tuple(DEAN_DEFINITIONS),
                       doc="Dean number for the scales: (2.5) mean_speed, (2.1), (2.2)")
    boundary_layer_profile: str = option("tanh", choices=tuple(tr.BOUNDARY_LAYER_PROFILES),
                                         doc="ĝ(z) across the wall layer")
    start_depth: float = option(3.0, lower=0.0, lower_open=True, upper=100.0,
                                doc="start depth z0 in boundary-layer thicknesses")
    solve: bool = option(True, doc="integrate (3.3–3.5) per size where it is valid")


@dataclass(frozen=True)
class WallImpactField:
    """Per radius (m): Υ of both cases; the toy problem's normal impact speed (m/s; nan where
    outside its validity) and its bounded estimate; from the trajectories the largest normal
    impact speed (m/s) and energy ½ m v_n² (J) in the first bend."""

    radii: np.ndarray
    upsilon_axial: np.ndarray
    upsilon_secondary: np.ndarray
    toy_speed: np.ndarray
    toy_estimate: np.ndarray
    toy_valid: np.ndarray
    impact_speed: np.ndarray
    impact_energy: np.ndarray


def _toy(ctx, flow, bend, speed):
    """The §3 toy problem per size (the report's analysis): Υ, the bounded estimate and,
    where valid, the integrated impact speed."""
    o, p = ctx.options, ctx.params
    de = getattr(flow.bends[0], DEAN_DEFINITIONS[o.dean])
    sigma, gas, mat = p.line.pipe_radius, p.gas, p.material
    args = (ctx.radii, mat.density, gas.viscosity, gas.kinematic_viscosity, de, sigma,
            bend.curvature_radius)
    ups_i = tr.upsilon_from_dean(*args, case="axial")
    ups_ii = tr.upsilon_from_dean(*args, case="secondary")
    sc = tr.impact_scales("axial", de, sigma, bend.curvature_radius, gas.kinematic_viscosity)
    theta_max = bend.length / speed * sc.speed_scale / sc.curvature_scale
    depth = ctx.radii / sc.boundary_layer
    cap = float(tr.ballistic_normal_speed(sc.curvature_scale, sigma))
    estimate = sc.speed_scale * tr.impact_speed_estimate(ups_i, sc.epsilon, depth,
                                                         o.boundary_layer_profile, cap)
    valid = (np.sqrt(sc.epsilon * ups_i) < cap) & (depth < o.start_depth)
    toy = np.full(len(ctx.radii), np.nan)
    if o.solve:
        for i in ctx.progress(np.nonzero(valid)[0], desc="wall impact (3.3–3.5)", unit="size"):
            w = tr.solve_wall_impact(ups_i[i], sc.epsilon, theta_max,
                                     profile=o.boundary_layer_profile, start_depth=o.start_depth,
                                     contact_depth=depth[i])
            toy[i] = w.normal_speed * sc.speed_scale if w.hit else 0.0
    return de, sc, ups_i, ups_ii, estimate, valid, toy


def run(ctx) -> StageResult:
    p = ctx.params
    flow, line, crit = (ctx.inputs[k] for k in ("flow", "line_transport", "critical_energy"))
    res = StageResult()
    n = len(ctx.radii)
    if not line.bends:
        zero = np.zeros(n)
        res.outputs["wall_impact"] = WallImpactField(ctx.radii, zero, zero, zero, zero,
                                                     np.zeros(n, bool), zero, zero)
        res.notes.append("No bends: the wall-impact mechanism of §3 is off.")
        return res
    first = line.bends[0]
    bend = p.line.bends[0]
    imp = first.impacts
    speed = float(np.mean(first.entry_speed))
    de, sc, ups_i, ups_ii, estimate, valid, toy = _toy(ctx, flow, bend, speed)
    vmax = np.zeros(n)
    np.maximum.at(vmax, imp.impacts["size"], imp.impacts["normal_speed"])
    energy = 0.5 * sphere_mass(ctx.radii, p.material.density) * vmax**2
    res.outputs["wall_impact"] = WallImpactField(ctx.radii, ups_i, ups_ii, toy, estimate, valid,
                                                 vmax, energy)
    res.tables["wall_impact"] = Table(
        {"radius": ctx.radii, "upsilon_axial": ups_i, "upsilon_secondary": ups_ii,
         "toy_speed": toy, "toy_estimate": estimate, "toy_valid": valid.tolist(),
         "impact_speed": vmax, "impact_energy": energy, "critical_energy_wall": crit.wall,
         "energy_ratio": energy / crit.wall},
        {"radius": "m", "toy_speed": "m/s", "toy_estimate": "m/s", "impact_speed": "m/s",
         "impact_energy": "J", "critical_energy_wall": "J"},
        "Υ (3.6)/(3.7), the §3 toy problem where valid, and the largest normal impact of the "
        "particles followed through the first bend")
    q = res.quantities
    q["dean_number"] = Quantity(de, "–", f"Dean number used ({ctx.options.dean})")
    q["epsilon"] = Quantity(sc.epsilon, "–", "ε = X_bl/R0, case (i)")
    q["speed_scale"] = Quantity(sc.speed_scale, "m/s", "V0 of case (i)")
    crossing = ctx.radii[ups_i >= 1.0]
    q["upsilon_one_radius"] = Quantity(float(crossing.min()) if crossing.size else None,
                                       "m", "smallest radius with Υ ≥ 1, case (i) (none: Υ < 1 "
                                       "at every size)")
    q["max_impact_speed"] = Quantity(float(vmax.max()), "m/s",
                                     "largest normal impact speed, first bend (trajectories)")
    q["max_energy_ratio"] = Quantity(float(np.max(energy / crit.wall)), "–",
                                     "largest ½mv_n² over the particle–wall critical energy")
    bound = imp.speed_bound
    res.checks.append(Check("§3 estimate ≤ ballistic bound (1 − (R/(R+σ))²)^½ V0",
                            float(max(np.max(estimate / sc.speed_scale)
                                      - tr.ballistic_normal_speed(sc.curvature_scale,
                                                                  p.line.pipe_radius), 0.0)), 1e-12))
    res.checks.append(Check("trajectory impact speed ≤ max(entry, gas speed)",
                            float(max(np.max(vmax / bound) - 1, 0.0)), 1e-9))
    top = int(np.argmax(energy))
    slow = ctx.radii[imp.stokes_number < 0.1]
    res.answers["wall_impacts"] = (
        f"Followed through the first bend, particles of {ctx.radii[0] * 1e6:.3g}–"
        f"{ctx.radii[-1] * 1e6:.3g} µm strike the outer wall at up to {vmax.max():.3g} m/s "
        f"normal speed (entry speed {speed:.3g} m/s; no impact exceeds its bound). "
        + (f"Those up to {slow.max() * 1e6:.3g} µm (St < 0.1) follow the gas; the drift and the "
           f"secondary flow bring them to the wall at most at "
           f"{vmax[imp.stokes_number < 0.1].max():.2g} m/s (the report's §3 regime). "
           if slow.size else "")
        + f"The hardest impact, a = {ctx.radii[top] * 1e6:.3g} µm at {vmax[top]:.3g} m/s, "
        f"carries ½mv_n² = {energy[top]:.3g} J, {energy[top] / crit.wall[top]:.3g} times the "
        "particle–wall critical energy (5.8) with the wall's own modulus. How much that breaks "
        "is the breakage model's (stage fracture_rate).")
    res.notes.append(
        f"Υ (case i) runs from {ups_i.min():.2g} to {ups_i.max():.2g}; the §3 toy problem "
        f"holds (drift below the particle speed) for radii up to "
        + (f"{ctx.radii[valid].max() * 1e6:.3g} µm" if valid.any() else "none of the sizes")
        + "; beyond, the trajectories (any Stokes number) replace its unbounded inertial "
        "estimate τ_p V0²/R0.")
    return res


def figures(result, ctx):
    from ..report.figures import micrometres, new_figure
    f = result.outputs["wall_impact"]
    if not np.any(f.upsilon_axial):
        return []
    a = micrometres(f.radii)
    fig, ax = new_figure()
    ax.loglog(a, f.upsilon_axial, label="case (i) axial flow round the bend (3.6)")
    ax.loglog(a, f.upsilon_secondary, label="case (ii) secondary flow (3.7)")
    ax.axhline(1.0, color="k", ls=":", label="Υ = 1")
    ax.set_xlabel("particle radius a (µm)")
    ax.set_ylabel("Υ = (τ_p V0)² / (R0 X_bl)")
    ax.legend(fontsize=8)
    fig2, ax2 = new_figure()
    line = ctx.inputs["line_transport"]
    ax2.loglog(a, np.where(f.impact_speed > 0, f.impact_speed, np.nan), "o-", ms=4,
               label="particles followed through the bend (largest impact)")
    ax2.loglog(a, f.toy_estimate, "k--", label="§3 estimate, capped at the ballistic bound")
    if np.any(np.isfinite(f.toy_speed) & (f.toy_speed > 0)):
        ok = np.isfinite(f.toy_speed) & (f.toy_speed > 0)
        ax2.loglog(a[ok], f.toy_speed[ok], "x", label="§3 toy problem (3.3–3.5), where valid")
    ax2.loglog(a, line.bends[0].impacts.speed_bound, ":", color="gray",
               label="bound max(entry speed, gas speed)")
    ax2.set_xlabel("particle radius a (µm)")
    ax2.set_ylabel("normal impact speed (m/s)")
    ax2.legend(fontsize=7)
    return [FigureSpec("wall_upsilon", "Υ against particle size with the Υ = 1 line: below it "
                       "wall impacts are soft (report §3).", fig),
            FigureSpec("wall_impact_speed", "Normal wall-impact speed against particle size, "
                       "first bend: the particles followed at any Stokes number, the report's "
                       "§3 toy problem where it holds, and the speed bound.", fig2)]


STAGES.register("wall_impact", Stage(
    name="wall_impact", description="particle–wall impacts in the bends (report §3, docs/model.md §9)",
    reads=('material', 'gas', 'line'),
    quantities=('dean_number', 'epsilon', 'speed_scale', 'upsilon_one_radius',
                'max_impact_speed', 'max_energy_ratio'),
    run=run, figures=figures, requires=("flow", "line_transport", "critical_energy"),
    provides=("wall_impact",), options=WallImpactOptions, version="2",
    references=("Richardson et al., ESGI 70 report, §3 (boundary-layer toy problem, Υ)",)))
