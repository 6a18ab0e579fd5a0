"""Parameter dataclasses: validation messages name the field, the value and the range."""

import dataclasses
import math

import pytest

from powderbreak.errors import ParameterError
from powderbreak.parameters import (Bend, ConveyingConditions, ConveyingLine, Gas, Material,
                                    ParticleStructure, StraightRun, flatten)


def material(**kw):
    base = dict(young_modulus=3e9, poisson_ratio=0.3, contact_yield_stress=5e5, density=300.0)
    base.update(kw)
    return Material(**base)


@pytest.mark.parametrize("kw, words", [
    ({"poisson_ratio": 0.7}, ["Material.poisson_ratio", "0.7", "(-1, 0.5)"]),
    ({"poisson_ratio": -1.0}, ["Material.poisson_ratio", "-1", "(-1, 0.5)"]),
    ({"young_modulus": -3e9}, ["Material.young_modulus", "-3e+09", "(0, inf)"]),
    ({"density": 0}, ["Material.density", "0", "(0, inf)"]),
    ({"restitution": 1.5}, ["Material.restitution", "1.5", "[0, 1]"]),
    ({"contact_yield_stress": "5e5"}, ["Material.contact_yield_stress", "expected a number"]),
    ({"young_modulus": math.nan}, ["Material.young_modulus", "finite"]),
])
def test_material_rejects_bad_values(kw, words):
    with pytest.raises(ParameterError) as err:
        material(**kw)
    for w in words:
        assert w in str(err.value)


def test_gas_zero_viscosity_is_refused():
    with pytest.raises(ParameterError, match=r"Gas.viscosity = 0: allowed range \(0, inf\)"):
        Gas(viscosity=0.0, density=1.2)


def test_negative_pipe_radius_and_bend_inside_pipe():
    with pytest.raises(ParameterError, match="ConveyingLine.pipe_radius = -0.05"):
        ConveyingLine(pipe_radius=-0.05, segments=())
    with pytest.raises(ParameterError, match=r"segments\[0\].curvature_radius"):
        ConveyingLine(pipe_radius=0.05, segments=(Bend(0.04),))
    with pytest.raises(ParameterError, match="Bend.angle"):
        Bend(1.0, angle=7.0)
    with pytest.raises(ParameterError, match="StraightRun.length"):
        StraightRun(0.0)
    with pytest.raises(ParameterError, match="ConveyingConditions.air_speed"):
        ConveyingConditions(particle_speed=1.0, air_speed=-3.0)


def test_structure_kinds():
    assert float(ParticleStructure("hollow", 0.4).wall_thickness(5e-5)) == pytest.approx(2e-5)
    with pytest.raises(ParameterError, match="wall_thickness_ratio is required"):
        ParticleStructure("hollow")
    with pytest.raises(ParameterError, match="only for kind = 'hollow'"):
        ParticleStructure("solid", 0.4)
    with pytest.raises(ParameterError, match="kind = 'holow': allowed 'solid', 'hollow' "
                                             r"\(did you mean 'hollow'\?\)"):
        ParticleStructure("holow", 0.4)


def test_derived_quantities():
    line = ConveyingLine(0.05, (StraightRun(2.0), Bend(1.0, math.pi / 2)))
    assert line.length == pytest.approx(2.0 + math.pi / 2)
    assert line.bends[0].curvature == 1.0
    assert Gas(1.81e-5, 1.2).kinematic_viscosity == pytest.approx(1.508333e-5, rel=1e-6)


def test_table3_is_frozen_sourced_and_complete(table3):
    with pytest.raises(dataclasses.FrozenInstanceError):
        table3.material.young_modulus = 1.0
    assert "Table 3" in table3.sources["material.young_modulus"]
    rows = flatten(table3)
    assert all(src for _, _, _, src in rows), "every input row names its source"
    assert table3.material.young_modulus == 3e9 and table3.material.poisson_ratio == 0.3
    assert table3.structure.wall_thickness_ratio == 0.4
