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


def test_any_elimination_order_gives_the_same_block():
    """Keys set the order of the other unknowns; the block is the same to round-off."""
    a = laplacian(30)
    rng = np.random.default_rng(2)
    dofs = rng.choice(a.shape[0], 40, replace=False)
    reference = condensed_inverse(a, dofs).block
    keyed = condensed_inverse(a, dofs, keys=rng.permutation(a.shape[0]).astype(float))
    assert keyed.method == "schur"
    assert np.abs(keyed.block - reference).max() <= 1e-12 * np.abs(reference).max()
    with pytest.raises(ValueError, match="one finite number per unknown"):
        condensed_inverse(a, dofs, keys=np.zeros(5))


def test_vertex_keys_reduce_fill_as_minimum_degree_does():
    """On a P2 vector stiffness of a graded sphere mesh, the order from the vertex graph
    fills the factor no more than 5 % beyond SuperLU's minimum degree on the whole matrix
    (measured: 0.3 % less; edge dofs placed after their later vertex instead fill it three
    times as much)."""
    from scipy.sparse.linalg import splu

    from powderbreak.fem.hertz_loading import HertzProblem
    from powderbreak.fem.linsolve import vertex_elimination_keys
    from powderbreak.fem.meshes import sphere_section
    problem = HertzProblem(sphere_section((0.01, 0.05), 0.1, elements_per_contact=4), 0.3, 2,
                           "inertia")
    k = sp.csc_matrix(problem.K[problem.free][:, problem.free])

    def fill(order):
        lu = splu(k[order][:, order], permc_spec="NATURAL", diag_pivot_thresh=0.0,
                  options={"SymmetricMode": True})
        return lu.L.nnz + lu.U.nnz
    keys = vertex_elimination_keys(problem.basis)[problem.free]
    mmd = splu(k, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
    by_keys = fill(np.argsort(keys, kind="stable"))
    assert by_keys <= 1.05 * (mmd.L.nnz + mmd.U.nnz)


def test_a_keyed_factor_solves_as_the_minimum_degree_one():
    """SuperLU in the vertex-graph order (no ordering step of its own) solves a stiffness
    as its minimum-degree factor does, to round-off (condition ~1e5 here)."""
    from powderbreak.fem.hertz_loading import HertzProblem
    from powderbreak.fem.linsolve import factorize, vertex_elimination_keys
    from powderbreak.fem.meshes import sphere_section
    problem = HertzProblem(sphere_section((0.02,), 1.0, elements_per_contact=4), 0.3, 2,
                           "inertia")
    k = problem.K[problem.free][:, problem.free]
    b = np.random.default_rng(3).standard_normal((k.shape[0], 2))
    plain, _ = factorize(k)
    keyed, name = factorize(k, keys=vertex_elimination_keys(problem.basis)[problem.free])
    assert name == "superlu"
    x = plain(b)
    assert np.abs(keyed(b) - x).max() <= 1e-9 * np.abs(x).max()
    assert np.abs(keyed(b[:, 0]) - x[:, 0]).max() <= 1e-9 * np.abs(x).max()


def test_keys_that_do_not_order_every_unknown_are_refused():
    """Too few keys, or a basis with dofs inside the elements, would leave unknowns out of the
    order (a factor of a sub-block, garbage in the rest): refused."""
    from skfem import Basis, ElementTriMini, MeshTri

    from powderbreak.fem.linsolve import factorize, vertex_elimination_keys
    with pytest.raises(ValueError, match="one finite number per unknown"):
        factorize(2.0 * sp.eye(5), keys=np.arange(4.0))
    with pytest.raises(ValueError, match="orders P1 and P2 Lagrange bases; ElementTri"):
        vertex_elimination_keys(Basis(MeshTri().refined(2), ElementTriMini()))
