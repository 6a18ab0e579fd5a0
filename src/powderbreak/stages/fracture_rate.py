"""Stage ``fracture_rate``: per bend, the collisions between sizes and the wall impacts, the
breakage each causes on the critical energy, and the rates the population balance uses
(report §6, docs/model.md §9)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import collisions as co
from .. import conveying as cv
from .. import flow as fl
from .. import hertz as hz
from ..hertz import sphere_mass
from ..pipeline.stage import FigureSpec, Quantity, Stage, StageResult, Table, option
from . import STAGES
from ._options import model_parameters, with_model_options

@dataclass(frozen=True)
class _FractureRateOptions:
    """Options of stage fracture_rate."""

    breakage_model: str = option("threshold", choices=tuple(co.BREAKAGE_MODELS))
    energy_method: str = option("hertz", choices=hz.CRITICAL_ENERGY_METHODS,
                                doc="critical energy of every breakage model: (5.8) or its "
                                    "finite-element correction (needs stage corrected_energy)")
    criterion: str = option("pressure", choices=hz.FAILURE_CRITERIA,
                            doc="failure criterion of the finite-element correction")
    split: str = option("mass", choices=tuple(co.SPLIT_RULES), doc="energy split rule (6.1)")
    kernel: str = option("trajectories", choices=("trajectories", "terminal_drift"),
                         doc="relative speeds of sizes: from the particles followed through "
                             "the bend, or the terminal drift (4.14), its small-St limit")
    profile_average: str = option("centreline", choices=("centreline", "cross_section"),
                                  doc="terminal_drift only: where g(r) of the drift is taken")
    wall_impacts: str = option("on", choices=("on", "off"),
                               doc="breakage by the wall impacts of the particles followed")
    critical_energy_scale: float = option(1.0, lower=0.0, lower_open=True, upper=1e12,
                                          doc="factor on every critical energy (a strength "
                                              "scale k^5 for Hertz (5.8)); fitted by "
                                              "powderbreak fit, 1 otherwise")


#: the stage's options, with every breakage model's parameters (weibull_median_over_critical,
#: weibull_modulus, vp_f_mat, ...) taken from its spec in collisions.BREAKAGE_MODELS
FractureRateOptions = with_model_options(_FractureRateOptions, co.BREAKAGE_MODELS,
                                         "FractureRateOptions", __name__)


def _requires(o):
    extra = ("corrected_energy",) if o.energy_method == "fem" else ()
    return extra + (("drift_velocity", "flow") if o.kernel == "terminal_drift" else ())


@dataclass(frozen=True)
class BendBreakage:
    """One bend: its label, the residence time T (s) the rates are averaged over, the
    collision statistics (kernel per T), the wall breakage per pass and its rate S_wall (1/s),
    and the mean axial speed per size (m/s), which turns the flux into a concentration."""

    label: str
    residence_time: float
    statistics: co.CollisionStatistics
    wall_fraction: np.ndarray
    wall_rate: np.ndarray
    speed: np.ndarray

    def concentration(self, flux):
        """Number per m³ (1/m³) of a number flux per area J (1/(m² s)): J/v."""
        return cv.number_density(flux, self.speed)

    def selection_rate(self, flux):
        """S_i (1/s) at the flux distribution J: collisions at N = J/v, and the wall."""
        return self.statistics.selection_rate(self.concentration(flux)) + self.wall_rate

    def selection_jacobian(self, flux):
        """∂S_i/∂J_j = K_ij I_ij / v_j (1/(s m⁻² s⁻¹))."""
        return self.statistics.kernel * self.statistics.breakage / self.speed[None, :]

    def broken_fraction(self, flux):
        """Fraction of each size broken in one pass at the flux J, 1 − e^{−S T} (–)."""
        return -np.expm1(-self.selection_rate(flux) * self.residence_time)


@dataclass(frozen=True)
class LineBreakage:
    """The inlet number flux per pipe area J (1/(m² s)) and the breakage of every bend."""

    inlet_flux: np.ndarray
    bends: tuple

    def bend(self, label):
        return next(b for b in self.bends if b.label == label)


def breakage_model(o) -> co.BreakageModel:
    """The scene's breakage model with its parameters from the options."""
    spec = co.BREAKAGE_MODELS[o.breakage_model]
    return co.BreakageModel(spec, model_parameters(spec, o))


def critical_energies(ctx):
    """(pair (n, n), wall (n,)) critical energies (J) by the scene's method: Hertz (5.8) from
    stage ``hertz``, or its finite-element correction from the table of ``corrected_energy``."""
    o, p = ctx.options, ctx.params
    crit = ctx.inputs["critical_energy"]
    k = o.critical_energy_scale
    if o.energy_method == "hertz":
        return k * crit.energy, k * crit.wall
    table = ctx.inputs["corrected_energy"]
    a = ctx.radii
    kw = dict(structure=p.structure, method=o.energy_method, criterion=o.criterion,
              correction=table.provider(), equal_pair_correction=len(table.ratios) == 1)
    pair = hz.critical_energy(a[:, None], a[None, :], p.material, **kw)
    wall = hz.critical_energy(a, np.inf, p.material, p.line.wall, **kw)
    return k * pair, k * wall


