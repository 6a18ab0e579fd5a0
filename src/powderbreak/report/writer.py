"""Write a run's report into a folder, atomically.

Everything goes into a temporary sibling folder first; only when every file is written is
the old folder replaced, so a failed run leaves the previous report intact and no
half-written files.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import math
import os
import platform
import shutil
import sys
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np

from .._version import __version__
from .._files import atomic_directory, current_umask
from ..errors import ParameterError
from ..parameters import flatten
from ..pipeline.questions import QUESTIONS
from ..units import unit_of
from ..scenes import scene_data
from .sweep import key_units, labelled, plot_sweep_outputs, sweep_units, write_sweep_table
from .tables import write_table
from .document import (Bullets, Contents, FigureBlock, Heading, Links, Paragraph, TableBlock,
                       to_html, to_markdown)

DEPENDENCIES = ("numpy", "scipy", "matplotlib", "scikit-fem", "meshio", "tqdm")

def fmt(value) -> str:
    """A number with 4 significant digits; other values as text; ``None`` (not applicable)
    as "none"."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int,)) and not isinstance(value, bool):
        return str(value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(x):
        return str(x)
    return f"{x:.4g}"


def versions() -> dict:
    out = {"python": platform.python_version(), "powderbreak": __version__}
    for dist in DEPENDENCIES:
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def _jsonable(value):
    """A value for summary.json: a number that does not exist (nan, inf: a criterion never
    reached, a tolerance without bound) is null, which every JSON reader takes."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item"):
        return _jsonable(value.item())
    return value


def check_finite(run) -> None:
    """Nothing non-finite reaches a report: a stage that produced nan or inf for a quantity
    failed, and the run fails with its name (the previous report stays)."""
    from ..errors import PowderbreakError

    class NonFiniteResult(PowderbreakError):
        exit_code = 1
    for name in run.plan.order:
        for key, q in run.results[name].quantities.items():
            v = q.value
            if isinstance(v, (float, int, np.floating)) and not isinstance(v, bool) \
                    and not math.isfinite(float(v)):
                raise NonFiniteResult(f"stage {name!r} computed {key} = {v} (not finite); no "
                                      "report was written — the inputs lead the model outside "
                                      "its range (run with --debug, or report this)")


def summary(run, figure_files, table_files, sweep=None) -> dict:
    scene = run.scene
    return {
        "schema_version": SUMMARY_SCHEMA,
        "scene": scene.name,
        "description": scene.description,
        "source": scene.source,
        "parameter_set": scene.parameters.name,
        "outputs": list(scene.outputs),
        "stages_run": [{"name": n, "reason": run.plan.reasons[n], "seconds": run.seconds[n],
                        "cached": run.cached[n]} for n in run.plan.order],
        "stages_skipped": [{"name": n, "reason": why} for n, why in run.plan.skipped.items()],
        "figure_seconds": run.figure_seconds,
        "wall_seconds": run.wall_seconds,
        "workers": run.workers,
        "results": {n: {q: {"value": _jsonable(v.value), "unit": v.unit,
                            "description": v.description}
                        for q, v in run.results[n].quantities.items()}
                    for n in run.plan.order},
        "checks": [{"stage": n, "oracle": c.oracle, "error": _jsonable(c.error),
                    "tolerance": _jsonable(c.tolerance), "rate": _jsonable(c.rate),
                    "passed": c.passed}
                   for n, c in _all_checks(run, sweep)],
        "sweep": None if sweep is None else {
            "keys": list(sweep.result.keys), "outputs": list(sweep.result.outputs),
            "seconds": sweep.seconds,
            "rows": [{k: _jsonable(v) for k, v in r.items() if k != "traceback"}
                     for r in sweep.result.rows]},
        "notes": {n: run.results[n].notes for n in run.plan.order},
        "answers": {q: a for n in run.plan.order for q, a in run.results[n].answers.items()},
        "warnings": {n: run.results[n].warnings for n in run.plan.order},
        "figures": figure_files,
        "figures_left_out": figures_left_out(run),
        "files": [f for n in run.plan.order for f in run.results[n].files],
        "tables": table_files,
        "inputs": inputs(run),
        "versions": versions(),
        "commit": _commit(),
        "platform": platform.platform(),
        "command": command_line(),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }


#: the layout of summary.json: 2 adds ``inputs`` (every resolved input with its unit and
#: source, and the scene as resolved, which ``powderbreak rerun`` reads), ``command``,
#: ``platform`` and ``commit``; 3 adds ``figures_left_out`` (the figures a scene's
#: ``figures`` list leaves out)
SUMMARY_SCHEMA = 3


def option_rows(scene, stages) -> list[tuple[str, object, str, str]]:
    """(stage.option, value, unit, source) of every option of the given stages: the scene's
    [sources] text, or that the scene set the value, or the stage's default."""
    from ..stages import STAGES
    rows = []
    for name in stages:
        given = scene.set_options(name)
        for f in STAGES[name].option_fields():
            key = f"{name}.{f.name}"
            value = getattr(scene.options[name], f.name)
            if key in scene.sources:
                source = f"{scene.source}: {scene.sources[key]}"
            elif f.name in given:
                source = f"set in {scene.source} (no source given)"
            else:
                source = "default of the stage"
            rows.append((key, value, unit_of(value, f.metadata.get("unit", "")), source))
    return rows


def _plain(value):
    """A value as JSON holds it: tuples as lists, non-finite floats as null."""
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item"):
        return _plain(value.item())
    return value


def inputs(run) -> dict:
    """Every resolved input of a run, each with its unit and source, and the scene as
    resolved (its files at absolute paths): what ``powderbreak rerun`` rebuilds it from."""
    scene = run.scene
    row = lambda path, value, unit, source: {"path": path, "value": _plain(value),
                                             "unit": unit, "source": source}
    return {
        "parameter_set": scene.parameters.name,
        "parameters": [row(*r) for r in flatten(scene.parameters)],
        "options": [row(*r) for r in option_rows(scene, run.plan.order)],
        "sizes": {"minimum": scene.sizes.minimum, "maximum": scene.sizes.maximum,
                  "count": scene.sizes.count, "unit": "m", "grid": "geometric",
                  "radii": _plain(scene.sizes.radii().tolist())},
        "scene": _plain(scene_data(scene)),
        "scene_file": "scene.toml" if scene.text else None,
    }


def command_line(argv=None) -> list:
    """The command as one would type it again: the program as ``powderbreak`` whether it ran
    as the installed script or as ``python -m powderbreak`` (whose ``__main__.py`` path is
    this machine's, and would mean nothing in a shared report); any other program (Python,
    a test runner) as it is."""
    argv = list(sys.argv if argv is None else argv)
    if argv:
        program = Path(argv[0])
        if program.name == "powderbreak" or (program.name == "__main__.py"
                                             and program.parent.name == "powderbreak"):
            return ["powderbreak", *argv[1:]]
    return argv


def _changed_groups(params) -> str:
    """What a scene changed of its parameter set, said beside the set's description (which
    describes the set's own line and powder, not the scene's)."""
    import dataclasses

    from ..parameter_sets import PARAMETER_SETS
    base = PARAMETER_SETS.get(params.name)
    if base is None:
        return ""
    changed = [f.name for f in dataclasses.fields(params)
               if f.compare and f.name not in ("name", "description")
               and getattr(params, f.name) != getattr(base, f.name)]
    if not changed:
        return ""
    named = changed[0] if len(changed) == 1 else f"{', '.join(changed[:-1])} and {changed[-1]}"
    return f" This scene changes the set's {named}: its own values are in the inputs below."


def _commit():
    """The git commit of the package's source tree, where it is one (an editable install)."""
    import subprocess
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0 or not out.stdout.strip():
        return None
    dirty = subprocess.run(["git", "-C", str(here), "diff", "--quiet", "HEAD", "--", "."],
                           capture_output=True, timeout=5, check=False).returncode
    return out.stdout.strip() + ("+modified" if dirty else "")


def _all_checks(run, sweep=None):
    """(stage, check) of every stage that ran, then the sweep's trend checks."""
    return ([(n, c) for n in run.plan.order for c in run.results[n].checks]
            + [("sweep", c) for c in (sweep.checks if sweep is not None else ())])


def _sweep_blocks(sweep, files, scene):
    """The scene's sweep: one row per variant, a figure per output, the trend checks."""
    if sweep is None:
        return []
    sw = sweep.result
    units, keys = sweep_units(sw), key_units(scene, sw.keys)
    header = (*(labelled(k, keys[k]) for k in sw.keys),
              *(labelled(o, units[o]) for o in sw.outputs), "status")
    rows = tuple((*(fmt(r[k]) for k in sw.keys), *(fmt(r.get(o, "")) for o in sw.outputs),
                  r["error"] or ("checks failed: " + "; ".join(r["failed_checks"])
                                 if r["failed_checks"] else "ok")) for r in sw.rows)
    blocks = [Heading(2, "Sweep"),
              Paragraph(f"{len(sw.rows)} variants of this scene over {', '.join(sw.keys)} "
                        f"({fmt(sweep.seconds)} s; stages shared by several variants computed "
                        f"once: {', '.join(sw.shared_stages) or 'none'})."),
              TableBlock(header, rows),
              Links((("sweep.csv", "the sweep table (CSV, full precision)"),))]
    blocks += [FigureBlock(f[0], f"{o} against {sw.keys[0]}, one line per combination of "
                           "the other swept keys.", tuple(f[1:])) for o, f in files]
    checks = sweep.checks
    if checks:
        blocks.append(Bullets(tuple(f"{c.oracle}: {'pass' if c.passed else 'FAIL'} (error "
                                    f"{fmt(c.error)})" for c in checks)))
    return blocks


def read_convergence(folder):
    """The convergence study in ``folder`` (what ``powderbreak convergence --out`` wrote):
    (its data, the folder); a clear error when it is not there or not readable."""
    folder = Path(folder)
    path = folder / "convergence.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        data["studies"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ParameterError(f"convergence folder {str(folder)!r}: no readable "
                             f"convergence.json there ({type(exc).__name__}); run `powderbreak "
                             f"convergence --out {folder}` first") from None
    return data, folder


