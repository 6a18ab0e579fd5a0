"""Run a scene: plan, then run (or load from the cache) each planned stage, with its figures
when asked. A pure scene → results function: nothing is written here (the report is
:func:`powderbreak.report.report_scene`, a client of these results)."""

from __future__ import annotations

import contextlib
import dataclasses
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field
from pathlib import Path

from .._threads import auto_workers, process_pool
from ..cache import using_cache
from ..errors import ParameterError
from .cache import ResultCache, cache_key
from .plan import Plan, plan_scene
from .stage import StageContext, StageResult, parameters_for


@dataclass
class RunResult:
    """What a run produced: the plan, each stage's result, seconds and cache hits, each
    stage's rendered figures (``figures``: stage → :class:`RenderedFigure` list; none unless
    asked for), the figures whose fixed margins cut something off, so that they were laid
    out again (``figures_relaid``), and those whose final drawing still has overlapping or
    cut-off text or cut markers (``figure_defects``; none in a good figure)."""

    scene: object
    plan: Plan
    results: dict[str, StageResult] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)
    figures: dict = field(default_factory=dict)          # stage -> [RenderedFigure]
    figure_seconds: float = 0.0
    wall_seconds: float = 0.0       # the whole run, stages side by side counted once
    workers: int = 1                # processes the stages ran on
    figures_relaid: dict = field(default_factory=dict)   # figure name -> what cut it off
    figure_defects: dict = field(default_factory=dict)   # figure name -> what is still wrong


def progress_bars(enabled: bool):
    """Progress bars (tqdm) on a terminal: a function wrapping an iterable; none when not
    ``enabled`` (the command line's ``--quiet``), or when stderr is not a terminal (a log or a
    pipe gets no carriage returns and cursor codes)."""
    import sys
    if not (enabled and sys.stderr.isatty()):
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
        with using_cache(ctx.cache_dir, enabled=ctx.use_cache):     # its meshes, too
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
    answered = set(result.answers) - {q.name for q in stage.answers}
    if answered:
        raise RuntimeError(f"stage {stage.name!r} answered {sorted(answered)}, not among its "
                           f"declared answers {[q.name for q in stage.answers]}")
    return result


def run_scene(scene, *, use_cache: bool = True, cache_dir: str | Path | None = None,
              progress: bool = True, jobs="auto", figures=None) -> RunResult:
    """Run ``scene``: its planned stages, from the cache where they are there, and with
    ``figures`` (formats such as ``("png", "svg")``) each stage's figures rendered; writes
    nothing (see :func:`powderbreak.report.report_scene` for the report).

    Stage results are cached under ``cache_dir`` (see
    :func:`~powderbreak.cache.default_cache_dir`) unless ``use_cache`` is false. Stages that
    do not depend on each other run at once on ``jobs`` worker processes, each with its
    figures ("auto": two on a machine with two or more cores, one inside a worker process of
    a sweep or a fit, which already runs variants side by side); the results and the cache
    do not depend on ``jobs``. ``progress``: a progress bar on a terminal.
    numpy's huge-page advice is off while it runs (:mod:`powderbreak._memory`).
    """
    from .._memory import small_pages
    with small_pages():
        return _run_scene(scene, use_cache, cache_dir, progress, jobs,
                          tuple(figures) if figures else None)


def _run_scene(scene, use_cache, cache_dir, progress, jobs, formats):
    start = time.perf_counter()
    plan = plan_scene(scene)
    bar = progress_bars(progress)
    keys = stage_keys(scene)
    workers = stage_workers(jobs)
    run = RunResult(scene=scene, plan=plan, workers=workers)
    tasks = _StageTasks(scene, plan, keys, cache_dir, use_cache, formats, workers)
    for name, outcome in bar(tasks.run(bar), total=len(plan.order),
                             desc=f"{scene.name}", unit="stage", leave=True):
        run.results[name], run.figures[name] = outcome.result, outcome.figures
        run.cached[name], run.seconds[name] = outcome.cached, outcome.seconds
        run.figure_seconds += outcome.figure_seconds
        run.figures_relaid.update({f.name: f.relaid for f in outcome.figures if f.relaid})
        run.figure_defects.update({f.name: f.defects for f in outcome.figures if f.defects})
    run.results = {name: run.results[name] for name in plan.order}
    run.figures = {name: run.figures[name] for name in plan.order}
    run.wall_seconds = time.perf_counter() - start
    return run


