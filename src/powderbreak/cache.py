"""The on-disk result cache, below every layer: the pipeline keys stage results in it, and
the finite-element layer its tables and meshes, without either importing the other. Every
entry is verified when read (format, key, checksum); writes are atomic."""

from __future__ import annotations

import contextlib
import contextvars
import functools
import hashlib
import os
import pickle
import tempfile
import time
from pathlib import Path


def default_cache_dir() -> Path:
    """$POWDERBREAK_CACHE, else $XDG_CACHE_HOME/powderbreak, else ~/.cache/powderbreak."""
    env = os.environ.get("POWDERBREAK_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "powderbreak"


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 of the package's own source files: any change of code invalidates the cache,
    so a stale result can never outlive the code that made it."""
    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def file_digest(path) -> str:
    """SHA-256 of a file's content (a missing file hashes as such: the stage then fails on it
    with its own message)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return "missing"


#: First bytes of every cache entry: the format, then the entry's key and the SHA-256 of the
#: pickled payload. An entry that does not carry them, or whose payload does not hash to
#: them, is a miss (and is replaced by the next store).
MAGIC = b"powderbreak-cache-1\n"


#: Age (s) beyond which an unheld lock file of :meth:`ResultCache.load_or_build` is removed:
#: a day, far longer than any build, so that no waiting process is left on a removed file.
LOCK_AGE = 86400.0


def _unlink(path: Path) -> None:
    try:
        path.unlink()
    except OSError:
        pass


def _remove_idle_lock(path: Path) -> None:
    """Remove a lock file older than :data:`LOCK_AGE` if no process holds it (taken without
    waiting, removed while held)."""
    try:
        import fcntl
        if time.time() - path.stat().st_mtime < LOCK_AGE:
            return
        with open(path, "a") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            _unlink(path)
    except (ImportError, OSError):
        pass


class ResultCache:
    """Pickled results (stage results, tables, meshes) in ``directory``; every entry is verified when read (format,
    key, checksum) and treated as a miss otherwise; writes are atomic and leave no temporary
    file behind, whatever fails. The folder is made private to its user (0700) and the entries
    are 0600: a pickle runs code when read, so no one else may write one there."""

    def __init__(self, directory: Path | None = None, enabled: bool = True):
        self.directory = Path(directory) if directory is not None else default_cache_dir()
        self.enabled = enabled
        if enabled:
            self._clean_stale()

    def _clean_stale(self) -> None:
        """Remove the temporary files of writers that were killed (the file names carry
        their process ids) and the lock files of :meth:`load_or_build` older than
        :data:`LOCK_AGE` that no process holds."""
        from ._files import pid_alive
        try:
            names = list(self.directory.glob(".tmp-*.pkl"))
            locks = list(self.directory.glob(".lock-*"))
        except OSError:
            return
        for p in names:
            parts = p.name.split("-")
            if len(parts) > 2 and parts[1].isdigit() and not pid_alive(int(parts[1])):
                _unlink(p)
        for p in locks:
            _remove_idle_lock(p)

    def _path(self, stage_name: str, key: str) -> Path:
        return self.directory / f"{stage_name}-{key}.pkl"

    def contains(self, stage_name: str, key: str) -> bool:
        """Whether a verified entry is there (what ``powderbreak plan`` reports)."""
        return self.load(stage_name, key) is not None

    def load(self, stage_name: str, key: str, expect: type | None = None):
        """The stored result, or ``None`` (a miss) when there is none, when it fails the
        checks, or when it is not an instance of ``expect``."""
        if not self.enabled:
            return None
        try:
            with open(self._path(stage_name, key), "rb") as fh:
                blob = fh.read()
        except OSError:
            return None
        head = MAGIC + key.encode() + b"\n"
        if not blob.startswith(head) or len(blob) < len(head) + 64:
            return None
        digest, payload = blob[len(head):len(head) + 64], blob[len(head) + 64:]
        if hashlib.sha256(payload).hexdigest().encode() != digest:
            return None
        try:
            value = pickle.loads(payload)
        except Exception:           # a payload from another code version: recompute it
            return None
        if expect is not None and not isinstance(value, expect):
            return None
        return value

    def load_or_build(self, stage_name: str, key: str, build):
        """The stored result, or ``build()`` stored: processes that ask for the same entry
        at once (two test workers, two sweeps) build it once — the others wait on a lock
        file beside it and read what the first stored. Without a cache, or where the lock
        cannot be taken, it is built."""
        value = self.load(stage_name, key)
        if value is not None or not self.enabled:
            return build() if value is None else value
        try:
            import fcntl
            self.directory.mkdir(mode=0o700, parents=True, exist_ok=True)
            lock = os.fdopen(os.open(self.directory / f".lock-{stage_name}-{key}",
                                     os.O_WRONLY | os.O_CREAT, 0o600), "w")
        except (ImportError, OSError):
            value = build()
            self.store(stage_name, key, value)
            return value
        with lock:
            try:
                fcntl.flock(lock, fcntl.LOCK_EX)
            except OSError:
                pass
            value = self.load(stage_name, key)     # another process may have built it
            if value is None:
                value = build()
                self.store(stage_name, key, value)
            return value

    def store(self, stage_name: str, key: str, result) -> None:
        if not self.enabled:
            return
        tmp = None
        try:
            payload = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
            self.directory.mkdir(mode=0o700, parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=f".tmp-{os.getpid()}-",
                                       suffix=".pkl")
            with os.fdopen(fd, "wb") as fh:
                fh.write(MAGIC + key.encode() + b"\n")
                fh.write(hashlib.sha256(payload).hexdigest().encode())
                fh.write(payload)
            os.replace(tmp, self._path(stage_name, key))
            tmp = None
        except (OSError, pickle.PicklingError, TypeError, AttributeError):
            pass   # a cache that cannot be written only costs time
        finally:
            if tmp is not None:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass


