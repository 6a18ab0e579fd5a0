r"""A sphere (solid or hollow) loaded by the Hertz pressure at its pole (docs/model.md §7).

The pressure p(r) = p0 (1 − (r/a_c)²)^{1/2} acts on the outer surface around the pole. Two
supports: ``compression`` — two opposite contacts, a quarter section with u_z = 0 on the
equator; ``inertia`` — one contact balanced by the particle's inertia, a half section with the
uniform d'Alembert body force b_z = P/V and the rigid translation removed by fixing u_z at the
opposite pole (the load is self-equilibrated to round-off, so this changes no stress).

Nondimensional inside (a = 1, E = 1, p0 = 1): the stress over p0 depends only on ν, t/a and
a_c/a. :func:`solve_hertz_loading` is the SI entry point.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._validate import check_choice, check_positive, check_real
from ..errors import ParameterError, ValidityWarning
from .. import hertz as hz
from ..hertz import AxisymmetricStress
from . import forms
from .assembly import projection_rhs, stiffness_matrix, stress_at_points, stress_matrices
from .linsolve import factorize, vertex_elimination_keys
from .meshes import SphereMesh, check_resolution, pole_element_size, sphere_section

SUPPORTS = {"compression": "quarter", "inertia": "half"}
#: Hertz's half-space assumption needs a_c ≪ a; beyond this the result is flagged.
HERTZ_VALIDITY = 0.1


#: Largest ν per element order, and where a warning starts, in the pure-displacement
#: formulation (measured against Huber at a_c/a = 0.01: P2 at ν = 0.49 errs by 4 % of p0 in
#: σ_z, at ν = 0.499 by 21 %). P2 above ν = 0.45 switches to the projected formulation (the
#: volumetric strain projected on element-wise constants, i.e. the stable P2–P0 mixed method
#: with the pressure condensed out), which has no such limit.
POISSON_LIMITS = {1: (0.4, 0.45), 2: (0.45, 0.49)}
PROJECTED_ABOVE = 0.45
FORMULATIONS = ("auto", "displacement", "projected")


def _locking_check(order, poisson, formulation):
    if formulation == "projected":
        if order == 1:
            raise ParameterError("formulation = 'projected' needs element_order = 2 (P1–P0 is "
                                 "not stable)")
        return
    warn_above, refuse_above = POISSON_LIMITS[order]
    if poisson > refuse_above:
        raise ParameterError(
            f"poisson_ratio = {poisson:g} with element_order = {order}: the displacement "
            f"formulation locks near incompressibility (volumetric locking); allowed ν ≤ "
            f"{refuse_above:g} for P{order}" + (", use element_order = 2" if order == 1 else ""))
    if poisson > warn_above:
        warnings.warn(f"poisson_ratio = {poisson:g} with P{order}: near-incompressible; the "
                      "stresses carry volumetric-locking errors of several per cent of p0",
                      ValidityWarning, stacklevel=3)


@dataclass
class HertzProblem:
    """Mesh, bases, stiffness and its factorisation for one (mesh, ν, order, support); each
    :meth:`solve` is a new load case on the same factorisation.

    Attributes
    ----------
    sphere : SphereMesh
        The meridian section (nondimensional, outer radius 1).
    poisson : float
        Poisson's ratio ν (–).
    order : int
        Element order, 1 or 2.
    support : str
        "inertia" (half section) or "compression" (quarter section).
    solver : str
        Sparse solver of :func:`~powderbreak.fem.linsolve.factorize`, or "auto".
    formulation : str
        "displacement", "projected" (near-incompressible) or "auto".
    """

    sphere: SphereMesh
    poisson: float
    order: int = 2
    support: str = "inertia"
    solver: str = "auto"
    formulation: str = "auto"
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        from skfem import Basis, ElementTriP0, ElementTriP1, ElementTriP2, ElementVector, asm
        check_choice("element_order", self.order, (1, 2))
        check_choice("formulation", self.formulation, FORMULATIONS)
        if self.formulation == "auto":
            self.formulation = ("projected" if self.order == 2 and self.poisson > PROJECTED_ABOVE
                                else "displacement")
        check_choice("support", self.support, tuple(SUPPORTS))
        check_real("poisson_ratio", self.poisson, lower=-1.0, upper=0.5)
        if SUPPORTS[self.support] != self.sphere.section:
            raise ParameterError(f"support = {self.support!r} needs a {SUPPORTS[self.support]} "
                                 f"section; the mesh is a {self.sphere.section} section")
        _locking_check(self.order, self.poisson, self.formulation)
        mesh = self.sphere.mesh
        elem = ElementTriP2() if self.order == 2 else ElementTriP1()
        self.basis = Basis(mesh, ElementVector(elem), intorder=2 * self.order + 1)
        self.scalar_basis = self.basis.with_element(elem)
        self.lam, self.mu = forms.lame_from_youngpoisson(1.0, self.poisson)
        if self.formulation == "projected":
            # K = A_dev + λ Bᵀ M0⁻¹ B: the volumetric strain enters as its element mean
            self.p0_basis = self.basis.with_element(ElementTriP0())
            self.B = asm(forms.volumetric_coupling, self.basis, self.p0_basis)
            self.m0 = asm(forms.weighted_mass, self.p0_basis).diagonal()
            import scipy.sparse as sp
            self.K = (stiffness_matrix(self.basis, 0.0, self.mu)
                      + self.lam * (self.B.T @ sp.diags(1.0 / self.m0) @ self.B)).tocsr()
        else:
            self.K = stiffness_matrix(self.basis, self.lam, self.mu)
        fixed = [self.basis.get_dofs("axis").all("u^1")]
        if self.support == "compression":
            fixed.append(self.basis.get_dofs("equator").all("u^2"))
        else:
            south = int(np.argmin(np.hypot(mesh.p[0], mesh.p[1] + 1.0)))
            fixed.append(self.basis.nodal_dofs[1, [south]])
        self.fixed = np.unique(np.concatenate(fixed))
        self.free = np.setdiff1d(np.arange(self.basis.N), self.fixed)
        self.volume = float(forms.volume.assemble(self.scalar_basis))

    @property
    def n_dofs(self) -> int:
        return int(self.basis.N)

    def free_solver(self):
        """b ↦ K_ff⁻¹ b on the free dofs (b of length len(free), or a block of columns),
        factored on first use and reused by every later load case."""
        if "K" not in self._cache:
            kff = self.K[self.free][:, self.free]
            keys = vertex_elimination_keys(self.basis)[self.free]
            self._cache["K"], self._cache["solver"] = factorize(kff, self.solver, keys=keys)
        return self._cache["K"]

    def _solve_free(self, rhs):
        x = np.zeros(self.basis.N)
        x[self.free] = self.free_solver()(rhs[self.free])
        return x

    def load_vector(self, pressure, boundary="contact"):
        """Assembled load of ``pressure`` (a function of x) on ``boundary`` and, for the
        ``inertia`` support, the uniform body force that balances it. Returns (f, P) with P
        the force the pressure applies along −z (units p0 a²)."""
        from skfem import FacetBasis, asm
        mesh = self.sphere.mesh
        fb = FacetBasis(mesh, self.basis.elem, facets=mesh.boundaries[boundary], intorder=12)
        f = asm(forms.pressure_load(pressure), fb)
        # Lagrange bases sum to one, so the z-entries of f add up to the z-force.
        z_dofs = np.concatenate([self.basis.nodal_dofs[1]]
                                + ([self.basis.facet_dofs[1]] if self.order == 2 else []))
        total = float(f[z_dofs].sum())
        if self.support == "inertia":
            f = f + asm(forms.body_force_load(-total / self.volume), self.basis)
        return f, -total

    def solve_pressure(self, pressure, boundary="outer") -> "ElasticSolution":
        """Solve for a general pressure on ``boundary`` (for exactness tests)."""
        f, load = self.load_vector(pressure, boundary)
        u = self._solve_free(f)
        return ElasticSolution(self, float("nan"), u, self.recover_stress(u), load)

    def solve(self, contact_radius) -> "ElasticSolution":
        """Solve the Hertz load case a_c/a = ``contact_radius`` (nondimensional, p0 = 1).

        Parameters
        ----------
        contact_radius : float
            a_c/a (–), within the mesh's contact zone and at most 0.5.

        Returns
        -------
        ElasticSolution
            The solution (nondimensional: lengths over a, stresses over p0).

        Warns
        -----
        ValidityWarning
            Above a_c/a = :data:`HERTZ_VALIDITY`, and for the projected formulation on a coarse
            mesh.
        """
        ac = check_real("contact_radius (a_c/a)", contact_radius, lower=0.0, upper=0.5,
                        upper_open=False)
        check_resolution(self.sphere, ac)
        if ac > max(self.sphere.contact_radii) * (1 + 1e-9):
            raise ParameterError(f"contact radius a_c/a = {ac:g} exceeds the mesh's contact "
                                 f"zone ({max(self.sphere.contact_radii):g})")
        if ac > HERTZ_VALIDITY:
            warnings.warn(f"a_c/a = {ac:g} > {HERTZ_VALIDITY:g}: outside Hertz's small-contact "
                          "validity; the prescribed Hertz pressure is no longer the contact "
                          "pressure of a sphere", ValidityWarning, stacklevel=2)
        if self.formulation == "projected" and pole_element_size(self.sphere) > ac / 12:
            warnings.warn("projected (near-incompressible) formulation: its volumetric stress "
                          "converges at first order near the contact, ≈ 2.5 % of p0 with a_c/8 "
                          "elements and 1.4 % with a_c/16; build the mesh with "
                          "elements_per_contact ≥ 16 for 1–2 % accuracy", ValidityWarning,
                          stacklevel=2)
        f, load = self.load_vector(forms.hertz_pressure(ac), "contact")
        u = self._solve_free(f)
        return ElasticSolution(self, ac, u, self.recover_stress(u), load)

    def recover_stresses(self, u):
        """:meth:`recover_stress` of several load cases (the columns of ``u``) at once:
        (cases, 4, scalar dofs). With the displacement formulation, from a second case on
        the four stress matrices G are built once and every case is projected in one block
        solve; a single first case takes the quadrature path of :meth:`recover_stress`."""
        u = np.asarray(u, float)
        if self.formulation != "displacement" or u.shape[1] == 1:
            return np.array([self.recover_stress(col) for col in u.T])
        self._cache["recoveries"] = self._cache.get("recoveries", 0) + u.shape[1]
        return self._project_by_matrices(u)

    def _mass_solver(self):
        """b ↦ M⁻¹b for the scalar (plane-measure) mass matrix, factored once."""
        if "M" not in self._cache:
            from skfem import asm
            self._cache["M"], _ = factorize(asm(forms.plane_mass, self.scalar_basis), "superlu")
        return self._cache["M"]

    def _project_by_matrices(self, u):
        """(cases, 4, scalar dofs) of the displacement columns u through G u (built once)."""
        if "G" not in self._cache:
            self._cache["G"] = stress_matrices(self.basis, self.scalar_basis, self.lam, self.mu)
        k = u.shape[1]
        rhs = np.concatenate([g @ u for g in self._cache["G"]], axis=1)   # (dofs, 4 k)
        return np.asarray(self._mass_solver()(rhs)).reshape(-1, 4, k).transpose(2, 1, 0)

    def recover_stress(self, u):
        """L² projection (plane measure) of σ_r, σ_z, σ_θ, τ_rz onto the scalar basis.

        A first load case projects the stress evaluated at the quadrature points; from the
        second on (a contact curve) the four stress matrices G are built once and each load
        case is a sparse product, G u (the same projection to round-off)."""
        from skfem import asm
        mass = self._mass_solver()
        if self.formulation == "displacement":
            calls = self._cache["recoveries"] = self._cache.get("recoveries", 0) + 1
            if calls == 1:
                rhs = projection_rhs(self.scalar_basis,
                                     stress_at_points(self.basis, u, self.lam, self.mu))
                return mass(rhs.T).T          # the four components in one solve
            return self._project_by_matrices(np.asarray(u, float)[:, None])[0]
        uh = self.basis.interpolate(u)
        extra = {}
        if self.formulation == "projected":
            # the element-mean volumetric strain, smoothed by the same L² projection
            mean = self.p0_basis.interpolate((self.B @ u) / self.m0)
            nodal = mass(asm(forms.projection_rhs, self.scalar_basis, f=mean))
            extra["trace"] = self.scalar_basis.interpolate(nodal)
        return np.array([mass(asm(forms.stress_component(i, self.lam, self.mu),
                                              self.scalar_basis, u=uh, **extra))
                         for i in range(4)])


@dataclass(frozen=True)
class ElasticSolution:
    """One load case, nondimensional throughout (the solver's units; :class:`SISolution`, what
    :func:`solve_hertz_loading` returns, gives it in SI): displacement dofs (units p0 a/E),
    recovered stresses (units p0, rows σ_r, σ_z, σ_θ, τ_rz), the applied force P (units
    p0 a²); contact_radius is a_c/a for a Hertz load (nan otherwise). Its methods take points
    over a and return stresses over p0.

    Attributes
    ----------
    problem : HertzProblem
        The problem solved.
    contact_radius : float
        a_c/a (–) of a Hertz load; nan otherwise.
    displacement : ndarray
        Displacement dofs (nondimensional, units of p0 a/E).
    nodal_stress : ndarray
        (4, nodes) σ_r, σ_z, σ_θ, τ_rz (nondimensional, units of p0).
    force : float
        Applied force P (nondimensional, units of p0 a²).
    """

    problem: HertzProblem
    contact_radius: float
    displacement: np.ndarray
    nodal_stress: np.ndarray
    force: float

    def nodal_field(self, nodes=slice(None)) -> AxisymmetricStress:
        """The recovered stress (over p0) at the scalar basis' nodes (or a subset of them)."""
        sr, sz, st, trz = (c[nodes] for c in self.nodal_stress)
        return AxisymmetricStress(sr, st, sz, trz)

    def vertex_field(self) -> AxisymmetricStress:
        """The recovered stress at the mesh vertices (for maps and VTU output)."""
        return self.nodal_field(self.problem.scalar_basis.nodal_dofs[0])

    def contact_map(self, extent):
        """(vertices (2, n), triangles, von Mises at the vertices): the data of a von Mises map
        of the window r ≤ extent, depth below the pole ≤ extent (over a). A triangle with any
        vertex in the window is kept, so the window is covered to its corners."""
        mesh = self.problem.sphere.mesh
        inside = (mesh.p[0] <= extent) & (1.0 - mesh.p[1] <= extent)
        return mesh.p, mesh.t[:, np.any(inside[mesh.t], axis=0)], self.vertex_field().von_mises()

    def stress_at(self, r, z) -> AxisymmetricStress:
        """Recovered stress (over p0) at points (r, z) of the section (over a)."""
        pts = np.vstack([np.ravel(r), np.ravel(z)]).astype(float)
        probe = self.problem.scalar_basis.probes(pts)
        sr, sz, st, trz = (probe @ c for c in self.nodal_stress)
        shape = np.shape(np.broadcast_arrays(r, z)[0])
        return AxisymmetricStress(sr.reshape(shape), st.reshape(shape), sz.reshape(shape),
                                  trz.reshape(shape))

    def axis_stress(self, depth) -> AxisymmetricStress:
        """Stress on the axis at ``depth`` below the loaded pole (over a)."""
        depth = np.asarray(depth, float)
        return self.stress_at(np.zeros_like(depth), 1.0 - depth)

    def inner_surface_stress(self, polar_angle) -> AxisymmetricStress:
        """Stress just inside the inner surface at polar angles from the loaded pole (rad)."""
        rho = self.problem.sphere.inner_radius * (1 + 1e-9)
        phi = np.asarray(polar_angle, float)
        return self.stress_at(rho * np.sin(phi), rho * np.cos(phi))

    def energy(self) -> float:
        """Strain energy ½ uᵀKu (units p0² a³/E)."""
        u = self.displacement
        return 0.5 * float(u @ (self.problem.K @ u))


