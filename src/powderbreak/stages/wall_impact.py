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

from .. import collisions as co
from .. import transport as tr
from ..pipeline.stage import Check, FigureSpec, Quantity, Stage, StageResult, Table, option
from ..pipeline.questions import WALL_IMPACTS
from ._critical import (ENERGY_NAMES, CriticalEnergyChoice, chosen_critical_energies,
                        critical_energy_inputs, energy_choice_validator)
from ._registry import STAGES

DEAN_DEFINITIONS = {"mean_speed": "dean_mean_speed", "pressure_gradient": "dean_pressure_gradient",
                    "reynolds": "dean_reynolds"}


@dataclass(frozen=True)
class WallImpactOptions(CriticalEnergyChoice):
    """Options of stage wall_impact: the §3 scales and toy problem, and the particle–wall
    critical energy the impacts are set against (the same as stage ``fracture_rate``'s)."""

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


@dataclass(frozen=True)
class _FirstBend:
    """What :func:`compute` finds in the first bend: the field, the toy problem, the Dean
    number used, the mean entry speed (m/s) and the impacts of the particles followed."""

    field: WallImpactField
    toy: tr.ToyProblemImpacts
    dean: float
    entry_speed: float
    impacts: object


def compute(ctx) -> _FirstBend | None:
    """The §3 toy problem per size (transport.toy_problem_impacts) and the largest impacts of
    the particles followed through the first bend, with their energy ½ m v_n²; ``None``
    without bends."""
    o, p = ctx.options, ctx.params
    flow, line = ctx.inputs["flow"], ctx.inputs["line_transport"]
    if not line.bends:
        return None
    first, bend, gas = line.bends[0], p.line.bends[0], p.gas
    de = getattr(flow.bends[0], DEAN_DEFINITIONS[o.dean])
    speed = float(np.mean(first.entry_speed))
    toy = tr.toy_problem_impacts(
        ctx.radii, p.material.density, gas.viscosity, gas.kinematic_viscosity, de,
        p.line.pipe_radius, bend.curvature_radius, bend.length, speed,
        profile=o.boundary_layer_profile, start_depth=o.start_depth, solve=o.solve,
        progress=lambda it: ctx.progress(it, desc="wall impact (3.3–3.5)", unit="size"))
    vmax = first.impacts.largest_normal_speed()
    energy = co.wall_impact_energy(ctx.radii, p.material.density, vmax)
    field = WallImpactField(ctx.radii, toy.upsilon_axial, toy.upsilon_secondary, toy.speed,
                            toy.estimate, toy.valid, vmax, energy)
    return _FirstBend(field, toy, de, speed, first.impacts)


def _no_bends(radii) -> WallImpactField:
    zero = np.zeros(len(radii))
    return WallImpactField(radii, zero, zero, zero, zero, np.zeros(len(radii), bool), zero, zero)


def summarise(res, ctx, run: _FirstBend, critical_wall):
    """Table, quantities and the bound checks of the first bend; ``critical_wall`` (n,) the
    particle–wall critical energies (J) of the stage's choice."""
    f, toy = run.field, run.toy
    energy = ENERGY_NAMES[ctx.options.energy_method]
    res.tables["wall_impact"] = Table(
        {"radius": f.radii, "upsilon_axial": f.upsilon_axial,
         "upsilon_secondary": f.upsilon_secondary, "toy_speed": f.toy_speed,
         "toy_estimate": f.toy_estimate, "toy_valid": f.toy_valid.tolist(),
         "impact_speed": f.impact_speed, "impact_energy": f.impact_energy,
         "critical_energy_wall": critical_wall, "energy_ratio": f.impact_energy / critical_wall},
        {"radius": "m", "toy_speed": "m/s", "toy_estimate": "m/s", "impact_speed": "m/s",
         "impact_energy": "J", "critical_energy_wall": "J"},
        "Υ (3.6)/(3.7), the §3 toy problem where valid (toy_valid: the drift below the "
        "particle speed) beside its asymptotic estimate (toy_estimate: below Υ = 1 the "
        "quasi-steady drift at the contact depth, which the integrated toy problem can fall "
        "far below; above, the inertial τ_p V0²/R0; capped at the ballistic bound), and the "
        "largest normal impact of the "
        f"particles followed through the first bend, set against the {energy} particle–wall "
        "critical energy")
    q = res.quantities
    q["dean_number"] = Quantity(run.dean, "–", f"Dean number used ({ctx.options.dean})")
    q["epsilon"] = Quantity(toy.scales.epsilon, "–", "ε = X_bl/R0, case (i)")
    q["speed_scale"] = Quantity(toy.scales.speed_scale, "m/s", "V0 of case (i)")
    crossing = f.radii[f.upsilon_axial >= 1.0]
    q["upsilon_one_radius"] = Quantity(float(crossing.min()) if crossing.size else None,
                                       "m", "smallest radius with Υ ≥ 1, case (i) (left empty "
                                       "where Υ < 1 at every size)")
    q["max_impact_speed"] = Quantity(float(f.impact_speed.max()), "m/s",
                                     "largest normal impact speed, first bend (trajectories)")
    q["max_energy_ratio"] = Quantity(float(np.max(f.impact_energy / critical_wall)), "–",
                                     "largest ½mv_n² over the particle–wall critical energy "
                                     f"({energy})")
    res.checks.append(Check("§3 estimate ≤ ballistic bound 2√(Rσ)/(R + σ) V0",
                            float(max(np.max(f.toy_estimate / toy.scales.speed_scale)
                                      - toy.ballistic_bound, 0.0)), 1e-12))
    res.checks.append(Check("trajectory impact speed ≤ max(entry, gas speed) × 2√(R r_c)/(R + r_c)",
                            float(max(np.max(f.impact_speed / run.impacts.normal_speed_bound) - 1,
                                      0.0)), 1e-9))


