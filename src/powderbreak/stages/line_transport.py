"""Stage ``line_transport``: the solids speed along the line and every particle followed
through every bend, at any Stokes number (docs/model.md §9): wall impacts, rebounds, sliding."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import conveying as cv
from .. import tracking as tk
from .. import transport as tr
from ..pipeline.stage import (Check, FigureSpec, Quantity, Stage, StageResult, Table, drawn,
                              option)
from ._registry import STAGES


@dataclass(frozen=True)
class LineTransportOptions:
    drag: str = option("schiller_naumann", choices=tuple(tr.DRAG_LAWS),
                       doc="drag law of the particle momentum equation")
    secondary_flow: float = option(1.0, lower=0.0, upper=10.0,
                                   doc="Dean secondary-flow speed over its scale De^{2/3}ν/σ "
                                       "(2.4); 0: off")
    restitution_model: str = option("constant", choices=tuple(tk.RESTITUTION_MODELS),
                                    doc="normal restitution: Table 3's e, or Thornton's e(V)")
    tangential: str = option("friction", choices=tk.TANGENTIAL_MODELS,
                             doc="tangential rebound: Coulomb friction μ_w of the wall, or e_t")
    tangential_restitution: float = option(1.0, lower=0.0, upper=1.0, doc="e_t")
    entry_level_radial: int = option(2, lower=1, upper=6,
                                     doc="entry points 2^k + 1 across r² (Clenshaw–Curtis)")
    entry_level_angular: int = option(3, lower=1, upper=6,
                                      doc="entry points 2^k + 1 over the half section")
    steps_per_pipe_radius: int = option(16, lower=4, upper=256,
                                        doc="integration steps per pipe radius of path")
    solids_friction: float = option(cv.KONNO_SAITO, lower=0.0, upper=1.0,
                                    doc="Konno–Saito coefficient of the straight runs; 0: none")
    gas_model: str = option("isothermal", choices=cv.GAS_MODELS,
                            doc="the gas along the line: isothermal (it expands as its pressure "
                                "falls, the air speed of the conditions is the outlet's) or "
                                "incompressible (one air speed and density everywhere, the "
                                "outlet's; the pressure still falls by the gas's and the "
                                "solids' friction)")


def compute(ctx):
    """The line transport of the scene (the core call, nothing else)."""
    p, o, flow = ctx.params, ctx.options, ctx.inputs["flow"]
    rebound = cv.rebound_for(ctx.radii, p.material, p.line.wall, o.restitution_model,
                             o.tangential, o.tangential_restitution)
    return cv.line_transport(
        ctx.radii, p.material, p.gas, p.line, p.conditions, profile=flow.profile,
        exponent=flow.exponent, drag=o.drag, secondary_factor=o.secondary_flow, rebound=rebound,
        rule=tk.EntryRule(o.entry_level_radial, o.entry_level_angular),
        step_length=p.line.pipe_radius / o.steps_per_pipe_radius, friction=o.solids_friction,
        gas_model=o.gas_model, volume_fraction=ctx.inputs["inlet_psd"].volume_fraction,
        progress=ctx.progress)


def bend_summary(seg):
    """Per size: hit fraction, impacts per particle, largest and mean first normal impact
    speed (m/s), mean time before the first contact (s), and the quadrature error of the hit
    fraction."""
    imp = seg.impacts
    hit = np.isfinite(imp.first_contact_time)
    return {"hit_fraction": imp.hit_fraction(), "impacts_per_particle": imp.impacts_per_particle(),
            "max_normal_speed": imp.largest_normal_speed(), "first_contact_time": imp.mean_first_contact_time(),
            "hit_fraction_error": imp.quadrature_error(hit)}


def saltation_warning(ctx, air) -> str:
    """A warning where the air at the inlet, the line's slowest, is below the saltation speed
    of both Rizk's and Schade's correlations for the inlet's volume median diameter
    (:func:`powderbreak.conveying.saltation_speed`; the two disagree, Rizk's has no particle
    density): the solids would settle in the horizontal runs, a flow (dunes, slugs) this
    dilute-phase model does not cover; "" otherwise."""
    from .. import psd
    p = ctx.params
    D, A = 2.0 * p.line.pipe_radius, p.line.area
    flux = p.gas.density * p.conditions.air_speed            # ρW: one all along the line
    loading = p.conditions.solids_mass_flow_rate(A, p.gas.density) / (flux * A)
    y = ctx.inputs["inlet_psd"].volume_fraction
    d50 = psd.mean_diameters(ctx.radii, psd.number_from_volume(ctx.radii, y))[1]
    inlet_density = flux / air.inlet_air_speed
    limits = {c: cv.saltation_speed(loading, d50, D, p.material.density / inlet_density, c)
              for c in cv.SALTATION_CORRELATIONS}
    if air.inlet_air_speed >= min(limits.values()):
        return ""
    return (f"the air at the inlet, {air.inlet_air_speed:.3g} m/s, is below the saltation "
            f"speed of Rizk's correlation ({limits['rizk']:.3g} m/s) and of Schade's "
            f"({limits['schade']:.3g} m/s) for the inlet's d50 = {d50 * 1e6:.3g} µm at a mass "
            f"loading of {loading:.3g} in a {D * 1e3:.3g} mm pipe: the solids would settle in "
            "the horizontal runs (dune or slug flow), which this dilute-phase model does not "
            "cover; raise the air speed or lower the loading")


def run(ctx) -> StageResult:
    line = compute(ctx)
    res = StageResult(outputs={"line_transport": line})
    a = ctx.radii
    q = res.quantities
    q["speed_model"] = Quantity(line.speed_model, "", "solids speed: computed (momentum "
                                "equation) or fixed by the scene")
    q["centreline_gas_speed"] = Quantity(line.centreline_speed, "m/s", "U_c of the axial profile "
                                         "at the outlet")
    air = line.gas
    q["gas_model"] = Quantity(air.model, "", "the gas along the line: isothermal or "
                              "incompressible")
    q["pressure_drop"] = Quantity(air.pressure_drop, "Pa", "line inlet minus outlet pressure "
                                  "(gas friction, solids friction and acceleration)")
    q["solids_pressure_drop"] = Quantity(air.solids_pressure_drop, "Pa", "of which the solids "
                                         "add (Konno–Saito friction, acceleration)")
    q["inlet_air_speed"] = Quantity(air.inlet_air_speed, "m/s", "air speed at the line's "
                                    "inlet (the outlet's is the conditions' air speed)")
    saltation = saltation_warning(ctx, air)
    if saltation:
        res.warnings.append(saltation)
    ends = np.concatenate([[0.0], np.cumsum([s.length for s in ctx.params.line.segments])])
    res.tables["gas"] = Table(
        {"position": ends, "pressure": air.pressure, "air_speed": air.end_air_speed},
        {"position": "m", "pressure": "Pa", "air_speed": "m/s"},
        f"the gas ({air.model}) at the line's inlet (position 0) and at the exit of each "
        "segment, positions along the pipe axis")
    speeds = {f"exit_{s.label.replace(' ', '_')}": s.exit_speed for s in line.segments}
    res.tables["speeds"] = Table({"radius": a, **speeds}, {"radius": "m", **{k: "m/s" for k in speeds}},
                                 "mean axial solids speed at the exit of each segment")
    if not line.bends:
        res.notes.append("No bends: no wall impacts in the bends.")
        return res
    worst = line.max_impact_speed_ratio()
    fastest = max(float(np.max(s.impacts.max_speed / s.impacts.speed_bound[:, None]))
                  for s in line.bends)
    res.checks.append(Check("normal impact speed ≤ max(entry, gas speed) × 2√(R r_c)/(R + r_c), "
                            "the ballistic bound over all entries", max(worst - 1, 0.0), 1e-9))
    res.checks.append(Check("particle speed ≤ max(entry speed, gas speed)", max(fastest - 1, 0.0),
                            1e-9))
    first = line.bends[0]
    summary = bend_summary(first)
    q["first_bend_secondary_speed"] = Quantity(line.secondary_speed[first.label], "m/s",
                                               "Dean secondary-flow speed V_s, first bend")
    q["max_impact_speed"] = Quantity(float(max(np.max(bend_summary(s)["max_normal_speed"])
                                               for s in line.bends)), "m/s",
                                     "largest normal wall-impact speed in any bend")
    q["max_impact_speed_ratio"] = Quantity(worst, "–", "largest normal impact speed over its "
                                           "bound max(entry, gas speed) × the ballistic bound "
                                           "over all entries: ≤ 1")
    q["hit_fraction_quadrature_error"] = Quantity(float(summary["hit_fraction_error"].max()), "–",
                                                  "largest |fine − coarse| entry-rule estimate "
                                                  "of the hit fraction, first bend")
    q["outlet_speed_largest"] = Quantity(float(line.segments[-1].exit_speed[-1]), "m/s",
                                         "solids speed of the largest size at the outlet")
    q["outlet_speed_smallest"] = Quantity(float(line.segments[-1].exit_speed[0]), "m/s",
                                          "solids speed of the smallest size at the outlet")
    res.tables["first_bend"] = Table(
        {"radius": a, "entry_speed": first.entry_speed, "exit_speed": first.exit_speed,
         "stokes_number": first.impacts.stokes_number, **summary},
        {"radius": "m", "entry_speed": "m/s", "exit_speed": "m/s", "max_normal_speed": "m/s",
         "first_contact_time": "s"},
        "wall impacts per size in the first bend (entry-point averages)")
    st = first.impacts.stokes_number
    small = a[st < 0.1]
    res.notes.append(
        f"Bend Stokes number τ_p v/R_b from {st.min():.2g} to {st.max():.2g}: "
        + (f"radii up to {small.max() * 1e6:.3g} µm have St < 0.1: their paths bend with the "
           "gas's, and they reach the wall only by the drift (4.14) and the boundary layer of "
           f"§3, which in this bend still bring {100 * summary['hit_fraction'][st < 0.1][-1]:.3g} "
           "% of the largest of them to it; larger ones cross the pipe ballistically and strike "
           "the outer wall." if small.size else
           "every size crosses the pipe ballistically (St ≥ 0.1)."))
    res.notes.append(
        f"In the first bend {100 * summary['hit_fraction'][0]:.3g} % of the smallest and "
        f"{100 * summary['hit_fraction'][-1]:.3g} % of the largest particles touch the wall, "
        f"with up to {summary['impacts_per_particle'].max():.3g} impacts per particle; the "
        f"fastest normal impact is {q['max_impact_speed'].value:.3g} m/s, "
        f"{100 * worst:.3g} % of its bound. Entry-point quadrature error of the hit fraction "
        f"(fine against embedded coarse rule, which estimates the coarser rule's): up to "
        f"{q['hit_fraction_quadrature_error'].value:.2g} at a size, largest where touching the "
        "wall sets in; line_transport.entry_level_radial and entry_level_angular refine it.")
    if line.speed_model == "computed":
        res.notes.append(
            "Solids speed from the momentum equation: the particles are fed at rest, drag pulls "
            "them towards the air speed in the straight runs (Konno–Saito wall friction "
            f"{ctx.options.solids_friction:g}) and each bend slows them (impacts, sliding); at "
            f"the outlet the smallest move at {q['outlet_speed_smallest'].value:.3g} m/s and "
            f"the largest at {q['outlet_speed_largest'].value:.3g} m/s (air "
            f"{ctx.params.conditions.air_speed:g} m/s).")
    slowest = int(np.argmin(first.exit_speed))
    if first.exit_speed[slowest] < first.exit_speed[-1] and slowest < len(a) - 1:
        res.notes.append(
            f"Particles that reach the wall in a bend slide along it with no turbulence to lift "
            f"them off (the mean-flow model, docs/model.md §9): in the first bend the "
            f"{a[slowest] * 1e6:.3g} µm ones leave at {first.exit_speed[slowest]:.3g} m/s, "
            f"slower than the largest ({first.exit_speed[-1]:.3g} m/s); for the small sizes "
            "this overstates the bend's slowing, and with it their re-acceleration and its "
            "share of the pressure drop.")
    res.extras["summaries"] = [(s.label, bend_summary(s)) for s in line.bends]
    return res


def figures(result, ctx):
    """The solids speed along the line; with a bend, the first bend's impacts and hits."""
    line = result.outputs["line_transport"]
    drawings = {"solids_speed": lambda: _speed_figure(line, ctx.radii)}
    if line.bends:
        drawings["bend_impacts"] = lambda: _impacts_figure(line, ctx.radii)
        drawings["bend_hits"] = lambda: _hits_figure(line, result.extras["summaries"],
                                                     ctx.radii)
    return drawn(ctx, drawings)


