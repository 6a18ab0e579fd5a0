r"""Vectorised assembly of the axisymmetric elasticity operators (the forms of
:mod:`powderbreak.fem.forms`, evaluated on all elements and local basis pairs at once).

scikit-fem calls a form once per pair of local basis functions (144 calls for P2 vectors);
here the strains of every local function are stacked at the quadrature points,

    E[i] = (∂u_r/∂r, ∂u_z/∂z, u_r/r, ∂u_r/∂z + ∂u_z/∂r)   of local function i,

and the element matrices come from one contraction,

    K_e[i, j] = Σ_q [λ tr E_i tr E_j + 2μ (E_i,rr E_j,rr + E_i,zz E_j,zz + E_i,θθ E_j,θθ
                     + ½ E_i,rz E_j,rz)] 2πr w_q,

the same bilinear form (``forms.stiffness``) to round-off (tested). The stress of a load case
is evaluated at the quadrature points and projected (plane measure, as ``forms.stress_component``)
with one weighted sum per scalar local function: no stress matrices are built for a single
load case.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def _strains(basis):
    """(local functions, 4, elements, quadrature points) strains of a vector basis, and the
    radii at the quadrature points."""
    r = np.asarray(basis.global_coordinates())[0]
    out = np.empty((len(basis.basis), 4) + r.shape)
    for i, (phi,) in enumerate(basis.basis):
        g, v = phi.grad, np.asarray(phi)
        out[i, 0] = g[0][0]
        out[i, 1] = g[1][1]
        out[i, 2] = v[0] / r
        out[i, 3] = g[0][1] + g[1][0]
    return out, r


def stiffness_matrix(basis, lam, mu):
    """a(u, v) = ∫ σ(u) : ε(v) 2πr dr dz on a vector basis, assembled as CSR (symmetric)."""
    E, r = _strains(basis)
    w = 2 * np.pi * r * basis.dx                        # (elements, points); may be < 0
    # per element, a batched product over the points: tr ⊗ tr and the strains ⊗ themselves
    tr = np.transpose(E[:, 0] + E[:, 1] + E[:, 2], (1, 0, 2))             # (e, i, p)
    E[:, 3] *= np.sqrt(0.5)
    dev = np.transpose(E, (2, 0, 1, 3))                                    # (e, i, c, p)
    w4 = np.broadcast_to(w[:, None, None, :], dev.shape[:1] + (1,) + dev.shape[2:])
    dev_w = (dev * w4).reshape(dev.shape[0], dev.shape[1], -1)
    dev = dev.reshape(dev.shape[0], dev.shape[1], -1)
    Ke = (lam * ((tr * w[:, None, :]) @ np.transpose(tr, (0, 2, 1)))
          + 2 * mu * (dev_w @ np.transpose(dev, (0, 2, 1))))
    dofs = basis.element_dofs.T                        # (elements, local)
    n = dofs.shape[1]
    rows = np.repeat(dofs, n, axis=1).ravel()
    cols = np.tile(dofs, (1, n)).ravel()
    return sp.csr_matrix((Ke.ravel(), (rows, cols)), shape=(basis.N, basis.N))


def stress_at_points(basis, u, lam, mu):
    """(σ_r, σ_z, σ_θ, τ_rz) at the quadrature points (4, elements, points) of displacement
    dofs u on a vector basis (units of λ, μ times u's)."""
    uh = basis.interpolate(u)
    r = np.asarray(basis.global_coordinates())[0]
    g = uh.grad
    err, ezz, ett, grz = g[0][0], g[1][1], np.asarray(uh)[0] / r, g[0][1] + g[1][0]
    tr = err + ezz + ett
    return np.array([lam * tr + 2 * mu * err, lam * tr + 2 * mu * ezz,
                     lam * tr + 2 * mu * ett, mu * grz])


def stress_matrices(basis, scalar_basis, lam, mu):
    """The four stress matrices G_c[j, k] = ∫ σ_c(N_k) φ_j dr dz (c = r, z, θ, rz; scalar
    rows, vector columns), the form ``forms.stress_component_matrix`` assembled at once: a
    load case's projection right-hand side is then G_c u. Both bases must share the mesh
    and the quadrature."""
    E, _ = _strains(basis)                                       # (k, 4, e, p)
    tr = E[:, 0] + E[:, 1] + E[:, 2]
    sigma = (lam * tr + 2 * mu * E[:, 0], lam * tr + 2 * mu * E[:, 1],
             lam * tr + 2 * mu * E[:, 2], mu * E[:, 3])
    phi_w = np.array([np.asarray(phi) for (phi,) in scalar_basis.basis]) * scalar_basis.dx
    rows = np.repeat(scalar_basis.element_dofs.T, basis.element_dofs.shape[0], axis=1).ravel()
    cols = np.tile(basis.element_dofs.T, (1, scalar_basis.element_dofs.shape[0])).ravel()
    shape = (scalar_basis.N, basis.N)
    return [sp.csr_matrix((np.einsum("jep,kep->ejk", phi_w, s_c).ravel(), (rows, cols)),
                          shape=shape) for s_c in sigma]


def projection_rhs(scalar_basis, values):
    """∫ f φ_j dr dz for every scalar basis function, f given at the quadrature points
    (..., elements, points); one weighted sum and bincount per local function."""
    values = np.asarray(values)
    lead = values.shape[:-2]
    flat = values.reshape((-1,) + values.shape[-2:])
    out = np.zeros((flat.shape[0], scalar_basis.N))
    dofs = scalar_basis.element_dofs
    for j, (phi,) in enumerate(scalar_basis.basis):
        local = np.einsum("kep,ep->ke", flat, np.asarray(phi) * scalar_basis.dx)
        for k in range(flat.shape[0]):
            out[k] += np.bincount(dofs[j], weights=local[k], minlength=scalar_basis.N)
    return out.reshape(lead + (scalar_basis.N,))