def hardest_impact_answer(radii, run: _FirstBend, critical_wall,
                          energy_name=ENERGY_NAMES["hertz"]) -> str:
    """The answer 'Followed through the first bend, particles of … strike the outer wall at up
    to … m/s …; the hardest impact … times the particle–wall critical energy'."""
    f, st = run.field, run.impacts.stokes_number
    vmax, energy = f.impact_speed, f.impact_energy
    top = int(np.argmax(energy))
    slow = radii[st < 0.1]
    return (
        f"Followed through the first bend, particles of radius {radii[0] * 1e6:.3g}–"
        f"{radii[-1] * 1e6:.3g} µm strike the outer wall at up to {vmax.max():.3g} m/s "
        f"normal speed (entry speed {run.entry_speed:.3g} m/s; no impact exceeds its bound). "
        + (f"Those up to {slow.max() * 1e6:.3g} µm (St < 0.1) bend with the gas; the drift and the "
           f"secondary flow bring them to the wall at most at "
           f"{vmax[st < 0.1].max():.2g} m/s (the report's §3 regime). "
           if slow.size else "")
        + f"The hardest impact, a = {radii[top] * 1e6:.3g} µm at {vmax[top]:.3g} m/s, "
        f"carries ½mv_n² = {energy[top]:.3g} J, {energy[top] / critical_wall[top]:.3g} times the "
        f"particle–wall critical energy ({energy_name}, with the wall's own modulus). How much "
        "that breaks "
        "is the breakage model's (stage fracture_rate).")


def toy_problem_validity_note(radii, field: WallImpactField) -> str:
    """The note 'Υ (case i) runs from … to …; the §3 toy problem holds … for radii up to …'."""
    ups, valid = field.upsilon_axial, field.toy_valid
    return (f"Υ (case i) runs from {ups.min():.2g} to {ups.max():.2g}; the §3 toy problem "
            f"holds (drift below the particle speed) for radii up to "
            + (f"{radii[valid].max() * 1e6:.3g} µm" if valid.any() else "none of the sizes")
            + "; beyond, the trajectories (any Stokes number) replace its unbounded inertial "
            "estimate τ_p V0²/R0.")


def run(ctx) -> StageResult:
    res = StageResult()
    first = compute(ctx)
    if first is None:
        res.outputs["wall_impact"] = _no_bends(ctx.radii)
        res.notes.append("No bends: the wall-impact mechanism of §3 is off.")
        return res
    res.outputs["wall_impact"] = first.field
    _, critical_wall = chosen_critical_energies(ctx)
    summarise(res, ctx, first, critical_wall)
    res.answer(WALL_IMPACTS, hardest_impact_answer(
        ctx.radii, first, critical_wall, ENERGY_NAMES[ctx.options.energy_method]))
    res.notes.append(toy_problem_validity_note(ctx.radii, first.field))
    return res


def figures(result, ctx):
    from ..plotting.figures import micrometres, new_figure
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
    ax2.loglog(a, line.bends[0].impacts.normal_speed_bound, ":", color="gray",
               label="bound: max(entry, gas speed) × ballistic bound")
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
    figure_names=("wall_upsilon", "wall_impact_speed"), answers=(WALL_IMPACTS,),
    reads=('material', 'structure', 'gas', 'line'),
    quantities=('dean_number', 'epsilon', 'speed_scale', 'upsilon_one_radius',
                'max_impact_speed', 'max_energy_ratio'),
    run=run, figures=figures, requires=("flow", "line_transport", "critical_energy"),
    requires_when=critical_energy_inputs, validate=energy_choice_validator("wall_impact"),
    provides=("wall_impact",), options=WallImpactOptions, version="3",
    references=("Richardson et al., ESGI 70 report, §3 (boundary-layer toy problem, Υ)",)))
