"""Stage ``drift``: centrifugal drift velocity per particle size in each bend (§4).

The leading-order drift (4.14) on the scene's size grid, and the full Frenet equations
(4.10–4.11) for a few sizes to show where the leading order holds (τ_p κ v0 ≪ 1) and where it
does not.
"""

from __future__ import annotations

from dataclasses import dataclass

import warnings

import numpy as np

from .. import transport as tr
from ..conveying import nominal_particle_speed
from ..errors import StokesRangeWarning
from ..pipeline.stage import Check, FigureSpec, Quantity, Stage, StageResult, Table, option
from ._registry import STAGES

#: Stokes number τ_p κ v0 above which the leading order (4.12) is flagged as invalid.
LEADING_ORDER_LIMIT = 0.1


@dataclass(frozen=True)
class DriftOptions:
    drag: str = option("stokes", choices=tuple(tr.DRAG_LAWS), doc="drag law")
    radial_position: float = option(0.0, lower=0.0, upper=1.0, upper_open=True,
                                    doc="r/σ at which g(r) is evaluated (0: centreline)")
    full_model_radii: tuple = option((5e-6, 5e-5, 5e-4), lower=0.0, lower_open=True, upper=0.1,
                                     unit="m",
                                     doc="radii solved with the full Frenet equations")
    method: str = option("auto", choices=tr.ODE_METHODS, doc="solve_ivp method of the full model")
    rtol: float = option(1e-8, lower=1e-13, upper=1e-2, doc="relative tolerance of the full model")


@dataclass(frozen=True)
class DriftField:
    """Leading-order drift ξ̇ (m/s, negative outward) per radius (m) and bend curvature (1/m)."""

    radii: np.ndarray
    curvatures: np.ndarray
    velocity: np.ndarray       # shape (n_bends, n_radii)
    particle_speed: float


@dataclass(frozen=True)
class _Computed:
    """The drift field; the uncapped drift (4.14) on the grid (n_bends, n); the leading-order
    drift of the first bend at 50 µm and at the full-model radii; the grid's Stokes numbers
    in the first bend; and (radius, BendTrajectory) of the full model."""

    field: DriftField
    raw: np.ndarray
    lead_extra: np.ndarray
    stokes_number: np.ndarray
    trajectories: list


def compute(ctx) -> _Computed:
    """The leading-order drift (4.14) per bend, capped at the ballistic bound, and the full
    Frenet equations (4.10–4.11) through the first bend for the full-model radii."""
    p, o = ctx.params, ctx.options
    flow = ctx.inputs["flow"]
    mat, gas = p.material, p.gas
    v0 = nominal_particle_speed(p.conditions, flow.profile, flow.exponent)
    curvatures = np.array([b.curvature for b in {b.curvature_radius: b for b in p.line.bends}.values()])
    # One call over the grid and the extra radii, so a drag-range warning is given once.
    extra = np.array([5e-5, *o.full_model_radii])
    radii_all = np.concatenate([ctx.radii, extra])
    drift_all = np.array([tr.drift_velocity(radii_all, mat.density, gas.viscosity, k, v0,
                                            radial_position=o.radial_position,
                                            profile=flow.profile, exponent=flow.exponent,
                                            drag=o.drag, gas_density=gas.density)
                          for k in curvatures]).reshape(len(curvatures), len(radii_all))
    n = len(ctx.radii)
    raw = drift_all[:, :n]
    drift = np.array([tr.bounded_drift(row, v0, 1.0 / k, p.line.pipe_radius)
                      for row, k in zip(raw, curvatures)]).reshape(raw.shape)
    field = DriftField(ctx.radii, curvatures, drift, v0)
    if not len(curvatures):
        return _Computed(field, raw, np.zeros(0), np.zeros(0), [])
    bend = p.line.bends[0]
    k0 = bend.curvature
    lead_extra = drift_all[list(curvatures).index(k0), n:]
    st = tr.stokes_number(ctx.radii, mat.density, gas.viscosity, k0, v0)
    solved = _full_model(ctx, bend, v0)
    return _Computed(field, raw, lead_extra, st, list(zip(o.full_model_radii, solved)))


