"""The registry of pipeline stages, apart from the package that fills it, so that each stage
module registers itself without importing the package (no import circle)."""

from ..pipeline.stage import Stage
from ..registry import Registry

STAGES: Registry[Stage] = Registry("stage")
