"""The compiled kernels against the Python (numpy, shapely) rules they replaced or stand beside
(issue 19): each must give the same answer, bit for bit, or say it cannot (NaN) so that the
Python rule decides.  The search's own kernel is held to the recorded golden results
(test_core_golden.py)."""
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon, box

from terrain_planner.collision import EdgeCost
from terrain_planner.connections import ConnectionChecker
from terrain_planner.grids import CoarseMask, GridGeometry
from terrain_planner.kernels.geometry import (costs_at_points, mark_raster_cells, pack_rasters, pack_terrain,
                                              pairwise_sum, path_cost, polyline_blocked, sampled_segments_blocked)
from terrain_planner.steering import Dubins, ReedsShepp
from terrain_planner.terrain import CostGrid, TerrainModel, TerrainRegion
from terrain_planner.world import OccupancyGrid, World


def _terrain(rng, n=40, holes=True):
    regions = []
    for k in range(n):
        cx, cy = rng.uniform(1, 19, 2)
        angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
        radii = rng.uniform(0.5, 2.5, 7)
        poly = Polygon(np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)]))
        regions.append(TerrainRegion(poly, float(rng.uniform(1.2, 4.0)), f"r{k}"))
    if holes:
        regions.append(TerrainRegion(box(2, 2, 8, 8).difference(box(4, 4, 6, 6)), 5.0, "ring"))
    grid32 = CostGrid(rng.uniform(1.0, 3.0, (40, 50)).astype(np.float32), GridGeometry(50, 40, 0.2, (3.0, 5.0)))
    grid64 = CostGrid(rng.uniform(1.0, 3.0, (30, 30)), GridGeometry(30, 30, 0.25, (10.0, 1.0)))
    return TerrainModel(regions, [grid32, grid64], default_cost=1.5)


@pytest.mark.parametrize("n", list(range(1, 140)) + [255, 256, 257, 1000, 4097, 8192, 9000, 12345, 30001])
def test_pairwise_sum_is_numpys_sum(n):
    """Bit for bit, numpy 1's buffers of 8,192 values included (numpy 2 sums a long array whole)."""
    a = np.random.default_rng(n).uniform(0.0, 3.0, n)
    assert pairwise_sum(a, 0, n) == a.sum()


def test_terrain_costs_are_shapelys_or_unsure_on_an_edge():
    rng = np.random.default_rng(4)
    terrain = _terrain(rng)
    xs, ys = rng.uniform(-1, 21, 20_000), rng.uniform(-1, 21, 20_000)
    # Points exactly on region edges and vertices: shapely counts them as covered.
    edges = shapely.get_coordinates(shapely.segmentize(shapely.boundary(terrain._polygons[:10]), 0.3))
    xs, ys = np.r_[xs, edges[:, 0]], np.r_[ys, edges[:, 1]]
    out = np.empty(len(xs))
    unsure = costs_at_points(xs, ys, out, *pack_terrain(terrain).arrays())
    sure = ~np.isnan(out)
    assert unsure == np.count_nonzero(~sure) and unsure >= len(edges) // 2
    assert np.array_equal(out[sure], terrain.cost_at(xs[sure], ys[sure]))
    world = World((-1.0, -1.0, 21.0, 21.0), terrain=terrain)
    assert np.array_equal(EdgeCost(world, 0.9).costs_at(xs, ys), terrain.cost_at(xs, ys))


def _raster_world(rng, terrain=None):
    occ = np.zeros((200, 200), dtype=np.int8)
    for _ in range(25):
        x, y = rng.integers(0, 190, 2)
        occ[y:y + rng.integers(2, 12), x:x + rng.integers(2, 12)] = 100
    return World(None, occupancy=OccupancyGrid(occ, GridGeometry(200, 200, 0.1, (0.0, 0.0))),
                 terrain=terrain if terrain is not None else TerrainModel())


