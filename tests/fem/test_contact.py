"""Frictionless contact against Hertz, the finite-sphere effect, two spheres, hollow shells.

Tolerances: against Hertz the force carries the finite-sphere effect (+0.38 % at a_c/a = 0.01,
physics, not discretisation); a_c and p0 at the computed force measure the discretisation,
measured at ≤ 6.6e-4 (a_c) and ≤ 1.2e-3 (p0) over load curves with a_c/8 elements."""

import numpy as np
import pytest

from powderbreak import hertz as hz
from powderbreak.errors import ParameterError, ValidityWarning
from powderbreak.fem import contact as fc
from powderbreak.fem.contact import sphere_gap, sphere_on_plane, two_spheres

NU = 0.3
E_PLANE = 1 / (1 - NU**2)        # E* of a sphere (E = 1) on a rigid plane


def hertz_errors(state, a_star=1.0, e_star=E_PLANE):
    """(P error at the approach, a_c and p0 errors at the computed force)."""
    p = float(hz.contact_force(state.approach, a_star, e_star))
    ac = float(hz.contact_radius(state.force, a_star, e_star))
    p0 = float(hz.peak_pressure(state.force, ac))
    return state.force / p - 1, state.contact_radius / ac - 1, state.peak_pressure / p0 - 1


@pytest.fixture(scope="module")
def plane_001():
    return sphere_on_plane((0.01,))


def test_solid_sphere_on_a_plane_against_hertz(plane_001):
    st = plane_001.solve(1e-4)                 # a_c/a = 0.01
    dp, dac, dp0 = hertz_errors(st)
    assert 0.0 < dp < 0.005                    # the finite sphere is stiffer: +0.38 %
    assert abs(dac) < 1e-3 and abs(dp0) < 2e-3
    assert st.method == "edge" and st.iterations < 10


def test_nodal_solution_is_exactly_complementary():
    problem = sphere_on_plane((0.01,), method="nodal")
    st = problem.solve(1e-4)
    lam = st.forces
    gap = problem.h - st.approach + problem.S @ lam
    active = lam > 0
    assert np.all(lam >= 0)
    np.testing.assert_allclose(gap[active], 0.0, atol=1e-13)
    assert np.all(gap[~active] >= -1e-15)


def test_edge_solution_is_complementary_at_the_nodes(plane_001):
    """The disc solution: no tension on the disc, no overlap at the nodes outside it, and a
    square-root edge (p² linear in r² near r = a_c)."""
    st = plane_001.solve(1e-4)
    gap = plane_001.h - st.approach + plane_001.S1 @ st.forces
    outside = plane_001.r > st.contact_radius
    assert np.all(st.pressure >= 0) and st.pressure[-1] == pytest.approx(0.0, abs=1e-15)
    assert np.all(gap[outside] > 0)
    r, p = st.radii[-4:-1], st.pressure[-4:-1]
    slope = np.diff(p**2) / np.diff(r**2)
    assert slope[0] == pytest.approx(slope[1], rel=0.05)


def test_edge_radius_is_found_once_per_disc_to_its_round_off(plane_001, monkeypatch):
    """Each disc solved once (the bracket's ends are not solved again for brentq, nor the
    root after it), and at most 12 per load step: the root is asked to 1e-9 of a_c, just
    above the flat-punch term's round-off, where tighter only bisected noise (27 solves at
    1e-10). The coefficient left at the root is round-off against the next one."""
    seen = []
    solve_disc = fc.ContactProblem._disc

    def counted(self, a, z):
        seen.append(a)
        return solve_disc(self, a, z)
    monkeypatch.setattr(fc.ContactProblem, "_disc", counted)
    for z in (0.6e-4, 1e-4, 1.3e-4):
        seen.clear()
        st = plane_001.solve(z)
        assert len(seen) == len(set(seen)) and len(seen) <= 12, seen
        c = solve_disc(plane_001, st.contact_radius, z)[0]
        assert abs(c[0]) < 1e-7 * abs(c[1])


@pytest.mark.parametrize("z", [1e-8, 1e-7, 3e-7])
def test_a_contact_of_a_node_or_two_falls_back_with_a_warning(plane_001, z):
    """Far below the mesh's design radius the contact covers the pole node or two: the disc
    search never solves a disc of radius 0 (singular), and the node-wise solution is
    returned with a warning."""
    with pytest.warns(ValidityWarning, match="node-wise"):
        st = plane_001.solve(z)
    assert st.method == "nodal" and st.force > 0


