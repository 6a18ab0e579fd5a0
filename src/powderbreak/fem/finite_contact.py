r"""Frictionless contact at finite strain: a sphere pressed by a rigid plane (docs/model.md §10).

The quarter section of a sphere of radius 1 (u_z = 0 on the equator, u_r = 0 on the axis)
meets the plane z = 1 − z_p, z_p the approach. One model covers three problems:

* **a sphere between two rigid platens** (single-particle compression): z_p = δ/2, the total
  platen displacement δ, force F on each platen;
* **two equal spheres**: by symmetry their contact surface stays a plane at every strain
  (frictionless), so each presses the plane by half the mutual approach;
* **a sphere against a rigid wall**.

The contact condition is taken on the deformed surface, node by node: the current height
Z + u_z of every outer-surface node stays at or below the plane, a bound on u_z
(:mod:`powderbreak.fem.newton`), exact for a flat obstacle. The contact force at node c is
μ_c = −f_int,c ≥ 0; their sum is the force F.

From each converged level:

* the **contact radius** a_c (current configuration): the gap g of the first two free nodes
  outside the last node in contact, read with the edge asymptotics of a smooth frictionless
  contact g ∝ (r − a_c)^{3/2} (Johnson §3.4), kept between the last node in contact and the
  first free one;
* the **contact pressure**: the nodal forces μ projected on the surface's own shape functions
  in the current configuration, M p = μ with M_ij = ∫ N_i N_j 2πr dr over the facets in
  contact (the recovery docs/model.md §7 asks for; dividing by tributary areas oscillates
  with P2); p0 its largest value;
* the **Cauchy stress** σ = J⁻¹PFᵀ recovered at the nodes: the largest von Mises stress and
  the largest principal tension, the latter as in the linear model
  (:func:`powderbreak.fem.energy.edge_tension`: σ1 outside the contact fitted by A/r² + B/r
  over 1.5–3 a_c, evaluated at a_c, or the largest nodal σ1 away from the edge);
* the **stored energy** Π (= ∫F dz_p at equilibrium: the energy balance the tests check).

Lengths are in units of the sphere radius a, stresses in units of Young's modulus E.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._threads import blas_threads
from .._validate import check_choice, check_real
from ..errors import ConvergenceError, ParameterError, ValidityWarning
from ..hertz import AxisymmetricStress
from .contact import PRESSURE_TERMS
from .energy import EDGE_WINDOW, LoadCurve, outside_edge_zone
from .finite_strain import FiniteStrainBody
from .hyperelastic import Hyperelastic, neo_hookean
from .meshes import SphereMesh, sphere_section
from .newton import RTOL, Constraints, Step, continuation

#: Gap, as a fraction of the approach, above which a node inside the contact counts as lifted
#: off the plane (a ring): far above the round-off at which a flattened cap's inactive nodes
#: sit (1e-7 of it), far below any gap that changes the force.
RING_GAP = 1e-5


@dataclass(frozen=True)
class LevelQuantities:
    """What every converged level of a finite-strain contact reports (nondimensional:
    lengths over a, stresses over E, forces over E a², energies over E a³); the load curve
    (:meth:`ContactPath.load_curve`) reads these.

    Attributes
    ----------
    approach : float
        Approach (units of a): the plane's z_p, or the centres' z of a pair.
    force : float
        Contact force F (units of E a²).
    contact_radius : float
        a_c in the current configuration (units of a).
    peak_pressure : float
        Largest contact pressure (units of E).
    energy : float
        Stored energy Π of the sections' bodies of revolution (units of E a³).
    von_mises : float
        Largest von Mises stress of the particle (units of E); nan where fields were not
        computed.
    tension : float
        Largest principal tension of the particle (units of E); nan where fields were not
        computed.
    active : int
        Nodes in contact.
    ring : bool
        The contact is not a disc about the pole (a shell that has turned inward).
    iterations : int
        Newton iterations of the level.
    method : str
        "edge" (the edge-resolved step from the node-wise level) or "nodal".
    nodal_force : float
        F of the node-wise level (units of E a²).
    nodal_energy : float
        Π of the node-wise level (units of E a³): with ``nodal_force`` an equilibrium path,
        dΠ/dz = F.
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
    method: str
    nodal_force: float
    nodal_energy: float


