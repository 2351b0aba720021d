"""Compiled kernels: the planner's hot loops, in Python compiled by numba.

Each kernel has one implementation, here; the rest of the core calls it through a plain
function that takes and returns numpy arrays (the search, :mod:`.geometry`'s collision and
terrain tests, the wavefront).  What a kernel cannot decide exactly (a footprint's sweep, an
obstacle polygon, a point within 1e-8 m of a terrain region's edge) it hands back to the Python
code that decided everything before, so compiled and exact answers never differ.

Compilation.  :func:`jit` compiles with ``cache=True`` into one directory per version of these
sources (:func:`cache_directory`): ``kernels/__pycache__/numba-<hash>/`` beside the source, or,
where the install tree is read-only, ``$XDG_CACHE_HOME`` (``~/.cache``)
``/terrain_planner/numba-<hash>/``, or ``$NUMBA_CACHE_DIR/terrain_planner/numba-<hash>/`` when
that is set.  The hash covers every kernel source file and numba's and numpy's versions: numba
itself checks only the file of the function it loads, so a kernel inlined from a changed file
would otherwise come back stale.  (No kernel recurses: numba's cache cannot reload a recursive function; one
that did segfaulted here on its second process.)  A process loads the cached code at the first
call; :func:`warm_up` makes that call on tiny worlds, so that a node pays it when it starts, not
on its first goal.
"""

from __future__ import annotations

import hashlib
import os
import threading
import time
from pathlib import Path

import numba
from numba.core import caching

_HERE = Path(__file__).resolve().parent


def _source_hash() -> str:
    import numpy

    # numpy's version too: a kernel reads it when compiled (kernels.geometry's summation).
    digest = hashlib.sha256(f"{numba.__version__} {numpy.__version__}".encode())
    for path in sorted(_HERE.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def cache_directory() -> Path:
    """Where the compiled kernels are kept (module docstring): a directory per source version [path]."""
    name = f"numba-{_SOURCE_HASH}"
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "terrain_planner" / name
    in_tree = _HERE / "__pycache__"
    try:
        in_tree.mkdir(exist_ok=True)
        if os.access(in_tree, os.W_OK):
            return in_tree / name
    except OSError:
        pass
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "terrain_planner" / name


class _KernelCacheLocator(caching._CacheLocator):
    """numba's cache locator for this package's kernels: :func:`cache_directory`, stamped with the
    hash of all their sources."""

    def __init__(self, py_func, py_file) -> None:
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(_CACHE_DIRECTORY)

    def get_cache_path(self) -> str:
        return self._cache_path

    def get_source_stamp(self) -> str:
        return _SOURCE_HASH

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != _HERE:
            return None  # another package's function: numba's own locators
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


_SOURCE_HASH = _source_hash()
_CACHE_DIRECTORY = cache_directory()
# numba >= 0.62 names it CacheImpl, older versions _CacheImpl; either holds the locators it tries.
_LOCATORS = (getattr(caching, "CacheImpl", None) or caching._CacheImpl)._locator_classes
if _KernelCacheLocator not in _LOCATORS:
    _LOCATORS.insert(0, _KernelCacheLocator)

#: The one set of compile options: cached machine code; ``nogil`` lets a planning thread run
#: beside the ROS executor; no ``fastmath``, so every float operation rounds as numpy's does.
jit = numba.njit(cache=True, nogil=True)
#: For a kernel called per point from another: numba passes every array as a struct of seven
#: words, so a call with twenty arrays costs ~100 ns unless it is inlined into its caller.
jit_inline = numba.njit(cache=True, nogil=True, inline="always")


#: Another version's cache directory older than this is removed after the warm-up [s]: an
#: upgrade leaves its predecessor's behind, while two installs that share a user's cache and
#: start within it keep each other's.
STALE_CACHE_AGE = 7 * 24 * 3600.0


def _prune_stale_caches() -> None:
    """Remove the cache directories of other versions of the kernels beside this one, once not
    used for :data:`STALE_CACHE_AGE` (a process loading from one only costs itself a compile)."""
    import shutil

    now = time.time()
    for stale in _CACHE_DIRECTORY.parent.glob("numba-*"):
        try:
            old = now - stale.stat().st_mtime > STALE_CACHE_AGE
        except OSError:
            continue
        if stale != _CACHE_DIRECTORY and stale.is_dir() and old:
            shutil.rmtree(stale, ignore_errors=True)


_lock = threading.RLock()
#: Set while the thread holding ``_lock`` warms up (its own plans' budgets then go on), and once
#: the kernels are ready; other threads wait on the lock until they are.
_warming = threading.Event()
_done = threading.Event()


def is_warm() -> bool:
    """Whether :func:`warm_up` has finished in this process."""
    return _done.is_set()


def warm_up() -> float:
    """Compile (cold cache) or load (warm cache) every kernel, once per process, by planning on
    tiny worlds; later calls return at once, and calls from other threads meanwhile wait for it.
    Every :class:`.search.Budget` calls it before its clock starts, so that no plan's budget pays
    for it (the node and the CLI call it first).

    Returns
    -------
    float
        Seconds this call took [s].
    """
    started = time.perf_counter()
    if _done.is_set():
        return time.perf_counter() - started
    with _lock:
        if _done.is_set() or _warming.is_set():  # ready, or the tiny plans' own budgets
            return time.perf_counter() - started
        _warming.set()
        try:
            from .warm import plan_tiny_worlds

            plan_tiny_worlds()
            _done.set()
        finally:
            _warming.clear()
    _prune_stale_caches()
    return time.perf_counter() - started
