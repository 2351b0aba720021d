"""ConnectionChecker (terrain_planner.connections): collision and cost of exact connections (no ROS).

The checker answers, for the search's shots and for the optimiser, "is this connection free, and what
does it cost?".  Checked here on small hand-made worlds, against answers worked out independently:

* through a wall (a thick one, a 2 mm one, a raster one, the world's edge) it is refused;
* a free one costs the sum over its pieces of arc length x the terrain cost at the chord's midpoint,
  with the arc lengths and the terrain looked up here, not by the checker's code;
* reverse pieces cost ``reverse_penalty`` times as much, each cusp ``change_direction_penalty``;
* its shortcuts (the clear maps, the coarse point look-up, ``surely_blocked``) never change the answer
  of the exact test of every piece, for a point robot and for a footprint.
"""

import math

import numpy as np
import pytest
import shapely

from core_helpers import box, region
from terrain_planner.connections import ConnectionChecker, piece_lengths
from terrain_planner.steering.dubins import DubinsPath
from terrain_planner.steering.dubins import candidates as dubins_words
from terrain_planner.footprint import Footprint, FootprintChecker
from terrain_planner.grids import GridGeometry
from terrain_planner.steering.reeds_shepp import RSPath
from terrain_planner.terrain import CostGrid, TerrainModel
from terrain_planner.vehicle import MotionModel, VehicleParams
from terrain_planner.world import OccupancyGrid, World

RHO = 1.0          # turning radius [m]
REACH = 0.5        # the level's action length [m]
SPACING = 0.045    # largest gap between samples [m]: 0.9 x the finest raster cell below, as the planner fits it
#: The TXT-1 outline estimate of config/txt1.yaml [m], rear axle at the origin.
TXT1 = ((0.405, 0.18), (0.405, -0.18), (-0.075, -0.18), (-0.075, 0.18))


def straight(x0, y0, theta, length):
    return DubinsPath((x0, y0, theta), "S", (length,), RHO)


def open_world(**kwargs):
    return World((0, 0, 12, 10), **kwargs)


def test_a_connection_through_a_wall_is_refused_and_a_free_one_accepted():
    thick = open_world(obstacles=[box(5, 0, 6, 10)])
    checker = ConnectionChecker(thick, REACH, SPACING)
    through, beside = straight(1, 5, 0, 8), straight(1, 5, math.pi / 2, 4)
    assert checker.surely_blocked(through)             # a point about a reach apart lands in the wall
    assert checker.cost_of(through)[1] == math.inf
    assert not checker.surely_blocked(beside)
    assert checker.cost_of(beside)[1] == pytest.approx(4.0, abs=1e-9)
    assert (checker.checked, checker.free) == (2, 1)

    # 2 mm thin: no sample falls in it, the exact test of the pieces finds it.
    thin = ConnectionChecker(open_world(obstacles=[box(5.011, 0, 5.013, 10)]), REACH, SPACING)
    assert not thin.surely_blocked(through)            # a first look only: False is not "free"
    assert thin.cost_of(through)[1] == math.inf
    assert thin.cost_of(straight(1, 5, 0, 4.0))[1] == pytest.approx(4.0, abs=1e-9)   # stops short of it


def test_raster_walls_and_the_world_edge_refuse_a_connection():
    geometry = GridGeometry(240, 200, 0.05)
    data = np.zeros((200, 240), dtype=np.int8)
    data[:, 101] = 100                                 # one occupied column at x = 5.05..5.10 m
    data[150:, 60] = -1                                # unknown cells at x = 3.00..3.05 m, y >= 7.5 m
    world = World((0, 0, 12, 10), occupancy=OccupancyGrid(data, geometry), allow_unknown=False)
    checker = ConnectionChecker(world, REACH, SPACING)
    assert checker.cost_of(straight(1, 5, 0, 8))[1] == math.inf             # the occupied column
    assert checker.cost_of(straight(1, 8, 0, 3))[1] == math.inf             # unknown, not allowed
    assert checker.cost_of(straight(1, 2, 0, 3))[1] == pytest.approx(3.0, abs=1e-9)
    assert checker.cost_of(straight(10, 5, 0, 2.5))[1] == math.inf          # leaves the world at x = 12
    assert checker.cost_of(straight(10, 5, 0, 1.95))[1] == pytest.approx(1.95, abs=1e-9)  # stops short of it
    # Impassable terrain cells refuse as obstacles do.
    costs = np.ones((10, 12))
    costs[:, 7] = math.inf
    walled = World((0, 0, 12, 10), terrain=TerrainModel([], CostGrid(costs, GridGeometry(12, 10, 1.0))))
    assert ConnectionChecker(walled, REACH, SPACING).cost_of(straight(1, 5, 0, 8))[1] == math.inf


