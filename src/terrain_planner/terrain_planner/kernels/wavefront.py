"""The compiled wavefront of :func:`.heuristics.wavefront`: Dijkstra as Dial's bucket queue, resumable.

Nodes are (cell, heading) pairs, node id = cell * K + k.  Every move costs at least one step, so
with buckets just under one step wide (``width``) every node in the lowest non-empty bucket is
final, and a bucket's nodes may be expanded in any order.  The queue keeps entries (node, the
distance it was queued with) in a pool of singly linked lists, one per bucket: an entry whose
distance is no longer the node's (the node was reached more cheaply since) is stale and skipped
when popped, so a node is never unlinked, and the pool only holds the live frontier (popped
entries are reused).  The buckets are a window of ``len(heads)`` consecutive bucket numbers
starting at ``ctx[BASE]``; entries beyond it wait in one overflow list until the window is used
up, then the window moves to the lowest of them.

:func:`run` expands nodes until it needs the caller, then returns an event:

=========  ====================================================================================
``DONE``   the queue is empty: ``dist`` holds every node's cost to the goal
``CHECK``  ``ctx[CHECK_EVERY]`` nodes were expanded since the last check: time for the budget's
``GROW``   the pool might not hold one more node's successors: the caller enlarges it
=========  ====================================================================================

and the caller calls it again with the same arrays (enlarged ones for ``GROW``) to go on.  A
successor's cost is ``d + step * factor[m] * 0.5 * (t[from] + t[to])``, the numpy wavefront's
expression in its order, and is kept only when strictly lower: each node's value is the least,
over its moves, of the node it moves to plus the move's cost, as in the numpy bucket queue it
replaced, bit for bit.  (Were a node ever lowered after its expansion, it would be queued and
expanded again, so even then the values would be these.)
"""

from __future__ import annotations

import math

import numpy as np

from . import jit

# Events.
DONE, CHECK, GROW = 1, 2, 3
# ctx slots (int64).
(CUR, BASE, FREE, N_FREE, USED, OVERFLOW, SINCE_CHECK, CHECK_EVERY, EXPANDED) = range(9)
CTX_SIZE = 9
#: Unsigned indices (see :func:`run`).
_U = np.uint64
#: Nodes expanded between two budget checks: ~2-5 ms of work.
CHECK_EVERY_NODES = 1 << 16
#: No entry (an empty list's head, a list's end).
NIL = -1
#: A pool entry's node packed in an int64: row << ROW_SHIFT | column << COL_SHIFT | heading; so
#: a grid may have up to SIDE_MAX rows and columns and K_MASK headings.
ROW_SHIFT, COL_SHIFT, COL_MASK, K_MASK = 40, 16, (1 << 24) - 1, (1 << 16) - 1
SIDE_MAX = (1 << 23) - 1
#: Fewest entries the queue's pool starts with (it doubles when full).
MIN_POOL = 1024
#: Bounds of the bucket window's length (the longest move in buckets, times four).
MIN_WINDOW, MAX_WINDOW = 256, 1 << 20


def window_length(longest_move: float, width: float) -> int:
    """Buckets in the queue's window: four times the most buckets one move can jump, within
    [:data:`MIN_WINDOW`, :data:`MAX_WINDOW`] (moves past the window wait in its overflow list).

    Parameters
    ----------
    longest_move : float
        Cost of the dearest finite move [normalised m].
    width : float
        A bucket's width [normalised m].
    """
    jump = longest_move / width + 2
    return int(min(max(4 * jump, MIN_WINDOW), MAX_WINDOW))