#: the scale of :func:`contact_scale` that each nondimensional level quantity is in
LEVEL_SCALES = {"approach": "length", "force": "force", "contact_radius": "length",
                "peak_pressure": "stress", "energy": "energy", "von_mises": "stress",
                "tension": "stress", "nodal_force": "force", "nodal_energy": "energy"}


def contact_scale(radius: float, young_modulus: float) -> dict:
    """Factors from the finite-strain models' units to SI.

    Parameters
    ----------
    radius : float
        Particle radius a (m).
    young_modulus : float
        Young's modulus E (Pa).

    Returns
    -------
    dict
        "length" a (m), "stress" E (Pa), "force" E a² (N), "energy" E a³ (J).
    """
    a = check_real("radius", radius, lower=0.0, lower_open=True)
    e = check_real("young_modulus", young_modulus, lower=0.0, lower_open=True)
    return {"length": a, "stress": e, "force": e * a**2, "energy": e * a**3}


@dataclass(frozen=True)
class SILoadCurve:
    """A finite-strain contact path in SI (:meth:`ContactPath.in_si`): per level the approach
    and the contact radius (m), the force (N), the largest contact pressure, von Mises stress
    and tension (Pa) and the stored energy (J); ``scale`` the factors from the solver's
    units (:func:`contact_scale`)."""

    approach: np.ndarray
    force: np.ndarray
    contact_radius: np.ndarray
    peak_pressure: np.ndarray
    energy: np.ndarray
    von_mises: np.ndarray
    tension: np.ndarray
    scale: dict


@dataclass(frozen=True)
class ContactLevel(LevelQuantities):
    """One converged level of a sphere against the plane: :class:`LevelQuantities`, and

    Attributes
    ----------
    u : ndarray
        Displacement dofs (units of a).
    """

    u: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class ContactPath:
    """A finite-strain contact curve: every converged level (targets and the steps between
    them, ascending), and which of them are the requested targets.

    Attributes
    ----------
    levels : tuple of ContactLevel
        All converged levels, ascending in approach.
    targets : tuple of int
        Indices into ``levels`` of the requested approaches.
    stats : dict
        Newton's counters (iterations, assemblies, steps, ...).
    stopped : str or None
        Why the path ends before its last target (a solve that does not converge: a shell
        buckling, an element turning inside out), when it was asked to return what it has.
    """

    levels: tuple
    targets: tuple
    stats: dict = field(default_factory=dict, compare=False)
    stopped: str | None = None

    def __len__(self):
        return len(self.levels)

    def array(self, name, targets_only=False) -> np.ndarray:
        """The attribute ``name`` of every level (or of the targets) as an array."""
        levels = [self.levels[i] for i in self.targets] if targets_only else self.levels
        return np.array([getattr(lv, name) for lv in levels], dtype=float)

    def in_si(self, radius: float, young_modulus: float,
              targets_only: bool = False) -> SILoadCurve:
        """The path in SI for one particle: the levels are nondimensional (lengths over a,
        stresses over E, forces over E a², energies over E a³), one path for every particle
        of its t/a and ν.

        Parameters
        ----------
        radius : float
            Particle radius a (m).
        young_modulus : float
            Young's modulus E (Pa).
        targets_only : bool, optional
            Only the requested approaches, not the steps between them.

        Returns
        -------
        SILoadCurve
            Lengths in m, the force in N, stresses in Pa, the energy in J.
        """
        scale = contact_scale(radius, young_modulus)
        si = {name: self.array(name, targets_only) * scale[LEVEL_SCALES[name]]
              for name in ("approach", "force", "contact_radius", "peak_pressure", "energy",
                           "von_mises", "tension")}
        return SILoadCurve(**si, scale=scale)

    def load_curve(self, targets_only=False) -> LoadCurve:
        """The path as a :class:`~powderbreak.fem.energy.LoadCurve` (the failure crossing and
        energy functions of the linear model read it)."""
        a = lambda k: self.array(k, targets_only)
        return LoadCurve(a("approach"), a("force"), a("contact_radius"), a("peak_pressure"),
                         a("von_mises"), a("tension"), a("iterations"), a("energy"))


