"""``powderbreak run [SCENE] [--out DIR] [--no-cache]``: run a scene and write its report."""

from __future__ import annotations

import sys

DEFAULT_SCENE = "infant_formula"

EXAMPLES = """\
  powderbreak run                      the default scene (infant_formula) into reports/
  powderbreak run plant_air_speed --out /tmp/plant
  powderbreak run my_scene.toml --no-cache --quiet
  powderbreak run plant_regime --bundle         also reports/plant_regime.zip, to mail
  powderbreak run --convergence reports/convergence   quote the convergence study"""


def add_parser(sub):
    from ._options import jobs
    p = sub.add_parser("run", help="run a scene (default: the built-in 'infant_formula') and "
                       "write its report")
    p.add_argument("scene", nargs="?", default=DEFAULT_SCENE,
                   help="built-in scene name or path to a scene TOML file")
    p.add_argument("--out", metavar="DIR", help="output folder (default: reports/<scene>)")
    p.add_argument("--no-cache", action="store_true", help="recompute every stage")
    p.add_argument("--cache-dir", metavar="DIR", help="stage cache folder "
                   "(default: $POWDERBREAK_CACHE or ~/.cache/powderbreak)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--convergence", metavar="DIR",
                   help="a convergence study (powderbreak convergence --out DIR) for the report "
                        "to quote beside the stages that ran")
    p.add_argument("--bundle", action="store_true",
                   help="also write the report folder as one zip beside it (<out>.zip), "
                        "which opens anywhere with its tables and fields")
    p.add_argument("--jobs", type=jobs, default="auto", metavar="N",
                   help="worker processes for the stages that do not depend on each other "
                        "(default auto: 2 on a machine with two cores or more)")


def execute(args) -> int:
    from pathlib import Path

    from ..report import report_scene
    from .._files import check_output_folder
    from ..scenes import load_scene
    scene = load_scene(args.scene)
    check_output_folder(Path(args.out) if args.out else Path("reports") / scene.name)
    report = report_scene(scene, args.out, use_cache=not args.no_cache,
                          cache_dir=args.cache_dir, progress=not args.quiet, jobs=args.jobs,
                          convergence=args.convergence)
    import time
    run = report.run
    n_cached = sum(run.cached.values())
    sweep = (f", a sweep of {len(report.sweep.result.rows)} variants"
             if report.sweep is not None else "")
    # the whole command, from the imports to the report written, beside the stages' own time
    print(f"{scene.name}: {len(run.plan.order)} stages ({n_cached} from cache){sweep} in "
          f"{time.perf_counter() - args.started:.2f} s (stages {run.wall_seconds:.2f} s); "
          f"report in {report.out_dir}/report.html")
    if args.bundle:
        from ..report.writer import bundle
        print(f"  bundle: {bundle(report.out_dir)}")
    for name in run.plan.order:
        for w in run.results[name].warnings:
            print(f"  warning [{name}]: {w}", file=sys.stderr)
    failed = report.failed_checks()
    for name, c in failed:
        print(f"  validation FAILED [{name}]: {c.oracle}: error {c.error:.3g} > "
              f"{c.tolerance:.3g}", file=sys.stderr)
    return 1 if failed else 0