def _relative(ctx, seg, T):
    o = ctx.options
    if o.kernel == "trajectories":
        return co.trajectory_relative_speeds(seg.impacts, T)
    drift, flow = ctx.inputs["drift_velocity"], ctx.inputs["flow"]
    row = int(np.argmin(np.abs(drift.curvatures - 1.0 / seg.impacts.bend.curvature_radius)))
    factor = (fl.mean_square_profile(flow.profile, flow.exponent)
              if o.profile_average == "cross_section" else 1.0)
    return co.terminal_drift_relative_speeds(drift.velocity[row] * factor, T)


def relative_speeds(ctx, line, inlet) -> dict:
    """The relative speeds of sizes in every bend (label → RelativeSpeeds, with the bend's
    residence time): they depend on the transport only, not on the breakage model."""
    return {seg.label: _relative(ctx, seg, float(seg.residence_time @ inlet.volume_fraction))
            for seg in line.bends}


def compute(ctx, relative=None) -> LineBreakage:
    """Collision statistics and wall breakage of every bend (core calls only); ``relative``
    (from :func:`relative_speeds`) spares recomputing the relative speeds, as a fit does."""
    o, p = ctx.options, ctx.params
    line, inlet = ctx.inputs["line_transport"], ctx.inputs["inlet_psd"]
    a, rho = ctx.radii, p.material.density
    model = breakage_model(o)
    ec_pair, ec_wall = critical_energies(ctx)
    mass_flow = p.conditions.solids_mass_flow_rate(p.line.area, p.gas.density)
    flux = cv.number_flux(a, inlet.volume_fraction, rho, mass_flow, p.line.area)
    relative = relative_speeds(ctx, line, inlet) if relative is None else relative
    bends = []
    for seg in line.bends:
        # one residence time per bend: the inlet-volume mean of the sizes' own
        rel = relative[seg.label]
        T = rel.residence_time
        stats = co.collision_statistics(a, rel, rho, ec_pair, model, o.split)
        wall = (co.wall_breakage(seg.impacts, ec_wall, model, rho) if o.wall_impacts == "on"
                else np.zeros_like(a))
        bends.append(BendBreakage(seg.label, T, stats, wall, co.rate_from_fraction(wall, T),
                                  seg.mean_speed))
    return LineBreakage(flux, tuple(bends))


def _first_bend_rates(result: LineBreakage):
    b = result.bends[0]
    N = b.concentration(result.inlet_flux)
    return b, N, b.statistics.selection_rate(N)


