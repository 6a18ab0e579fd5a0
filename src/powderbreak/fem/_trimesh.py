"""The triangle mesh type of the graded sections: skfem's ``MeshTri1`` with its facets found
from integer keys. Its own module, so that importing :mod:`powderbreak.fem.meshes` still
leaves skfem unimported until a mesh is built."""

from __future__ import annotations

import numpy as np
import skfem.io.meshio as skfem_meshio
from skfem import MeshTri1


class TriMesh(MeshTri1):
    """``MeshTri1`` whose facets (and each element's facets) are found by sorting one
    integer key per facet, instead of ``np.unique`` over index columns (which compares the
    columns field by field through a structured view, a generic and slow sort). The same
    facets in the same order, six times faster: building them is the dearest part of each
    refinement pass. Refinement keeps the type; skfem's meshio export knows it as a
    triangle mesh."""

    @staticmethod
    def build_entities(t, indices, sort=True):
        if indices is None:
            return None, None
        indexing = np.hstack([t[ix] for ix in indices])
        ordered = np.sort(indexing, axis=0)
        base = int(ordered.max(initial=0)) + 1
        if base ** ordered.shape[0] >= 2**63:      # the key would overflow int64
            return MeshTri1.build_entities(t, indices, sort)
        # ascending keys are the columns in lexicographic order, as np.unique(axis=1) has them
        key = np.zeros(ordered.shape[1], dtype=np.int64)
        for row in ordered:
            key = key * base + row
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        mapping = inverse.reshape((len(indices), t.shape[1]))
        if sort:
            return np.ascontiguousarray(ordered[:, first]), mapping
        return np.ascontiguousarray(indexing[:, first]), mapping


# skfem's meshio export looks the mesh type up by exact class
skfem_meshio.TYPE_MESH_MAPPING.setdefault(TriMesh, skfem_meshio.TYPE_MESH_MAPPING[MeshTri1])
