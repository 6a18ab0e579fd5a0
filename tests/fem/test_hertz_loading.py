"""The Hertz-pressure model against Huber, Hertz and scaling, and its extreme cases."""


import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from powderbreak import hertz as hz
from powderbreak.errors import ParameterError, ValidityWarning
from powderbreak.fem.hertz_loading import HertzProblem, exact_force, solve_hertz_loading
from powderbreak.fem.meshes import sphere_section
from powderbreak.fem.stress import smooth_peak


def solve(ac, nu=0.3, wall=1.0, support="inertia", order=2, **mesh):
    section = "half" if support == "inertia" else "quarter"
    return HertzProblem(sphere_section((ac,), wall, section, **mesh), nu, order, support).solve(ac)


def max_shear(sol, ac):
    d = np.linspace(0.0, 2 * ac, 801)
    return smooth_peak(d, sol.axis_stress(d).max_shear(), 0.25 * ac)


def huber_max_shear(nu):
    res = minimize_scalar(lambda z: -float(hz.huber_stress(0.0, z, 1, 1, nu).max_shear()),
                          bounds=(0.2, 1.0), method="bounded", options={"xatol": 1e-9})
    return -res.fun, res.x


@pytest.fixture(scope="module")
def small():
    return {ac: solve(ac) for ac in (1e-4, 0.01, 0.05)}


@pytest.mark.stability
@pytest.mark.parametrize("ac", [1e-4, 0.01])
def test_max_shear_against_huber(small, ac):
    value, depth = max_shear(small[ac], ac)
    assert value == pytest.approx(0.310, rel=0.01)
    assert depth / ac == pytest.approx(0.481, rel=0.03)


@pytest.mark.parametrize("ac", [1e-4, 0.01, 0.05])
def test_sigma_z_on_the_axis_against_huber(small, ac):
    z = np.linspace(0.0, 5 * ac, 201)
    _, sz = hz.huber_axis_stress(z, ac, 1.0, 0.3)
    assert np.abs(small[ac].axis_stress(z).sigma_z - sz).max() < 0.02


def test_finite_sphere_effect_at_005(small):
    """At a_c/a = 0.05 the sphere is not a half-space: σ_r on the axis departs from Huber at
    the pole in proportion to a_c/a. The FE max shear still meets 1 % of Huber's, and its depth
    is checked against a converged FE reference (the half-space depth is off by this model
    error, not by the discretisation)."""
    ac = 0.05
    value, depth = max_shear(small[ac], ac)
    assert value == pytest.approx(0.310, rel=0.01)
    ref_value, ref_depth = max_shear(solve(ac, elements_per_contact=16), ac)
    assert depth == pytest.approx(ref_depth, rel=0.03)
    assert value == pytest.approx(ref_value, rel=2e-3)
    # the departure scales with a_c/a (a finite-body effect, first order in a_c/a): the same
    # coefficient at 0.05 and at 0.02, and it is positive
    coefficient = []
    for a in (0.05, 0.02):
        sol = small[a] if a in small else solve(a)
        sr_fe = sol.axis_stress(np.array([0.0])).sigma_r[0]
        sr_h = hz.huber_axis_stress(0.0, a, 1.0, 0.3)[0]
        coefficient.append((sr_h - sr_fe) / a)
    assert coefficient[0] > 0 and coefficient[0] == pytest.approx(coefficient[1], rel=0.15)


def test_max_shear_converges_at_second_order():
    ac = 1e-4
    ref, _ = huber_max_shear(0.3)
    errors = [abs(max_shear(solve(ac, elements_per_contact=n), ac)[0] / ref - 1) for n in (2, 4, 8)]
    rate = np.polyfit(np.log([1.0, 0.5, 0.25]), np.log(errors), 1)[0]
    assert rate > 1.8
    assert errors[-1] < 1e-3


def test_applied_force_is_the_integral_of_the_pressure(small):
    for ac, sol in small.items():
        assert sol.force == pytest.approx(exact_force(ac), rel=1e-4)   # quadrature accuracy


def test_inertia_and_compression_agree_near_a_small_contact(small):
    ac = 1e-4
    other = solve(ac, support="compression")
    z = np.linspace(0, 3 * ac, 31)
    np.testing.assert_allclose(other.axis_stress(z).sigma_z, small[ac].axis_stress(z).sigma_z,
                               atol=2e-3)