def test_arc_lengths_of_the_pieces_are_exact_on_arcs_and_straights():
    path = DubinsPath((1.0, 2.0, 0.3), "LSR", (1.3, 0.7, 2.9), RHO)
    poses = path.sample(SPACING).poses
    lengths = piece_lengths(poses)
    assert lengths.sum() == pytest.approx(path.length, rel=1e-12)
    # On an arc each piece is rho x its heading change, not its (shorter) chord.
    turning = np.abs(np.diff(poses[:, 2])) > 1e-12
    assert lengths[turning] == pytest.approx(RHO * np.abs(np.diff(poses[:, 2]))[turning], rel=1e-12)
    chords = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert (lengths[turning] > chords[turning]).all()


def terrain_at(points, regions, grid, default):
    """Raw terrain cost at each point, read here from the regions and the grid themselves: the
    dearest region covering it, or its grid cell, else the default."""
    raw = np.full(len(points), -np.inf)
    for r in regions:
        raw = np.where(shapely.intersects_xy(r.polygon, points[:, 0], points[:, 1]), np.maximum(raw, r.cost), raw)
    if grid is not None:
        g = grid.geometry
        col = np.floor((points[:, 0] - g.origin[0]) / g.resolution).astype(int)
        row = np.floor((points[:, 1] - g.origin[1]) / g.resolution).astype(int)
        inside = (col >= 0) & (col < g.width) & (row >= 0) & (row < g.height)
        raw[inside] = np.maximum(raw[inside], grid.costs[row[inside], col[inside]])
    return np.where(raw == -np.inf, default, raw)


def test_a_free_connection_costs_arc_length_times_the_terrain_at_each_chords_midpoint():
    regions = [region(3.0, 3, 3, 6, 6, "mud"), region(1.5, 5, 4, 9, 8, "grass")]
    costs = np.ones((10, 6))
    costs[2:8, 1:4] = 2.5                              # cells x 1..4 m, y 2..8 m
    grid = CostGrid(costs, GridGeometry(6, 10, 1.0))   # covers x 0..6 m only
    world = World((0, 0, 12, 10), terrain=TerrainModel(regions, grid, 1.0))
    checker = ConnectionChecker(world, REACH, SPACING)
    cases = [min(dubins_words(a, b, RHO), key=lambda p: p.length) for a, b in
             [((0.5, 1.0, 0.6), (11.0, 7.0, 0.3)), ((11.0, 9.0, math.pi), (1.0, 2.0, -math.pi / 2)),
              ((2.0, 5.5, -0.2), (11.0, 5.5, 0.0))]]
    for path in cases:
        poses, cost = checker.cost_of(path)
        assert np.max(np.hypot(*np.diff(poses[:, :2], axis=0).T)) <= SPACING + 1e-12
        dtheta = np.abs(np.diff(poses[:, 2]))
        chords = np.hypot(*np.diff(poses[:, :2], axis=0).T)
        arcs = np.where(dtheta > 1e-12, RHO * dtheta, chords)
        mid = 0.5 * (poses[:-1, :2] + poses[1:, :2])
        expected = float((arcs * terrain_at(mid, regions, grid, 1.0)).sum())
        assert cost == pytest.approx(expected, rel=1e-9), path
        assert cost > path.length * 1.2                # the path really crosses dear terrain
    # Uniform terrain: the cost is the length (every cost is normalised by the cheapest, here the only one).
    flat = ConnectionChecker(World((0, 0, 12, 10), terrain=TerrainModel([], None, 2.0)), REACH, SPACING)
    assert flat.cost_of(cases[0])[1] == pytest.approx(cases[0].length, rel=1e-12)


