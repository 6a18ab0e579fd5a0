"""Run a scene and write its report: the pipeline's results, the scene's own sweep beside
them, and the convergence study it quotes, filed into one folder atomically."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class SceneReport:
    """A written report: the run (:class:`~powderbreak.pipeline.RunResult`), the scene's own
    sweep (:class:`~powderbreak.studies.sweep.SceneSweep`, or ``None``), the folder, and the
    seconds of the whole (stages, sweep and writing)."""

    run: object
    sweep: object
    out_dir: Path
    seconds: float

    def failed_checks(self) -> list:
        """(stage or "sweep", check) of every check that failed."""
        failed = [(n, c) for n in self.run.plan.order for c in self.run.results[n].checks
                  if not c.passed]
        return failed + [("sweep", c) for c in (self.sweep.checks if self.sweep else ())
                         if not c.passed]


def report_scene(scene, out_dir=None, *, use_cache: bool = True, cache_dir=None,
                 progress: bool = True, jobs="auto", convergence=None) -> SceneReport:
    """Run ``scene`` (:func:`powderbreak.pipeline.run_scene`, its figures rendered when the
    scene asks for figures), then its own [sweep] if it has one, and write the report to
    ``out_dir`` (default ``reports/<scene name>``) atomically: a failed run leaves the
    previous report as it was.

    ``convergence`` is the folder of a convergence study (``powderbreak convergence --out``)
    that the report quotes for the stages that ran; it is read before anything runs.
    """
    from ..pipeline import progress_bars, run_scene
    from .writer import read_convergence, write_report
    start = time.perf_counter()
    study = read_convergence(convergence) if convergence is not None else (None, None)
    run = run_scene(scene, use_cache=use_cache, cache_dir=cache_dir, progress=progress,
                    jobs=jobs, figures=scene.figure_formats if scene.figures else None)
    sweep = None
    if scene.sweep is not None:
        from ..studies.sweep import run_scene_sweep
        sweep = run_scene_sweep(scene, cache_dir=cache_dir, use_cache=use_cache,
                                progress=progress_bars(progress))
    target = Path(out_dir) if out_dir is not None else Path("reports") / scene.name
    written = write_report(run, target, study, sweep)
    return SceneReport(run, sweep, written, time.perf_counter() - start)
