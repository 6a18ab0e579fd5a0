"""``powderbreak convergence``: error against run time of the numerical kernels."""


EXAMPLES = """\
  powderbreak convergence              every study, median of 3 runs per point
  powderbreak convergence --study contact --study population --repeats 5"""


def add_parser(sub):
    p = sub.add_parser("convergence", help="error against run time of the FE stress field, the "
                       "contact solve, the transport ODE, the population balance and the bend "
                       "tracking")
    p.add_argument("--out", default="reports/convergence", metavar="DIR",
                   help="output folder (default: reports/convergence, where scene reports "
                   "find it)")
    p.add_argument("--repeats", type=int, default=3, help="runs per point (median)")
    p.add_argument("--study", action="append", choices=("fe_stress", "contact", "transport",
                                                         "population", "tracking_step",
                                                         "tracking_entry"),
                   help="run only these (repeatable)")


def execute(args) -> int:
    from ..errors import PowderbreakError
    from ..pipeline import progress_bars
    from ..studies.convergence import STUDIES, run_convergence
    from .._files import check_output_folder
    if args.repeats < 1:
        raise PowderbreakError(f"--repeats {args.repeats}: allowed 1 or more")
    check_output_folder(args.out)
    result = run_convergence(args.out, args.repeats, tuple(args.study or STUDIES),
                             progress=progress_bars(not args.quiet))
    for name, study in result.items():
        best = min(study["rows"], key=lambda r: r["error"])
        print(f"{name}: best error {best['error']:.2e} in {best['seconds']:.3g} s ({best['knob']})")
    print(f"written to {args.out}/convergence.md")
    return 0
