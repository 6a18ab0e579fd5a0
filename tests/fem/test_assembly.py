"""The vectorised assembly against scikit-fem's forms: the same operators to round-off."""

import numpy as np
import pytest
from skfem import asm

from powderbreak.fem import assembly, forms
from powderbreak.fem.hertz_loading import HertzProblem
from powderbreak.fem.meshes import sphere_section


@pytest.mark.parametrize("order, wall", [(1, None), (2, None), (2, 0.2)])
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
