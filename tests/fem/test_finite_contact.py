"""Finite-strain contact of a sphere with a rigid plane (docs/model.md §10).

Tolerances are measured and stated in each test: the small-strain limit against the linear
edge-resolved contact on the same mesh (the difference is physics, proportional to a_c/a,
with the constants below ± 20 %); the energy balance to the truncation of a central
difference (ε² = 1e-8) and Newton's tolerance; Tatara's finite-sphere law within 2.5 % (it is
a linear-elastic law with the opposite contact's Boussinesq displacement; it states no error
bound, and the neo-Hookean sphere is 1–2 % softer over 1–30 % compression, measured)."""

import warnings

import numpy as np
import pytest

from powderbreak import hertz as hz
from powderbreak.errors import ValidityWarning
from powderbreak.fem.compression import hertz_compression_force, tatara_compression_force
from powderbreak.fem.contact import ContactBody, ContactProblem
from powderbreak.fem.finite_contact import sphere_against_plane

NU = 0.3


@pytest.fixture(scope="module")
def small_strain():
    """A solid sphere pressed to a_c/a ≈ 0.014 … 0.11, with the linear contact on its mesh."""
    problem = sphere_against_plane((0.015, 0.04, 0.1), 1.0, NU)
    path = problem.solve(np.geomspace(2e-4, 0.012, 6))
    linear = ContactProblem(ContactBody(problem.sphere, 1.0, 1.0, NU, 2), candidate_radius=0.2)
    return problem, path, [linear.solve(path.levels[i].approach) for i in path.targets]


def test_small_strain_limit_is_the_linear_contact(small_strain):
    """The finite-strain force, contact radius and peak pressure at a given approach differ
    from the linear model's by c (a_c/a): the strains of a Hertz contact are of order a_c/a,
    and so are the first nonlinear corrections (material and geometric), which makes the
    difference vanish as (δ/a)^{1/2} with the approach δ. Measured for ν = 0.3 over
    a_c/a = 0.014–0.11: c = −0.11 (force), −0.11 (a_c), +0.15 (p0), each within ± 0.02; the
    force's log–log slope against a_c is 0.97."""
    _, path, linear = small_strain
    levels = [path.levels[i] for i in path.targets]
    ac = np.array([s.contact_radius for s in linear])
    rel = np.array([[lv.force / s.force - 1, lv.contact_radius / s.contact_radius - 1,
                     lv.peak_pressure / s.peak_pressure - 1] for lv, s in zip(levels, linear)])
    c = rel / ac[:, None]
    assert np.all(c[:, 0] > -0.14) and np.all(c[:, 0] < -0.08)
    assert np.all(c[:, 1] > -0.16) and np.all(c[:, 1] < -0.06)
    assert np.all(c[:, 2] > 0.11) and np.all(c[:, 2] < 0.19)
    slope = np.polyfit(np.log(ac), np.log(np.abs(rel[:, 0])), 1)[0]
    assert 0.85 < slope < 1.15
    assert all(lv.method == "edge" for lv in levels)


def test_small_strain_limit_is_hertz(small_strain):
    """At a_c/a = 0.014 the finite-strain contact is Hertz's within the finite sphere's
    +0.5 % and the nonlinear −0.2 %: force, a_c and p0 at the computed force within 1 %."""
    _, path, _ = small_strain
    lv = path.levels[path.targets[0]]
    e_star = 1 / (1 - NU**2)
    ac = float(hz.contact_radius(lv.force, 1.0, e_star))
    assert lv.force == pytest.approx(float(hz.contact_force(lv.approach, 1.0, e_star)), rel=0.01)
    assert lv.contact_radius == pytest.approx(ac, rel=0.01)
    assert lv.peak_pressure == pytest.approx(float(hz.peak_pressure(lv.force, ac)), rel=0.01)


