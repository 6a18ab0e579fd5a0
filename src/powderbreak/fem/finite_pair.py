r"""Frictionless contact of two coaxial spheres at finite strain (docs/model.md §10).

Sphere 1 (the particle: radius 1, E = 1) and sphere 2 (radius α/a, modulus E2/E1), each a
quarter section in its own frame (u_z = 0 on its equator, u_r = 0 on the axis, its pole at
(0, R_k), the contact pushing it along −z), so the approach z is the relative motion of the
centres, as in the linear model (:func:`powderbreak.fem.contact.two_spheres`).

**The gap as a bound.** Body 1's outer-surface nodes i near the pole (reference radius R_i)
are the contact points; body 2's surface is traced at the same reference radii through its
facets' shape functions, w2(R_i) = Σ_j N_ij u2_z,j. The gap in the common frame is

    g_i = (1 + α/a − z) − (Z1_i + u1_z,i) − (Z2(R_i) + w2(R_i)) ≥ 0,

a bound on v_i = u1_z,i + w2(R_i). Newton (:mod:`powderbreak.fem.newton`) solves in the
variables v = (u with u1_z,i replaced by v_i): u = T v with T = I − C (C maps body 2's
z-dofs into the v_i slots, C² = 0), the tangent TᵀKT and the force Tᵀf of the two bodies
together (:class:`CoupledBodies`). The contact force μ_i on body 1's node is −f1_z,i, and body
2 carries Σ_i N_ij μ_i at its nodes: the two loads balance exactly (Σ_j N_ij = 1).

**What the tracing leaves out.** The pairing is fixed in the reference configuration (small
sliding): it holds while the two surfaces' radial displacements at a paired point agree. For
equal spheres they agree exactly (the symmetry plane), and the model is the sphere against a
plane at half the approach (test); for unequal ones of one material they agree at small
strain (a half-space's radial surface displacement under a pressure depends on the pressure
only) and part at finite strain: :attr:`PairLevel.slip` reports the largest relative radial
displacement over the contact, in units of a_c, the measure of this error.

From each converged level, node-wise (no edge-resolved step: the surface compliance of the
pair is not factored apart): F = Σ μ_i, a_c and p0 read on body 1's surface as for the plane
(:meth:`~powderbreak.fem.finite_contact.PlaneContact._contact_radius`, the tributary-area
p0, 1–2 % below an edge-resolved one, P2), the failure fields of body 1, and the stored
energy Π1 + Π2 of the pair's sections (= ∫F dz at equilibrium, tested).

Nondimensional: lengths over a, stresses over E1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .._validate import check_choice, check_positive, check_real
from ..errors import ParameterError
from .finite_contact import ContactPath, PlaneContact, follow
from .meshes import SphereMesh, sphere_section
from .newton import Constraints, Step


class CoupledBodies:
    """Two finite-strain bodies as one for Newton's method, in the variables v with u = T v
    (module docstring): ``residual``, ``linearise``, ``energy`` and ``elimination_keys`` as a
    single body has them.

    Parameters
    ----------
    first, second : FiniteStrainBody
        The bodies; their dofs are stacked, the second's after the first's.
    coupling : scipy.sparse matrix
        C (N × N, N the dofs of both): the rows of the first body's contact dofs, the columns
        of the second body's dofs they trace (–).
    """

    def __init__(self, first, second, coupling):
        self.first, self.second = first, second
        self.split_at = first.n_dofs
        self.n_dofs = first.n_dofs + second.n_dofs
        self.T = (sp.identity(self.n_dofs, format="csr") - sp.csr_matrix(coupling)).tocsr()
        self.Tt = self.T.T.tocsr()

    def displacements(self, v):
        """(u1, u2) of the two bodies (units of a) from the variables v."""
        u = self.T @ v
        return u[:self.split_at], u[self.split_at:]

    def residual(self, v) -> np.ndarray:
        """Tᵀ f_int(T v) (units of E a²); nan where any J ≤ 0 in either body."""
        u1, u2 = self.displacements(v)
        return self.Tt @ np.concatenate([self.first.residual(u1), self.second.residual(u2)])

    def linearise(self, v):
        """(TᵀKT, Tᵀf) at v; (None, nan) where any J ≤ 0."""
        u1, u2 = self.displacements(v)
        K1, f1 = self.first.linearise(u1)
        K2, f2 = self.second.linearise(u2)
        f = self.Tt @ np.concatenate([f1, f2])
        if K1 is None or K2 is None:
            return None, np.full(self.n_dofs, np.nan)
        K = (self.Tt @ sp.block_diag([K1, K2], format="csr") @ self.T).tocsr()
        K.sort_indices()
        return K, f

    def energy(self, v) -> float:
        """Π1 + Π2 (units of E a³)."""
        u1, u2 = self.displacements(v)
        return self.first.energy(u1) + self.second.energy(u2)

    def elimination_keys(self) -> np.ndarray:
        """Each body's fill-reducing keys, the second's after the first's (–)."""
        from .linsolve import vertex_elimination_keys
        k1 = vertex_elimination_keys(self.first.basis)
        k2 = vertex_elimination_keys(self.second.basis)
        return np.concatenate([k1, k2 + np.nanmax(k1) + 1.0])