def _convergence_blocks(run, convergence):
    data, _ = convergence
    ran = set(run.plan.order)
    head = [Heading(2, "Error against run time")]
    if data is None:
        return head + [Paragraph("No convergence study was given for this report: run "
                                 "`powderbreak convergence --out DIR`, then this scene with "
                                 "`--convergence DIR` to include it.")]
    rows = [(name, r["knob"], fmt(r["seconds"]), fmt(r["error"]))
            for name, study in data["studies"].items() if ran & set(study["stages"])
            for r in study["rows"]]
    if not rows:
        return []
    return head + [Paragraph(f"From the convergence study (median of {data['repeats']} runs per "
                             "point) for the numerical kernels of the stages that ran: pick a "
                             "resolution for the accuracy you need."),
                   TableBlock(("kernel", "resolution", "seconds", "error"), tuple(rows)),
                   FigureBlock("convergence.png", "Error against run time of the kernels.")]


def figures_left_out(run) -> list[str]:
    """The figures (file stems) of the stages that ran that the scene's ``figures`` list
    leaves out (none when it draws all of them, or none at all)."""
    scene = run.scene
    if not scene.figures or scene.figure_names is None:
        return []
    return [f for n in run.plan.order for f in scene.stages[n].figure_names
            if not scene.draws(f)]