def test_si_results_are_independent_of_modulus_and_size():
    a = solve_hertz_loading(5e-5, 5e-7, 5e5, 3e9, 0.3, 5e-5)        # solid: t = a
    b = solve_hertz_loading(1e-3, 1e-5, 1.0, 1e6, 0.3, 1e-3)
    assert a[1]["stress"] == 5e5 and b[1]["length"] == 1e-3
    np.testing.assert_allclose(a[0].nondimensional.nodal_stress, b[0].nondimensional.nodal_stress,
                               atol=1e-12)
    assert a[1]["displacement"] == pytest.approx(5e5 * 5e-5 / 3e9)
    # the SI solution: depths in m, stresses in Pa, force in N, energy in J; the same
    # nondimensional field seen at two sizes and moduli gives stresses in proportion to p0
    depth = np.array([0.0, 2.5e-7, 5e-7])
    np.testing.assert_allclose(a[0].axis_stress(depth).sigma_z / 5e5,
                               b[0].axis_stress(depth * 20).sigma_z / 1.0, atol=1e-10)
    np.testing.assert_allclose(a[0].axis_stress(depth).sigma_z,
                               a[0].nondimensional.axis_stress(depth / 5e-5).sigma_z * 5e5)
    assert a[0].force == pytest.approx(exact_force(5e-7, 5e5), rel=1e-3)         # N, (5.2)
    assert a[0].contact_radius == pytest.approx(5e-7, rel=1e-12)
    assert a[0].energy() == pytest.approx(a[0].nondimensional.energy() * 5e5**2 * 5e-5**3 / 3e9)


def test_load_case_from_the_pair_and_force():
    from powderbreak.fem.hertz_loading import hertz_load_case
    from powderbreak.parameters import Material
    mat = Material(3e9, 0.3, 5e5, 300.0)
    ac, p0 = hertz_load_case(5e-5, 5e-5, 1e-3, mat)
    assert exact_force(ac, p0) == pytest.approx(1e-3, rel=1e-12)     # (5.2) round trip
    sol, scale = solve_hertz_loading(5e-5, ac, p0, mat.young_modulus, mat.poisson_ratio, 5e-5)
    assert sol.force == pytest.approx(1e-3, rel=1e-4)                      # N
    assert sol.nondimensional.force * scale["force"] == sol.force


@pytest.mark.stability
def test_large_contact_is_flagged():
    with pytest.warns(ValidityWarning, match="outside Hertz's small-contact validity"):
        sol = solve(0.3)
    assert np.isfinite(sol.nodal_stress).all()


@pytest.mark.stability
def test_near_incompressible():
    """P1 locks and is refused; P2's displacement formulation is refused above ν = 0.49 (21 %
    error in σ_z at 0.499); by default P2 switches to the projected (P2–P0) formulation above
    ν = 0.45, which does not lock and converges at first order near the contact."""
    with pytest.raises(ParameterError, match="poisson_ratio = 0.49 with element_order = 1"):
        solve(0.01, nu=0.49, order=1)
    sphere = sphere_section((0.01,), 1.0, "half")
    with pytest.raises(ParameterError, match=r"allowed ν ≤ 0.49 for P2"):
        HertzProblem(sphere, 0.499, formulation="displacement")
    with pytest.warns(ValidityWarning, match="elements_per_contact ≥ 16"):
        HertzProblem(sphere, 0.499).solve(0.01)
    z = np.linspace(0.0, 5 * 0.01, 201)
    for nu in (0.49, 0.499):
        sol = solve(0.01, nu=nu, elements_per_contact=16)
        assert sol.problem.formulation == "projected"
        ref, _ = huber_max_shear(nu)
        assert max_shear(sol, 0.01)[0] == pytest.approx(ref, rel=0.01)
        # measured 1.4 % of p0 with a_c/16 elements (2.6 % with a_c/8, 0.8 % with a_c/32)
        assert np.abs(sol.axis_stress(z).sigma_z - hz.huber_axis_stress(z, 0.01, 1.0, nu)[1]).max() < 0.02


def test_projected_formulation_is_exact_for_uniform_pressure():
    sol = HertzProblem(sphere_section((0.05,), 1.0, "quarter"), 0.499, 2, "compression"
                       ).solve_pressure(lambda x: np.ones_like(x[0]))
    np.testing.assert_allclose(sol.nodal_stress[:3], -1.0, atol=1e-8)


@pytest.mark.stability
def test_thin_wall():
    t = 0.02
    shallow = solve(0.05 * t, wall=t)
    solid = solve(0.05 * t)
    z = np.linspace(0, 0.5 * t, 41)
    assert np.abs(shallow.axis_stress(z).von_mises() - solid.axis_stress(z).von_mises()).max() < 0.02
    deep = solve(0.5 * t, wall=t)
    from powderbreak.fem.stress import largest_tension
    tension = largest_tension(deep)
    assert tension.place == "inner wall" and tension.value > 0.5     # shell bending


def test_unresolved_or_mismatched_requests_are_refused():
    sphere = sphere_section((0.05,), 1.0, "half")
    problem = HertzProblem(sphere, 0.3)
    with pytest.raises(ParameterError, match="not resolved by this mesh"):
        problem.solve(1e-3)
    with pytest.raises(ParameterError, match="needs a quarter section"):
        HertzProblem(sphere, 0.3, support="compression")
    with pytest.raises(ParameterError, match="element_order = 3: allowed 1, 2"):
        HertzProblem(sphere, 0.3, order=3)
