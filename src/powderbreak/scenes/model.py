"""Parse and validate a scene.

A scene file has these top-level keys (everything else is an error naming the key path and
suggesting a close match)::

    name = "infant_formula"          # default: the file name
    description = "..."
    outputs = ["critical_energy", ...]   # what the run must produce; required, non-empty
    figures = true                   # draw the figures of the stages that run; false: none;
                                     # ["bulk_density", ...]: only these (file stems)
    figure_formats = ["png", "svg"]  # PNG (160 dpi) always; "svg" and "pdf" beside it

    [parameters]                     # a named parameter set, with overrides
    set = "report_table3"
    material.poisson_ratio = 0.3     # any field of material, structure, gas, conditions, powder
    conditions.particle_speed = "computed"   # or a number (m/s) that fixes it
    line.pipe_radius = 0.05
    line.wall.young_modulus = 193e9  # the pipe wall (default stainless steel)
    powder.solid_density = 1450.0    # what the bulk density needs: densities and packing
    [[parameters.line.segments]]     # replaces the whole line layout when given
    kind = "bend"                    # "straight" (length) or "bend" (curvature_radius, angle_deg)
    curvature_radius = 1.0
    angle_deg = 90

    [sizes]                          # particle radii of the study (m), geometric grid
    min = 5e-6                       # or min_um = 5: an explicit unit, micrometres
    max = 5e-4
    count = 41

    [<stage name>]                   # options of one stage, e.g. [drift] drag = "stokes"
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import check_choice, check_real, close_matches
from ..errors import ParameterError, SceneError
from ..parameter_sets import PARAMETER_SETS
from ..parameters import (Bend, ConveyingConditions, ConveyingLine, Gas, Material,
                          ParameterSet, ParticleStructure, Powder, RADIUS_FLOOR_WHY,
                          SMALLEST_RADIUS, StraightRun, Wall)

_GROUPS = {"material": Material, "structure": ParticleStructure, "gas": Gas,
           "conditions": ConveyingConditions, "powder": Powder}


@dataclass(frozen=True)
class SizeGrid:
    """Geometric grid of ``count`` particle radii from ``minimum`` to ``maximum`` (m)."""

    minimum: float
    maximum: float
    count: int = 41

    def radii(self) -> np.ndarray:
        if self.count == 1:
            return np.array([self.minimum])
        return np.geomspace(self.minimum, self.maximum, self.count)


@dataclass(frozen=True)
class Scene:
    """A validated scene: resolved parameters, requested outputs, stage options."""

    name: str
    description: str
    parameters: ParameterSet
    outputs: tuple[str, ...]
    figures: bool
    sizes: SizeGrid
    options: dict = field(hash=False)   # stage name -> options dataclass (all stages)
    overrides: dict = field(default_factory=dict, hash=False)   # as written, for the record
    source: str = "<string>"
    #: the parsed TOML, files resolved: for this package only (variants, the record of a
    #: report: :func:`scene_data`); everything else reads the typed fields
    parsed: dict = field(default_factory=dict, hash=False, compare=False, repr=False)
    figure_formats: tuple[str, ...] = ("png",)   # PNG always, SVG/PDF beside it on request
    #: the stage registry the scene was checked against, and that plans and runs it
    stages: Any = field(default=None, hash=False, compare=False, repr=False)
    #: where the scene's own values come from: "<stage>.<option>" or "parameters.<path>" →
    #: text (the scene's [sources] table), for the report's inputs
    sources: dict = field(default_factory=dict, hash=False, compare=False)
    #: the scene file as written (empty for a scene built from data), copied beside a report
    text: str = field(default="", hash=False, compare=False, repr=False)
    #: the scene's own [sweep], run beside it for its report (``None``: none)
    sweep: SweepSpec | None = field(default=None, hash=False, compare=False)
    #: the figures (file stems) the scene draws when ``figures`` is true: ``None``, every
    #: figure of the stages that run; else only these (each a figure of a planned stage)
    figure_names: tuple[str, ...] | None = None

    def draws(self, figure: str) -> bool:
        """Whether the scene draws the figure with file stem ``figure`` (of a stage it runs)."""
        return self.figures and (self.figure_names is None or figure in self.figure_names)

    def set_options(self, stage: str) -> tuple[str, ...]:
        """The names of the options of ``stage`` the scene sets itself (the rest are the
        stage's defaults)."""
        table = self.parsed.get(stage, {})
        return tuple(table) if isinstance(table, dict) else ()


@dataclass(frozen=True)
class SweepSpec:
    """A scene's [sweep]: the dotted keys varied over their values (the product grid gives
    the variants), the outputs gathered ('<stage>.<quantity>'), and the trends checked
    ((output, swept key, "increasing" | "decreasing"))."""

    vary: tuple[tuple[str, tuple], ...]
    outputs: tuple[str, ...]
    trends: tuple[tuple[str, str, str], ...] = ()

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.vary)

    def values(self) -> dict:
        """key → its values (a new dict)."""
        return {k: list(v) for k, v in self.vary}

    def describe(self) -> str:
        """'6 variants over parameters.conditions.air_speed (15.0, …), gathering …'."""
        import math
        count = math.prod(len(v) for _, v in self.vary)
        keys = "; ".join(f"{k} ({', '.join(map(str, v))})" for k, v in self.vary)
        return (f"{count} variant{'s' if count != 1 else ''} over {keys}, gathering "
                f"{', '.join(self.outputs)}")


