r"""Meridian sections of solid and hollow spheres, graded toward the loaded pole.

The section lies in the (r, z) half-plane r ≥ 0 with the sphere's centre at the origin and
the loaded pole at P = (0, a). ``half``: z ∈ [−a, a] (one contact balanced by inertia);
``quarter``: z ≥ 0 (two opposite contacts, symmetric about the equator).

Grading. A coarse Delaunay mesh of the section is refined (red–green–blue, longest-edge
closure, so element angles stay bounded) until every element's longest edge is below the size
field::

    h*(x) = min(h_max, h_wall, min over a_c of [max(a_c, min(d, k a_c))/n + g · max(0, d − k a_c)])

with d = \|x − P\|: a uniform zone of size a_c/n within a_c of the pole, then elements of size
d/n (n elements per local length) out to k a_c, the zone where stresses are reported (k = 3),
then growth with slope g (a neighbour size ratio of about 1 + g). Refining n therefore refines
the whole zone out to k a_c, and the field there converges with n (with a fixed growth from
a_c it would stall at 1–3 a_c). One mesh serves several contact radii at once, so the
stiffness matrix is factored once for all of them; between two of them (a ratio of at most
k) a contact radius a still has elements of about a/n at its edge, so a load curve is
resolved between its design radii. Hollow walls get at least ``wall_elements`` elements
through the thickness (h_wall = t/wall_elements).

Vertices lie on the circles: every refinement moves new boundary vertices from the chords back
onto the circle. The triangles stay straight-sided; the chord error h²/(8a) is largest where
elements are largest, away from the contact, where it is below 1e-3 a for h_max = 0.09 a, and
at the contact it is (a_c/n)²/(8a), negligible against the discretisation error there.

Boundaries are tagged from the construction (axis r = 0, equator z = 0, outer ρ = a, inner
ρ = a − t), never from facet midpoints, and a check refuses a mesh with an empty boundary.
"""

from __future__ import annotations

import contextlib
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..cache import Memo
from ..errors import ParameterError
from .table_axes import is_solid, wall_ratio
from .._validate import check_choice, check_positive, check_real

SECTIONS = ("half", "quarter")
BOUNDARY_NAMES = ("axis", "equator", "outer", "inner", "contact")
#: Refused beyond this many elements (a few ten thousand unknowns with P2).
MAX_ELEMENTS = 60000


@dataclass(frozen=True)
class SphereMesh:
    """A tagged, graded meridian section (nondimensional: outer radius 1).

    Attributes
    ----------
    mesh : MeshTri
        The scikit-fem mesh with ``boundaries`` axis, outer, contact and (where they exist)
        equator and inner.
    inner_radius : float
        1 − t/a (nondimensional, units of a); 0 for a solid sphere.
    section : str
        'half' or 'quarter'.
    contact_radii : tuple of float
        The a_c/a (–) the grading was built for.
    options : dict
        The grading options it was built with.
    """

    mesh: object
    inner_radius: float
    section: str
    contact_radii: tuple[float, ...]
    options: dict = field(default_factory=dict, compare=False)

    @property
    def hollow(self) -> bool:
        return self.inner_radius > 0

    @property
    def wall_thickness(self) -> float:
        """t/a (1 for a solid sphere)."""
        return 1.0 - self.inner_radius

    def boundary_names(self) -> tuple[str, ...]:
        return tuple(self.mesh.boundaries)