def new_queue(seeds: np.ndarray, dist: np.ndarray, nx: int, K: int, buckets: int, pool: int, check_every: int):
    """The queue's arrays with ``seeds`` (unique node ids, their ``dist`` already 0) in bucket 0.

    Returns
    -------
    tuple of numpy.ndarray
        ``ctx`` (int64), ``heads`` (int32, one list per bucket), the pool's ``place`` (int64,
        each entry's node's row, column and heading, packed as :data:`ROW_SHIFT` tells), ``link``
        (int32, the next entry of its list) and ``queued`` (float64, the distance the entry was
        queued with).
    """
    pool = max(pool, len(seeds) + 1)
    ctx = np.zeros(CTX_SIZE, dtype=np.int64)
    heads = np.full(buckets, NIL, dtype=np.int32)
    place = np.empty(pool, dtype=np.int64)
    link = np.empty(pool, dtype=np.int32)
    queued = np.empty(pool, dtype=np.float64)
    n = len(seeds)
    cell, k = np.divmod(seeds, K)
    row, col = np.divmod(cell, nx)
    place[:n] = (row << ROW_SHIFT) | (col << COL_SHIFT) | k
    queued[:n] = dist[seeds]
    link[:n] = np.arange(1, n + 1, dtype=np.int32)
    if n:
        link[n - 1] = NIL
        heads[0] = 0
    ctx[FREE], ctx[N_FREE], ctx[USED], ctx[OVERFLOW] = NIL, 0, n, NIL
    ctx[CHECK_EVERY] = check_every
    return ctx, heads, place, link, queued


def grow(ctx, place: np.ndarray, link: np.ndarray, queued: np.ndarray):
    """The pool's arrays, twice as long, with the entries in use copied."""
    used = int(ctx[USED])
    out = []
    for a in (place, link, queued):
        b = np.empty(2 * len(a), dtype=a.dtype)
        b[:used] = a[:used]
        out.append(b)
    return tuple(out)


@jit
def _node(place, nx, K):
    """The node id of a packed place."""
    row = place >> ROW_SHIFT
    col = (place >> COL_SHIFT) & COL_MASK
    return (row * nx + col) * K + (place & K_MASK)


@jit
def _bucket(x, inv_width):
    """The bucket of a distance x >= 0: floor(x / width), but for the rounding of a product
    (which only moves a distance within ~1e-16 of a bucket's edge to its neighbour: a bucket's
    nodes are final either way, the buckets being narrower than any move)."""
    return np.int64(x * inv_width)


@jit
def _rebase(ctx, heads, place, link, queued, dist, nx, K, inv_width):
    """Move the window to the lowest bucket in the overflow list and its entries into it (stale
    entries are freed); False when the overflow list holds no live entry."""
    lowest = -1
    e = ctx[OVERFLOW]
    while e != NIL:
        if queued[e] == dist[_node(place[e], nx, K)]:
            b = _bucket(queued[e], inv_width)
            if lowest < 0 or b < lowest:
                lowest = b
        e = link[e]
    B = len(heads)
    e = ctx[OVERFLOW]
    ctx[OVERFLOW] = NIL
    while e != NIL:
        after = link[e]
        if queued[e] != dist[_node(place[e], nx, K)]:
            link[e] = ctx[FREE]
            ctx[FREE] = e
            ctx[N_FREE] += 1
        else:
            slot = _bucket(queued[e], inv_width) - lowest
            if slot < B:
                link[e] = heads[slot]
                heads[slot] = e
            else:
                link[e] = ctx[OVERFLOW]
                ctx[OVERFLOW] = e
        e = after
    if lowest < 0:
        return False
    ctx[BASE] = lowest
    ctx[CUR] = 0
    return True


