"""Graded sphere sections: tags, geometry, grading, size bounds, meshio round trip."""

import numpy as np
import pytest

from powderbreak.errors import ParameterError
from powderbreak.fem.meshes import (MAX_ELEMENTS, pole_element_size, read_mesh, refine_uniformly,
                                    sphere_section, tag_boundaries, write_mesh)

CASES = [((1e-4,), 1.0, "half"), ((0.05,), 1.0, "quarter"), ((0.3,), 1.0, "half"),
         ((0.01, 0.05), 0.4, "half"), ((0.002,), 0.02, "quarter")]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"ac{c[0]}-t{c[1]}-{c[2]}")
def sphere(request):
    return sphere_section(*request.param)


def test_named_boundaries_are_non_empty(sphere):
    names = set(sphere.boundary_names())
    assert {"axis", "outer", "contact"} <= names
    assert ("equator" in names) == (sphere.section == "quarter")
    assert ("inner" in names) == sphere.hollow
    assert all(len(f) > 0 for f in sphere.mesh.boundaries.values())


def test_vertices_lie_on_the_circles(sphere):
    m = sphere.mesh
    for name, radius in (("outer", 1.0), ("inner", sphere.inner_radius)):
        if name in m.boundaries:
            nodes = np.unique(m.facets[:, m.boundaries[name]])
            np.testing.assert_allclose(np.hypot(*m.p[:, nodes]), radius, atol=1e-14)
    axis = np.unique(m.facets[:, m.boundaries["axis"]])
    assert np.all(m.p[0, axis] == 0.0)


def test_chord_error_is_small(sphere):
    # straight-sided triangles: the chord sags h²/(8a) below the circle
    m = sphere.mesh
    f = m.facets[:, m.boundaries["outer"]]
    h = np.hypot(*(m.p[:, f[0]] - m.p[:, f[1]]))
    assert (h**2 / 8).max() < 1.1e-3
    pole = f[:, (np.min(m.p[0, f], axis=0) < sphere.contact_radii[0]) & (m.p[1, f[0]] > 0.5)]
    h_pole = np.hypot(*(m.p[:, pole[0]] - m.p[:, pole[1]]))
    assert (h_pole**2 / 8).max() < 1e-3 * sphere.contact_radii[0] ** 2


def test_grading_resolves_the_contact(sphere):
    ac = min(sphere.contact_radii)
    h = pole_element_size(sphere)
    assert ac / 16 <= h <= ac / 4            # element size about a_c/8 at the contact
    assert sphere.mesh.t.shape[1] < MAX_ELEMENTS


def test_neighbour_size_ratio_is_bounded(sphere):
    m = sphere.mesh
    p, t = m.p, m.t
    h = np.max([np.hypot(*(p[:, t[i]] - p[:, t[j]])) for i, j in ((0, 1), (1, 2), (0, 2))], axis=0)
    f2t = m.f2t[:, m.f2t[1] >= 0]
    assert np.max(h[f2t[0]] / h[f2t[1]]) < 3.0


def test_thin_wall_has_elements_through_the_thickness():
    s = sphere_section((0.002,), 0.02, "half")
    m = s.mesh
    c = m.p[:, m.t].mean(axis=1)
    h = np.max([np.hypot(*(m.p[:, m.t[i]] - m.p[:, m.t[j]])) for i, j in ((0, 1), (1, 2), (0, 2))], axis=0)
    near = np.hypot(c[0], c[1] - 1) < 5 * 0.02
    assert h[near].max() <= 0.02 / 4 * 1.0001      # four elements through the wall near the load
    assert h.max() <= 0.02 / 2 * 1.0001            # at least two everywhere


def test_meshio_round_trip(tmp_path):
    s = sphere_section((0.01, 0.05), 0.4, "quarter")
    back = read_mesh(write_mesh(s, tmp_path / "m.vtu"))
    np.testing.assert_array_equal(back.mesh.p, s.mesh.p)
    np.testing.assert_array_equal(back.mesh.t, s.mesh.t)
    for name, facets in s.mesh.boundaries.items():
        np.testing.assert_array_equal(np.sort(back.mesh.boundaries[name]), np.sort(facets))
    assert back.section == "quarter" and back.inner_radius == pytest.approx(0.6)
    assert back.contact_radii[0] >= 0.05