def load_curve_errors(n, ac=0.01, points=19):
    """Worst |a_c| and |p0| errors against Hertz at the computed force over approaches whose
    contact radius runs from 0.6 to 1.0 of the design radius, on one mesh."""
    problem = sphere_on_plane((ac,), elements_per_contact=n, candidate_factor=1.8)
    errors = [hertz_errors(problem.solve(a**2))[1:] for a in np.linspace(0.6, 1.0, points) * ac]
    return np.abs(errors).max(axis=0)


def test_contact_radius_is_sub_element_accurate_over_a_load_curve():
    """The issue's target is 0.3 % with a_c/8 elements wherever the edge falls; measured
    6.6e-4 (the node-wise edge erred by 3.4 %)."""
    worst = {n: load_curve_errors(n) for n in (4.0, 8.0, 16.0)}
    assert worst[8.0][0] < 1e-3 and worst[8.0][1] < 2e-3
    assert worst[16.0][0] < worst[8.0][0] < worst[4.0][0]
    assert worst[16.0][1] < worst[8.0][1] < worst[4.0][1]


def test_two_pressure_terms_resolve_a_thin_shell():
    """A thin shell at a_c/t ≈ 0.46 presses a flatter-than-Hertz profile: with the second
    term p0 on a_c/8 elements is within 0.05 % of a_c/32 elements (measured 0.01 %), while a
    Hertz-shaped pressure alone is 0.3 % off."""
    z = 1e-3
    coarse = sphere_on_plane((0.0157,), 0.02, candidate_factor=1.3)
    fine = sphere_on_plane((0.0157,), 0.02, candidate_factor=1.3, elements_per_contact=32)
    p_fine = fine.solve(z).peak_pressure
    assert coarse.solve(z).peak_pressure == pytest.approx(p_fine, rel=5e-4)
    fine.pressure_terms = 1
    assert abs(fine.solve(z).peak_pressure / p_fine - 1) > 2e-3


def test_a_contact_that_is_not_a_disc_falls_back_with_a_warning(plane_001, monkeypatch):
    original = fc.ContactProblem._disc

    def tensile_edge(self, a, z):
        c, B1, B2, area = original(self, a, z)
        c = c.copy()
        c[2] = -3 * abs(c[1])               # a pressure that turns negative inside the disc
        return c, B1, B2, area

    st = plane_001.solve(1e-4)
    monkeypatch.setattr(fc.ContactProblem, "_disc", tensile_edge)
    with pytest.warns(ValidityWarning, match="not a disc"):
        fallback = plane_001.solve(1e-4)
    assert fallback.method == "nodal"
    assert fallback.force == pytest.approx(st.force, rel=0.01)


def test_finite_sphere_effect_grows_smoothly():
    """A finite sphere is stiffer than Hertz's half-space, more so the larger a_c/a: the
    excess grows monotonically, vanishes as a_c/a → 0 (below 0.5 % at 0.01), and is the
    body's, not the mesh's — the same with twice the elements per a_c (to 1e-3)."""
    excess = []
    for ac in (0.01, 0.02, 0.05, 0.1):
        excess.append(hertz_errors(sphere_on_plane((ac,)).solve(ac**2))[0])
    assert np.all(np.diff(excess) > 0) and 0 < excess[0] < 5e-3
    for ac, e in ((0.05, excess[2]), (0.1, excess[3])):
        fine = hertz_errors(sphere_on_plane((ac,), elements_per_contact=16).solve(ac**2))[0]
        assert e == pytest.approx(fine, abs=1e-3)


def test_two_equal_spheres_are_a_sphere_on_a_plane(plane_001):
    st2 = two_spheres((0.01,), 1.0, 1.0).solve(2e-4)         # mutual approach 2z
    st1 = plane_001.solve(1e-4)
    assert st2.force == pytest.approx(st1.force, rel=1e-3)
    assert st2.contact_radius == pytest.approx(st1.contact_radius, rel=1e-3)


