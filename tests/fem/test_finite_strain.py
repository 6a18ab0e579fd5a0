"""Finite-strain elasticity against exact solutions (docs/model.md §10).

Tolerances: the homogeneous stretches are represented exactly by P1 and P2, so the FE force
matches the closed form to the Newton tolerance (rtol 1e-10 of the reaction; asserted at
1e-8); the inflated thick sphere converges with the mesh (P2 on straight-sided triangles:
the outer stretch at order 2, limited by the chords h²/8, the pressure faster) and its exact
solution is an ODE solved to 1e-12."""

import numpy as np
import pytest
from skfem import asm

from powderbreak.errors import ConvergenceError, ParameterError
from powderbreak.fem import forms
from powderbreak.fem.assembly import stiffness_matrix
from powderbreak.fem.exact import (equibiaxial_stretch, incompressible_neo_hookean_inflation,
                                   inflated_sphere, uniaxial_stretch)
from powderbreak.fem.finite_strain import FiniteStrainBody
from powderbreak.fem.hertz_loading import HertzProblem
from powderbreak.fem.hyperelastic import mooney_rivlin, neo_hookean
from powderbreak.fem.meshes import cylinder_section, refine_uniformly, sphere_section
from powderbreak.fem.newton import Constraints, continuation

MATERIALS = {"neo_hookean": neo_hookean(1.0, 0.3), "mooney_rivlin": mooney_rivlin(1.0, 0.3, 0.4)}


@pytest.fixture(scope="module")
def hollow_section():
    return sphere_section((0.2,), 0.3, "quarter", elements_per_contact=3)


def smooth_displacement(body, amplitude=0.1):
    """A smooth, finite, non-homogeneous displacement of the section (no element inverts)."""
    x, comp = body.reference_positions()
    R, Z = x
    return np.where(comp == 0, amplitude * (R * Z + 0.5 * R), amplitude * (-Z**2 + 0.5 * R**2))


@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_force_and_tangent_are_the_scikit_fem_forms(hollow_section, name):
    """The vectorised assembly equals scikit-fem's own assembly of the forms
    (forms.finite_strain_residual / finite_strain_tangent) to round-off."""
    material = MATERIALS[name]
    body = FiniteStrainBody(hollow_section.mesh, material, 2, "displacement")
    u = smooth_displacement(body)
    K, f = body.linearise(u)
    uh = body.basis.interpolate(u)
    K_forms = asm(forms.finite_strain_tangent(material), body.basis, u=uh)
    f_forms = asm(forms.finite_strain_residual(material), body.basis, u=uh)
    assert abs(K - K_forms).max() <= 1e-13 * abs(K_forms).max()
    assert np.abs(f - f_forms).max() <= 1e-13 * np.abs(f_forms).max()
    assert abs(K - K.T).max() <= 1e-14 * abs(K).max()


@pytest.mark.parametrize("formulation", ["displacement", "mixed"])
@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_force_is_the_energy_gradient_and_the_tangent_its_hessian(hollow_section, name,
                                                                 formulation):
    """Directional derivatives by central differences at two steps: the error falls as h²
    (a factor 100 for h/10), so the kernels are exact derivatives, not approximations."""
    body = FiniteStrainBody(hollow_section.mesh, MATERIALS[name], 2, formulation)
    u = smooth_displacement(body)
    v = smooth_displacement(body, 1.0) * np.cos(3 * body.reference_positions()[0][1])
    K, f = body.linearise(u)
    errors = []
    for h in (1e-3, 1e-4):
        dE = (body.energy(u + h * v) - body.energy(u - h * v)) / (2 * h)
        df = (body.residual(u + h * v) - body.residual(u - h * v)) / (2 * h)
        errors.append((abs(dE - f @ v) / abs(f @ v),
                       np.abs(df - K @ v).max() / np.abs(K @ v).max()))
    (e1, k1), (e2, k2) = errors
    assert e2 < 1e-6 and k2 < 1e-6
    assert e2 < e1 / 50 and k2 < k1 / 50