def _stages():
    from ..stages import STAGES   # the registry, populated on import
    return STAGES


def builtin_scene_names() -> tuple[str, ...]:
    """Names of the scenes shipped inside the package."""
    folder = resources.files("powderbreak.scenes") / "builtin"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a built-in scene by name, or a scene file by path."""
    text = str(name_or_path)
    if text in builtin_scene_names():
        res = resources.files("powderbreak.scenes") / "builtin" / f"{text}.toml"
        return parse_scene(res.read_text(encoding="utf-8"), source=f"built-in scene {text!r}",
                           default_name=text)
    path = Path(text)
    if not path.is_file():
        raise SceneError(f"scene {text!r}: no such file and no built-in scene of that name"
                         f"{close_matches(text, builtin_scene_names())}; built-in scenes: "
                         f"{', '.join(builtin_scene_names())}")
    try:
        content = path.read_text(encoding="utf-8-sig")       # a BOM, as editors write it
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"scene file {str(path)!r} cannot be read: {exc}") from None
    return parse_scene(content, source=str(path), default_name=safe_name(path.stem),
                       base_dir=path.resolve().parent)


def safe_name(stem: str) -> str:
    """A scene name for the output folder from a file name: accents dropped, anything but
    letters, digits, '_', '-', '.' turned into '_'."""
    import unicodedata
    ascii_ = unicodedata.normalize("NFKD", stem).encode("ascii", "ignore").decode()
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", ascii_).strip("_.") or "scene"
    return name


def parse_scene(text: str, source: str = "<string>", default_name: str = "scene",
                base_dir=None) -> Scene:
    """Parse TOML text into a :class:`Scene`; every problem is a :class:`SceneError`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: not valid TOML: {exc}") from None
    return scene_from_data(data, source, default_name, base_dir, text=text)