@dataclass(frozen=True)
class PairLevel:
    """One converged level of the pair (nondimensional: lengths over a, stresses over E1,
    forces over E1 a², energies over E1 a³).

    Attributes
    ----------
    approach : float
        Approach of the centres z (units of a).
    force : float
        Contact force F (units of E1 a²).
    contact_radius : float
        a_c on body 1's current surface (units of a).
    peak_pressure : float
        Largest contact pressure on body 1 (units of E1).
    energy : float
        Stored energy Π1 + Π2 of the two sections (units of E1 a³).
    von_mises : float
        Largest von Mises stress in body 1 (units of E1); nan without fields.
    tension : float
        Largest principal tension in body 1 (units of E1); nan without fields.
    active : int
        Nodes in contact.
    ring : bool
        The contact is not a disc about the pole.
    iterations : int
        Newton iterations of the level.
    slip : float
        Largest relative radial displacement of paired points in contact, over a_c (–).
    u1, u2 : ndarray
        Displacement dofs of the two bodies (units of a).
    """

    approach: float
    force: float
    contact_radius: float
    peak_pressure: float
    energy: float
    von_mises: float
    tension: float
    active: int
    ring: bool
    iterations: int
    slip: float
    u1: np.ndarray = field(repr=False)
    u2: np.ndarray = field(repr=False)