@dataclass(frozen=True)
class _Edge:
    u: np.ndarray
    radius: float
    force: float
    p0: float


@dataclass
class PlaneContact:
    """A sphere (radius 1, E = 1) pressed by a rigid plane at finite strain (module
    docstring).

    Attributes
    ----------
    sphere : SphereMesh
        The quarter section (nondimensional, outer radius 1).
    material : Hyperelastic
        The material (moduli over E).
    order : int
        Element order, 1 or 2.
    formulation : str
        "displacement", "mixed" or "auto" (:class:`~powderbreak.fem.finite_strain.FiniteStrainBody`).
    """

    sphere: SphereMesh
    material: Hyperelastic
    order: int = 2
    formulation: str = "auto"

    def __post_init__(self):
        if self.sphere.section != "quarter":
            raise ParameterError("finite-strain contact with a plane needs a quarter section "
                                 f"(symmetric about the equator); got a {self.sphere.section} "
                                 "section")
        self.body = FiniteStrainBody(self.sphere.mesh, self.material, self.order,
                                     self.formulation)
        b = self.body.basis
        fixed = np.concatenate([self.body.dofs("axis", "u_r"), self.body.dofs("equator", "u_z")])
        self.fixed = np.unique(fixed)
        z_dofs = np.setdiff1d(self.body.dofs("outer", "u_z"), self.fixed)
        x = b.doflocs[:, z_dofs]
        polar = np.arctan2(x[0], x[1])
        order = np.argsort(polar, kind="stable")
        #: the bounded z-dofs of the outer surface, sorted from the pole to the equator
        self.z_dofs = z_dofs[order]
        self.reference = x[:, order]                       # (R, Z) of each
        # the r-dof of the same node: nodes share their location across components
        r_dofs = self.body.dofs("outer", "u_r")
        key = {tuple(np.round(b.doflocs[:, d], 14)): d for d in r_dofs}
        self.r_dofs = np.array([key.get(tuple(np.round(p, 14)), -1) for p in self.reference.T])
        self._surface_facets()
        self._cache = {}

    def _surface_facets(self):
        """The outer facets as (lo, hi, mid) indices into ``z_dofs`` (mid: −1 for P1), sorted
        from the pole."""
        m, b = self.sphere.mesh, self.body.basis
        facets = m.boundaries["outer"]
        index = {int(d): i for i, d in enumerate(self.z_dofs)}
        rows = []
        for f in facets:
            v = m.facets[:, f]
            ends = [index.get(int(b.nodal_dofs[1, k]), -1) for k in v]
            mid = index.get(int(b.facet_dofs[1, f]), -1) if self.order == 2 else -1
            ends = sorted(ends)
            if ends[0] < 0:          # a facet ending on the equator node (fixed u_z): skip it
                continue
            rows.append((ends[0], ends[1], mid))
        self.facets = np.array(sorted(rows))

    def constraints(self, approach) -> Constraints:
        """The supports and the plane z = 1 − z_p at approach z_p (units of a)."""
        return Constraints(self.fixed, np.zeros(len(self.fixed)), self.z_dofs,
                           (1.0 - approach) - self.reference[1])

    # -- solving -----------------------------------------------------------------------------
    def solve(self, approaches, fields=True, rtol=None, partial=False, until="end",
              **options) -> ContactPath:
        """Press the plane through ``approaches`` (ascending, units of a), recording every
        converged level (Newton's steps included).

        Parameters
        ----------
        approaches : array_like
            Plane approaches z_p (units of a), > 0, ascending.
        fields : bool, optional
            Recover the Cauchy stress at each level (von Mises, tension).
        rtol : float, optional
            Newton's tolerance; default :data:`~powderbreak.fem.newton.RTOL`.
        partial : bool, optional
            Where the solve stops converging before the last approach, return the levels
            reached (``stopped`` says why) instead of raising the ConvergenceError.
        until : str, optional
            "end" (the last approach) or "ring": end at the first level whose contact is a
            ring, where a shell has turned inward (beyond it a real shell buckles out of
            symmetry, which this axisymmetric model cannot follow; ``stopped`` says so).
        **options
            Options of :func:`~powderbreak.fem.newton.continuation` (``max_step``, ...).

        Returns
        -------
        ContactPath
            The levels (nondimensional).
        """
        z = np.asarray(approaches, float)
        if z.size == 0 or np.any(z <= 0) or np.any(np.diff(z) <= 0):
            raise ParameterError("approaches must be positive and ascending")
        if z[-1] >= 0.6:
            raise ParameterError(f"approach z/a = {z[-1]:g}: at most 0.6 (a platen strain "
                                 "δ/2a of 60 %)")
        check_choice("until", until, ("end", "ring"))
        return follow(self, z, fields, rtol, partial, until, options)

    def level(self, step: Step, fields=True) -> ContactLevel:
        """The contact quantities of one converged Newton level: the node-wise solution,
        then the edge-resolved step from it (:meth:`edge_resolved`) where the contact is a
        disc."""
        res, c = step.result, step.constraints
        mu = res.contact_forces(c)
        u, active = res.u, res.active
        nodal_force, nodal_energy = float(mu.sum()), self.body.energy(u)
        radius, ring = self._contact_radius(u, active, c)
        method, force, p0, energy = "nodal", nodal_force, float("nan"), nodal_energy
        edge = None if ring or active.sum() < 3 else self.edge_resolved(
            u, mu, active, step.parameter, res.compliance)
        if edge is not None:
            method, u, radius, force, p0 = "edge", edge.u, edge.radius, edge.force, edge.p0
            energy = self.body.energy(u)
        else:
            p0 = self._peak_pressure(u, mu, active)
        vm = s1 = float("nan")
        if fields and active.any():
            vm, s1 = self._field_maxima(u, radius)
        return ContactLevel(step.parameter, force, radius, p0, energy, vm, s1,
                            int(active.sum()), ring, res.iterations, method, nodal_force,
                            nodal_energy, u)

    def edge_resolved(self, u, mu, active, approach, compliance=None, *, gap=None,
                      variables=None, dofs=None):
        """The edge-resolved contact one Newton step from the node-wise level u (the linear
        model's discretisation, docs/model.md §7, about the deformed state).

        The pressure on the current disc r < a is p = √(1 − ρ²)(c₁ + c₂ρ²) (the flat-punch
        term c₀ = 0 fixes a), its loads replace the nodal forces μ, and the gap moments
        vanish on the disc, all linearised at u with the consistent tangent K(u) (contact
        dofs free): the surface compliance S = E K⁻¹ Eᵀ of the z-dofs near the contact, the
        gap without contact loads g_N − T S μ, and the displacement step K⁻¹ Eᵀ(μ − Bᵀc). The
        terms dropped (the loads' and the moments' dependence on the surface's own motion in
        the step) multiply the node-wise level's gap on the disc or the step's lateral
        motion there, both small: the step's own error is second order in the node-to-edge
        correction (a percent). ``compliance`` is Newton's last factor (its bounded dofs are
        ``z_dofs``, its tangent that of the last iterate that computed one, a converged step
        away from u, or more where the last steps were held or chord steps on an older
        factor: the difference is of the order of those iterates' corrections, near the
        tolerance); without it, K(u) is factored here.

        Another obstacle than the plane (body 2 of a pair, :mod:`powderbreak.fem.finite_pair`)
        gives ``gap``, the gap at each surface node at the level (units of a), ``variables``,
        the solver's unknowns the step applies to, and ``dofs``, the bounded unknowns of the
        surface nodes (their compliance the pair's relative one): the disc's known gap is then
        the nodes' gap with their forces removed, interpolated on the facets.

        Returns ``None`` (the caller keeps the node-wise level) where the step's contact is
        not a disc with a smooth edge, or no edge brackets.
        """
        from .contact import Surface
        from .linsolve import condensed_inverse, vertex_elimination_keys
        r_now, z_now = self.current_surface(u)
        last = int(np.nonzero(active)[0].max())
        reach = max(1.6 * r_now[last], r_now[min(last + 4, len(r_now) - 1)])
        facets = self.facets[r_now[self.facets[:, 1]] <= reach]
        m = int(facets[:, :2].max()) + 1
        if gap is None:
            gap = (1.0 - approach) - z_now
            variables, dofs = u, self.z_dofs
        if m >= min(len(r_now) - 1, len(dofs)):
            return None
        E = dofs[:m]
        if compliance is None and variables is not u:
            return None
        if compliance is None:
            from .newton import _constrained
            K, _ = self.body.linearise(u)
            held = np.zeros(self.body.n_dofs, bool)
            held[self.fixed] = True
            if "keys" not in self._cache:
                self._cache["keys"] = vertex_elimination_keys(self.body.basis)
            compliance = condensed_inverse(_constrained(K, held), self.z_dofs,
                                           keys=self._cache["keys"])
        S = compliance.block[:m, :m]
        local = facets if self.order == 2 else facets[:, :2]
        surface = Surface(E, r_now[:m], z_now[:m], r_now[facets[:, 0]], r_now[facets[:, 1]],
                          z_now[facets[:, 0]], z_now[facets[:, 1]], local,
                          r_now[facets[:, 2]] if self.order == 2 else None)
        lifted = gap[:m] - S @ mu[:m]            # the gap with the nodal forces removed

        def known_gap(r):
            return surface.matrix(r) @ lifted
        breaks = np.unique(np.concatenate([surface.starts, surface.ends]))
        radii = r_now[:m].copy()
        radii[0] = 0.5 * radii[1]
        # Hertz's profile and one more term first; a shell flattened under the plane presses
        # a profile that needs more (the check below rejects what a basis cannot hold)
        for terms in range(PRESSURE_TERMS, 5):
            edge = self._disc_step(variables, mu, approach, compliance, surface, E,
                                   known_gap, breaks, radii, last, terms, S.shape[0],
                                   gap[:m], r_now[:m])
            if edge is not None:
                return edge
        return None

    def _disc_step(self, u, mu, approach, compliance, surface, E, known_gap, breaks, radii,
                   last, terms, m, node_gap, node_radii):
        """The edge-resolved step with ``terms`` smooth pressure terms; None where it fails."""
        from .contact import disc_system, edge_root
        S = compliance.block[:m, :m]
        discs = {}

        def disc(a):
            if a not in discs:
                discs[a] = disc_system(a, [(surface.matrix, S)], known_gap, breaks, terms)
            return discs[a]
        try:
            a = edge_root(lambda x: disc(x)[0][0], radii, last, last + 1)
        except np.linalg.LinAlgError:
            return None
        if a is None:
            return None
        c, (B,), area = disc(a)
        c = c.copy()
        c[0] = 0.0
        rho = np.linspace(0.0, 1.0, 81)
        pressure = np.sqrt(1 - rho**2) * sum(c[k + 1] * rho ** (2 * k) for k in range(len(c) - 1))
        rhs = np.zeros(len(u))
        rhs[E] = mu[:m] - B.T @ c                # the loads' change on E (along −z)
        du = compliance.solve(rhs)
        gap = node_gap - du[E]
        outside = node_radii > a * 1.001
        if pressure[:-1].min() < -1e-6 * pressure.max() or np.any(gap[outside] < -1e-6 * approach):
            return None
        return _Edge(u + du, float(a), float(area @ c), float(pressure.max()))

    # -- reading a level ------------------------------------------------------------------------
    def current_surface(self, u):
        """(r, z) now of the bounded surface nodes, sorted from the pole."""
        r = self.reference[0] + np.where(self.r_dofs >= 0, u[np.maximum(self.r_dofs, 0)], 0.0)
        return r, self.reference[1] + u[self.z_dofs]

    def _is_ring(self, u, active, c) -> bool:
        """Whether a node-wise contact (sorted from the pole) is not a disc about it: some
        node between the pole and the outermost node in contact stands off the plane by
        more than :data:`RING_GAP` of the approach (a flattened cap's inactive nodes sit at
        round-off, 1e-7 of it)."""
        idx = np.nonzero(active)[0]
        if not idx.size:
            return False
        inside = np.arange(idx.max() + 1)
        gap = c.upper[inside] - u[self.z_dofs[inside]]
        approach = 1.0 - self.reference[1][0] - c.upper[0]
        return bool(np.any(gap[~active[inside]] > RING_GAP * approach))

    def _contact_radius(self, u, active, c):
        if not active.any():
            return 0.0, False
        r, _ = self.current_surface(u)
        idx = np.nonzero(active)[0]
        ring = self._is_ring(u, active, c)
        k = int(idx.max())
        if k + 2 >= len(r):
            raise ParameterError("the contact reaches the equator of the section")
        gap = c.upper[k + 1:k + 3] - u[self.z_dofs[k + 1:k + 3]]
        r1, r2 = r[k + 1], r[k + 2]
        edge = r1
        if np.all(gap > 0) and gap[1] > gap[0]:
            q = (gap[0] / gap[1]) ** (2.0 / 3.0)
            edge = (r1 - q * r2) / (1.0 - q)
        return float(np.clip(edge, r[k], r1)), ring

    def _peak_pressure(self, u, mu, active):
        """The largest contact pressure of a node-wise level (the fallback where the
        edge-resolved step does not apply, e.g. a ring contact): a node's force over its
        consistent tributary area ∫ N 2πr dr in the current configuration, for P2 the
        midside nodes of the facets in contact (the vertices' shares alternate and vanish at
        the pole, where 2πr does), for P1 the vertices in contact, each summed over both of
        its facets. On a solid sphere at a_c/a = 0.04–0.1 it is 1.7–0.5 % below the
        edge-resolved p0 (P2: the midside sits off the axis)."""
        if not active.any():
            return 0.0
        r, _ = self.current_surface(u)
        g, w = np.polynomial.legendre.leggauss(6)
        t, w = 0.5 * (g + 1.0), 0.5 * w
        if self.order == 2:
            f = self.facets[active[self.facets[:, 0]] & active[self.facets[:, 1]]]
            if len(f) == 0:
                f = self.facets[active[self.facets[:, 0]] | active[self.facets[:, 1]]]
            N = np.stack([(1 - t) * (1 - 2 * t), t * (2 * t - 1), 4 * t * (1 - t)])
            dN = np.stack([4 * t - 3, 4 * t - 1, 4 - 8 * t])
            rq, dr = r[f] @ N, np.abs(r[f] @ dN)
            node, area = f[:, 2], (N[2] * 2 * np.pi * rq * dr * w).sum(axis=1)
        else:
            f = self.facets[:, :2]
            N, dN = np.stack([1 - t, t]), np.stack([-np.ones_like(t), np.ones_like(t)])
            rq, dr = r[f] @ N, np.abs(r[f] @ dN)
            share = np.stack([(N[j] * 2 * np.pi * rq * dr * w).sum(axis=1) for j in (0, 1)], 1)
            area = np.zeros(len(r))
            np.add.at(area, f, share)
            node = np.nonzero(active)[0]
            area = area[node]
        return float(np.max(mu[node] / np.where(area > 0, area, np.inf)))

    def vtu_bytes(self, level: ContactLevel, *, radius: float, young_modulus: float) -> bytes:
        """A level's field as VTU bytes on the deformed configuration, in SI units
        (:func:`~powderbreak.fem.output.deformed_vtu_bytes`) for a particle of ``radius``
        (m) and Young's modulus ``young_modulus`` (Pa)."""
        from .output import deformed_vtu_bytes
        return deformed_vtu_bytes(self.body, level.u, self.cauchy(level.u), length=radius,
                                  stress=young_modulus)

    def cauchy(self, u) -> AxisymmetricStress:
        """The recovered Cauchy stress (units of E) at the scalar nodes (reference places)."""
        sr, sz, st, trz = self.body.recover_cauchy(u)
        return AxisymmetricStress(sr, st, sz, trz)

    def _field_maxima(self, u, radius):
        """(largest von Mises, largest principal tension) of a level (units of E): the
        tension the larger of the edge fit and the nodal σ1 outside the edge zone, which
        includes a shell's inner wall under the load however wide the contact."""
        s = self.cauchy(u)
        vm = float(s.von_mises().max())
        sb = self.body.scalar_basis
        x = sb.doflocs + self.body.nodal_displacement(u)
        away = outside_edge_zone(x, radius, x[1].max())
        s1 = float(s.principal()[away, 0].max(initial=-np.inf))
        return vm, max(s1, self._edge_tension(u, s, radius))

    def _edge_tension(self, u, s, radius):
        """σ1 at the contact edge from the surface field outside it: A/r² + B/r fitted over
        1.5–3 a_c (current radii) and evaluated at a_c (the linear model's reading)."""
        r_now, _ = self.current_surface(u)
        lo, hi = EDGE_WINDOW[0] * radius, EDGE_WINDOW[1] * radius
        if hi >= r_now.max():
            return -np.inf
        # reference points on the facets (chords: inside the mesh) at those current radii
        f = self.facets
        ends_r = r_now[f[:, [0, 1]]]
        targets = np.linspace(lo, hi, 33)
        pts, rs = [], []
        for rt in targets:
            k = np.nonzero((ends_r.min(axis=1) <= rt) & (ends_r.max(axis=1) >= rt))[0]
            if k.size == 0:
                continue
            a, b = f[k[0], 0], f[k[0], 1]
            t = (rt - r_now[a]) / (r_now[b] - r_now[a])
            X = self.reference[:, a] + t * (self.reference[:, b] - self.reference[:, a])
            pts.append(X * (1 - 1e-12))
            rs.append(rt)
        if len(pts) < 8:
            return -np.inf
        pts = np.array(pts).T
        probe = self.body.scalar_basis.probes(pts)
        field = AxisymmetricStress(probe @ s.sigma_r, probe @ s.sigma_theta, probe @ s.sigma_z,
                                   probe @ s.tau_rz)
        s1 = field.principal()[:, 0]
        rs = np.array(rs)
        (A, B), *_ = np.linalg.lstsq(np.column_stack([1 / rs**2, 1 / rs]), s1, rcond=None)
        return float(A / radius**2 + B / radius)


