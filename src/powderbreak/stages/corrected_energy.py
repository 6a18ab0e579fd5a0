"""Stage ``corrected_energy``: the finite-element corrected critical energy of hollow
particles against Hertz's (5.8), from frictionless contact solves (docs/model.md §7)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import hertz as hz
from ..fem.table_axes import (DEFAULT_STRENGTHS, DEFAULT_WALLS, FINITE_STRENGTHS, LINEAR_LIMIT,
                              SOLID, is_solid)
from ..pipeline.stage import (Check, FigureSpec, Quantity, Stage, StageResult, Table, drawn,
                              option)
from ..pipeline.questions import CRITICAL_ENERGY
from ._registry import STAGES


@dataclass(frozen=True)
class CorrectedEnergyOptions:
    criterion: str = option("pressure", choices=hz.FAILURE_CRITERIA,
                            doc="failure criterion reported for the scene's particles")
    element_order: int = option(2, choices=(1, 2))
    profile_contact_radius: float = option(0.01, lower=1e-4, upper=0.1,
                                           doc="a_c/a of the pressure-profile figure")
    radius_ratios: tuple = option((1.0,), lower=0.05, upper=20.0,
                                  doc="a/α of the table (1: equal pairs; others solve two spheres)")
    write_vtu: bool = option(True, doc="write the contact fields of the profile load step "
                             "(solid and hollow spheres) as VTU for ParaView, and at finite "
                             "strain the scene's particle at Hertz's failure approach on its "
                             "deformed configuration")
    field_radius: float = option(5e-5, lower=1e-7, upper=0.05, unit="m",
                                 doc="particle radius the VTU fields are scaled to (SI)")


@dataclass(frozen=True)
class _Computed:
    """The correction table; the scene's σ_f/E* of an equal pair and its wall t/a (1: solid);
    at the profile contact radius, (wall, contact state) per wall shown, (wall, where failure
    starts + the von Mises map) per wall, and the VTU files."""

    table: object
    strength: float
    wall: float
    profiles: list
    starts: list
    files: dict


def _profile_walls(wall):
    """The walls of the profile figure: the solid, the scene's (if hollow) and t/a = 0.02."""
    return [SOLID] + sorted({w for w in (wall, 0.02) if not is_solid(w)}, reverse=True)


def compute(ctx) -> _Computed:
    """The correction table (fem.correction) and, at one contact radius, the contact solves
    of the solid and the hollow spheres: pressure, where failure starts (fem.stress) and the
    fields for ParaView."""
    from ..fem.contact import sphere_on_plane
    from ..fem.correction import correction_table
    from ..fem.output import vtu_bytes
    from ..fem.stress import failure_starts
    o, p = ctx.options, ctx.params
    mat = p.material
    ratios = tuple(sorted(set(o.radius_ratios) | {1.0}))
    s, s_wall = scene_strengths(p)
    # the finite-strain part only where the scene's particles need it (it costs ~30 s cold)
    table = correction_table(mat.poisson_ratio, order=o.element_order, progress=ctx.progress,
                             cache_dir=ctx.cache_dir, use_cache=ctx.use_cache,
                             radius_ratios=ratios, workers=ctx.workers,
                             finite=max(s, s_wall) > TABLE_LINEAR_LIMIT)
    wall = p.structure.wall_ratio
    ac = o.profile_contact_radius
    profiles, starts, files = [], [], {}
    for t in _profile_walls(wall):
        cp = sphere_on_plane((ac,), t, mat.poisson_ratio, o.element_order)
        st = cp.solve(ac**2)
        sol = cp.stress(st)
        profiles.append((t, st))
        p_, tri, vm = sol.contact_map(3 * ac)   # the figure's window
        starts.append((t, {"points": failure_starts(sol, st, ac), "p": p_, "t": tri, "vm": vm,
                           "p0": st.peak_pressure}))
        if o.write_vtu:
            # contact solutions are in units of a (lengths, displacements) and of the
            # particle's own modulus (stresses)
            name = "solid" if is_solid(t) else f"hollow_t{t:g}"
            files[f"contact_{name}_ac{ac:g}.vtu"] = vtu_bytes(
                sol, length=o.field_radius, stress=mat.contact_modulus,
                displacement=o.field_radius)
    if o.write_vtu and table.finite and s > TABLE_LINEAR_LIMIT:
        files.update(_finite_field(wall, s, mat, o))
    return _Computed(table, s, wall, profiles, starts, files)