@dataclass
class SpherePair:
    """Two coaxial spheres in frictionless contact at finite strain (module docstring).

    Attributes
    ----------
    particle : PlaneContact
        Sphere 1's surface bookkeeping and fields (its own plane constraints unused).
    partner : PlaneContact
        Sphere 2's, its section scaled to radius α/a.
    radius : float
        α/a (–).
    candidate_radius : float
        Reference radius (units of a) out to which body 1's surface nodes may touch.
    """

    particle: PlaneContact
    partner: PlaneContact
    radius: float
    candidate_radius: float

    def __post_init__(self):
        p, q = self.particle, self.partner
        limit = 0.7 * min(1.0, self.radius)
        if not 0 < self.candidate_radius <= limit:
            raise ParameterError(f"candidate_radius = {self.candidate_radius:g}: allowed "
                                 f"(0, {limit:g}] (0.7 of the smaller sphere's radius)")
        self.contact = np.nonzero(p.reference[0] <= self.candidate_radius)[0]
        R = p.reference[0, self.contact]
        rows, cols, vals, height = [], [], [], np.zeros(len(R))
        f = q.facets
        lo, hi = q.reference[:, f[:, 0]], q.reference[:, f[:, 1]]
        for i, (Ri, slot) in enumerate(zip(R, p.z_dofs[self.contact])):
            k = int(np.nonzero((lo[0] <= Ri) & (hi[0] >= Ri))[0][0])
            t = (Ri - lo[0, k]) / (hi[0, k] - lo[0, k])
            shape = _facet_shape(t, q.order)
            nodes = q.z_dofs[f[k, :len(shape)]]
            rows += [slot] * len(shape)
            cols += list(p.body.n_dofs + nodes)
            vals += list(shape)
            height[i] = lo[1, k] + t * (hi[1, k] - lo[1, k])         # the chord: the mesh's surface
        n = p.body.n_dofs + q.body.n_dofs
        self.coupling = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        self.body = CoupledBodies(p.body, q.body, self.coupling)
        self.slots = p.z_dofs[self.contact]
        #: g_i at zero approach: the two reference surfaces' separation at R_i
        self.separation = (1.0 + self.radius) - p.reference[1, self.contact] - height
        fixed2 = p.body.n_dofs + q.fixed
        self.fixed = np.concatenate([p.fixed, fixed2])

    def constraints(self, approach) -> Constraints:
        """The supports of both bodies and the gap bounds at approach z (units of a)."""
        return Constraints(self.fixed, np.zeros(len(self.fixed)), self.slots,
                           self.separation - approach)

    def solve(self, approaches, fields=True, rtol=None, partial=False, until="end",
              **options) -> ContactPath:
        """Press the spheres together through ``approaches`` (approaches of the centres,
        units of a, ascending), recording every converged level; the options as
        :meth:`~powderbreak.fem.finite_contact.PlaneContact.solve` has them.

        Parameters
        ----------
        approaches : array_like
            Approaches z (units of a), > 0, ascending.
        fields : bool, optional
            Recover body 1's Cauchy stress at each level (von Mises, tension).
        rtol : float, optional
            Newton's tolerance; default :data:`~powderbreak.fem.newton.RTOL`.
        partial : bool, optional
            Return the levels reached where the solve stops converging.
        until : str, optional
            "end" or "ring" (end where the contact becomes a ring).
        **options
            Options of :func:`~powderbreak.fem.newton.continuation`.

        Returns
        -------
        ContactPath
            Its levels :class:`PairLevel` (nondimensional).
        """
        z = np.asarray(approaches, float)
        if z.size == 0 or np.any(z <= 0) or np.any(np.diff(z) <= 0):
            raise ParameterError("approaches must be positive and ascending")
        check_choice("until", until, ("end", "ring"))
        return follow(self, z, fields, rtol, partial, until, options)

    def _seen(self, v, active, c):
        """Body 1's view of a level: its displacement, the active set, the contact forces'
        slots and a Constraints whose bound on each of its surface nodes is body 2's current
        surface there (none beyond the candidate zone)."""
        p = self.particle
        u1, _ = self.body.displacements(v)
        gap = np.full(len(p.z_dofs), np.inf)
        gap[self.contact] = c.upper - v[self.slots]
        full = np.zeros(len(p.z_dofs), bool)
        full[self.contact] = active
        return u1, full, Constraints(p.fixed, np.zeros(len(p.fixed)), p.z_dofs,
                                     u1[p.z_dofs] + gap)

    def _is_ring(self, v, active, c) -> bool:
        u1, full, seen = self._seen(v, active, c)
        return self.particle._is_ring(u1, full, seen)

    def level(self, step: Step, fields=True) -> PairLevel:
        """The node-wise contact quantities of one converged level."""
        p = self.particle
        res, c = step.result, step.constraints
        mu = res.contact_forces(c)
        _, u2 = self.body.displacements(res.u)
        # body 1 sees body 2's current surface as its obstacle: a bound per surface node
        u1, active, seen = self._seen(res.u, res.active, c)
        forces = np.zeros(len(p.z_dofs))
        forces[self.contact] = mu
        radius, ring = p._contact_radius(u1, active, seen)
        p0 = p._peak_pressure(u1, forces, active)
        vm = s1 = float("nan")
        if fields and active.any():
            vm, s1 = p._field_maxima(u1, radius)
        slip = self._slip(u1, u2, res.active, radius)
        return PairLevel(step.parameter, float(mu.sum()), radius, p0, self.body.energy(res.u),
                         vm, s1, int(res.active.sum()), ring, res.iterations, slip, u1, u2)

    def _slip(self, u1, u2, active, radius):
        """max |u1_r,i − u2_r(R_i)| over the paired points in contact, over a_c."""
        if not active.any() or radius <= 0:
            return 0.0
        p, q = self.particle, self.partner
        r_dofs = p.r_dofs[self.contact]
        ur1 = np.where(r_dofs >= 0, u1[np.maximum(r_dofs, 0)], 0.0)
        # body 2's radial displacement traced with the same weights as its z
        trace = self.coupling[self.slots][:, p.body.n_dofs:]
        z_to_r = np.full(q.body.n_dofs, -1)
        z_to_r[q.z_dofs] = q.r_dofs
        rows, cols = trace.nonzero()
        r2 = z_to_r[cols]
        ur2 = np.zeros(len(self.slots))
        np.add.at(ur2, rows, np.asarray(trace[rows, cols]).ravel()
                  * np.where(r2 >= 0, u2[np.maximum(r2, 0)], 0.0))
        return float(np.max(np.abs(ur1 - ur2)[active]) / radius)


