"""Wavefront heuristics on small hand-checked grids, and against scipy's Dijkstra."""

import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from core_helpers import box, region, world_with
from terrain_planner.heuristics import build_heuristic, cell_costs, move_edges, neighbourhood_moves
from terrain_planner.space import CellGrid, GoalRegion
from terrain_planner.vehicle import Lattice, VehicleParams

LATTICE = Lattice(VehicleParams(), 1)
S = LATTICE.step
E, N, W, SOUTH = 0, 1, 2, 3


def open_world(cells=7):
    return world_with(bounds=(0, 0, cells * S, cells * S))


def goal_at(ix, iy, half=None):
    return GoalRegion((ix + 0.5) * S, (iy + 0.5) * S, S / 2 if half is None else half)


def test_manhattan_counts_four_connected_steps_for_every_heading():
    h = build_heuristic("manhattan", open_world(), LATTICE, goal_at(3, 3))
    for (ix, iy) in [(0, 0), (3, 3), (6, 2), (1, 5)]:
        assert h.values[iy, ix] == pytest.approx(np.full(4, S * (abs(ix - 3) + abs(iy - 3))))


def test_dubins_follows_the_cars_moves():
    h = build_heuristic("dubins", open_world(), LATTICE, goal_at(3, 3))
    v = h.values
    assert v[3, 3, :] == pytest.approx(np.zeros(4))
    assert v[3, 2, E] == pytest.approx(S)       # straight ahead into the goal
    assert v[2, 3, N] == pytest.approx(S)       # straight up into the goal
    assert v[2, 2, E] == pytest.approx(S)       # a left quarter turn ends one cell up-right
    assert v[4, 2, E] == pytest.approx(S)       # a right quarter turn ends one cell down-right
    assert v[3, 1, E] == pytest.approx(2 * S)
    # Facing away from the goal costs a turn-around: more than driving past it.
    assert v[3, 4, E] > 2 * S
    assert v[3, 4, W] == pytest.approx(S)


def test_reeds_shepp_may_reverse_and_never_exceeds_dubins():
    world = open_world()
    rs = build_heuristic("reeds_shepp", world, LATTICE, goal_at(3, 3)).values
    db = build_heuristic("dubins", world, LATTICE, goal_at(3, 3)).values
    assert rs[3, 4, E] == pytest.approx(S)      # back up one cell
    assert np.all(rs <= db + 1e-9)


def test_chebyshev_is_steps_ignoring_everything():
    world = world_with(bounds=(0, 0, 7 * S, 7 * S), obstacles=[box(2 * S, 0, 2.5 * S, 6 * S)])
    h = build_heuristic("chebyshev", world, LATTICE, goal_at(3, 3, half=0.4 * S)).values
    assert h[0, 0, 0] == pytest.approx(3 * S)
    assert h[6, 3, 2] == pytest.approx(3 * S)


def test_obstacles_and_terrain_shape_the_wavefront():
    # A wall between start column and goal column, open at the top; and a costly cell.
    world = world_with(bounds=(0, 0, 7 * S, 7 * S), obstacles=[box(2 * S, 0, 3 * S, 5 * S)])
    h = build_heuristic("manhattan", world, LATTICE, goal_at(4, 0)).values[..., 0]
    assert np.isinf(h[0, 2])                               # inside the wall
    assert h[0, 1] == pytest.approx(S * (5 + 3 + 5))       # up, over, down
    costly = world_with(bounds=(0, 0, 7 * S, 7 * S), regions=[region(3.0, 2 * S, 0, 3 * S, 7 * S)])
    hc = build_heuristic("manhattan", costly, LATTICE, goal_at(4, 0)).values[..., 0]
    # Crossing the t=3 column: entering and leaving it cost (1+3)/2 steps each.
    assert hc[0, 1] == pytest.approx(S * (2 + 2 + 1))