def follow(problem, approaches, fields, rtol, partial, until, options,
           limit=None) -> ContactPath:
    """The continuation of a contact problem through its approaches: every converged level,
    ending at the first ring (``until="ring"``, its onset bisected, :func:`_ring_onset`) or,
    with ``partial``, where the solve stops converging (:meth:`PlaneContact.solve`).

    Parameters
    ----------
    problem : PlaneContact or SpherePair
        Its ``body``, ``constraints``, ``level`` and ``_is_ring``.
    approaches : ndarray
        Approaches (units of a), positive and ascending.
    fields : bool
        Recover the stress fields at each level.
    rtol : float or None
        Newton's tolerance (–); ``None``: :data:`~powderbreak.fem.newton.RTOL`.
    partial : bool
        Return what converged where the solve stops converging.
    until : str
        "end" or "ring".
    options : dict
        Options of :func:`~powderbreak.fem.newton.continuation`.
    limit : callable, optional
        Step ↦ why the model ends there (str), or None: the path ends before that level.

    Returns
    -------
    ContactPath
        The levels (nondimensional).
    """
    rtol = RTOL if rtol is None else rtol
    steps: list[Step] = []
    stats: dict = {}
    stopped = None
    beyond = []

    def stop(step):
        why = limit(step) if limit is not None else None
        if why:
            beyond.append(why)
            return True
        return until == "ring" and problem._is_ring(step.result.u, step.result.active,
                                                    step.constraints)
    with blas_threads(1):
        try:
            continuation(problem.body, problem.constraints, approaches, rtol=rtol,
                         on_step=steps.append, stop=stop, stats=stats, **options)
            if beyond:
                steps.pop()
                stopped = beyond[0]
                if not partial or not steps:
                    raise ParameterError(stopped)
            elif "stopped_at" in stats:
                if len(steps) > 1:
                    steps[-2:] = _ring_onset(problem, steps[-2], steps[-1], rtol, stats)
                stopped = (f"the contact became a ring at z/a = {steps[-1].parameter:.4g} "
                           "(the shell turned inward)")
        except ConvergenceError as exc:
            if not partial or not steps:
                raise
            stopped = str(exc)
        levels = [problem.level(s, fields) for s in steps]
    targets = tuple(i for i, s in enumerate(steps)
                    if np.any(np.abs(s.parameter - approaches) <= 1e-12 * approaches))
    if any(lv.ring for lv in levels):
        warnings.warn("the contact has become a ring (the shell turned inward): the "
                      "axisymmetric model follows it, but a real shell may buckle out of "
                      "symmetry first", ValidityWarning, stacklevel=3)
    return ContactPath(tuple(levels), targets, stats, stopped)


