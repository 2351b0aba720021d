"""Cost-to-goal heuristics: wavefronts over the (x, y, theta) grid (paper III-B).

The grid has cells of dx by dx and 4 i headings.  Each cell carries the terrain
cost t at its centre (+inf when the centre is in an obstacle).  A wavefront
grows from the goal cells through one of the paper's neighbourhoods (fig. 2):

``manhattan``
    Four neighbours in the plane, heading kept (so every heading layer is the
    same 2-D wavefront).
``dubins``
    The three actions of the car, each rounded to the neighbouring cell it
    ends in, with the heading it ends with (forward only).
``reeds_shepp``
    The Dubins moves plus the same moves driven backwards.

Each move costs step * (t_from + t_to) / 2.  These neighbourhoods approximate
the car and are not lower bounds in general.  ``chebyshev`` is: it counts the
fewest actions that could reach a goal cell ignoring obstacles and terrain (one
action moves at most one cell along each axis, and costs at least one step),
so it is admissible and consistent on the lattice.  ``none`` is zero
everywhere (the Dijkstra baseline).

The wavefront is Dijkstra's algorithm run as a bucket queue (Dial's), compiled
(:mod:`.kernels.wavefront`): every move costs at least one step (costs are
normalised to >= 1), so with buckets just under one step wide every node in the
lowest bucket is final.  The kernel looks each move's bounds and wall test up
itself, keeps only the queue's frontier beside the distances, and returns to
Python every few milliseconds for the budget's check.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol, runtime_checkable

import numpy as np

from .errors import InvalidInput
from .kernels import wavefront as kw
from .space import CellGrid, GoalRegion
from .vehicle import ACTIONS, Lattice, arc_points
from .world import World

HEURISTICS = ("manhattan", "dubins", "reeds_shepp", "chebyshev", "none")
#: The car-like neighbourhoods (paper fig. 2): the directions each of the three full-lock actions is
#: driven in, forward (+1) and backward (-1).
NEIGHBOURHOODS = {"dubins": (1,), "reeds_shepp": (1, -1)}


@runtime_checkable
class CostToGo(Protocol):
    """What the search asks of a heuristic: the estimated cost from a state to the goal.

    :class:`Heuristic` (a wavefront's grid) is one; anything with these members plugs in
    (:class:`.planner.Planner`'s ``heuristics``), e.g. the max of a wavefront and an
    obstacle-free steering distance.

    Attributes
    ----------
    name : str
    build_time : float
        Seconds spent building it [s].
    """

    name: str
    build_time: float

    def value(self, x: float, y: float, theta: float) -> float:
        """Estimated remaining cost of one state [normalised m] (+inf: the goal is out of reach)."""

    def at(self, x, y, theta) -> np.ndarray:
        """:meth:`value` of many states at once (arrays of one shape)."""

    def as_grid(self) -> tuple[CellGrid, np.ndarray] | None:
        """The heuristic as (grid, (ny, nx, n_headings) values) when it is one value per cell, for
        the search's inner loop to index; None when it must be asked state by state."""


@dataclass
class Heuristic:
    """Cost-to-goal values on a cell grid (a :class:`CostToGo`).

    Attributes
    ----------
    name : str
    grid : CellGrid
    values : numpy.ndarray
        (ny, nx, n_headings) estimated remaining cost [normalised m]; +inf
        where the wavefront never arrived.
    build_time : float
        Seconds spent building it [s].
    """

    name: str
    grid: CellGrid
    values: np.ndarray
    build_time: float = 0.0

    def at(self, x, y, theta):
        """Heuristic value of states (vectorised): the value of the cell and heading layer each is in."""
        ix, iy = self.grid.cell_of(x, y)
        return self.values[iy, ix, self.grid.heading_layer(theta)]

    def value(self, x: float, y: float, theta: float) -> float:
        """Heuristic value of one state [normalised m]."""
        return float(self.at(np.asarray(x), np.asarray(y), np.asarray(theta)))

    def as_grid(self) -> tuple[CellGrid, np.ndarray]:
        """The grid and its values: the search indexes them directly."""
        return self.grid, self.values


def cell_costs(world: World, grid: CellGrid, probes: int = 3, check=None) -> np.ndarray:
    """Terrain cost at each cell centre, +inf where the cell is blocked.

    A cell counts as blocked only when all ``probes`` x ``probes`` points
    spread over it are, so a passage narrower than a cell stays open to the
    wavefront (a car state may lie in the free part of a cell).  ``check``, a budget's check,
    stops the terrain's evaluation within a few milliseconds (:meth:`.terrain.TerrainModel.cost_on_grid`).

    Returns
    -------
    numpy.ndarray
        (ny, nx) normalised costs.
    """
    xs, ys = grid.centres()
    t = world.terrain.cost_on_grid(xs, ys, check)
    offsets = (np.arange(probes) + 0.5) / probes - 0.5
    # Each probe tests only the cells all probes so far found blocked (the points are tested one
    # by one, so the answers are those of testing every cell).
    row, col = np.divmod(np.arange(grid.ny * grid.nx), grid.nx)  # the cells still blocked
    for ox in offsets:
        px = xs + ox * grid.dx
        for oy in offsets:
            hit = world.blocked_points(px[col], (ys + oy * grid.dx)[row])
            row, col = row[hit], col[hit]
    t[row, col] = np.inf
    return t


def edge_free(world: World, grid: CellGrid, displacements: np.ndarray, check=None) -> np.ndarray:
    """Whether the straight line between cell centres is free, per displacement.

    Blocking cells alone lets a wall thinner than a cell vanish from the
    wavefront (no cell centre, or no whole cell, lies in it); blocking the
    moves that cross it keeps it.  Only cells near an obstacle are sampled.

    Parameters
    ----------
    world : World
    grid : CellGrid
    displacements : numpy.ndarray
        (D, 2) integer (column, row) displacements of the moves.
    check : callable, optional
        A planning budget's ``check``, called before each displacement's lines.

    Returns
    -------
    numpy.ndarray
        (D, ny * nx) bool, indexed by the cell the move starts from.  Cells
        with nothing within the longest move's reach are free without a test:
        every line from their centre lies within that reach.
    """
    D = len(displacements)
    free = np.ones((D, grid.ny * grid.nx), dtype=bool)
    if not D:
        return free
    lengths = np.hypot(displacements[:, 0], displacements[:, 1]) * grid.dx
    xs, ys = grid.centres()
    cx, cy = np.meshgrid(xs, ys)
    cx, cy = cx.ravel(), cy.ravel()
    clear = world.clear_map(float(lengths.max()))
    near = np.flatnonzero(~clear.clear_at(cx, cy))
    if not near.size:
        return free
    cx, cy = cx[near], cy[near]
    for d, (di, dj) in enumerate(displacements):
        if check is not None:
            check()
        normal = np.array([-dj, di]) * grid.dx / lengths[d]
        # Like a cell, a move stays open if any of three parallel lines from cell to cell is
        # free: a wall across the move blocks all three, a passage narrower than a cell keeps
        # one.  (A thin wall through a line of cell centres can still be stepped over in two
        # moves at a coarse level, each using the free part of that cell; finer levels see it.)
        shut = np.arange(near.size)  # the near cells whose lines so far are all blocked
        for offset in (0.0, -1 / 3, 1 / 3):
            ax = cx + offset * normal[0]
            ay = cy + offset * normal[1]
            # Lines are pulled inside the world: the last column's centre may lie past its edge,
            # and the bounds are the cells' business (cell_costs), not the moves'.
            x0, y0 = _inside(world, ax, ay)
            x1, y1 = _inside(world, ax + di * grid.dx, ay + dj * grid.dx)
            # Only the moves still shut are tested, with this offset's longest line among them:
            # blocked_segments samples all its lines as finely as its longest, so each answer is
            # the one the line would get among all the near cells' lines.
            test = np.append(shut, np.argmax(np.hypot(x1 - x0, y1 - y0)))
            shut = shut[world.blocked_segments(x0[test], y0[test], x1[test], y1[test])[:-1]]
            if not shut.size:
                break
        free[d, near[shut]] = False
    return free


def _inside(world: World, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points clipped into the world's bounds, just short of the far edges (where rasters end)."""
    xmin, ymin, xmax, ymax = world.bounds
    return (np.clip(xs, xmin, np.nextafter(xmax, -np.inf)), np.clip(ys, ymin, np.nextafter(ymax, -np.inf)))


def neighbourhood_moves(name: str, grid: CellGrid, lattice: Lattice, with_factors: bool = False):
    """Predecessor moves of a neighbourhood.

    Returns
    -------
    tuple of numpy.ndarray
        Three (M, K) int arrays, indexed [move, heading k of the node reached]:
        the heading of the node the move starts from, and its column and row
        displacement from start to end.  With ``with_factors``, a fourth:
        (M,) each move's cost factor: 1 forward, the lattice's motion model's
        :attr:`.vehicle.MotionModel.backward_factor` backward (its
        ``reverse_penalty`` when it reverses; 1 for a forward-only car, the
        paper's).
    """
    K = grid.n_headings
    k = np.arange(K)
    if name == "manhattan":
        shifts = [(1, 0), (-1, 0), (0, 1), (0, -1)]
        moves = (np.tile(k, (4, 1)),
                 np.array([[di] * K for di, _ in shifts]),
                 np.array([[dj] * K for _, dj in shifts]))
        return moves + (np.ones(4),) if with_factors else moves
    directions = NEIGHBOURHOODS[name]
    backward = lattice.motion.backward_factor
    rho = lattice.vehicle.min_turning_radius
    # Cell displacement of each action from each (absolute) heading layer.
    disp = np.zeros((K, len(ACTIONS), 2), dtype=np.int64)
    for layer in range(K):
        for a_index, action in enumerate(ACTIONS):
            end = arc_points(layer * lattice.dtheta, action, lattice.step, rho, 1)[-1]
            disp[layer, a_index] = np.rint(end[:2] / grid.dx)
    from_heading, di, dj, factors = [], [], [], []
    for a_index, action in enumerate(ACTIONS):
        for direction in directions:
            if direction > 0:
                start = (k - action) % K  # forward: start layer turns into layer k
                from_heading.append(start)
                di.append(disp[start, a_index, 0])
                dj.append(disp[start, a_index, 1])
                factors.append(1.0)
            else:  # the same action driven backwards
                from_heading.append((k + action) % K)
                di.append(-disp[k, a_index, 0])
                dj.append(-disp[k, a_index, 1])
                factors.append(backward)
    moves = (np.array(from_heading), np.array(di), np.array(dj))
    return moves + (np.array(factors),) if with_factors else moves


def move_edges(world: World, grid: CellGrid, moves, check=None):
    """The ``edges`` argument of :func:`wavefront` for a neighbourhood's moves (``check``: a budget's)."""
    _, di, dj = moves
    pairs = np.stack([di.ravel(), dj.ravel()], axis=1)
    displacements, index = np.unique(pairs, axis=0, return_inverse=True)
    return edge_free(world, grid, displacements, check), index.reshape(di.shape)


def wavefront(grid: CellGrid, t: np.ndarray, goal_nodes: np.ndarray, moves, step: float,
              check_budget: Callable[[], None] | None = None, edges=None, factors=None) -> np.ndarray:
    """Cost to reach any goal node from every node, by a bucketed Dijkstra.

    Parameters
    ----------
    grid : CellGrid
        Node layout; node id = (row * nx + col) * K + k.
    t : numpy.ndarray
        (ny, nx) cell costs >= 1, +inf where blocked.
    goal_nodes : numpy.ndarray
        Node ids at cost 0.
    moves : tuple of numpy.ndarray
        From :func:`neighbourhood_moves`.
    step : float
        Length of one move [m]; also the smallest move cost.
    check_budget : callable, optional
        Called before the search and every few milliseconds of it; raises to stop.
    edges : tuple of numpy.ndarray, optional
        ``(free, index)``: :func:`edge_free` of the moves' displacements and,
        (M, K), which displacement each move has; moves not free are skipped.
    factors : sequence of float, optional
        (M,) cost factor (>= 1) of each move, e.g. a reversing car's
        ``reverse_penalty`` on its backward moves; 1 when omitted.

    Returns
    -------
    numpy.ndarray
        (ny, nx, K) costs [normalised m], +inf where unreachable.

    Raises
    ------
    InvalidInput
        Factors that are not one number >= 1 per move, goal nodes outside the grid, cell costs
        or edges of another shape than the grid's, or a grid of more than 2**23 - 1 cells a side.
    """
    K, nx, ny = grid.n_headings, grid.nx, grid.ny
    from_heading, move_di, move_dj = (np.ascontiguousarray(a, dtype=np.int64) for a in moves)
    if not (from_heading.ndim == 2 and from_heading.shape[1] == K and move_di.shape == from_heading.shape
            and move_dj.shape == from_heading.shape):  # the kernel indexes them [move, heading]
        raise InvalidInput(f"wavefront moves must be three (M, {K}) arrays, got shapes {from_heading.shape}, "
                           f"{move_di.shape}, {move_dj.shape}")
    if from_heading.size and (from_heading.min() < 0 or from_heading.max() >= K):
        raise InvalidInput(f"wavefront moves' start headings must lie in [0, {K}), got "
                           f"{from_heading.min()} .. {from_heading.max()}")
    factor = np.ones(from_heading.shape[0]) if factors is None else np.asarray(factors, dtype=float)
    if factor.shape != (from_heading.shape[0],) or not (factor >= 1).all():
        raise InvalidInput(f"wavefront factors must be one number >= 1 per move, got {factors!r}")
    if not (nx <= kw.SIDE_MAX and ny <= kw.SIDE_MAX and K <= kw.K_MASK):  # the queue packs them in 64 bits
        raise InvalidInput(f"wavefront grid too large: {nx} x {ny} cells, {K} headings "
                           f"(at most {kw.SIDE_MAX} cells a side and {kw.K_MASK} headings)")
    seeds = np.unique(np.asarray(goal_nodes, dtype=np.int64))
    if seeds.size and (seeds[0] < 0 or seeds[-1] >= grid.size):
        raise InvalidInput(f"wavefront goal nodes must lie in [0, {grid.size}), got {seeds[0]} .. {seeds[-1]}")
    if np.shape(t) != (ny, nx):  # the kernel reads without bounds checks
        raise InvalidInput(f"wavefront cell costs must be ({ny}, {nx}) for this grid, got {np.shape(t)}")
    t_flat = np.ascontiguousarray(t, dtype=np.float64).ravel()
    # Which displacement each move has, as move_edges numbers them: the row of edges[0] it reads.
    pairs = np.stack([move_di.ravel(), move_dj.ravel()], axis=1)
    _, index = np.unique(pairs, axis=0, return_inverse=True)
    index = np.ascontiguousarray(index.reshape(move_di.shape), dtype=np.int64)
    if edges is not None:
        assert np.array_equal(edges[1], index), "edges were made for other moves"
        free = np.ascontiguousarray(edges[0], dtype=bool)
        if free.shape != (index.max(initial=-1) + 1, nx * ny):
            raise InvalidInput(f"wavefront edges must be ({index.max(initial=-1) + 1}, {nx * ny}): one row per "
                               f"displacement, one column per cell; got {free.shape}")
    else:
        free = np.zeros((0, 0), dtype=bool)
    dist = np.full(grid.size, np.inf)
    dist[seeds] = 0.0
    # Dial's bucket queue: every move costs >= step, so bucket b holds distances in
    # [b w, (b + 1) w) with w just under one step, and the lowest bucket is final.
    width = step * (1 - 1e-9)
    # The dearest finite move, step * factor * (t + t) / 2 at most, sizes the bucket window.
    longest = step * float(factor.max(initial=1.0)) * float(np.max(t_flat, where=np.isfinite(t_flat), initial=1.0))
    ctx, heads, place, link, queued = kw.new_queue(seeds, dist, nx, K, kw.window_length(longest, width),
                                                   max(kw.MIN_POOL, grid.size // 64), kw.CHECK_EVERY_NODES)
    if check_budget is not None:
        check_budget()
    while True:
        event = kw.run(ctx, heads, place, link, queued, dist, t_flat, nx, ny, K, from_heading, move_di, move_dj,
                       factor, free, index, edges is not None, float(step), width)
        if event == kw.DONE:
            return dist.reshape(ny, nx, K)
        if event == kw.GROW:
            place, link, queued = kw.grow(ctx, place, link, queued)
        elif check_budget is not None:
            check_budget()


def build_heuristic(name: str, world: World, lattice: Lattice, goal: GoalRegion,
                    check_budget: Callable[[], None] | None = None) -> Heuristic:
    """Build a cost-to-goal heuristic for one resolution level.

    Parameters
    ----------
    name : str
        One of :data:`HEURISTICS`.
    world : World
    lattice : Lattice
        The level's lattice (its dx, headings and step).
    goal : GoalRegion
    check_budget : callable, optional
        Called inside every long loop; raises to stop the build.

    Raises
    ------
    InvalidInput
        Unknown heuristic name.
    """
    import time

    if name not in HEURISTICS:
        raise InvalidInput(f"unknown heuristic {name!r}; choose one of {', '.join(HEURISTICS)}")
    started = time.perf_counter()
    grid = CellGrid.for_world(world, lattice)
    K = grid.n_headings
    rows, cols = goal.cell_ranges(grid)
    layers = goal.heading_layers(grid)
    if name == "none":
        values = np.zeros((grid.ny, grid.nx, K))
    elif name == "chebyshev":
        iy = np.arange(grid.ny)
        ix = np.arange(grid.nx)
        di = np.maximum(0, np.maximum(cols.start - ix, ix - (cols.stop - 1)))
        dj = np.maximum(0, np.maximum(rows.start - iy, iy - (rows.stop - 1)))
        hops = np.maximum(dj[:, None], di[None, :])
        values = np.repeat((lattice.step * hops)[:, :, None], K, axis=2).astype(float)
        if goal.heading is not None:
            # Turning to an allowed heading takes at least one action per layer.
            k = np.arange(K)
            gap = np.min(np.abs((k[:, None] - layers[None, :] + K // 2) % K - K // 2), axis=1)
            values = np.maximum(values, lattice.step * np.maximum(gap - 1, 0)[None, None, :])
    else:
        rows, cols = goal.seed_ranges(grid)
        t = cell_costs(world, grid, check=check_budget)
        # The goal cells are targets even where their centre is blocked.
        goal_t = t[rows, cols]
        t[rows, cols] = np.where(np.isinf(goal_t), 1.0, goal_t)
        if name == "manhattan":
            plane = CellGrid(grid.origin, grid.dx, grid.nx, grid.ny, 1)
            gy, gx = np.mgrid[rows, cols]
            goal_nodes = (gy * grid.nx + gx).ravel()
            moves = neighbourhood_moves(name, plane, lattice)
            dist = wavefront(plane, t, goal_nodes, moves, lattice.step, check_budget,
                             move_edges(world, plane, moves, check_budget))
            values = np.repeat(dist, K, axis=2)
        else:
            gy, gx, gk = np.meshgrid(np.arange(rows.start, rows.stop), np.arange(cols.start, cols.stop),
                                     layers, indexing="ij")
            goal_nodes = ((gy * grid.nx + gx) * K + gk).ravel()
            # A reversing car pays reverse_penalty per metre backwards: so do its heuristic's
            # backward moves (the paper's neighbourhood, for the forward-only lattice, does not).
            *moves, factors = neighbourhood_moves(name, grid, lattice, with_factors=True)
            moves = tuple(moves)
            values = wavefront(grid, t, goal_nodes, moves, lattice.step, check_budget,
                               move_edges(world, grid, moves, check_budget), factors)
    return Heuristic(name, grid, values, time.perf_counter() - started)