def _coarse_points(inner, section, h0):
    """Points on rings between ``inner`` and 1, on the axis and (quarter) the equator."""
    phi_max = np.pi if section == "half" else np.pi / 2
    t = 1.0 - inner if inner > 0 else 1.0
    n_layers = max(1, int(np.ceil(t / h0)))
    radii = np.linspace(inner, 1.0, n_layers + 1) if inner > 0 else np.linspace(0.0, 1.0, n_layers + 1)
    pts = []
    for rho in radii:
        if rho == 0.0:
            pts.append([0.0, 0.0])
            continue
        n = max(2, int(np.ceil(rho * phi_max / min(h0, 1.5 * t))))
        phi = np.linspace(0.0, phi_max, n + 1)
        pts += list(zip(rho * np.sin(phi), rho * np.cos(phi)))
    p = np.array(pts).T
    p[0, np.abs(p[0]) < 1e-14] = 0.0
    p[1, np.abs(p[1]) < 1e-14] = 0.0
    return p


def _coarse_mesh(inner, section, h0):
    from scipy.spatial import Delaunay

    from ._trimesh import TriMesh
    p = _coarse_points(inner, section, h0)
    tri = Delaunay(p.T).simplices.T
    c = p[:, tri].mean(axis=1)
    keep = np.hypot(c[0], c[1]) > inner                     # drop the hole of a hollow sphere
    e1, e2 = p[:, tri[1]] - p[:, tri[0]], p[:, tri[2]] - p[:, tri[0]]
    area = 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0])
    keep &= area > 1e-12
    return TriMesh(p, np.ascontiguousarray(tri[:, keep]))