#: The cache of the run in progress, for data derived from code and arguments alone (the
#: finite-element meshes): the stage runner sets it to the run's own cache, so that
#: ``--cache-dir`` holds them and ``--no-cache`` builds them afresh; elsewhere (a library
#: call) the default cache directory.
_RUN_CACHE: contextvars.ContextVar = contextvars.ContextVar("powderbreak_run_cache",
                                                            default=None)


def run_cache() -> ResultCache:
    """The cache for derived data in this context (see :data:`_RUN_CACHE`)."""
    cache = _RUN_CACHE.get()
    return cache if cache is not None else ResultCache()


@contextlib.contextmanager
def using_cache(directory: Path | None, enabled: bool = True):
    """Derived data (meshes) cached in ``directory`` (or not at all) inside the block."""
    token = _RUN_CACHE.set(ResultCache(directory, enabled=enabled))
    try:
        yield
    finally:
        _RUN_CACHE.reset(token)


class Memo:
    """A bounded, keyed memo of values that are never changed once built (a mesh): the
    least recently used entry goes past ``maxsize``. It may only hold what its key fixes
    completely (every argument of the build), so it can change the time of a call, never its
    result; the key's owner says so where it uses one (tests/core/test_cache.py shows it).

    Parameters
    ----------
    maxsize : int
        Entries kept, ≥ 1.
    """

    def __init__(self, maxsize: int):
        if isinstance(maxsize, bool) or not isinstance(maxsize, int) or maxsize < 1:
            raise ValueError(f"maxsize = {maxsize!r}: allowed a whole number ≥ 1")
        import collections
        self.maxsize, self._items = maxsize, collections.OrderedDict()

    def get(self, key, build):
        """The value for ``key``: kept, or ``build()`` kept now."""
        if key in self._items:
            self._items.move_to_end(key)
            return self._items[key]
        value = self._items[key] = build()
        while len(self._items) > self.maxsize:
            self._items.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._items)

    def clear(self) -> None:
        self._items.clear()
