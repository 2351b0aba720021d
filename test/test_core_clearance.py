"""The coarse maps that let the search skip exact checks must never skip a needed one.

A state in a cell that ``World.clear_map(reach)`` calls clear must have every action of
length ``reach`` free; one in a cell ``TerrainModel.flat_map`` gives a cost must see only
that cost along them.  Checked against the exact tests on random worlds, with
occupancy grids and cost grids of awkward resolutions and origins.
"""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from core_helpers import box, region
from terrain_planner.grids import GridGeometry
from terrain_planner.terrain import CostGrid, TerrainModel
from terrain_planner.vehicle import Lattice, VehicleParams
from terrain_planner.world import OccupancyGrid, World


@st.composite
def worlds(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    obstacles = [box(x, y, x + w, y + h) for x, y, w, h in
                 zip(rng.uniform(0, 11, 3), rng.uniform(0, 9, 3), rng.uniform(0.05, 1.5, 3), rng.uniform(0.05, 1.5, 3))]
    res = draw(st.sampled_from([0.03, 0.05, 0.1, 0.173]))
    origin = (draw(st.floats(-0.5, 0.5)), draw(st.floats(-0.5, 0.5)))
    w, h = int(11 / res), int(9 / res)
    occ = np.zeros((h, w), dtype=np.int8)
    for _ in range(4):  # thin walls, one cell wide
        r, c = rng.integers(0, h), rng.integers(0, w)
        occ[r, c:c + rng.integers(1, 40)] = 100
    regions = [region(float(rng.uniform(1.5, 4)), x, y, x + 1.0, y + 0.7)
               for x, y in zip(rng.uniform(0, 11, 3), rng.uniform(0, 9, 3))]
    # A cost grid finer or coarser than the coarse maps' cells, with costly and impassable cells.
    grid_res = draw(st.sampled_from([0.21, 1.0]))
    gw, gh = int(10 / grid_res), int(8 / grid_res)
    grid_costs = np.ones((gh, gw))
    grid_costs[rng.integers(0, gh, 6), rng.integers(0, gw, 6)] = 3.0
    grid_costs[rng.integers(0, gh, 3), rng.integers(0, gw, 3)] = np.inf
    cost_grid = CostGrid(grid_costs, GridGeometry(gw, gh, grid_res, (1.3, 0.7)))
    terrain = TerrainModel(regions, cost_grid if draw(st.booleans()) else None)
    world = World((0, 0, 12, 10), obstacles, OccupancyGrid(occ, GridGeometry(w, h, res, origin)),
                  allow_unknown=draw(st.booleans()), terrain=terrain)
    return world, draw(st.integers(1, 4))


@seed(20261213)
@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(worlds())
def test_clear_cells_need_no_exact_check(case):
    world, level = case
    lattice = Lattice(VehicleParams(), level, sample_spacing=0.02)
    clear = world.clear_map(lattice.step)
    flat = world.terrain.flat_map(world.bounds, lattice.step)
    rng = np.random.default_rng(level)
    xs, ys = rng.uniform(-0.2, 12.2, 4000), rng.uniform(-0.2, 10.2, 4000)
    rel = lattice.primitives[:, :, :, :2]
    n_clear = n_uniform = 0
    for x, y in zip(xs, ys):
        k = int(rng.integers(lattice.n_headings))
        pts = rel[k] + (x, y)
        if clear.is_clear(x, y):
            n_clear += 1
            assert not world.blocked_polylines(pts).any(), (x, y, k)
        c = flat.cost(x, y)
        if not np.isnan(c):
            n_uniform += 1
            t = world.terrain.cost_at(pts[..., 0], pts[..., 1])
            assert np.all(t == c), (x, y, k, c)
    assert n_clear > 50  # the clearance map does clear much of the free space


def test_clear_map_is_empty_where_everything_is_near_an_obstacle():
    world = World((0, 0, 3, 3), [box(1.2, 1.2, 1.8, 1.8)])
    clear = world.clear_map(0.9)
    assert not any(clear.is_clear(x, y) for x in np.linspace(0, 3, 31) for y in np.linspace(0, 3, 31))


def test_clear_map_clears_open_ground_far_from_edges():
    world = World((0, 0, 20, 20))
    clear = world.clear_map(0.9)
    assert clear.is_clear(10.0, 10.0)
    assert not clear.is_clear(0.5, 10.0)   # an action could leave the world
    assert not clear.is_clear(10.0, 19.5)
    assert not clear.is_clear(-1.0, 10.0)  # outside


@pytest.mark.parametrize("cost", [2.0, 0.5])
def test_flat_map_knows_the_cost_inside_and_outside_regions(cost):
    terrain = TerrainModel([region(cost, 8, 8, 14, 14)])
    flat = terrain.flat_map((0, 0, 20, 20), 0.9)
    assert flat.cost(3.0, 3.0) == terrain.default_cost
    assert flat.cost(11.0, 11.0) == pytest.approx(cost / min(cost, 1.0))   # well inside the region
    assert np.isnan(flat.cost(8.2, 11.0)) and np.isnan(flat.cost(7.5, 11.0))  # near its edge


@seed(20261214)
@settings(max_examples=20, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(worlds())
def test_cost_near_equals_cost_at(case):
    world, level = case
    reach = Lattice(VehicleParams(), level).step
    rng = np.random.default_rng(level)
    for x, y in rng.uniform(0, 12, (200, 2)):
        px, py = x + rng.uniform(-reach, reach, 30), y + rng.uniform(-reach, reach, 30)
        assert np.array_equal(world.terrain.cost_near(px, py, x, y, reach), world.terrain.cost_at(px, py))


def test_states_on_cell_edges_still_get_their_sweep_checked():
    # Coarse cells of exactly reach / 8 share their edges with the occupancy cells, and a state a
    # rounding error from such an edge once skipped the sweep of an action ending in an obstacle.
    import math

    from terrain_planner.errors import NoPathFound
    from terrain_planner.heuristics import build_heuristic
    from terrain_planner.space import GoalRegion
    from terrain_planner.search import Budget, astar

    lattice = Lattice(VehicleParams(), 1)
    res = lattice.step / 8
    end_dx = float(lattice.primitives[0, 1, -1, 0])  # the straight action from heading 0
    n = int(12 / res)
    tried = 0
    for k in range(10, 80):
        for x in (k * res, float(np.nextafter(k * res, 0)), float(np.nextafter(k * res, 99))):
            occ = np.zeros((n, n), dtype=np.int8)
            j = math.floor((x + end_dx) / res)
            occ[n // 2, j] = 100                     # the cell the straight action ends in
            world = World((0, 0, n * res, n * res), occupancy=OccupancyGrid(occ, GridGeometry(n, n, res)))
            y = (n // 2 + 0.5) * res
            goal = GoalRegion(x + end_dx, y, 1e-6)   # reachable only by driving into the obstacle
            h = build_heuristic("none", world, lattice, goal)
            with pytest.raises(NoPathFound):
                astar(world, lattice, goal, h, (x, y, 0.0), Budget(5.0, 100_000))
            tried += 1
    assert tried == 210