@pytest.mark.parametrize("name", ["manhattan", "dubins", "reeds_shepp"])
def test_a_wall_thinner_than_a_cell_still_blocks_the_wavefront(name):
    # A 0.1 m wall at x = 4.65 (between cell centres) with a gap at the top; cells are 0.9 m,
    # so no cell is blocked.
    lattice = Lattice(VehicleParams(), 1)
    wall = [box(4.6, 0.0, 4.7, 7.0)]
    goal = GoalRegion(7.0, 1.0, lattice.dx / 2)
    walled = build_heuristic(name, world_with(bounds=(0, 0, 9, 9), obstacles=wall), lattice, goal)
    open_ = build_heuristic(name, world_with(bounds=(0, 0, 9, 9)), lattice, goal)
    assert np.isfinite(cell_costs(world_with(bounds=(0, 0, 9, 9), obstacles=wall), walled.grid)[:7, 4:6]).all()
    here = (1.0, 1.0, 0.0)      # straight across the wall from the goal
    assert walled.at(*here) >= open_.at(*here) + 6.0   # round by the gap at y = 7 m
    # Through a gap 0.6 m wide (narrower than a cell) the wavefront still passes.
    slit = [box(4.6, 0.0, 4.7, 3.0), box(4.6, 3.6, 4.7, 9.0)]
    slitted = build_heuristic(name, world_with(bounds=(0, 0, 9, 9), obstacles=slit), lattice, goal)
    assert np.isfinite(slitted.at(*here)) and slitted.at(*here) < walled.at(*here)


@pytest.mark.parametrize("name", ["manhattan", "dubins", "reeds_shepp"])
def test_bucket_wavefront_equals_scipy_dijkstra(name):
    rng = np.random.default_rng(7)
    lattice = Lattice(VehicleParams(), 2)
    regions = [region(float(rng.uniform(1.5, 5)), *xy, *(xy + rng.uniform(0.5, 2, 2)))
               for xy in rng.uniform(0, 6, (6, 2))]
    obstacles = [box(*xy, *(xy + rng.uniform(0.3, 1.0, 2))) for xy in rng.uniform(0, 7, (5, 2))]
    world = world_with(bounds=(0, 0, 8, 6), obstacles=obstacles, regions=regions)
    goal = GoalRegion(7.0, 5.0, lattice.dx / 2)
    h = build_heuristic(name, world, lattice, goal)
    grid = h.grid if name != "manhattan" else CellGrid(h.grid.origin, h.grid.dx, h.grid.nx, h.grid.ny, 1)
    # The same graph, written out edge by edge, for scipy.
    t = cell_costs(world, grid)
    rows, cols = goal.seed_ranges(grid)
    goal_t = t[rows, cols]
    t[rows, cols] = np.where(np.isinf(goal_t), 1.0, goal_t)
    from_heading, di, dj = moves = neighbourhood_moves(name, grid, lattice)
    edge_ok, edge_index = move_edges(world, grid, moves)
    K = grid.n_headings
    src, dst, wgt = [], [], []
    for iy in range(grid.ny):
        for ix in range(grid.nx):
            for k in range(K):
                for m in range(from_heading.shape[0]):
                    ux, uy = ix - di[m, k], iy - dj[m, k]
                    if 0 <= ux < grid.nx and 0 <= uy < grid.ny and \
                            edge_ok[edge_index[m, k], uy * grid.nx + ux]:
                        w = lattice.step * 0.5 * (t[uy, ux] + t[iy, ix])
                        if np.isfinite(w):
                            # Edge from the goal side, so one run gives cost-to-go.
                            src.append((iy * grid.nx + ix) * K + k)
                            dst.append((uy * grid.nx + ux) * K + from_heading[m, k])
                            wgt.append(w)
    graph = coo_matrix((wgt, (src, dst)), shape=(grid.size, grid.size)).tocsr()
    gy, gx, gk = np.meshgrid(np.arange(rows.start, rows.stop), np.arange(cols.start, cols.stop),
                             np.arange(K), indexing="ij")
    seeds = ((gy * grid.nx + gx) * K + gk).ravel()
    expected = dijkstra(graph, directed=True, indices=seeds, min_only=True).reshape(grid.ny, grid.nx, K)
    ours = h.values if name != "manhattan" else h.values[..., :1]
    finite = np.isfinite(expected)
    assert np.array_equal(finite, np.isfinite(ours))
    assert ours[finite] == pytest.approx(expected[finite], rel=1e-9)


def test_goal_heading_restricts_the_seed_layers():
    goal = GoalRegion(3.5 * S, 3.5 * S, S / 2, heading=math.pi / 2, heading_tolerance=0.1)
    h = build_heuristic("dubins", open_world(), LATTICE, goal).values
    assert h[3, 3, N] == 0.0
    assert h[3, 3, E] > 0.0


