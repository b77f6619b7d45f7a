"""A disk cache of computed arrays across processes: the settled stances (:mod:`hbexu.scenarios.settling`) and
the contact-law fits (:mod:`hbexu.contact.laws`).

Crash codes keep a pre-simulated (positioned) model as a file and start every run from it; hbexu does the
same with the settling run: its result is stored under a key of everything it was computed from, and a later
process with the same key reads it instead of settling again (0.45 s for the paper's subject). The layer fits
of the contact laws are kept the same way (a process that finds them all does not import scipy.optimize,
0.3 s). The key holds the inputs, the module constants the caller names, and a fingerprint of the code that
computed it: every file of the installed hbexu package and the versions of Python, numpy, scipy and Exudyn,
and the machine type, so a changed source file, data table or library computes afresh. What is read back is equal to the last bit to
what the computation gave (float64 arrays, stored uncompressed).

Where: ``$HBEXU_CACHE_DIR`` if set (set but empty: no cache), else ``$XDG_CACHE_HOME/hbexu`` or
``~/.cache/hbexu``. The cache only saves time: a folder that cannot be created or written (read-only, full;
warned about once per process, and still read: a cluster's jobs can share a read-only cache) and an
unreadable, foreign or damaged entry are warned about (:class:`CacheWarning`) and the value is computed; a
process that asks for a settled stance while another one settles it waits for it and reads it (a study's workers
all need the same subject when they start: one settles it); only
an ``HBEXU_CACHE_DIR`` that names an existing file is an error (it was set by hand). Each kind keeps its :data:`MAX_ENTRIES_PER_KIND` most recently used entries (:func:`prune`). Delete the folder to empty it.
"""

from __future__ import annotations

import hashlib
import io
import math
import os
import platform
import re
import sys
import time
import warnings
import zipfile
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import Callable, Mapping, TypeVar

import numpy as np

from hbexu.errors import HbexuInputError, HbexuOutputError
from hbexu.exudyn_module import loaded_exudyn_module
from hbexu.files import atomic_write_bytes
from hbexu.versions import scipy_version

#: the environment variable naming the cache folder (set but empty: no cache)
CACHE_DIR_VARIABLE = "HBEXU_CACHE_DIR"
#: the array in every entry holding its full key (an entry whose key differs is someone else's)
KEY_ENTRY = "cache_key"

T = TypeVar("T")


class CacheWarning(UserWarning):
    """A cache entry or folder could not be used; the value was computed instead."""


