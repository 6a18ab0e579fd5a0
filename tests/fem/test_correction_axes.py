"""The correction table's axes are defined once (fem.table_axes, which imports no finite
elements): the table, and the stages that validate scenes against it, read the same; and a
solid sphere is t/a = 1 there, the FE builders' "no cavity"."""

import subprocess
import sys

from powderbreak.fem import correction, table_axes
from powderbreak.parameters import ParticleStructure
from powderbreak.stages import corrected_energy


def test_validation_axes_are_the_tables():
    assert correction.DEFAULT_WALLS is table_axes.DEFAULT_WALLS
    assert corrected_energy.TABLE_WALLS == (correction.DEFAULT_WALLS[0], correction.DEFAULT_WALLS[-1])
    assert corrected_energy.TABLE_STRENGTHS == (correction.DEFAULT_STRENGTHS[0],
                                                correction.FINITE_STRENGTHS[-1])
    assert corrected_energy.TABLE_LINEAR_LIMIT == correction.LINEAR_LIMIT


def test_one_number_for_a_solid_sphere():
    assert ParticleStructure().wall_ratio == table_axes.DEFAULT_WALLS[-1] == 1.0
    assert ParticleStructure("hollow", 0.4).wall_ratio == 0.4
    assert table_axes.is_solid(ParticleStructure().wall_ratio)
    assert not table_axes.is_solid(0.4)


def test_a_wall_is_a_number_everywhere():
    """The finite elements take the same number: t/a = 1 is the solid sphere's mesh, and the
    old spelling None is refused with the number to give."""
    import numpy as np
    import pytest

    from powderbreak.errors import ParameterError
    from powderbreak.fem.meshes import build_sphere_section
    solid = build_sphere_section((0.05,), 1.0, elements_per_contact=2, max_size=0.3)
    assert not solid.hollow and solid.wall_thickness == 1.0
    hollow = build_sphere_section((0.05,), 0.4, elements_per_contact=2, max_size=0.3)
    assert hollow.hollow and np.isclose(hollow.wall_thickness, 0.4)
    with pytest.raises(ParameterError, match="solid sphere is t/a = 1"):
        build_sphere_section((0.05,), None)
    with pytest.raises(ParameterError, match="wall_thickness"):
        build_sphere_section((0.05,), 1.5)


def test_the_axes_import_no_finite_elements():
    code = ("import sys; import powderbreak.fem.table_axes; "
            "print(sorted(m for m in ('skfem', 'meshio') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stderr
