"""Benchmark: the default scene cold (an empty cache), idle and beside two busy background
processes, with its stages side by side on two processes (the default) and on one,
interleaved, and warm (every stage from the cache).

    python tests/benchmarks/bench_scene.py [--repeats 3] [--out reports/benchmarks]

Writes scene.md: medians of ``repeats`` runs of ``powderbreak run`` in a fresh process each
(imports included, as a user sees it), with each stage's share of the last cold run.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from powderbreak.studies.timing import background_load, benchmark_arguments

#: the landed code's figures (issue 12), idle and with two busy processes, and the targets
PREVIOUS = {"idle": 21.0, "busy": 45.0}
TARGETS = {"idle": 12.0, "busy": 20.0}
#: this benchmark's last run (an earlier session, before the figure changes below)
BEFORE = {("idle", "2"): 10.6, ("idle", "1"): 15.4, ("busy", "2"): 19.3, ("busy", "1"): 23.8}
JOBS = ("2", "1")
#: issue 24's target for the figures' share of the cold run's CPU, and this benchmark's
#: last measurement of it before the default scene drew only the figures of its answers
#: (12.7 %, its stages' 20 figures; 14.7 % before minor ticks were drawn as marks and PNG
#: rows went unfiltered; 17 % before titles were fixed at the panel's top, wide log axes
#: lost their eight minor ticks a decade and the PNGs their alpha channel)
FIGURE_SHARE, FIGURE_SHARE_BEFORE = 0.10, 0.127


def _run(tmp: Path, tag: str, cache: Path | None = None, jobs="2") -> tuple[float, dict]:
    """(wall seconds, summary.json with ``cpu_seconds`` added: the CPU time of the run's
    process and of every process it started)."""
    cache = cache or tmp / f"cache-{tag}"
    out = tmp / f"out-{tag}"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "powderbreak", "run", "--out", str(out),
                    "--cache-dir", str(cache), "--quiet", "--jobs", jobs], check=True,
                   capture_output=True)
    seconds = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    summary = json.loads((out / "summary.json").read_text())
    summary["cpu_seconds"] = (after.ru_utime - before.ru_utime
                              + after.ru_stime - before.ru_stime)
    return seconds, summary


def machine_reference(repeats: int = 5) -> float:
    """Seconds of a fixed pure-Python loop (10⁶ additions), the median of ``repeats``: this
    machine's speed when the benchmark ran, so that runs of other sessions (a shared machine
    whose speed varies twofold) compare by their ratio to it."""
    def loop():
        t0 = time.perf_counter()
        total = 0
        for i in range(1_000_000):
            total += i
        return time.perf_counter() - t0
    return statistics.median(loop() for _ in range(repeats))


def main(argv=None):
    args = benchmark_arguments(__doc__, argv)
    reference = [machine_reference()]
    times = {(load, jobs): [] for load in ("idle", "busy") for jobs in JOBS}
    shares = []              # (figure seconds, CPU seconds) of each idle single-process run
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for i in range(args.repeats):
            for load, jobs in times:
                with background_load(2 if load == "busy" else 0):
                    seconds, summary = _run(tmp, f"{load}{jobs}-{i}", jobs=jobs)
                times[load, jobs].append(seconds)
                if (load, jobs) == ("idle", "1"):
                    last = summary
                    shares.append((summary["figure_seconds"], summary["cpu_seconds"]))
                print(load, jobs, f"{seconds:.1f} s")
        warm = [_run(tmp, "warm", tmp / "cache-idle2-0")[0] for _ in range(args.repeats)]
    reference.append(machine_reference())
    stages = sorted(last["stages_run"], key=lambda s: -s["seconds"])
    lines = ["# The default scene, end to end", "",
             f"`powderbreak run` (infant_formula) in a fresh process, medians of {args.repeats} "
             "interleaved runs, an empty cache each time (cold); 'busy' beside two processes "
             "that spin a core each; `--jobs 2` (the default on two cores) runs the stages that "
             "do not depend on each other side by side, with their figures. Cold is all of "
             "it, the finite-element meshes too (they are kept in the run's own cache).", "",
             "| case | median (s) | runs (s) | target (s) | last session (s) "
             "| landed (s) |", "|---|---|---|---|---|---|"]
    for load, jobs in times:
        lines.append(f"| cold, {load}, --jobs {jobs} | {statistics.median(times[load, jobs]):.1f} "
                     "| " + ", ".join(f"{t:.1f}" for t in times[load, jobs])
                     + f" | {TARGETS[load]:g} | {BEFORE[load, jobs]:g} | {PREVIOUS[load]:g} |")
    lines.append(f"| warm (all from the cache) | {statistics.median(warm):.2f} | "
                 + ", ".join(f"{t:.2f}" for t in warm) + " | – | – | – |")
    lines += ["", f"This machine's speed: a pure-Python loop of 10⁶ additions in "
              f"{1e3 * reference[0]:.0f} ms before the runs, {1e3 * reference[1]:.0f} ms after "
              "(compare other sessions' times by their ratio to it)."]
    lines += ["", "Where the last idle cold run on one process spent its time (stages, then "
              "figures):", "",
              "| stage | s |", "|---|---|"]
    lines += [f"| {s['name']} | {s['seconds']:.2f} |" for s in stages if s["seconds"] > 0.05]
    lines.append(f"| figures (render) | {last['figure_seconds']:.2f} |")
    share = statistics.median(f / cpu for f, cpu in shares)
    lines += ["", f"The figures' share of the cold run's CPU time (one process, idle; the CPU of "
              f"the run and of the workers it starts): median {100 * share:.1f} % "
              f"({', '.join(f'{f:.2f} of {cpu:.1f} s' for f, cpu in shares)}); "
              f"target {100 * FIGURE_SHARE:g} %, before this session's figure changes "
              f"{100 * FIGURE_SHARE_BEFORE:g} %."]
    (args.out / "scene.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