def _finite_field(wall, s, mat, o) -> dict:
    """The scene's particle pressed by its plane of symmetry to the approach at which Hertz
    would fail it (z/a = (πs/4)²), at finite strain, as VTU on the deformed configuration."""
    from ..fem.finite_contact import sphere_against_plane
    z = (np.pi * s / 4) ** 2
    problem = sphere_against_plane((0.5 * np.sqrt(z), 1.2 * np.sqrt(z)),
                                   wall, mat.poisson_ratio,
                                   order=o.element_order, elements_per_contact=4.0)
    path = problem.solve([z], fields=False, partial=True)
    level = path.levels[-1]
    name = "solid" if is_solid(wall) else f"hollow_t{wall:g}"
    return {f"contact_finite_{name}_z{level.approach:.3g}.vtu": problem.vtu_bytes(
        level, radius=o.field_radius, young_modulus=mat.contact_modulus)}


def scene_strengths(params):
    """(σ_f/E* of an equal pair, 2σ_f/E* of a particle on the wall) of the scene's particles
    (–), as stage fracture_rate reads them."""
    mat = params.material
    pair = mat.failure_stress / float(hz.effective_modulus_from_pair(mat))
    wall = 2 * mat.failure_stress / float(hz.effective_modulus_from_pair(mat, params.line.wall))
    return pair, wall


def _in_range(c: _Computed) -> bool:
    return c.table.strengths[0] <= c.strength <= c.table.strengths[-1]


def summarise(res, ctx, c: _Computed):
    """Quantities (C of the scene's particles, the 5 % limits per wall), the oracle checks of
    the solid sphere and the table of C."""
    table, s, wall = c.table, c.strength, c.wall
    q = res.quantities
    q["strength_ratio"] = Quantity(s, "–", "σ_f/E* of an equal pair of the scene's particles")
    for crit in ("pressure", "von_mises"):
        if _in_range(c) and table.walls[0] <= wall:
            q[f"correction_{crit}"] = Quantity(table.correction(wall, s, crit), "–",
                                               f"C = E_c/E_r(5.8), criterion {crit}, "
                                               f"t/a = {wall:g}")
            q[f"correction_{crit}_solid"] = Quantity(table.correction(1.0, s, crit), "–",
                                                     "same for a solid sphere")
    for t in table.walls[:-1]:
        lim = table.deviation_limit(t, "pressure")
        q[f"deviation_limit_t{t:g}"] = Quantity(lim if np.isfinite(lim) else None, "1",
                                                f"σ_f/E* beyond which C (t/a = "
                                                f"{t:g}) departs from the solid's by 5 %")
    # Oracle: the solid sphere reproduces (5.8), C = 1, within 2 % at small σ_f/E*.
    equal = table.ratios.index(1.0)
    solid = np.asarray(table.values["pressure"])[table.walls.index(1.0), equal]
    res.checks.append(Check("solid sphere: E_c = E_r(5.8), σ_f/E* ≤ 1e-3", float(np.nanmax(
        np.abs(solid[np.asarray(table.strengths) <= 1e-3] - 1))), 0.02))
    curve = table.curves[(1.0, 1.0)]
    ph = hz.contact_force(curve["approach"], 1.0,
                          hz.plane_strain_modulus(1.0, ctx.params.material.poisson_ratio))
    small = curve["contact_radius"] < 0.02
    res.checks.append(Check("solid sphere on a plane: P(z) = Hertz (5.3), a_c/a < 0.02",
                            float(np.max(np.abs(curve["force"][small] / ph[small] - 1))), 0.01))
    res.tables["correction"] = correction_rows(table)