def _scaled(stress: AxisymmetricStress, factor: float) -> AxisymmetricStress:
    return AxisymmetricStress(stress.sigma_r * factor, stress.sigma_theta * factor,
                              stress.sigma_z * factor, stress.tau_rz * factor)


@dataclass(frozen=True)
class SISolution:
    """A load case in SI: what :func:`solve_hertz_loading` returns. Points in m, stresses in
    Pa, the force in N, the strain energy in J; ``nondimensional`` is the solver's
    :class:`ElasticSolution` and ``scale`` the factors between the two.

    Attributes
    ----------
    nondimensional : ElasticSolution
        The solution in the solver's units (lengths over a, stresses over p0).
    scale : dict
        Factors to SI: "length" a (m), "stress" p0 (Pa), "displacement" p0 a/E (m), "force"
        p0 a² (N), "energy" p0² a³/E (J).
    """

    nondimensional: ElasticSolution
    scale: dict

    @property
    def force(self) -> float:
        """The applied force P (N)."""
        return self.nondimensional.force * self.scale["force"]

    @property
    def contact_radius(self) -> float:
        """a_c (m) of the Hertz load."""
        return self.nondimensional.contact_radius * self.scale["length"]

    def stress_at(self, r, z) -> AxisymmetricStress:
        """Recovered stress (Pa) at points (r, z) of the section (m, centre at the origin, the
        loaded pole at z = a)."""
        a = self.scale["length"]
        return _scaled(self.nondimensional.stress_at(np.asarray(r, float) / a,
                                                     np.asarray(z, float) / a),
                       self.scale["stress"])

    def axis_stress(self, depth) -> AxisymmetricStress:
        """Stress (Pa) on the axis at ``depth`` (m) below the loaded pole."""
        return _scaled(self.nondimensional.axis_stress(np.asarray(depth, float)
                                                       / self.scale["length"]),
                       self.scale["stress"])

    def energy(self) -> float:
        """Strain energy ½ uᵀKu (J)."""
        return self.nondimensional.energy() * self.scale["energy"]


