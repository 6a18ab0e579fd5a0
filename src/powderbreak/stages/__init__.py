"""The registry of pipeline stages. Importing this package registers the built-in stages,
in pipeline order; each stage module holds no physics, only calls into the core."""

from ._registry import STAGES

from . import (flow, drift, line_transport, hertz, wall_impact, energy_regime,  # noqa: E402,F401
               stress_depth, fem_stress, corrected_energy, inlet_psd, fracture_rate,
               psd_evolution, bulk_density)

__all__ = ["STAGES"]
