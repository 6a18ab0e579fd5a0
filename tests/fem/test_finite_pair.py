"""Two coaxial spheres in contact at finite strain (docs/model.md §10, fem.finite_pair).

Oracles: the equal pair is the sphere against its plane of symmetry (the tracing meets body
2's nodes, and the two solves are one, to Newton's tolerance); mirrored pairs (α/a = 2 and
1/2 are one pair a length scale apart, with the particle and partner swapped) agree; the
small-strain limit is the linear two-sphere contact (the difference is finite-strain
physics, proportional to a_c); the energy balance dΠ/dz = F (central differences,
truncation 1e-7; the pairing is not variational, its defect grows as the surfaces' slope
squared, measured)."""

import warnings

import numpy as np
import pytest

from powderbreak.errors import ParameterError, ValidityWarning
from powderbreak.fem.contact import two_spheres
from powderbreak.fem.finite_contact import sphere_against_plane
from powderbreak.fem.finite_pair import two_spheres_finite

NU = 0.3


def _at(path, z):
    return next(lv for lv in path.levels if abs(lv.approach - z) <= 1e-12 * z)


def test_an_equal_pair_is_a_sphere_against_its_plane_of_symmetry():
    """α/a = 1: at a mutual approach z the pair's edge-resolved force, a_c and p0 are the
    plane contact's at z/2 and its energy twice the plane's, and so are the node-wise force
    and energy, to Newton's tolerance (measured ≤ 1e-11; asserted 1e-8)."""
    radii = (0.05, 0.15)
    pair = two_spheres_finite(radii, 1.0, elements_per_contact=6).solve([0.004, 0.02],
                                                                        fields=False)
    plane = sphere_against_plane(radii, 1.0, NU, elements_per_contact=6).solve(
        [0.002, 0.01], fields=False)
    for z in (0.004, 0.02):
        a, b = _at(pair, z), _at(plane, z / 2)
        assert a.method == b.method == "edge"
        for name in ("force", "contact_radius", "peak_pressure", "nodal_force"):
            assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-8), name
        for name in ("energy", "nodal_energy"):
            assert getattr(a, name) == pytest.approx(2 * getattr(b, name), rel=1e-8), name
        assert a.lag < 1e-12


def test_an_equal_pair_of_shells_turns_inward_where_the_plane_contact_does():
    """Two shells of t/a = 0.05: the pair's contact becomes a ring at twice the plane
    contact's approach, the onsets each bisected to 1/64 of their own steps: within 2 %
    (measured 0.5 %), and so the energy there (measured 0.9 %)."""
    radii = (0.05, 0.15, 0.35)
    with pytest.warns(ValidityWarning, match="ring"):
        pair = two_spheres_finite(radii, 1.0, walls=(0.05, 0.05), elements_per_contact=4
                                  ).solve(np.geomspace(4e-3, 0.4, 5), fields=False, until="ring")
    with pytest.warns(ValidityWarning, match="ring"):
        plane = sphere_against_plane(radii, 0.05, NU, elements_per_contact=4).solve(
            np.geomspace(2e-3, 0.2, 5), fields=False, until="ring")
    assert "ring" in pair.stopped and pair.levels[-1].ring
    assert pair.levels[-1].approach / (2 * plane.levels[-1].approach) == pytest.approx(1, abs=0.02)
    assert pair.levels[-1].energy / (2 * plane.levels[-1].nodal_energy) == pytest.approx(1, abs=0.02)


def test_small_strain_limit_is_the_linear_two_sphere_contact():
    """Unequal solid spheres (α/a = 2; α/a = 1/2 is the same pair, test above) at
    a_c/a ≈ 0.015–0.1: the force differs from the linear two-sphere contact's by c a_c/a,
    c = −0.12, −0.08, −0.08 measured (−0.19 … −0.15 for α/a = 1/2; the equal pair's −0.11
    lies between: the nonlinear terms scale with a_c over the smaller radius), asserted in
    [−0.25, −0.04]; at a_c/a = 0.015 within 0.5 %."""
    alpha = 2.0
    radii = (0.015, 0.04, 0.1)
    reduced = alpha / (1 + alpha)
    z = np.array(radii) ** 2 / reduced
    path = two_spheres_finite(radii, alpha, elements_per_contact=6).solve(z, fields=False)
    linear = two_spheres(radii, alpha)
    rel = []
    for x in z:
        lv, s = _at(path, x), linear.solve(x)
        rel.append((lv.force / s.force - 1, s.contact_radius))
    rel = np.array(rel)
    c = rel[:, 0] / rel[:, 1]
    assert np.all((c > -0.25) & (c < -0.04)), c
    assert abs(rel[0, 0]) < 5e-3