def scene_from_data(data: dict, source: str = "<data>", default_name: str = "scene",
                    base_dir=None, text: str = "") -> Scene:
    """Build a :class:`Scene` from parsed TOML data (a plain dict, as a sweep edits it).

    Files the options name resolve against ``base_dir`` (the scene file's folder; the working
    directory for a scene given as text) and are stored as absolute paths. Every option of
    every stage is checked, and the stages the outputs need check their options against the
    parameters and sizes, before anything runs."""
    base_dir = Path.cwd() if base_dir is None else Path(base_dir)
    data = copy.deepcopy(data)
    stages = _stages()
    allowed = {"name", "description", "outputs", "figures", "figure_formats", "parameters",
               "sizes", "sweep", "sources",
               *stages}
    _reject_unknown(data, allowed, "")
    name = _typed(data.get("name", default_name), str, "name")
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise SceneError(f"name = {name!r}: allowed letters, digits, '_', '-', '.' only "
                         "(it names the output folder)")
    description = _typed(data.get("description", ""), str, "description")
    figures = data.get("figures", True)
    if not isinstance(figures, (bool, list)):
        raise SceneError(f"figures = {figures!r}: expected true, false or a list of figure "
                         "names")
    figure_formats = _figure_formats(data.get("figure_formats", ["png"]))
    outputs = _outputs(data.get("outputs"), stages)
    overrides = _typed(data.get("parameters", {}), dict, "parameters")
    params = _parameters(overrides)
    sizes = _sizes(_typed(data.get("sizes", {}), dict, "sizes"), params)
    options = {s: _options(stages[s].options, _typed(data.get(s, {}), dict, s), s,
                           moved=stages[s].moved_options)
               for s in stages}
    sources = _sources(_typed(data.get("sources", {}), dict, "sources"), params, stages)
    params = _sourced(params, overrides, sources, source)
    options = {s: _resolve_files(o, s, base_dir, data) for s, o in options.items()}
    sweep = _sweep(_typed(data.get("sweep", {}), dict, "sweep"))
    _fits_the_pipe(params, options)
    from ..pipeline.plan import plan_outputs
    radii = sizes.radii()
    order = plan_outputs(outputs, stages, options).order
    for stage in order:
        if stages[stage].validate is not None:
            stages[stage].validate(options[stage], params, radii)
    from ..stages._critical import check_one_critical_energy
    check_one_critical_energy(order, options)
    figure_names = None if isinstance(figures, bool) else _figure_names(figures, order, stages)
    scene = Scene(name=name, description=description, parameters=params, outputs=outputs,
                  figures=bool(figures), sizes=sizes, options=options, overrides=overrides,
                  source=source, parsed=data, figure_formats=figure_formats, stages=stages,
                  sources=sources, text=text, sweep=sweep, figure_names=figure_names)
    if sweep is not None:
        # the scene's own sweep: every variant a valid scene, every output one its plan reports
        check_outputs(order, sweep.outputs)
        build_variants(scene, sweep.values())
    return scene


# --- variants ------------------------------------------------------------------------------

def scene_data(scene: Scene) -> dict:
    """The scene as data (the parsed TOML, its files at absolute paths; a copy): what a
    report records and ``powderbreak rerun`` rebuilds the scene from."""
    return copy.deepcopy(scene.parsed)


def _assign(data: dict, key: str, value):
    parts = key.split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise SceneError(f"key {key!r}: {part!r} is not a table")
    node[parts[-1]] = value


def with_changes(scene: Scene, changes: dict, *, name: str | None = None,
                 source: str | None = None, drop=()) -> Scene:
    """A new scene: ``scene`` with dotted keys set (``{"parameters.conditions.air_speed":
    25.0, "outputs": ["fracture_rate"]}``), the dotted keys in ``drop`` removed, without its
    [sweep] (a variant is a plain scene), validated as a scene file is. A ``figures`` list the
    changes leave alone keeps the figures of the stages the new scene runs (none left:
    ``figures = false``)."""
    data = scene_data(scene)
    data.pop("sweep", None)
    for key in drop:
        *path, last = key.split(".")
        node = data
        for part in path:
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node.pop(last, None)
    for key, value in changes.items():
        _assign(data, key, value)
    data["name"] = name or scene.name
    listed = data.get("figures")
    if not isinstance(listed, list) or "figures" in changes:
        return scene_from_data(data, source or scene.source)
    # the scene's figures list, kept for the stages the changed scene still runs (a variant
    # that no longer plans a listed figure's stage is a valid scene all the same)
    from ..pipeline.plan import plan_scene
    every = scene_from_data({**data, "figures": True}, source or scene.source)
    planned = {f for s in plan_scene(every).order for f in every.stages[s].figure_names}
    data["figures"] = [f for f in listed if f in planned] or False
    return scene_from_data(data, source or scene.source)


@dataclass(frozen=True)
class Variant:
    """One point of a sweep's grid: its index, the values it assigns, and its scene."""

    index: int
    assignments: dict
    scene: Scene


