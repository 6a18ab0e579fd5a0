"""What a stage is, what it receives and what it returns.

A stage is a plain record: its name, the outputs it requires and provides, a ``run``
function ``StageContext -> StageResult`` holding no state, an optional ``figures`` function,
and a frozen dataclass of options that scenes may set under ``[<stage name>]``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..units import column_unit, unit_of


#: groups of a ParameterSet a stage may read
PARAMETER_GROUPS = ("material", "structure", "gas", "line", "conditions", "powder",
                    "particle_radius_range")


class UndeclaredParameters:
    """Stands for a parameter group a stage did not declare: any use of it is an error, so a
    stage can never depend on a parameter its cache key leaves out."""

    def __init__(self, stage, group):
        self._where = (stage, group)

    def __getattr__(self, name):
        stage, group = self.__dict__["_where"]
        raise RuntimeError(f"stage {stage!r} reads parameters.{group}.{name} but does not "
                           f"declare {group!r} in Stage.reads")

    def __iter__(self):
        self.__getattr__("__iter__")

    def __reduce__(self):
        return (UndeclaredParameters, self._where)


class PartialParameters(UndeclaredParameters):
    """A parameter group of which a stage declares some fields only: those read through, any
    other is an error."""

    def __init__(self, stage, group, obj, fields):
        super().__init__(stage, group)
        self._obj, self._fields = obj, tuple(fields)

    def __getattr__(self, name):
        if name in self.__dict__["_fields"]:
            return getattr(self.__dict__["_obj"], name)
        return super().__getattr__(name)

    def __reduce__(self):
        return (PartialParameters, (*self._where, self._obj, self._fields))


def declared(stage):
    """group → None (the whole group) or the tuple of fields the stage declares."""
    out = {}
    for entry in stage.reads:
        group, _, name = entry.partition(".")
        if not name:
            out[group] = None
        elif out.get(group, ()) is not None:
            out[group] = (*out.get(group, ()), name)
    return out


def parameters_for(stage, params):
    """The parameter set as the stage sees it: the groups (or fields, ``"group.field"``) it
    declares, the others standing in as :class:`UndeclaredParameters`."""
    import copy
    view = copy.copy(params)
    reads = declared(stage)
    for group in PARAMETER_GROUPS:
        if group not in reads:
            object.__setattr__(view, group, UndeclaredParameters(stage.name, group))
        elif reads[group] is not None:
            object.__setattr__(view, group, PartialParameters(stage.name, group,
                                                              getattr(params, group),
                                                              reads[group]))
    return view


def option(default, *, choices: Sequence | None = None, lower: float | None = None,
           upper: float | None = None, lower_open: bool = False, upper_open: bool = False,
           unit: str = "", doc: str = "", file: bool = False):
    """A stage option: a dataclass field whose metadata the scene parser checks against.
    ``file``: a path, resolved against the scene file's folder when the scene is read, which
    must exist then, and whose content (not only its name) enters the cache key."""
    meta = dict(choices=tuple(choices) if choices is not None else None, lower=lower,
                upper=upper, lower_open=lower_open, upper_open=upper_open, unit=unit, doc=doc,
                file=file)
    if isinstance(default, (list, tuple)):
        return field(default=tuple(default), metadata=meta)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class NoOptions:
    """Options of a stage that has none."""


@dataclass(frozen=True)
class Quantity:
    """A scalar result with its unit (:mod:`powderbreak.units`: ``"1"`` for a number of
    dimension one, ``""`` for text or a flag) and a short description."""

    value: float | str | bool
    unit: str
    description: str

    def __post_init__(self):
        object.__setattr__(self, "unit", unit_of(self.value, self.unit))


@dataclass(frozen=True)
class Table:
    """Columns of equal length; ``units`` maps a column name to its unit, completed for every
    column in the vocabulary of :mod:`powderbreak.units` (a numeric column given none is
    ``"1"``, a text column ``""``)."""

    columns: Mapping[str, Sequence]
    units: Mapping[str, str]
    description: str = ""

    def __post_init__(self):
        lengths = {len(v) for v in self.columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"table columns have different lengths: {sorted(lengths)}")
        object.__setattr__(self, "units", {
            name: column_unit(values, self.units.get(name))
            for name, values in self.columns.items()})


@dataclass(frozen=True)
class Check:
    """One oracle comparison made by a stage: measured error against its tolerance."""

    oracle: str
    error: float
    tolerance: float
    rate: float | None = None          # observed convergence rate, where one was fitted

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.error) and self.error <= self.tolerance)


@dataclass
class StageResult:
    """Everything a stage returns. ``outputs`` (keyed by the names in ``Stage.provides``) feed
    downstream stages; quantities, tables, notes and checks feed the report."""

    outputs: dict[str, Any] = field(default_factory=dict)
    quantities: dict[str, Quantity] = field(default_factory=dict)
    tables: dict[str, Table] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    extras: dict[str, Any] = field(default_factory=dict)   # stage-internal data for figures
    files: dict[str, bytes] = field(default_factory=dict)  # extra files for the report folder
    answers: dict[str, str] = field(default_factory=dict)  # question name -> answer in words

    def answer(self, question, text: str) -> None:
        """Answer ``question`` (a :class:`~powderbreak.pipeline.questions.Question` the stage
        declares in ``Stage.answers``) in words."""
        self.answers[question.name] = text


@dataclass(frozen=True)
class FigureSpec:
    """A matplotlib figure with the file stem it is saved under and its caption."""

    name: str
    caption: str
    figure: Any


def drawn(ctx, drawings: Mapping[str, Callable[[], FigureSpec]]) -> list[FigureSpec]:
    """A stage's figures as ``figures`` returns them: each of ``drawings`` (file stem → a
    function that draws it) that ``ctx`` asks for, drawn in their order; the others are not
    drawn at all."""
    return [draw() for name, draw in drawings.items() if ctx.draws(name)]


@dataclass(frozen=True)
class StageContext:
    """What a stage's ``run`` sees: the scene's parameters, its own options, the particle
    radii of the scene (m), upstream outputs by name, a progress-bar factory, the run's
    cache settings (for stages that keep caches of their own, such as the correction table)
    and the worker processes a stage may start for its own parallel work ("auto": its own
    choice). ``reuse``: in a chain run again and again with other options
    (:class:`~powderbreak.pipeline.runner.Rerun`), a dict the caller keeps for this stage while
    its inputs stay the same: the stage may keep there what depends only on its inputs and
    on options it names in the key, and find it again; ``None`` in an ordinary run.
    ``figures``: the figures (file stems) a stage's ``figures`` function is asked for
    (``None``: all of them); it may leave out the work of the others (:meth:`draws`)."""

    params: Any
    options: Any
    radii: np.ndarray
    inputs: Mapping[str, Any]
    progress: Callable = field(default=lambda it, **kw: it)
    use_cache: bool = True
    cache_dir: Any = None
    workers: Any = "auto"
    reuse: dict | None = None
    figures: frozenset | None = None

    def draws(self, figure: str) -> bool:
        """Whether the figure with file stem ``figure`` is asked for."""
        return self.figures is None or figure in self.figures


@dataclass(frozen=True)
class Stage:
    """A pipeline stage (see the module docstring)."""

    name: str
    description: str
    run: Callable[[StageContext], StageResult]
    provides: tuple[str, ...]
    requires: tuple[str, ...] = ()
    figures: Callable[[StageResult, StageContext], list[FigureSpec]] | None = None
    options: type = NoOptions
    references: tuple[str, ...] = ()
    version: str = "1"          # bump when the stage's results change, to invalidate caches
    heavy_imports: tuple[str, ...] = ()   # optional heavy modules its run imports (skfem, …)
    #: further outputs required for some options: options -> names (e.g. the correction
    #: table when the energy method is "fem"); they become ordinary inputs of the run
    requires_when: Callable[[Any], tuple[str, ...]] | None = None
    #: what of the parameter set the stage reads, groups or "group.field" (its cache key holds
    #: these and no others; reading another is an error at run time)
    reads: tuple[str, ...] = PARAMETER_GROUPS
    #: checks of its options against the parameters and sizes, run when a scene that plans
    #: the stage is read (before any stage runs): (options, params, radii) → None, raising
    #: SceneError
    validate: Callable[[Any, Any, Any], None] | None = None
    #: the quantities the stage can report, as glob patterns ("limit_t*" for one per wall):
    #: what ``sweep --output`` accepts, checked before a sweep runs; a run reporting a
    #: quantity outside them is an error
    quantities: tuple[str, ...] = ()
    #: rough run time relative to a light stage, only for the order in which a parallel run
    #: starts the stages that are ready (the longest chain of work first; results never
    #: depend on it)
    cost: float = 1.0
    #: options the stage once had that are set elsewhere now: old option name → the key path
    #: where it is set (e.g. "parameters.powder.solid_density"); a scene that still sets one
    #: is an error saying where it moved
    moved_options: Mapping[str, str] = field(default_factory=dict, hash=False, compare=False)
    #: the source report's questions the stage answers
    #: (:data:`~powderbreak.pipeline.questions.QUESTIONS`); answering another is an error
    answers: tuple = ()
    #: the file stems of the figures ``figures`` draws; drawing another is an error
    figure_names: tuple[str, ...] = ()

    def reports(self, quantity: str) -> bool:
        """Whether ``quantity`` is one of the declared :attr:`quantities`."""
        import fnmatch
        return any(fnmatch.fnmatchcase(quantity, p) for p in self.quantities)

    def option_fields(self):
        return dataclasses.fields(self.options)

    def requirements(self, options=None) -> tuple[str, ...]:
        """What the stage needs with these options (its static ``requires`` and those of
        ``requires_when``)."""
        extra = () if self.requires_when is None or options is None else self.requires_when(options)
        return tuple(dict.fromkeys((*self.requires, *extra)))