def test_energy_balance_holds_on_every_level():
    """dΠ/dz_p = F: the stored energy's derivative along the equilibrium path is the plane's
    force, checked by central differences (z(1 ± 1e-4), truncation 1e-8) at six levels of a
    hollow sphere (t/a = 0.3) pressed to z_p/a = 0.12 (a strain of 24 %); measured ≤ 4e-8.
    The node-wise levels are the exact equilibria; the edge-resolved step keeps their energy
    to 6e-4."""
    problem = sphere_against_plane((0.05, 0.15, 0.35), 0.3, NU, elements_per_contact=4)
    centres = np.geomspace(2e-3, 0.12, 6)
    eps = 1e-4
    z = np.sort(np.concatenate([centres * (1 - eps), centres, centres * (1 + eps)]))
    path = problem.solve(z, fields=False)
    levels = [path.levels[i] for i in path.targets]
    for k in range(1, len(levels), 3):
        lo, mid, hi = levels[k - 1], levels[k], levels[k + 1]
        slope = (hi.nodal_energy - lo.nodal_energy) / (hi.approach - lo.approach)
        assert slope == pytest.approx(mid.nodal_force, rel=2e-7)
        assert mid.energy == pytest.approx(mid.nodal_energy, rel=1e-3)


def test_solid_sphere_between_platens_follows_tatara_not_hertz():
    """Platen compression to 30 % of the diameter (z_p = δ/2 up to 0.15a): the force is
    within 2.5 % of Tatara's finite-sphere law (measured 1.0–2.0 % below it, the same on
    a_c/4 and a_c/8 elements), while it leaves Hertz by 12 % at δ/a = 0.1 and 26 % at 0.3
    (a finite sphere is stiffer); the contact radius grows past Hertz's √z too."""
    problem = sphere_against_plane((0.06, 0.15, 0.4), 1.0, NU, elements_per_contact=4)
    path = problem.solve(np.array([0.005, 0.02, 0.05, 0.1, 0.15]), fields=False)
    levels = [path.levels[i] for i in path.targets]
    for lv in levels:
        d = 2 * lv.approach
        assert lv.force == pytest.approx(tatara_compression_force(d, 1.0, 1.0, NU), rel=0.025)
    over_hertz = [lv.force / hertz_compression_force(2 * lv.approach, 1.0, 1.0, NU) - 1
                  for lv in levels]
    assert np.all(np.diff(over_hertz) > 0)
    assert 0.09 < over_hertz[2] < 0.15 and over_hertz[-1] > 0.2
    assert levels[-1].contact_radius > 1.03 * np.sqrt(levels[-1].approach)


def test_contact_converges_with_the_mesh():
    """Uniform refinement (every element split in four, 1.1k → 4.2k → 16k unknowns) at 4 % and
    16 % strain: the force and the stored energy converge at order ≈ 2 (measured 1.8 and 2.3;
    1.8 and 1.75: the chords of the curved surface, h²/8, and the contact edge inside an
    element limit them), asserted > 1.5 from successive differences; the contact radius and
    peak pressure change by < 1e-3 on the last refinement (measured 5e-4 and 8e-4)."""
    from powderbreak.fem.finite_contact import PlaneContact
    from powderbreak.fem.hyperelastic import neo_hookean
    from powderbreak.fem.meshes import refine_uniformly, sphere_section
    base = sphere_section((0.1, 0.3), 1.0, "quarter", elements_per_contact=2, max_size=0.2)
    values = []
    for k in range(3):
        problem = PlaneContact(refine_uniformly(base, k) if k else base, neo_hookean(1.0, NU))
        path = problem.solve(np.array([0.02, 0.08]), fields=False)
        values.append([[path.levels[i].force, path.levels[i].energy,
                        path.levels[i].contact_radius, path.levels[i].peak_pressure]
                       for i in path.targets])
    v = np.array(values)
    first, last = np.abs(v[0] - v[1]), np.abs(v[1] - v[2])
    rates = np.log2(first / last)
    assert np.all(rates[:, :2] > 1.5)
    assert np.all(last[:, 2:] / v[2][:, 2:] < 1e-3)


def test_a_thin_shell_turns_inward_into_a_ring_with_a_warning():
    """A shell of t/a = 0.05 pressed to z_p = 0.06a flattens, then turns inward: the contact
    becomes a ring and the peak pressure falls while the force still rises; the model says
    so (a real shell may buckle out of symmetry first)."""
    problem = sphere_against_plane((0.05, 0.15, 0.35), 0.05, NU, elements_per_contact=4)
    with pytest.warns(ValidityWarning, match="ring"):
        path = problem.solve(np.geomspace(2e-3, 0.06, 5), fields=False)
    force = path.array("force")
    assert np.all(np.diff(force) > 0)
    assert path.levels[-1].ring and not path.levels[0].ring
    assert path.levels[-1].peak_pressure < max(lv.peak_pressure for lv in path.levels)


