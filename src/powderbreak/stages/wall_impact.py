"""Stage ``wall_impact``: can particles strike the pipe wall hard enough to break? (§3)

Υ per particle size for case (i) axial flow round a bend (3.6) and case (ii) secondary flow
(3.7), and the normal impact speed from the boundary-layer toy problem (3.3–3.5) integrated
over the residence time in the first bend, against the report's asymptotic estimates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import transport as tr
from .. import hertz as hz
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
    start_depth: float = option(3.0, lower=0.0, lower_open=True,
                                doc="start depth z0 in boundary-layer thicknesses")
    solve: bool = option(True, doc="integrate (3.3–3.5) per size, not only the estimates")


@dataclass(frozen=True)
class WallImpactField:
    """Per radius (m): Υ of both cases, normal impact speed (m/s) and energy (J) of case (i)."""

    radii: np.ndarray
    upsilon_axial: np.ndarray
    upsilon_secondary: np.ndarray
    impact_speed: np.ndarray        # computed, case (i); 0 where the wall is not reached
    impact_speed_bound: np.ndarray  # asymptotic estimate, case (i)
    hit: np.ndarray
    impact_energy: np.ndarray       # ½ m V_n²


def run(ctx) -> StageResult:
    p, o = ctx.params, ctx.options
    flow = ctx.inputs["flow"]
    res = StageResult()
    n = len(ctx.radii)
    if not flow.bends:
        zero = np.zeros(n)
        res.outputs["wall_impact"] = WallImpactField(ctx.radii, zero, zero, zero, zero,
                                                     np.zeros(n, bool), zero)
        res.notes.append("No bends: the wall-impact mechanism of §3 is off.")
        return res
    bend_flow, bend = flow.bends[0], p.line.bends[0]
    de = getattr(bend_flow, DEAN_DEFINITIONS[o.dean])
    sigma, gas, mat = p.line.pipe_radius, p.gas, p.material
    args = (ctx.radii, mat.density, gas.viscosity, gas.kinematic_viscosity, de, sigma,
            bend.curvature_radius)
    ups_i = tr.upsilon_from_dean(*args, case="axial")
    ups_ii = tr.upsilon_from_dean(*args, case="secondary")
    sc = tr.impact_scales("axial", de, sigma, bend.curvature_radius, gas.kinematic_viscosity)
    residence = bend.length / p.conditions.particle_speed
    theta_max = residence * sc.speed_scale / sc.curvature_scale
    depth = ctx.radii / sc.boundary_layer     # where the particle's surface meets the wall
    bound = sc.speed_scale * tr.impact_speed_estimate(ups_i, sc.epsilon, depth,
                                                      o.boundary_layer_profile)
    speed, hit = np.zeros(n), np.zeros(n, bool)
    if o.solve:
        for i in ctx.progress(range(n), desc="wall impact (3.3–3.5)", unit="size"):
            if depth[i] >= o.start_depth:   # the particle is thicker than the layer it crosses
                speed[i], hit[i] = bound[i], True
                continue
            w = tr.solve_wall_impact(ups_i[i], sc.epsilon, theta_max,
                                     profile=o.boundary_layer_profile, start_depth=o.start_depth,
                                     contact_depth=depth[i])
            speed[i], hit[i] = w.normal_speed * sc.speed_scale, w.hit
    energy = 0.5 * sphere_mass(ctx.radii, mat.density) * speed**2
    res.outputs["wall_impact"] = WallImpactField(ctx.radii, ups_i, ups_ii, speed, bound, hit, energy)
    res.tables["wall_impact"] = Table(
        {"radius": ctx.radii, "upsilon_axial": ups_i, "upsilon_secondary": ups_ii,
         "impact_speed": speed, "impact_speed_bound": bound, "hit": hit.tolist(),
         "impact_energy": energy},
        {"radius": "m", "impact_speed": "m/s", "impact_speed_bound": "m/s", "impact_energy": "J"},
        "Υ (3.6)/(3.7) and normal wall-impact speed, case (i), first bend")
    q = res.quantities
    q["dean_number"] = Quantity(de, "–", f"Dean number used ({o.dean})")
    q["epsilon"] = Quantity(sc.epsilon, "–", "ε = X_bl/R0, case (i)")
    q["speed_scale"] = Quantity(sc.speed_scale, "m/s", "V0 of case (i)")
    crossing = ctx.radii[ups_i >= 1.0]
    q["upsilon_one_radius"] = Quantity(float(crossing.min()) if crossing.size else float("nan"),
                                       "m", "smallest radius with Υ ≥ 1, case (i)")
    q["max_impact_speed"] = Quantity(float(speed.max()), "m/s", "largest computed normal impact speed")
    e_wall = hz.critical_energy(ctx.radii, np.inf, mat)
    top = int(np.argmax(energy))
    res.answers["wall_impacts"] = (
        f"Υ (3.6) runs from {ups_i.min():.2g} to {ups_i.max():.2g} over radii "
        f"{ctx.radii[0] * 1e6:.3g}–{ctx.radii[-1] * 1e6:.3g} µm. "
        + (f"Below a ≈ {crossing.min() * 1e6:.3g} µm (Υ < 1) particles reach the wall at "
           f"most at {speed[ups_i < 1].max():.2g} m/s: soft, as the report argues. Larger ones "
           "cross the wall layer inertially: " if crossing.size else "Υ < 1 at every size: ")
        + f"the hardest impact, a = {ctx.radii[top] * 1e6:.3g} µm at {speed[top]:.3g} m/s, "
        f"carries ½mV² = {energy[top]:.3g} J, {energy[top] / e_wall[top]:.3g} times the Hertz "
        "critical energy against a flat wall (5.8). Whether that breaks a particle depends on "
        "the breakage model (stage fracture_rate).")
    slow = (ups_i < 0.05) & hit
    if o.solve and slow.any():
        qs = sc.speed_scale * tr.quasi_steady_impact_speed(ups_i, sc.epsilon, depth,
                                                           o.boundary_layer_profile)
        # Oracle: as Υ → 0 the impact speed tends to the local quasi-steady drift, with an
        # O(Υ) error (below 0.03 relative at Υ = 0.05 in the tests), hence 0.1.
        res.checks.append(Check("impact speed → quasi-steady drift at contact, Υ < 0.05",
                                float(np.max(np.abs(speed[slow] / qs[slow] - 1))), 0.1))
    res.notes.append(
        f"Υ (case i) runs from {ups_i.min():.2g} to {ups_i.max():.2g} over the size range; "
        + (f"it reaches 1 at a ≈ {crossing.min() * 1e6:.3g} µm: larger particles cross the wall "
           "layer inertially and strike the outer wall with a good part of their drift speed, "
           "so the report's conclusion (§3, Υ ≪ 1) holds only for the smaller sizes."
           if crossing.size else "Υ ≪ 1 everywhere: wall impacts are soft, as the report argues."))
    if slow.any():
        res.notes.append("Small particles (Υ ≪ 1) touch the wall at the gas's local drift speed "
                         "one particle radius from the wall, far below a metre per second; the "
                         "report's O(V0 ε^½ Υ^{5/2}) is the point-particle limit of this.")
    return res


def figures(result, ctx):
    from ._plot import figure, micrometres
    f = result.outputs["wall_impact"]
    if not np.any(f.upsilon_axial):
        return []
    a = micrometres(f.radii)
    fig, ax = figure()
    ax.loglog(a, f.upsilon_axial, label="case (i) axial flow round the bend (3.6)")
    ax.loglog(a, f.upsilon_secondary, label="case (ii) secondary flow (3.7)")
    ax.axhline(1.0, color="k", ls=":", label="Υ = 1")
    ax.set_xlabel("particle radius a (µm)")
    ax.set_ylabel("Υ = (τ_p V0)² / (R0 X_bl)")
    ax.legend(fontsize=8)
    fig2, ax2 = figure()
    ax2.loglog(a, f.impact_speed_bound, "k--", label="asymptotic estimate (report §3, finite size)")
    if np.any(f.hit):
        ax2.loglog(a[f.hit], f.impact_speed[f.hit], "o", ms=4, label="computed, (3.3–3.5)")
    if np.any(~f.hit):
        ax2.plot(a[~f.hit], np.full((~f.hit).sum(), f.impact_speed_bound[f.impact_speed_bound > 0].min()),
                 "x", color="gray", label="wall not reached in the bend")
    ax2.set_xlabel("particle radius a (µm)")
    ax2.set_ylabel("normal impact speed (m/s)")
    ax2.legend(fontsize=8)
    return [FigureSpec("wall_upsilon", "Υ against particle size with the Υ = 1 line: below it "
                       "wall impacts are soft (report §3).", fig),
            FigureSpec("wall_impact_speed", "Normal wall-impact speed against particle size, "
                       "case (i): computed from (3.3–3.5) over the residence time in the first "
                       "bend, and the asymptotic estimate.", fig2)]


STAGES.register("wall_impact", Stage(
    name="wall_impact", description="particle–wall impacts in the bend boundary layer (report §3)",
    run=run, figures=figures, requires=("flow",), provides=("wall_impact",),
    options=WallImpactOptions,
    references=("Richardson et al., ESGI 70 report, §3 (boundary-layer toy problem, Υ)",)))