def cache_folder() -> Path | None:
    """The cache folder (not created here), or None when ``$HBEXU_CACHE_DIR`` is set but empty.

    Raises :class:`HbexuInputError` when ``$HBEXU_CACHE_DIR`` names an existing file."""
    given = os.environ.get(CACHE_DIR_VARIABLE)
    if given is not None:
        if not given.strip():
            return None
        folder = Path(given).expanduser()
        if folder.exists() and not folder.is_dir():
            raise HbexuInputError(f"{CACHE_DIR_VARIABLE}={given!r} is a file, not a folder (set it to a folder, "
                                  "or to an empty value for no cache)")
        return folder
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hbexu"


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 of every file of the hbexu package (path and content) and of the versions that compute with it."""
    import exudyn

    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    # the two compiled modules round differently, so a stance settled on one is not the other's
    versions = (sys.version, np.__version__, scipy_version(), exudyn.__version__, loaded_exudyn_module(),
                platform.machine())
    digest.update(repr(versions).encode())
    return digest.hexdigest()


def module_constants(*modules: ModuleType) -> str:
    """The upper-case module constants (numbers, strings, tuples of them) of ``modules``, as text for a key:
    a script that changes one (``hbexu.connectors.hold.HOLD_STIFFNESS_NM_PER_RAD = ...``) gets a new key."""
    return repr([(module.__name__, sorted((name, value) for name, value in vars(module).items()
                                          if name.isupper() and _plain(value)))
                 for module in modules])


def _plain(value: object) -> bool:
    """A number, a string or a tuple of them (their repr is the same in every process)."""
    if isinstance(value, tuple):
        return all(_plain(item) for item in value)
    return isinstance(value, (bool, int, float, str))


def cache_key(kind: str, inputs: str) -> str:
    """The full key of an entry: its kind, its inputs (as text) and the code fingerprint."""
    return f"{kind}\n{inputs}\n{code_fingerprint()}"


def _entry_path(folder: Path, key: str) -> Path:
    kind = key.split("\n", 1)[0]
    return folder / kind / f"{hashlib.sha256(key.encode()).hexdigest()[:40]}.npz"


def load_arrays(key: str) -> dict[str, np.ndarray] | None:
    """The arrays stored under ``key``, or None (no cache, no entry, or an entry that cannot be used: warned)."""
    folder = cache_folder()
    if folder is None:
        return None
    path = _entry_path(folder, key)
    try:
        arrays = _read_entry(path)
    except FileNotFoundError:  # not stored (or pruned by another process meanwhile)
        return None
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as error:
        warnings.warn(f"ignored the unreadable cache entry {str(path)!r} ({type(error).__name__}: {error}); "
                      "computing it again", CacheWarning, stacklevel=2)
        return None
    if str(arrays.pop(KEY_ENTRY, "")) != key:
        warnings.warn(f"ignored the cache entry {str(path)!r}: it was stored for another key; computing it again",
                      CacheWarning, stacklevel=2)
        return None
    try:
        os.utime(path)  # used now: pruning deletes the least recently used entries first
    except OSError:
        pass  # a read-only cache
    return arrays


#: the header of a version 1.0 ``.npy`` member as numpy writes it for a plain array
_NPY_HEADER = re.compile(r"\{'descr': '([<>|=][a-zA-Z]\d*)', 'fortran_order': (True|False), 'shape': \(([\d, ]*)\), \} *\n")


def _read_entry(path: Path) -> dict[str, np.ndarray]:
    """The arrays of an entry (an uncompressed ``.npz``). Plain arrays are read straight from the archive's members
    (0.09 ms an entry, ``np.load`` 0.37 ms: a process reads about 100 fits); any other layout goes to ``np.load``.
    Object arrays are refused either way (nothing is unpickled); a damaged archive raises as ``np.load`` does."""
    arrays = {}
    with zipfile.ZipFile(path) as archive:
        for member in archive.infolist():
            data = archive.read(member)
            size = int.from_bytes(data[8:10], "little")
            header = _NPY_HEADER.fullmatch(data[10:10 + size].decode("latin1")) if data[:8] == b"\x93NUMPY\x01\x00" \
                else None
            if header is None or not member.filename.endswith(".npy"):
                with np.load(path, allow_pickle=False) as stored:
                    return {name: stored[name] for name in stored.files}
            dtype = np.dtype(header[1])
            if dtype.hasobject:
                raise ValueError("an object array in a cache entry is not read (it would be unpickled)")
            shape = tuple(int(n) for n in header[3].split(",") if n.strip())
            arrays[member.filename[:-4]] = np.frombuffer(data, dtype, math.prod(shape), 10 + size).reshape(
                shape, order="F" if header[2] == "True" else "C").copy(order="A")
    return arrays


#: cache folders that could not be written in this process (warned about once; not tried again)
_UNWRITABLE: set[Path] = set()
#: entries kept per kind (20 kB a stance, 4 kB a fit: at most about 50 MB); the least recently used beyond are
#: deleted, checked at a process's first store and every PRUNE_EVERY stores after it (an uncertainty study
#: stores about 100 entries a case, none of which a later case uses)
MAX_ENTRIES_PER_KIND = 2000
PRUNE_EVERY = 100
_stores = 0


def store_arrays(key: str, arrays: Mapping[str, np.ndarray]) -> Path | None:
    """Store ``arrays`` under ``key`` (atomically: a reader sees a whole entry or none); returns the entry's
    path, or None when there is no cache or it cannot be written (warned about once per folder and process:
    a read-only cache shared by a cluster's jobs is still read)."""
    folder = cache_folder()
    if folder is None or folder in _UNWRITABLE:
        return None
    path = _entry_path(folder, key)
    buffer = io.BytesIO()
    np.savez(buffer, **{KEY_ENTRY: np.array(key)}, **arrays)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, buffer.getvalue())
    except (OSError, HbexuOutputError) as error:
        _UNWRITABLE.add(folder)
        warnings.warn(f"cannot write the cache entry {str(path)!r} ({error}); going on without storing in "
                      f"{str(folder)!r} in this process", CacheWarning, stacklevel=2)
        return None
    global _stores
    if _stores % PRUNE_EVERY == 0:
        prune(path.parent)
    _stores += 1
    return path


#: a temporary file of a store older than this, s, is an orphan of a killed writer (a store takes milliseconds)
ORPHAN_AGE_S = 3600.0