def boundary_vertices(t) -> np.ndarray:
    """The vertices on edges that belong to one triangle only: the boundary of a
    triangulation, as ``Mesh.boundary_nodes`` finds it, from integer edge keys (skfem builds
    every facet first, the dearest part of a refinement pass).

    Parameters
    ----------
    t : ndarray
        (3, elements) vertex indices of the triangles (–).

    Returns
    -------
    ndarray
        The boundary vertices' indices (–), sorted.
    """
    n = int(t.max()) + 1
    edges = np.sort(np.concatenate([t[[0, 1]], t[[1, 2]], t[[0, 2]]], axis=1), axis=0)
    keys, counts = np.unique(edges[0].astype(np.int64) * n + edges[1], return_counts=True)
    once = keys[counts == 1]
    return np.unique(np.concatenate([once // n, once % n]))


def _project_boundary(mesh, inner):
    """Move boundary vertices off the axis and equator back onto their circle."""
    p = mesh.p.copy()
    nodes = boundary_vertices(mesh.t)
    x, z = p[0, nodes], p[1, nodes]
    rho = np.hypot(x, z)
    on_line = (x == 0.0) | (z == 0.0)
    target = np.where(rho < 0.5 * (1.0 + inner), inner, 1.0) if inner > 0 else np.ones_like(rho)
    move = ~on_line & (rho > 0)
    p[:, nodes[move]] *= (target[move] / rho[move])
    return type(mesh)(np.ascontiguousarray(p), mesh.t)


def size_field(x, contact_radii, elements_per_contact, growth, fine_zone, max_size, wall_size,
               wall_thickness=1.0):
    """h*(x) of the module docstring at points x (2, N); nondimensional. ``wall_size`` applies
    within 5 t of the pole; farther away the wall keeps at least two elements (size 2 ×
    ``wall_size``, capped at t/2).

    Parameters
    ----------
    x : ndarray
        (2, N) points (r, z) (nondimensional, units of a).
    contact_radii : sequence of float
        a_c/a (–).
    elements_per_contact : float
        n (–).
    growth : float
        g (–).
    fine_zone : float
        k (–), in units of a_c.
    max_size : float
        Largest element size (nondimensional, units of a).
    wall_size : float
        Element size through the wall (nondimensional, units of a); inf for a solid sphere.
    wall_thickness : float, optional
        t/a (–).

    Returns
    -------
    ndarray
        (N,) target element size (nondimensional, units of a).
    """
    d = np.hypot(x[0], x[1] - 1.0)
    h = np.full(x.shape[1], max_size)
    for ac in contact_radii:
        zone = fine_zone * ac
        h = np.minimum(h, np.maximum(ac, np.minimum(d, zone)) / elements_per_contact
                       + growth * np.maximum(0.0, d - zone))
    far_wall = min(2.0 * wall_size, 0.5 * wall_thickness)
    return np.minimum(h, np.where(d < 5.0 * wall_thickness, wall_size, far_wall))


def _longest_edge(mesh):
    p, t = mesh.p, mesh.t
    e = [np.hypot(*(p[:, t[i]] - p[:, t[j]])) for i, j in ((0, 1), (1, 2), (0, 2))]
    return np.max(e, axis=0)


def _snap_contact_edges(mesh, radii):
    """Move the outer vertex nearest to each contact edge r = a_c onto it (along the circle),
    where that is a small move, so that the Hertz pressure's square-root edge falls on a
    vertex and the load integrates to quadrature accuracy."""
    p = mesh.p.copy()
    nodes = mesh.boundary_nodes()
    top = nodes[(np.abs(np.hypot(p[0, nodes], p[1, nodes]) - 1.0) < 1e-12) & (p[1, nodes] > 0)
                & (p[0, nodes] > 0)]
    h = _longest_edge(mesh)
    for ac in radii:
        phi = np.arcsin(ac)
        k = top[np.argmin(np.abs(np.arctan2(p[0, top], p[1, top]) - phi))]
        local = h[np.any(mesh.t == k, axis=0)].min()
        if np.hypot(p[0, k] - np.sin(phi), p[1, k] - np.cos(phi)) < 0.3 * local:
            p[:, k] = np.sin(phi), np.cos(phi)
    return type(mesh)(np.ascontiguousarray(p), mesh.t)


def tag_boundaries(mesh, inner, section, contact_radius):
    """Tag the boundary facets from the geometry the mesh was built on (exact coordinates).

    Parameters
    ----------
    mesh : MeshTri
        The section (nondimensional, outer radius 1).
    inner : float
        Inner radius (nondimensional, units of a); 0 for a solid sphere.
    section : str
        'half' or 'quarter'.
    contact_radius : float
        a_c/a (–) of the loaded zone, the largest design radius.

    Returns
    -------
    MeshTri
        The mesh with its ``boundaries``.
    """
    f = mesh.facets[:, mesh.boundary_facets()]
    ids = mesh.boundary_facets()
    x, z = mesh.p[0, f], mesh.p[1, f]
    rho = np.hypot(x, z)
    axis = np.all(x == 0.0, axis=0)
    equator = np.all(z == 0.0, axis=0) & ~axis
    tol = 1e-9
    outer = np.all(np.abs(rho - 1.0) < tol, axis=0) & ~axis & ~equator
    inner_b = (np.all(np.abs(rho - inner) < tol, axis=0) & ~axis & ~equator) if inner > 0 \
        else np.zeros_like(outer)
    unknown = ~(axis | equator | outer | inner_b)
    if unknown.any():
        raise RuntimeError(f"{unknown.sum()} boundary facets belong to no named boundary")
    contact = outer & (np.min(x, axis=0) < contact_radius) & (np.max(z, axis=0) > 0)
    tags = {"axis": ids[axis], "outer": ids[outer], "contact": ids[contact]}
    if section == "quarter":
        tags["equator"] = ids[equator]
    if inner > 0:
        tags["inner"] = ids[inner_b]
    empty = [name for name, facets in tags.items() if len(facets) == 0]
    if empty:
        raise RuntimeError(f"mesh boundaries {empty} are empty; a load or support there would "
                           "silently assemble to zero")
    return mesh.with_boundaries(tags)


def sphere_section(contact_radii, wall_thickness=1.0, section="half", *,
                   elements_per_contact=8, growth=0.5, fine_zone=3.0, max_size=0.09,
                   wall_elements=4) -> SphereMesh:
    """Build a graded meridian section of a sphere of outer radius 1 (see
    :func:`build_sphere_section`); each argument set is built once per process and kept in
    the disk cache (a scene's own, :func:`~powderbreak.cache.run_cache`), so repeated calls
    return the same (immutable) mesh.

    Parameters
    ----------
    contact_radii : float or sequence of float
        a_c/a values (–), each in [1e-5, 0.5], the mesh must resolve.
    wall_thickness : float, optional
        t/a (–) in (0, 1]: 1 (the default) for a solid sphere.
    section : str, optional
        'half' (one contact, inertia) or 'quarter' (two opposite contacts).
    elements_per_contact : float, optional
        n (–): element size a_c/n at the contact.
    growth : float, optional
        g (–): size growth slope away from the fine zone (neighbour ratio ≈ 1 + g), in [0, 1].
    fine_zone : float, optional
        k (–): radius of the zone graded as max(a_c, d)/n around the pole, in units of a_c.
    max_size : float, optional
        Largest element size (nondimensional, units of a).
    wall_elements : int, optional
        Elements through the wall of a hollow sphere, ≥ 2.

    Returns
    -------
    SphereMesh
        The tagged section (nondimensional, outer radius 1).
    """
    key = (tuple(float(x) for x in np.atleast_1d(contact_radii)),
           wall_ratio(wall_thickness), section,
           float(elements_per_contact), float(growth), float(fine_zone), float(max_size),
           int(wall_elements))
    return MESHES.get(key, lambda: _cached_build(key))


#: meshes built in this process, by every argument of the build (a mesh is never modified
#: once built, and the build is deterministic): a bounded memo that saves the disk read, not
#: a result of its own
MESHES = Memo(maxsize=64)


def _cached_build(key):
    import hashlib
    import json

    from ..cache import code_fingerprint, run_cache
    cache = run_cache()
    digest = hashlib.sha256(json.dumps([repr(key), code_fingerprint()]).encode()).hexdigest()[:24]
    mesh = cache.load("sphere-mesh", digest)
    if mesh is None:
        radii, wall, section, n, growth, zone, hmax, wall_elements = key
        mesh = build_sphere_section(radii, wall, section, elements_per_contact=n, growth=growth,
                                    fine_zone=zone, max_size=hmax, wall_elements=wall_elements)
        cache.store("sphere-mesh", digest, mesh)
    return mesh


def build_sphere_section(contact_radii, wall_thickness=1.0, section="half", *,
                         elements_per_contact=8, growth=0.5, fine_zone=3.0, max_size=0.09,
                         wall_elements=4) -> SphereMesh:
    """Build a graded meridian section of a sphere of outer radius 1.

    Parameters
    ----------
    contact_radii : float or sequence of float
        a_c/a values (–), each in [1e-5, 0.5], the mesh must resolve.
    wall_thickness : float, optional
        t/a (–) in (0, 1]: 1 (the default) for a solid sphere.
    section : str, optional
        'half' (one contact, inertia) or 'quarter' (two opposite contacts).
    elements_per_contact : float, optional
        n (–): element size a_c/n at the contact.
    growth : float, optional
        g (–): size growth slope away from the fine zone (neighbour ratio ≈ 1 + g), in [0, 1].
    fine_zone : float, optional
        k (–): radius of the zone graded as max(a_c, d)/n around the pole, in units of a_c.
    max_size : float, optional
        Largest element size (nondimensional, units of a).
    wall_elements : int, optional
        Elements through the wall of a hollow sphere, ≥ 2.

    Returns
    -------
    SphereMesh
        The tagged section (nondimensional, outer radius 1).
    """
    check_choice("section", section, SECTIONS)
    radii = tuple(float(check_real("contact_radius (a_c/a)", ac, lower=1e-5, upper=0.5,
                                   lower_open=False, upper_open=False))
                  for ac in np.atleast_1d(contact_radii))
    if not radii:
        raise ParameterError("contact_radii: give at least one a_c/a")
    t = wall_ratio(wall_thickness)
    hollow = not is_solid(t)
    t = t if hollow else 1.0
    inner = 1.0 - t if hollow else 0.0
    check_positive("elements_per_contact", elements_per_contact)
    check_real("growth", growth, lower=0.0, upper=1.0, upper_open=False)
    if hollow and wall_elements < 2:
        raise ParameterError(f"wall_elements = {wall_elements!r}: allowed 2 or more")
    wall_size = t / wall_elements if hollow else np.inf
    with _quiet_skfem():
        mesh = _coarse_mesh(inner, section, min(max_size, 0.25, 2 * wall_size))
        mesh = _project_boundary(mesh, inner)
        mesh = _refine(mesh, inner, radii, elements_per_contact, growth, fine_zone, max_size,
                       wall_size, t)
        mesh = _snap_contact_edges(mesh, radii)
        mesh = tag_boundaries(mesh, inner, section, max(radii))
    return SphereMesh(mesh, inner, section, radii,
                      dict(elements_per_contact=elements_per_contact, growth=growth,
                           fine_zone=fine_zone, max_size=max_size, wall_elements=wall_elements))


@contextlib.contextmanager
def _quiet_skfem():
    """scikit-fem logs a note on array layout for every mesh over 1000 vertices."""
    log = logging.getLogger("skfem")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def _refine(mesh, inner, radii, elements_per_contact, growth, fine_zone, max_size, wall_size, t):
    for _ in range(200):
        target = size_field(mesh.p[:, mesh.t].mean(axis=1), radii, elements_per_contact, growth,
                            fine_zone, max_size, wall_size, t)
        marked = np.nonzero(_longest_edge(mesh) > target)[0]
        if marked.size == 0:
            break
        if mesh.t.shape[1] > MAX_ELEMENTS:
            raise ParameterError(
                f"mesh for a_c/a = {min(radii):g}, t/a = {t:g} needs more than {MAX_ELEMENTS} "
                "elements; coarsen elements_per_contact or growth")
        mesh = _project_boundary(mesh.refined(marked), inner)
    if mesh.t.shape[1] > MAX_ELEMENTS:
        raise ParameterError(
            f"mesh for a_c/a = {min(radii):g}, t/a = {t:g} has {mesh.t.shape[1]} elements, more "
            f"than {MAX_ELEMENTS}; coarsen elements_per_contact or growth")
    return mesh


def refine_uniformly(sphere: SphereMesh, times: int = 1) -> SphereMesh:
    """Split every element into four ``times`` times, moving new boundary vertices back onto
    the circles and re-tagging the boundaries (for uniform-refinement convergence studies).

    Parameters
    ----------
    sphere : SphereMesh
        The section to refine.
    times : int, optional
        Rounds of refinement.

    Returns
    -------
    SphereMesh
        The refined section.
    """
    mesh = sphere.mesh
    with _quiet_skfem():
        for _ in range(times):
            mesh = _project_boundary(type(mesh)(mesh.p, mesh.t).refined(), sphere.inner_radius)
        mesh = tag_boundaries(mesh, sphere.inner_radius, sphere.section, max(sphere.contact_radii))
    return SphereMesh(mesh, sphere.inner_radius, sphere.section, sphere.contact_radii,
                      sphere.options)


def cylinder_section(radius=1.0, height=1.0, divisions=4):
    """The meridian section [0, radius] × [0, height] of a solid cylinder, a regular triangle
    mesh, boundaries ``axis`` (R = 0), ``outer`` (R = radius), ``bottom`` (Z = 0) and ``top``
    (Z = height) tagged from the grid: the body of the homogeneous-deformation oracles
    (uniaxial and equibiaxial stretch, docs/model.md §10).

    Parameters
    ----------
    radius : float, optional
        Cylinder radius (nondimensional).
    height : float, optional
        Cylinder height (nondimensional).
    divisions : int, optional
        Grid cells along each side (two triangles each).

    Returns
    -------
    skfem.MeshTri
        The tagged section.
    """
    from ._trimesh import TriMesh
    check_positive("radius", radius)
    check_positive("height", height)
    n = int(divisions)
    if n < 1:
        raise ParameterError(f"divisions = {divisions!r}: allowed 1 or more")
    with _quiet_skfem():
        m = TriMesh.init_tensor(np.linspace(0.0, radius, n + 1), np.linspace(0.0, height, n + 1))
        f = m.facets[:, m.boundary_facets()]
        x, z = m.p[0, f], m.p[1, f]
        ids = m.boundary_facets()
        tags = {"axis": ids[np.all(x == 0.0, axis=0)], "outer": ids[np.all(x == radius, axis=0)],
                "bottom": ids[np.all(z == 0.0, axis=0)], "top": ids[np.all(z == height, axis=0)]}
    return m.with_boundaries(tags)


# --- meshio round trip ----------------------------------------------------------------------

#: file suffix → meshio format of the mesh files written and read back (the tags survive
#: these: VTU/VTK cell data, gmsh 2.2 physical groups with their names)
MESH_FORMATS = {".vtu": "vtu", ".vtk": "vtk", ".msh": "gmsh22"}


def mesh_format(path) -> str:
    """The meshio format for ``path``'s suffix, or a :class:`ParameterError` naming the
    suffixes allowed.

    Parameters
    ----------
    path : str or Path
        A mesh file name: .vtu, .vtk or .msh.

    Returns
    -------
    str
        The meshio format name.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in MESH_FORMATS:
        raise ParameterError(f"mesh file {str(path)!r}: suffix {suffix or '(none)'!r} is not "
                             f"one of {', '.join(MESH_FORMATS)} (VTU, legacy VTK, gmsh 2.2)")
    return MESH_FORMATS[suffix]


def write_mesh(sphere: SphereMesh, path: str | Path) -> Path:
    """Write the mesh with its boundary tags (meshio): VTU, legacy VTK or gmsh 2.2 by the
    suffix (:data:`MESH_FORMATS`); atomically (temporary file, then rename).

    Parameters
    ----------
    sphere : SphereMesh
        The section; its coordinates are written as they are (nondimensional, units of a).
    path : str or Path
        The file to write.

    Returns
    -------
    Path
        The path written.
    """
    import meshio
    path = Path(path)
    fmt = mesh_format(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    m = sphere.mesh
    # One line cell per boundary facet, tagged by name; a contact facet is also an outer one,
    # so it carries the contact id and is read back into both.
    facet_tag = {}
    for i, name in enumerate(BOUNDARY_NAMES, start=1):
        for f in m.boundaries.get(name, ()):
            facet_tag[int(f)] = i
    facets = np.array(sorted(facet_tag), dtype=np.int64)
    cells = [("triangle", m.t.T.astype(np.int64)), ("line", m.facets[:, facets].T.astype(np.int64))]
    tags = [np.zeros(m.t.shape[1], dtype=np.int64),
            np.array([facet_tag[f] for f in facets], dtype=np.int64)]
    points = np.column_stack([m.p.T, np.zeros(m.p.shape[1])])
    if fmt.startswith("gmsh"):
        out = meshio.Mesh(points, cells, cell_data={"gmsh:physical": tags,
                                                    "gmsh:geometrical": tags},
                          field_data={n: np.array([i, 1]) for i, n in
                                      enumerate(BOUNDARY_NAMES, start=1)})
    else:
        out = meshio.Mesh(points, cells, cell_data={"boundary_id": tags})
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    try:
        out.write(tmp, file_format=fmt)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_mesh(path: str | Path) -> SphereMesh:
    """Read a mesh written by :func:`write_mesh` (or any meshio file with the same
    ``boundary_id`` line cells) back into a tagged :class:`SphereMesh`.

    The inner radius and the section are read off the geometry and the tags; the contact
    radii from the extent of the contact boundary.

    Parameters
    ----------
    path : str or Path
        A .vtu, .vtk or .msh file (nondimensional coordinates, outer radius 1).

    Returns
    -------
    SphereMesh
        The tagged section.
    """
    import meshio

    from ._trimesh import TriMesh
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"mesh file {str(path)!r} does not exist")
    fmt = mesh_format(path)
    try:
        raw = meshio.read(path, file_format=fmt)
    except Exception as exc:      # meshio raises many kinds on a damaged or foreign file
        raise ParameterError(f"mesh file {str(path)!r} cannot be read as {fmt}: "
                             f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
                             ) from None
    tri = [c.data for c in raw.cells if c.type == "triangle"]
    if not tri:
        raise ParameterError(f"mesh file {str(path)!r} has no triangles")
    with _quiet_skfem():
        mesh = TriMesh(np.ascontiguousarray(raw.points[:, :2].T), np.ascontiguousarray(tri[0].T))
    key = {tuple(sorted(f)): i for i, f in enumerate(mesh.facets.T)}
    groups = {}
    tag_name = next((k for k in ("boundary_id", "gmsh:physical") if k in raw.cell_data), None)
    if tag_name is None:
        raise ParameterError(f"mesh file {str(path)!r} has no boundary tags (cell data "
                             "'boundary_id' or gmsh physical groups); write it with "
                             "`powderbreak mesh`")
    for block, ids in zip(raw.cells, raw.cell_data[tag_name]):
        if block.type == "line":
            for f, i in zip(block.data, ids):
                groups.setdefault(BOUNDARY_NAMES[int(i) - 1], []).append(key[tuple(sorted(f))])
    if "contact" in groups:
        groups["outer"] = groups.get("outer", []) + groups["contact"]
    tags = {name: np.array(sorted(v), dtype=np.int64) for name, v in groups.items()}
    missing = {"axis", "outer", "contact"} - set(tags)
    if missing:
        raise ParameterError(f"mesh file {str(path)!r} lacks the boundaries {sorted(missing)}")
    def radius_of(name):
        nodes = np.unique(mesh.facets[:, tags[name]])
        return float(np.median(np.hypot(*mesh.p[:, nodes])))
    inner = radius_of("inner") if "inner" in tags else 0.0
    contact_nodes = np.unique(mesh.facets[:, tags["contact"]])
    section = "quarter" if "equator" in tags else "half"
    return SphereMesh(mesh.with_boundaries(tags), inner, section,
                      (float(mesh.p[0, contact_nodes].max()),))


def pole_element_size(sphere: SphereMesh) -> float:
    """Longest edge of the elements touching the loaded pole (over a).

    Parameters
    ----------
    sphere : SphereMesh
        The section.

    Returns
    -------
    float
        Element size at the pole (nondimensional, units of a).
    """
    m = sphere.mesh
    pole = np.argmin(np.hypot(m.p[0], m.p[1] - 1.0))
    return float(_longest_edge(m)[np.any(m.t == pole, axis=0)].max())


def check_resolution(sphere: SphereMesh, contact_radius: float, minimum: float = 3.0) -> None:
    """Refuse a load case whose contact radius the mesh cannot resolve (fewer than
    ``minimum`` elements across a_c at the pole).

    Parameters
    ----------
    sphere : SphereMesh
        The section.
    contact_radius : float
        a_c/a (–) of the load case.
    minimum : float, optional
        Elements across a_c required (–).

    Raises
    ------
    ParameterError
        When the contact radius is not resolved.
    """
    h = pole_element_size(sphere)
    if contact_radius < minimum * h:
        raise ParameterError(
            f"contact radius a_c/a = {contact_radius:g} is not resolved by this mesh: the "
            f"elements at the pole are {h:.3g} across, at most a_c/{minimum:g} is needed; "
            "build the mesh for this contact radius")