def test_polylines_and_segments_are_blocked_as_the_world_says():
    rng = np.random.default_rng(5)
    world = _raster_world(rng)
    rasters = pack_rasters(world)
    starts = rng.uniform(-0.5, 20.5, (3000, 2))
    steps = rng.uniform(-0.09, 0.09, (3000, 6, 2))
    lines = np.concatenate([starts[:, None], starts[:, None] + np.cumsum(steps, axis=1)], axis=1)
    want = world.blocked_polylines(lines)
    got = [polyline_blocked(np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]), len(p), rasters.bounds,
                            rasters.padded, rasters.geometry) for p in lines]
    assert np.array_equal(got, want) and 0 < want.sum() < len(want)
    x0, y0 = rng.uniform(0, 20, 2000), rng.uniform(0, 20, 2000)
    x1, y1 = x0 + rng.uniform(-1, 1, 2000), y0 + rng.uniform(-1, 1, 2000)
    n = max(1, math.ceil(2 * float(np.hypot(x1 - x0, y1 - y0).max()) / 0.1))
    frac = np.linspace(0.0, 1.0, n + 1)
    px, py = x0[:, None] + frac * (x1 - x0)[:, None], y0[:, None] + frac * (y1 - y0)[:, None]
    reference = world.rasters[0].at(px, py).any(axis=1)
    blocked = np.zeros(2000, dtype=bool)
    sampled_segments_blocked(x0, y0, x1, y1, frac, blocked, rasters.padded, rasters.geometry)
    assert np.array_equal(blocked, reference) and 0 < reference.sum() < 2000


def test_marked_raster_cells_are_mark_boxes_cells():
    rng = np.random.default_rng(6)
    for trial in range(20):
        values = rng.random((int(rng.integers(5, 60)), int(rng.integers(5, 60)))) < 0.05
        g = GridGeometry(values.shape[1], values.shape[0], float(rng.uniform(0.03, 0.3)),
                         tuple(rng.uniform(-2, 2, 2)))
        bounds = (g.origin[0] - 1.0, g.origin[1] - 1.0, g.bounds[2] + 1.0, g.bounds[3] + 1.0)
        mask = CoarseMask(bounds, float(rng.uniform(0.05, 0.5)))
        marked = mask.marked.copy()   # as the mask starts: its rim past the bounds marked
        rows, cols = np.nonzero(values)
        x0 = g.origin[0] + cols * g.resolution
        y0 = g.origin[1] + rows * g.resolution
        mask.mark_boxes(x0, y0, x0 + g.resolution, y0 + g.resolution)
        mark_raster_cells(values.view(np.uint8), g.origin[0], g.origin[1], g.resolution, marked, mask.origin[0],
                          mask.origin[1], mask.cell)
        assert np.array_equal(marked, mask.marked) and values.any(), trial


@pytest.mark.parametrize("steering", [Dubins(0.572), ReedsShepp(0.572)], ids=["dubins", "reeds_shepp"])
def test_a_connections_compiled_cost_is_the_python_rules(steering):
    rng = np.random.default_rng(7)
    world = _raster_world(rng, _terrain(rng, holes=False))
    compiled = ConnectionChecker(world, 0.9, 0.05)
    python = ConnectionChecker(world, 0.9, 0.05)
    python._compiled = None   # the rules of cost() written out in numpy and shapely
    assert compiled._compiled is not None
    free = 0
    for _ in range(300):
        a = (*rng.uniform(0, 20, 2), rng.uniform(-math.pi, math.pi))
        b = (*rng.uniform(0, 20, 2), rng.uniform(-math.pi, math.pi))
        path = steering.shortest(a, b)
        poses, got = compiled.cost_of(path)
        _, want = python.cost_of(path)
        assert got == want, (a, b)
        free += got < math.inf
    assert 0 < free < 300
    assert (compiled.checked, compiled.free) == (python.checked, python.free)