def test_mirrored_pairs_are_one_pair():
    """α/a = 2 at approach z and α/a = 1/2 at 2z are the same pair of solids a factor of two
    apart, with the particle and partner swapped: force × 4, energy × 8, a_c × 2 and p0
    alike, up to a_c/α = 0.5 of the smaller sphere (each edge-resolved on its own particle's
    surface); measured within 5e-4 (force), 7e-4 (energy), 0.5 % (p0), 0.3 % (a_c); asserted
    1e-3, 1e-3, 1 %, 1 % (a pairing fixed in the reference configuration is 5 % apart in p0
    there)."""
    radii = (0.01, 0.05, 0.15, 0.3)
    z = np.array([0.005, 0.02, 0.06, 0.12])
    big = two_spheres_finite(radii, 0.5, candidate_factor=1.4, elements_per_contact=6
                             ).solve(z, fields=False)
    small = two_spheres_finite(tuple(2 * r for r in radii if 2 * r <= 0.5), 2.0,
                               candidate_factor=3, elements_per_contact=6
                               ).solve(2 * z, fields=False)
    for i, j in zip(big.targets, small.targets):
        a, b = big.levels[i], small.levels[j]
        assert b.force / (4 * a.force) == pytest.approx(1, abs=1e-3)
        assert b.energy / (8 * a.energy) == pytest.approx(1, abs=1e-3)
        assert b.peak_pressure / a.peak_pressure == pytest.approx(1, abs=1e-2)
        assert b.contact_radius / (2 * a.contact_radius) == pytest.approx(1, abs=1e-2)
        assert max(a.lag, b.lag) < 1e-5


def test_energy_balance_holds_for_an_unequal_pair_of_shells():
    """dΠ/dz = F along the path of two shells (t/a = 0.3, α/a = 2) pressed to a_c/a ≈ 0.25:
    central differences z(1 ± 1e-3) at four levels: measured 3e-8, 8e-5, 4e-4, 8e-4 at
    a_c/a = 0.04, 0.08, 0.14, 0.25 (the vertical pairing's defect, the slope squared),
    asserted 1e-6 at the first and 2e-3 at all; body 1's fields recovered (tension and von
    Mises rising)."""
    pair = two_spheres_finite((0.05, 0.15, 0.35), 2.0, walls=(0.3, 0.3), elements_per_contact=4)
    centres, eps = np.geomspace(3e-3, 0.15, 4), 1e-3
    z = np.sort(np.concatenate([centres * (1 - eps), centres, centres * (1 + eps)]))
    path = pair.solve(z)
    levels = [path.levels[i] for i in path.targets]
    defect = []
    for k in range(1, len(levels), 3):
        lo, mid, hi = levels[k - 1], levels[k], levels[k + 1]
        defect.append((hi.nodal_energy - lo.nodal_energy) / (hi.approach - lo.approach)
                      / mid.nodal_force - 1)
    assert abs(defect[0]) < 1e-6 and max(map(abs, defect)) < 2e-3
    mids = levels[1::3]
    assert np.all(np.diff([lv.tension for lv in mids]) > 0)
    assert np.all(np.diff([lv.von_mises for lv in mids]) > 0)
    assert mids[-1].contact_radius > 0.2


def test_bad_input_is_refused_with_its_name():
    with pytest.raises(ParameterError, match="radius_ratio"):
        two_spheres_finite((0.05,), 0.0)
    with pytest.raises(ParameterError, match="modulus_ratio"):
        two_spheres_finite((0.05,), 1.0, modulus_ratio=-1.0)
    pair = two_spheres_finite((0.05,), 1.0, elements_per_contact=4)
    with pytest.raises(ParameterError, match="approaches"):
        pair.solve([0.01, 0.005])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ParameterError, match="until"):
            pair.solve([0.01], until="never")


def test_a_contact_beyond_the_candidate_zone_ends_the_path_or_is_refused():
    """A contact that grows past the candidate zone (r/a = 0.08 here) is never cut off
    silently: with ``partial`` the path ends at the last level inside it and says so,
    without it the solve is refused with the zone named."""
    pair = two_spheres_finite((0.05,), 1.0, candidate_factor=1.6, elements_per_contact=4)
    assert pair.candidate_radius == pytest.approx(0.08)
    z = np.geomspace(1e-3, 0.03, 4)
    path = pair.solve(z, fields=False, partial=True)
    assert "candidate zone" in path.stopped and path.levels[-1].approach < z[-1]
    assert path.levels[-1].contact_radius < pair.candidate_radius
    with pytest.raises(ParameterError, match="candidate zone's edge r/a = 0.08"):
        pair.solve(z, fields=False)