def exact_force(contact_radius, peak_pressure=1.0):
    """P = (2/3) π a_c² p0, the integral of the Hertz pressure (5.2).

    Parameters
    ----------
    contact_radius : float or array_like
        a_c (m, or units of a in the nondimensional models).
    peak_pressure : float, optional
        p0 (Pa, or 1 in the nondimensional models).

    Returns
    -------
    float or ndarray
        Force P (N; nondimensional: units of p0 a²).
    """
    return 2.0 / 3.0 * np.pi * contact_radius**2 * peak_pressure


def hertz_load_case(radius_1, radius_2, force, material_1, material_2=None):
    """(a_c (m), p0 (Pa)) of two spheres of radii (m) pressed together by ``force`` (N):
    Hertz's (5.4) and (5.2) with the pair's a* and E*; feeds :func:`solve_hertz_loading`.

    Parameters
    ----------
    radius_1 : float
        Radius of sphere 1 (m).
    radius_2 : float
        Radius of body 2 (m); ``inf`` for a plane.
    force : float
        Contact force P (N), > 0.
    material_1 : Material
        Material of sphere 1 (moduli in Pa).
    material_2 : Material or Wall, optional
        Body 2; defaults to ``material_1``.

    Returns
    -------
    contact_radius : float
        a_c (m).
    peak_pressure : float
        p0 (Pa).
    """
    a_star = hz.effective_radius(radius_1, radius_2)
    e_star = hz.effective_modulus_from_pair(material_1, material_2)
    ac = float(hz.contact_radius(check_positive("force", force), a_star, e_star))
    return ac, float(hz.peak_pressure(force, ac))