def _full_model(ctx, bend, v0) -> list:
    """The full Frenet equations (4.10–4.11) through ``bend`` for each full-model radius; one
    warning where Stokes drag is used beyond its range."""
    p, o, flow = ctx.params, ctx.options, ctx.inputs["flow"]
    mat, gas = p.material, p.gas
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StokesRangeWarning)    # summarised once below
        solved = [tr.solve_bend_transport(a, mat.density, gas.viscosity, p.line.pipe_radius,
                                          bend.curvature_radius, bend.angle, v0,
                                          start_position=o.radial_position, profile=flow.profile,
                                          exponent=flow.exponent, drag=o.drag,
                                          gas_density=gas.density, method=o.method, rtol=o.rtol,
                                          atol=o.rtol * 1e-3)
                  for a in ctx.progress(o.full_model_radii, desc="full Frenet model", unit="size")]
    beyond = [a for a, t in zip(o.full_model_radii, solved)
              if t.max_particle_reynolds > tr.STOKES_REYNOLDS_LIMIT]
    if o.drag == "stokes" and beyond:
        warnings.warn(f"Stokes drag used at particle Reynolds number up to "
                      f"{max(t.max_particle_reynolds for t in solved):.3g} > "
                      f"{tr.STOKES_REYNOLDS_LIMIT:g} in the full bend transport (radii ≥ "
                      f"{min(beyond) * 1e6:.3g} µm); choose drag = 'schiller_naumann'",
                      StokesRangeWarning, stacklevel=3)
    return solved


def drift_table(ctx, c: _Computed) -> Table:
    """Relaxation time and the drift of every bend radius per particle radius."""
    f, mat, gas = c.field, ctx.params.material, ctx.params.gas
    tau = tr.relaxation_time(f.radii, mat.density, gas.viscosity)
    names = [f"drift_bend_L{1 / k:g}m" for k in f.curvatures]
    return Table({"radius": f.radii, "relaxation_time": tau,
                  **{name: f.velocity[i] for i, name in enumerate(names)}},
                 {"radius": "m", "relaxation_time": "s", **{name: "m/s" for name in names}},
                 "leading-order drift velocity (4.14), negative = towards the outer wall")


def summarise_full_model(res, ctx, c: _Computed):
    """The full-model table and, for small St with Stokes drag, the oracle check of its
    departure from the leading order, St(1/θ + θ/2)."""
    o, bend = ctx.options, ctx.params.line.bends[0]
    rows = {k: [] for k in ("radius", "stokes_number", "method", "nfev", "hit_wall",
                            "mean_drift_full", "drift_leading", "relative_departure")}
    for (a, traj), lead in zip(c.trajectories, c.lead_extra[1:]):
        lead = float(lead)
        for key, val in (("radius", a), ("stokes_number", traj.stokes_number),
                         ("method", traj.method), ("nfev", traj.nfev), ("hit_wall", traj.hit_wall),
                         ("mean_drift_full", traj.mean_drift_velocity), ("drift_leading", lead),
                         ("relative_departure", traj.leading_order_error)):
            rows[key].append(val)
        if traj.stokes_number < 1e-3 and o.drag == "stokes" and not traj.hit_wall:
            # Oracle: the departure from the leading order is St(1/θ + θ/2) + O(St²); the
            # O(St²) remainder measured here is below 20 St relative, hence the tolerance.
            pred = float(tr.leading_order_departure(traj.stokes_number, bend.angle))
            res.checks.append(Check(
                f"full Frenet departs from leading order as St(1/θ+θ/2), a = {a * 1e6:.3g} µm",
                abs(traj.leading_order_error / pred - 1.0), 20 * traj.stokes_number))
    res.tables["full_model"] = Table(rows, {"radius": "m", "mean_drift_full": "m/s",
                                            "drift_leading": "m/s"},
                                     "full Frenet equations (4.10–4.11) through the first bend")