def _speed_figure(line, radii):
    from ..plotting.figures import micrometres, new_figure
    a = micrometres(radii)
    fig, ax = new_figure(margins={"bottom": 1.1})
    picks = sorted({0, len(a) // 2, len(a) - 1})
    xs = np.arange(len(line.segments) + 1)
    for i in picks:
        v = [line.segments[0].entry_speed[i], *(s.exit_speed[i] for s in line.segments)]
        ax.plot(xs, v, "o-", label=f"a = {a[i]:.3g} µm")
    # the air speed where the solids speeds are read, at the segment ends: on an isothermal
    # line it rises toward the outlet as the gas expands
    ax.plot(xs, line.gas.end_air_speed, "k:", label="air speed")
    ax.set_xticks(xs, ["inlet", *(s.label for s in line.segments)], rotation=45, ha="right",
                  fontsize=7)
    ax.set_ylabel("mean axial solids speed (m/s)")
    ax.legend(fontsize=7)
    return FigureSpec("solids_speed", "Solids speed along the line per size: accelerated by "
                      "drag in the straight runs, slowed by wall impacts and sliding in the "
                      "bends.", fig)


def _impacts_figure(line, radii):
    import matplotlib
    from matplotlib.colors import BoundaryNorm

    from ..plotting.figures import micrometres, new_figure
    a = micrometres(radii)
    first = line.bends[0].impacts
    fig2, ax2 = new_figure(colorbar="each")
    imp = first.impacts
    # the impact number is an integer: one colour per number, the last for "that or more"
    top = int(min(max(imp["order"].max(initial=1), 2), 8))
    bounds = np.arange(0.5, top + 1.5)
    cmap = matplotlib.colormaps["viridis"].resampled(top)
    sc = ax2.scatter(micrometres(first.radii[imp["size"]]), imp["normal_speed"],
                     c=np.minimum(imp["order"], top), s=6, cmap=cmap,
                     norm=BoundaryNorm(bounds, top))
    bar = fig2.colorbar(sc, ax=ax2, label="impact number along the path",
                        ticks=np.arange(1, top + 1))
    if imp["order"].max(initial=1) > top:
        bar.ax.set_yticklabels([*map(str, range(1, top)), f"≥ {top}"])
    ax2.plot(a, first.speed_bound, "k--", label="bound max(entry speed, gas speed)")
    ax2.plot(a, first.entry_speed, "k:", label="entry speed")
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_xlabel("particle radius a (µm)")
    ax2.set_ylabel("normal wall-impact speed (m/s)")
    # below the panel's data, off the bound line
    ax2.legend(fontsize=7, loc="lower left", framealpha=0.9)
    return FigureSpec("bend_impacts", "Every wall impact in the first bend (one dot per "
                      "impact and entry point), coloured by its order along the path, "
                      "below the speed bound.", fig2)


def _hits_figure(line, summaries, radii):
    from ..plotting.figures import micrometres, new_figure
    a = micrometres(radii)
    fig3, ax3 = new_figure(right_axis=True)
    summary = dict(summaries)[line.bends[0].label]
    ax3.semilogx(a, summary["hit_fraction"], "o-", ms=3, label="fraction touching the wall")
    ax3.fill_between(a, summary["hit_fraction"] - summary["hit_fraction_error"],
                     summary["hit_fraction"] + summary["hit_fraction_error"], alpha=0.3,
                     label="quadrature error estimate")
    ax3b = ax3.twinx()
    ax3b.semilogx(a, summary["impacts_per_particle"], "s--", ms=3, color="C1",
                  label="impacts per particle")
    ax3.set_xlabel("particle radius a (µm)")
    ax3.set_ylabel("fraction touching the wall")
    ax3b.set_ylabel("impacts per particle", color="C1")
    ax3.legend(fontsize=7, loc="center left")
    return FigureSpec("bend_hits", "Fraction of the particles that reach the wall in the "
                      "first bend and the mean number of impacts, per size.", fig3)


def validate(options, params, radii):
    from ..errors import SceneError
    if len(radii) < 2:
        raise SceneError("sizes.count = 1: the line model needs at least two particle sizes")


STAGES.register("line_transport", Stage(
    name="line_transport", cost=3.0, description="solids speed along the line and particles followed "
    "through the bends (any Stokes number)", reads=("material", "gas", "line", "conditions"),
    figure_names=("solids_speed", "bend_impacts", "bend_hits"),
    quantities=('speed_model', 'centreline_gas_speed', 'gas_model', 'pressure_drop',
                'solids_pressure_drop', 'inlet_air_speed', 'first_bend_secondary_speed',
                'max_impact_speed', 'max_impact_speed_ratio', 'hit_fraction_quadrature_error',
                'outlet_speed_largest', 'outlet_speed_smallest'),
    run=run, figures=figures, requires=("flow", "inlet_psd"), provides=("line_transport",),
    options=LineTransportOptions, validate=validate,
    references=("Konno & Saito, J. Chem. Eng. Japan 2 (1969) 211 (solids friction)",
                "Klinzing, Rizk, Marcus & Leung, Pneumatic Conveying of Solids, 3rd ed., "
                "Springer (2010)",
                "Thornton, J. Appl. Mech. 64 (1997) 383 (elastic–plastic restitution)",
                "Schiller & Naumann, Z. Ver. Dtsch. Ing. 77 (1933) 318 (drag correction)")))
