"""Stage ``fracture_rate``: collision statistics in each bend, the breakage integral, the
fracture rate against size (report §6), and the wall-impact term where Υ is not small."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import collisions as co
from .. import flow as fl
from .. import hertz as hz
from ..pipeline.stage import FigureSpec, Quantity, Stage, StageResult, Table, option
from . import STAGES


@dataclass(frozen=True)
class FractureRateOptions:
    breakage_model: str = option("threshold", choices=tuple(co.BREAKAGE_MODELS))
    energy_method: str = option("hertz", choices=hz.CRITICAL_ENERGY_METHODS,
                                doc="critical energy of the threshold model: (5.8) or FE-corrected")
    split: str = option("mass", choices=tuple(co.SPLIT_RULES), doc="energy split rule (6.1)")
    profile_average: str = option("centreline", choices=("centreline", "cross_section"),
                                  doc="where g(r) of the drift is taken")
    weibull_median_energy: float = option(1e-9, lower=0.0, lower_open=True, unit="J")
    weibull_reference_radius: float = option(5e-5, lower=0.0, lower_open=True, unit="m")
    weibull_modulus: float = option(2.0, lower=0.0, lower_open=True)
    weibull_size_exponent: float = option(3.0, lower=-10.0, upper=10.0)
    vp_f_mat: float = option(10.0, lower=0.0, lower_open=True, unit="kg/(J m)")
    vp_x_w_min: float = option(1e-4, lower=0.0, unit="J m/kg")
    wall_impacts: str = option("auto", choices=("auto", "on", "off"),
                               doc="wall-impact term: on when Υ exceeds the threshold (auto)")
    upsilon_threshold: float = option(0.1, lower=0.0, lower_open=True)


@dataclass(frozen=True)
class BendBreakage:
    """Per bend: collision statistics and the wall term S_wall (1/s) per size."""

    curvature: float
    residence_time: float
    statistics: co.CollisionStatistics
    wall_rate: np.ndarray


def _model(o):
    if o.breakage_model == "weibull":
        return co.breakage_model("weibull", median_energy=o.weibull_median_energy,
                                 reference_radius=o.weibull_reference_radius,
                                 modulus=o.weibull_modulus, size_exponent=abs(o.weibull_size_exponent))
    if o.breakage_model == "vogel_peukert":
        return co.breakage_model("vogel_peukert", f_mat=o.vp_f_mat, x_w_min=o.vp_x_w_min)
    return co.breakage_model("threshold")


def run(ctx) -> StageResult:
    o, p = ctx.options, ctx.params
    drift, crit, wall = (ctx.inputs[k] for k in ("drift_velocity", "critical_energy", "wall_impact"))
    inlet = ctx.inputs["inlet_psd"]
    flow = ctx.inputs["flow"]
    mat = p.material
    a = ctx.radii
    model = _model(o)
    ec = crit.energy
    if o.energy_method != "hertz":
        # the FE correction depends on t/a and σ_f/E* (equal pairs); applied to every pair
        corr = float(hz.critical_energy(a[0], a[0], mat, structure=p.structure,
                                        method=o.energy_method) / hz.critical_energy(a[0], a[0], mat))
        ec = ec * corr
    factor = fl.mean_square_profile(flow.profile, flow.exponent) if o.profile_average == "cross_section" else 1.0
    res = StageResult()
    bends = []
    ups = float(np.max(wall.upsilon_axial, initial=0.0))
    wall_on = o.wall_impacts == "on" or (o.wall_impacts == "auto" and ups > o.upsilon_threshold)
    masses = hz.sphere_mass(a, mat.density)
    for i, k in enumerate(drift.curvatures):
        bend = [b for b in p.line.bends if b.curvature == k][0]
        t_bend = bend.length / p.conditions.particle_speed
        stats = co.collision_statistics(a, drift.velocity[i] * factor, mat.density, ec, model, o.split)
        wall_rate = np.zeros_like(a)
        if wall_on and np.any(wall.hit):
            e_wall = 0.5 * masses * wall.impact_speed**2
            if model.sharp:
                pb = (e_wall >= hz.critical_energy(a, np.inf, mat)).astype(float)
            else:
                pb = model.probability(e_wall[:, None], a, masses)[:, 0]
            reach = np.clip(np.abs(drift.velocity[i] * factor) * t_bend / (2 * p.line.pipe_radius), 0, 1)
            wall_rate = np.where(wall.hit, reach * pb / t_bend, 0.0)
        bends.append(BendBreakage(float(k), t_bend, stats, wall_rate))
    res.outputs["fracture_rate"] = tuple(bends)
    q = res.quantities
    q["breakage_model"] = Quantity(model.name, "", model.source)
    q["wall_term"] = Quantity("on" if wall_on else "off", "",
                              f"wall-impact term (largest Υ = {ups:.3g}, threshold {o.upsilon_threshold:g})")
    if bends:
        b = bends[0]
        S = b.statistics.selection_rate(inlet.number)
        F = inlet.number * S
        res.extras["rates"] = (S, b.wall_rate)
        collisions = (b.statistics.kernel @ inlet.number)
        q["max_selection_rate"] = Quantity(float(S.max()), "1/s", "largest collisional breakage rate per particle, first bend, inlet PSD")
        q["breakage_per_bend"] = Quantity(float(np.sum(F * masses) / np.sum(inlet.number * masses) * b.residence_time),
                                          "–", "mass fraction broken per pass of the first bend at the inlet PSD (first order)")
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(collisions > 0, S / collisions, 0.0)
        q["breaking_fraction_of_collisions"] = Quantity(float(np.sum(frac * inlet.number * collisions) /
                                                              max(np.sum(inlet.number * collisions), 1e-300)),
                                                        "–", "fraction of collisions that break a particle")
        dominant = a[b.wall_rate > S]
        breaking = a[S > 0.01 * S.max()] if S.max() > 0 else np.array([])
        res.answers["collisions"] = (
            f"With the {model.name} model, {100 * q['breaking_fraction_of_collisions'].value:.3g} % "
            f"of the collisions in a bend break a particle; the largest breakage rate is "
            f"{S.max():.3g} per second" + (f" (radii {breaking.min() * 1e6:.3g}–"
                                           f"{breaking.max() * 1e6:.3g} µm break at ≥ 1 % of it)"
                                           if breaking.size else "")
            + f"; {100 * q['breakage_per_bend'].value:.3g} % of the mass breaks per bend at the "
            "inlet distribution. " + ("Wall impacts dominate for radii ≥ "
                                      f"{dominant.min() * 1e6:.3g} µm." if dominant.size else
                                      "Collisions between particles dominate at every size."))
        res.notes.append(("Wall impacts dominate the breakage for radii ≥ "
                          f"{dominant.min() * 1e6:.3g} µm." if dominant.size else
                          "Particle–particle collisions dominate the breakage at every size"
                          + ("" if wall_on else " (the wall term is off: Υ is small, report §3)") + "."))
        res.tables["fracture_rate"] = Table(
            {"radius": a, "collision_rate": collisions, "selection_rate": S, "wall_rate": b.wall_rate,
             "fracture_rate": F},
            {"radius": "m", "collision_rate": "1/s", "selection_rate": "1/s", "wall_rate": "1/s",
             "fracture_rate": "1/(m³ s)"},
            "collisions and breakage per particle in the first bend, inlet size distribution")
    else:
        res.notes.append("No bends: no drift-driven collisions and no breakage in this model.")
    return res


def figures(result, ctx):
    from ._plot import figure, micrometres
    if "rates" not in result.extras:
        return []
    S, wall = result.extras["rates"]
    fig, ax = figure()
    a = micrometres(ctx.radii)
    ax.loglog(a, np.where(S > 0, S, np.nan), label="particle–particle collisions")
    if np.any(wall > 0):
        ax.loglog(a, np.where(wall > 0, wall, np.nan), "--", label="wall impacts")
    ax.set_xlabel("particle radius a (µm)")
    ax.set_ylabel("breakage rate per particle S (1/s)")
    ax.legend(fontsize=8)
    return [FigureSpec("fracture_rate", "Breakage rate per particle against size in the first "
                       "bend (inlet size distribution): collisions and, where on, wall impacts.", fig)]


STAGES.register("fracture_rate", Stage(
    name="fracture_rate", description="collision statistics and fracture rate (report §6)",
    run=run, figures=figures,
    requires=("flow", "drift_velocity", "critical_energy", "wall_impact", "inlet_psd"),
    provides=("fracture_rate",), options=FractureRateOptions,
    references=("Richardson et al., ESGI 70 report, §6 (fracture rate)",
                "Vogel & Peukert, Powder Technol. 129 (2003) 101",
                "Weibull, J. Appl. Mech. 18 (1951) 293")))