def correction_rows(table) -> Table:
    """C of every (t/a, a/α, σ_f/E*) of the table, one row each."""
    rows = {"wall_thickness": [], "radius_ratio": [], "strength_ratio": []}
    for crit in table.values:
        rows[f"C_{crit}"] = []
    for i, t in enumerate(table.walls):
        for k, qk in enumerate(table.ratios):
            for j, sj in enumerate(table.strengths):
                rows["wall_thickness"].append(t)
                rows["radius_ratio"].append(qk)
                rows["strength_ratio"].append(sj)
                for crit, v in table.values.items():
                    rows[f"C_{crit}"].append(float(np.asarray(v)[i, k, j]))
    return Table(rows, {"wall_thickness": "a"}, "C = E_c/E_r(5.8) for equal pairs; t/a = 1 is "
                 "the solid sphere; "
                 "nan: criterion not reached")


def scene_correction_note(c: _Computed, q) -> str:
    """The note 'For the scene's particles (t/a = …, σ_f/E* = …) the corrected critical energy
    is … × the solid sphere's' (or 'σ_f/E* = … lies outside the correction table')."""
    table, s, wall = c.table, c.strength, c.wall
    if not _in_range(c):
        return (f"σ_f/E* = {s:.3g} lies outside the correction table "
                f"[{table.strengths[0]:.2g}, {table.strengths[-1]:.2g}]: no correction.")
    c_rel = q["correction_pressure"].value / q["correction_pressure_solid"].value
    head = (f"For the scene's particles (t/a = {wall:g}, σ_f/E* = {s:.3g}, a_c/a ≈ "
            f"{hz.equal_pair_failure_contact_ratio(s):.2g} at p0 = σ_f) the corrected critical "
            f"energy is {c_rel:.4f} × the solid sphere's, i.e. {100 * (c_rel - 1):+.2f} %")
    solid = q["correction_pressure_solid"].value
    if s <= table.linear_limit:
        return (head + ": close to 1, as the depth check predicts. The solid sphere's own C = "
                f"{solid:.4f} measures the discretisation of the FE energy against (5.8).")
    bound = (" The scene's particles do not meet the criterion on the finite-strain curve: "
             "their peak contact pressure levels off below σ_f as the hollow sphere flattens, "
             "up to the curve's end (a quarter of the radius per contact, or where a thin wall "
             "turns inward into a ring contact, beyond which a real shell buckles out of "
             "symmetry). Their C is the energy at that end, a lower bound: they are taken to "
             "fail by then." if table.is_bound(wall, s) else "")
    return (head + f". This is finite strain: C comes from the finite-strain contact "
            f"(neo-Hookean, docs/model.md §10), where the solid sphere's own C = {solid:.4f} "
            "is not a discretisation error but the finite sphere's departure from Hertz (5.8), "
            "which is extrapolated there." + bound)


def critical_energy_answer(c: _Computed, q, material) -> str:
    """The answer 'Hertz (5.8) gives E_r = … J for two particles of 50 µm radius. The
    finite-element contact gives for the scene's particles … C = E_c/E_r = …' ('≥ …', a
    lower bound, where the particles do not meet the criterion on the finite-strain curve)."""
    c_rel = q["correction_pressure"].value / q["correction_pressure_solid"].value
    import warnings

    from ..errors import ValidityWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)      # (5.8) at finite strain: named
        e_r = float(hz.critical_energy(5e-5, 5e-5, material))
    verdict = ("the correction is negligible here. It is not for thin walls or large σ_f/E* "
               "(the 5 % contour of the correction map)" if abs(c_rel - 1) < 0.05 else
               "not negligible: the solid-sphere energy does not hold for these particles")
    bound = c.table.is_bound(c.wall, c.strength)
    return (
        f"Hertz (5.8) gives E_r = {e_r:.3g} J for two particles of 50 µm radius. The "
        f"finite-element contact gives for the scene's particles (t/a = {c.wall:g}) C = "
        f"E_c/E_r {'≥' if bound else '='} {q['correction_pressure'].value:.4g} with the "
        "report's criterion"
        + (" (a lower bound: their peak contact pressure levels off below σ_f, and they are "
           "taken to fail at the end of the finite-strain curve, so a breakage computed on "
           "it is an upper bound)" if bound else "")
        + f", {c_rel:.4f} × the solid sphere's: {verdict}; with von Mises = σ_f instead of "
        f"p0 = σ_f the energy is {q['correction_von_mises'].value:.3g} × (5.8).")