def test_path_cost_refuses_a_pose_outside_the_bounds_and_says_when_it_is_unsure():
    rng = np.random.default_rng(8)
    world = _raster_world(rng, _terrain(rng, holes=False))
    checker = ConnectionChecker(world, 0.9, 0.05)
    outside = np.array([[1.0, 1.0, 0.0], [-0.01, 1.0, 0.0]])
    assert path_cost(outside, math.nan, np.zeros(0, dtype=np.int64), 1.0, 0.0, 18, *checker._compiled) == math.inf
    # A midpoint on a region's vertex: NaN, and cost() answers by the Python rules instead.
    vertex = shapely.get_coordinates(world.terrain._polygons[0])[0]
    poses = np.array([[vertex[0] - 0.02, vertex[1], 0.0], [vertex[0] + 0.02, vertex[1], 0.0]])
    if not world.blocked_points(poses[:, 0], poses[:, 1]).any():
        assert math.isnan(path_cost(poses, math.nan, np.zeros(0, dtype=np.int64), 1.0, 0.0, 18, *checker._compiled))
        python = ConnectionChecker(world, 0.9, 0.05)
        python._compiled = None
        assert checker.cost(poses) == python.cost(poses)


def test_multi_part_empty_and_large_regions_cost_as_shapely_says():
    """A region of several parts covers a point where one part does; an empty one covers nothing;
    large regions among many small ones sit in the bucket every point looks in."""
    rng = np.random.default_rng(9)
    regions = [TerrainRegion(MultiPolygon([box(0, 0, 1, 1), box(4, 4, 5, 5)]), 5.0, "two parts"),
               TerrainRegion(box(2, 2, 3, 3), 2.0, "between them"), TerrainRegion(Polygon(), 9.0, "empty"),
               TerrainRegion(Polygon([(0, 0), (100, 99), (100, 100)]), 1.5, "long sliver")]
    regions += [TerrainRegion(Polygon(c + rng.uniform(-0.3, 0.3, (3, 2))), 3.0, "") for c in rng.uniform(0, 100, (300, 2))]
    terrain = TerrainModel(regions)
    packed = pack_terrain(terrain)
    assert packed.compilable and packed.bucket_start[-1] - packed.bucket_start[-2] >= 1   # the sliver is large
    xs = np.r_[0.5, 2.5, 4.5, rng.uniform(-1, 101, 20_000)]
    ys = np.r_[0.5, 2.5, 4.5, rng.uniform(-1, 101, 20_000)]
    out = np.empty(len(xs))
    costs_at_points(xs, ys, out, *packed.arrays())
    sure = ~np.isnan(out)
    assert sure[:3].all() and list(out[:3]) == [5.0, 2.0, 5.0]
    assert np.array_equal(out[sure], terrain.cost_at(xs[sure], ys[sure]))


def test_the_expansion_limit_lets_the_last_counted_state_finish():
    """The limit is checked before a state is counted, as before the kernel: with room for one
    state, a start inside the goal region is a path."""
    from terrain_planner.heuristics import build_heuristic
    from terrain_planner.search import Budget, astar
    from terrain_planner.space import GoalRegion
    from terrain_planner.vehicle import Lattice, VehicleParams

    world = World((0.0, 0.0, 10.0, 10.0))
    lattice = Lattice(VehicleParams(), 1)
    goal = GoalRegion(5.0, 5.0, 0.5)
    h = build_heuristic("none", world, lattice, goal)
    outcome = astar(world, lattice, goal, h, (5.1, 5.0, 0.0), Budget(5.0, 1))
    assert outcome.explored == 1 and len(outcome.states) == 1


def test_a_word_needs_one_length_a_segment():
    from terrain_planner.errors import InvalidInput
    from terrain_planner.steering._geometry import sample_word, walk_word

    with pytest.raises(InvalidInput, match="needs as many lengths"):
        sample_word((0.0, 0.0, 0.0), "LS", (1.0,), 0.5, 0.1)
    with pytest.raises(InvalidInput, match="needs as many lengths"):
        walk_word((0.0, 0.0, 0.0), "L", (1.0, 2.0), 0.5, 0.1)