def solve_hertz_loading(outer_radius, contact_radius, peak_pressure, young_modulus,
                        poisson_ratio, wall_thickness, *, support="inertia",
                        element_order=2, mesh: SphereMesh | None = None, **mesh_options):
    """SI entry point: a sphere of ``outer_radius`` (m) with a wall of ``wall_thickness`` (m;
    the outer radius for a solid sphere), under the Hertz pressure of ``contact_radius`` (m) and
    ``peak_pressure`` (Pa). Returns (solution, scale): the solution in SI
    (:class:`SISolution`: points in m, stresses in Pa, force in N, energy in J; its
    ``nondimensional`` part is the solver's) and the factors between the two: stress p0 (Pa),
    length a (m), displacement p0 a/E (m), force p0 a² (N), energy p0² a³/E (J).

    Parameters
    ----------
    outer_radius : float
        Outer radius a (m).
    contact_radius : float
        Contact radius a_c (m).
    peak_pressure : float
        Peak pressure p0 (Pa).
    young_modulus : float
        Young's modulus E (Pa).
    poisson_ratio : float
        Poisson's ratio ν (–).
    wall_thickness : float
        Wall thickness t (m), in (0, a]: t = a for a solid sphere.
    support : str, optional
        "inertia" (one contact balanced by inertia) or "compression" (two opposite contacts).
    element_order : int, optional
        1 or 2.
    mesh : SphereMesh, optional
        A mesh to use instead of building one (nondimensional, outer radius 1).
    **mesh_options
        Options of :func:`~powderbreak.fem.meshes.sphere_section`.

    Returns
    -------
    solution : SISolution
        The solution in SI (m, Pa, N, J).
    scale : dict
        "stress" (Pa), "length" (m), "displacement" (m), "force" (N) and "energy" (J): the
        factors from the nondimensional solution to SI.
    """
    a = check_positive("outer_radius", outer_radius)
    check_positive("peak_pressure", peak_pressure)
    check_positive("young_modulus", young_modulus)
    if wall_thickness is None:
        raise ParameterError("wall_thickness = None: a wall thickness is a number (m); a solid "
                             f"sphere has t = outer_radius = {a:g} m")
    t = check_positive("wall_thickness", wall_thickness) / a
    if t > 1 + 1e-12:
        raise ParameterError(f"wall_thickness = {wall_thickness:g} m: above the outer radius "
                             f"{a:g} m (t = a is the solid sphere)")
    t = min(t, 1.0)
    ac = check_positive("contact_radius", contact_radius) / a
    if mesh is None:
        mesh = sphere_section((ac,), t, SUPPORTS[support], **mesh_options)
    problem = HertzProblem(mesh, poisson_ratio, element_order, support)
    sol = problem.solve(ac)
    scale = {"stress": peak_pressure, "length": a, "displacement": peak_pressure * a / young_modulus,
             "force": peak_pressure * a**2, "energy": peak_pressure**2 * a**3 / young_modulus}
    return SISolution(sol, scale), scale
