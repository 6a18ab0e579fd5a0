r"""Frictionless unilateral contact of spheres under a prescribed approach (docs/model.md §7).

Bodies are quarter sections (symmetric about their equator, u_z = 0 there), so the approach z
is the relative motion of the sphere centres; each body is seen in its own frame with its
pole at (0, R) and the contact pushing it along −z. Each body's outer-surface z-dofs near the
pole carry the contact loads; their compliance S_k = E_k K_k⁻¹ E_kᵀ (E_k picks those dofs)
comes from one factorisation and one block solve, and every later step only uses S_k.

Two discretisations of the contact condition share it:

1. **Node-wise** (the complementarity check and the bracket): forces λ ≥ 0 on body 1's
   surface nodes r_i, body 2 traced at the same radii, g = h − z + S λ ≥ 0, λ·g = 0, solved
   exactly by a primal–dual active set. Its contact edge can only sit between two nodes, and
   its nodal forces alternate between vertex and midside nodes, so its a_c and p0 carry
   first-order errors that depend on where the edge falls (±3–6 % in a_c with a_c/8
   elements; a pressure recovered from the forces and fitted was +0.2 % off in p0).
2. **Edge-resolved Galerkin** (the answer): the pressure on the contact disc r < a is expanded
   in the functions of the frictionless edge::

       p(r) = c_0 / √(1 − ρ²) + √(1 − ρ²) Σ_{k≥1} c_k ρ^{2(k−1)},   ρ = r/a,

   the moments of the gap ∫ g ρ^{2j} 2πr dr, j = 0 … K, vanish on the disc (on a half-space
   such pressures give displacements polynomial in ρ² on the disc, Galin's theorem, so these
   moments determine them; smooth test functions weight the edge, where the mesh is least
   accurate, less than the basis itself would), a small dense system through S_k; and the
   radius a is the root of c_0(a) = 0: no flat-punch singularity at a smooth frictionless
   edge (Johnson §5.2, Sneddon). Hertz's pressure is the k = 1 term, so the representation
   is exact for it; a_c is found to root precision, not to a node, and the loads on the mesh
   are the consistent loads of a smooth pressure. The disc solution is
   checked against the complementarity conditions (p ≥ 0 on the disc, g ≥ 0 at the nodes
   outside it); where they fail (not a disc) the node-wise solution is returned with a
   warning.

Nondimensional: lengths over body 1's radius a, stresses over E1.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .._threads import blas_threads
from .._validate import check_choice, check_positive, check_real
from ..errors import ParameterError, ValidityWarning
from .complementarity import solve_lcp
from .hertz_loading import HertzProblem
from .linsolve import condensed_inverse, vertex_elimination_keys
from .meshes import SphereMesh, sphere_section


#: Smooth terms √(1 − ρ²) ρ^{2(k−1)} of the edge-resolved pressure besides the flat-punch
#: term. Hertz needs one; a thin shell at a_c/t ≈ 0.5 needs a second (one term is 0.3 % off
#: in p0 there); a third picks up more of the mesh's error near the edge than it adds
#: (tests/fem/test_contact.py, reports/benchmarks/contact.md).
PRESSURE_TERMS = 2
#: Gauss points per segment of the disc between mesh vertices (8 gives the same a_c to 1e-6).
SEGMENT_POINTS = 4
_GAUSS = np.polynomial.legendre.leggauss(SEGMENT_POINTS)


def facet_shape(t, quadratic, nonnegative=False) -> np.ndarray:
    """Shape functions of a boundary facet at its coordinate t ∈ [0, 1], (..., 2 or 3) in the
    order lower vertex, upper vertex, midside: Lagrange, or (``nonnegative``, P2 only) the
    piecewise-linear hats of the facet's halves (lower vertex 1 − 2t on [0, ½], midside 2t
    then 2 − 2t, upper vertex 2t − 1 on [½, 1]), ≥ 0 and exact for linear functions. A
    pressure that ends inside a facet (at the contact edge) puts a negative consistent
    Lagrange load on the vertex beyond the edge (−3.5 % of the largest load on a solid
    sphere, −3.1 % at t/a = 0.4, measured): a pull where the surface is free. With the hats
    the loads of a pressure ≥ 0 are ≥ 0, with the same force and first moment.

    Parameters
    ----------
    t : float or array_like
        Facet coordinate (–), 0 at the lower vertex, 1 at the upper.
    quadratic : bool
        P2 (three nodes) or P1 (two).
    nonnegative : bool, optional
        The half-facet hats instead of the Lagrange functions (P2 only).

    Returns
    -------
    ndarray
        (..., 2 or 3) shape-function values (–).
    """
    t = np.asarray(t, float)
    if not quadratic:
        return np.stack([1 - t, t], axis=-1)
    if nonnegative:
        lo, hi = np.clip(1 - 2 * t, 0, None), np.clip(2 * t - 1, 0, None)
        return np.stack([lo, hi, 1 - lo - hi], axis=-1)
    return np.stack([(1 - t) * (1 - 2 * t), t * (2 * t - 1), 4 * t * (1 - t)], axis=-1)


def disc_system(a, traces, known_gap, breaks, terms=PRESSURE_TERMS):
    """The edge-resolved Galerkin system on the contact disc r < a (module docstring, 2.).

    The pressure p = c_0/√(1 − ρ²) + √(1 − ρ²) Σ_{k≥1} c_k ρ^{2(k−1)}, ρ = r/a, loads each
    body's surface dofs through its trace T (its consistent loads B = ∫ φ T 2πr dr); the gap
    there is ``known_gap(r)`` (the gap without these loads) plus T S Bᵀ c; its moments
    ∫ g ρ^{2j} 2πr dr, j = 0 … terms, vanish. Quadrature in θ, r = a sin θ, on segments
    ending at the trace ``breaks`` (vertex radii). The loads returned, which the mesh
    carries, are the consistent ones except on the facet that holds the edge, where the
    pressure goes to its nodes with the non-negative weights of :func:`facet_shape`
    (``nonnegative``): the same force and first moment, no pull on the free vertex beyond
    the edge. Solving with those weights instead costs accuracy (a_c over a load curve with
    a_c/8 elements 1.3e-3 instead of 6.6e-4: the tests and loads then differ from the
    displacement's own trace on that facet), so they only distribute the solution.

    Parameters
    ----------
    a : float
        Disc radius (nondimensional, units of a).
    traces : sequence of (callable, ndarray)
        Per body: (``matrix(r, edge)``, its surface compliance S), the matrix giving u_z at
        radii r from the surface dofs (:meth:`Surface.matrix`), S the displacement of those
        dofs per unit load (units of a per E1 a²).
    known_gap : callable
        r ↦ the gap without the disc's loads (units of a).
    breaks : ndarray
        Radii where a trace is not smooth (vertices), ascending (nondimensional, units of a).
    terms : int, optional
        Smooth terms besides the flat-punch term.

    Returns
    -------
    c : ndarray
        The coefficients (units of E1).
    loads : list of ndarray
        Per body, the loads on its surface dofs per coefficient, (terms + 1, dofs)
        (nondimensional, units of a² per unit of c).
    area : ndarray
        ∫ φ_j 2πr dr per coefficient (units of a²): the force is area @ c.
    """
    inner = breaks[(breaks > 0) & (breaks < a * (1 - 1e-12))]
    theta = np.concatenate([[0.0], np.arcsin(inner / a), [0.5 * np.pi]])
    g, w = _GAUSS
    half = 0.5 * np.diff(theta)[:, None]
    th = (half * g + 0.5 * (theta[1:] + theta[:-1])[:, None]).ravel()
    wt = (half * w).ravel()
    rq = a * np.sin(th)
    cos = np.cos(th)
    # φ_j(r) 2πr dr with r = a sin θ: the flat-punch term's 1/√(1−ρ²) cancels dr's cos θ
    phi_cos = np.vstack([np.ones_like(th)] + [cos**2 * np.sin(th) ** (2 * k)
                                              for k in range(terms)])
    dA = 2 * np.pi * a**2 * np.sin(th) * wt
    weights = phi_cos * dA                                  # loads: φ_j 2πr dr
    tests = np.vstack([np.sin(th) ** (2 * j) * cos for j in range(terms + 1)]) * dA
    system = np.zeros((terms + 1, terms + 1))
    loads = []
    for matrix, compliance in traces:
        T = matrix(rq)
        system += (tests @ T) @ compliance @ (weights @ T).T
        loads.append(weights @ matrix(rq, a))
    c = np.linalg.solve(system, -tests @ known_gap(rq))
    return c, loads, weights.sum(axis=1)


def edge_root(f, r, i, j):
    """The zero of the flat-punch coefficient f(a), bracketed from the node radii r[i]
    inwards and r[j] outwards; None when no bracket is found.

    Parameters
    ----------
    f : callable
        a ↦ c₀(a), the flat-punch coefficient of the disc of radius a (units of E1).
    r : ndarray
        Node radii, ascending (nondimensional, units of a), none zero.
    i : int
        Index of the last node in contact.
    j : int
        Index of the first free node.

    Returns
    -------
    float or None
        The contact radius (nondimensional, units of a), to 1e-9 of it; None without a
        bracket.
    """
    flo, fhi = f(r[i]), f(r[j])
    for _ in range(2):
        if flo <= 0 and i > 0:
            i -= 1
            flo = f(r[i])
        if fhi >= 0 and j < len(r) - 1:
            j += 1
            fhi = f(r[j])
    lo, hi = r[i], r[j]
    for _ in range(20):
        if flo > 0 > fhi:
            break
        if flo <= 0:
            lo *= 0.8
            flo = f(lo)
        if fhi >= 0:
            hi = min(hi * 1.2, r[-1])
            fhi = f(hi)
    else:
        return None
    # to 1e-9 of a: the flat-punch term is round-off below that (its zero moves by
    # ~6e-10 of a from one evaluation to the next), where bisection only chased noise
    return brentq(f, lo, hi, xtol=1e-9 * hi, rtol=1e-9)


@dataclass(frozen=True)
class Surface:
    """A body's outer surface near its pole: the z-dofs there (sorted by r), and the trace
    u_z(r) = T(r) u along the discrete boundary (straight facets, P1 or P2 shape functions in
    the facet coordinate), vectorised over r. Lengths in units of the body's radius.

    Attributes
    ----------
    dofs : ndarray
        The z-dofs on the surface, sorted by r.
    radii : ndarray
        r of each dof (nondimensional, units of the body's radius).
    heights : ndarray
        z of each dof (nondimensional, units of the body's radius).
    starts : ndarray
        r of each facet's lower vertex, ascending.
    ends : ndarray
        r of each facet's upper vertex.
    z_starts : ndarray
        z of each facet's lower vertex.
    z_ends : ndarray
        z of each facet's upper vertex.
    local : ndarray
        (facets, 2 or 3) index into ``dofs`` of each facet's lower, upper and midside dof.
    mids : ndarray or None
        r of each facet's midside node where r is a quadratic of the facet coordinate (a
        deformed P2 surface, :mod:`powderbreak.fem.finite_contact`); ``None``: r is linear
        in it (straight facets of the reference mesh).
    """

    dofs: np.ndarray
    radii: np.ndarray
    heights: np.ndarray
    starts: np.ndarray          # facet r at its lower and upper vertex, ascending
    ends: np.ndarray
    z_starts: np.ndarray
    z_ends: np.ndarray
    local: np.ndarray           # (facets, 2 or 3): index into ``dofs`` of lo, hi, midside
    mids: np.ndarray | None = None

    def locate(self, r):
        r = np.asarray(r, float)
        k = np.clip(np.searchsorted(self.starts, r, side="right") - 1, 0, len(self.starts) - 1)
        if np.any(r > self.ends[-1] * (1 + 1e-12)) or np.any(r < -1e-15):
            bad = r[(r > self.ends[-1] * (1 + 1e-12)) | (r < 0)][0]
            raise ParameterError(f"radius {bad:g} lies outside the body's contact zone")
        r0, r1 = self.starts[k], self.ends[k]
        if self.mids is None:
            return k, (r - r0) / (r1 - r0)
        # r(t) = r0 (1 − t)(1 − 2t) + r1 t(2t − 1) + r_m 4t(1 − t) = r0 + b t + c t²
        b = 4 * self.mids[k] - 3 * r0 - r1
        c = 2 * (r0 + r1) - 4 * self.mids[k]
        disc = np.sqrt(np.maximum(b * b + 4 * c * (r - r0), 0.0))
        # the root in [0, 1] in the form without cancellation, exact at c = 0 too (b > 0: r
        # increases along the facet)
        return k, np.clip(2 * (r - r0) / (b + disc), 0.0, 1.0)

    def shape(self, t):
        return facet_shape(t, self.local.shape[1] == 3)

    def matrix(self, r, edge=None) -> np.ndarray:
        """Dense T (len(r) × len(dofs)): u_z at radii r from the surface dofs. With ``edge``
        (a radius), points on the facet that holds it take the facet's non-negative weights
        instead (:func:`facet_shape`): the loads of a pressure that ends inside a facet."""
        k, t = self.locate(r)
        weights = self.shape(t)
        if edge is not None and self.local.shape[1] == 3:
            holds = k == self.locate(np.atleast_1d(edge))[0][0]
            weights[holds] = facet_shape(t[holds], True, nonnegative=True)
        out = np.zeros((len(k), len(self.dofs)))
        np.add.at(out, (np.arange(len(k))[:, None], self.local[k]), weights)
        return out

    def height(self, r) -> np.ndarray:
        """z of the discrete (straight-facet) surface at radii r."""
        k, t = self.locate(r)
        return self.z_starts[k] + t * (self.z_ends[k] - self.z_starts[k])


@dataclass
class ContactBody:
    """One sphere in its own frame: outer radius R (over a), Young's modulus over E1, ν.

    Attributes
    ----------
    sphere : SphereMesh
        Its meridian section (quarter), in units of its own radius.
    radius : float
        Outer radius R (nondimensional, units of a, the radius of body 1).
    modulus : float
        Young's modulus (nondimensional, units of E1).
    poisson : float
        Poisson's ratio ν (–).
    order : int
        Element order, 1 or 2.
    """

    sphere: SphereMesh
    radius: float = 1.0
    modulus: float = 1.0
    poisson: float = 0.3
    order: int = 2

    def __post_init__(self):
        self.problem = HertzProblem(self.sphere, self.poisson, self.order, "compression")

    def surface(self, r_max, cover=False) -> Surface:
        """The outer surface's facets with r ≤ r_max (units of this body's radius), or with
        ``cover`` every facet that reaches below r_max (so that the trace covers r_max)."""
        b, m = self.problem.basis, self.sphere.mesh
        f = m.boundaries["outer"]
        v = m.facets[:, f]
        r = m.p[0, v]
        keep = (np.min(r, axis=0) < r_max) if cover else (np.max(r, axis=0) <= r_max * (1 + 1e-12))
        f, v = f[keep], v[:, keep]
        lo = np.where(m.p[0, v[0]] <= m.p[0, v[1]], v[0], v[1])
        hi = np.where(m.p[0, v[0]] <= m.p[0, v[1]], v[1], v[0])
        order = np.argsort(m.p[0, lo])
        f, lo, hi = f[order], lo[order], hi[order]
        cols = [b.nodal_dofs[1, lo], b.nodal_dofs[1, hi]]
        if self.order == 2:
            cols.append(b.facet_dofs[1, f])
        global_local = np.stack(cols, axis=1)
        dofs, local = np.unique(global_local, return_inverse=True)
        x = b.doflocs[:, dofs]
        # sort the dofs by r (the local indices follow)
        by_r = np.argsort(x[0], kind="stable")
        rank = np.empty_like(by_r)
        rank[by_r] = np.arange(len(by_r))
        return Surface(dofs[by_r], x[0, by_r], x[1, by_r], m.p[0, lo], m.p[0, hi],
                       m.p[1, lo], m.p[1, hi], rank[local.reshape(global_local.shape)])

    @functools.cached_property
    def outer_surface(self) -> Surface:
        """The whole outer surface (its heights, for fields read along it), built once."""
        return self.surface(np.inf, cover=True)

    def compliance(self, surface: Surface, scale: float) -> SurfaceCompliance:
        """The surface compliance S = E K⁻¹ Eᵀ / (E R) for the surface dofs, from one factor
        with them ordered last (:func:`~powderbreak.fem.linsolve.condensed_inverse`);
        ``scale`` converts to body 1's units (1/R)."""
        p = self.problem
        rows = np.searchsorted(p.free, surface.dofs)
        keys = vertex_elimination_keys(p.basis)[p.free]
        condensed = condensed_inverse(p.K[p.free][:, p.free], rows, keys=keys)
        return SurfaceCompliance(condensed.block * (scale / self.modulus), p, rows,
                                 scale / self.modulus, condensed.solve)


@dataclass(frozen=True)
class SurfaceCompliance:
    """A body's surface compliance ``matrix`` (surface displacement per surface load), and the
    factor behind it for the whole displacement field of a load (units of the matrix)."""

    matrix: np.ndarray
    problem: HertzProblem
    rows: np.ndarray          # the surface dofs among the free ones
    factor: float
    solve: object

    def displacement(self, forces) -> np.ndarray:
        """Displacement dofs (own frame) under ``forces`` on the surface dofs; a block of
        load cases (one per column) in one solve."""
        forces = np.asarray(forces, float)
        rhs = np.zeros((len(self.problem.free),) + forces.shape[1:])
        rhs[self.rows] = forces
        u = np.zeros((self.problem.basis.N,) + forces.shape[1:])
        u[self.problem.free] = self.solve(rhs) * self.factor
        return u


def sphere_gap(r, radius):
    """Initial separation of a sphere of ``radius`` below its tangent plane at radii r.

    Parameters
    ----------
    r : float or array_like
        Distance from the axis (any length unit; in the contact models, units of a).
    radius : float
        Sphere radius, in the unit of ``r``.

    Returns
    -------
    float or ndarray
        Gap R − (R² − r²)^{1/2}, in the unit of ``r``.
    """
    return radius * (1.0 - np.sqrt(1.0 - (np.asarray(r) / radius) ** 2))


@dataclass(frozen=True)
class ContactState:
    """One load step: approach z, force P (units E1 a²), contact radius a_c and peak
    pressure p0 (units E1), the pressure p at radii r, the loads on each body's surface dofs
    (``forces``, ``forces_2``), the node-wise active set and its iterations, and which
    discretisation gave the answer (``method``: "edge" or "nodal").

    Attributes
    ----------
    approach : float
        Mutual approach z (nondimensional, units of a).
    force : float
        Contact force P (nondimensional, units of E1 a²).
    contact_radius : float
        a_c (nondimensional, units of a).
    peak_pressure : float
        p0 (nondimensional, units of E1).
    radii : ndarray
        Radii of the pressure samples (nondimensional, units of a).
    pressure : ndarray
        Contact pressure there (nondimensional, units of E1).
    forces : ndarray
        Loads on body 1's surface dofs (nondimensional, units of E1 a²).
    forces_2 : ndarray or None
        Loads on body 2's surface dofs; ``None`` against a rigid plane.
    iterations : int
        Iterations of the node-wise active set.
    active : int
        Nodes in contact in the node-wise solution.
    active_set : ndarray
        The node-wise active set (bool per surface node).
    method : str
        "edge" or "nodal".
    """

    approach: float
    force: float
    contact_radius: float
    peak_pressure: float
    radii: np.ndarray
    pressure: np.ndarray
    forces: np.ndarray
    forces_2: np.ndarray | None
    iterations: int
    active: int
    active_set: np.ndarray
    method: str = "edge"


@dataclass
class ContactProblem:
    """Body 1 against a rigid plane (``body2=None``) or against a second sphere.

    Attributes
    ----------
    body1 : ContactBody
        The particle whose contact is solved (radius 1, modulus 1).
    body2 : ContactBody or None
        The second sphere; ``None`` for a rigid plane.
    candidate_radius : float
        Radius of the zone that may come into contact (nondimensional, units of a).
    method : str
        "edge" (the edge-resolved disc) or "nodal".
    pressure_terms : int
        Smooth terms of the edge-resolved pressure, 1–4.
    """

    body1: ContactBody
    body2: ContactBody | None = None
    candidate_radius: float = 0.1
    method: str = "edge"
    pressure_terms: int = PRESSURE_TERMS

    def __post_init__(self):
        check_choice("contact method", self.method, ("edge", "nodal"))
        check_choice("pressure_terms", self.pressure_terms, (1, 2, 3, 4))
        with blas_threads(1):       # many-right-hand-side solves of a modest factor
            self._set_up()

    def _set_up(self):
        rc = check_positive("candidate_radius", self.candidate_radius)
        b1 = self.body1
        self.surface1 = b1.surface(rc)
        self.r = self.surface1.radii
        self.compliance1 = b1.compliance(self.surface1, 1.0)
        self.S1 = self.compliance1.matrix
        self.h = 1.0 - self.surface1.heights                      # at the nodes (node-wise)
        self.S = self.S1.copy()
        self.surface2 = self.compliance2 = self.S2 = self.T2 = None
        if self.body2 is not None:
            R2 = self.body2.radius
            self.surface2 = self.body2.surface(rc / R2, cover=True)
            # body 2 is meshed in its own units (radius R2 a, modulus E2): a force (units
            # E1 a²) is f/(E2 R2²) there, and its displacement times R2 is in units of a
            self.compliance2 = self.body2.compliance(self.surface2, 1.0 / R2)
            self.S2 = self.compliance2.matrix
            self.T2 = self.surface2.matrix(self.r / R2)
            self.h = self.h + R2 * (1.0 - self.surface2.height(self.r / R2))
            self.S = self.S + self.T2 @ self.S2 @ self.T2.T
        self.S = 0.5 * (self.S + self.S.T)
        # vertex radii: the breakpoints of the traces, where quadrature segments must end
        breaks = [self.surface1.starts, self.surface1.ends]
        if self.body2 is not None:
            breaks += [self.surface2.starts * R2, self.surface2.ends * R2]
        self._breaks = np.unique(np.concatenate(breaks))

    def solve(self, approach, active=None, max_iterations=100) -> ContactState:
        """Solve the contact at approach z (over a): the node-wise complementarity problem by
        a primal–dual active set, then (``method = "edge"``) the edge-resolved disc.

        Parameters
        ----------
        approach : float
            Mutual approach z (nondimensional, units of a), > 0.
        active : ndarray, optional
            A node-wise active set to start from (bool per surface node), e.g. the last step's.
        max_iterations : int, optional
            Iterations of the active set before it is an error.

        Returns
        -------
        ContactState
            The load step (nondimensional: lengths over a, stresses over E1).
        """
        z = check_real("approach", approach, lower=0.0)
        with blas_threads(1):       # small dense solves: threads only cost here
            nodal = self._solve_nodal(z, active, max_iterations)
            if self.method == "nodal" or nodal.active == 0:
                return nodal
            return self._solve_edge(z, nodal)

    # -- node-wise -------------------------------------------------------------------------
    def _solve_nodal(self, z, active, max_iterations) -> ContactState:
        lam, _, act, it = solve_lcp(self.S, self.h - z, active, max_iterations)
        if act[-1]:
            raise ParameterError(f"approach z/a = {z:g}: the contact reaches the edge of the "
                                 f"candidate zone r < {self.candidate_radius:g} a; enlarge it")
        force = float(lam.sum())
        if act.any():
            last = int(np.nonzero(act)[0].max())
            # the edge halfway between the last node in contact and the first free one; a
            # Hertz-shaped pressure of the same force (the nodal forces alternate between
            # vertex and midside nodes, so they give no better profile)
            edge = 0.5 * float(self.r[last] + self.r[min(last + 1, len(self.r) - 1)])
            p0 = 1.5 * force / (np.pi * edge**2)
        else:
            edge = p0 = 0.0
        p = p0 * np.sqrt(np.clip(1 - (self.r / max(edge, 1e-300)) ** 2, 0, None))
        forces_2 = None if self.T2 is None else self.T2.T @ lam
        return ContactState(z, force, edge, p0, self.r, p, lam, forces_2, it, int(act.sum()),
                            act, "nodal")

    # -- edge-resolved disc ------------------------------------------------------------------
    def _disc(self, a, z):
        """The Galerkin system on the disc r < a (:func:`disc_system`): coefficients c, the
        loads on each body's surface dofs per basis function (B1, B2) and ∫ φ_j 2πr dr."""
        traces = [(self.surface1.matrix, self.S1)]
        if self.body2 is not None:
            R2 = self.body2.radius
            traces.append((lambda r, edge=None: self.surface2.matrix(
                r / R2, None if edge is None else edge / R2), self.S2))

        def known_gap(r):
            gap0 = sphere_gap(r, self.body1.radius)
            if self.body2 is not None:
                gap0 = gap0 + sphere_gap(r, self.body2.radius)
            return gap0 - z
        c, loads, area = disc_system(a, traces, known_gap, self._breaks, self.pressure_terms)
        return c, loads[0], (loads[1] if len(loads) > 1 else None), area

    _edge_root = staticmethod(edge_root)

    def _solve_edge(self, z, nodal: ContactState) -> ContactState:
        last = int(np.nonzero(nodal.active_set)[0].max())
        r = self.r
        # the edge lies near the last node in contact: start between it and the first free
        # one, widen a node at a time, then geometrically, until the signs differ. Each disc
        # is solved once: brentq asks for the bracket's ends again, and the root is usually
        # its last evaluation.
        discs = {}

        def disc(a):
            if a not in discs:
                discs[a] = self._disc(a, z)
            return discs[a]
        f = lambda a: disc(a)[0][0]
        # never a disc of radius 0 (the pole node): its system is singular
        radii = r.copy()
        radii[0] = 0.5 * r[1]
        try:
            a = self._edge_root(f, radii, last, min(last + 1, len(r) - 1))
        except np.linalg.LinAlgError:
            return self._fallback(nodal, "the disc system is singular (a contact of a node or two)")
        if a is None:
            return self._fallback(nodal, "no contact radius brackets the flat-punch term's zero")
        c, B1, B2, area = disc(a)
        c = c.copy()
        c[0] = 0.0
        rho = np.linspace(0.0, 1.0, 81)
        pressure = np.sqrt(1 - rho**2) * sum(c[k + 1] * rho ** (2 * k) for k in range(len(c) - 1))
        forces = B1.T @ c
        forces_2 = None if B2 is None else B2.T @ c
        # complementarity of the disc solution: no tension on the disc, no overlap outside
        gap = self.h - z + self.S1 @ forces
        if B2 is not None:
            gap = gap + self.T2 @ (self.S2 @ forces_2)
        outside = r > a * 1.001
        if pressure[:-1].min() < -1e-6 * pressure.max() or np.any(gap[outside] < -1e-6 * z):
            return self._fallback(nodal, "the contact is not a disc with a smooth edge")
        if a > r[-1] / 1.001:
            raise ParameterError(f"approach z/a = {z:g}: the contact reaches the edge of the "
                                 f"candidate zone r < {self.candidate_radius:g} a; enlarge it")
        return ContactState(z, float(area @ c), float(a), float(pressure.max()), a * rho, pressure,
                            forces, forces_2, nodal.iterations, nodal.active, nodal.active_set,
                            "edge")

    @staticmethod
    def _fallback(nodal, why):
        warnings.warn(f"contact at z/a = {nodal.approach:g}: {why}; using the node-wise "
                      "solution (contact radius to half a node spacing, a Hertz-shaped pressure)", ValidityWarning,
                      stacklevel=3)
        return nodal

    def displacement(self, state: ContactState, body=1) -> np.ndarray:
        """Displacement dofs of body 1 or 2 (own frame, units of a) at a load step."""
        return self._displacements([state], body)[:, 0]

    def _displacements(self, states, body):
        compliance = self.compliance1 if body == 1 else self.compliance2
        forces = np.column_stack([s.forces if body == 1 else s.forces_2 for s in states])
        return -compliance.displacement(forces)

    def stress(self, state: ContactState, body=1):
        """Recovered stress (over E1) of a body at a load step, as an ElasticSolution."""
        return self.stresses([state], body)[0]

    def stresses(self, states, body=1) -> list:
        """:meth:`stress` at several load steps, their displacements in one block solve and
        their stresses in one projection."""
        from .hertz_loading import ElasticSolution
        b = self.body1 if body == 1 else self.body2
        u = self._displacements(states, body)
        sigma = b.modulus * b.problem.recover_stresses(u)
        return [ElasticSolution(b.problem, s.contact_radius, u[:, j], sigma[j], s.force)
                for j, s in enumerate(states)]


def sphere_on_plane(contact_radii, wall_thickness=1.0, poisson=0.3, order=2,
                    candidate_factor=1.6, method="edge", **mesh_options) -> ContactProblem:
    """A sphere (radius 1, E = 1) against a rigid plane, meshed for the given a_c/a range.

    Parameters
    ----------
    contact_radii : float or sequence of float
        Contact radii a_c/a (–) the mesh is graded for.
    wall_thickness : float, optional
        t/a (–) in (0, 1]: 1 (the default) for a solid sphere.
    poisson : float, optional
        Poisson's ratio ν (–).
    order : int, optional
        Element order, 1 or 2.
    candidate_factor : float, optional
        Radius of the candidate contact zone over the largest contact radius (–).
    method : str, optional
        "edge" or "nodal".
    **mesh_options
        Options of :func:`~powderbreak.fem.meshes.sphere_section` (``elements_per_contact``,
        ``growth``, ...).

    Returns
    -------
    ContactProblem
        The problem, factored (nondimensional: lengths over a, stresses over E).
    """
    radii = tuple(np.atleast_1d(contact_radii))
    sphere = sphere_section(radii, wall_thickness, "quarter", **mesh_options)
    return ContactProblem(ContactBody(sphere, 1.0, 1.0, poisson, order),
                          candidate_radius=candidate_factor * max(radii), method=method)


def two_spheres(contact_radii, radius_ratio=1.0, modulus_ratio=1.0, poisson=(0.3, 0.3),
                walls=(1.0, 1.0), order=2, candidate_factor=1.6, method="edge",
                **mesh_options):
    """Sphere 1 (radius 1, E = 1) against sphere 2 (radius α/a, modulus E2/E1), coaxial.

    Parameters
    ----------
    contact_radii : float or sequence of float
        Contact radii a_c/a (–) the meshes are graded for.
    radius_ratio : float, optional
        α/a (–), the radius of sphere 2 over that of sphere 1.
    modulus_ratio : float, optional
        E2/E1 (–).
    poisson : tuple of float, optional
        Poisson's ratios (ν1, ν2) (–).
    walls : tuple, optional
        (t1/a, t2/α) (–), each in (0, 1]: 1 for a solid sphere.
    order : int, optional
        Element order, 1 or 2.
    candidate_factor : float, optional
        Radius of the candidate contact zone over the largest contact radius (–).
    method : str, optional
        "edge" or "nodal".
    **mesh_options
        Options of :func:`~powderbreak.fem.meshes.sphere_section` (``elements_per_contact``,
        ``growth``, ...).

    Returns
    -------
    ContactProblem
        The problem, factored (nondimensional: lengths over a, stresses over E1).
    """
    radii = tuple(np.atleast_1d(contact_radii))
    alpha = check_positive("radius_ratio", radius_ratio)
    b1 = ContactBody(sphere_section(radii, walls[0], "quarter", **mesh_options), 1.0, 1.0,
                     poisson[0], order)
    b2 = ContactBody(sphere_section(tuple(x / alpha for x in radii),
                                    walls[1], "quarter",
                                    **mesh_options), alpha, modulus_ratio, poisson[1], order)
    return ContactProblem(b1, b2, candidate_radius=candidate_factor * max(radii), method=method)