def deviation_note(table, t) -> str:
    """The note 't/a = …: the correction exceeds 5 % for σ_f/E* ≥ …' (or 'already at the
    table's smallest σ_f/E*', or 'within 5 % of the solid sphere over the whole table')."""
    lim = table.deviation_limit(t, "pressure")
    ratio = hz.equal_pair_failure_contact_ratio(lim)
    if np.isfinite(lim) and lim <= table.strengths[0]:
        return (f"t/a = {t:g}: the correction exceeds 5 % already at the table's smallest "
                f"σ_f/E* = {lim:.2g} (a_c/a = {ratio:.2g}): for so thin a wall the solid-sphere "
                "energy does not hold.")
    if np.isfinite(lim):
        return (f"t/a = {t:g}: the correction exceeds 5 % for σ_f/E* ≥ {lim:.2g} "
                f"(a_c/a ≥ {ratio:.2g} at failure).")
    return (f"t/a = {t:g}: within 5 % of the solid sphere over the whole table "
            f"(σ_f/E* ≤ {table.strengths[-1]:.2g}).")


def failure_start_note(t, info, ac) -> str:
    """The note 'Where failure starts, <wall>, a_c/a = …: pressure at r = … a_c, depth … a_c
    (…); von_mises …; tension …'."""
    name = "solid" if is_solid(t) else f"t/a = {t:g}"
    where = "; ".join(f"{crit} at r = {x[0] / ac:.2f} a_c, depth {x[1] / ac:.2f} a_c"
                      f" ({x[2]})" for crit, x in info["points"].items())
    return f"Where failure starts, {name}, a_c/a = {ac:g}: {where}."


TENSION_NOTE = ("The tension criterion reads the contact-edge tension from the smooth surface "
                "field outside the edge (±3 % between load steps, so ±15 % in C, the energy "
                "going as the fifth power of the stress) and the largest principal stress "
                "elsewhere (inner wall); its table is the least accurate of the three and ends "
                "where the load ladder does (nan).")


def run(ctx) -> StageResult:
    c = compute(ctx)
    res = StageResult(outputs={"corrected_energy": c.table})
    summarise(res, ctx, c)
    q = res.quantities
    res.notes.append(scene_correction_note(c, q))
    if _in_range(c):
        res.answer(CRITICAL_ENERGY, critical_energy_answer(c, q, ctx.params.material))
    res.notes += [deviation_note(c.table, t) for t in c.table.walls[:-1]]
    res.files.update(c.files)
    res.extras["profiles"] = c.profiles
    res.extras["starts"] = c.starts
    res.notes += [failure_start_note(t, info, ctx.options.profile_contact_radius)
                  for t, info in c.starts]
    res.notes.append(TENSION_NOTE)
    return res


def figures(result, ctx):
    """The stage's figures: force and pressure against Hertz, where failure starts, and the
    correction map (in this order in the report)."""
    nu = ctx.params.material.poisson_ratio
    e_prime = float(hz.plane_strain_modulus(1.0, nu))
    table = result.outputs["corrected_energy"]
    drawings = {
        "contact_force": lambda: _force_figure(table, e_prime),
        "contact_pressure": lambda: _pressure_figure(result.extras["profiles"], e_prime),
        "failure_start": lambda: _failure_start_figure(result.extras["starts"],
                                                       ctx.options.profile_contact_radius),
        "correction_map": lambda: _correction_map_figure(table)}
    return drawn(ctx, drawings)