def stage_workers(jobs="auto") -> int:
    """Worker processes for a scene's stages: ``jobs`` ≥ 1, or "auto" (two where the
    machine has two cores or more and this process is not itself a pool's worker)."""
    if jobs == "auto":
        return auto_workers()
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError(f"jobs = {jobs!r}: allowed a whole number ≥ 1 or 'auto'")
    return jobs


def _quiet(it, **kw):
    return it


@dataclass(frozen=True)
class _Outcome:
    result: StageResult
    figures: list
    cached: bool
    seconds: float
    figure_seconds: float


class _StageTasks:
    """The planned stages as tasks: each one loads its result from the cache or runs, then
    renders its figures (cached as well)."""

    def __init__(self, scene, plan, keys, cache_dir, use_cache, formats, workers):
        self.stages, self.scene, self.plan, self.keys = scene.stages, scene, plan, keys
        self.cache_dir, self.use_cache, self.formats = cache_dir, use_cache, formats
        self.workers = workers
        self.rank = self._ranks()

    def _ranks(self) -> dict:
        """Each stage's cost plus the largest rank among the stages that need its outputs:
        the longest chain of work it starts, in the stages' rough costs. A parallel run
        starts the ready stage of the highest rank first (critical path first)."""
        rank = {}
        for name in reversed(self.plan.order):
            outs = set(self.stages[name].provides)
            after = [rank[m] for m in self.plan.order if m in rank
                     and outs & set(self.plan.requires[m])]
            rank[name] = self.stages[name].cost + max(after, default=0.0)
        return rank

    def _figures_of(self, stage) -> frozenset | None:
        """The figures of ``stage`` the scene draws (``None``: all of them)."""
        if self.scene.figure_names is None:
            return None
        return frozenset(f for f in stage.figure_names if self.scene.draws(f))

    def context(self, name, outputs, progress):
        return stage_context(self.scene, self.plan, name, outputs, progress=progress,
                             use_cache=self.use_cache, cache_dir=self.cache_dir,
                             workers=self.workers if self.workers > 1 else "auto")

    def run(self, progress):
        """(stage name, outcome) for every planned stage, as each completes. Cached parts run
        in this process; so does all of it with one worker, or a task that is the only one
        left to start with nothing running. Otherwise tasks start on the process pool
        (created on first use) as workers come free, the highest rank first (the longest
        chain of work); a stage's figures are a task of their own, so the stages that need
        its result start while they render."""
        outputs, waiting, running, pending, pool, done = {}, list(self.plan.order), {}, [], None, {}
        figure_rank = 0.5                     # leaves: nothing waits for a figure

        def result_in(name, part):
            """The stage's result is in: its figures from the cache, or a task for them;
            (name, outcome) once both are there."""
            stage = self.stages[name]
            done[name] = part
            outputs.update(part.result.outputs)
            ctx = dataclasses.replace(self.context(name, outputs, _quiet),
                                      figures=self._figures_of(stage))
            figures = _figure_task(stage, part.result, ctx, self.keys[name], self.formats,
                                   compute=False)
            if figures is None:
                pending.append((figure_rank, "figures", name,
                                (stage, part.result, ctx, self.keys[name], self.formats)))
                return None
            return name, dataclasses.replace(part, figures=figures[0], figure_seconds=figures[1])

        def figures_in(name, figures):
            return name, dataclasses.replace(done[name], figures=figures[0],
                                             figure_seconds=figures[1])

        def finish(kind, name, value):
            return result_in(name, value) if kind == "result" else figures_in(name, value)

        with contextlib.ExitStack() as pools:
            while waiting or running or pending:
                for name in [n for n in waiting
                             if all(r in outputs for r in self.plan.requires[n])]:
                    waiting.remove(name)
                    stage, ctx = self.stages[name], self.context(name, outputs, progress)
                    part = _result_task(stage, ctx, self.keys[name], compute=False)
                    if part is not None:
                        if (finished := result_in(name, part)) is not None:
                            yield finished
                        continue
                    pending.append((self.rank[name], "result", name,
                                    (stage, ctx, self.keys[name])))
                pending.sort(key=lambda task: -task[0])
                while pending and len(running) < self.workers:
                    if self.workers == 1 or (len(pending) == 1 and not running
                                             and not waiting):
                        _, kind, name, args = pending.pop(0)
                        function = _result_task if kind == "result" else _figure_task
                        if (finished := finish(kind, name, function(*args))) is not None:
                            yield finished
                        break                 # new outputs: look at the waiting stages again
                    _, kind, name, args = pending.pop(0)
                    if pool is None:      # stopped at once on an error or Ctrl-C
                        pool = pools.enter_context(process_pool(self.workers))
                    if kind == "result":
                        stage, ctx, key = args
                        args = (stage, dataclasses.replace(ctx, progress=_quiet), key)
                    function = _result_task if kind == "result" else _figure_task
                    running[pool.submit(function, *args)] = (kind, name)
                if running and (len(running) >= self.workers or not pending):
                    complete, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in complete:
                        kind, name = running.pop(future)
                        if (finished := finish(kind, name, future.result())) is not None:
                            yield finished


