"""The staged pipeline: stages declare what they require and provide; the planner runs the
closure of the requested outputs and nothing else; results are cached by their inputs."""

from .stage import (Check, FigureSpec, Quantity, Stage, StageContext, StageResult, Table,
                    option)
from .plan import Plan, plan_scene
from .runner import RunResult, run_scene

__all__ = ["Check", "FigureSpec", "Plan", "Quantity", "RunResult", "Stage", "StageContext",
           "StageResult", "Table", "option", "plan_scene", "run_scene"]
