"""``powderbreak fit CAMPAIGN``: fit the breakage parameters to a campaign's trials, with
their uncertainty; ``--holdout`` predicts the trials left out; writes a report."""

from pathlib import Path


EXAMPLES = """\
  powderbreak fit synthetic_plant --holdout "30 m/s" --bootstrap 10 --jobs 2
  powderbreak fit campaigns/line3/campaign.toml --out reports/fits/line3"""


def add_parser(sub):
    p = sub.add_parser("fit", help="fit breakage parameters to measured size distributions "
                       "before and after conveying, and predict held-out trials")
    p.add_argument("campaign", help="campaign TOML file, its folder, or a built-in example")
    p.add_argument("--holdout", action="append", default=[], metavar="TRIAL",
                   help="trial name to leave out of the fit and predict (repeatable)")
    p.add_argument("--bootstrap", type=int, default=0, metavar="N",
                   help="bootstrap replicates over trials (needs ≥ 4 fitted trials)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes for the bootstrap")
    p.add_argument("--dask", choices=("local",), help="bootstrap on a Dask LocalCluster")
    p.add_argument("--scheduler", metavar="ADDRESS", help="bootstrap on this Dask scheduler")
    p.add_argument("--out", metavar="DIR", help="default: reports/fits/<campaign name>")
    p.add_argument("--cache-dir", metavar="DIR", help="stage cache folder "
                   "(default: $POWDERBREAK_CACHE or ~/.cache/powderbreak)")


def execute(args) -> int:
    import warnings

    from ..calibration.campaign import load_campaign
    from ..calibration.fit import fit_campaign, holdout_errors
    from ..report.fit_report import write_fit_report
    from ..errors import PowderbreakError, ValidityWarning
    from ..pipeline import progress_bars
    if args.bootstrap < 0 or args.jobs < 1:
        raise PowderbreakError("--bootstrap must be ≥ 0 and --jobs ≥ 1")
    from .._files import check_output_folder
    campaign = load_campaign(args.campaign)
    for name in args.holdout:
        campaign.trial(name)
    out = Path(args.out) if args.out else Path("reports") / "fits" / campaign.name
    check_output_folder(out)
    executor, close = None, (lambda: None)
    if args.dask or args.scheduler:
        from ..studies.sweep import dask_executor
        executor, close = dask_executor(args.scheduler, max(args.jobs, 2))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)     # kept in result.warnings
            result = fit_campaign(campaign, holdout=tuple(args.holdout), bootstrap=args.bootstrap,
                                  jobs=args.jobs, executor=executor, cache_dir=args.cache_dir,
                                  progress=progress_bars(not args.quiet))
    finally:
        close()
    holdout = holdout_errors(result, campaign) if args.holdout else None
    write_fit_report(result, campaign, out, holdout)
    if campaign.label:
        print(campaign.label)
    for n in result.names:
        print(f"{n} = {result.values[n]:.4g} ± {result.error(n):.2g} "
              f"({100 * result.log_errors[n]:.2g} %)")
    print(f"reduced χ² {result.chi2 / result.dof:.3g} over {len(result.fitted_trials)} trials")
    for name, h in (holdout or {}).items():
        print(f"  held out {name}: rms cumulative error {h['cumulative_rms']:.3g}, D[4,3] "
              f"{100 * h['d43']:+.2g} %")
    for w in result.warnings:
        print(f"  warning: {w}")
    print(f"report in {out}/report.html")
    return 0
