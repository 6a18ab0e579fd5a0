"""VTU output for ParaView: SI units, quadratic cells that keep the mid-side values, a stress
tensor consistent with its components, named boundaries."""

import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

from powderbreak.fem.hertz_loading import SUPPORTS, HertzProblem
from powderbreak.fem.meshes import sphere_section
from powderbreak.fem.output import hertz_scales, vtu_bytes

A, E, NU, AC = 5e-5, 1e7, 0.3, 0.1


@pytest.fixture(scope="module", params=[1, 2], ids=["P1", "P2"])
def written(request):
    mesh = sphere_section((AC,), 1.0, SUPPORTS["inertia"], elements_per_contact=4)
    sol = HertzProblem(mesh, NU, request.param, "inertia").solve(AC)
    scales = hertz_scales(A, AC, E, NU)
    content = vtu_bytes(sol, **scales)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "f.vtu"
        path.write_bytes(content)
        vtu = meshio.read(path)
    return request.param, sol, scales, content, vtu


def test_scales_are_hertz():
    # p0 = 2E*(a_c/a)/π for a sphere on a rigid plane (5.1)-(5.3)
    s = hertz_scales(A, AC, E, NU)
    assert s["stress"] == pytest.approx(2 * E / (1 - NU**2) * AC / np.pi, rel=1e-14)
    assert s["displacement"] == pytest.approx(s["stress"] * A / E, rel=1e-14)


def test_cells_keep_every_node(written):
    order, sol, _, _, vtu = written
    kinds = [c.type for c in vtu.cells]
    assert kinds[0] == ("triangle6" if order == 2 else "triangle")
    assert set(kinds[1:]) == {"line3" if order == 2 else "line"}
    assert len(vtu.points) == sol.problem.scalar_basis.N     # P2: vertices and mid-sides
    tri = vtu.cells[0].data
    if order == 2:
        # VTK triangle6: mid-side nodes of edges (0,1), (1,2), (2,0), in that order
        for k, (i, j) in {3: (0, 1), 4: (1, 2), 5: (2, 0)}.items():
            mid = 0.5 * (vtu.points[tri[:, i]] + vtu.points[tri[:, j]])
            np.testing.assert_allclose(vtu.points[tri[:, k]], mid, rtol=0, atol=1e-12 * A)


def test_fields_are_si_and_match_the_solution_at_every_node(written):
    _, sol, scales, _, vtu = written
    # lengths in metres: the outer surface is the sphere of radius a
    assert np.hypot(vtu.points[:, 0], vtu.points[:, 1]).max() == pytest.approx(A, rel=1e-12)
    # every node's value (mid-sides included) is the recovered field there, in Pa: compared
    # with an independent evaluation at the node's coordinates (interior nodes: a node on
    # the boundary can fall outside the mesh by rounding)
    x = vtu.points[:, :2] / A
    inner = np.ones(len(x), bool)
    inner[np.concatenate([c.data.ravel() for c in vtu.cells[1:]])] = False
    probe = sol.stress_at(x[inner, 0], x[inner, 1])
    np.testing.assert_allclose(vtu.point_data["sigma_z"][inner],
                               scales["stress"] * probe.sigma_z,
                               rtol=1e-9, atol=1e-9 * scales["stress"])
    # the pole carries the peak Hertz pressure: σ_z = −p0 within the recovery error
    pole = np.argmax(vtu.points[:, 1])
    assert vtu.point_data["sigma_z"][pole] == pytest.approx(-scales["stress"], rel=0.05)
    # displacement in metres: the pole moves down, by of order p0·a/E
    uz = vtu.point_data["displacement"][pole, 1]
    assert -3 * scales["displacement"] < uz < 0


