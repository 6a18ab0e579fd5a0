"""Sparse symmetric positive definite solves: factor once, solve many load cases.

Backends: SuperLU (scipy, always there) with the symmetric minimum-degree ordering
MMD_AT_PLUS_A, and, where installed, PARDISO (pypardiso) and CHOLMOD (scikit-sparse).
``solver="auto"`` takes SuperLU: measured here (reports/benchmarks/fem_hertz.md) it factors a
10k-unknown P2 stiffness in 40 ms and a 34k one in 0.26 s, where PARDISO needs 0.28 s and
0.36 s (its thread start-up dominates at these sizes); the others are there to be chosen.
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
    solver = pypardiso.PyPardisoSolver(mtype=2)   # real symmetric positive definite
    # PARDISO's symmetric types read the upper triangle only (and crash on a full matrix).
    a = sp.triu(sp.csr_matrix(matrix), format="csr")
    a.sort_indices()
    solver.factorize(a)

    def solve(b):
        return solver.solve(a, np.asarray(b, dtype=float))
    return solve


def available_solvers() -> tuple[str, ...]:
    """Backends importable here, the default first."""
    found = ["superlu"]
    for name, module in (("pardiso", "pypardiso"), ("cholmod", "sksparse.cholmod")):
        try:
            __import__(module)
            found.append(name)
        except ImportError:
            pass
    return tuple(found)


def factorize(matrix, solver: str = "auto"):
    """(b ↦ A⁻¹b, backend name) for the SPD matrix A; ``solver="auto"`` takes SuperLU."""
    name = "superlu" if solver == "auto" else solver
    return FACTORIZERS[name](matrix), name