def prune(folder: Path, keep: int | None = None) -> int:
    """Delete all but the ``keep`` (default :data:`MAX_ENTRIES_PER_KIND`) most recently used entries of one
    kind's ``folder``, and the temporary files and entry locks that writers killed before renaming them left there
    (older than :data:`ORPHAN_AGE_S`); returns how many entries and orphans were deleted."""
    keep = MAX_ENTRIES_PER_KIND if keep is None else keep
    try:
        found = [(entry.stat().st_mtime, entry.name, entry.path) for entry in os.scandir(folder)]
    except OSError:
        return 0
    entries = sorted((mtime, path) for mtime, name, path in found if name.endswith(".npz"))
    orphans = [path for mtime, name, path in found if mtime < time.time() - ORPHAN_AGE_S
               and (name.startswith(".") and name.endswith(".tmp") or name.endswith(".lock"))]
    doomed = [path for _, path in entries[:max(len(entries) - keep, 0)]] + orphans
    for name in doomed:
        Path(name).unlink(missing_ok=True)
    return len(doomed)


#: how long a process waits for another one computing the same entry, s (a settling takes about a second), and
#: how often it looks; after that it computes the entry itself
LOCK_WAIT_S = 60.0
LOCK_POLL_S = 0.005


class _EntryLock:
    """Held while an entry is computed: a process missing the same entry meanwhile (every worker of a study settles
    the same subject when it starts) waits for it and then reads it instead of computing it again (``flock`` on
    ``<entry>.lock``, which the kernel releases when a holder is killed). No lock, and each process computes,
    where ``fcntl`` is missing (Windows), the folder is not writable or the wait exceeds :data:`LOCK_WAIT_S`."""

    def __init__(self, folder: Path, key: str) -> None:
        self.path = _entry_path(folder, key).with_suffix(".lock")
        self._handle = None
        #: whether another process held the lock when this one asked (it may have stored the entry meanwhile)
        self.waited = False

    def __enter__(self) -> "_EntryLock":
        try:
            import fcntl

            try:
                handle = open(self.path, "a")
            except FileNotFoundError:  # the kind's first entry
                self.path.parent.mkdir(parents=True, exist_ok=True)
                handle = open(self.path, "a")
        except (ImportError, OSError):
            return self
        deadline = time.monotonic() + LOCK_WAIT_S
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                self._handle = handle
                return self
            except BlockingIOError:
                self.waited = True
                if time.monotonic() > deadline:
                    break
                time.sleep(LOCK_POLL_S)
            except OSError:  # a file system without locks
                break
        handle.close()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._handle is not None:
            # unlinked before the release (a waiter then finds the entry, a newcomer the entry or no lock file), if
            # it is still this lock's file: a process that waited on it may find a newer one there
            try:
                if os.stat(self.path).st_ino == os.fstat(self._handle.fileno()).st_ino:
                    self.path.unlink()
            except OSError:
                pass
            self._handle.close()


def cached(kind: str, inputs: str, compute: Callable[[], T], to_arrays: Callable[[T], Mapping[str, np.ndarray]],
           from_arrays: Callable[[Mapping[str, np.ndarray]], T], wait_for_others: bool = False) -> T:
    """The value stored under ``kind`` and ``inputs`` (see :func:`cache_key`), or ``compute()``, stored.

    ``from_arrays`` raises KeyError or ValueError for arrays that do not make a value: such an entry is warned
    about and computed again. With ``wait_for_others``, a process that asks for the value while another one
    computes it waits and reads it (:class:`_EntryLock`): for values that take long (a settling, 0.5-1 s), not
    for those the lock's 0.1 ms would be a large part of (a contact-law fit, 0.5 ms)."""
    folder = cache_folder()
    if folder is None:
        return compute()  # no key either (the fingerprint reads every package file)
    key = cache_key(kind, inputs)
    found = _stored_value(kind, key, from_arrays)
    if found:
        return found[0]
    if not wait_for_others:
        value = compute()
        store_arrays(key, to_arrays(value))
        return value
    with _EntryLock(folder, key) as lock:
        found = _stored_value(kind, key, from_arrays) if lock.waited else ()  # stored while this one waited
        if found:
            return found[0]
        value = compute()
        store_arrays(key, to_arrays(value))
    return value


def _stored_value(kind: str, key: str, from_arrays: Callable[[Mapping[str, np.ndarray]], T]) -> tuple[T] | tuple[()]:
    """``(value,)`` from the entry of ``key``, or ``()`` when there is none that makes a value (warned about)."""
    stored = load_arrays(key)
    if stored is not None:
        try:
            return (from_arrays(stored),)
        except (KeyError, ValueError) as error:
            warnings.warn(f"ignored a damaged {kind} cache entry ({error}); computing it again", CacheWarning,
                          stacklevel=3)
    return ()