def stage_context(scene, plan, name, outputs, **settings) -> StageContext:
    """What stage ``name`` of ``scene`` sees: the parameters it reads, its options, the
    scene's radii and, from ``outputs``, the inputs the plan gives it; ``settings`` are the
    context's run settings (progress, use_cache, cache_dir, workers, reuse)."""
    stage = scene.stages[name]
    return StageContext(params=parameters_for(stage, scene.parameters),
                        options=scene.options[name], radii=scene.sizes.radii(),
                        inputs={r: outputs[r] for r in plan.requires[name]}, **settings)


class Rerun:
    """A run to run again and again with some stage options changed (a fit's evaluations),
    in this process: each call runs the stages whose options change and every stage
    downstream of them, the others keep the run's results; no cache and no figures. A call
    gives what :func:`run_scene` gives for the changed scene (a test). Each stage that runs
    again gets a ``reuse`` dict (:class:`~powderbreak.pipeline.stage.StageContext`) kept by
    this object while the stage's inputs stay the run's, emptied when they change.

    Parameters
    ----------
    run : RunResult
        The run whose chain is redone.
    """

    def __init__(self, run: RunResult):
        self.run = run
        self._reuse = {name: {} for name in run.plan.order}

    def __call__(self, options: dict) -> RunResult:
        """The run with ``options`` (``{stage: {option: value}}``) changed. The values are
        taken as given (a scene file's checks of options are the parser's); a change of the
        plan (an option that makes a stage need other inputs) is refused."""
        scene, plan = self.run.scene, self.run.plan
        unknown = sorted(set(options) - set(plan.order))
        if unknown:
            raise ParameterError(f"rerun: stages {unknown} are not in the run's plan "
                                 f"({', '.join(plan.order)})")
        changed = {**scene.options, **{name: dataclasses.replace(scene.options[name], **values)
                                       for name, values in options.items()}}
        scene = dataclasses.replace(scene, options=changed)
        if plan_scene(scene).requires != plan.requires:
            raise ParameterError(f"rerun: the options {options} change the plan; run the "
                                 "changed scene with run_scene")
        start = time.perf_counter()
        new = RunResult(scene=scene, plan=plan, results=dict(self.run.results), workers=1,
                        cached={name: True for name in plan.order},
                        seconds={name: 0.0 for name in plan.order})
        outputs, redone = {}, set()
        for name in plan.order:
            inputs_changed = any(p in redone
                                 for p in _providers(plan.requires[name], scene.stages))
            if name in options or inputs_changed:
                reuse = self._reuse[name] if not inputs_changed else {}
                ctx = stage_context(scene, plan, name, outputs, use_cache=False, workers=1,
                                    reuse=reuse)
                t0 = time.perf_counter()
                new.results[name] = _run_stage(scene.stages[name], ctx)
                new.seconds[name], new.cached[name] = time.perf_counter() - t0, False
                redone.add(name)
            outputs.update(new.results[name].outputs)
        new.wall_seconds = time.perf_counter() - start
        return new


