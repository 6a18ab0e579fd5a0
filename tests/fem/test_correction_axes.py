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
    assert table_axes.cavity(ParticleStructure().wall_ratio) is None
    assert table_axes.cavity(0.4) == 0.4


def test_the_axes_import_no_finite_elements():
    code = ("import sys; import powderbreak.fem.table_axes; "
            "print(sorted(m for m in ('skfem', 'meshio') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stderr
