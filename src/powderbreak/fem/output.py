"""Fields for ParaView: a solution as VTU (meshio), on the mesh vertices."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..hertz import AxisymmetricStress


def vtu_bytes(solution, stress_scale=1.0, length_scale=1.0, displacement_scale=1.0) -> bytes:
    """The solution as a VTU file's bytes: displacement (3-vector, z-component of the
    meridian plane second), σ_r, σ_z, σ_θ, τ_rz, von Mises, max shear and σ1 at the vertices.
    Scales turn the nondimensional fields into SI (Pa, m)."""
    import meshio
    problem = solution.problem
    mesh = problem.sphere.mesh
    v = solution.vertex_field()
    sr, sz, st, trz = (stress_scale * c for c in (v.sigma_r, v.sigma_z, v.sigma_theta, v.tau_rz))
    s = AxisymmetricStress(sr, st, sz, trz)
    u = solution.displacement
    disp = displacement_scale * np.column_stack([u[problem.basis.nodal_dofs[0]],
                                                 u[problem.basis.nodal_dofs[1]],
                                                 np.zeros(mesh.p.shape[1])])
    points = np.column_stack([length_scale * mesh.p.T, np.zeros(mesh.p.shape[1])])
    out = meshio.Mesh(points, [("triangle", mesh.t.T.astype(np.int64))], point_data={
        "displacement": disp, "sigma_r": sr, "sigma_z": sz, "sigma_theta": st, "tau_rz": trz,
        "von_mises": s.von_mises(), "max_shear": s.max_shear(),
        "max_principal": s.principal()[:, 0]})
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "field.vtu"
        out.write(path)
        return path.read_bytes()
