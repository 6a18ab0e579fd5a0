"""BLAS threads for the kernels that do not gain from them.

Small dense solves (the active set of the contact), many-right-hand-side sparse solves of a
modest factor (the contact compliance), and the dense Jacobians of the population balance run
slower with OpenBLAS's threads than with one: the threads' start-up and, beside other programs
on the machine, oversubscription dominate (measured in reports/benchmarks/threads.md). These
kernels run inside :func:`blas_threads` (one thread by default); large factorisations keep
the library's default. A user need not set any environment variable.
"""

from __future__ import annotations

import contextlib

from .cache import Memo

#: The environment variable that switches the limit off ("off"), for a benchmark that
#: measures its effect: read at each use (and seen by pool workers), it changes speed, never
#: results.
SWITCH = "POWDERBREAK_BLAS_LIMIT"


def enabled() -> bool:
    """Whether powderbreak limits the BLAS threads (:data:`SWITCH` is not "off")."""
    import os
    return os.environ.get(SWITCH, "on").strip().lower() != "off"


#: threadpoolctl's view of the loaded libraries, keyed by how many modules were loaded when
#: it was taken: a fresh ``threadpool_limits`` reads /proc/self/maps every time (1.4 ms in a
#: process with the finite elements and matplotlib loaded, 16 % of a fit's time in its
#: population-balance segments), a kept controller limits in microseconds. A bounded memo of
#: one entry; it holds no result, only which libraries to limit.
_CONTROLLERS = Memo(maxsize=1)


def _controller():
    """A ThreadpoolController, taken again whenever modules were imported since (one of them
    may have brought its own BLAS); None without threadpoolctl."""
    import sys
    return _CONTROLLERS.get(len(sys.modules), _new_controller)


def _new_controller():
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:                  # a missing optional speed-up, not an error
        return None
    return ThreadpoolController()


@contextlib.contextmanager
def blas_threads(limit: int = 1):
    """Limit the BLAS thread pools (OpenBLAS, MKL, BLIS) to ``limit`` inside the block."""
    controller = _controller() if enabled() else None
    if controller is None:
        yield
        return
    with controller.limit(limits=limit, user_api="blas"):
        yield


def auto_workers(tasks: int | None = None) -> int:
    """Worker processes for "auto": two where the machine has two cores or more (at most
    ``tasks``), one inside a pool's worker (a sweep's, a fit's, a scene's), whose siblings
    already use the cores."""
    import multiprocessing
    import os
    if multiprocessing.parent_process() is not None:
        return 1
    return max(1, min(2, os.cpu_count() or 1, tasks or 2))


def pool_worker_setup() -> None:
    """Initializer of powderbreak's process pools: each worker uses one BLAS thread and
    small pages (:mod:`powderbreak._memory`) for its whole life, and ends when the process
    that started it ends.

    Processes side by side already use the cores; OpenBLAS's threads in each of them (spinning
    while they wait) oversubscribe the machine and made a two-worker run twice as slow as one
    worker. A worker whose parent was killed (SIGKILL leaves it no time to stop its pool)
    would otherwise wait for work forever and hold the parent's output pipes open."""
    import multiprocessing
    import os
    import threading
    parent = multiprocessing.parent_process()
    if parent is not None:
        def end_with_parent():
            from multiprocessing.connection import wait
            wait([parent.sentinel])
            os._exit(1)
        threading.Thread(target=end_with_parent, daemon=True, name="end-with-parent").start()
    from ._memory import advise_small_pages
    advise_small_pages()
    if not enabled():
        return
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return
    threadpool_limits(limits=1, user_api="blas")


def stop_pool(pool, workers) -> None:
    """Stop a ``ProcessPoolExecutor`` now (an error or Ctrl-C): cancel what has not started,
    terminate ``workers`` (its processes), and let the executor see them gone.

    A worker terminated while it sends a result leaves half a message in the result pipe;
    the executor's manager thread then waits for the rest for ever, and the interpreter joins
    that thread at exit: the interrupted run never ends (seen in the kill tests). The read
    does not end because this process holds the pipe's write end as well; closing it turns
    the half message into end-of-file, which the executor handles as a broken pool."""
    # (taken before shutdown, which drops the executor's reference to the queue)
    writer = getattr(getattr(pool, "_result_queue", None), "_writer", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for worker in workers:
        worker.terminate()
    if writer is not None:          # CPython's executor; another keeps its own counsel
        with contextlib.suppress(OSError):
            writer.close()


@contextlib.contextmanager
def process_pool(workers: int):
    """A ``ProcessPoolExecutor`` of powderbreak's workers (:func:`pool_worker_setup`) for the
    block: shut down when the block ends, and on an error or Ctrl-C stopped at once
    (:func:`stop_pool`) instead of running what is still queued, which the executor's own
    shutdown would do first (an interrupted sweep went on through its variants)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers, initializer=pool_worker_setup)
    try:
        yield pool
    except BaseException:
        stop_pool(pool, set(multiprocessing.active_children()) - before)
        raise
    pool.shutdown()