def build_variants(scene: Scene, vary: dict) -> list[Variant]:
    """The product grid of ``vary`` (key → values) over ``scene``, every variant validated;
    an unknown key or a bad value raises :class:`SceneError` naming the variant."""
    import itertools
    if not vary:
        raise SceneError("sweep: give at least one key to vary")
    keys = list(vary)
    variants = []
    for i, combo in enumerate(itertools.product(*(vary[k] for k in keys))):
        assignments = dict(zip(keys, combo))
        try:
            variants.append(Variant(i, assignments, with_changes(
                scene, assignments, name=f"{scene.name}-{i:03d}",
                source=f"sweep variant {i}")))
        except SceneError as exc:
            raise SceneError(f"sweep variant {i} ({', '.join(f'{k} = {v!r}' for k, v in assignments.items())}): {exc}") from None
    return variants


def parse_values(text: str) -> list:
    """'0.5,1,true,stokes' → [0.5, 1, True, 'stokes'] (TOML-like scalars)."""
    out = []
    for item in text.split(","):
        item = item.strip()
        if item in ("true", "false"):
            out.append(item == "true")
            continue
        for kind in (int, float):
            try:
                out.append(kind(item))
                break
            except ValueError:
                continue
        else:
            out.append(item)
    return out


def output_names(scene: Scene) -> dict:
    """What a sweep's outputs may be for ``scene``: stage → the quantity patterns it reports
    (``limit_t*``: one per wall thickness), for the stages in the scene's plan."""
    from ..pipeline.plan import plan_scene
    return {name: scene.stages[name].quantities for name in plan_scene(scene).order}


def check_outputs(scene, outputs) -> None:
    """Every output is '<stage>.<quantity>' with a stage in the scene's plan and a quantity
    that stage reports; otherwise a :class:`SceneError` naming it, with a close match.
    ``scene`` is a scene or its planned stage names."""
    stages = _stages()
    names = (output_names(scene) if isinstance(scene, Scene)
             else {n: stages[n].quantities for n in scene})
    for out in outputs:
        if not isinstance(out, str):
            raise SceneError(f"sweep output {out!r}: expected a string '<stage>.<quantity>'")
        stage, dot, quantity = out.partition(".")
        every = [f"{s}.{q}" for s, qs in names.items() for q in qs]
        if not dot or stage not in stages:
            raise SceneError(f"sweep output {out!r}: expected '<stage>.<quantity>'"
                             f"{close_matches(out, every)}; `powderbreak sweep SCENE "
                             "--list-outputs` lists them")
        if stage not in names:
            raise SceneError(f"sweep output {out!r}: stage {stage!r} is not in the scene's plan "
                             f"({', '.join(names)})")
        if not stages[stage].reports(quantity):
            raise SceneError(f"sweep output {out!r}: stage {stage!r} reports "
                             f"{', '.join(stages[stage].quantities)}"
                             f"{close_matches(quantity, stages[stage].quantities)}")


# --- helpers -------------------------------------------------------------------------------

def _overridden(overrides: dict) -> list[str]:
    """The parameter paths a scene's [parameters] table sets ("conditions.air_speed",
    "line.wall.friction", "line" for the segments), as :func:`~powderbreak.parameters.flatten`
    names them."""
    paths = []
    for group in _GROUPS:
        paths += [f"{group}.{key}" for key in overrides.get(group, {})]
    line = overrides.get("line", {})
    paths += [f"line.wall.{key}" for key in line.get("wall", {})]
    paths += ["line.pipe_radius"] * ("pipe_radius" in line) + ["line"] * ("segments" in line)
    return paths


def _sources(table: dict, params: ParameterSet, stages) -> dict:
    """The scene's [sources]: each key a stage option ("fracture_rate.vp_f_mat") or a
    parameter ("parameters.conditions.air_speed"), each value a non-empty text."""
    from ..parameters import flatten
    known = {f"parameters.{path.split('[')[0]}" for path, *_ in flatten(params)}
    known |= {f"parameters.{g}" for g in (*_GROUPS, "line")}
    known |= {f"{name}.{f.name}" for name, st in stages.items() for f in st.option_fields()}
    out = {}
    for key, value in table.items():
        if key not in known:
            raise SceneError(f"sources.{key}: not a stage option or parameter path"
                             f"{close_matches(key, known)}; write \"<stage>.<option>\" or "
                             "\"parameters.<group>.<field>\"")
        if not isinstance(value, str) or not value.strip():
            raise SceneError(f"sources.{key} = {value!r}: expected a non-empty text saying "
                             "where the value comes from")
        out[key] = value.strip()
    return out


