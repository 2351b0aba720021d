"""The compiled A* loop of :func:`.search.astar`, resumable.

:func:`run` pops, tests and expands states until it needs Python, then returns an event:

===========  ==================================================================================
``EMPTY``    the open list is empty
``CHECK``    time for the budget's check (every ``CHECK_EVERY`` units of work, and at the expansion
             limit); the popped state waits in ``ctx[CUR]``
``GROW``     the state arrays or the heap are full: the caller enlarges them
``GOAL``     the state ``ctx[CUR]`` is in the goal region's box (the caller tests the heading)
``SHOT``     an analytic shot is due from ``ctx[CUR]``
``EXACT``    ``ctx[CUR]`` needs exact tests the kernel cannot make: ``ctx[NEED_FREE]`` asks for
             the primitives' collision (into ``free``), ``ctx[NEED_EDGES]`` their integer costs
             (into ``edges``, -1 impassable), ``ctx[NEED_T]`` the terrain cost at their end
             points (into ``t_end``, paper_eq5 only), ``ctx[NEED_H]`` the heuristic of the
             cells in ``h_ask`` (into ``h_of``)
===========  ==================================================================================

and the caller answers and calls :func:`run` again with ``ctx[RESUME]`` telling where to go on.
Every number is computed as the Python search computed it (integer costs rounded up, the same
float operations in the same order), so paths and counts are those of the code it replaced.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .geometry import cost_at_point, polyline_blocked, primitive_edges

# Events.
EMPTY, CHECK, GROW, GOAL, SHOT, EXACT = 1, 2, 3, 4, 5, 6
# Where run() goes on: the loop's top, a popped state's count, after its goal test, after its
# shot, its collision answer, its edge-cost answer, its successors' answers.
AT_TOP, AT_COUNT, AT_SHOTS, AT_FREE, AT_FREE_GIVEN, AT_EDGES_GIVEN, AT_SUCCESSORS = range(7)
# ctx slots (int64).
(N_STATES, HEAP_N, EXPLORED, GENERATED, CUR, SINCE_CHECK, SINCE_SHOT, SHOT_EVERY, TRIED, RESUME,
 NEED_FREE, NEED_EDGES, NEED_T, NEED_H, RANK, EXPANSION_LIMIT, CHECK_EVERY) = range(17)
CTX_SIZE = 17
# int parameters (int64).
(I_NX, I_NY, I_K, I_D, I_A, I_LITERAL, I_PRUNE, I_SHOTS, I_CUSP, I_CLEAR_NX, I_CLEAR_NY,
 I_FLAT, I_COLLIDE, I_COST, I_NSAMPLES) = range(15)
N_INT = 15
# float parameters (float64).
(F_X0, F_Y0, F_DX, F_GX, F_GY, F_HW, F_CLEAR_X0, F_CLEAR_Y0, F_CLEAR_CELL, F_DEFAULT, F_SHOT_RATIO,
 F_STEP, F_SHOT_MAX, F_D_MIN) = range(14)
N_FLOAT = 14

INF = 1 << 62
COST_SCALE = 1_000_000
#: Work between two budget checks: a state explored, or eight points tested against terrain or
#: rasters, counts one; ~1-5 ms.
CHECK_EVERY_STATES = 2048
#: A heuristic value not known yet (a heuristic asked cell by cell).
UNKNOWN = -1


@jit
def _less(hf, hr, hid, i, j):
    if hf[i] != hf[j]:
        return hf[i] < hf[j]
    if hr[i] != hr[j]:
        return hr[i] < hr[j]
    return hid[i] < hid[j]


@jit
def _swap(hf, hr, hid, i, j):
    hf[i], hf[j] = hf[j], hf[i]
    hr[i], hr[j] = hr[j], hr[i]
    hid[i], hid[j] = hid[j], hid[i]


@jit
def _push(hf, hr, hid, n, f, r, sid):
    """Push (f, r, id) on the binary heap of n entries; returns n + 1."""
    hf[n], hr[n], hid[n] = f, r, sid
    i = n
    while i > 0:
        parent = (i - 1) >> 1
        if not _less(hf, hr, hid, i, parent):
            break
        _swap(hf, hr, hid, i, parent)
        i = parent
    return n + 1


@jit
def _pop(hf, hr, hid, n):
    """Remove the least entry of the heap of n entries into slot n - 1; returns n - 1."""
    n -= 1
    _swap(hf, hr, hid, 0, n)
    i = 0
    while True:
        left = 2 * i + 1
        if left >= n:
            break
        child = left
        if left + 1 < n and _less(hf, hr, hid, left + 1, left):
            child = left + 1
        if not _less(hf, hr, hid, child, i):
            break
        _swap(hf, hr, hid, i, child)
        i = child
    return n


@jit
def _flat_cell(x, y, fp, ip):
    ix = math.floor((x - fp[F_X0]) / fp[F_DX])
    iy = math.floor((y - fp[F_Y0]) / fp[F_DX])
    nx, ny = ip[I_NX], ip[I_NY]
    ix = ix if 0 <= ix < nx else (0 if ix < 0 else nx - 1)
    iy = iy if 0 <= iy < ny else (0 if iy < 0 else ny - 1)
    return iy * nx + ix


@jit
def _clear_index(x, y, fp, ip):
    col = math.floor((x - fp[F_CLEAR_X0]) / fp[F_CLEAR_CELL])
    row = math.floor((y - fp[F_CLEAR_Y0]) / fp[F_CLEAR_CELL])
    if 0 <= col < ip[I_CLEAR_NX] and 0 <= row < ip[I_CLEAR_NY]:
        return row * ip[I_CLEAR_NX] + col
    return -1


@jit
def _one_cost_edges(t, lengths, factors, edges):
    """Integer cost of each primitive over terrain of one cost t (-1 where impassable)."""
    for a in range(len(lengths)):
        edges[a] = math.ceil(lengths[a] * t * factors[a] * COST_SCALE) if t < math.inf else -1


@jit
def run(ctx, ip, fp, xs, ys, ms, parents, acts, costs, hf, hr, hid, best, h_of, clear_flags, flat_costs,
        ends, rel, next_m, next_key, layer_of, slot_of, dir_of, length_int, lengths, factors, default_edges,
        free, edges, t_end, h_ask, px, py, mid, bounds, padded, raster_geometry,
        t_default, region_cost, region_box, region_rings, ring_vertices, vx, vy, bucket, bucket_start,
        bucket_regions, grids32, grids64, geometry32, geometry64, min_cost32, min_cost64):
    """Run the search until it needs the caller (see the module docstring); returns the event.

    The terrain arrives as :meth:`.geometry.PackedTerrain.arrays`, one argument each: numba types
    loose arrays in its compiled dispatcher, a tuple of them in Python (~0.5 ms a call).
    """
    K, D, A = ip[I_K], ip[I_D], ip[I_A]
    KD = K * D
    literal = ip[I_LITERAL] != 0
    n_samples = ip[I_NSAMPLES]
    stage = ctx[RESUME]
    sid = ctx[CUR]
    while True:
        if stage == AT_TOP:
            if ctx[N_STATES] + A > len(xs) or ctx[HEAP_N] + A > len(hf):
                ctx[RESUME] = AT_TOP
                return GROW
            if ctx[HEAP_N] == 0:
                return EMPTY
            ctx[HEAP_N] = _pop(hf, hr, hid, ctx[HEAP_N])
            top = ctx[HEAP_N]
            sid = hid[top]
            rank = -hr[top]
            cell = _flat_cell(xs[sid], ys[sid], fp, ip)
            if rank > best[(cell * K + ms[sid]) * D + slot_of[acts[sid] + 1]]:
                continue  # a cheaper state reached this cell after this one was queued
            ctx[CUR] = sid
            ctx[RANK] = rank
            ctx[SINCE_CHECK] += 1
            if ctx[SINCE_CHECK] >= ctx[CHECK_EVERY] or ctx[EXPLORED] >= ctx[EXPANSION_LIMIT]:
                ctx[SINCE_CHECK] = 0
                ctx[RESUME] = AT_COUNT
                return CHECK
            stage = AT_COUNT
        if stage == AT_COUNT:
            ctx[EXPLORED] += 1
            x, y = xs[sid], ys[sid]
            if abs(x - fp[F_GX]) <= fp[F_HW] and abs(y - fp[F_GY]) <= fp[F_HW]:
                ctx[RESUME] = AT_SHOTS
                return GOAL
            stage = AT_SHOTS
        if stage == AT_SHOTS:
            stage = AT_FREE
            if ip[I_SHOTS]:
                x, y = xs[sid], ys[sid]
                d_here = math.hypot(x - fp[F_GX], y - fp[F_GY])
                if d_here < fp[F_D_MIN]:
                    fp[F_D_MIN] = d_here
                ctx[SINCE_SHOT] += 1
                if (ctx[SINCE_SHOT] >= ctx[SHOT_EVERY] and d_here <= fp[F_SHOT_MAX]
                        and ctx[TRIED] * 4 <= ctx[EXPLORED]) or sid == 0:
                    ctx[SINCE_SHOT] = 0
                    ctx[SHOT_EVERY] = max(1, int(fp[F_D_MIN] / (fp[F_SHOT_RATIO] * fp[F_STEP])))
                    ctx[RESUME] = AT_FREE
                    return SHOT
        x, y, m = xs[sid], ys[sid], ms[sid]
        if stage == AT_FREE:
            ctx[NEED_FREE] = 0
            ctx[NEED_EDGES] = 0
            ctx[NEED_T] = 0
            ctx[NEED_H] = 0
            cell_i = _clear_index(x, y, fp, ip)
            if cell_i >= 0 and clear_flags[cell_i]:
                for a in range(A):
                    free[a] = 1
            elif ip[I_COLLIDE]:
                ctx[SINCE_CHECK] += (A * n_samples) // 8
                for a in range(A):
                    for j in range(n_samples):
                        px[j] = rel[m, a, j, 0] + x
                        py[j] = rel[m, a, j, 1] + y
                    free[a] = 0 if polyline_blocked(px, py, n_samples, bounds, padded, raster_geometry) else 1
            else:
                ctx[NEED_FREE] = 1
                ctx[RESUME] = AT_FREE_GIVEN
                return EXACT
            stage = AT_FREE_GIVEN
        if stage == AT_FREE_GIVEN:
            any_free = False
            for a in range(A):
                if free[a]:
                    any_free = True
            if not any_free:
                stage = AT_TOP
                continue
            cell_i = _clear_index(x, y, fp, ip)
            t_flat = fp[F_DEFAULT] if not ip[I_FLAT] else (flat_costs[cell_i] if cell_i >= 0 else math.nan)
            if t_flat == fp[F_DEFAULT]:
                for a in range(A):
                    edges[a] = default_edges[a]
            elif t_flat == t_flat:  # not NaN: one cost all around
                _one_cost_edges(t_flat, lengths, factors, edges)
            else:
                # The budget's check comes after 2,048 units of work: a state, or eight terrain points.
                ctx[SINCE_CHECK] += (A * (n_samples - 1)) // 8
                exact = ip[I_COST] != 0 and n_samples - 1 <= 128 and primitive_edges(
                    m, x, y, rel, lengths, factors, mid, edges, COST_SCALE, t_default, region_cost, region_box,
                    region_rings, ring_vertices, vx, vy, bucket, bucket_start, bucket_regions, grids32, grids64,
                    geometry32, geometry64, min_cost32, min_cost64)
                if not exact:
                    ctx[NEED_EDGES] = 1
                    ctx[RESUME] = AT_EDGES_GIVEN
                    return EXACT
            stage = AT_EDGES_GIVEN
        if stage == AT_EDGES_GIVEN:
            # What the successors need from Python, asked for all at once before any is pushed.
            asked = 0
            for a in range(A):
                if not free[a] or edges[a] < 0:
                    continue
                ex = ends[m, a, 0] + x
                ey = ends[m, a, 1] + y
                hi = _flat_cell(ex, ey, fp, ip) * K + layer_of[next_m[m, a]]
                if h_of[hi] == UNKNOWN:
                    h_ask[asked] = hi
                    asked += 1
                if literal:
                    if not ip[I_FLAT]:
                        t_end[a] = fp[F_DEFAULT]
                    else:
                        ci = _clear_index(ex, ey, fp, ip)
                        t_end[a] = flat_costs[ci] if ci >= 0 else math.nan
                        if t_end[a] != t_end[a] and ip[I_COST]:
                            t_end[a] = cost_at_point(ex, ey, t_default, region_cost, region_box, region_rings, ring_vertices,
                                                   vx, vy, bucket, bucket_start, bucket_regions, grids32, grids64,
                                                   geometry32, geometry64, min_cost32, min_cost64)
                        if t_end[a] != t_end[a]:
                            ctx[NEED_T] = 1
            if asked or ctx[NEED_T]:
                ctx[NEED_H] = asked
                ctx[RESUME] = AT_SUCCESSORS
                return EXACT
            stage = AT_SUCCESSORS
        # AT_SUCCESSORS: push every successor that reaches its cell more cheaply than before.
        g_here = costs[sid]
        a_here = acts[sid]
        dir_here = dir_of[a_here + 1]
        rank_here = ctx[RANK]
        for a in range(A):
            if not free[a] or edges[a] < 0:
                continue
            ex = ends[m, a, 0] + x
            ey = ends[m, a, 1] + y
            mk = next_m[m, a]
            cell = _flat_cell(ex, ey, fp, ip)
            g = g_here + edges[a]
            if dir_here != 0 and dir_of[a + 1] != dir_here:
                g += ip[I_CUSP]
            rank = rank_here + length_int[a] if literal else g
            key = cell * KD + next_key[m, a]
            if rank >= best[key]:
                continue
            # Reached the other way round for at least a cusp less: that state can go on either way
            # for no more than this one, so this one can never do better.
            if ip[I_PRUNE] and best[key ^ 1] + ip[I_CUSP] <= rank:
                continue
            best[key] = rank
            h_next = h_of[cell * K + layer_of[mk]]
            if literal:
                t_here = t_end[a]
                scaled = INF if h_next >= INF or not t_here < math.inf else int(np.rint(t_here * h_next))
                f_next = rank + scaled
            else:
                f_next = g + h_next
            n = ctx[N_STATES]
            xs[n] = ex
            ys[n] = ey
            ms[n] = mk
            parents[n] = sid
            acts[n] = a
            costs[n] = g
            ctx[N_STATES] = n + 1
            ctx[GENERATED] += 1
            # Where the wavefront never arrived (h = inf) the state is still searched, after
            # every state it did reach and cheapest first, not deepest first.
            ctx[HEAP_N] = _push(hf, hr, hid, ctx[HEAP_N], f_next if f_next < INF else INF + rank, -rank, n)
        stage = AT_TOP