def _ring_onset(problem, disc: Step, ring: Step, rtol, stats, halvings=6) -> list:
    """The levels either side of where the contact turns into a ring, the interval between
    two converged levels halved ``halvings`` times (each a Newton solve from the
    interpolated state): the onset to 1/64 of the step, so that a curve ending there does
    not move with the step sequence."""
    from .newton import _Factorizer, newton
    factorize = _Factorizer(problem.body)
    for _ in range(halvings):
        t = 0.5 * (disc.parameter + ring.parameter)
        c = problem.constraints(t)
        start = 0.5 * (disc.result.u + ring.result.u)
        res = newton(problem.body, start, c, disc.result.active, rtol=rtol,
                     factorize=factorize, stats=stats)
        if not res.converged:
            break
        middle = Step(t, res, c)
        if problem._is_ring(res.u, res.active, c):
            ring = middle
        else:
            disc = middle
    return [disc, ring]


def sphere_against_plane(contact_radii, wall_thickness=1.0, poisson=0.3, *,
                         material="neo_hookean", order=2, formulation="auto",
                         material_options=None, **mesh_options) -> PlaneContact:
    """A sphere (radius 1, E = 1), solid or hollow, against a rigid plane at finite strain.

    Parameters
    ----------
    contact_radii : float or sequence of float
        Contact radii a_c/a (–) the mesh is graded for (as in the linear models).
    wall_thickness : float, optional
        t/a (–) in (0, 1]: 1 (the default) for a solid sphere.
    poisson : float, optional
        Poisson's ratio ν (–) of the linearisation.
    material : str, optional
        "neo_hookean" or "mooney_rivlin" (:mod:`powderbreak.fem.hyperelastic`).
    order : int, optional
        Element order, 1 or 2.
    formulation : str, optional
        "displacement", "mixed" or "auto".
    material_options : dict, optional
        Options of the material (Mooney–Rivlin's ``second_fraction``).
    **mesh_options
        Options of :func:`~powderbreak.fem.meshes.sphere_section`.

    Returns
    -------
    PlaneContact
        The model (nondimensional: lengths over a, stresses over E, forces over E a²,
        energies over E a³); its paths convert to SI with :meth:`ContactPath.in_si`
        (factors from :func:`contact_scale`).
    """
    from .hyperelastic import material as make_material
    radii = tuple(np.atleast_1d(contact_radii))
    check_real("poisson_ratio", poisson, lower=-1.0, upper=0.5)
    mat = make_material(material, 1.0, poisson, **(material_options or {}))
    sphere = sphere_section(radii, wall_thickness, "quarter", **mesh_options)
    return PlaneContact(sphere, mat, order, formulation)


__all__ = ["ContactLevel", "ContactPath", "LEVEL_SCALES", "LevelQuantities", "PlaneContact",
           "SILoadCurve", "contact_scale", "follow", "sphere_against_plane", "neo_hookean"]
