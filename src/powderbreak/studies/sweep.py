"""Parameter sweeps: many variants of a scene, on a local process pool or a Dask cluster.

A sweep varies dotted keys of the scene file (``parameters.conditions.particle_speed``,
``fracture_rate.vp_f_mat``, …) over lists of values; the product grid gives the variants, each
a scene validated before anything runs. Stage results shared by several variants (same cache
key) are computed once, first, and reach the workers through the shared disk cache. Results
are gathered into one table, one row per variant in variant order, whichever executor ran
them; a variant that fails is reported with its error and does not stop the others.
"""

from __future__ import annotations

import contextlib
import re
import traceback
from concurrent.futures import as_completed
from dataclasses import dataclass, field, replace

import numpy as np

from .._threads import process_pool
from ..errors import PowderbreakError
from ..pipeline import run_scene, stage_keys
from ..pipeline.stage import Check
from ..scenes import build_variants, check_outputs


@dataclass
class SweepResult:
    """Rows in variant order: the assignments, the chosen outputs (value, unit) or an error."""

    keys: tuple
    outputs: tuple
    rows: list = field(default_factory=list)
    shared_stages: tuple = ()

    def failed(self):
        return [r for r in self.rows if r["error"]]


def _run_variant(scene, index, assignments, outputs, cache_dir, use_cache=True):
    """Worker: run one variant's scene (no figures), return its row; never raises. The row
    also lists the variant's failed oracle checks ('failed_checks')."""
    row = {"variant": index, **{k: v for k, v in assignments.items()}, "error": "",
           "failed_checks": []}
    try:
        run = run_scene(scene, cache_dir=cache_dir, progress=False, use_cache=use_cache)
        row["failed_checks"] = [f"{n}: {c.oracle}" for n in run.plan.order
                                for c in run.results[n].checks if not c.passed]
        for out in outputs:
            stage, _, quantity = out.partition(".")
            q = run.results[stage].quantities[quantity]
            row[out] = q.value
            row[f"{out} unit"] = q.unit
    except Exception as exc:        # a failing variant is reported, not raised
        row["error"] = f"{type(exc).__name__}: {exc}".splitlines()[0]
        row["traceback"] = traceback.format_exc(limit=3)
    return row


def run_sweep(scene, vary: dict, outputs, *, jobs=1, executor=None, cache_dir=None,
              progress=lambda it, **kw: it, use_cache=True) -> SweepResult:
    """Run every variant; ``executor`` is any concurrent.futures-style executor (a Dask
    client's ``get_executor()``); by default a local process pool of ``jobs`` workers."""
    from ..cache import default_cache_dir
    variants = build_variants(scene, vary)
    outputs = tuple(outputs)
    check_outputs(variants[0].scene, outputs)
    cache_dir = str(cache_dir or default_cache_dir())
    # stages with the same key in several variants: compute them once, before the fan-out
    counts = {}
    for v in variants:
        for name, key in stage_keys(v.scene).items():
            counts.setdefault((name, key), []).append(v)
    shared = [(name, vs[0]) for (name, key), vs in counts.items() if len(vs) > 1]
    if shared:
        from ..stages import STAGES
        for name, v in shared:
            run_scene(replace(v.scene, outputs=STAGES[name].provides), cache_dir=cache_dir,
                      progress=False, use_cache=use_cache)
    result = SweepResult(tuple(vary), outputs, shared_stages=tuple(sorted({n for n, _ in shared})))
    pool = (process_pool(jobs) if executor is None and jobs > 1
            else contextlib.nullcontext(executor))
    with pool as executor:
        if executor is None:
            rows = [_run_variant(v.scene, v.index, v.assignments, outputs, cache_dir,
                                 use_cache)
                    for v in progress(variants, desc="sweep", unit="variant")]
        else:
            futures = [executor.submit(_run_variant, v.scene, v.index, v.assignments,
                                       outputs, cache_dir, use_cache) for v in variants]
            rows = [f.result() for f in progress(as_completed(futures), total=len(futures),
                                                 desc="sweep", unit="variant")]
    result.rows = sorted(rows, key=lambda r: r["variant"])
    return result


@dataclass(frozen=True)
class SceneSweep:
    """A scene's own [sweep], run for its report: the table, the trend checks, seconds."""

    result: SweepResult
    checks: tuple
    seconds: float