def _document(run, figures_by_stage, table_files, convergence=(None, None),
              sweep=None, sweep_files=()) -> list:
    from ..stages import STAGES
    scene = run.scene
    params = scene.parameters
    blocks = [Heading(1, f"powderbreak report: {scene.name}")]
    if scene.description:
        blocks.append(Paragraph(scene.description))
    blocks.append(Paragraph(f"Scene {scene.source}; parameter set '{params.name}': "
                            f"{params.description}{_changed_groups(params)}"))
    blocks += [Contents(), Heading(2, "Inputs"),
               TableBlock(("quantity", "value", "unit", "source"),
                          tuple((p, fmt(v) if not isinstance(v, tuple) else
                                 ", ".join(fmt(x) for x in v), u, s)
                                for p, v, u, s in flatten(params))),
               Paragraph(f"Particle radii: {scene.sizes.count} values from "
                         f"{fmt(scene.sizes.minimum)} m to {fmt(scene.sizes.maximum)} m "
                         "(geometric grid)."),
               Heading(3, "Options of the stages that ran"),
               TableBlock(("option", "value", "unit", "source"),
                          tuple((k, fmt(v) if not isinstance(v, tuple) else
                                 ", ".join(fmt(x) for x in v), u, src)
                                for k, v, u, src in option_rows(scene, run.plan.order))),
               Paragraph(("The scene as given is scene.toml beside this report; " if scene.text
                          else "") + "summary.json's inputs hold every value above at full "
                         "precision, with the scene as resolved: `powderbreak rerun <this "
                         "folder>` computes the report again.")]
    left_out = figures_left_out(run)
    drawn = {f.name for items in run.figures.values() for f in items}
    idle = [f for f in scene.figure_names or () if f not in drawn] if scene.figures else []
    if left_out or idle:
        blocks.append(Paragraph(" ".join(
            ([f"Figures: the scene's `figures` list leaves out {len(left_out)} "
              f"figure{'s' if len(left_out) != 1 else ''} of its stages: "
              f"{', '.join(left_out)}. With `figures = true` in the scene, its stages draw "
              "all of their figures."] if left_out else [])
            + ([f"Listed but not drawn, since its stage has nothing for them to show in this "
                f"scene (a line without bends, say): {', '.join(idle)}."] if idle else []))))
    answers = {q: (n, run.results[n].answers[q]) for n in run.plan.order
               for q in run.results[n].answers}
    if answers:
        blocks.append(Heading(2, "Answers to the source report's questions"))
        files = {f for items in figures_by_stage.values() for f, _, _ in items}
        for question in QUESTIONS.values():
            if question.name not in answers:
                continue
            stage, text = answers[question.name]
            shown = [f"{f}.png" for f in question.figures if f"{f}.png" in files]
            # each figure is shown once, in its stage's section; the answer names them
            blocks += [Heading(3, question.text), Paragraph(text + (f" (Figures: {', '.join(shown)}, "
                                                               "in the stages below.)"
                                                               if shown else ""))]
    for name in run.plan.order:
        result, stage = run.results[name], STAGES[name]
        blocks.append(Heading(2, f"Stage {name}: {stage.description}"))
        if result.quantities:
            blocks.append(TableBlock(("result", "value", "unit", "meaning"),
                                     tuple((q, fmt(v.value), v.unit, v.description)
                                           for q, v in result.quantities.items())))
        if result.notes:
            blocks.append(Bullets(tuple(result.notes)))
        if result.warnings:
            blocks.append(Bullets(tuple(f"Warning: {w}" for w in result.warnings)))
        for fname, caption, alt in figures_by_stage.get(name, []):
            blocks.append(FigureBlock(fname, caption, alt))
        links = [(table_files[f"{name}.{t}"], f"table {t} (CSV, full precision; empty cell: "
                  f"no value): {result.tables[t].description}") for t in result.tables]
        links += [(f, "field for ParaView (VTU, SI units)") for f in result.files
                  if f.endswith(".vtu")]
        if links:
            blocks.append(Links(tuple(links)))
    blocks += _sweep_blocks(sweep, sweep_files, scene)
    blocks += _convergence_blocks(run, convergence)
    checks = _all_checks(run, sweep)
    if checks:
        blocks += [Heading(2, "Validation"),
                   TableBlock(("stage", "oracle", "error", "tolerance", "rate", "status"),
                              tuple((n, c.oracle, fmt(c.error), fmt(c.tolerance),
                                     fmt(c.rate) if c.rate is not None else "–",
                                     "pass" if c.passed else "FAIL") for n, c in checks))]
    blocks += [Heading(2, "Stages"),
               TableBlock(("stage", "status", "why", "seconds"),
                          tuple((n, "cached" if run.cached[n] else "ran", run.plan.reasons[n],
                                 fmt(run.seconds[n])) for n in run.plan.order)
                          + tuple((n, "skipped", why, "–") for n, why in run.plan.skipped.items()))]
    refs = [r for n in run.plan.order for r in STAGES[n].references]
    if refs:
        blocks += [Heading(2, "References"), Bullets(tuple(dict.fromkeys(refs)))]
    v = versions()
    blocks.append(Paragraph("Versions: " + ", ".join(f"{k} {val}" for k, val in v.items())))
    return blocks