def _sourced(params: ParameterSet, overrides: dict, sources: dict, scene: str) -> ParameterSet:
    """The parameter set with the source of every value the scene changed: the scene's own
    [sources] text, or that the scene set it without one (never the set's source of a value
    the scene replaced)."""
    changed = _overridden(overrides)
    if not changed:
        return params
    new = dict(params.sources)
    for path in changed:
        text = sources.get(f"parameters.{path}")
        new[path] = (f"{scene}: {text}" if text else
                     f"set in {scene} (no source given: add it under [sources])")
    return dataclasses.replace(params, sources=new)


def _figure_formats(value) -> tuple[str, ...]:
    from ..plotting.figures import FORMATS
    _typed(value, list, "figure_formats")
    for i, f in enumerate(value):
        if f not in FORMATS:
            raise SceneError(f"figure_formats[{i}] = {f!r}: allowed {', '.join(map(repr, FORMATS))}"
                             f"{close_matches(str(f), FORMATS)}")
    # PNG is always written: the HTML report shows it
    return ("png",) + tuple(f for f in dict.fromkeys(value) if f != "png")


def _figure_names(value: list, order, stages) -> tuple[str, ...]:
    """A scene's list of figures to draw: each the file stem of a figure of a stage the scene
    runs, none twice, at least one (``figures = false`` draws none)."""
    drawn = {f: s for s in order for f in stages[s].figure_names}
    if not value:
        raise SceneError("figures = []: name at least one figure, or write figures = false "
                         "for none")
    for i, name in enumerate(value):
        if not isinstance(name, str):
            raise SceneError(f"figures[{i}] = {name!r}: expected a figure's name (a string)")
        if name not in drawn:
            every = {f: s.name for s in stages.values() for f in s.figure_names}
            why = (f"a figure of stage {every[name]!r}, which this scene does not run"
                   if name in every else "not a figure of any stage"
                   f"{close_matches(name, sorted(drawn))}")
            raise SceneError(f"figures[{i}] = {name!r}: {why}; the stages this scene runs "
                             f"draw {', '.join(sorted(drawn))}")
        if name in value[:i]:
            raise SceneError(f"figures[{i}] = {name!r}: named twice")
    return tuple(value)


_TYPE_WORDS = {str: "a string", bool: "true or false", dict: "a table", list: "an array",
               int: "an integer", float: "a number"}


def _typed(value, kind, path):
    ok = isinstance(value, kind) and not (kind in (int, float) and isinstance(value, bool))
    if kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not ok:
        raise SceneError(f"{path} = {value!r}: expected {_TYPE_WORDS[kind]}")
    return value


def _reject_unknown(table: dict, allowed, prefix: str):
    for key in table:
        if key not in allowed:
            where = f"{prefix}.{key}" if prefix else key
            raise SceneError(f"{where}: unknown key{close_matches(key, allowed)}; allowed: "
                             f"{', '.join(sorted(allowed))}")


def _outputs(value, stages) -> tuple[str, ...]:
    if value is None:
        raise SceneError("outputs: required; list what the run must produce, e.g. "
                         "outputs = [\"critical_energy\"]")
    _typed(value, list, "outputs")
    known = {out for st in stages.values() for out in st.provides}
    if not value:
        raise SceneError("outputs = []: list at least one output; known: " + ", ".join(sorted(known)))
    for i, out in enumerate(value):
        if not isinstance(out, str) or out not in known:
            hint = close_matches(out, known) if isinstance(out, str) else ""
            raise SceneError(f"outputs[{i}] = {out!r}: unknown output{hint}; known: "
                             f"{', '.join(sorted(known))}")
    return tuple(dict.fromkeys(value))


TRENDS = ("increasing", "decreasing")

#: stage options that are particle sizes: (stage, option, diameter?) — each must fit the pipe
_PARTICLE_SIZES = (("inlet_psd", "median_diameter", True),
                   ("inlet_psd", "characteristic_diameter", True),
                   ("drift", "full_model_radii", False))


