"""The heuristic's graph written out for scipy.sparse.csgraph.dijkstra: the floor it is measured against.

The graph is the one :func:`terrain_planner.heuristics.wavefront` searches (same cell costs,
moves, blocked moves and goal seeds), built with vectorised numpy, edges reversed so that one
multi-source run from the goal gives every node's cost to go.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from terrain_planner.heuristics import cell_costs, move_edges, neighbourhood_moves
from terrain_planner.space import CellGrid, GoalRegion
from terrain_planner.vehicle import Lattice
from terrain_planner.world import World


def scipy_heuristic(world: World, lattice: Lattice, goal: GoalRegion, name: str = "dubins") -> dict:
    """Cost-to-go by scipy over the wavefront's graph.

    Returns
    -------
    dict
        ``values`` (ny, nx, K) [normalised m], ``build_s`` graph construction [s] and
        ``dijkstra_s`` the single dijkstra call [s].
    """
    started = time.perf_counter()
    grid = CellGrid.for_world(world, lattice)
    t = cell_costs(world, grid)
    rows, cols = goal.seed_ranges(grid)
    t[rows, cols] = np.where(np.isinf(t[rows, cols]), 1.0, t[rows, cols])
    moves = neighbourhood_moves(name, grid, lattice)
    edge_ok, edge_index = move_edges(world, grid, moves)
    from_heading, di, dj = moves
    K, nx, ny = grid.n_headings, grid.nx, grid.ny
    iy, ix, k = (a.ravel() for a in np.meshgrid(np.arange(ny), np.arange(nx), np.arange(K), indexing="ij"))
    t_flat = t.ravel()
    src, dst, weight = [], [], []
    for m in range(from_heading.shape[0]):
        ux, uy = ix - di[m, k], iy - dj[m, k]
        ok = (ux >= 0) & (ux < nx) & (uy >= 0) & (uy < ny)
        sel = np.flatnonzero(ok)
        ucell = uy[sel] * nx + ux[sel]
        w = lattice.step * 0.5 * (t_flat[ucell] + t_flat[iy[sel] * nx + ix[sel]])
        keep = edge_ok[edge_index[m, k[sel]], ucell] & np.isfinite(w)
        sel, ucell, w = sel[keep], ucell[keep], w[keep]
        src.append((iy[sel] * nx + ix[sel]) * K + k[sel])  # from the goal side
        dst.append(ucell * K + from_heading[m, k[sel]])
        weight.append(w)
    src, dst, weight = np.concatenate(src), np.concatenate(dst), np.concatenate(weight)
    # Two moves may join the same pair of nodes: keep the cheaper (coo would add them).
    order = np.lexsort((weight, dst, src))
    src, dst, weight = src[order], dst[order], weight[order]
    first = np.ones(len(src), dtype=bool)
    first[1:] = (src[1:] != src[:-1]) | (dst[1:] != dst[:-1])
    graph = coo_matrix((weight[first], (src[first], dst[first])), shape=(grid.size, grid.size)).tocsr()
    layers = goal.heading_layers(grid)
    gy, gx, gk = np.meshgrid(np.arange(rows.start, rows.stop), np.arange(cols.start, cols.stop), layers,
                             indexing="ij")
    seeds = ((gy * nx + gx) * K + gk).ravel()
    built = time.perf_counter()
    values = dijkstra(graph, directed=True, indices=seeds, min_only=True)
    done = time.perf_counter()
    return {"values": values.reshape(ny, nx, K), "build_s": built - started, "dijkstra_s": done - built,
            "edges": int(first.sum())}
