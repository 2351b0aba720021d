"""The compiled wavefront (kernels/wavefront.py behind heuristics.wavefront) against scipy's Dijkstra on
the same graph: equal values, bit for bit, +inf included; and its budget check."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from terrain_planner.errors import InvalidInput
from terrain_planner.heuristics import neighbourhood_moves, wavefront
from terrain_planner.kernels import wavefront as kw
from terrain_planner.space import CellGrid
from terrain_planner.vehicle import Lattice, VehicleParams


def displacement_index(moves):
    """(M, K) row of each move's displacement in an edge table, numbered as move_edges numbers them."""
    _, di, dj = moves
    _, index = np.unique(np.stack([di.ravel(), dj.ravel()], axis=1), axis=0, return_inverse=True)
    return index.reshape(di.shape)


def scipy_wavefront(grid, t, goal_nodes, moves, step, edges=None, factors=None):
    """The wavefront's graph written out edge by edge, each weight by the wavefront's float expression,
    and one scipy Dijkstra from the goal nodes."""
    from_heading, di, dj = moves
    M, K = from_heading.shape
    factor = np.ones(M) if factors is None else np.asarray(factors, dtype=float)
    iy, ix, k = (a.ravel() for a in np.meshgrid(np.arange(grid.ny), np.arange(grid.nx), np.arange(K),
                                                 indexing="ij"))
    t_flat = t.ravel()
    src, dst, weight = [], [], []
    for m in range(M):
        ux, uy = ix - di[m, k], iy - dj[m, k]
        sel = np.flatnonzero((ux >= 0) & (ux < grid.nx) & (uy >= 0) & (uy < grid.ny))
        ucell = uy[sel] * grid.nx + ux[sel]
        w = step * factor[m] * 0.5 * (t_flat[ucell] + t_flat[iy[sel] * grid.nx + ix[sel]])
        keep = np.isfinite(w)
        if edges is not None:
            keep &= edges[0][edges[1][m, k[sel]], ucell]
        sel, ucell, w = sel[keep], ucell[keep], w[keep]
        src.append((iy[sel] * grid.nx + ix[sel]) * K + k[sel])  # from the goal side
        dst.append(ucell * K + from_heading[m, k[sel]])
        weight.append(w)
    src, dst, weight = np.concatenate(src), np.concatenate(dst), np.concatenate(weight)
    # Two moves may join the same pair of nodes: keep the cheaper (coo would add them).
    order = np.lexsort((weight, dst, src))
    src, dst, weight = src[order], dst[order], weight[order]
    first = np.ones(len(src), dtype=bool)
    first[1:] = (src[1:] != src[:-1]) | (dst[1:] != dst[:-1])
    graph = coo_matrix((weight[first], (src[first], dst[first])), shape=(grid.size, grid.size)).tocsr()
    return dijkstra(graph, directed=True, indices=np.unique(goal_nodes), min_only=True).reshape(grid.ny, grid.nx, K)


def random_case(seed):
    """A random grid, terrain (a wide range of costs in some cases), walls, goal, moves, edge table and factors."""
    rng = np.random.default_rng(seed)
    name = ("dubins", "reeds_shepp", "manhattan", "random")[seed % 4]
    level = int(rng.integers(1, 5))  # 4, 8, 12 or 16 headings
    lattice = Lattice(VehicleParams(), level)
    nx, ny = (int(n) for n in rng.integers(3, 26, 2))
    K = 1 if name == "manhattan" else lattice.n_headings
    grid = CellGrid((0.0, 0.0), lattice.dx * float(rng.uniform(0.5, 2.0)), nx, ny, K)
    high = (1.5, 5.0, 100.0, 1000.0)[seed % 3 if seed % 5 else 3]
    t = rng.uniform(1.0, high, (ny, nx))
    if seed % 2:
        t[rng.random((ny, nx)) < 0.15] = np.inf  # blocked cells
    if name == "random":  # any moves, not only a car's: up to 3 cells, to any heading
        M = int(rng.integers(1, 7))
        moves = (rng.integers(0, K, (M, K)), rng.integers(-3, 4, (M, K)), rng.integers(-3, 4, (M, K)))
    else:
        moves = tuple(neighbourhood_moves(name, grid, lattice))
    M = moves[0].shape[0]
    factors = None if seed % 3 == 0 else rng.uniform(1.0, 3.0, M)
    edges = None
    if seed % 4 != 1:
        index = displacement_index(moves)
        edges = (rng.random((index.max() + 1, nx * ny)) < 0.8, index)  # thin walls across some moves
    cells = rng.integers(0, nx * ny, int(rng.integers(1, 4)))
    t.flat[cells] = 1.0  # goal cells are open (build_heuristic opens them)
    goal_nodes = (cells[:, None] * K + np.arange(K)[None, :]).ravel()[:: int(rng.integers(1, 3))]
    return grid, t, goal_nodes, moves, lattice.step, edges, factors


