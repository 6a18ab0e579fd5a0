"""The condensed inverse (A⁻¹ on a few dofs from one factor) against explicit solves."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from powderbreak.fem.linsolve import condensed_inverse


def laplacian(n):
    """The 5-point Laplacian on an n × n grid plus a small shift: sparse SPD, with fill."""
    t = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    return (sp.kron(sp.eye(n), t) + sp.kron(t, sp.eye(n)) + 1e-3 * sp.eye(n * n)).tocsc()


def test_the_trailing_schur_block_inverts_to_the_columns_of_the_inverse():
    a = laplacian(40)
    rng = np.random.default_rng(1)
    dofs = rng.choice(a.shape[0], 60, replace=False)           # scattered, unsorted
    c = condensed_inverse(a, dofs)
    assert c.method == "schur"
    e = np.zeros((a.shape[0], len(dofs)))
    e[dofs, np.arange(len(dofs))] = 1.0
    exact = spsolve(a, e)[dofs]
    # round-off of two factorisations of a matrix with condition ~4e3
    assert np.abs(c.block - exact).max() <= 1e-12 * np.abs(exact).max()
    b = rng.standard_normal((a.shape[0], 3))
    assert np.abs(c.solve(b) - spsolve(a, b)).max() <= 1e-10 * np.abs(spsolve(a, b)).max()


def test_a_factor_that_pivots_falls_back_to_the_columns():
    """A symmetric matrix with a zero on the diagonal forces SuperLU off the diagonal: the
    block is then taken from solves, and is still right."""
    a = laplacian(6).tolil()
    a[0, 0], a[0, 1], a[1, 0] = 0.0, 3.0, 3.0
    a = a.tocsc()
    dofs = np.array([5, 20, 33])
    c = condensed_inverse(a, dofs)
    assert c.method == "columns"
    exact = np.linalg.inv(a.toarray())[np.ix_(dofs, dofs)]
    assert np.abs(c.block - exact).max() <= 1e-12 * np.abs(exact).max()


@pytest.mark.parametrize("dofs", [[], [1, 1], list(range(36))])
def test_dofs_must_be_distinct_and_leave_others(dofs):
    with pytest.raises(ValueError, match="distinct and leave other unknowns"):
        condensed_inverse(laplacian(6), dofs)
