"""Faults during runs: a killed or interrupted run leaves the previous report byte-identical
(or, killed after the atomic exchange, the complete new one) and the rerun reuses only finished stages with the same summary; damaged cache entries of
every kind are misses that get replaced; concurrent runs share a cache and an output folder;
a cache that cannot be written costs time, not results; warm and cold runs agree."""

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from powderbreak.pipeline import run_scene
from powderbreak.report import report_scene
from powderbreak.pipeline.cache import MAGIC, ResultCache
from powderbreak.pipeline.runner import stage_keys
from powderbreak.pipeline.stage import StageResult
from powderbreak.scenes import parse_scene
from scene_texts import light_line

LINE = light_line("faults", figures=True)


def _physics(summary: dict) -> dict:
    """What a run computed (timings, dates and cache flags left out)."""
    return {k: summary[k] for k in ("results", "checks", "notes", "answers", "warnings",
                                    "tables", "figures", "files")}


def _folder(path: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


def _command(scene: Path, out: Path, cache: Path) -> list:
    return [sys.executable, "-m", "powderbreak", "run", str(scene), "--out", str(out),
            "--cache-dir", str(cache), "--quiet"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """A scene file, and its report from a clean run (own cache)."""
    base = tmp_path_factory.mktemp("faults")
    scene = base / "faults.toml"
    scene.write_text(LINE, encoding="utf-8")
    out = base / "reference"
    subprocess.run(_command(scene, out, base / "ref-cache"), check=True, capture_output=True)
    return scene, out


def _entries(cache: Path, figures: bool) -> set:
    return {p.name for p in cache.glob("*.pkl") if ("-figures-" in p.name) == figures}


def _moments(out: Path, cache: Path):
    """When to signal a run, one per phase: (phase, arm), where ``arm()`` is called as the run
    starts and returns the condition to wait for. The conditions are what the run leaves on
    disk, so each phase is hit however fast or slow the machine is."""
    def after(seconds):
        def arm():
            start = time.monotonic()
            return lambda: time.monotonic() - start >= seconds
        return arm

    def appears(names):
        """A name that ``names()`` lists and did not list as the run started (a leftover of
        an earlier, killed attempt is not this run's)."""
        def arm():
            before = names()
            return lambda: bool(names() - before)
        return arm

    def report_folders():
        prefix = f".{out.name}.tmp-"
        return {p.name for p in out.parent.iterdir() if p.name.startswith(prefix)}

    def exchanged():
        inode = out.stat().st_ino

        def done():
            try:
                return out.stat().st_ino != inode
            except FileNotFoundError:
                return False
        return done
    return [("imports", after(0.3)), ("stages", appears(lambda: _entries(cache, False))),
            ("figures", appears(lambda: _entries(cache, True))),
            ("report writing", appears(report_folders)), ("after the exchange", exchanged)]


def _wait(proc, condition, timeout=60.0) -> bool:
    """Poll ``condition`` every millisecond until it holds (True) or the run ends (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.001)
    raise AssertionError("the run neither reached the moment nor ended in time")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT], ids=["SIGKILL", "SIGINT"])
def test_a_killed_run_leaves_the_previous_report_and_the_rerun_agrees(reference, tmp_path, sig):
    """A run signalled in each phase in turn (one cache throughout, so each attempt gets
    further): the previous report stays byte-identical until the atomic exchange, after it the
    new report is complete, and a rerun gives the clean run's summary."""
    scene, ref = reference
    out, cache = tmp_path / "out", tmp_path / "cache"
    # a previous report that is *not* this scene's: the kill must leave it byte-identical
    previous = parse_scene(LINE.replace('"faults"', '"previous"').replace("count = 9",
                                                                           "count = 5"))
    report_scene(previous, out, cache_dir=tmp_path / "other-cache", progress=False)
    before = _folder(out)
    for phase, arm in _moments(out, cache):
        condition = arm()
        proc = subprocess.Popen(_command(scene, out, cache), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE)
        if _wait(proc, condition):
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        if proc.returncode == 0:
            break                 # finished before the signal: the new report replaced it
        if _folder(out) != before:
            # killed after the atomic exchange (while cleaning up): the new report, complete
            assert {p.name for p in out.iterdir()} == {p.name for p in ref.iterdir()}
            assert _physics(json.loads((out / "summary.json").read_text())) == _physics(
                json.loads((ref / "summary.json").read_text())), f"killed in {phase}"
            if sig == signal.SIGINT and proc.returncode == 130:      # and it says so
                assert b"holds the new report, complete" in err, err
            break
        assert proc.returncode in ((130, -signal.SIGINT) if sig == signal.SIGINT else (-sig,)), \
            (phase, err.decode()[-500:])
        if sig == signal.SIGINT and proc.returncode == 130:
            # (a signal before Python has started the package ends it with -SIGINT)
            assert b"Traceback" not in err and err.strip().count(b"\n") == 0, err
    rerun = subprocess.run(_command(scene, out, cache), capture_output=True, text=True)
    assert rerun.returncode == 0, rerun.stderr
    new = json.loads((out / "summary.json").read_text())
    assert _physics(new) == _physics(json.loads((ref / "summary.json").read_text()))
    # the kills left no temporary folder behind that the rerun did not clean
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "other-cache", "out"]
    assert not list(cache.glob(".tmp-*"))


def _corruptions(key):
    """Every kind of damaged cache entry seen in the field, as bytes."""
    good_head = MAGIC + key.encode() + b"\n"
    payload = pickle.dumps({"not": "a stage result"})
    import hashlib
    digest = hashlib.sha256(payload).hexdigest().encode()
    return {
        "empty": b"",
        "truncated": None,                                  # filled from the real entry
        "random_bytes": os.urandom(512),
        "bare_pickle_other_protocol": pickle.dumps({"x": 1}, protocol=2),
        "valid_entry_of_the_wrong_object": good_head + digest + payload,
        "header_of_another_key": MAGIC + b"0" * len(key) + b"\n" + digest + payload,
        "flipped_payload_byte": None,
    }


@pytest.fixture(scope="module")
def light_run(tmp_path_factory):
    """The line without figures, run once cold in-process: (scene, its full cache, the run).
    The tests below copy the cache or compare with the run instead of each running it cold."""
    cache = tmp_path_factory.mktemp("light-cache")
    scene = parse_scene(LINE.replace("figures = true", "figures = false"))
    return scene, cache, run_scene(scene, cache_dir=cache, progress=False)


@pytest.mark.parametrize("kind", list(_corruptions("k")))
def test_every_damaged_cache_entry_is_a_miss_and_is_replaced(kind, tmp_path, light_run):
    import shutil
    scene, full, first = light_run
    shutil.copytree(full, tmp_path, dirs_exist_ok=True)
    key = stage_keys(scene)["psd_evolution"]
    entry = tmp_path / f"psd_evolution-{key}.pkl"
    good = entry.read_bytes()
    bad = _corruptions(key)[kind]
    if kind == "truncated":
        bad = good[: len(good) // 2]
    elif kind == "flipped_payload_byte":
        bad = bytearray(good)
        bad[-10] ^= 0xFF
        bad = bytes(bad)
    entry.write_bytes(bad)
    assert ResultCache(tmp_path).load("psd_evolution", key, expect=StageResult) is None
    second = run_scene(scene, cache_dir=tmp_path, progress=False)
    assert not second.cached["psd_evolution"] and second.cached["inlet_psd"]
    assert (second.results["bulk_density"].quantities["bulk_density_change"].value
            == first.results["bulk_density"].quantities["bulk_density_change"].value)
    assert entry.read_bytes() == good                      # replaced by a valid entry
    third = run_scene(scene, cache_dir=tmp_path, progress=False)
    assert all(third.cached.values())


@pytest.mark.slow
def test_concurrent_runs_share_one_cache_and_one_output(reference, tmp_path):
    scene, ref = reference
    out, cache = tmp_path / "out", tmp_path / "cache"
    procs = [subprocess.Popen(_command(scene, out, cache), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE) for _ in range(3)]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err.decode()
    assert _physics(json.loads((out / "summary.json").read_text())) == _physics(
        json.loads((ref / "summary.json").read_text()))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "out"]


@pytest.mark.parametrize("fault", ["no_space", "read_only", "cache_path_is_a_file"])
def test_a_cache_that_cannot_be_written_costs_time_not_results(fault, tmp_path, monkeypatch,
                                                               light_run):
    scene, _, reference = light_run
    cache = tmp_path / "cache"
    if fault == "cache_path_is_a_file":
        cache.write_text("in the way")
    else:
        import powderbreak.cache as cache_module
        error = OSError(28, "No space left on device") if fault == "no_space" else \
            PermissionError(13, "Permission denied")
        real = cache_module.os.fdopen

        def failing_fdopen(fd, *a, **k):            # the write itself fails, after mkstemp
            fh = real(fd, *a, **k)
            fh.close()
            raise error
        monkeypatch.setattr(cache_module.os, "fdopen", failing_fdopen)
    run = run_scene(scene, cache_dir=cache, progress=False)
    assert not any(run.cached.values())
    for name in run.plan.order:
        assert run.results[name].quantities.keys() == reference.results[name].quantities.keys()
    assert (run.results["bulk_density"].quantities["bulk_density_change"].value
            == reference.results["bulk_density"].quantities["bulk_density_change"].value)
    if cache.is_dir():
        assert not list(cache.iterdir())                  # no orphaned temporary file


@pytest.mark.slow
def test_warm_and_cold_runs_give_the_same_summary_in_one_process_and_in_two(
        tmp_path, default_correction_table, _session_cache):
    """Every input of a stage is in its key: the finite-element correction table reaches
    fracture_rate as a declared input, so a warm run (from the cache) equals a cold one. Every
    stage runs cold; the table itself (a separate cache entry, keyed by its inputs and the
    code) is copied from the session's, so it is read, not rebuilt."""
    text = LINE.replace('"faults"', '"warm_cold"')
    text = text.replace('[fracture_rate]\nbreakage_model = "vogel_peukert"\n',
                        '[fracture_rate]\nbreakage_model = "vogel_peukert"\n'
                        'energy_method = "fem"\n')
    path = tmp_path / "warm_cold.toml"
    path.write_text(text, encoding="utf-8")
    from powderbreak.scenes import load_scene
    scene = load_scene(path)
    cache = tmp_path / "cache"
    cache.mkdir()
    import shutil
    for entry in _session_cache.glob("correction-table-*.pkl"):
        shutil.copy(entry, cache / entry.name)
    cold = report_scene(scene, tmp_path / "cold", cache_dir=cache, progress=False).run
    warm = report_scene(scene, tmp_path / "warm", cache_dir=cache, progress=False).run
    assert all(warm.cached.values()) and not any(cold.cached.values())
    read = lambda d: _physics(json.loads((tmp_path / d / "summary.json").read_text()))
    assert read("warm") == read("cold")
    other = subprocess.run(_command(path, tmp_path / "other", cache), capture_output=True,
                           text=True)
    assert other.returncode == 0, other.stderr
    assert read("other") == read("cold")
