"""Stage ``fem_stress``: one Hertz load case on a solid sphere and hollow spheres — fields,
axis profiles against Huber, von Mises maps, VTU files for ParaView (docs/model.md §7)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import hertz as hz
from ..fem.table_axes import SOLID, is_solid
from ..errors import ParameterError
from ..pipeline.stage import Check, FigureSpec, Quantity, Stage, StageResult, Table, option
from ._registry import STAGES


@dataclass(frozen=True)
class FemStressOptions:
    contact_radius: float = option(0.01, lower=1e-4, upper=0.3, doc="a_c/a of the load case")
    wall_thickness_ratios: tuple = option((0.4, 0.1, 0.02), lower=0.0, upper=1.0,
                                          lower_open=True, upper_open=True,
                                          doc="t/a of the hollow spheres beside the solid one")
    support: str = option("inertia", choices=("inertia", "compression"),
                          doc="one contact balanced by inertia, or two opposite contacts")
    element_order: int = option(2, choices=(1, 2), doc="P1 or P2 triangles")
    elements_per_contact: float = option(8.0, lower=2.0, upper=64.0, doc="a_c / element size")
    mesh_file: str = option("", file=True, doc="solid-sphere mesh file (meshio) to use instead "
                            "of generating; relative to the scene file, or in meshes/")
    write_vtu: bool = option(True, doc="write the fields as VTU for ParaView")
    field_radius: float = option(5e-5, lower=1e-7, upper=0.05, unit="m",
                                 doc="particle radius the VTU fields are scaled to (SI: the "
                                 "material's E and this radius fix p0 of the load case)")


@dataclass(frozen=True)
class FemStressCase:
    """Axis profile and map data of one structure (lengths over a, stresses over p0)."""

    wall_thickness: float           # t/a; 1: the solid sphere
    depth: np.ndarray
    axis: hz.AxisymmetricStress
    map_points: np.ndarray          # (2, n) vertices near the contact
    map_von_mises: np.ndarray
    triangles: np.ndarray
    n_dofs: int


def _mesh_for(o, t, section, ac):
    from ..fem.meshes import read_mesh, sphere_section
    if is_solid(t) and o.mesh_file:
        mesh = read_mesh(Path(o.mesh_file))     # absolute: the scene resolved it
        if mesh.section != section or mesh.hollow:
            raise ParameterError(f"fem_stress.mesh_file = {o.mesh_file!r}: a solid {section} "
                                 f"section is needed for support = {o.support!r}")
        return mesh
    return sphere_section((ac,), t, section, elements_per_contact=o.elements_per_contact)


def run(ctx) -> StageResult:
    from ..fem.hertz_loading import SUPPORTS, HertzProblem, exact_force
    from ..fem.output import hertz_scales, vtu_bytes
    from ..fem.stress import largest_tension, smooth_peak
    o, nu = ctx.options, ctx.params.material.poisson_ratio
    ac, section = o.contact_radius, SUPPORTS[o.support]
    res = StageResult()
    cases = []
    walls = (SOLID, *o.wall_thickness_ratios)
    for t in ctx.progress(walls, desc="fem_stress", unit="sphere"):
        problem = HertzProblem(_mesh_for(o, t, section, ac), nu, o.element_order, o.support)
        sol = problem.solve(ac)
        depth = np.linspace(0.0, min(1.0 if is_solid(t) else t * (1 - 1e-6), 10 * ac), 401)
        points, tri, vm = sol.contact_map(3 * ac)   # the figure window
        cases.append(FemStressCase(t, depth, sol.axis_stress(depth), points, vm, tri,
                                   problem.n_dofs))
        name = "solid" if is_solid(t) else f"hollow_t{t:g}"
        tension = largest_tension(sol)
        res.quantities[f"{name}_max_tension"] = Quantity(
            tension.value, "p0", f"largest σ1 over p0, {name}, at the {tension.place}")
        res.quantities[f"{name}_unknowns"] = Quantity(problem.n_dofs, "–", f"unknowns, {name}")
        if is_solid(t):
            d = np.linspace(0.0, 2.0 * ac, 801)
            value, where = smooth_peak(d, sol.axis_stress(d).max_shear(), 0.25 * ac)
            res.quantities["max_shear"] = Quantity(value, "p0", "max shear on the axis, solid")
            res.quantities["max_shear_depth"] = Quantity(where / ac, "a_c", "its depth")
            res.quantities["load_error"] = Quantity(sol.force / exact_force(ac) - 1, "–",
                                                    "applied force over (2/3)π a_c² p0, minus 1")
            z = np.linspace(0.0, 5 * ac, 101)
            s_fe = sol.axis_stress(z)
            _, sz_h = hz.huber_axis_stress(z, ac, 1.0, nu)
            # Oracles (Huber, half-space): the finite sphere adds a model error of order a_c/a
            # (≈ 0.85 a_c/a in σ_r), so the tolerances below hold for a_c/a ≤ 0.01.
            if ac <= 0.01 and abs(nu - 0.3) < 1e-12:
                res.checks.append(Check(f"FE max shear = {hz.HUBER_MAX_SHEAR_QUOTED:.3f} p0 "
                                        "(Huber, ν = 0.3)",
                                        abs(value / hz.HUBER_MAX_SHEAR_QUOTED - 1), 0.01))
                res.checks.append(Check("FE depth of max shear = "
                                        f"{hz.HUBER_MAX_SHEAR_DEPTH_QUOTED:.3f} a_c (Huber)",
                                        abs(where / ac / hz.HUBER_MAX_SHEAR_DEPTH_QUOTED - 1),
                                        0.03))
            if ac <= 0.05:
                res.checks.append(Check("FE σ_z on the axis, z ≤ 5 a_c, against Huber (over p0)",
                                        float(np.abs(s_fe.sigma_z - sz_h).max()), 0.02))
            res.checks.append(Check("applied force = (2/3)π a_c² p0", abs(sol.force / exact_force(ac) - 1),
                                    1e-3))
        if o.write_vtu:
            res.files[f"fem_{name}.vtu"] = vtu_bytes(sol, **hertz_scales(
                o.field_radius, ac, ctx.params.material.young_modulus, nu))
    res.outputs["fem_stress"] = tuple(cases)
    res.tables["axis"] = Table(
        {"depth_over_contact_radius": cases[0].depth / ac,
         "sigma_z_fe": cases[0].axis.sigma_z, "sigma_r_fe": cases[0].axis.sigma_r,
         "von_mises_fe": cases[0].axis.von_mises(),
         "sigma_z_huber": hz.huber_axis_stress(cases[0].depth, ac, 1.0, nu)[1]},
        {"sigma_z_fe": "p0", "sigma_r_fe": "p0", "von_mises_fe": "p0", "sigma_z_huber": "p0"},
        "stress on the axis below the contact, solid sphere, FE against Huber")
    res.notes.append(f"Load case a_c/a = {ac:g}, ν = {nu:g}, support '{o.support}', "
                     f"P{o.element_order} elements; fields in fem_*.vtu (ParaView).")
    return res


def figures(result, ctx):
    from ..plotting.figures import new_figure
    o, nu = ctx.options, ctx.params.material.poisson_ratio
    ac = o.contact_radius
    cases = result.outputs["fem_stress"]
    fig, ax = new_figure(width=6.5, height=4.5)
    solid = cases[0]
    zeta = solid.depth / ac
    sr_h, sz_h = hz.huber_axis_stress(solid.depth, ac, 1.0, nu)
    ax.plot(zeta, sz_h, "k-", lw=2.5, alpha=0.35, label="Huber σ_z (half-space)")
    ax.plot(zeta, sr_h, "k--", lw=2.5, alpha=0.35, label="Huber σ_r")
    ax.plot(zeta, solid.axis.sigma_z, label="solid sphere σ_z (FE)")
    ax.plot(zeta, solid.axis.sigma_r, label="solid sphere σ_r (FE)")
    for c in cases[1:]:
        line, = ax.plot(c.depth / ac, c.axis.sigma_z, label=f"hollow t/a = {c.wall_thickness:g} σ_z")
        if c.wall_thickness / ac <= zeta[-1]:
            ax.axvline(c.wall_thickness / ac, color=line.get_color(), ls=":", lw=1)
    ax.set_xlim(0, zeta[-1])
    ax.set_xlabel("depth below the contact z/a_c (dotted: inner walls)")
    ax.set_ylabel("stress / p0")
    ax.set_title(f"a_c/a = {ac:g}, ν = {nu:g}")
    ax.legend(fontsize=7)
    specs = [FigureSpec("fem_axis_stress", "Stress along the axis below the contact: the solid "
                        "sphere (FE) against the Huber field, and the hollow spheres with their "
                        "inner walls marked.", fig)]
    n = len(cases)
    fig2, axes = new_figure(ncols=n, width=3.4, height=3.6, colorbar="shared")
    axes = np.atleast_1d(axes)
    for axm, c in zip(axes, cases):
        img = axm.tripcolor(c.map_points[0] / ac, (1.0 - c.map_points[1]) / ac, c.triangles.T,
                            c.map_von_mises, shading="gouraud", vmin=0, vmax=0.65, cmap="viridis")
        axm.set_xlim(0, 3)
        axm.set_ylim(3, 0)
        axm.set_aspect("equal")
        axm.set_title("solid" if is_solid(c.wall_thickness) else f"hollow t/a = {c.wall_thickness:g}",
                      fontsize=9)
        axm.set_xlabel("r/a_c")
    axes[0].set_ylabel("depth/a_c")
    fig2.colorbar(img, ax=axes, label="von Mises / p0", shrink=0.8)
    specs.append(FigureSpec("fem_von_mises_maps", "von Mises stress near the contact, solid "
                            "sphere beside the hollow ones (same colour scale).", fig2))
    return specs


STAGES.register("fem_stress", Stage(
    name="fem_stress", heavy_imports=("skfem", "meshio"),
    figure_names=("fem_axis_stress", "fem_von_mises_maps"),
    quantities=('solid_max_tension', 'solid_unknowns', 'hollow_t*_max_tension',
                'hollow_t*_unknowns', 'max_shear', 'max_shear_depth', 'load_error'),
    reads=('material',),
    description="finite-element stress field of one Hertz load case",
    run=run, figures=figures, provides=("fem_stress",), options=FemStressOptions,
    references=("Johnson, Contact Mechanics (1985), §3.4 (Huber field)",
                "Gustafsson & McBain, scikit-fem, J. Open Source Softw. 5 (2020) 2369",
                "Schlömer, meshio, doi:10.5281/zenodo.1173115")))
