"""``powderbreak compression FILE``: agglomerate modulus, wall thickness and failure stresses
from single-particle compression tests, with their uncertainty, and the parameter-set
fragment they give."""

from pathlib import Path


EXAMPLES = """\
  powderbreak compression synthetic_agglomerates          the built-in (synthetic) example
  powderbreak compression tests.csv --wall 1 --criterion von_mises --out reports/compression/lot7"""


def add_parser(sub):
    p = sub.add_parser("compression", help="fit single-particle compression tests (modulus, "
                       "t/a, failure stress per criterion) through the finite elements")
    p.add_argument("file", help="CSV of curves (particle, diameter_um, displacement_um, "
                   "force_mN) or failure points (diameter_um, failure_displacement_um, "
                   "failure_force_mN), or the built-in example 'synthetic_agglomerates'")
    p.add_argument("--poisson", type=float, default=0.3, help="Poisson's ratio (default 0.3)")
    known = p.add_mutually_exclusive_group()
    known.add_argument("--wall", type=float, metavar="T", help="known t/a (1: solid)")
    known.add_argument("--modulus", type=float, metavar="E", help="known modulus (Pa)")
    p.add_argument("--criterion", choices=("pressure", "von_mises", "tension"),
                   default="pressure", help="failure criterion of the fragment")
    p.add_argument("--parameters", default="infant_formula_agglomerates",
                   help="parameter set the critical energies are computed for")
    p.add_argument("--out", metavar="DIR", help="default: reports/compression/<file stem>")
    p.add_argument("--cache-dir", metavar="DIR", help="cache of the finite-element load "
                   "curves (default: $POWDERBREAK_CACHE or ~/.cache/powderbreak)")


def execute(args) -> int:
    import warnings

    import numpy as np

    from ..calibration.compression import (comments, identify, implied_critical_energy,
                                           read_compression)
    from ..report.compression_report import write_compression_report
    from ..errors import ValidityWarning
    from ..parameter_sets import PARAMETER_SETS
    from .._files import check_output_folder
    out = Path(args.out) if args.out else Path("reports") / "compression" / Path(args.file).stem
    check_output_folder(out)
    tests = read_compression(args.file)
    params = PARAMETER_SETS[args.parameters]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)     # kept in fit.warnings
        fit = identify(tests, args.poisson, wall=args.wall, modulus=args.modulus,
                       cache_dir=args.cache_dir)
        radius = float(np.median([t.radius for t in tests]))
        energies = implied_critical_energy(fit, params.material, params.line.wall, radius,
                                           args.criterion, cache_dir=args.cache_dir)
    notes = comments(args.file)
    write_compression_report(fit, tests, args.file, out, energies, args.criterion, notes)
    for note in notes:               # what the data are (e.g. synthetic) heads the summary too
        print(note)
    print(f"{len(tests)} particles: E = {fit.modulus.describe()}")
    if fit.wall is not None:
        print(f"  t/a = {fit.wall.describe('.3g')}")
    print(f"  failure stress ({args.criterion}) = {fit.strengths[args.criterion].describe()}")
    for w in fit.warnings:
        print(f"  warning: {w}")
    print(f"report in {out}/report.html; fragment in {out}/fragment.toml")
    return 0
