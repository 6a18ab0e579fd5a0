"""The registry of pipeline stages. Importing this package registers the built-in stages,
in pipeline order; each stage module holds no physics, only calls into the core."""

from ..pipeline.stage import Stage
from ..registry import Registry

STAGES: Registry[Stage] = Registry("stage")

from . import (flow, drift, wall_impact, hertz, energy_regime, stress_depth, fem_stress,  # noqa: E402,F401
               corrected_energy, inlet_psd, fracture_rate, psd_evolution, bulk_density)

__all__ = ["STAGES"]