def run_scene_sweep(scene, *, cache_dir=None, use_cache=True, progress=lambda it, **kw: it,
                    jobs=1, executor=None) -> SceneSweep:
    """The scene's [sweep] (:attr:`~powderbreak.scenes.Scene.sweep`: vary, outputs, trends),
    with its trend checks."""
    import time
    spec = scene.sweep
    t0 = time.perf_counter()
    result = run_sweep(scene, spec.values(), spec.outputs, cache_dir=cache_dir,
                       use_cache=use_cache, progress=progress, jobs=jobs, executor=executor)
    return SceneSweep(result, tuple(trend_checks(result, spec.trends)),
                      time.perf_counter() - t0)


def trend_checks(result: SweepResult, trends) -> list:
    """One :class:`~powderbreak.pipeline.stage.Check` per declared trend, (output, swept key,
    'increasing' or 'decreasing') as :class:`~powderbreak.scenes.SweepSpec` holds them, along
    the key with the other keys fixed. The error is the largest step against the trend
    relative to the output's range (0 when monotone), tolerance 0; and one check that every
    variant passed its own oracle checks."""
    checks = []
    ok = [r for r in result.rows if not r["error"]]
    for out, key, sign in trends:
        others = [k for k in result.keys if k != key]
        worst = 0.0
        groups = {}
        for r in ok:
            groups.setdefault(tuple(r[k] for k in others), []).append((r[key], float(r[out])))
        for pts in groups.values():
            pts.sort()
            y = np.array([v for _, v in pts])
            step = np.diff(y) if sign == "increasing" else -np.diff(y)
            scale = max(float(np.ptp(y)), float(np.max(np.abs(y))), 1e-300)
            worst = max(worst, float(np.max(-step, initial=0.0)) / scale)
        checks.append(Check(f"{out} {sign} with {key}", worst, 0.0))
    failed = sum(bool(r["failed_checks"]) or bool(r["error"]) for r in result.rows)
    checks.append(Check("every sweep variant ran and passed its own checks", float(failed), 0.0))
    return checks


#: a Dask scheduler address: protocol://host:port or host:port
_ADDRESS = re.compile(r"^(?:(tcp|tls|ws|wss|ucx)://)?[A-Za-z0-9_.\-\[\]:]+:\d{1,5}$")


def check_scheduler_address(address: str) -> str:
    """``address`` if it reads as a Dask scheduler address, else a :class:`PowderbreakError`
    saying what is expected."""
    if not isinstance(address, str) or not _ADDRESS.match(address.strip()):
        raise PowderbreakError(f"--scheduler {address!r}: not a Dask scheduler address; "
                               "expected tcp://HOST:PORT (or HOST:PORT), e.g. "
                               "tcp://10.0.0.5:8786")
    return address.strip()


def _refused(scheduler: str, timeout: float) -> None:
    """A :class:`PowderbreakError` at once where nothing listens at a TCP address (the
    connection is refused); Dask's client would retry for the whole ``timeout``. Other
    protocols, and hosts that do not answer at all, are left to the client."""
    import socket
    protocol, _, rest = scheduler.rpartition("://")
    if protocol not in ("", "tcp"):
        return
    host, _, port = rest.rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except ConnectionRefusedError:
        raise PowderbreakError(f"--scheduler {scheduler!r}: no Dask scheduler answered "
                               "(connection refused: nothing listens there); is it running, "
                               "and reachable from here?") from None
    except OSError:
        return                                   # unresolvable, filtered: the client says


def dask_executor(scheduler=None, local_workers=2, timeout=10.0):
    """(executor, closer) for a Dask scheduler address, or a LocalCluster when ``None``.
    An address that is malformed, or a scheduler that does not answer within ``timeout``
    seconds, is a :class:`PowderbreakError`."""
    if scheduler:
        scheduler = check_scheduler_address(scheduler)
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise PowderbreakError("the Dask path needs dask[distributed]: pip install "
                               "'powderbreak[dask]'") from None
    if scheduler:
        _refused(scheduler, timeout)
        try:
            client = Client(scheduler, timeout=f"{timeout}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise PowderbreakError(f"--scheduler {scheduler!r}: no Dask scheduler answered "
                                   f"within {timeout:g} s ({type(exc).__name__}); is it "
                                   "running, and reachable from here?") from None
        return client.get_executor(), client.close
    cluster = LocalCluster(n_workers=local_workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)

    def close():
        client.close()
        cluster.close()
    return client.get_executor(), close