@pytest.mark.parametrize("seed", range(48))
def test_the_wavefront_equals_scipy_dijkstra_bit_for_bit(seed):
    grid, t, goal_nodes, moves, step, edges, factors = random_case(seed)
    ours = wavefront(grid, t, goal_nodes, moves, step, None, edges, factors)
    expected = scipy_wavefront(grid, t, goal_nodes, moves, step, edges, factors)
    assert np.array_equal(ours, expected)
    assert np.isfinite(ours).sum() > len(np.unique(goal_nodes))  # the wavefront went somewhere


@pytest.mark.parametrize("seed", [2, 7, 13, 22])
def test_a_window_of_one_bucket_and_a_pool_of_one_entry_give_the_same_values(seed, monkeypatch):
    """The queue's overflow list (every move lands past a one-bucket window) and its pool's growth
    (from one entry) decide nothing: the values stay those of scipy."""
    grid, t, goal_nodes, moves, step, edges, factors = random_case(seed)
    monkeypatch.setattr(kw, "MIN_WINDOW", 1)
    monkeypatch.setattr(kw, "MAX_WINDOW", 1)
    monkeypatch.setattr(kw, "MIN_POOL", 1)
    ours = wavefront(grid, t, goal_nodes, moves, step, None, edges, factors)
    assert np.array_equal(ours, scipy_wavefront(grid, t, goal_nodes, moves, step, edges, factors))


def test_no_edge_table_is_every_move_free():
    grid, t, goal_nodes, moves, step, _, factors = random_case(4)
    index = displacement_index(moves)
    all_free = (np.ones((index.max() + 1, grid.nx * grid.ny), dtype=bool), index)
    assert np.array_equal(wavefront(grid, t, goal_nodes, moves, step, None, None, factors),
                          wavefront(grid, t, goal_nodes, moves, step, None, all_free, factors))


def test_a_check_that_raises_stops_the_wavefront(monkeypatch):
    class Stop(Exception):
        pass

    calls = []

    def check():
        calls.append(1)
        if len(calls) == 2:
            raise Stop

    grid, t, goal_nodes, moves, step, edges, factors = random_case(8)
    monkeypatch.setattr(kw, "CHECK_EVERY_NODES", 5)  # the kernel hands back every 5 nodes
    with pytest.raises(Stop):
        wavefront(grid, t, goal_nodes, moves, step, check, edges, factors)
    assert len(calls) == 2  # once before the search, once from the kernel's first hand-back


def test_the_kernel_hands_back_for_the_check_as_it_goes(monkeypatch):
    grid, t, goal_nodes, moves, step, edges, factors = random_case(8)
    monkeypatch.setattr(kw, "CHECK_EVERY_NODES", 5)
    calls = []
    values = wavefront(grid, t, goal_nodes, moves, step, lambda: calls.append(1), edges, factors)
    expanded = np.isfinite(values).sum()
    assert len(calls) >= 1 + expanded // 5 - 1  # before, then about every 5 of the nodes it expanded


def test_bad_factors_and_goal_nodes_are_refused():
    grid, t, goal_nodes, moves, step, edges, _ = random_case(0)
    with pytest.raises(InvalidInput, match="factors"):
        wavefront(grid, t, goal_nodes, moves, step, None, edges, np.full(moves[0].shape[0], 0.5))
    with pytest.raises(InvalidInput, match="goal nodes"):
        wavefront(grid, t, np.array([grid.size]), moves, step, None, edges)
    with pytest.raises(InvalidInput, match="goal nodes"):
        wavefront(grid, t, np.array([-1]), moves, step, None, edges)
    with pytest.raises(InvalidInput, match="cell costs"):
        wavefront(grid, t[:-1], goal_nodes, moves, step, None, edges)
    with pytest.raises(InvalidInput, match="edges"):
        wavefront(grid, t, goal_nodes, moves, step, None, (edges[0][:, :-1], edges[1]))