def _facet_shape(t, order):
    """Lagrange shape functions along a facet (lower vertex, upper vertex[, midside])."""
    if order == 2:
        return np.array([(1 - t) * (1 - 2 * t), t * (2 * t - 1), 4 * t * (1 - t)])
    return np.array([1 - t, t])


def two_spheres_finite(contact_radii, radius_ratio=1.0, modulus_ratio=1.0, poisson=0.3,
                       walls=(None, None), *, order=2, candidate_factor=1.6,
                       material="neo_hookean", **mesh_options) -> SpherePair:
    """Sphere 1 (radius 1, E = 1) against sphere 2 (radius α/a, modulus E2/E1), coaxial, at
    finite strain (module docstring).

    Parameters
    ----------
    contact_radii : float or sequence of float
        Contact radii a_c/a (–) the meshes are graded for.
    radius_ratio : float, optional
        α/a (–), the radius of sphere 2 over that of sphere 1.
    modulus_ratio : float, optional
        E2/E1 (–).
    poisson : float, optional
        Poisson's ratio ν (–) of both.
    walls : tuple, optional
        (t1/a, t2/α) (–) of hollow spheres; ``None`` for a solid one.
    order : int, optional
        Element order, 1 or 2.
    candidate_factor : float, optional
        Radius of the candidate contact zone over the largest contact radius (–).
    material : str, optional
        "neo_hookean" or "mooney_rivlin".
    **mesh_options
        Options of :func:`~powderbreak.fem.meshes.sphere_section`.

    Returns
    -------
    SpherePair
        The model (nondimensional: lengths over a, stresses over E1).
    """
    from .hyperelastic import material as make_material
    radii = tuple(np.atleast_1d(contact_radii))
    alpha = check_positive("radius_ratio", radius_ratio)
    stiffness = check_positive("modulus_ratio", modulus_ratio)
    check_real("poisson_ratio", poisson, lower=-1.0, upper=0.5)
    first = sphere_section(radii, walls[0], "quarter", **mesh_options)
    second = sphere_section(tuple(x / alpha for x in radii), walls[1], "quarter",
                            **mesh_options)
    scaled = SphereMesh(second.mesh.scaled(alpha), second.inner_radius * alpha, "quarter",
                        second.contact_radii, second.options)
    particle = PlaneContact(first, make_material(material, 1.0, poisson), order)
    partner = PlaneContact(scaled, make_material(material, stiffness, poisson), order)
    limit = 0.7 * min(1.0, alpha)
    return SpherePair(particle, partner, alpha, min(candidate_factor * max(radii), limit))


__all__ = ["CoupledBodies", "PairLevel", "SpherePair", "two_spheres_finite"]
