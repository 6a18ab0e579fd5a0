"""The process-wide speed settings (powderbreak._threads, powderbreak._memory): set where
powderbreak works, as they were outside, and for the whole life of a pool worker."""

from concurrent.futures import ProcessPoolExecutor

import pytest

from powderbreak import _memory, _threads

multiarray = pytest.importorskip("numpy._core.multiarray")


def _advice() -> bool:
    return bool(multiarray._get_madvise_hugepage())


def _worker_settings():
    from threadpoolctl import threadpool_info
    blas = [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]
    return _advice(), blas


@pytest.mark.parametrize("before", [True, False])
def test_small_pages_inside_and_numpy_s_own_setting_after(before):
    previous = multiarray._set_madvise_hugepage(before)
    try:
        with _memory.small_pages():
            assert _advice() is False
        assert _advice() is before
    finally:
        multiarray._set_madvise_hugepage(previous)


def test_switched_off_small_pages_changes_nothing(monkeypatch):
    monkeypatch.setenv(_memory.SWITCH, "off")
    previous = multiarray._set_madvise_hugepage(True)
    try:
        with _memory.small_pages():
            assert _advice() is True
    finally:
        multiarray._set_madvise_hugepage(previous)


def test_a_pool_worker_runs_one_blas_thread_on_small_pages():
    pytest.importorskip("threadpoolctl")
    previous = multiarray._set_madvise_hugepage(True)
    try:
        with ProcessPoolExecutor(1, initializer=_threads.pool_worker_setup) as pool:
            advice, blas = pool.submit(_worker_settings).result()
    finally:
        multiarray._set_madvise_hugepage(previous)
    assert advice is False
    assert all(n == 1 for n in blas)


def test_the_command_line_and_run_scene_run_on_small_pages(monkeypatch):
    """Both entry points hold the advice off while they work (seen from inside a stage's
    place: the planner), and give numpy its setting back."""
    import powderbreak.pipeline.runner as runner
    from powderbreak.cli import main
    seen = []

    def plan(scene):
        seen.append(_advice())
        raise KeyboardInterrupt
    monkeypatch.setattr(runner, "plan_scene", plan)
    previous = multiarray._set_madvise_hugepage(True)
    try:
        assert main(["run", "critical_energy", "--quiet", "--no-cache"]) == 130
        with pytest.raises(KeyboardInterrupt):
            from powderbreak.scenes import load_scene
            runner.run_scene(load_scene("critical_energy"), progress=False)
        assert _advice() is True
    finally:
        multiarray._set_madvise_hugepage(previous)
    assert seen == [False, False]


def test_blas_threads_limits_inside_and_restores_after(monkeypatch):
    """One BLAS thread inside the block, the library's own count after; the controller is
    taken once and again only when modules were imported since."""
    pytest.importorskip("threadpoolctl")
    from threadpoolctl import threadpool_info

    def blas():
        return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]
    before = blas()
    with _threads.blas_threads(1):
        assert all(n == 1 for n in blas())
    assert blas() == before
    first = _threads._controller()
    assert _threads._controller() is first
    import sys
    import types
    monkeypatch.setitem(sys.modules, "_a_module_just_imported", types.ModuleType("m"))
    assert _threads._controller() is not first


_STOPPED_MID_SEND = """
import multiprocessing, sys, time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import connection
from pathlib import Path
from powderbreak._threads import stop_pool


def half_sends(marker):
    # in the worker: a large result goes half-way down the pipe, then the worker waits
    real = connection.Connection._send

    def send(self, buf, *args):
        if len(buf) > 1_000_000:
            real(self, buf[: len(buf) // 2], *args)
            Path(marker).touch()
            time.sleep(60)
        return real(self, buf, *args)
    connection.Connection._send = send


def result():
    return b"x" * 10_000_000


if __name__ == "__main__":
    marker = Path(sys.argv[1])
    pool = ProcessPoolExecutor(1, initializer=half_sends, initargs=(str(marker),))
    future = pool.submit(result)
    while not marker.exists():
        time.sleep(0.001)
    stop_pool(pool, multiprocessing.active_children())
    print("stopped", "done" if future.done() else "running")
"""


def test_a_pool_stopped_while_a_worker_sends_its_result_lets_the_process_end(tmp_path):
    """A worker terminated halfway through sending a result left the executor's manager
    thread reading the rest for ever, and the interpreter waits for it at exit (an interrupted
    run hung, about one in ten kills under load). stop_pool closes this process's end of the
    result pipe: the half message reads as end-of-file and the process ends. The worker here
    sends half its result and waits, so the moment is exact, not timed."""
    import subprocess
    import sys
    script = tmp_path / "stopped.py"
    script.write_text(_STOPPED_MID_SEND)
    done = subprocess.run([sys.executable, str(script), str(tmp_path / "started")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "stopped running" in done.stdout           # it was stopped with half a result sent