def test_small_strain_tangent_is_the_linear_stiffness(hollow_section):
    """At u = 0 the tangent is the linear model's stiffness (displacement form) and its
    projected near-incompressible stiffness (mixed form), to round-off, for either material:
    the finite-strain model's small-strain limit is the linear model."""
    for material in MATERIALS.values():
        body = FiniteStrainBody(hollow_section.mesh, material, 2, "displacement")
        K0, f0 = body.linearise(np.zeros(body.n_dofs))
        K_lin = stiffness_matrix(body.basis, material.lame_lambda, material.shear_modulus)
        assert abs(K0 - K_lin).max() <= 1e-14 * abs(K_lin).max()
        assert np.abs(f0).max() == 0.0
    mixed = FiniteStrainBody(hollow_section.mesh, MATERIALS["neo_hookean"], 2, "mixed")
    projected = HertzProblem(hollow_section, 0.3, 2, "compression", formulation="projected")
    K0, _ = mixed.linearise(np.zeros(mixed.n_dofs))
    assert abs(K0 - projected.K).max() <= 1e-14 * abs(projected.K).max()


def _stretch_cylinder(body, kind, sign, target, **options):
    """Solve the homogeneous stretch by the continuation (``options`` passed to it);
    (reaction force, u)."""
    X = body.basis.doflocs
    if kind == "uniaxial":
        moved = body.dofs("top", "u_z")
        fixed = np.unique(np.concatenate([body.dofs("axis", "u_r"), body.dofs("bottom", "u_z"),
                                          moved]))
        direction = X[1]
    else:
        moved = body.dofs("outer", "u_r")
        fixed = np.unique(np.concatenate([body.dofs("axis", "u_r"), body.dofs("bottom", "u_z"),
                                          moved]))
        direction = X[0]
    is_moved = np.isin(fixed, moved)

    def constraints(t):
        return Constraints(fixed, np.where(is_moved, sign * t * direction[fixed], 0.0))
    step, = continuation(body, constraints, [target], rtol=1e-10, **options)
    return float(step.result.force[moved].sum()), step.result.u


@pytest.mark.parametrize("formulation", ["displacement", "mixed"])
@pytest.mark.parametrize("name", sorted(MATERIALS))
@pytest.mark.parametrize("kind", ["uniaxial", "equibiaxial"])
@pytest.mark.parametrize("stretch", [1.4, 0.7])
def test_homogeneous_stretch_of_a_cylinder_is_exact(name, formulation, kind, stretch):
    """A cylinder (R = 1, H = 1) stretched by λ along z (uniaxial) or in r and θ
    (equibiaxial): the force equals the closed form P A₀ (A₀ = π R², or 2π R H for the
    lateral face) and the displacement is the homogeneous one, to the solver tolerance."""
    material = MATERIALS[name]
    body = FiniteStrainBody(cylinder_section(1.0, 1.0, 3), material, 2, formulation)
    sign = 1.0 if stretch > 1 else -1.0
    force, u = _stretch_cylinder(body, kind, sign, abs(stretch - 1.0))
    x, comp = body.reference_positions()
    if kind == "uniaxial":
        other, P, _ = uniaxial_stretch(material, stretch)
        exact_force = np.pi * P
        exact_u = np.where(comp == 0, (other - 1) * x[0], (stretch - 1) * x[1])
    else:
        other, P, _ = equibiaxial_stretch(material, stretch)
        exact_force = 2 * np.pi * P
        exact_u = np.where(comp == 0, (stretch - 1) * x[0], (other - 1) * x[1])
    assert force == pytest.approx(exact_force, rel=1e-8)
    np.testing.assert_allclose(u, exact_u, atol=1e-9)


def test_the_continuation_may_end_on_its_last_allowed_step():
    """A load reached in one step with ``max_steps=1`` is returned (the budget counts the
    steps taken, the last one included), and the same load refused with ``max_steps=0``."""
    body = FiniteStrainBody(cylinder_section(1.0, 1.0, 2), MATERIALS["neo_hookean"], 2,
                            "displacement")
    force, _ = _stretch_cylinder(body, "uniaxial", 1.0, 0.01, max_steps=1)
    assert force == pytest.approx(np.pi * uniaxial_stretch(MATERIALS["neo_hookean"], 1.01)[1],
                                  rel=1e-8)
    with pytest.raises(ConvergenceError, match="more than 0 load steps"):
        _stretch_cylinder(body, "uniaxial", 1.0, 0.01, max_steps=0)


