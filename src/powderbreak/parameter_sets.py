"""Named parameter sets, each with its source. Scenes refer to them by name."""

from __future__ import annotations

import math

from .parameters import (Bend, ConveyingConditions, ConveyingLine, Gas, Material,
                         ParameterSet, ParticleStructure, StraightRun)
from .registry import Registry

PARAMETER_SETS: Registry[ParameterSet] = Registry("parameter set")

_REPORT = "report Table 3"
CITATION = ("Richardson, Cooker, Delaney, Hanley, Hjorth, Mackey, Mason, Mitchell & "
            "O'Sullivan, 'Particle Impact Analysis of Bulk Powder During Pneumatic Conveyance', "
            "70th European Study Group with Industry (ESGI 70), MACSI, Limerick")

PARAMETER_SETS.register("report_table3", ParameterSet(
    name="report_table3",
    description="Spray-dried infant formula, typical particle and pipe parameters of the "
                "report's Table 3, mid-range values where the table gives a range. The report: "
                + CITATION + ".",
    material=Material(young_modulus=3e9, poisson_ratio=0.3, contact_yield_stress=5e5,
                      density=300.0, restitution=0.2),
    structure=ParticleStructure(kind="hollow", wall_thickness_ratio=0.4),
    gas=Gas(viscosity=1.81e-5, density=1.2),
    line=ConveyingLine(pipe_radius=0.05, segments=(
        StraightRun(10.0), Bend(1.0, math.pi / 2), StraightRun(10.0), Bend(1.0, math.pi / 2),
        StraightRun(5.0))),
    conditions=ConveyingConditions(particle_speed=0.75, air_speed=3.0),
    particle_radius_range=(5e-6, 5e-4),
    sources={
        "material.young_modulus": _REPORT + " (lactose, its ref. [10])",
        "material.poisson_ratio": _REPORT,
        "material.contact_yield_stress": _REPORT,
        "material.density": _REPORT + ": 250–350 kg/m³, mid value",
        "material.restitution": _REPORT,
        "structure": "report §1: hollow particles, wall one fifth of the diameter (t/a = 0.4)",
        "gas": "air at about 20 °C (report §2 takes the viscosity of air)",
        "line.pipe_radius": _REPORT,
        "line": "bend radius from Table 3 (κ0 = 1 1/m); the report gives no layout: two 90° "
                "bends between straight runs are an assumption of this parameter set",
        "conditions.particle_speed": _REPORT + ": 0.5–1 m/s, mid value",
        "conditions.air_speed": "report §2: Re ≈ 2e4 for air, i.e. a mean speed of about 3 m/s",
        "particle_radius_range": _REPORT + " (a_0)",
    },
))
