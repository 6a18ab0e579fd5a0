"""``powderbreak rerun REPORT_DIR [--out DIR]``: compute a report again from its folder."""

from __future__ import annotations

EXAMPLES = """\
  powderbreak rerun reports/plant_regime             recompute it in place
  powderbreak rerun /mnt/shared/line_a --out /tmp/line_a --no-cache"""


def add_parser(sub):
    from ._options import jobs
    p = sub.add_parser("rerun", help="compute a report again from the inputs its folder "
                       "records (summary.json)")
    p.add_argument("report", metavar="REPORT_DIR", help="a report folder written by "
                   "'powderbreak run'")
    p.add_argument("--out", metavar="DIR", help="output folder (default: REPORT_DIR itself)")
    p.add_argument("--no-cache", action="store_true", help="recompute every stage")
    p.add_argument("--cache-dir", metavar="DIR", help="stage cache folder "
                   "(default: $POWDERBREAK_CACHE or ~/.cache/powderbreak)")
    p.add_argument("--jobs", type=jobs, default="auto", metavar="N",
                   help="worker processes (default auto)")


def recorded_scene(folder):
    """The scene a report folder records: summary.json's ``inputs.scene`` (the scene as
    resolved), with the scene file's text beside it where there is one."""
    import json
    from pathlib import Path

    from ..errors import SceneError
    from ..scenes.model import scene_from_data
    folder = Path(folder)
    path = folder / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SceneError(f"{str(folder)!r}: no summary.json; give a folder written by "
                         "'powderbreak run'") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SceneError(f"{str(path)!r} cannot be read: {exc}") from None
    recorded = (summary.get("inputs") or {}).get("scene") if isinstance(summary, dict) else None
    if not isinstance(recorded, dict):
        raise SceneError(f"{str(path)!r} records no scene (schema_version "
                         f"{summary.get('schema_version', 1)!r}; reports from powderbreak "
                         "before summary schema 2 cannot be rerun: run their scene again)")
    text_file = folder / "scene.toml"
    text = text_file.read_text(encoding="utf-8") if text_file.is_file() else ""
    # the recorded source, so that every source text of the inputs comes out as it was
    return scene_from_data(recorded, source=summary.get("source", "a scene"),
                           default_name=summary.get("scene", "scene"), base_dir=folder,
                           text=text), summary


def execute(args) -> int:
    from pathlib import Path

    from ..report import report_scene
    from .._files import check_output_folder
    scene, summary = recorded_scene(args.report)
    out = Path(args.out) if args.out else Path(args.report)
    check_output_folder(out)
    report = report_scene(scene, out, use_cache=not args.no_cache, cache_dir=args.cache_dir,
                          progress=not args.quiet, jobs=args.jobs)
    print(f"{scene.name}: rerun of {args.report} in {report.seconds:.2f} s; report in "
          f"{report.out_dir}/report.html")
    return 1 if report.failed_checks() else 0
