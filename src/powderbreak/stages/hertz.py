"""Stage ``hertz``: Hertz contact, the critical energy on the size-pair grid, and the
self-checks of the analytic oracles used by the finite-element part (§5)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from .. import hertz as hz
from ..pipeline.stage import (Check, FigureSpec, Quantity, Stage, StageResult, Table, drawn,
                              option)
from ._registry import STAGES


@dataclass(frozen=True)
class HertzOptions:
    reference_radius: float = option(5e-5, lower=0.0, lower_open=True, upper=0.1, unit="m",
                                     doc="radius of the equal pair reported in the summary")


@dataclass(frozen=True)
class CriticalEnergyField:
    """E_c (J) of (5.8) on radii × radii (m) for the scene's material (symmetric), and of
    each radius against the pipe wall (its own modulus, docs/model.md §9)."""

    radii: np.ndarray
    energy: np.ndarray
    wall: np.ndarray


def _oracle_checks(mat) -> list[Check]:
    """(5.8) against quadrature of (5.3), and the Huber field against its limits."""
    checks = []
    a_star, e_star = 2.5e-5, float(hz.effective_modulus_from_pair(mat))
    zf = float(hz.failure_approach(a_star, e_star, mat.failure_stress))
    work, _ = quad(lambda z: float(hz.contact_force(z, a_star, e_star)), 0.0, zf,
                   epsabs=0.0, epsrel=1e-13)
    er = float(hz.critical_energy_from_effective(a_star, e_star, mat.failure_stress))
    checks.append(Check("(5.8) = ∫0^z_f P dz (quadrature)", abs(work / er - 1), 1e-10))
    p0 = float(hz.peak_pressure(hz.contact_force(zf, a_star, e_star),
                                hz.contact_radius(hz.contact_force(zf, a_star, e_star), a_star, e_star)))
    checks.append(Check("p0(z_f) = σ_f (5.2–5.4, 5.7)", abs(p0 / mat.failure_stress - 1), 1e-12))
    nu = mat.poisson_ratio
    zeta = np.linspace(0.0, 6.0, 61)
    axis_r, axis_z = hz.huber_axis_stress(zeta, 1.0, 1.0, nu)
    full = hz.huber_stress(np.zeros_like(zeta), zeta, 1.0, 1.0, nu)
    checks.append(Check("Huber field = axis limit (Johnson 3.45)",
                        float(max(abs(full.sigma_r - axis_r).max(), abs(full.sigma_z - axis_z).max())),
                        1e-12))
    if abs(nu - 0.3) < 1e-12:
        shear = minimize_scalar(lambda z: -float(hz.huber_stress(0.0, z, 1.0, 1.0, nu).max_shear()),
                                bounds=(0.2, 1.0), method="bounded", options={"xatol": 1e-8})
        # Johnson (1985) quotes 0.31 p0 at 0.48a; docs/model.md §5 quotes the three-digit values (the oracle).
        checks.append(Check(f"max shear {hz.HUBER_MAX_SHEAR_QUOTED:.3f} p0 (Johnson §3.4)",
                            abs(-shear.fun - hz.HUBER_MAX_SHEAR_QUOTED), 5e-4))
        checks.append(Check(f"depth of max shear {hz.HUBER_MAX_SHEAR_DEPTH_QUOTED:.3f}a",
                            abs(shear.x - hz.HUBER_MAX_SHEAR_DEPTH_QUOTED), 5e-4))
    return checks


def run(ctx) -> StageResult:
    mat, o, wall = ctx.params.material, ctx.options, ctx.params.line.wall
    a, b = np.meshgrid(ctx.radii, ctx.radii, indexing="ij")
    energy = hz.critical_energy(a, b, mat)
    with_wall = hz.critical_energy(ctx.radii, np.inf, mat, wall)
    res = StageResult(outputs={"critical_energy": CriticalEnergyField(ctx.radii, energy, with_wall)})
    ref = o.reference_radius
    e_star = float(hz.effective_modulus_from_pair(mat))
    a_star = float(hz.effective_radius(ref, ref))
    zf = float(hz.failure_approach(a_star, e_star, mat.failure_stress))
    q = res.quantities
    q["effective_modulus"] = Quantity(e_star, "Pa", "E* of two particles of the material")
    q["critical_energy_pair"] = Quantity(float(hz.critical_energy(ref, ref, mat)), "J",
                                         f"E_r (5.8), two particles of radius {ref:g} m")
    q["failure_stress"] = Quantity(mat.failure_stress, "Pa", "σ_f of (5.7)–(5.8): the fracture "
                                   "strength, or the contact yield stress where none is given")
    q["critical_energy_wall"] = Quantity(float(hz.critical_energy(ref, np.inf, mat, wall)), "J",
                                         f"E_r (5.8), radius {ref:g} m against the pipe wall")
    q["effective_modulus_wall"] = Quantity(float(hz.effective_modulus_from_pair(mat, wall)), "Pa",
                                           "E* of a particle and the wall (the wall's modulus)")
    q["failure_approach"] = Quantity(zf, "m", "z_f at p0 = σ_f, same pair (5.7)")
    q["contact_radius_ratio"] = Quantity(float(np.sqrt(a_star * zf) / ref), "–",
                                         "a_c/a at p0 = σ_f, same pair (5.4)")
    onset = ("" if mat.failure_stress == mat.contact_yield_stress
             else "; not the breakage onset, which is at σ_f")
    q["yield_velocity_pair"] = Quantity(
        float(hz.yield_velocity(ref, ref, mat)), "m/s",
        "relative speed at which the contact starts to yield: ½m*V² = E_r (5.8) at the contact "
        f"yield stress Y = {mat.contact_yield_stress:.3g} Pa, same pair (5.5){onset}")
    q["johnson_yield_velocity"] = Quantity(
        float(hz.johnson_yield_velocity(e_star, mat.contact_yield_stress, mat.density)), "m/s",
        "yield-onset speed ρV²/Y = 26(Y/E*)⁴ (Johnson 1985)")
    res.checks += _oracle_checks(mat)
    res.tables["critical_energy"] = Table(
        {"radius": ctx.radii, "with_equal": np.diag(energy), "with_wall": with_wall},
        {"radius": "m", "with_equal": "J", "with_wall": "J"},
        "critical energy (5.8) of a particle against an equal one and against the pipe wall")
    return res


def figures(result, ctx):
    """The report's Figure 6 beside the spheres' field, and the critical energy map."""
    return drawn(ctx, {
        "hertz_axis_stress": lambda: _axis_stress_figure(ctx.params.material.poisson_ratio),
        "critical_energy_map": lambda: _energy_map_figure(result.outputs["critical_energy"])})


def _axis_stress_figure(nu):
    from ..plotting.figures import new_figure
    zeta = np.linspace(0.0, 6.0, 301)
    fig, ax = new_figure()
    ax.plot(zeta, hz.cylinder_axis_stress(zeta, 1.0, 1.0), label="two cylinders σ_z/p0 (5.9)")
    axis_r, axis_z = hz.huber_axis_stress(zeta, 1.0, 1.0, nu)
    ax.plot(zeta, axis_z, label="two spheres σ_z/p0 (Huber)")
    ax.plot(zeta, axis_r, "--", label="two spheres σ_r/p0 (Huber)")
    ax.plot(zeta, -0.5 * (axis_r - axis_z), ":", label="two spheres −max shear/p0")
    ax.set_xlabel("depth below the contact z/a_c")
    ax.set_ylabel("stress / p0 (tension positive)")
    ax.set_title(f"report Figure 6 beside the sphere, ν = {nu:g}")
    ax.legend(fontsize=8)
    return FigureSpec("hertz_axis_stress", "Stress below the contact against depth: the "
                      "report's two-cylinder curve (5.9, its Figure 6) beside the Huber field of "
                      "two spheres, which decays much faster.", fig)


def _energy_map_figure(field):
    from ..plotting.figures import micrometres, new_figure
    fig, ax = new_figure(colorbar="each")
    a = micrometres(field.radii)
    mesh = ax.pcolormesh(a, a, np.log10(field.energy), shading="auto")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("radius a (µm)")
    ax.set_ylabel("radius α (µm)")
    fig.colorbar(mesh, ax=ax, label="log10 critical energy E_r (J), (5.8)")
    return FigureSpec("critical_energy_map", "Critical energy (5.8) of a collision between "
                      "radii a and α.", fig)


def validate(options, params, radii):
    """A contact as wide as the particle at failure has no (5.8): refused before any work,
    with the parameters that set it (a modulus in GPa or MPa, most often)."""
    from ..errors import SceneError
    mat, wall = params.material, params.line.wall
    for what, other, against in (("pair", np.max(radii), None), ("wall", np.inf, wall)):
        ratio = float(np.max(hz.failure_contact_ratio(np.min(radii), other, mat, against)))
        if ratio >= 1.0:
            raise SceneError(
                f"parameters.material (σ_f = {mat.failure_stress:g} Pa, E = "
                f"{mat.contact_modulus:g} Pa) and parameters.line.wall (E = "
                f"{wall.young_modulus:g} Pa): the contact radius at failure, {ratio:.3g} × the "
                f"particle radius ({what} contact), would be wider than the particle, and "
                "(5.8) has no meaning; moduli and stresses are in Pa")


STAGES.register("hertz", Stage(
    name="hertz", description="Hertz contact and the critical energy (report §5)",
    figure_names=("hertz_axis_stress", "critical_energy_map"),
    quantities=('effective_modulus', 'critical_energy_pair', 'failure_stress',
                'critical_energy_wall', 'effective_modulus_wall', 'failure_approach',
                'contact_radius_ratio', 'yield_velocity_pair', 'johnson_yield_velocity'),
    reads=("material", "line.wall"),
    run=run, figures=figures, provides=("critical_energy",), options=HertzOptions,
    validate=validate,
    references=("Hertz, J. reine angew. Math. 92 (1882) 156",
                "Huber, Ann. Phys. 14 (1904) 153 (stress field under the Hertz pressure)",
                "Johnson, Contact Mechanics, Cambridge University Press (1985), §3.4, §4.2, §11.3")))