@jit
def run(ctx, heads, place, link, queued, dist, t, nx, ny, K, from_heading, move_di, move_dj, factor,
        free, index, has_edges, step, width):
    """Expand nodes until the caller is needed (see the module docstring); returns the event.

    Parameters
    ----------
    ctx, heads, place, link, queued : numpy.ndarray
        The queue (:func:`new_queue`).
    dist : numpy.ndarray
        (ny * nx * K,) float64 cost to the goal so far [normalised m], +inf not reached yet.
    t : numpy.ndarray
        (ny * nx,) float64 cell costs, +inf where blocked.
    nx, ny, K : int
        Columns, rows and headings of the grid.
    from_heading, move_di, move_dj : numpy.ndarray
        (M, K) int64 predecessor moves (:func:`.heuristics.neighbourhood_moves`).
    factor : numpy.ndarray
        (M,) float64 cost factor of each move.
    free : numpy.ndarray
        (D, ny * nx) bool: whether a move of displacement d from a cell is free (read only with
        ``has_edges``).
    index : numpy.ndarray
        (M, K) int64 displacement of each move (row of ``free``).
    has_edges : bool
    step, width : float
        Length of one move [m] and a bucket's width [normalised m].
    """
    M = from_heading.shape[0]
    B = len(heads)
    pool = len(place)
    inv_width = 1.0 / width
    # step * factor[m] * 0.5 * (...) multiplies left to right: its first two factors are the move's.
    scale = np.empty(M)
    for m in range(M):
        scale[m] = step * factor[m] * 0.5
    # The moves of each heading side by side, [k * M + m]: one row of a small table per node.
    di = np.empty(K * M, dtype=np.int64)
    dj = np.empty(K * M, dtype=np.int64)
    from_k = np.empty(K * M, dtype=np.int64)
    edge = np.empty(K * M, dtype=np.int64)
    for k in range(K):
        for m in range(M):
            di[k * M + m], dj[k * M + m] = move_di[m, k], move_dj[m, k]
            from_k[k * M + m], edge[k * M + m] = from_heading[m, k], index[m, k]
    # The queue's counters live in locals inside the loop (ctx is written back on return).
    cur, base, free_head, n_free, used = ctx[CUR], ctx[BASE], ctx[FREE], ctx[N_FREE], ctx[USED]
    since, every, expanded = ctx[SINCE_CHECK], ctx[CHECK_EVERY], ctx[EXPANDED]
    # Indices below are cast to unsigned (_U) where they cannot be negative: numba then leaves
    # out its test for negative (from the end) indices, a fifth of the loop's time.
    while True:
        if since >= every:
            since = 0
            event = CHECK
            break
        if n_free + pool - used < M:
            event = GROW
            break
        while cur < B and heads[_U(cur)] == NIL:
            cur += 1
        if cur == B:
            ctx[FREE], ctx[N_FREE] = free_head, n_free
            more = _rebase(ctx, heads, place, link, queued, dist, nx, K, inv_width)
            cur, base, free_head, n_free = ctx[CUR], ctx[BASE], ctx[FREE], ctx[N_FREE]
            if not more:
                event = DONE
                break
            continue
        e = heads[_U(cur)]
        heads[_U(cur)] = link[_U(e)]
        at = place[_U(e)]
        d = queued[_U(e)]
        link[_U(e)] = free_head
        free_head = e
        n_free += 1
        # The entry carries its node's row, column and heading: no division in the loop.
        row = at >> ROW_SHIFT
        col = (at >> COL_SHIFT) & COL_MASK
        k = at & K_MASK
        cell = row * nx + col
        if d != dist[_U(cell * K + k)]:
            continue  # stale: the node was queued again, cheaper
        since += 1
        expanded += 1
        t_here = t[_U(cell)]
        top = base + B
        for j in range(k * M, k * M + M):
            ux = col - di[_U(j)]
            uy = row - dj[_U(j)]
            if ux < 0 or ux >= nx or uy < 0 or uy >= ny:
                continue
            ucell = uy * nx + ux
            if has_edges and not free[_U(edge[_U(j)]), _U(ucell)]:
                continue
            uk = from_k[_U(j)]
            u = _U(ucell * K + uk)
            nd = d + scale[_U(j - k * M)] * (t[_U(ucell)] + t_here)
            if nd < dist[u]:
                dist[u] = nd
                if free_head != NIL:
                    f = free_head
                    free_head = link[_U(f)]
                    n_free -= 1
                else:
                    f = used
                    used += 1
                place[_U(f)] = (uy << ROW_SHIFT) | (ux << COL_SHIFT) | uk
                queued[_U(f)] = nd
                b = _bucket(nd, inv_width)
                if b < top:
                    # b >= the current bucket: nd >= d, and _bucket is monotonic.
                    link[_U(f)] = heads[_U(b - base)]
                    heads[_U(b - base)] = f
                else:
                    link[_U(f)] = ctx[OVERFLOW]
                    ctx[OVERFLOW] = f
    ctx[CUR], ctx[BASE], ctx[FREE], ctx[N_FREE], ctx[USED] = cur, base, free_head, n_free, used
    ctx[SINCE_CHECK], ctx[EXPANDED] = since, expanded
    return event
