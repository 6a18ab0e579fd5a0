"""The vectorised assembly against scikit-fem's forms: the same operators to round-off."""

import numpy as np
import pytest
from skfem import asm

from powderbreak.fem import assembly, forms
from powderbreak.fem.hertz_loading import HertzProblem
from powderbreak.fem.meshes import sphere_section


@pytest.mark.parametrize("order, wall", [(1, 1.0), (2, 1.0), (2, 0.2)])
def test_stiffness_stress_matrices_and_single_load_recovery_equal_the_forms(order, wall):
    sm = sphere_section((0.02,), wall, "half", elements_per_contact=4)
    pr = HertzProblem(sm, 0.3, order, "inertia")
    K = asm(forms.stiffness(pr.lam, pr.mu), pr.basis)
    Kv = assembly.stiffness_matrix(pr.basis, pr.lam, pr.mu)
    assert abs(K - Kv).max() <= 1e-13 * abs(K).max()
    assert abs(Kv - Kv.T).max() <= 1e-13 * abs(Kv).max()
    sol = pr.solve(0.02)                   # the first recovery: the quadrature-point path
    u = sol.displacement
    G = [asm(forms.stress_component_matrix(i, pr.lam, pr.mu), pr.basis, pr.scalar_basis)
         for i in range(4)]
    Gv = assembly.stress_matrices(pr.basis, pr.scalar_basis, pr.lam, pr.mu)
    for g, gv in zip(G, Gv):
        assert abs(g - gv).max() <= 1e-13 * abs(g).max()
    via_g = np.array([pr._cache["M"](g @ u) for g in G])
    assert np.abs(sol.nodal_stress - via_g).max() <= 1e-11 * np.abs(via_g).max()
    again = pr.solve(0.02)                 # the second: the stress matrices, built once
    assert "G" in pr._cache
    assert np.abs(again.nodal_stress - sol.nodal_stress).max() <= 1e-11


def test_a_block_of_load_steps_recovers_as_each_step_alone():
    """A contact curve's fields in one block solve and projection equal each step's own; a
    single first step takes the quadrature path and builds no stress matrices."""
    from powderbreak.fem.contact import sphere_on_plane
    problem = sphere_on_plane((0.01,), 1.0, 0.3, 2)
    states = [problem.solve(z) for z in (5e-5, 1e-4, 1.5e-4)]
    first = problem.stress(states[0]).nodal_stress
    assert "G" not in problem.body1.problem._cache
    block = [s.nodal_stress for s in problem.stresses(states)]
    alone = [problem.stress(s).nodal_stress for s in states]
    scale = np.abs(first).max()
    assert np.abs(block[0] - first).max() <= 1e-11 * scale       # the two paths, round-off
    for b, a in zip(block, alone):
        # round-off of a block solve against single ones (another summation order; 1.2e-13
        # measured with the contact loads of 2026-12-20, 1e-13 before)
        assert np.abs(b - a).max() <= 1e-12 * scale
