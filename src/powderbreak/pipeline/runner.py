"""Run a scene: plan, then run (or load from the cache) each planned stage, then report."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from .cache import ResultCache, cache_key
from .plan import Plan, plan_scene
from .stage import StageContext, StageResult, parameters_for


@dataclass
class RunResult:
    """What a run produced: the plan, each stage's result, seconds and cache hits, the folder
    the report went to (``None`` when nothing was written) and the figure files."""

    scene: object
    plan: Plan
    results: dict[str, StageResult] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)
    figure_seconds: float = 0.0
    out_dir: Path | None = None
    sweep: object = None             # the scene's [sweep], run for its report
    sweep_checks: list = field(default_factory=list)
    sweep_seconds: float = 0.0


_PROGRESS = {"enabled": True}


def set_progress_enabled(enabled: bool) -> None:
    """The command line's ``--quiet``: no progress bar anywhere in this process."""
    _PROGRESS["enabled"] = bool(enabled)


def _progress_factory(enabled: bool):
    """Progress bars (tqdm) on a terminal; none when asked, or when stderr is not a terminal
    (a log or a pipe gets no carriage returns and cursor codes)."""
    import sys
    if not (enabled and _PROGRESS["enabled"] and sys.stderr.isatty()):
        return lambda it, **kw: it
    from tqdm.auto import tqdm

    def bar(it, **kw):
        kw.setdefault("leave", False)
        kw.setdefault("dynamic_ncols", True)
        return tqdm(it, **kw)
    return bar


def _run_stage(stage, ctx: StageContext) -> StageResult:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # Deprecation notices of the libraries are for developers (the tests turn them into
        # errors), not findings of a run.
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        result = stage.run(ctx)
    for w in caught:
        msg = f"{w.category.__name__}: {w.message}"
        if msg not in result.warnings:
            result.warnings.append(msg)
    missing = set(stage.provides) - set(result.outputs)
    if missing:
        raise RuntimeError(f"stage {stage.name!r} did not provide {sorted(missing)}")
    undeclared = [q for q in result.quantities if not stage.reports(q)]
    if undeclared:
        raise RuntimeError(f"stage {stage.name!r} reported {undeclared}, not in its declared "
                           f"quantities {stage.quantities}")
    return result


def run_scene(scene, out_dir: str | Path | None = None, *, use_cache: bool = True,
              cache_dir: str | Path | None = None, progress: bool = True,
              write: bool = True) -> RunResult:
    """Run ``scene`` and, when ``write``, write its report to ``out_dir``
    (default ``reports/<scene name>``) atomically.

    Stage results are cached under ``cache_dir`` (see
    :func:`~powderbreak.cache.default_cache_dir`) unless ``use_cache`` is false.
    """
    from ..stages import STAGES
    plan = plan_scene(scene)
    cache = ResultCache(cache_dir, enabled=use_cache)
    bar = _progress_factory(progress)
    run = RunResult(scene=scene, plan=plan)
    available, contexts = {}, {}
    keys = stage_keys(scene)
    radii = scene.sizes.radii()
    for name in bar(plan.order, desc=f"{scene.name}", unit="stage", leave=True):
        stage = STAGES[name]
        needs = plan.requires[name]
        ctx = StageContext(params=parameters_for(stage, scene.parameters),
                           options=scene.options[name], radii=radii,
                           inputs={r: available[r] for r in needs}, progress=bar,
                           use_cache=use_cache, cache_dir=cache_dir)
        key = keys[name]
        t0 = time.perf_counter()
        result = cache.load(name, key, expect=StageResult)
        run.cached[name] = result is not None
        if result is None:
            result = _run_stage(stage, ctx)
            cache.store(name, key, result)
        run.seconds[name] = time.perf_counter() - t0
        run.results[name], contexts[name] = result, ctx
        available.update(result.outputs)
    if write and scene.raw.get("sweep", {}).get("vary"):
        _run_scene_sweep(run, cache_dir, use_cache, bar)
    if write:
        from ..report import write_report
        target = Path(out_dir) if out_dir is not None else Path("reports") / scene.name
        figures = []
        if scene.figures:
            t0 = time.perf_counter()
            for name in plan.order:
                if STAGES[name].figures is not None:
                    figures += [(name, fig) for fig in
                                _figures(STAGES[name], run.results[name], contexts[name],
                                         cache, keys[name], scene.figure_formats)]
            run.figure_seconds = time.perf_counter() - t0
        run.out_dir = write_report(run, target, figures)
    return run


def _run_scene_sweep(run, cache_dir, use_cache, bar):
    """The scene's own [sweep] (vary, outputs, trends) for its report, with the trend checks."""
    from ..studies.sweep import run_sweep, trend_checks
    spec = run.scene.raw["sweep"]
    t0 = time.perf_counter()
    run.sweep = run_sweep(run.scene, spec["vary"], spec.get("outputs", []), cache_dir=cache_dir,
                          use_cache=use_cache, progress=bar)
    run.sweep_checks = trend_checks(run.sweep, spec.get("trends", {}))
    run.sweep_seconds = time.perf_counter() - t0


@dataclass(frozen=True)
class RenderedFigure:
    """A stage figure rendered in each requested format (``"png"``, ``"svg"``, ``"pdf"`` →
    bytes), with its file stem and caption."""

    name: str
    caption: str
    files: dict

    @property
    def png(self) -> bytes:
        return self.files["png"]


def _figures(stage, result, ctx, cache, key, formats=("png",)) -> list[RenderedFigure]:
    """The stage's figures, from the cache when the stage's inputs (and the formats asked
    for) are unchanged, so a warm run imports no matplotlib."""
    entry = f"{stage.name}-figures-{'-'.join(formats)}"
    rendered = cache.load(entry, key, expect=list)
    if rendered is not None:
        return rendered
    from ..report.figures import render
    rendered = [RenderedFigure(spec.name, spec.caption, render(spec.figure, formats))
                for spec in stage.figures(result, ctx)]
    cache.store(entry, key, rendered)
    return rendered


def stage_keys(scene) -> dict:
    """The cache key of every planned stage, computed without running anything."""
    from ..stages import STAGES
    keys, radii = {}, scene.sizes.radii()
    plan = plan_scene(scene)
    for name in plan.order:
        stage = STAGES[name]
        upstream = sorted({keys[p] for p in _providers(plan.requires[name], STAGES)})
        keys[name] = cache_key(stage, scene.parameters, scene.options[name], radii, upstream)
    return keys


def _providers(needs, stages):
    return {other.name for other in stages.values() for out in other.provides if out in needs}
