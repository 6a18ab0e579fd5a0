"""Frictionless contact against Hertz, the finite-sphere effect, two spheres, hollow shells."""

import numpy as np
import pytest

from powderbreak import hertz as hz
from powderbreak.errors import ParameterError
from powderbreak.fem.contact import contact_edge, peak_from_profile, sphere_on_plane, two_spheres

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
    assert abs(dp) < 0.01 and abs(dac) < 0.01 and abs(dp0) < 0.02
    assert st.iterations < 10


def test_exact_complementarity(plane_001):
    st = plane_001.solve(1e-4)
    lam = st.forces
    gap = plane_001.h - st.approach + plane_001.S @ lam
    active = lam > 0
    assert np.all(lam >= 0)
    np.testing.assert_allclose(gap[active], 0.0, atol=1e-13)
    assert np.all(gap[~active] >= -1e-15)


def test_contact_radius_and_peak_converge_under_refinement():
    errors = []
    for n in (2.0, 4.0, 8.0):
        st = sphere_on_plane((0.01,), elements_per_contact=n).solve(1e-4)
        errors.append(np.abs(hertz_errors(st)[1:]))
    errors = np.array(errors)
    assert np.all(errors[-1] < errors[0])
    assert errors[-1].max() < 2e-3


def test_finite_sphere_effect_grows_smoothly():
    excess = []
    for ac in (0.01, 0.02, 0.05, 0.1):
        excess.append(hertz_errors(sphere_on_plane((ac,)).solve(ac**2))[0])
    assert np.all(np.diff(excess) > 0)
    assert excess[2] == pytest.approx(0.025, abs=0.004)     # prototype: +2.5 % at 0.05
    assert excess[3] == pytest.approx(0.056, abs=0.006)     # prototype: +5.6 % at 0.1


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
              for t in (None, 0.4, 0.2)]
    assert ratios[0] > ratios[1] > ratios[2]
    assert ratios[1] == pytest.approx(0.89, abs=0.02)          # prototype: 0.89 at t/a = 0.4


def test_thinnest_wall_against_reissner():
    """Reissner's point-load stiffness P/w = 4Et²/(a√(3(1 − ν²))) of a thin shell; the FE
    approach adds the local Hertzian indentation in series, so the FE stiffness is lower,
    about half at a_c ≪ t (measured 0.51 at z = 1e-6 a, 0.64 at 4e-6 a)."""
    t = 0.02
    problem = sphere_on_plane((0.002, 0.004), t)
    reissner = 4 * t**2 / np.sqrt(3 * (1 - NU**2))
    ratio = [problem.solve(z).force / z / reissner for z in (1e-6, 4e-6)]
    assert 0.4 < ratio[0] < ratio[1] < 1.0


def test_pressure_recovery_helpers():
    r = np.linspace(0, 1.2, 25)
    p = np.sqrt(np.clip(1 - r**2, 0, None))
    assert contact_edge(r, p) == pytest.approx(1.0, abs=1e-12)    # exact for Hertz's profile
    assert peak_from_profile(r, 2 * p) == pytest.approx(2.0, rel=2e-3)


def test_contact_leaving_the_candidate_zone_is_refused(plane_001):
    with pytest.raises(ParameterError, match="edge of the candidate zone"):
        plane_001.solve(0.05**2)
