"""File-system helpers shared by the cache and every writer of an output folder: an atomic
exchange of two paths, whether the process that left a temporary file is still alive, and a
folder written atomically (a temporary sibling, then one exchange)."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from contextvars import ContextVar
from pathlib import Path

from ._version import __version__
from .errors import InterruptedAfterWriting


def exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one atomic step (Linux renameat2 RENAME_EXCHANGE); False where the
    system has no such call, and the caller falls back to two renames."""
    import ctypes
    import sys
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):          # EINVAL, ENOSYS, EOPNOTSUPP: file system cannot; fall back
        return False
    raise OSError(err, os.strerror(err), str(b))


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


#: the file that marks a folder as a powderbreak report (a run replaces only such folders)
#: a folder holding one of these was written by powderbreak and may be replaced by a run;
#: every output folder gets the first (reports also have the second)
REPORT_MARKS = (".powderbreak", "summary.json")


def check_output_folder(target) -> Path:
    """Refuse an output folder that cannot or must not be replaced: a file in the way, an
    existing folder that is not a powderbreak report (replacing it would delete the user's
    files), or a place with no write permission. Raises :class:`OutputError`."""
    from .errors import OutputError
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise OutputError(f"output {str(target)!r} is a file, not a folder; give a folder name "
                          "(nothing was written)")
    if target.is_dir() and any(target.iterdir()) and \
            not any((target / m).is_file() for m in REPORT_MARKS):
        raise OutputError(f"output folder {str(target)!r} exists and is not a powderbreak report "
                          f"(no {' or '.join(REPORT_MARKS)}); a run replaces its output folder, "
                          "so give a new "
                          "one or a previous report's")
    parent = target.parent
    probe = parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(f"output {str(target)!r}: {str(probe)!r} is a file, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"output {str(target)!r}: no permission to write in {str(probe)!r}")
    try:        # the real test (a read-only file system, /proc, root's access() says yes)
        shutil.rmtree(tempfile.mkdtemp(prefix=".powderbreak-probe-", dir=probe))
    except OSError as exc:
        raise OutputError(f"output {str(target)!r}: cannot write in {str(probe)!r}: "
                          f"{exc.strerror or exc}") from None
    return target


def _clean_stale(target: Path) -> None:
    """Temporary siblings of ``target`` left by a run that was killed (their names carry the
    process id): removed; a previous report set aside by a killed run is put back."""
    import re
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.(tmp|old)-(\d+)-")
    try:
        siblings = list(target.parent.iterdir())
    except OSError:
        return
    for p in siblings:
        m = pattern.match(p.name)
        if not m or pid_alive(int(m.group(2))):
            continue
        if m.group(1) == "old" and (p / "previous").is_dir() and not target.exists():
            with contextlib.suppress(OSError):
                os.replace(p / "previous", target)
        shutil.rmtree(p, ignore_errors=True)


#: the report folders put in place inside the innermost :func:`recording_writes` block (a
#: list), or ``None`` outside any: what an interrupted command tells its user
_WRITES: ContextVar = ContextVar("powderbreak_report_writes", default=None)


@contextlib.contextmanager
def recording_writes():
    """Within the block, every report folder put in place (by :func:`atomic_directory`) is
    appended to the yielded list, newest last; outside any block nothing is recorded. The
    command line opens one per command, so a command never sees an earlier one's writes."""
    record = []
    token = _WRITES.set(record)
    try:
        yield record
    finally:
        _WRITES.reset(token)


def _record(target) -> None:
    record = _WRITES.get()
    if record is not None:
        record.append(str(target))


def current_umask() -> int:
    """The process's umask (read by setting it, and put back at once)."""
    mask = os.umask(0o077)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_directory(target: Path):
    """Yield a temporary folder that replaces ``target`` only if the block succeeds; on any
    failure the previous folder is left as it was and no temporary folder remains.

    The replacement is one atomic exchange where the system has it (Linux), so even a
    process killed at any moment leaves either the previous folder or the new one; leftovers
    of killed runs are cleaned by the next."""
    from .errors import OutputError, WriteError
    target = check_output_folder(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _clean_stale(target)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-{os.getpid()}-",
                                    dir=target.parent))
        # mkdtemp makes it private (0700); the report is a folder like any other, as the
        # umask allows (the files in it are created under the umask already)
        os.chmod(tmp, 0o777 & ~current_umask())
    except OSError as exc:
        raise OutputError(f"cannot write the output {str(target)!r}: {exc.strerror or exc}") from None
    try:
        (tmp / REPORT_MARKS[0]).write_text(f"written by powderbreak {__version__}\n",
                                           encoding="utf-8")
        yield tmp
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise WriteError(f"writing the report {str(target)!r} failed: {exc.strerror or exc}; "
                         "the previous report is unchanged") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    written = False
    try:
        with _interrupts_deferred():       # the replacement and its record are one step
            written = target.is_dir() and exchange(tmp, target)
            if written:
                _record(target)
        if written:
            shutil.rmtree(tmp, ignore_errors=True)          # now holds the previous report
            return
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-{os.getpid()}-",
                                        dir=target.parent))
        with _interrupts_deferred():       # both renames: never a moment without a report
            if old is not None:
                os.replace(target, old / "previous")
            os.replace(tmp, target)
            written = True
            _record(target)
    except KeyboardInterrupt:
        if written:       # in the clean-up: the new report is complete, and the message says so
            raise InterruptedAfterWriting(target) from None
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)          # still empty: nothing was moved
        raise
    except OSError as exc:
        if old is not None and (old / "previous").exists() and not target.exists():
            os.replace(old / "previous", target)          # put the previous report back
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        raise WriteError(f"cannot write the output {str(target)!r}: {exc.strerror or exc}; "
                         "the previous report is unchanged") from None
    if old is not None:
        try:
            shutil.rmtree(old, ignore_errors=True)
        except KeyboardInterrupt:
            raise InterruptedAfterWriting(target) from None


@contextlib.contextmanager
def _interrupts_deferred():
    """SIGINT held back for the block and delivered after it, so that a Ctrl-C cannot fall
    between replacing the report and recording that it was replaced. In the main thread,
    Python's handler is swapped for one that only records the signal; a signal mask would not
    do, since numpy's BLAS threads take the process-wide signal and Python then raises it in
    the main thread at its next chance, inside the block."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught:
            if callable(previous):
                previous(signal.SIGINT, None)
            elif previous == signal.SIG_DFL:
                signal.raise_signal(signal.SIGINT)
