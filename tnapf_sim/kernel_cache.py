"""numba's on-disk cache keyed on the content of every file a package's kernels are compiled
from, not on each function's own file alone.

numba's ``cache=True`` checks a cached kernel only against its own source file. A helper inlined
from another file, a constant from another file or a kernel called from another file is compiled
into the cached machine code, so after an edit of that other file numba would load the old code,
silently. :func:`key_cache_on_content` gives every cached function defined in a directory a cache
locator whose source stamp is one SHA-256 over the content of the files that directory's kernels
are compiled from: an edit of any of them recompiles them, and with nothing changed the cache
stays warm (a content hash: a checkout that only touches modification times keeps it warm too).
The packages with kernels call it from their ``__init__``, before any kernel module is imported
(``planning``, ``localization``, ``slam``; see each package's list of sources).
``NUMBA_CACHE_LOCATOR_CLASSES`` set in the environment replaces numba's list and so bypasses it.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from collections.abc import Iterable
from pathlib import Path

import numba
from numba.core import caching


def content_stamp(sources: Iterable[Path]) -> str:
    """One SHA-256 over the names and bytes of ``sources``."""
    digest = hashlib.sha256()
    for path in sources:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


class ContentKeyedLocator(caching._CacheLocator):
    """numba's own locator for a function, with the content stamp of its directory's sources."""

    #: directory (absolute, as a string) -> content stamp of its kernel sources
    stamps: dict[str, str] = {}
    #: directory (absolute, as a string) -> its kernel sources
    sources: dict[str, tuple[Path, ...]] = {}

    def __init__(self, inner: caching._CacheLocator, stamp: str):
        self._inner = inner
        self._stamp = stamp

    def ensure_cache_path(self) -> None:
        self._inner.ensure_cache_path()

    def get_cache_path(self) -> str:
        return self._inner.get_cache_path()

    def get_source_stamp(self) -> str:
        return self._stamp

    def get_disambiguator(self) -> str:
        return self._inner.get_disambiguator()

    @classmethod
    def from_function(cls, py_func, py_file):
        stamp = cls.stamps.get(os.path.dirname(os.path.realpath(py_file)))
        if stamp is None:
            return None  # not ours: numba's next locator answers
        for base in caching.CacheImpl._locator_classes:
            if base is not cls:
                inner = base.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner, stamp)
        return None


def key_cache_on_content(directory: Path, sources: Iterable[Path]) -> str:
    """From now on, cached functions defined in ``directory`` are fresh only while ``sources``
    have the content they have now. Returns the stamp."""
    sources = tuple(sources)
    stamp = content_stamp(sources)
    ContentKeyedLocator.stamps[os.path.realpath(directory)] = stamp
    ContentKeyedLocator.sources[os.path.realpath(directory)] = sources
    if ContentKeyedLocator not in caching.CacheImpl._locator_classes:
        caching.CacheImpl._locator_classes.insert(0, ContentKeyedLocator)
    return stamp


def _cache_dir_of(py_file: Path) -> Path | None:
    """Where numba keeps the cache of functions defined in ``py_file`` (``NUMBA_CACHE_DIR`` or
    ``__pycache__``), as the locator after ours would choose it."""
    for base in caching.CacheImpl._locator_classes:
        if base is ContentKeyedLocator:
            continue
        locator = base.from_function(_cache_dir_of, str(py_file))
        if locator is not None:
            return Path(locator.get_cache_path())
    return None


def _magic_tuple() -> tuple:
    """The target numba keys each cached kernel on (triple, processor name, its features): a
    cache written on another processor (a wheel built elsewhere) holds no kernel for this one."""
    from numba.core.registry import cpu_target

    return cpu_target.target_context.codegen().magic_tuple()


def _fresh_index(index: Path, stamp: str, magic: tuple) -> bool:
    try:
        with open(index, "rb") as f:
            version = pickle.load(f)
            data = f.read()
        if version != numba.__version__:
            return False
        saved_stamp, overloads = pickle.loads(data)
        return saved_stamp == stamp and any(key[1] == magic for key in overloads)
    except (OSError, EOFError, pickle.UnpicklingError, ValueError, IndexError, TypeError, AttributeError):
        return False


def uncompiled_directories() -> list[Path]:
    """The kernel directories, of the packages imported so far, with no kernel compiled under
    their current content stamp in numba's cache: their first kernel call compiles (seconds per
    kernel), which is worth telling a user before the wait starts. One stamp covers a whole
    directory, so after an edit or on a fresh install all of its kernels are stale together.
    Reads numba's small index files only, newest first, until a fresh one is found."""
    cold = []
    magic = _magic_tuple()
    for directory, sources in ContentKeyedLocator.sources.items():
        stamp = ContentKeyedLocator.stamps[directory]
        own = [p for p in sources if os.path.dirname(os.path.realpath(p)) == directory]
        where = _cache_dir_of(own[0]) if own else None
        indexes = sorted(where.glob("*.nbi"), key=_mtime, reverse=True) if where is not None else []
        if not any(_fresh_index(index, stamp, magic) for index in indexes):
            cold.append(Path(directory))
    return cold


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return 0.0