def capped_drift_note(c: _Computed) -> str | None:
    """The note 'The drift (4.14) of radii ≥ … exceeds the speed a particle can have towards
    the wall (ballistic bound); it is capped there'; ``None`` where nothing is capped."""
    capped = np.any(c.field.velocity != c.raw, axis=0)
    if not capped.any():
        return None
    return (f"The drift (4.14) of radii ≥ {c.field.radii[capped].min() * 1e6:.3g} µm exceeds "
            "the speed a particle can have towards the wall (ballistic bound); it is capped "
            "there (the leading order does not hold: St ≳ 1, stage line_transport follows "
            "these particles).")


def leading_order_note(c: _Computed) -> str | None:
    """The note 'The leading order (4.12) needs τ_p κ v0 ≪ 1; it exceeds … for radii ≥ …';
    ``None`` where every size is below the limit."""
    bad = c.field.radii[c.stokes_number > LEADING_ORDER_LIMIT]
    if not bad.size:
        return None
    return (f"The leading order (4.12) needs τ_p κ v0 ≪ 1; it exceeds {LEADING_ORDER_LIMIT} for "
            f"radii ≥ {bad.min() * 1e6:.3g} µm, where the full equations (4.10–4.11) depart "
            "from it (table full_model).")


def run(ctx) -> StageResult:
    c = compute(ctx)
    res = StageResult(outputs={"drift_velocity": c.field})
    if capped := capped_drift_note(c):
        res.notes.append(capped)
    res.tables["drift"] = drift_table(ctx, c)
    if not len(c.field.curvatures):
        res.notes.append("No bends: the drift mechanism is off (κ = 0 in straight runs).")
        return res
    res.quantities["drift_at_50um"] = Quantity(
        float(c.lead_extra[0]), "m/s", "leading-order drift (4.14) of a 50 µm particle, first bend")
    if beyond := leading_order_note(c):
        res.notes.append(beyond)
    summarise_full_model(res, ctx, c)
    res.extras["trajectories"] = c.trajectories
    return res


def figures(result, ctx):
    from ..plotting.figures import micrometres, new_figure
    field = result.outputs["drift_velocity"]
    if not len(field.curvatures):
        return []
    fig, ax = new_figure()
    for i, k in enumerate(field.curvatures):
        ax.loglog(micrometres(field.radii), -field.velocity[i], label=f"leading order (4.14), L = {1 / k:g} m")
    t = result.tables["full_model"].columns
    ax.loglog(micrometres(np.array(t["radius"])), -np.array(t["mean_drift_full"]), "o",
              label="full equations (4.10–4.11), mean over first bend")
    ax.set_xlabel("particle radius a (µm)")
    ax.set_ylabel("drift speed towards the outer wall |ξ̇| (m/s)")
    ax.legend(fontsize=8)
    specs = [FigureSpec("drift_speed", "Drift speed against particle size: the leading order "
                        "(4.14) grows like a²; the full model departs from it where τ_p κ v0 is "
                        "not small.", fig)]
    fig2, ax2 = new_figure()
    for a, traj in result.extras["trajectories"]:
        line, = ax2.plot(traj.t, -traj.xi * 1e3, label=f"a = {a * 1e6:.3g} µm")
        ax2.plot(traj.t, -traj.xi_leading * 1e3, "--", color=line.get_color())
    ax2.plot([], [], "k--", label="leading order (4.12)")
    ax2.set_xlabel("time in the bend t (s)")
    ax2.set_ylabel("outward displacement −ξ (mm)")
    ax2.set_yscale("symlog", linthresh=1e-3)
    ax2.legend(fontsize=7)
    specs.append(FigureSpec("drift_trajectories", "Outward displacement through the first bend: "
                            "full equations (solid) against the leading order (dashed).", fig2))
    return specs


STAGES.register("drift", Stage(
    name="drift", description="centrifugal drift of particles in the bends (report §4)",
    figure_names=("drift_speed", "drift_trajectories"),
    quantities=('drift_at_50um',),
    reads=('material', 'gas', 'line', 'conditions'),
    run=run, figures=figures, requires=("flow",), provides=("drift_velocity",),
    options=DriftOptions,
    references=("Schiller & Naumann, Z. Ver. Dtsch. Ing. 77 (1933) 318 (drag correction)",
                "Richardson et al., ESGI 70 report, §4 (drift in a bend)")))
