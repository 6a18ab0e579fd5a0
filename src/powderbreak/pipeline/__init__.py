"""The staged pipeline: stages declare what they require and provide; the planner runs the
closure of the requested outputs and nothing else; results are cached by their inputs.
:func:`run_scene` is the one entry: a scene in, its results out, nothing written."""

from .stage import (Check, FigureSpec, Quantity, Stage, StageContext, StageResult, Table,
                    option)
from .plan import Plan, plan_scene
from .runner import RenderedFigure, Rerun, RunResult, progress_bars, run_scene, stage_keys

__all__ = ["Check", "FigureSpec", "Plan", "Quantity", "RenderedFigure", "Rerun", "RunResult",
           "Stage", "StageContext", "StageResult", "Table", "option", "plan_scene",
           "progress_bars", "run_scene", "stage_keys"]
