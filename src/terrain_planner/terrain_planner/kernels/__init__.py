"""Compiled kernels: the planner's hot loops, in Python compiled by numba.

Each kernel has one implementation, here; the rest of the core calls it through a plain
function that takes and returns numpy arrays (the search, :mod:`.geometry`'s collision and
terrain tests, the wavefront).  What a kernel cannot decide exactly (a footprint's sweep, an
obstacle polygon, a point within 1e-8 m of a terrain region's edge) it hands back to the Python
code that decided everything before, so compiled and exact answers never differ.

Compilation.  :func:`jit` compiles with ``cache=True``: the machine code is written beside the
source (``__pycache__``), or, where the install tree is read-only, to numba's user-wide cache
(``~/.cache/numba`` on Linux), or to ``NUMBA_CACHE_DIR`` when that is set.  A process loads the
cached code at the first call; :func:`warm_up` makes that call on a tiny world, so that a node
pays it when it starts, not on its first goal.
"""

from __future__ import annotations

import threading
import time

import numba

#: The one set of compile options: cached machine code; ``nogil`` lets a planning thread run
#: beside the ROS executor; no ``fastmath``, so every float operation rounds as numpy's does.
jit = numba.njit(cache=True, nogil=True)
#: For a kernel called per point from another: numba passes every array as a struct of seven
#: words, so a call with twenty arrays costs ~100 ns unless it is inlined into its caller.
jit_inline = numba.njit(cache=True, nogil=True, inline="always")


_lock = threading.RLock()
_warm = threading.Event()


def warm_up() -> float:
    """Compile (cold cache) or load (warm cache) every kernel, once per process, by planning on
    tiny worlds; later calls return at once.  The planner calls it before a plan's time budget
    starts, so that no budget pays for it.

    Returns
    -------
    float
        Seconds this call took [s].
    """
    started = time.perf_counter()
    if not _warm.is_set():
        with _lock:
            if not _warm.is_set():
                _warm.set()  # first: the tiny plans below call warm_up too
                try:
                    from .warm import plan_tiny_worlds

                    plan_tiny_worlds()
                except BaseException:
                    _warm.clear()
                    raise
    return time.perf_counter() - started