def write_report(run, target: Path, convergence=(None, None), sweep=None) -> Path:
    """Write summary.json, report.md, report.html, figures and tables of ``run`` (a
    :class:`~powderbreak.pipeline.RunResult`) to ``target``, atomically.

    The run's rendered figures are written in each of their formats; report.html embeds the
    PNG figures, so it is complete on its own. ``convergence`` is a study read by
    :func:`read_convergence` (or none), quoted for the stages that ran; ``sweep`` the scene's
    own sweep (a :class:`~powderbreak.studies.sweep.SceneSweep`), or none.
    """
    target = Path(target)
    check_finite(run)
    formats = run.scene.figure_formats
    figures = [(name, fig) for name in run.plan.order for fig in run.figures.get(name, ())]
    with atomic_directory(target) as tmp:
        figures_by_stage, figure_files = {}, []
        for stage, fig in figures:
            names = [f"{fig.name}.{ext}" for ext in fig.files]
            for fname, content in zip(names, fig.files.values()):
                (tmp / fname).write_bytes(content)
            caption = fig.caption
            if fig.defects:
                caption += " (Layout check: " + "; ".join(fig.defects) + ".)"
            figures_by_stage.setdefault(stage, []).append((names[0], caption,
                                                           tuple(names[1:])))
            figure_files += names
        for name in run.plan.order:
            for fname, content in run.results[name].files.items():
                (tmp / fname).write_bytes(content)
        table_files = {}
        for name in run.plan.order:
            for tname, table in run.results[name].tables.items():
                fname = f"{name}_{tname}.csv"
                write_table(tmp / fname, table)
                table_files[f"{name}.{tname}"] = fname
        sweep_files = []
        if sweep is not None:
            units = key_units(run.scene, sweep.result.keys)
            write_sweep_table(sweep.result, tmp / "sweep.csv", units)
            if run.scene.figures:
                sweep_files = plot_sweep_outputs(sweep.result, tmp, formats, units)
                figure_files += [n for _, names in sweep_files for n in names]
            table_files["sweep"] = "sweep.csv"
        relevant = convergence[0] is not None and any(
            set(run.plan.order) & set(st["stages"]) for st in convergence[0]["studies"].values())
        if relevant and (convergence[1] / "convergence.png").is_file():
            shutil.copyfile(convergence[1] / "convergence.png", tmp / "convergence.png")
            figure_files.append("convergence.png")
        if run.scene.text:
            (tmp / "scene.toml").write_text(run.scene.text, encoding="utf-8")
        (tmp / "summary.json").write_text(
            json.dumps(summary(run, figure_files, table_files, sweep), indent=2,
                       ensure_ascii=False)
            + "\n", encoding="utf-8")
        blocks = _document(run, figures_by_stage, table_files, convergence, sweep, sweep_files)
        (tmp / "report.md").write_text(to_markdown(blocks), encoding="utf-8")
        (tmp / "report.html").write_text(to_html(blocks, f"powderbreak: {run.scene.name}",
                                                 embed_from=tmp), encoding="utf-8")
    return target