def test_the_mixed_form_presses_a_nearly_incompressible_sphere():
    """ν = 0.49 takes the mixed u–p form by default; the force at 2 % strain follows Hertz
    with E* = E/(1 − ν²) within its finite-size and nonlinear excess (measured +3.1 %;
    asserted 2–8 %)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        problem = sphere_against_plane((0.1,), 1.0, 0.49, elements_per_contact=4)
    assert problem.body.formulation == "mixed"
    path = problem.solve([0.01], fields=False)
    lv = path.levels[path.targets[0]]
    hertz = float(hz.contact_force(0.01, 1.0, 1 / (1 - 0.49**2)))
    assert 0.02 < lv.force / hertz - 1 < 0.08


@pytest.mark.parametrize("t", [0.02, 0.01])
def test_the_thin_shell_limit_of_the_tension_is_the_shell_bending_stress(t):
    """A thin shell (t/a = 0.02, 0.01) pressed to w = 0.02–0.1 t: its largest principal
    tension is at the inner wall under the load (within 1 % at its apex), and is the
    bending stress of Reissner's
    shallow shell under a load spread over the contact (fem.exact.shell_bending_stress:
    plate on an elastic foundation, Westergaard's equivalent radius) less the membrane
    compression that theory neglects, of relative order t/l (0.18–0.26 here): measured
    0.91–0.94 of it, asserted within [0.85, 1]."""
    from powderbreak.fem.exact import shell_bending_stress
    for w in (0.02 * t, 0.05 * t, 0.1 * t):
        problem = sphere_against_plane((0.3 * np.sqrt(w), 3 * np.sqrt(w)), t, NU,
                                       elements_per_contact=6)
        lv = problem.solve([w], fields=False).levels[-1]
        s = problem.cauchy(lv.u)
        x = problem.body.scalar_basis.doflocs
        below = np.argmin(np.hypot(x[0], x[1] - (1 - t)))          # the inner wall's apex
        tension = s.principal()[:, 0]
        peak = int(np.argmax(tension))                               # on the inner wall
        # (a midside node of the inner wall sits on its facet's chord: 2e-7 inside the circle)
        assert abs(np.hypot(*x[:, peak]) - (1 - t)) < 1e-5 and x[0, peak] < 3 * lv.contact_radius
        assert tension[below] >= 0.99 * tension[peak]
        theory = shell_bending_stress(lv.force, lv.contact_radius, t, 1.0, NU)
        assert 0.85 < tension[below] / theory < 1.0


def test_a_curve_until_the_ring_ends_at_the_onset_bisected():
    """until="ring" ends the path where the contact turns into a ring, the onset bisected
    between its two converged levels to 1/64 of the step: the last level is a ring, the one
    before a disc, within 2 % of it in approach (measured 0.3 %; an undivided step is 30-50 %), and
    ``stopped`` says so."""
    problem = sphere_against_plane((0.05, 0.15, 0.35), 0.05, NU, elements_per_contact=4)
    with pytest.warns(ValidityWarning, match="ring"):
        path = problem.solve(np.geomspace(2e-3, 0.1, 5), fields=False, until="ring")
    last, before = path.levels[-1], path.levels[-2]
    assert last.ring and not before.ring
    assert last.approach - before.approach < 0.02 * last.approach
    assert "ring" in path.stopped and f"{last.approach:.4g}" in path.stopped


def test_the_ring_onset_does_not_move_with_the_load_steps():
    """The energy where a shell's contact turns into a ring (the cap of the thin walls'
    correction, §10) is a property of the shell, not of the step sequence: a path of steps
    capped at 2e-3 a ends within 1 % of the default one in energy (measured 0.2 %; without
    the bisection the ring is found up to a whole doubled step late, 30–50 % in energy)."""
    problem = sphere_against_plane((0.05, 0.15, 0.35), 0.05, NU, elements_per_contact=4)
    ends = []
    for options in ({}, {"max_step": 2e-3}):
        with pytest.warns(ValidityWarning, match="ring"):
            path = problem.solve(np.geomspace(2e-3, 0.2, 5), fields=False, until="ring",
                                 **options)
        ends.append(path.levels[-1].energy)
    assert abs(ends[1] / ends[0] - 1) < 0.01


def test_the_tension_includes_the_inner_wall_under_a_wide_contact():
    """A shell of t/a = 0.2 pressed until a_c/a ≈ 0.15 (1.5 a_c > t): its largest tension is
    on the inner wall under the load, within a_c of the pole; the level's tension is at least
    the inner wall's largest nodal σ1 from the stress field itself (measured 1.009 of it;
    a criterion that leaves out a disc of 1.5 a_c about the pole reads 0.67 of it)."""
    t = 0.2
    problem = sphere_against_plane((0.05, 0.15, 0.35), t, NU, elements_per_contact=4)
    lv = problem.solve(np.geomspace(2e-3, 0.05, 4)).levels[-1]
    assert 1.5 * lv.contact_radius > t
    x = problem.body.scalar_basis.doflocs
    inner = np.abs(np.hypot(*x) - (1 - t)) < 1e-5
    inner_wall = problem.cauchy(lv.u).principal()[inner, 0].max()
    assert lv.tension >= inner_wall > 0


@pytest.mark.parametrize("order, tolerance", [(2, 0.02), (1, 0.05)])
def test_the_node_wise_peak_pressure_is_the_edge_resolved_one(order, tolerance):
    """The node-wise peak pressure (the fallback of a ring contact) is a node's force over
    its consistent tributary area, for P1 summed over both facets of each vertex: on a solid
    sphere at z = 0.01 a it is the edge-resolved p0 within 2 % (P2, measured −1.0 %) and 5 %
    (P1, measured +3.8 %; one facet's share alone doubles it)."""
    from powderbreak.fem.newton import continuation
    problem = sphere_against_plane((0.05, 0.15), 1.0, NU, order=order, elements_per_contact=6)
    steps = []
    continuation(problem.body, problem.constraints, [0.01], on_step=steps.append)
    step = steps[-1]
    result = step.result
    nodal = problem._peak_pressure(result.u, result.contact_forces(step.constraints),
                                   result.active)
    assert abs(nodal / problem.level(step, fields=False).peak_pressure - 1) < tolerance


def test_a_finite_strain_path_in_si():
    """ContactPath.in_si: the levels times the scales of contact_scale (a, E, E a², E a³).
    Checked in SI, not in the solver's units: the contact radius is Hertz's √(a δ) (m) within
    3 % up to δ = a/20 (measured 0.9 % and 2.1 %: finite strain and the mesh), the stored
    energy is Hertz's 2/5 F δ (J against N·m) within 3 % (measured 0.390–0.392), and a
    particle twice as large and three times as stiff has 2× the lengths, 3 × 4 the forces and
    3 × 8 the energies (to 1e-12: one nondimensional path serves both)."""
    from powderbreak.errors import ParameterError
    from powderbreak.fem.finite_contact import contact_scale
    path = sphere_against_plane((0.2, 0.4), 1.0, NU, elements_per_contact=3).solve(
        [0.02, 0.05], fields=False)
    a, e = 1e-4, 2e8
    si = path.in_si(a, e)
    assert si.scale == contact_scale(a, e) == {"length": a, "stress": e, "force": e * a**2,
                                               "energy": e * a**3}
    np.testing.assert_array_equal(si.force, path.array("force") * e * a**2)
    np.testing.assert_allclose(si.contact_radius, np.sqrt(a * si.approach), rtol=0.03)
    np.testing.assert_allclose(si.energy, 0.4 * si.force * si.approach, rtol=0.03)
    big = path.in_si(2 * a, 3 * e)
    for name, factor in (("approach", 2), ("contact_radius", 2), ("force", 12),
                         ("energy", 24), ("peak_pressure", 3)):
        np.testing.assert_allclose(getattr(big, name), factor * getattr(si, name), rtol=1e-12)
    assert len(path.in_si(a, e, targets_only=True).force) == 2
    with pytest.raises(ParameterError, match="young_modulus"):
        path.in_si(a, 0.0)