def test_bad_mesh_requests_are_refused(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        read_mesh(tmp_path / "none.vtu")
    with pytest.raises(ParameterError, match=r"contact_radius \(a_c/a\) = 1e-06"):
        sphere_section((1e-6,))
    with pytest.raises(ParameterError, match="more than 60000"):
        sphere_section((0.01,), 0.02, elements_per_contact=200)
    s = sphere_section((0.05,))          # a half section has no equator to tag
    with pytest.raises(RuntimeError, match=r"\['equator'\] are empty"):
        tag_boundaries(s.mesh, 0.0, "quarter", 0.05)


def test_uniform_refinement_keeps_geometry_and_tags():
    s = sphere_section((0.3,), 0.4, "quarter", elements_per_contact=1, max_size=0.4, wall_elements=2)
    r = refine_uniformly(s, 2)
    assert r.mesh.t.shape[1] == 16 * s.mesh.t.shape[1]
    nodes = np.unique(r.mesh.facets[:, r.mesh.boundaries["inner"]])
    np.testing.assert_allclose(np.hypot(*r.mesh.p[:, nodes]), 0.6, atol=1e-14)


def test_built_meshes_are_kept_in_the_run_s_cache_or_nowhere(tmp_path):
    """The stage runner points derived data at the run's cache: a mesh is stored there (and
    found there, equal, by a fresh process's build), and a run without a cache stores none."""
    from powderbreak.cache import using_cache
    from powderbreak.fem import meshes
    args = ((0.0431,), 0.377)                  # an argument set no other test builds
    with using_cache(tmp_path / "run"):
        mesh = meshes.sphere_section(*args, elements_per_contact=2, max_size=0.3)
    stored = list((tmp_path / "run").glob("sphere-mesh-*.pkl"))
    assert len(stored) == 1
    meshes.MESHES.clear()                     # as a new process would start
    with using_cache(tmp_path / "run"):
        again = meshes.sphere_section(*args, elements_per_contact=2, max_size=0.3)
    assert np.array_equal(again.mesh.p, mesh.mesh.p) and again is not mesh
    meshes.MESHES.clear()
    with using_cache(tmp_path / "off", enabled=False):
        meshes.sphere_section(*args, elements_per_contact=2, max_size=0.3)
    assert not (tmp_path / "off").exists() or not list((tmp_path / "off").iterdir())


@pytest.mark.parametrize("wall", [1.0, 0.05])
def test_boundary_vertices_are_skfem_s_boundary_nodes(wall):
    from powderbreak.fem.meshes import boundary_vertices, build_sphere_section
    mesh = build_sphere_section((0.02, 0.1), wall, elements_per_contact=4).mesh
    assert np.array_equal(boundary_vertices(mesh.t), np.sort(mesh.boundary_nodes()))


@pytest.mark.parametrize("sort", [True, False])
def test_trimesh_facets_are_skfem_s(sort):
    """The integer-key facets of TriMesh equal MeshTri1's np.unique over index columns,
    order, element-to-facet map and the unsorted variant included, on a graded section and a
    scrambled Delaunay mesh; refinement keeps the type."""
    from scipy.spatial import Delaunay
    from skfem import MeshTri1

    from powderbreak.fem._trimesh import TriMesh
    from powderbreak.fem.meshes import build_sphere_section
    graded = build_sphere_section((0.02, 0.1), 0.05, elements_per_contact=4).mesh
    assert type(graded) is TriMesh
    rng = np.random.default_rng(2)
    p = rng.uniform(size=(2, 300))
    t = Delaunay(p.T).simplices.T[::-1][:, rng.permutation(len(Delaunay(p.T).simplices))]
    for mesh in (graded, TriMesh(p, np.ascontiguousarray(t), sort_t=False)):
        ours = TriMesh.build_entities(mesh.t, mesh.elem.refdom.facets, sort=sort)
        theirs = MeshTri1.build_entities(mesh.t, mesh.elem.refdom.facets, sort=sort)
        for a, b in zip(ours, theirs):
            assert a.dtype == b.dtype and np.array_equal(a, b)
    assert type(graded.refined()) is TriMesh


def test_trimesh_saves_through_skfem(tmp_path):
    """skfem's own export (Mesh.save, to_meshio) takes the subclass as a triangle mesh."""
    from skfem import MeshTri1

    from powderbreak.fem.meshes import build_sphere_section
    mesh = build_sphere_section((0.05,), 1.0, elements_per_contact=2).mesh
    mesh.save(tmp_path / "section.vtk")
    back = MeshTri1.load(tmp_path / "section.vtk")
    np.testing.assert_allclose(back.p, mesh.p)
    assert np.array_equal(back.t, mesh.t)


def test_the_mesh_memo_cannot_change_a_result(tmp_path):
    """A mesh from the process memo is the mesh a fresh build gives, and a stress solved on
    it is bit-identical whether the memo held it or was empty (a new process)."""
    from powderbreak.cache import using_cache
    from powderbreak.fem import meshes
    from powderbreak.fem.hertz_loading import solve_hertz_loading
    args, kw = ((0.0517,), 0.311), dict(elements_per_contact=2, max_size=0.3)
    with using_cache(tmp_path, enabled=False):
        memoised = meshes.sphere_section(*args, **kw)
        assert meshes.sphere_section(*args, **kw) is memoised            # kept
        fresh = meshes.build_sphere_section(*args, **kw)
        assert np.array_equal(memoised.mesh.p, fresh.mesh.p)
        assert np.array_equal(memoised.mesh.t, fresh.mesh.t)
        solve = lambda: solve_hertz_loading(outer_radius=1.0, contact_radius=0.0517,
                                            peak_pressure=1.0, young_modulus=1.0,
                                            poisson_ratio=0.3, wall_thickness=0.311,
                                            elements_per_contact=2, max_size=0.3)[0]
        warm = solve().axis_stress([0.0, 0.05]).sigma_z
        meshes.MESHES.clear()
        cold = solve().axis_stress([0.0, 0.05]).sigma_z
    assert np.array_equal(warm, cold)