@pytest.mark.parametrize("name", ["manhattan", "dubins", "reeds_shepp"])
def test_a_goal_in_the_last_column_is_reachable_by_the_wavefront(name):
    # 10 m at 0.9 m cells: the 12th column's centre lies past the edge (x = 10.33); moves into it
    # must not count as leaving the world.
    lattice = Lattice(VehicleParams(), 1)
    world = world_with(bounds=(0, 0, 10, 10))
    h = build_heuristic(name, world, lattice, GoalRegion(9.95, 5.0, lattice.dx / 2))
    assert h.grid.centres()[0][-1] > 10.0
    assert np.isfinite(h.at(2.0, 5.0, 0.0))


def test_the_search_cell_lookup_is_the_grid_rule():
    """The search's fast (x, y) -> cell function floors as grids.cell_index does, and clips as cell_of."""
    from terrain_planner.space import CellGrid

    grid = CellGrid((-1.3, 2.1), 0.4487989505128276, 23, 17, 8)
    flat = grid.flat_cell_function()
    rng = np.random.default_rng(5)
    xs = np.concatenate([rng.uniform(-3, 12, 2000), -1.3 + np.arange(24) * grid.dx])
    ys = np.concatenate([rng.uniform(0, 11, 2000), 2.1 + np.arange(24) * grid.dx * 0.7])
    ix, iy = grid.cell_of(xs, ys)
    assert [flat(float(x), float(y)) for x, y in zip(xs, ys)] == (iy * grid.nx + ix).tolist()


class AskedOnly:
    """A heuristic that is not a grid (``as_grid`` None): the search must ask it; ``rule`` gives
    the value of one state."""

    def __init__(self, name, rule, build_time=0.0):
        self.name, self.rule, self.build_time, self.asked = name, rule, build_time, 0

    def value(self, x, y, theta):
        self.asked += 1
        return self.rule(x, y, theta)

    def at(self, x, y, theta):
        return np.vectorize(self.value, otypes=[float])(x, y, theta)

    def as_grid(self):
        return None


def test_a_heuristic_that_is_not_a_grid_plugs_in_and_plans():
    """The max of the dubins wavefront and the obstacle-free Dubins distance to the goal, asked
    state by state, guides the search to a valid path; the wavefront itself behind the same
    interface plans exactly as the grid does (the search asks it at the cells it indexes)."""
    from core_helpers import assert_valid
    from terrain_planner.heuristics import CostToGo
    from terrain_planner.planner import Planner
    from terrain_planner.settings import PlannerSettings

    world = world_with(bounds=(0, 0, 14, 10), obstacles=[box(5, 0, 6, 6.5), box(9, 3.5, 10, 10)],
                       regions=[region(4.0, 1, 7, 5, 10)])
    start, goal = (1.5, 1.5, 0.0), (12.5, 8.5)
    settings = PlannerSettings()
    built = []

    def max_of_wave_and_dubins(world, lattice, region, check):
        wave = Planner(settings).wavefront(world, lattice, region, check)
        motion = lattice.motion

        def rule(x, y, theta):
            return max(wave.value(x, y, theta), motion.lower_bound((x, y, theta), (region.x, region.y)))
        built.append(AskedOnly("max(dubins, Dubins distance)", rule, wave.build_time))
        return built[-1]

    result = Planner(settings, heuristics=max_of_wave_and_dubins).plan(world, start, goal)
    assert isinstance(built[0], CostToGo) and built[0].asked > 0
    assert_valid(result, world, start, goal, settings)
    baseline = Planner(settings).plan(world, start, goal)
    assert result.length < 1.1 * baseline.length  # guided as well as by the wavefront alone

    def wave_asked(world, lattice, region, check):
        wave = Planner(settings).wavefront(world, lattice, region, check)
        return AskedOnly("dubins, asked", wave.value, wave.build_time)

    same = Planner(settings, heuristics=wave_asked).plan(world, start, goal)
    assert (same.explored_states, same.generated_states) == (baseline.explored_states, baseline.generated_states)
    assert same.cost == baseline.cost and np.array_equal(same.path, baseline.path)
