"""Benchmark: the finite-strain call beside DOLFINx's Newton solve of the same problem on the
same mesh (issue 22), with the accuracy and the time of each.

    PB_PY=<venv with powderbreak>/bin/python DX_PY=<venv with dolfinx-solver-real>/bin/python \\
        python tests/benchmarks/bench_finite_dolfinx.py [--reps 7] [--refine 1,2,3] [--out reports/benchmarks]

The problem (tests/benchmarks/finite_strain_workers/pb_inflation.py): a thick neo-Hookean
sphere (A/B = 0.5, ν = 0.3) inflated to λ_a = 1.5 in four load steps, quarter section, P2,
quadrature degree 5; the package's graded section refined uniformly ``--refine`` times,
exported with its boundary facets and read by the DOLFINx worker. Each side is a persistent
worker (imports and DOLFINx's just-in-time compilation paid once, a warm-up run first); the
samples alternate A B A B. DOLFINx's SNES stops at a residual 2-norm 1e-10 of its first,
powderbreak at an out-of-balance force 1e-11 of the largest reaction (``--rtol``,
``--pb-rtol``), which end near the same final residual; both are reported beside. The answers (inner
pressure from the reactions, outer stretch) are checked against the exact solution
(fem.exact.inflated_sphere: a shooting ODE solved to 1e-12).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
WORKERS = HERE / "finite_strain_workers"


class Worker:
    def __init__(self, py, script, env):
        self.p = subprocess.Popen([py, str(script)], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True, env=env, bufsize=1)

    def ask(self, **req):
        self.p.stdin.write(json.dumps(req) + "\n")
        self.p.stdin.flush()
        out = json.loads(self.p.stdout.readline())
        if "error" in out:
            raise RuntimeError(f"worker error: {out}")
        return out

    def close(self):
        self.p.stdin.close()
        self.p.wait()


def load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--refine", default="1,2,3")
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--rtol", type=float, default=1e-10,
                    help="DOLFINx's SNES rtol (the residual's 2-norm over its first)")
    ap.add_argument("--pb-rtol", type=float, default=1e-11,
                    help="powderbreak's (the residual's ∞-norm over the largest reaction): a "
                         "tenth of DOLFINx's, which ends its steps near 1e-12 of the reaction")
    ap.add_argument("--out", default=str(HERE.parents[1] / "reports" / "benchmarks"))
    args = ap.parse_args(argv)
    pb_py = os.environ.get("PB_PY", sys.executable)
    dx_py = os.environ.get("DX_PY")
    if not dx_py:
        sys.exit("set DX_PY to the python of a venv with dolfinx-solver-real (Python >= 3.12)")
    env = dict(os.environ)
    env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env.setdefault("POWDERBREAK_CACHE", os.path.join(tempfile.gettempdir(), "pb-bench-cache"))
    dx_env = dict(env, LD_LIBRARY_PATH=str(Path(dx_py).parents[1] / "lib"))
    from powderbreak.fem.exact import inflated_sphere
    from powderbreak.fem.hyperelastic import neo_hookean
    exact = inflated_sphere(neo_hookean(1.0, 0.3), 0.5, 1.0, 1.5)
    pb, dx = Worker(pb_py, WORKERS / "pb_inflation.py", env), \
        Worker(dx_py, WORKERS / "dx_inflation.py", dx_env)
    tmp = Path(tempfile.mkdtemp(prefix="pb-finite-bench-"))
    rows = []
    before = load()
    try:
        for k in (int(x) for x in args.refine.split(",")):
            npz = str(tmp / f"inflation_r{k}.npz")
            pb.ask(cmd="export", refine=k, path=npz)
            req = dict(steps=args.steps, stretch=1.5)
            a = pb.ask(cmd="run", refine=k, rtol=args.pb_rtol, **req)   # warm-up, the answer
            b = dx.ask(cmd="run", npz=npz, rtol=args.rtol, **req)       # warm-up: the JIT
            ta, tb, ratios = [], [], []
            for _ in range(args.reps):
                ra = pb.ask(cmd="run", refine=k, rtol=args.pb_rtol, **req)
                rb = dx.ask(cmd="run", npz=npz, rtol=args.rtol, **req)
                ta.append(ra["t_solve"])
                tb.append(rb["t_solve"])
                ratios.append(ra["t_solve"] / rb["t_solve"])
            rows.append(dict(refine=k, ndof=a["ndof"], pb=a, dx=b,
                             t_pb=statistics.median(ta), t_dx=statistics.median(tb),
                             ratio=statistics.median(ratios), ratio_max=max(ratios)))
    finally:
        pb.close()
        dx.close()
    after = load()
    lines = [
        "# The finite-strain call beside DOLFINx (same mesh, same Newton problem)",
        "",
        "`python tests/benchmarks/bench_finite_dolfinx.py` (DOLFINx 0.11, SNES Newton, MUMPS; "
        f"powderbreak's Newton with SuperLU). A thick neo-Hookean sphere (A/B = 0.5, ν = 0.3) "
        f"inflated to λ_a = 1.5 in {args.steps} load steps, P2, quadrature degree 5, on the "
        "package's section refined uniformly; DOLFINx's SNES stops at a residual 2-norm "
        f"{args.rtol:g} of its first, powderbreak's Newton at an out-of-balance force "
        f"{args.pb_rtol:g} of the largest reaction (their final residuals side by side below). "
        "powderbreak reuses a factor for the next step once an iteration has cut the residual "
        "a hundredfold (chord steps, kept while each cuts it tenfold); DOLFINx factors every "
        f"iteration. Medians of {args.reps} interleaved pairs (A B A B), BLAS on "
        f"one thread; load average before {before}, after {after}. Target (issue 22): the "
        "finite-strain call at most 1.5× DOLFINx's Newton solve.",
        "",
        f"Exact (shooting ODE to 1e-12): p = {exact.pressure:.10f} E, λ_b = "
        f"{exact.outer_stretch:.10f}.",
        "",
        "| refinements | unknowns | powderbreak s | DOLFINx s | ratio (median, max) | "
        "Newton iterations pb / dx | final residual pb / dx (∞-norm, over the reaction) | "
        "p error pb / dx | λ_b error pb / dx |",
        "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a, b = r["pb"], r["dx"]
        res = lambda x: x["residual_inf"] / x["reaction_inf"]
        lines.append(
            f"| {r['refine']} | {r['ndof']} | {r['t_pb']:.3f} | {r['t_dx']:.3f} | "
            f"{r['ratio']:.2f} ({r['ratio_max']:.2f}) | {a['iterations']} / {b['iterations']} | "
            f"{res(a):.1e} / {res(b):.1e} | "
            f"{a['pressure'] / exact.pressure - 1:+.2e} / {b['pressure'] / exact.pressure - 1:+.2e} | "
            f"{a['outer_stretch'] / exact.outer_stretch - 1:+.2e} / "
            f"{b['outer_stretch'] / exact.outer_stretch - 1:+.2e} |")
    text = "\n".join(lines) + "\n"
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "fe_dolfinx_finite_strain.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