def test_stress_tensor_agrees_with_its_components(written):
    _, _, _, _, vtu = written
    t = vtu.point_data["stress"].reshape(-1, 3, 3)
    np.testing.assert_array_equal(t, np.transpose(t, (0, 2, 1)))
    np.testing.assert_array_equal(t[:, 0, 0], vtu.point_data["sigma_r"])
    np.testing.assert_array_equal(t[:, 1, 1], vtu.point_data["sigma_z"])
    np.testing.assert_array_equal(t[:, 2, 2], vtu.point_data["sigma_theta"])
    np.testing.assert_array_equal(t[:, 0, 1], vtu.point_data["tau_rz"])
    # von Mises from the tensor's deviator, and principal stresses from its eigenvalues
    dev = t - np.trace(t, axis1=1, axis2=2)[:, None, None] * np.eye(3) / 3
    vm = np.sqrt(1.5 * np.einsum("nij,nij->n", dev, dev))
    np.testing.assert_allclose(vtu.point_data["von_mises"], vm, rtol=1e-9, atol=1e-9 * vm.max())
    eig = np.sort(np.linalg.eigvalsh(t), axis=1)[:, ::-1]
    np.testing.assert_allclose(vtu.point_data["principal_stresses"], eig, rtol=1e-9,
                               atol=1e-9 * np.abs(eig).max())


def test_boundaries_are_named(written):
    _, sol, scales, content, vtu = written
    fields = {d.attrib["Name"]: d.text.split() for d in ET.fromstring(content).iter("DataArray")
              if d.attrib.get("NumberOfTuples") == "1"}
    names = {k[len("boundary_"):]: int(v[0]) for k, v in fields.items() if k.startswith("boundary_")}
    assert set(names) == set(sol.problem.sphere.mesh.boundaries)
    assert float(fields["stress_scale_Pa"][0]) == pytest.approx(scales["stress"], rel=1e-15)
    ids = np.concatenate(vtu.cell_data["boundary"])
    cells = np.concatenate([c.data[:, :2] for c in vtu.cells[1:]])
    line_ids = ids[len(vtu.cells[0].data):]
    # the axis' cells lie on r = 0, the outer surface's on |x| = a
    on_axis = cells[line_ids == names["axis"]]
    assert np.abs(vtu.points[on_axis, 0]).max() < 1e-12 * A
    outer = cells[line_ids == names["outer"]]
    assert np.hypot(*vtu.points[outer, :2].T).min() == pytest.approx(A, rel=1e-9)


def test_bad_scale_is_refused():
    mesh = sphere_section((AC,), 1.0, SUPPORTS["inertia"], elements_per_contact=2)
    sol = HertzProblem(mesh, NU, 1, "inertia").solve(AC)
    with pytest.raises(ValueError, match="stress scale = 0"):
        vtu_bytes(sol, length=A, stress=0.0, displacement=1.0)


def test_a_finite_strain_field_is_written_on_the_deformed_configuration():
    """A sphere pressed to a fifth of its radius: the points are the nodes' current places
    (reference + displacement, m), the displacement and the Cauchy stress (Pa) are the
    solution's, the field data says the configuration is the deformed one; the pole has
    moved down by the approach (it lies on the plane)."""
    from powderbreak.fem.finite_contact import sphere_against_plane
    problem = sphere_against_plane((0.2, 0.4), 1.0, NU, elements_per_contact=3)
    path = problem.solve([0.05], fields=False)
    level = path.levels[path.targets[0]]
    content = problem.vtu_bytes(level, radius=A, young_modulus=E)
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "deformed.vtu"
        f.write_bytes(content)
        vtu = meshio.read(f)
    body = problem.body
    moved = body.nodal_displacement(level.u)
    np.testing.assert_allclose(vtu.points[:, :2] / A, (body.scalar_basis.doflocs + moved).T,
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(vtu.point_data["displacement"][:, :2] / A, moved.T, atol=1e-13)
    cauchy = problem.cauchy(level.u)
    np.testing.assert_allclose(vtu.point_data["sigma_z"] / E, cauchy.sigma_z, rtol=1e-12,
                               atol=1e-15)
    # the pole on the plane: the edge-resolved state meets the plane in the moments of its
    # gap, so a node in contact sits within 5e-3 of the approach of it (measured 2.6e-3)
    pole = np.argmin(np.hypot(*body.scalar_basis.doflocs - np.array([[0.0], [1.0]])))
    assert vtu.points[pole, 1] / A == pytest.approx(1 - 0.05, abs=5e-3 * 0.05)
    root = ET.fromstring(content)
    config = [e for e in root.iter("DataArray") if e.get("Name") == "configuration"]
    assert config and config[0].text.strip() == "1"