def _force_figure(table, e_prime):
    from ..plotting.figures import new_figure
    fig, ax = new_figure()
    for (t, q), c in table.curves.items():
        if q == 1.0:
            ax.loglog(c["approach"], c["force"], label="solid" if is_solid(t) else f"t/a = {t:g}")
    z = table.curves[(1.0, 1.0)]["approach"]
    ax.loglog(z, hz.contact_force(z, 1.0, e_prime), "k--", label="Hertz (5.3)")
    ax.set_xlabel("approach z/a (sphere on a rigid plane)")
    ax.set_ylabel("force P/(E a²)")
    ax.legend(fontsize=7)
    return FigureSpec("contact_force", "Contact force against approach, finite elements for the "
                      "solid and the hollow spheres, beside Hertz.", fig)


def _pressure_figure(profiles, e_prime):
    from ..plotting.figures import new_figure
    fig, ax = new_figure()
    for t, st in profiles:
        ach = float(hz.contact_radius(st.force, 1.0, e_prime))
        p0h = float(hz.peak_pressure(st.force, ach))
        ax.plot(st.radii / ach, st.pressure / p0h, "-", lw=1.6,
                label="solid" if is_solid(t) else f"t/a = {t:g}")
    x = np.linspace(0, 1, 200)
    ax.plot(x, np.sqrt(1 - x**2), "k--", label="Hertz (5.1)")
    ax.set_xlim(0, 1.2)
    ax.set_xlabel("r / a_c(Hertz, same force)")
    ax.set_ylabel("p / p0(Hertz)")
    ax.legend(fontsize=8)
    return FigureSpec("contact_pressure", "Contact pressure of the edge-resolved contact "
                      "solution (the contact radius found between the mesh nodes), against "
                      "Hertz's profile at the same force: the thin wall's pressure is flatter "
                      "and reaches a little farther.", fig)