def _fits_the_pipe(params, options):
    """A particle larger than the pipe is physically impossible: refuse it by name."""
    sigma = params.line.pipe_radius
    for stage, name, diameter in _PARTICLE_SIZES:
        value = getattr(options.get(stage), name, None)
        for v in np.atleast_1d(value if value is not None else []):
            radius = v / 2 if diameter else v
            if radius >= sigma:
                raise SceneError(f"{stage}.{name} = {v:g} m: a particle of that size does not "
                                 f"fit in the pipe (radius {sigma:g} m); sizes are in m (write "
                                 f"{name}_um for µm)")


def _sweep(sweep: dict) -> SweepSpec | None:
    """[sweep]: vary = {key = [values]}, outputs = ["stage.quantity"], trends = {output =
    "increasing" | "decreasing"} along the first key, or {output = {key = trend}} along any
    swept keys (checked on the variants in the report); ``None`` without ``vary``."""
    _reject_unknown(sweep, {"vary", "outputs", "trends"}, "sweep")
    vary = _typed(sweep.get("vary", {}), dict, "sweep.vary")
    for key, values in vary.items():
        if not isinstance(values, list) or not values:
            raise SceneError(f"sweep.vary.{key} = {values!r}: expected a non-empty array of values")
    outputs = _typed(sweep.get("outputs", []), list, "sweep.outputs")
    if vary and not outputs:
        raise SceneError("sweep.outputs: required with sweep.vary; list results as "
                         "'<stage>.<quantity>'")
    for i, out in enumerate(outputs):
        if not isinstance(out, str) or out.count(".") != 1:
            raise SceneError(f"sweep.outputs[{i}] = {out!r}: expected '<stage>.<quantity>'")
    trends = []
    for out, trend in _typed(sweep.get("trends", {}), dict, "sweep.trends").items():
        along = trend if isinstance(trend, dict) else {next(iter(vary), ""): trend}
        for key, sign in along.items():
            check_choice(f"sweep.trends.{out}" + (f".{key}" if isinstance(trend, dict) else ""),
                         sign, TRENDS, error=SceneError)
            if key not in vary:
                raise SceneError(f"sweep.trends.{out}.{key}: not a swept key "
                                 f"({', '.join(vary) or 'none'})")
        if out not in outputs:
            raise SceneError(f"sweep.trends.{out}: not one of sweep.outputs "
                             f"({', '.join(outputs) or 'none'})")
        trends += [(out, key, sign) for key, sign in along.items()]
    if not vary:
        return None
    return SweepSpec(tuple((k, tuple(v)) for k, v in vary.items()), tuple(outputs),
                     tuple(trends))


def _parameters(table: dict) -> ParameterSet:
    _reject_unknown(table, {"set", *_GROUPS, "line"}, "parameters")
    set_name = _typed(table.get("set", "report_table3"), str, "parameters.set")
    if set_name not in PARAMETER_SETS:
        raise SceneError(f"parameters.set = {set_name!r}: unknown parameter set"
                         f"{close_matches(set_name, PARAMETER_SETS)}; known: "
                         f"{', '.join(PARAMETER_SETS)}")
    base = PARAMETER_SETS[set_name]
    changes = {}
    for group, cls in _GROUPS.items():
        if group in table:
            sub = _typed(table[group], dict, f"parameters.{group}")
            changes[group] = _replace(getattr(base, group), sub, f"parameters.{group}", cls)
    if "line" in table:
        changes["line"] = _line(base.line, _typed(table["line"], dict, "parameters.line"))
    try:
        return dataclasses.replace(base, **changes) if changes else base
    except ParameterError as exc:           # a bound between groups (densities)
        raise _as_scene_error(exc, "ParameterSet", "parameters") from None


def _as_scene_error(exc: ParameterError, cls_name: str, path: str) -> SceneError:
    """Re-word 'Material.poisson_ratio = ...' as 'parameters.material.poisson_ratio = ...'."""
    msg = str(exc)
    msg = msg.replace(f"{cls_name}.", f"{path}.", 1) if msg.startswith(cls_name) else f"{path}: {msg}"
    return SceneError(msg)


#: one of a pair given in a scene replaces the other of the parameter set
_EXCLUSIVE = {"mass_loading": "solids_mass_flow", "solids_mass_flow": "mass_loading"}
#: optional fields a scene may set back to their "not given" meaning with a word
_WORDS = {"particle_speed": "computed"}