def test_reverse_pieces_and_cusps_pay_their_penalties():
    world = open_world()
    penalties = MotionModel.named("reeds_shepp", VehicleParams(), reverse_penalty=2.0, change_direction_penalty=0.5)
    checker = ConnectionChecker(world, REACH, SPACING, motion=penalties)
    # 2 m forward, 1 m back along a right arc, 1.5 m forward: 2 cusps, 1 m in reverse.
    path = RSPath((3.0, 5.0, 0.0), "SRS", (2.0, -1.0, 1.5), RHO)
    assert path.reverse_length == pytest.approx(1.0) and path.cusps == 2
    poses, cost = checker.cost_of(path)
    assert cost == pytest.approx(2.0 + 2.0 * 1.0 + 1.5 + 2 * 0.5, rel=1e-9)
    # The same through cost(): the penalties follow the directions given, per piece.
    directions = np.r_[np.ones(40), -np.ones(20), np.ones(30)]
    line = np.c_[np.linspace(1, 5.5, 91), np.full(91, 5.0), np.zeros(91)]
    assert checker.cost(line, 4.5, directions) == pytest.approx(3.5 + 2.0 * 1.0 + 2 * 0.5, rel=1e-9)
    assert checker.cost(line, 4.5) == pytest.approx(4.5, rel=1e-9)          # forward when not told
    # A forward-only path pays no penalty, whatever the checker's.
    assert checker.cost_of(straight(1, 5, 0, 4))[1] == pytest.approx(4.0, rel=1e-12)
    # Without penalties reversing costs what driving forward does.
    plain = ConnectionChecker(world, REACH, SPACING)
    assert plain.cost_of(path)[1] == pytest.approx(4.5, rel=1e-9)


def cluttered_world():
    """Polygons (boxes, a triangle, a 2 mm wall), an occupancy layer with occupied and unknown
    cells, impassable terrain cells and dear ones: everything the checker has a shortcut for."""
    geometry = GridGeometry(240, 200, 0.05)
    data = np.zeros((200, 240), dtype=np.int8)
    data[40:60, 150:170] = 100
    data[120:124, 20:90] = 100
    data[150:170, 180:200] = -1
    costs = np.ones((10, 12))
    costs[7, 2:4] = math.inf
    costs[3:6, 8:11] = 2.0
    triangle = shapely.Polygon([(2, 1), (4, 1), (3, 2.5)])
    return World((0, 0, 12, 10), [box(5, 4, 6, 6), triangle, box(8.5, 6, 8.502, 9.5), box(0, 9.5, 1, 10)],
                 OccupancyGrid(data, geometry), allow_unknown=False,
                 terrain=TerrainModel([region(1.5, 6, 0, 9, 3)], CostGrid(costs, GridGeometry(12, 10, 1.0)), 1.0))


def random_connections(n, seed):
    """Every Dubins word between random pose pairs up to 3 m apart, some leaving the world."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        start = (rng.uniform(1, 11), rng.uniform(1, 9), rng.uniform(-math.pi, math.pi))
        d, bearing = rng.uniform(0.3, 3.0), rng.uniform(-math.pi, math.pi)
        goal = (start[0] + d * math.cos(bearing), start[1] + d * math.sin(bearing), rng.uniform(-math.pi, math.pi))
        out += dubins_words(start, goal, RHO)
    return out[:n]


@pytest.mark.parametrize("robot", ["point", "footprint"])
def test_the_shortcuts_agree_with_the_exact_check_of_every_piece(robot):
    world = cluttered_world()
    footprint = None if robot == "point" else FootprintChecker(world, Footprint.from_points(TXT1), 1 / RHO, SPACING)
    checker = ConnectionChecker(world, REACH, SPACING, footprint)
    verdicts = {True: 0, False: 0}
    for path in random_connections(1000, 18):
        poses, cost = checker.cost_of(path)
        pieces = np.stack([poses[:-1], poses[1:]], axis=1)
        # The exact test of every piece, no clear map consulted.
        if footprint is None:
            blocked = bool(world.blocked_polylines(pieces[..., :2]).any())
        else:
            blocked = not world.inside_bounds(poses[:, 0], poses[:, 1]).all() or \
                bool(footprint.blocked_paths(pieces).any())
        assert (cost == math.inf) == blocked, (path, cost)
        if not blocked:
            assert not checker.surely_blocked(path), path
        verdicts[blocked] += 1
    # Both answers are common, so the agreement is tested on each.  Measured of 1000: the point 831
    # refused and 169 free, the footprint 923 and 77.
    assert verdicts[True] >= 600 and verdicts[False] >= (130 if footprint is None else 60), verdicts
