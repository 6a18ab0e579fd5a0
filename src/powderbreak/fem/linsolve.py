"""Sparse symmetric positive definite solves: factor once, solve many load cases.

Backends, best first where installed: CHOLMOD (scikit-sparse), PARDISO (pypardiso), and
SuperLU (scipy, always there) with a symmetric minimum-degree ordering.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..registry import Registry

FACTORIZERS: Registry = Registry("linear solver")


@FACTORIZERS.register("superlu")
def superlu(matrix) -> Callable[[np.ndarray], np.ndarray]:
    """SuperLU with the MMD ordering of AᵀA + A (good for symmetric matrices)."""
    lu = splu(sp.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A",
              options={"SymmetricMode": True})
    return lu.solve


@FACTORIZERS.register("cholmod")
def cholmod(matrix):
    """Sparse Cholesky from scikit-sparse (optional dependency)."""
    from sksparse.cholmod import cholesky
    return cholesky(sp.csc_matrix(matrix))


@FACTORIZERS.register("pardiso")
def pardiso(matrix):
    """Intel PARDISO through pypardiso (optional dependency)."""
    import pypardiso
    solver = pypardiso.PyPardisoSolver()
    solver.set_matrix_type(2)   # real symmetric positive definite
    a = sp.csr_matrix(matrix)

    def solve(b):
        return pypardiso.spsolve(a, b, solver=solver)
    return solve


def available_solvers() -> tuple[str, ...]:
    """Backends importable here, best first."""
    found = []
    for name, module in (("cholmod", "sksparse.cholmod"), ("pardiso", "pypardiso")):
        try:
            __import__(module)
            found.append(name)
        except ImportError:
            pass
    return (*found, "superlu")


def factorize(matrix, solver: str = "auto"):
    """A function b ↦ A⁻¹b for the SPD matrix A; ``solver="auto"`` takes the best available."""
    name = available_solvers()[0] if solver == "auto" else solver
    return FACTORIZERS[name](matrix), name