def _replace(obj, sub: dict, path: str, cls):
    names = {f.name for f in dataclasses.fields(cls)}
    _reject_unknown(sub, names, path)
    sub = dict(sub)
    for key, word in _WORDS.items():
        if key in sub and isinstance(sub[key], str):
            if sub[key] != word:
                raise SceneError(f"{path}.{key} = {sub[key]!r}: expected a number or {word!r}")
            sub[key] = None
    for key, other in _EXCLUSIVE.items():
        if key in sub and other in names and other not in sub:
            sub[other] = None
    if sub.get("kind") == "solid" and "wall_thickness_ratio" in names and \
            "wall_thickness_ratio" not in sub:
        sub["wall_thickness_ratio"] = None       # a solid particle over a hollow set has no wall
    try:
        return dataclasses.replace(obj, **sub)
    except ParameterError as exc:
        raise _as_scene_error(exc, cls.__name__, path) from None


def _line(base: ConveyingLine, table: dict) -> ConveyingLine:
    _reject_unknown(table, {"pipe_radius", "segments", "wall"}, "parameters.line")
    segments = base.segments
    wall = base.wall
    if "wall" in table:
        wall = _replace(base.wall, _typed(table["wall"], dict, "parameters.line.wall"),
                        "parameters.line.wall", Wall)
    if "segments" in table:
        raw = _typed(table["segments"], list, "parameters.line.segments")
        segments = tuple(_segment(s, f"parameters.line.segments[{i}]") for i, s in enumerate(raw))
    pipe_radius = table.get("pipe_radius", base.pipe_radius)
    try:
        return ConveyingLine(pipe_radius=pipe_radius, segments=segments, wall=wall)
    except ParameterError as exc:
        raise _as_scene_error(exc, "ConveyingLine", "parameters.line") from None


def _segment(raw, path):
    _typed(raw, dict, path)
    kind = raw.get("kind")
    try:
        check_choice(f"{path}.kind", kind, ("straight", "bend"), error=SceneError)
        if kind == "straight":
            _reject_unknown(raw, {"kind", "length"}, path)
            if "length" not in raw:
                raise SceneError(f"{path}.length: required for a straight run (m)")
            return StraightRun(length=raw["length"])
        _reject_unknown(raw, {"kind", "curvature_radius", "angle_deg"}, path)
        if "curvature_radius" not in raw:
            raise SceneError(f"{path}.curvature_radius: required for a bend (m)")
        angle = check_real(f"{path}.angle_deg", raw.get("angle_deg", 90.0), lower=0.0,
                           upper=360.0, upper_open=False, error=SceneError)
        return Bend(curvature_radius=raw["curvature_radius"], angle=math.radians(angle))
    except ParameterError as exc:
        raise _as_scene_error(exc, "StraightRun" if kind == "straight" else "Bend", path) from None


#: keys a scene may write with an explicit unit suffix: suffix → factor to SI
UNIT_SUFFIXES = {"_um": 1e6}      # divide by it (exact for whole micrometres)


def _with_units(table: dict, lengths, path: str) -> dict:
    """Resolve ``<key>_um`` (µm) into ``<key>`` (m) for the length keys; both is an error."""
    out = dict(table)
    for key in lengths:
        for suffix, factor in UNIT_SUFFIXES.items():
            if key + suffix not in out:
                continue
            if key in out:
                raise SceneError(f"{path}.{key} and {path}.{key}{suffix}: give one of them "
                                 f"(a bare number is SI, m; {suffix[1:]} states micrometres)")
            value = out.pop(key + suffix)
            scale = lambda v, k=key + suffix: (check_real(f"{path}.{k}", v, lower=0.0,
                                                          error=SceneError) / factor)
            out[key] = [scale(v) for v in value] if isinstance(value, list) else scale(value)
    return out