def _result_task(stage, ctx: StageContext, key, compute=True) -> _Outcome | None:
    """A stage's result, in this process or a worker: from the cache, or run and stored;
    ``None`` if it is not in the cache and ``compute`` is false."""
    cache = ResultCache(ctx.cache_dir, enabled=ctx.use_cache)
    t0 = time.perf_counter()
    result = cache.load(stage.name, key, expect=StageResult)
    cached = result is not None
    if result is None:
        if not compute:
            return None
        result = _run_stage(stage, ctx)
        cache.store(stage.name, key, result)
    return _Outcome(result, [], cached, time.perf_counter() - t0, 0.0)


def _figure_task(stage, result, ctx, key, formats, compute=True):
    """(the stage's rendered figures, seconds): none unless asked for (``formats``, and of
    them the figures ``ctx.figures`` names), from the cache, or
    rendered and stored (in this process or a worker); ``None`` if they are not in the
    cache and ``compute`` is false. A warm run thus imports no matplotlib."""
    if formats is None or stage.figures is None or ctx.figures == frozenset():
        return [], 0.0
    cache = ResultCache(ctx.cache_dir, enabled=ctx.use_cache)
    t0 = time.perf_counter()
    entry = f"{stage.name}-figures-{'-'.join(formats)}"
    if ctx.figures is not None and ctx.figures != set(stage.figure_names):
        entry += "-" + "-".join(sorted(ctx.figures))            # a scene's selection
    figures = cache.load(entry, key, expect=list)
    if figures is None:
        if not compute:
            return None
        from ..plotting.figures import render
        figures = []
        with using_cache(ctx.cache_dir, enabled=ctx.use_cache):    # a figure's meshes, too
            specs = stage.figures(result, ctx)
        for spec in specs:
            if spec.name not in stage.figure_names:
                raise RuntimeError(f"stage {stage.name!r} drew figure {spec.name!r}, not among "
                                   f"its declared figures {stage.figure_names}")
            if not ctx.draws(spec.name):
                continue                 # a figure the scene leaves out, built all the same
            problems, defects = [], []
            files = render(spec.figure, formats, problems=problems, defects=defects)
            figures.append(RenderedFigure(spec.name, spec.caption, files, tuple(problems),
                                          tuple(defects)))
        cache.store(entry, key, figures)
    return figures, time.perf_counter() - t0


@dataclass(frozen=True)
class RenderedFigure:
    """A stage figure rendered in each requested format (``"png"``, ``"svg"``, ``"pdf"`` →
    bytes), with its file stem and caption, and ``relaid``: the layout problems that made
    :func:`~powderbreak.plotting.figures.render` lay it out again (none: its margins held)."""

    name: str
    caption: str
    files: dict
    relaid: tuple = ()       # what cut the fixed layout off, so that it was laid out again
    defects: tuple = ()      # what is still wrong in the final drawing (the report says so)

    @property
    def png(self) -> bytes:
        return self.files["png"]


def stage_keys(scene) -> dict:
    """The cache key of every planned stage, computed without running anything."""
    keys, radii = {}, scene.sizes.radii()
    plan = plan_scene(scene)
    for name in plan.order:
        stage = scene.stages[name]
        upstream = sorted({keys[p] for p in _providers(plan.requires[name], scene.stages)})
        keys[name] = cache_key(stage, scene.parameters, scene.options[name], radii, upstream)
    return keys


def _providers(needs, stages):
    return {other.name for other in stages.values() for out in other.provides if out in needs}
