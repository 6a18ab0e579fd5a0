r"""The depth check of report §5.2, done for spheres and for hollow particles.

For a solid sphere and hollow spheres of wall t/a, each under the Hertz pressure at several
a_c/t: the depth below the contact at which von Mises, \|σ_z\| and \|σ1\| fall below 10 % and 1 %
of p0, its ratio to t, the largest difference between the hollow and the solid field in the
contact zone, and the largest tension and where it sits. The report's claim — hollow particles
may be treated as solid because the stress field is shallow — holds while the hollow field
differs from the solid one by less than ``tolerance`` p0 in the contact zone.

One mesh and one factorisation per wall serve all its load cases (linear elasticity: the
nondimensional field depends only on ν, t/a and a_c/a).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidityWarning
from .hertz_loading import SUPPORTS, HertzProblem
from .meshes import sphere_section
from .table_axes import SOLID, is_solid
from .stress import MEASURES, Tension, fall_depth, first_crossing, largest_tension, measure

THRESHOLDS = (0.1, 0.01)


@dataclass(frozen=True)
class DepthCase:
    r"""One (wall, load) case; lengths over a, stresses over p0.

    Attributes
    ----------
    wall_thickness : float
        t/a (–); 1 for the solid sphere.
    contact_radius : float
        a_c/a (–).
    depths : dict
        ``depths[measure][threshold]``: depth below the pole (over a) where \|measure\| falls
        below threshold (inf: not within the wall).
    difference : float
        max \|σ_hollow − σ_solid\| in the contact zone (over p0); 0 for the solid sphere itself.
    tension : Tension
        The largest σ1 (over p0) and its place.
    """

    wall_thickness: float
    contact_radius: float
    depths: dict
    difference: float
    tension: Tension

    @property
    def contact_over_thickness(self) -> float:
        return self.contact_radius / self.wall_thickness

    def depth_ratio(self, which="von_mises", threshold=0.01) -> float:
        """depth / t (for the solid sphere: depth / a)."""
        return self.depths[which][threshold] / self.wall_thickness


@dataclass(frozen=True)
class DepthStudy:
    """All cases, and per wall the a_c/t at which the solid-sphere assumption stops holding.

    Attributes
    ----------
    cases : tuple of DepthCase
        Every (wall, load) case, the solid sphere's included.
    tolerance : float
        Largest hollow–solid difference that still counts as "solid" (nondimensional, units of
        p0).
    limits : dict
        t/a → a_c/t (–) where the difference reaches ``tolerance`` (nan: beyond the range).
    n_dofs : dict
        Unknowns of each mesh ("solid" or t/a).
    """

    cases: tuple[DepthCase, ...]
    tolerance: float
    limits: dict = field(default_factory=dict)        # t/a -> a_c/t (nan: beyond the range)
    n_dofs: dict = field(default_factory=dict)

    def walls(self) -> list[float]:
        return sorted({c.wall_thickness for c in self.cases if not is_solid(c.wall_thickness)},
                      reverse=True)

    def for_wall(self, t) -> list[DepthCase]:
        return sorted((c for c in self.cases if c.wall_thickness == t),
                      key=lambda c: c.contact_radius)

    def solid(self, contact_radius) -> DepthCase:
        return next(c for c in self.cases if is_solid(c.wall_thickness)
                    and np.isclose(c.contact_radius, contact_radius, rtol=1e-12))


def _axis_depths(solution, max_depth):
    d = np.linspace(0.0, max_depth, 801)
    s = solution.axis_stress(d)
    return {m: {th: fall_depth(d, measure(s, m), th) for th in THRESHOLDS} for m in MEASURES}


def _zone_points(contact_radius, max_depth, inner):
    """Points of the contact zone r ≤ 2a_c, 0.1a_c ≤ depth ≤ min(2a_c, t). The surface layer
    above 0.1a_c is left out: there the field's steep gradient at the contact edge makes two
    different meshes of the same solid sphere differ by up to 2 % of p0 (1 % below it)."""
    r = np.linspace(0.0, 2.0 * contact_radius, 13)
    d = np.linspace(0.1 * contact_radius, min(2.0 * contact_radius, 0.98 * max_depth), 13)
    R, D = np.meshgrid(r, d)
    Z = np.sqrt(1.0 - R**2) - D
    keep = np.hypot(R, Z) > inner * (1 + 1e-6)
    return R[keep], Z[keep]


def _components(stress):
    return np.stack([stress.sigma_r, stress.sigma_z, stress.sigma_theta, stress.tau_rz])


def limit_from_differences(ratios, differences, tolerance) -> float:
    """First a_c/t where the difference reaches ``tolerance`` (log-linear interpolation);
    nan when it stays below within the range, 0 when it is already above at the smallest.

    Parameters
    ----------
    ratios : array_like
        a_c/t (–) of the cases, ascending.
    differences : array_like
        Largest hollow–solid difference of each (nondimensional, units of p0).
    tolerance : float
        The threshold (nondimensional, units of p0).

    Returns
    -------
    float
        The limiting a_c/t (–); nan or 0 as above.
    """
    limit, k = first_crossing(ratios, differences, tolerance, log_y=False)
    return 0.0 if k == 0 else limit


def run_depth_study(walls=(0.4, 0.2, 0.1, 0.05, 0.02), contact_over_thickness=(0.02, 0.05, 0.1, 0.2),
                    poisson=0.3, *, order=2, support="inertia", tolerance=0.05,
                    progress=lambda it, **kw: it, mesh_options=None) -> DepthStudy:
    """Run the depth check (module docstring). Lengths over a, stresses over p0.

    Parameters
    ----------
    walls : tuple of float, optional
        Wall thicknesses t/a (–) of the hollow spheres.
    contact_over_thickness : tuple of float, optional
        Loads as a_c/t (–); those with a_c/a > 0.3 are left out.
    poisson : float, optional
        Poisson's ratio ν (–).
    order : int, optional
        Element order, 1 or 2.
    support : str, optional
        "inertia" (one contact) or "compression" (two opposite contacts).
    tolerance : float, optional
        Largest hollow–solid difference that counts as "solid" (nondimensional, units of p0).
    progress : callable, optional
        Wraps the iterations (a progress bar).
    mesh_options : dict, optional
        Options of :func:`~powderbreak.fem.meshes.sphere_section`.

    Returns
    -------
    DepthStudy
        The cases and the limit per wall (nondimensional).
    """
    mesh_options = mesh_options or {}
    section = SUPPORTS[support]
    loads = {t: tuple(x * t for x in contact_over_thickness if x * t <= 0.3) for t in walls}
    all_ac = tuple(sorted({ac for v in loads.values() for ac in v}))
    cases, n_dofs = [], {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)   # a_c/a > 0.1 is reported in the table
        solid = HertzProblem(sphere_section(all_ac, SOLID, section, **mesh_options), poisson,
                             order, support)
        n_dofs["solid"] = solid.n_dofs
        solid_solutions = {}
        for ac in progress(all_ac, desc="depth check: solid sphere", unit="load"):
            sol = solid.solve(ac)
            solid_solutions[ac] = sol
            cases.append(DepthCase(SOLID, ac, _axis_depths(sol, min(1.0, 40 * ac)), 0.0,
                                   largest_tension(sol)))
        for t in progress(walls, desc="depth check: hollow spheres", unit="wall"):
            problem = HertzProblem(sphere_section(loads[t], t, section, **mesh_options), poisson,
                                   order, support)
            n_dofs[t] = problem.n_dofs
            for ac in loads[t]:
                sol = problem.solve(ac)
                r, z = _zone_points(ac, t, 1.0 - t)
                diff = np.abs(_components(sol.stress_at(r, z))
                              - _components(solid_solutions[ac].stress_at(r, z))).max()
                cases.append(DepthCase(t, ac, _axis_depths(sol, t * (1 - 1e-6)), float(diff),
                                       largest_tension(sol)))
    study = DepthStudy(tuple(cases), tolerance, n_dofs=n_dofs)
    for t in walls:
        rows = study.for_wall(t)
        study.limits[t] = limit_from_differences([c.contact_over_thickness for c in rows],
                                                 [c.difference for c in rows], tolerance)
    return study


def verdict(study: DepthStudy, real_contact_radius: float | None = None,
            real_wall: float | None = None) -> list[str]:
    """Sentences on the report's claim that hollow particles may be modelled as solid.

    Parameters
    ----------
    study : DepthStudy
        The depth study.
    real_contact_radius : float, optional
        a_c/a (–) of the scene's particles at failure.
    real_wall : float, optional
        t/a (–) of the scene's particles; one of the study's walls.

    Returns
    -------
    list of str
        One sentence per finding.
    """
    out = []
    tol = f"{100 * study.tolerance:g} % of p0"
    for t in study.walls():
        lim = study.limits[t]
        rows = study.for_wall(t)
        deep = [c for c in rows if not np.isfinite(c.depths["von_mises"][0.01])]
        if np.isnan(lim):
            out.append(f"t/a = {t:g}: hollow and solid fields differ by less than {tol} in the "
                       f"contact zone for every a_c/t tested (up to {rows[-1].contact_over_thickness:g}); "
                       "the solid-sphere assumption holds there.")
        elif lim == 0.0:
            out.append(f"t/a = {t:g}: the fields differ by more than {tol} already at "
                       f"a_c/t = {rows[0].contact_over_thickness:g}: the assumption fails.")
        else:
            out.append(f"t/a = {t:g}: the solid-sphere assumption holds (difference < {tol}) up "
                       f"to a_c/t ≈ {lim:.3g} and stops holding beyond it.")
        if deep:
            out.append(f"t/a = {t:g}: the von Mises stress is still above 1 % of p0 at the inner "
                       f"wall from a_c/t = {deep[0].contact_over_thickness:g} on.")
    if real_contact_radius is not None and real_wall is not None:
        actual = real_contact_radius / real_wall
        lim = study.limits.get(real_wall)
        if lim is not None and np.isfinite(lim) and lim > 0:
            out.append(f"The particles of the scene (t/a = {real_wall:g}) at p0 = σ_f have "
                       f"a_c/t ≈ {actual:.2g}, a factor {lim / actual:.3g} inside the safe side: "
                       "for them the report's claim holds.")
        elif lim is not None and np.isnan(lim):
            top = study.for_wall(real_wall)[-1].contact_over_thickness
            out.append(f"The particles of the scene (t/a = {real_wall:g}) at p0 = σ_f have "
                       f"a_c/t ≈ {actual:.2g}, more than a factor {top / actual:.3g} inside the "
                       "safe side: for them the report's claim holds.")
    return out