def _sizes(table: dict, params: ParameterSet) -> SizeGrid:
    table = _with_units(table, ("min", "max"), "sizes")
    _reject_unknown(table, {"min", "max", "count", "min_um", "max_um"}, "sizes")
    lo = check_real("sizes.min", table.get("min", params.particle_radius_range[0]), lower=0.0,
                    error=SceneError)
    hi = check_real("sizes.max", table.get("max", params.particle_radius_range[1]), lower=0.0,
                    error=SceneError)
    count = table.get("count", 41)
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 2000:
        raise SceneError(f"sizes.count = {count!r}: allowed an integer from 1 to 2000")
    sigma = params.line.pipe_radius
    for key, value in (("min", lo), ("max", hi)):
        if value >= sigma:
            raise SceneError(f"sizes.{key} = {value:g} m: a particle of that radius does not "
                             f"fit in the pipe (radius {sigma:g} m); radii are in m (write "
                             f"{key}_um for µm)")
        if value < SMALLEST_RADIUS:
            raise SceneError(f"sizes.{key} = {value:g} m: allowed from {SMALLEST_RADIUS:g} m "
                             f"({RADIUS_FLOOR_WHY}; write {key}_um for µm)")
    if hi < lo:
        raise SceneError(f"sizes.max = {hi:g}: must not be below sizes.min = {lo:g}")
    return SizeGrid(lo, hi, count)


def _resolve_files(options, stage, base_dir: Path, data: dict):
    """File options as absolute paths (relative ones against the scene's folder, mesh files
    also in meshes/), which must exist; the raw data gets the resolved paths too, so a sweep's
    variants find the same files wherever they run."""
    changes = {}
    for f in dataclasses.fields(options):
        value = getattr(options, f.name)
        if not (f.metadata.get("file") and value):
            continue
        path = Path(value).expanduser()
        candidates = [path] if path.is_absolute() else [base_dir / path, base_dir / "meshes" / path,
                                                         Path("meshes") / path]
        found = next((c for c in candidates if c.is_file()), None)
        if found is None:
            raise SceneError(f"{stage}.{f.name} = {value!r}: no such file (looked in "
                             f"{', '.join(str(c.parent) for c in candidates)})")
        changes[f.name] = str(found.resolve())
        data.setdefault(stage, {})[f.name] = changes[f.name]
    return dataclasses.replace(options, **changes) if changes else options


def _toml_value(value) -> str:
    """A scalar as TOML writes it (for messages that show the line to write)."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(value)


def _moved(table: dict, moved, path: str) -> None:
    """An option the stage no longer has (``Stage.moved_options``): say where it is set now,
    with the line to write there."""
    for key, value in table.items():
        if key in moved:
            group, _, name = moved[key].rpartition(".")
            why = (f" (a property of the {group.rpartition('.')[2]}, not a modelling choice)"
                   if group.startswith("parameters.") else "")
            raise SceneError(f"{path}.{key}: no longer an option of [{path}]; it is "
                             f"{moved[key]} now{why}: write `{name} = {_toml_value(value)}` "
                             f"in a [{group}] table")


def _options(cls, table: dict, path: str, moved=None):
    fields = {f.name: f for f in dataclasses.fields(cls)}
    lengths = [name for name, f in fields.items() if f.metadata.get("unit") == "m"]
    _moved(table, moved or {}, path)
    table = _with_units(table, lengths, path)
    _reject_unknown(table, set(fields) | {n + sfx for n in lengths for sfx in UNIT_SUFFIXES}, path)
    values = {}
    for key, value in table.items():
        values[key] = _option_value(fields[key], value, f"{path}.{key}")
    return cls(**values)


def _option_value(f: dataclasses.Field, value: Any, path: str):
    meta, default = f.metadata, f.default
    if isinstance(default, tuple):
        _typed(value, list, path)
        return tuple(_scalar(meta, default[0] if default else 0.0, v, f"{path}[{i}]")
                     for i, v in enumerate(value))
    return _scalar(meta, default, value, path)


def _scalar(meta, default, value, path):
    if meta.get("choices"):
        return check_choice(path, value, meta["choices"], error=SceneError)
    if isinstance(default, bool):
        return _typed(value, bool, path)
    if isinstance(default, str):
        return _typed(value, str, path)
    kind = int if isinstance(default, int) else float
    _typed(value, kind, path)
    check_real(path, value, lower=meta.get("lower"), upper=meta.get("upper"),
               lower_open=meta.get("lower_open", False), upper_open=meta.get("upper_open", False),
               error=SceneError)
    return kind(value)
