r"""Frictionless contact of two coaxial spheres at finite strain (docs/model.md §10).

Sphere 1 (the particle: radius 1, E = 1) and sphere 2 (radius α/a, modulus E2/E1), each a
quarter section in its own frame (u_z = 0 on its equator, u_r = 0 on the axis, its pole at
(0, R_k), the contact pushing it along −z), so the approach z is the relative motion of the
centres, as in the linear model (:func:`powderbreak.fem.contact.two_spheres`).

**The gap as a bound.** Body 1's outer-surface nodes i near the pole are the contact points;
body 2's surface is traced under each, at the material point of its surface whose current
radius is the node's, through its facets' shape functions, w2_i = Σ_j N_ij u2_z,j. The
vertical gap in the common frame is

    g_i = (1 + α/a − z) − (Z1_i + u1_z,i) − (Z2(ξ_i) + w2_i) ≥ 0,

a bound on v_i = u1_z,i + w2_i. Newton (:mod:`powderbreak.fem.newton`) solves in the
variables v = (u with u1_z,i replaced by v_i): u = T v with T = I − C (C maps body 2's
z-dofs into the v_i slots, C² = 0), the tangent TᵀKT and the force Tᵀf of the two bodies
together (:class:`CoupledBodies`). The contact force μ_i on body 1's node is −f1_z,i, and body
2 carries Σ_j N_ij μ_i at its nodes: the two loads balance exactly (Σ_j N_ij = 1).

**Finite sliding.** The surfaces slide past each other as they flatten (by 2 % of a_c at
a_c/a = 0.25 for α/a = 2). After each converged level the pairing is searched again at the
current radii and the level re-solved (the continuation's ``refine``), until the radial
distance between each node and the point traced under it is below :data:`PAIRING_LAG` of a_c:
the gap is then the current geometry's. Mirrored pairs (α/a = 2 and 1/2, a length scale
apart) then agree to 5e-4 in force, 7e-4 in energy and 0.5 % in p0 at a_c/α = 0.5, where a
pairing fixed in the reference configuration is 5 % apart in p0. The pairing is not variational —
its forces are vertical where the surfaces slope — so the energy balance dΠ/dz = F holds to
the slope's square: 4e-8 at a_c/a = 0.04, 8e-4 at 0.25 (α/a = 2, tested).

From each converged level: the node-wise force Σ μ_i and energy Π1 + Π2 (``nodal_force``,
``nodal_energy``: the equilibrium path), then the edge-resolved step of the plane contact
(:meth:`~powderbreak.fem.finite_contact.PlaneContact.edge_resolved`) on body 1's surface
with the pair's relative compliance (Newton's factor of the pair in the variables v, the
gap at the nodes body 2's): a_c to root precision, the smooth pressure's p0 and force; for
the equal pair exactly the plane's (tested). The failure fields are body 1's.

Nondimensional: lengths over a, stresses over E1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .._validate import check_choice, check_positive, check_real
from ..errors import ConvergenceError, ParameterError
from .finite_contact import ContactPath, LevelQuantities, PlaneContact, follow
from .meshes import SphereMesh, sphere_section
from .newton import RTOL, Constraints, Step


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
        self.set_coupling(coupling)

    def set_coupling(self, coupling) -> None:
        """Replace C (a new pairing of the surfaces): T = I − C, T⁻¹ = I + C (C² = 0)."""
        self.coupling = sp.csr_matrix(coupling)
        eye = sp.identity(self.n_dofs, format="csr")
        self.T = (eye - self.coupling).tocsr()
        self.T_inverse = (eye + self.coupling).tocsr()
        self.Tt = self.T.T.tocsr()

    def displacements(self, v, coupling=None):
        """(u1, u2) of the two bodies (units of a) from the variables v (of ``coupling``
        where given, of the present one otherwise)."""
        u = self.T @ v if coupling is None else v - coupling @ v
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
        """Each body's fill-reducing keys, the second's after the first's, and the second
        body's traced dofs after both (–): eliminated before them, those dofs would spread
        their coupling to the contact slots (ordered last by Newton) through the whole of
        the second body (8× the factor time, measured)."""
        from .linsolve import vertex_elimination_keys
        k1 = vertex_elimination_keys(self.first.basis)
        k2 = vertex_elimination_keys(self.second.basis)
        keys = np.concatenate([k1, k2 + np.nanmax(k1) + 1.0])
        traced = np.unique(self.coupling.indices)
        keys[traced] += np.nanmax(keys) + 1.0
        return keys


@dataclass(frozen=True)
class PairLevel(LevelQuantities):
    """One converged level of the pair: :class:`~powderbreak.fem.finite_contact.LevelQuantities`
    (the approach of the centres; a_c, p0 and the fields on body 1, the particle; the energy
    Π1 + Π2), and

    Attributes
    ----------
    lag : float
        The pairing's lag: the largest radial distance between a node in contact and the
        point of body 2 traced under it, over a_c (–).
    u1, u2 : ndarray
        Displacement dofs of the two bodies (units of a).
    """

    lag: float
    u1: np.ndarray = field(repr=False)
    u2: np.ndarray = field(repr=False)


#: The pairing's lag (the radial distance between a node and the point traced under it,
#: over a_c) below which a level's contact search stops: each search costs a Newton solve
#: of one or two iterations and cuts the lag about a hundredfold; at 1e-6 the gap's error
#: is 1e-6 a_c times the surface's slope.
PAIRING_LAG = 1e-6
#: Contact searches per level at most.
PAIRING_SEARCHES = 5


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
        self.slots = p.z_dofs[self.contact]
        self.fixed = np.concatenate([p.fixed, p.body.n_dofs + q.fixed])
        self.body = CoupledBodies(p.body, q.body, self._reference_tracing())
        self._couplings = {}         # id(step) -> (step, the pairing it was solved in)
        self._rtol = RTOL

    def _reference_tracing(self):
        """The pairing of the undeformed surfaces (:meth:`_tracing` at u = 0)."""
        return self._tracing(np.zeros(self.particle.body.n_dofs),
                             np.zeros(self.partner.body.n_dofs))

    def _tracing(self, u1, u2):
        """The coupling C that traces body 2's surface under each of body 1's contact nodes
        at the state (u1, u2): the material point of body 2's surface whose current radius
        is the node's (on its facet, the facet's own shape functions N; P2: a quadratic in
        the facet coordinate, solved by Newton's method), w2 = Σ_j N_j u2_z,j. Sets
        :attr:`separation` (the gap at zero approach and displacement, units of a) and
        :attr:`traced` (the facet nodes and weights)."""
        p, q = self.particle, self.partner
        r1, _ = p.current_surface(u1)
        r1 = r1[self.contact]
        r2, _ = q.current_surface(u2)
        f = q.facets
        n = len(_facet_shape(0.0, q.order))
        ends = r2[f[:, :2]]
        nodes_of, shapes = np.zeros((len(r1), n), int), np.zeros((len(r1), n))
        for i, ri in enumerate(r1):
            k = int(np.nonzero((ends[:, 0] <= ri) & (ends[:, 1] >= ri))[0][0])
            nodes = f[k, :n]
            t = (ri - ends[k, 0]) / (ends[k, 1] - ends[k, 0])
            for _ in range(4):           # r(t) = Σ N(t) r_k: quadratic for P2, linear for P1
                t -= (_facet_shape(t, q.order) @ r2[nodes] - ri) / (
                    _facet_shape(t, q.order, derivative=True) @ r2[nodes])
            nodes_of[i], shapes[i] = nodes, _facet_shape(t, q.order)
        height = np.sum(shapes * q.reference[1][nodes_of], axis=1)   # the chord: the mesh's surface
        self.separation = (1.0 + self.radius) - p.reference[1, self.contact] - height
        self.traced = (nodes_of, shapes)
        total = p.body.n_dofs + q.body.n_dofs
        rows = np.repeat(self.slots, n)
        cols = p.body.n_dofs + q.z_dofs[nodes_of].ravel()
        return sp.csr_matrix((shapes.ravel(), (rows, cols)), shape=(total, total))

    def _refine(self, step: Step, factorize, stats):
        """Contact search: trace body 2 again at the current radii of body 1's nodes and
        re-solve the level from the same state in the new variables, until the pairing's
        lag (:meth:`_lag`) is below :data:`PAIRING_LAG` of a_c (a step of the
        continuation, :func:`~powderbreak.fem.newton.continuation`'s ``refine``): the
        surfaces pair where they are, whatever they have slid (finite sliding)."""
        from .newton import newton
        first = self.body.T
        for _ in range(PAIRING_SEARCHES):
            u1, u2 = self.body.displacements(step.result.u)
            radius, _ = self.particle._contact_radius(
                u1, *self._seen(step.result.u, step.result.active, step.constraints)[1:])
            if self._lag(u1, u2, step.result.active, radius, self.traced) < PAIRING_LAG:
                break
            old = self.body.T
            self.body.set_coupling(self._tracing(u1, u2))
            c = self.constraints(step.parameter)
            res = newton(self.body, self.body.T_inverse @ (old @ step.result.u), c,
                         step.result.active, rtol=self._rtol, factorize=factorize,
                         stats=stats)
            if not res.converged:
                raise ConvergenceError(f"the re-traced contact does not converge at z/a = "
                                       f"{step.parameter:.6g}")
            step = Step(step.parameter, res, c)
        self._couplings[id(step)] = (step, self.body.coupling, self.traced)
        inverse = self.body.T_inverse
        return step, lambda v: inverse @ (first @ v)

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
        self._rtol = RTOL if rtol is None else rtol
        self._couplings = {}         # id(step) -> (step, the pairing it was solved in)
        self.body.set_coupling(self._reference_tracing())      # a path starts undeformed
        return follow(self, z, fields, rtol, partial, until,
                      {"refine": self._refine, **options}, limit=self._beyond_zone)

    def _beyond_zone(self, step):
        """Why the model ends at a level whose contact reaches the last three candidate
        nodes (its edge is read from the two free nodes outside it), or None."""
        if step.result.active[-3:].any():
            return (f"the contact reached the candidate zone's edge r/a = "
                    f"{self.candidate_radius:.3g} at z/a = {step.parameter:.4g}")
        return None

    def _seen(self, v, active, c, coupling=None):
        """Body 1's view of a level: its displacement, the active set, the contact forces'
        slots and a Constraints whose bound on each of its surface nodes is body 2's current
        surface there (none beyond the candidate zone)."""
        p = self.particle
        u1, _ = self.body.displacements(v, coupling)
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
        """The node-wise contact quantities of one converged level (in the pairing it was
        solved in)."""
        p = self.particle
        res, c = step.result, step.constraints
        _, coupling, traced = self._couplings.get(id(step),
                                                  (None, self.body.coupling, self.traced))
        mu = res.contact_forces(c)
        u1, u2 = self.body.displacements(res.u, coupling)
        # body 1 sees body 2's current surface as its obstacle: a bound per surface node
        _, active, seen = self._seen(res.u, res.active, c, coupling)
        forces = np.zeros(len(p.z_dofs))
        forces[self.contact] = mu
        radius, ring = p._contact_radius(u1, active, seen)
        lag = self._lag(u1, u2, res.active, radius, traced)
        force = nodal_force = float(mu.sum())
        energy = nodal_energy = p.body.energy(u1) + self.partner.body.energy(u2)
        edge = None if ring or res.active.sum() < 3 else p.edge_resolved(
            u1, forces, active, step.parameter, res.compliance,
            gap=c.upper - res.u[self.slots], variables=res.u, dofs=self.slots)
        if edge is not None:
            u1, u2 = self.body.displacements(edge.u, coupling)
            radius, force, p0 = edge.radius, edge.force, edge.p0
            energy = p.body.energy(u1) + self.partner.body.energy(u2)
        else:
            p0 = p._peak_pressure(u1, forces, active)
        vm = s1 = float("nan")
        if fields and active.any():
            vm, s1 = p._field_maxima(u1, radius)
        return PairLevel(step.parameter, force, radius, p0, energy, vm, s1,
                         int(res.active.sum()), ring, res.iterations,
                         "edge" if edge is not None else "nodal", nodal_force, nodal_energy,
                         lag, u1, u2)

    def _lag(self, u1, u2, active, radius, traced):
        """The pairing's lag: max |r1 − r2| over the nodes in contact between body 1's
        node and the point of body 2 traced under it (``traced``: facet nodes and weights),
        in the current configuration, over a_c."""
        if not active.any() or radius <= 0:
            return 0.0
        r1, _ = self.particle.current_surface(u1)
        r2, _ = self.partner.current_surface(u2)
        nodes, shapes = traced
        lag = r1[self.contact] - np.sum(shapes * r2[nodes], axis=1)
        return float(np.max(np.abs(lag)[active]) / radius)


def _facet_shape(t, order, derivative=False):
    """Lagrange shape functions (or their derivatives) along a facet at its coordinate t
    (lower vertex, upper vertex[, midside])."""
    if order == 2:
        if derivative:
            return np.array([4 * t - 3, 4 * t - 1, 4 - 8 * t])
        return np.array([(1 - t) * (1 - 2 * t), t * (2 * t - 1), 4 * t * (1 - t)])
    return np.array([-1.0, 1.0]) if derivative else np.array([1 - t, t])


def two_spheres_finite(contact_radii, radius_ratio=1.0, modulus_ratio=1.0, poisson=0.3,
                       walls=(1.0, 1.0), *, order=2, candidate_factor=1.6,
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
        (t1/a, t2/α) (–), each in (0, 1]: 1 for a solid sphere.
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
    # the partner's grading in its own units (a contact wider than half its radius is
    # graded as half of it: its mesh's limit)
    second = sphere_section(tuple(np.unique(np.minimum(np.array(radii) / alpha, 0.5))),
                            walls[1], "quarter", **mesh_options)
    scaled = SphereMesh(second.mesh.scaled(alpha), second.inner_radius * alpha, "quarter",
                        second.contact_radii, second.options)
    particle = PlaneContact(first, make_material(material, 1.0, poisson), order)
    partner = PlaneContact(scaled, make_material(material, stiffness, poisson), order)
    limit = 0.7 * min(1.0, alpha)
    return SpherePair(particle, partner, alpha, min(candidate_factor * max(radii), limit))


__all__ = ["CoupledBodies", "PairLevel", "SpherePair", "two_spheres_finite"]