def _correction_map_figure(table):
    import matplotlib

    from ..plotting.figures import new_figure
    from matplotlib.colors import LogNorm
    fig, axes = new_figure(ncols=2, width=5.0, colorbar="shared")
    rels = {}
    for crit in ("pressure", "von_mises"):
        v = np.asarray(table.values[crit])[:, table.ratios.index(1.0)]
        rels[crit] = v / v[table.walls.index(1.0)]
    # one quantity, one scale for both panels; logarithmic, so that C ≈ 1–2, where most of
    # the map lies, is not lost against the thinnest walls' tenfold correction
    top = max(float(np.nanmax(r)) for r in rels.values())
    norm = LogNorm(vmin=1.0, vmax=max(top, 1.01))
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.8")
    for ax, crit in zip(axes, ("pressure", "von_mises")):
        rel = rels[crit]
        img = ax.pcolormesh(table.strengths, table.walls, np.ma.masked_invalid(rel),
                            shading="nearest", cmap=cmap, norm=norm)
        ax.contour(table.strengths, table.walls, np.abs(rel - 1), levels=[0.05],
                   colors="c", linewidths=1.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("σ_f / E*")
        ax.set_ylabel("t/a (1: solid)")
        ax.set_title(f"criterion {crit.replace('_', ' ')}", fontsize=9)
    fig.colorbar(img, ax=list(axes), label="C / C(solid)", shrink=0.9)
    return FigureSpec("correction_map", "Corrected critical energy relative to the solid "
                      "sphere over wall thickness t/a and strength σ_f/E*; cyan line: where the "
                      "correction reaches 5 % (solid-sphere energy good to 5 % above it); grey "
                      "cells: strengths beyond the load ladder of that wall, where the table "
                      "has no value.", fig)


def _failure_start_figure(starts, ac):
    from ..plotting.figures import new_figure
    fig, axes = new_figure(ncols=len(starts), width=3.6, height=3.9, colorbar="shared",
                           margins={"bottom": 0.95})     # room for the legend under the x labels
    axes = np.atleast_1d(axes)
    marks = {"pressure": ("^", "peak pressure"), "von_mises": ("o", "von Mises"),
             "tension": ("*", "principal tension")}
    for ax, (t, info) in zip(axes, starts):
        img = ax.tripcolor(info["p"][0] / ac, (1 - info["p"][1]) / ac, info["t"].T,
                           info["vm"] / info["p0"], shading="gouraud", vmin=0, vmax=0.8)
        for crit, (r, d, _) in info["points"].items():
            if r / ac <= 3 and d / ac <= 3:
                # drawn whole where they sit on the surface or the axis (z = 0, r = 0)
                ax.plot(r / ac, d / ac, marks[crit][0], color="red", ms=9, mec="w",
                        label=marks[crit][1], clip_on=False, zorder=5)
        ax.set_xlim(0, 3)
        ax.set_ylim(3, 0)
        ax.set_aspect("equal")
        ax.set_title("solid" if is_solid(t) else f"t/a = {t:g}", fontsize=9)
        ax.set_xlabel("r/a_c")
    axes[0].set_ylabel("depth/a_c")
    # the legend under the panels, off every field
    handles, labels = axes[0].get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    for ax in axes[1:]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(seen.values(), seen.keys(), fontsize=7, loc="lower center", ncol=len(seen),
               frameon=False, bbox_to_anchor=(0.45, 0.0))
    fig.colorbar(img, ax=axes, label="von Mises / p0", shrink=0.8)
    return FigureSpec("failure_start", "Where failure starts for each criterion (red marks, "
                      "where inside the window) on the von Mises field of the contact; the "
                      "notes give the places outside it. White: outside the particle (above "
                      "the curved surface; below the wall of a hollow sphere, its cavity).", fig)


#: the range of the default correction table's axes (:mod:`powderbreak.fem.table_axes`,
#: which imports no finite elements)
TABLE_WALLS = (DEFAULT_WALLS[0], DEFAULT_WALLS[-1])
TABLE_STRENGTHS = (DEFAULT_STRENGTHS[0], FINITE_STRENGTHS[-1])
TABLE_LINEAR_LIMIT = LINEAR_LIMIT


def validate(options, params, radii):
    """The scene's particles must lie inside the correction table: refuse before any work."""
    from ..errors import SceneError
    s = params.structure
    if s.kind == "hollow" and s.wall_thickness_ratio < TABLE_WALLS[0]:
        raise SceneError(f"parameters.structure.wall_thickness_ratio = {s.wall_thickness_ratio:g}"
                         f": below the correction table's range [{TABLE_WALLS[0]:g}, 1] (walls "
                         "that thin are not resolved by its meshes)")


STAGES.register("corrected_energy", Stage(
    name="corrected_energy", heavy_imports=("skfem", "meshio"), cost=10.0,
    figure_names=("contact_force", "contact_pressure", "correction_map", "failure_start"),
    answers=(CRITICAL_ENERGY,),
    quantities=('strength_ratio', 'correction_pressure', 'correction_pressure_solid',
                'correction_von_mises', 'correction_von_mises_solid', 'deviation_limit_t*'),
    reads=('material', 'structure', 'line'),
    description="corrected critical energy of hollow particles",
    run=run, figures=figures, provides=("corrected_energy",), options=CorrectedEnergyOptions,
    validate=validate,
    references=("Hüeber & Wohlmuth, Comput. Methods Appl. Mech. Eng. 194 (2005) 3147 "
                "(primal–dual active set for contact)",
                "Johnson, Contact Mechanics (1985), §4.2 (Hertz), §11.3 (impact)")))