def run(ctx) -> StageResult:
    result = compute(ctx)
    res = StageResult(outputs={"fracture_rate": result})
    model = breakage_model(ctx.options)
    a = ctx.radii
    q = res.quantities
    q["breakage_model"] = Quantity(model.name, "", model.source)
    q["energy_method"] = Quantity(ctx.options.energy_method, "", "critical energy: Hertz (5.8) "
                                  "or its finite-element correction")
    if not result.bends:
        res.notes.append("No bends: no collisions from the drift and no wall impacts; nothing "
                         "breaks in this model.")
        return res
    b, N, S = _first_bend_rates(result)
    y = ctx.inputs["inlet_psd"].volume_fraction
    masses = sphere_mass(a, ctx.params.material.density)
    collide = -np.expm1(-S * b.residence_time)
    both = b.broken_fraction(result.inlet_flux)
    collisions = b.statistics.kernel @ N
    q["max_selection_rate"] = Quantity(float(S.max()), "1/s", "largest collisional breakage "
                                       "rate per particle, first bend, inlet distribution")
    q["breakage_per_bend"] = Quantity(float(both @ y), "–", "mass fraction broken in one pass "
                                      "of the first bend at the inlet distribution (collisions "
                                      "and wall impacts)")
    q["collision_breakage_per_bend"] = Quantity(float(collide @ y), "–", "of which by "
                                                "particle–particle collisions alone")
    q["wall_breakage_per_bend"] = Quantity(float(b.wall_fraction @ y), "–", "of which by wall "
                                           "impacts alone")
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(collisions > 0, S / collisions, 0.0)
    q["breaking_fraction_of_collisions"] = Quantity(
        float(np.sum(frac * N * collisions) / max(np.sum(N * collisions), 1e-300)), "–",
        "fraction of the collisions between particles that break one")
    wall_wins = a[b.wall_rate > S]
    res.answers["collisions"] = (
        f"With the {model.name} model on the {ctx.options.energy_method} critical energy, "
        f"{100 * q['breaking_fraction_of_collisions'].value:.3g} % of the collisions between "
        f"particles in the first bend break one, and "
        f"{100 * q['breakage_per_bend'].value:.3g} % of the mass breaks in one pass of it at "
        f"the inlet distribution: {100 * q['collision_breakage_per_bend'].value:.3g} % by "
        f"collisions and {100 * q['wall_breakage_per_bend'].value:.3g} % by wall impacts. "
        + (f"Wall impacts dominate for radii ≥ {wall_wins.min() * 1e6:.3g} µm."
           if wall_wins.size else "Collisions between particles dominate at every size."))
    res.notes.append("Wall impacts dominate the breakage for radii ≥ "
                     f"{wall_wins.min() * 1e6:.3g} µm." if wall_wins.size else
                     "Particle–particle collisions dominate the breakage at every size"
                     + ("" if ctx.options.wall_impacts == "on" else " (the wall term is off)")
                     + ".")
    res.notes.append(f"Breakage parameters: {model.name} {model.parameters}; energy scale the "
                     f"{ctx.options.energy_method} critical energy with σ_f = "
                     f"{ctx.params.material.failure_stress:.3g} Pa (sources in the inputs "
                     "table).")
    res.tables["fracture_rate"] = Table(
        {"radius": a, "collision_rate": collisions, "selection_rate": S, "wall_rate": b.wall_rate,
         "wall_fraction_per_pass": b.wall_fraction, "broken_per_pass": both,
         "fracture_rate": N * S, "mass": masses},
        {"radius": "m", "collision_rate": "1/s", "selection_rate": "1/s", "wall_rate": "1/s",
         "fracture_rate": "1/(m³ s)", "mass": "kg"},
        "collisions and breakage per particle in the first bend, inlet size distribution")
    return res


def figures(result, ctx):
    from ..report.figures import micrometres, new_figure
    line = result.outputs["fracture_rate"]
    if not line.bends:
        return []
    b, N, S = _first_bend_rates(line)
    fig, ax = new_figure()
    a = micrometres(ctx.radii)
    ax.loglog(a, np.where(S > 0, S, np.nan), label="particle–particle collisions")
    if np.any(b.wall_rate > 0):
        ax.loglog(a, np.where(b.wall_rate > 0, b.wall_rate, np.nan), "--", label="wall impacts")
    ax.set_xlabel("particle radius a (µm)")
    ax.set_ylabel("breakage rate per particle S (1/s)")
    ax.legend(fontsize=8)
    return [FigureSpec("fracture_rate", "Breakage rate per particle against size in the first "
                       "bend (inlet size distribution): collisions and wall impacts.", fig)]


def validate(options, params, radii):
    """The finite-element energy needs the particles' σ_f/E* inside the correction table, and
    the collision statistics at least two sizes: refuse before any work."""
    from ..errors import SceneError
    from .corrected_energy import TABLE_STRENGTHS
    if len(radii) < 2:
        raise SceneError("sizes.count = 1: the line model needs at least two particle sizes "
                         "(collisions are between sizes)")
    if options.energy_method == "fem":
        mat = params.material
        pair = mat.failure_stress / float(hz.effective_modulus_from_pair(mat))
        wall = 2 * mat.failure_stress / float(hz.effective_modulus_from_pair(mat, params.line.wall))
        lo, hi = TABLE_STRENGTHS
        for name, s in (("pair", pair), ("wall", wall)):
            if not lo <= s <= hi:
                raise SceneError(f"fracture_rate.energy_method = \"fem\": σ_f/E* = {s:.3g} "
                                 f"({name} contact) lies outside the correction table "
                                 f"[{lo:g}, {hi:g}]; use energy_method = \"hertz\" (flagged "
                                 "beyond small strain) or other material parameters")


STAGES.register("fracture_rate", Stage(
    name="fracture_rate", description="collisions, wall impacts and the fracture rate (report §6)",
    quantities=('breakage_model', 'energy_method', 'max_selection_rate', 'breakage_per_bend',
                'collision_breakage_per_bend', 'wall_breakage_per_bend',
                'breaking_fraction_of_collisions'),
    reads=('material', 'structure', 'gas', 'line', 'conditions'),
    run=run, figures=figures,
    requires=("line_transport", "critical_energy", "inlet_psd"), requires_when=_requires,
    provides=("fracture_rate",), options=FractureRateOptions, version="2", validate=validate,
    references=("Richardson et al., ESGI 70 report, §6 (fracture rate)",
                "Vogel & Peukert, Powder Technol. 129 (2003) 101",
                "Weibull, J. Appl. Mech. 18 (1951) 293")))