@pytest.mark.parametrize("alpha, e_ratio", [(2.0, 3.0), (0.5, 0.2)])
def test_two_unequal_spheres_follow_hertz(alpha, e_ratio):
    ac = 0.01
    a_star = 1 / (1 + 1 / alpha)
    e_star = 1 / (1 / E_PLANE + (1 - NU**2) / e_ratio)
    st = two_spheres((ac,), alpha, e_ratio).solve(ac**2 / a_star)
    dp, dac, dp0 = hertz_errors(st, a_star, e_star)
    assert abs(dp) < 0.01 and abs(dac) < 0.01 and abs(dp0) < 0.02


def test_hollow_spheres_are_softer():
    z = 2.5e-3
    ratios = [sphere_on_plane((0.035, 0.05), t).solve(z).force / float(hz.contact_force(z, 1, E_PLANE))
              for t in (1.0, 0.4, 0.2)]
    assert ratios[0] > ratios[1] > ratios[2]
    # the softening is the shell's, not the mesh's: the same with twice the elements per a_c
    fine = sphere_on_plane((0.035, 0.05), 0.4, elements_per_contact=16).solve(z).force
    assert ratios[1] == pytest.approx(fine / float(hz.contact_force(z, 1, E_PLANE)), abs=2e-3)


def test_thinnest_wall_against_reissner():
    """Reissner's point-load stiffness P/w = 4Et²/(a√(3(1 − ν²))) of a thin shell; the FE
    approach adds the local Hertzian indentation in series, so the FE stiffness is lower,
    about half at a_c ≪ t (measured 0.51 at z = 1e-6 a, 0.64 at 4e-6 a)."""
    t = 0.02
    problem = sphere_on_plane((0.002, 0.004), t)
    reissner = 4 * t**2 / np.sqrt(3 * (1 - NU**2))
    ratio = [problem.solve(z).force / z / reissner for z in (1e-6, 4e-6)]
    assert 0.4 < ratio[0] < ratio[1] < 1.0


def test_surface_trace_is_exact_for_quadratics_along_the_boundary(plane_001):
    """P2 traces along each straight facet reproduce any quadratic in the facet coordinate
    (here in r, on each facet) to round-off; the sphere's gap is r²/(2R) for r ≪ R."""
    surface = plane_001.surface1
    f = lambda r: 3.0 - 2.0 * r + 5.0 * r**2
    r = np.linspace(0, surface.ends[-1], 57)
    np.testing.assert_allclose(surface.matrix(r) @ f(surface.radii), f(r), rtol=1e-12)
    assert sphere_gap(1e-3, 2.0) == pytest.approx(1e-6 / 4, rel=1e-6)


def test_contact_leaving_the_candidate_zone_is_refused(plane_001):
    with pytest.raises(ParameterError, match="edge of the candidate zone"):
        plane_001.solve(0.05**2)


@pytest.mark.parametrize("wall", [1.0, 0.4, 0.05])
def test_contact_loads_are_never_negative(wall):
    """Wherever the edge falls in its facet (26 edge positions over two facets), no surface
    load is negative, beyond the edge or inside it: the consistent P2 load of a pressure
    ending in a facet's first half pulls on the free vertex beyond the edge (−3.5 % of the
    largest load on the solid sphere, −3.1 % at t/a = 0.4, before), so the facet holding the
    edge distributes its pressure with non-negative weights. The total force is still the
    pressure's integral (the weights sum to one), to round-off."""
    problem = sphere_on_plane((0.05,), wall)
    squeeze = 1.0 if wall == 1.0 else 0.8
    for ac in np.linspace(0.035, 0.06, 26):
        st = problem.solve(squeeze * ac**2)
        assert st.method == "edge"
        assert st.forces.min() >= 0.0
        assert st.forces.sum() == pytest.approx(st.force, rel=1e-12)


def test_the_facet_holding_the_edge_keeps_force_and_first_moment():
    """The non-negative weights on the edge facet reproduce constants and linear functions
    (force and first moment unchanged) and differ from the Lagrange ones only on the facet's
    quadratic part."""
    t = np.linspace(0, 1, 41)
    lag, hat = fc.facet_shape(t, True), fc.facet_shape(t, True, nonnegative=True)
    assert hat.min() >= 0.0
    nodes_t = np.array([0.0, 1.0, 0.5])
    for f in (np.ones_like(t), t):
        values = np.interp(nodes_t, t, f)
        np.testing.assert_allclose(hat @ values, f, atol=1e-15)
        np.testing.assert_allclose(lag @ values, f, atol=1e-15)