def bundle(folder) -> Path:
    """One zip of a report folder, ``<folder>.zip`` beside it, that opens anywhere: every file
    under ``<folder name>/`` in it, so that the report's links to its tables, fields and
    figures resolve once it is unpacked. Written atomically (a temporary file, then a rename).
    """
    import zipfile
    folder = Path(folder)
    if not (folder / "summary.json").is_file():
        from ..errors import OutputError
        raise OutputError(f"{str(folder)!r} is not a report folder (no summary.json)")
    target = folder.with_name(folder.name + ".zip")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.tmp-{os.getpid()}-", dir=folder.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            for path in sorted(folder.rglob("*")):
                if path.is_file():
                    zf.write(path, Path(folder.name) / path.relative_to(folder))
        os.chmod(tmp, 0o666 & ~current_umask())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return target


def write_document(target, title, blocks, summary: dict, files: dict | None = None,
                   tables: dict | None = None) -> Path:
    """Write a report that is not a scene run (a compression fit, a campaign fit) with the same
    machinery, atomically: summary.json, report.md, report.html, extra files (name → bytes)
    and CSV tables (name → :class:`~powderbreak.pipeline.stage.Table`)."""
    target = Path(target)
    with atomic_directory(target) as tmp:
        for name, content in (files or {}).items():
            (tmp / name).write_bytes(content)
        for name, table in (tables or {}).items():
            write_table(tmp / name, table)
        summary = dict(summary, versions=versions(),
                       created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, ensure_ascii=False,
                                                     default=_jsonable) + "\n", encoding="utf-8")
        (tmp / "report.md").write_text(to_markdown(blocks), encoding="utf-8")
        (tmp / "report.html").write_text(to_html(blocks, title, embed_from=tmp),
                                         encoding="utf-8")
    return target