def _inflate(sphere, material, formulation, inner_stretch):
    """Inflate the quarter section's inner surface radially to λ_a: (p from the reactions,
    outer stretch at the equator). The inner surface's z-reactions (off the equator, whose
    nodes carry the support's) sum to p π a² on the upper hemisphere."""
    body = FiniteStrainBody(sphere.mesh, material, 2, formulation)
    X = body.basis.doflocs
    inner_r, inner_z = body.dofs("inner", "u_r"), body.dofs("inner", "u_z")
    equator = body.dofs("equator", "u_z")
    supports = np.concatenate([body.dofs("axis", "u_r"), equator])
    fixed = np.unique(np.concatenate([inner_r, inner_z, supports]))
    inner = np.isin(fixed, np.concatenate([inner_r, inner_z]))
    _, comp = body.reference_positions()
    direction = np.where(comp == 0, X[0], X[1])

    def constraints(t):
        return Constraints(fixed, np.where(inner, t * direction[fixed], 0.0))
    step, = continuation(body, constraints, [inner_stretch - 1.0], rtol=1e-10)
    u, f = step.result.u, step.result.force
    a = sphere.inner_radius * inner_stretch
    pressure = f[np.setdiff1d(inner_z, equator)].sum() / (np.pi * a**2)
    outer_r = body.dofs("outer", "u_r")
    at_equator = outer_r[np.argmin(np.abs(X[1, outer_r]))]
    return pressure, (X[0, at_equator] + u[at_equator]) / 1.0


def test_inflated_thick_sphere_matches_the_exact_solution_and_converges():
    """A thick sphere (A/B = 0.5, ν = 0.3) inflated to λ_a = 1.5 (p ≈ 0.27 E): the outer
    stretch converges at order 2 (measured 2.04, 2.01: the chords), the pressure at order
    ≥ 3 (3.0, 4.0), and on the finest mesh both are within 5e-5 of the ODE's."""
    material = MATERIALS["neo_hookean"]
    exact = inflated_sphere(material, 0.5, 1.0, 1.5)
    base = sphere_section((0.5,), 0.5, "quarter", elements_per_contact=2, max_size=0.25,
                          wall_elements=2)
    errors = []
    for k in range(3):
        p, lb = _inflate(refine_uniformly(base, k) if k else base, material, "displacement", 1.5)
        errors.append((abs(p / exact.pressure - 1), abs(lb / exact.outer_stretch - 1)))
    errors = np.array(errors)
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(rates[:, 1] > 1.8) and np.all(rates[:, 1] < 2.3)
    assert np.all(rates[:, 0] > 2.5)
    assert errors[-1].max() < 5e-5


def test_nearly_incompressible_inflation_matches_the_ogden_integral():
    """At ν = 0.4999 the mixed u–p form inflates the sphere as the incompressible
    neo-Hookean law (Ogden's one-dimensional integral) within 1e-3 (the compressible exact
    solution itself is 3e-5 from it); the displacement form is refused there (it locks)."""
    material = neo_hookean(1.0, 0.4999)
    p_exact, lb_exact = incompressible_neo_hookean_inflation(material.shear_modulus, 0.5, 1.0,
                                                             1.5)
    compressible = inflated_sphere(material, 0.5, 1.0, 1.5)
    assert compressible.pressure == pytest.approx(p_exact, rel=1e-4)
    sphere = refine_uniformly(sphere_section((0.5,), 0.5, "quarter", elements_per_contact=2,
                                             max_size=0.25, wall_elements=2), 1)
    p, lb = _inflate(sphere, material, "mixed", 1.5)
    assert p == pytest.approx(p_exact, rel=1e-3)
    assert lb == pytest.approx(lb_exact, rel=1e-3)
    with pytest.raises(ParameterError, match="locks"):
        FiniteStrainBody(sphere.mesh, material, 2, "displacement")
