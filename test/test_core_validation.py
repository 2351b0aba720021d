"""The validator itself catches things: one hand-made bad path per violation kind, a path with
several at once, good paths that pass, and a check that it shares no code with the planner.

Paths are built here with plain numpy (straight pieces and circular arcs), not with the planner's
vehicle code, so a bug there cannot hide a bug in the validator.
"""
import ast
import math
from pathlib import Path

import numpy as np
import pytest

from core_helpers import box, world_with
from terrain_planner import validation
from terrain_planner.grids import GridGeometry
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.terrain import CostGrid, TerrainModel
from terrain_planner.validation import KINDS, count_cusps, path_directions, validate_path
from terrain_planner.world import OccupancyGrid, World

RHO = 0.5716          # TXT-1 minimum turning radius [m]
SPACING = 0.05        # [m]


def straight(x, y, theta, length, spacing=SPACING):
    """(N, 3) points from (x, y) along heading theta [rad] for length [m], first point included."""
    s = np.linspace(0.0, length, max(2, int(math.ceil(length / spacing)) + 1))
    return np.column_stack([x + s * math.cos(theta), y + s * math.sin(theta), np.full_like(s, theta)])


def arc(x, y, theta, radius, angle, spacing=SPACING):
    """(N, 3) points of a circular arc from (x, y, theta); angle > 0 turns left, < 0 right [rad]."""
    side = math.copysign(1.0, angle)
    cx, cy = x - side * radius * math.sin(theta), y + side * radius * math.cos(theta)
    n = max(2, int(math.ceil(abs(angle) * radius / spacing)) + 1)
    phi = theta + np.linspace(0.0, angle, n)
    return np.column_stack([cx + side * radius * np.sin(phi), cy - side * radius * np.cos(phi), phi])


def chain(*pieces):
    """Concatenate pieces, each starting where the previous one ended (duplicate joints dropped)."""
    out = [pieces[0]]
    for p in pieces[1:]:
        out.append(p[1:])
    return np.vstack(out)


def then_straight(path, length):
    x, y, th = path[-1]
    return chain(path, straight(x, y, th, length))


def then_arc(path, radius, angle):
    x, y, th = path[-1]
    return chain(path, arc(x, y, th, radius, angle))


FREE = world_with()                       # 12 x 10 m, nothing in it
START = (1.0, 1.0, 0.0)
GOAL = (9.0, 1.0)
GOOD = straight(1.0, 1.0, 0.0, 8.0)


def check(path, world=FREE, start=START, goal=GOAL, half=0.45, **kwargs):
    return validate_path(path, start, goal, half, RHO, world, **kwargs)


def kinds(violations):
    return {v.kind for v in violations}


# --------------------------------------------------------------------------- good paths


def test_straight_path_is_valid():
    assert check(GOOD) == []


def test_path_turning_at_exactly_the_minimum_radius_is_valid():
    # Straight, a left quarter turn at rho, a right quarter turn at rho, straight again.
    path = then_straight(then_arc(then_arc(straight(1.0, 1.0, 0.0, 2.0), RHO, math.pi / 2), RHO, -math.pi / 2),
                         3.0)
    end = path[-1]
    assert check(path, goal=(end[0], end[1])) == []
    assert check(path[:, :2], goal=(end[0], end[1])) == []   # without headings too


def test_planner_paths_are_valid_on_polygons_occupancy_and_cost_grids():
    data = np.zeros((100, 120), dtype=np.int8)
    data[0:60, 50:60] = 100                            # a wall x 5..6 m, y 0..6 m
    geometry = GridGeometry(120, 100, 0.1)
    costs = np.ones((10, 12))
    costs[7:10, 5:7] = np.inf                          # impassable x 5..7 m, y 7..10 m
    terrain = TerrainModel((), CostGrid(costs, GridGeometry(12, 10, 1.0)))
    world = World((0, 0, 12, 10), [box(2.5, 3.0, 3.5, 5.0)], OccupancyGrid(data, geometry), terrain=terrain)
    settings = PlannerSettings(max_resolution=3)
    result = Planner(settings).plan(world, START, GOAL)
    assert validate_path(result.path, START, GOAL, result.goal_half_width, RHO, world) == []
    # It had to go round the wall through the 1 m gap between the wall and the impassable cells.
    assert result.path[:, 1].max() > 6.0


# --------------------------------------------------------------------------- one bad path per kind


def test_malformed_paths():
    nan = GOOD.copy()
    nan[10, 1] = np.nan
    inf = GOOD.copy()
    inf[3, 2] = np.inf
    for bad in (nan, inf, GOOD[:1], GOOD[:, :1], np.zeros((5, 4)), [["a", "b"], ["c", "d"]], []):
        found = check(bad)
        assert found and kinds(found) == {"malformed"}, found
    assert [v.index for v in check(nan)] == [10]


def test_start_position_and_heading():
    assert kinds(check(GOOD, start=(1.2, 1.0, 0.0))) == {"start"}
    found = check(GOOD, start=(1.0, 1.0, 0.5))
    assert kinds(found) == {"start"} and "heading" in found[0].detail


def test_goal_position_and_heading():
    assert kinds(check(GOOD, goal=(9.6, 1.0))) == {"goal"}
    assert kinds(check(GOOD, goal=(9.0, 1.5))) == {"goal"}
    assert check(GOOD, goal=(9.4, 1.4)) == []                      # inside the square's corner
    found = check(GOOD, goal_heading=1.0, goal_heading_tolerance=0.5)
    assert kinds(found) == {"goal"} and "heading" in found[0].detail
    assert check(GOOD, goal_heading=0.4, goal_heading_tolerance=0.5) == []


def test_gap():
    path = np.delete(GOOD, np.s_[40:45], axis=0)                  # 0.3 m jump
    found = check(path)
    assert kinds(found) == {"gap"} and [v.index for v in found] == [39]


def test_teleport_jump_is_a_gap_even_when_everything_else_fits():
    path = GOOD.copy()
    path[80:, 1] += 0.5                                           # sideways jump
    assert "gap" in kinds(check(path, goal=(9.0, 1.5)))


def test_reverse():
    path = GOOD.copy()
    path[:, 2] = math.pi                                          # moving +x while facing -x
    found = check(path, start=(1.0, 1.0, math.pi))
    assert kinds(found) == {"reverse"} and len(found) == len(path) - 1


def test_heading_off_the_direction_of_travel():
    path = GOOD.copy()
    path[50:, 2] = 0.2                                            # crabbing
    found = check(path)
    assert kinds(found) == {"heading"}
    assert found[0].index == 49


def test_heading_jump_while_standing_still():
    path = np.vstack([GOOD[:50], [[GOOD[49, 0], GOOD[49, 1], 0.3]], GOOD[50:]])
    assert "heading" in kinds(check(path))


def test_curvature_of_a_tight_arc():
    path = then_straight(then_arc(straight(1.0, 1.0, 0.0, 2.0), 0.3, math.pi / 2), 2.0)
    end = path[-1]
    found = check(path, goal=(end[0], end[1]))
    assert "curvature" in kinds(found)
    assert kinds(found) <= {"curvature", "heading"}
    # Without headings only the geometry can tell.
    assert kinds(check(path[:, :2], goal=(end[0], end[1]))) == {"curvature"}
    # Just inside the tolerance is fine; just outside is not.
    ok = then_arc(straight(1.0, 1.0, 0.0, 2.0), RHO * 0.99, math.pi / 2)
    assert check(ok, goal=tuple(ok[-1, :2])) == []
    bad = then_arc(straight(1.0, 1.0, 0.0, 2.0), RHO * 0.95, math.pi / 2)
    assert "curvature" in kinds(check(bad, goal=tuple(bad[-1, :2])))


def test_curvature_of_a_corner_and_of_doubling_back():
    corner = chain(straight(1.0, 1.0, 0.0, 2.0), straight(3.0, 1.0, math.pi / 2, 2.0))[:, :2]
    found = check(corner, goal=(3.0, 3.0))
    assert kinds(found) == {"curvature"} and found[0].index == 40
    back = chain(straight(1.0, 1.0, 0.0, 2.0), straight(3.0, 1.0, math.pi, 1.0))[:, :2]
    assert kinds(check(back, goal=(2.0, 1.0))) == {"curvature"}


def test_bounds():
    path = then_straight(then_arc(straight(1.0, 1.0, 0.0, 1.0), RHO, -math.pi / 2), 2.0)   # heads to y < 0
    found = check(path, goal=tuple(path[-1, :2]))
    assert kinds(found) == {"bounds"}
    assert all(path[v.index + 1, 1] < 0 or path[v.index, 1] < 0 for v in found)


def test_obstacle_polygon():
    world = world_with(obstacles=[box(4.0, 0.5, 4.5, 1.5)])
    found = check(GOOD, world=world)
    assert kinds(found) == {"obstacle"}
    hit = sorted(v.index for v in found)
    assert GOOD[hit[0] + 1, 0] >= 4.0 and GOOD[hit[-1], 0] <= 4.5


def test_obstacle_thinner_than_the_point_spacing_is_caught():
    # A 2 mm wall between two path points 5 cm apart: point samples would miss it, segments do not.
    world = world_with(obstacles=[box(4.021, 0.0, 4.023, 2.0)])
    found = check(GOOD, world=world)
    assert kinds(found) == {"obstacle"} and [v.index for v in found] == [60]


def test_obstacle_touched_only_at_its_corner():
    world = world_with(obstacles=[box(4.0, 0.5, 4.5, 1.0)])       # the path runs along its top edge
    assert kinds(check(GOOD, world=world)) == {"obstacle"}


def _occupancy_world(data, res=0.1, origin=(0.0, 0.0), **kwargs):
    h, w = data.shape
    return World((0, 0, 12, 10), (), OccupancyGrid(data, GridGeometry(w, h, res, origin)), **kwargs)


def test_occupied_cell():
    data = np.zeros((100, 120), dtype=np.int8)
    data[10, 60] = 100                                            # cell x 6.0..6.1, y 1.0..1.1
    found = check(GOOD, world=_occupancy_world(data))
    assert kinds(found) == {"occupied"}
    data[10, 60] = 64                                             # below the threshold
    assert check(GOOD, world=_occupancy_world(data)) == []
    assert kinds(check(GOOD, world=_occupancy_world(data), occupied_threshold=50)) == {"occupied"}


def test_occupied_cell_clipped_at_its_corner_between_points():
    # Cell x 6.0..6.1, y 0.9..1.0 is occupied.  The segment from (5.99, 0.995) to (6.01, 1.003) has
    # both ends in free cells but cuts the occupied cell's corner by 1 mm x 2.5 mm.
    data = np.zeros((100, 120), dtype=np.int8)
    data[9, 60] = 100
    xy = np.array([[5.99, 0.995], [6.01, 1.003]])
    world = _occupancy_world(data)
    found = validate_path(xy, (5.99, 0.995), (6.01, 1.003), 0.01, 1e-3, world)
    assert kinds(found) == {"occupied"} and [v.index for v in found] == [0]
    # Shifted 2 mm up it passes above the cell's corner.
    assert validate_path(xy + (0.0, 0.002), (5.99, 0.997), (6.01, 1.005), 0.01, 1e-3, world) == []


def test_unknown_cells_and_outside_the_grid():
    data = np.zeros((100, 120), dtype=np.int8)
    data[10, 30] = -1
    assert check(GOOD, world=_occupancy_world(data)) == []
    assert kinds(check(GOOD, world=_occupancy_world(data), allow_unknown=False)) == {"occupied"}
    small = np.zeros((20, 50), dtype=np.int8)                     # covers x 0..5 m only
    assert check(GOOD, world=_occupancy_world(small)) == []
    found = check(GOOD, world=_occupancy_world(small), allow_unknown=False)
    assert kinds(found) == {"occupied"} and min(v.index for v in found) == 79


def test_occupancy_with_an_offset_origin():
    data = np.zeros((10, 10), dtype=np.int8)
    data[5, 5] = 100
    world = _occupancy_world(data, res=0.2, origin=(2.0, 0.0))   # the cell is x 3.0..3.2, y 1.0..1.2
    found = check(GOOD, world=world)
    assert kinds(found) == {"occupied"}
    assert all(2.95 <= GOOD[v.index, 0] <= 3.2 for v in found)


def test_impassable_terrain_cell():
    costs = np.ones((10, 12))
    costs[1, 6] = np.inf                                          # x 6..7, y 1..2
    world = World((0, 0, 12, 10), (), terrain=TerrainModel((), CostGrid(costs, GridGeometry(12, 10, 1.0))))
    assert kinds(check(GOOD, world=world)) == {"impassable"}
    costs[1, 6] = 50.0                                            # costly but passable
    world = World((0, 0, 12, 10), (), terrain=TerrainModel((), CostGrid(costs, GridGeometry(12, 10, 1.0))))
    assert check(GOOD, world=world) == []


# --------------------------------------------------------------------------- footprint

# A 0.7 x 0.5 m rectangle (0.2 m overhang behind the reference point) and a 0.3 m wide one.
WIDE = [(-0.2, -0.25), (0.5, -0.25), (0.5, 0.25), (-0.2, 0.25)]
NARROW = [(-0.2, -0.15), (0.5, -0.15), (0.5, 0.15), (-0.2, 0.15)]


def placed(footprint, pose):
    """The footprint polygon at pose (x, y, theta), for checks done here with shapely directly."""
    from shapely.geometry import Polygon
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    return Polygon([(x + c * u - s * v, y + s * u + c * v) for u, v in footprint])


def test_footprint_in_free_space_is_valid():
    assert check(GOOD, footprint=WIDE) == []
    path = then_straight(then_arc(straight(1.0, 1.0, 0.0, 2.0), RHO, math.pi / 2), 2.0)
    assert check(path, goal=tuple(path[-1, :2]), footprint=WIDE) == []


def test_footprint_hits_a_polygon_the_reference_point_clears():
    world = world_with(obstacles=[box(4.0, 1.2, 5.0, 1.6)])       # 0.2 m beside the path
    assert check(GOOD, world=world) == []
    assert check(GOOD, world=world, footprint=NARROW) == []        # 0.15 m half-width: 5 cm to spare
    found = check(GOOD, world=world, footprint=WIDE)
    assert kinds(found) == {"obstacle"}
    assert all("footprint swept between points" in v.detail and v.detail.endswith("polygon 0") for v in found)
    hit = sorted(v.index for v in found)
    # From the front edge (0.5 m ahead) reaching x = 4 m to the rear edge (0.2 m behind) leaving x = 5 m.
    assert GOOD[hit[0] + 1, 0] + 0.5 >= 4.0 - 1e-9 and GOOD[hit[0], 0] + 0.5 < 4.0
    assert GOOD[hit[-1], 0] - 0.2 <= 5.0 + 1e-9 and GOOD[hit[-1] + 1, 0] - 0.2 > 5.0


def test_footprint_hits_an_occupied_cell_the_reference_point_clears():
    data = np.zeros((100, 120), dtype=np.int8)
    data[12:16, 40:50] = 100                                      # x 4..5 m, y 1.2..1.6 m
    world = _occupancy_world(data)
    assert check(GOOD, world=world) == []
    assert check(GOOD, world=world, footprint=NARROW) == []
    found = check(GOOD, world=world, footprint=WIDE)
    assert kinds(found) == {"occupied"} and "footprint swept" in found[0].detail


def test_footprint_hits_an_impassable_cell_the_reference_point_clears():
    costs = np.ones((50, 60))
    costs[6, 20:25] = np.inf                                      # x 4..5 m, y 1.2..1.4 m (0.2 m cells)
    world = World((0, 0, 12, 10), (), terrain=TerrainModel((), CostGrid(costs, GridGeometry(60, 50, 0.2))))
    assert check(GOOD, world=world) == []
    assert check(GOOD, world=world, footprint=NARROW) == []
    assert kinds(check(GOOD, world=world, footprint=WIDE)) == {"impassable"}


def test_footprint_unknown_cells_and_outside_the_grid():
    small = np.zeros((20, 50), dtype=np.int8)                     # covers x 0..5 m only
    assert check(GOOD, world=_occupancy_world(small), footprint=WIDE) == []
    found = check(GOOD, world=_occupancy_world(small), footprint=WIDE, allow_unknown=False)
    # The front edge, 0.5 m ahead, reaches the grid's edge at x = 5 m from point 70 (x 4.5 m) on.
    assert kinds(found) == {"occupied"} and min(v.index for v in found) == 69


def test_footprint_corner_grazing_a_cell_at_a_turn():
    # A left quarter turn of radius 0.6 m about the centre C = (3, 1.6).  The WIDE footprint's
    # front-right corner (0.5, -0.25) circles C at r = |(0.5, -0.85)|, at atan2(-0.85, 0.5) from the
    # heading.  Half-way between two samples (heading phi_m) it points from C along u.  A cell whose
    # top-left corner lies on that ray 0.3 mm inside r is touched by the body only in passing: by no
    # sampled pose, and not even by the convex hull of the two poses either side (whose chord cuts
    # about 0.85 mm inside the circle), only by that hull grown by the motion tolerance (about 1 mm).
    radius = 0.6
    path = then_straight(then_arc(straight(1.0, 1.0, 0.0, 2.0), radius, math.pi / 2), 2.0)
    goal = tuple(path[-1, :2])
    centre = np.array([3.0, 1.0 + radius])
    offset = math.atan2(-(0.25 + radius), 0.5)                   # corner's direction from C, less heading
    r = math.hypot(0.5, 0.25 + radius)
    k = int(np.flatnonzero(path[:, 2] < -math.pi / 4 - offset)[-1])  # samples k, k + 1 straddle u at -45 deg
    phi_m = 0.5 * (path[k, 2] + path[k + 1, 2])
    u = np.array([math.cos(phi_m + offset), math.sin(phi_m + offset)])
    assert u[0] > 0 > u[1]                                        # so the cell's nearest point to C is that corner

    def world_with_cell(reach):
        corner = centre + reach * u                              # top-left corner of cell (row 5, col 5)
        data = np.zeros((10, 10), dtype=np.int8)
        data[5, 5] = 100
        return _occupancy_world(data, res=0.1, origin=(corner[0] - 0.5, corner[1] - 0.6)), corner

    world, corner = world_with_cell(r - 0.0003)
    cell = box(corner[0], corner[1] - 0.1, corner[0] + 0.1, corner[1])
    assert not any(placed(WIDE, pose).intersects(cell) for pose in path)          # no sample touches it
    assert not placed(WIDE, path[k]).union(placed(WIDE, path[k + 1])).convex_hull.intersects(cell)
    pose_m = centre + radius * np.array([math.sin(phi_m), -math.cos(phi_m)])
    assert placed(WIDE, (*pose_m, phi_m)).intersects(cell)                         # the body in between does
    assert check(path, world=world, goal=goal) == []                               # a point robot clears it
    found = check(path, world=world, goal=goal, footprint=WIDE)
    assert kinds(found) == {"occupied"} and k in [v.index for v in found]
    assert all(abs(v.index - k) <= 1 for v in found)
    # 3 mm further out (beyond the tolerance) the sweep misses it.
    assert check(path, world=world_with_cell(r + 0.003)[0], goal=goal, footprint=WIDE) == []


def test_footprint_leaving_the_bounds_while_the_reference_point_stays_inside():
    path = straight(1.0, 0.2, 0.0, 8.0)                           # 0.2 m from the lower edge
    assert check(path, start=(1.0, 0.2, 0.0), goal=(9.0, 0.2)) == []
    assert check(path, start=(1.0, 0.2, 0.0), goal=(9.0, 0.2), footprint=NARROW) == []
    found = check(path, start=(1.0, 0.2, 0.0), goal=(9.0, 0.2), footprint=WIDE)
    assert kinds(found) == {"bounds"} and len(found) == len(path) - 1
    assert "footprint swept between points 0 and 1" in found[0].detail
    # The rear overhang: starting 0.1 m from the left edge with 0.2 m behind the reference point.
    assert kinds(check(straight(0.1, 1.0, 0.0, 8.0), start=(0.1, 1.0, 0.0), goal=(8.1, 1.0),
                       footprint=WIDE)) == {"bounds"}


def test_footprint_needs_headings():
    found = check(GOOD[:, :2], footprint=WIDE)
    assert kinds(found) == {"malformed"} and "heading" in found[0].detail


@pytest.mark.parametrize("footprint", [[(0, 0), (1, 0)], [(0, 0), (1, 0), (1, np.nan)], [(0, 0), (1, 0), (2, 0)],
                                       [(0, 0, 0), (1, 0, 0), (1, 1, 0)], "abc", [[0, 0], [1, 0], ["x", 1]]])
def test_bad_footprint_is_a_value_error(footprint):
    with pytest.raises(ValueError, match="footprint"):
        check(GOOD, footprint=footprint)


# --------------------------------------------------------------------------- reverse gear


def reverse_straight(x, y, theta, length, spacing=SPACING):
    """(N, 3) points backing from (x, y) for length [m], facing theta [rad] throughout."""
    return straight(x, y, theta + math.pi, length, spacing) * [1, 1, 0] + [0, 0, theta]


def reverse_arc(x, y, theta, radius, angle, spacing=SPACING):
    """(N, 3) points backing along a circle from (x, y, theta), the wheel turned left for angle > 0 and
    right for angle < 0 (the centre on that side); the heading changes by -angle [rad]."""
    side = math.copysign(1.0, angle)
    cx, cy = x - side * radius * math.sin(theta), y + side * radius * math.cos(theta)
    n = max(2, int(math.ceil(abs(angle) * radius / spacing)) + 1)
    phi = theta - np.linspace(0.0, angle, n)
    return np.column_stack([cx + side * radius * np.sin(phi), cy - side * radius * np.cos(phi), phi])


def three_point_turn(radius=0.6, duplicate_cusps=False):
    """Forward left arc, reverse right arc, forward left arc, 60 degrees each, from (5, 3, 0)."""
    a = arc(5.0, 3.0, 0.0, radius, math.pi / 3)
    b = reverse_arc(*a[-1], radius, -math.pi / 3)
    c = arc(*b[-1], radius, math.pi / 3)
    path = np.vstack([a, b, c]) if duplicate_cusps else chain(a, b, c)
    return path, (len(a), len(b), len(c))


def test_backing_straight_is_reverse_unless_allowed():
    path = reverse_straight(3.0, 1.0, 0.0, 1.0)
    assert path[-1, 0] == pytest.approx(2.0) and (path[:, 2] == 0.0).all()
    found = check(path, start=(3.0, 1.0, 0.0), goal=(2.0, 1.0))
    assert kinds(found) == {"reverse"} and len(found) == len(path) - 1
    assert check(path, start=(3.0, 1.0, 0.0), goal=(2.0, 1.0), allow_reverse=True) == []
    assert check(path, start=(3.0, 1.0, 0.0), goal=(2.0, 1.0), allow_reverse=True, footprint=WIDE,
                 max_curvature_rate=3.0) == []
    assert (path_directions(path) == -1).all() and count_cusps(path) == 0
    assert (path_directions(GOOD) == 1).all() and count_cusps(GOOD) == 0


def test_three_point_turn_is_valid_with_reverse():
    path, (na, nb, nc) = three_point_turn()
    start, goal = tuple(path[0]), tuple(path[-1, :2])
    assert path[-1, 2] == pytest.approx(math.pi)                  # turned round
    expected = np.concatenate([np.ones(na - 1), -np.ones(nb - 1), np.ones(nc - 1)]).astype(int)
    assert path_directions(path).tolist() == expected.tolist()
    assert count_cusps(path) == 2
    assert check(path, start=start, goal=goal, allow_reverse=True) == []
    assert check(path, start=start, goal=goal, allow_reverse=True, max_curvature_rate=3.0, footprint=WIDE) == []
    # Forward only, the reverse arc is flagged (and the doubling back at the cusps).
    assert {"reverse", "curvature"} <= kinds(check(path, start=start, goal=goal))


def test_three_point_turn_with_each_cusp_point_given_twice():
    path, (na, nb, nc) = three_point_turn(duplicate_cusps=True)
    directions = path_directions(path)
    assert directions[na - 1] == 0 and directions[na + nb - 1] == 0 and (directions != 0).sum() == len(path) - 3
    assert count_cusps(path) == 2
    assert check(path, start=tuple(path[0]), goal=tuple(path[-1, :2]), allow_reverse=True,
                 max_curvature_rate=3.0) == []


def test_cusp_on_a_straight_line():
    path = chain(straight(1.0, 1.0, 0.0, 2.0), reverse_straight(3.0, 1.0, 0.0, 1.0))
    assert count_cusps(path) == 1
    assert check(path, goal=(2.0, 1.0), allow_reverse=True, max_curvature_rate=3.0) == []
    assert "curvature" in kinds(check(path[:, :2], goal=(2.0, 1.0), allow_reverse=True))   # no headings: no cusp


def test_reverse_arc_tighter_than_the_minimum_radius():
    path = chain(straight(1.0, 1.0, 0.0, 2.0), reverse_arc(3.0, 1.0, 0.0, 0.3, math.pi / 2))
    assert count_cusps(path) == 1 and (path_directions(path)[40:] == -1).all()
    found = check(path, goal=tuple(path[-1, :2]), allow_reverse=True)
    assert "curvature" in kinds(found)
    assert all(v.index > 40 for v in found if v.kind == "curvature")   # on the arc, not at the cusp
    ok = chain(straight(1.0, 1.0, 0.0, 2.0), reverse_arc(3.0, 1.0, 0.0, RHO, math.pi / 2))
    assert check(ok, goal=tuple(ok[-1, :2]), allow_reverse=True) == []


def test_heading_flipped_at_a_cusp_is_a_turn_on_the_spot():
    # Forward along +x, then back along -x facing -x: the points double back like a cusp, but the
    # heading jumps by pi instead of staying put.
    path = chain(straight(1.0, 1.0, 0.0, 2.0), straight(3.0, 1.0, math.pi, 1.0))
    found = check(path, goal=(2.0, 1.0), allow_reverse=True)
    assert "heading" in kinds(found) and 39 <= min(v.index for v in found if v.kind == "heading") <= 40
    # Flipped while standing at the cusp point.
    path = np.vstack([straight(1.0, 1.0, 0.0, 2.0), straight(3.0, 1.0, math.pi, 1.0)])
    assert "heading" in kinds(check(path, goal=(2.0, 1.0), allow_reverse=True))


def test_path_directions_needs_headings():
    for bad in (GOOD[:, :2], [[0.0, 0.0, np.nan], [1.0, 0.0, 0.0]], "x"):
        with pytest.raises(ValueError):
            path_directions(bad)
        with pytest.raises(ValueError):
            count_cusps(bad)
    assert path_directions(GOOD[:1]).shape == (0,) and count_cusps(GOOD[:1]) == 0


# --------------------------------------------------------------------------- several at once


def test_every_violation_is_reported_not_just_the_first():
    world = World((0, 0, 12, 10), [box(3.0, 0.5, 3.5, 1.5), box(7.0, 0.5, 7.5, 1.5)],
                  OccupancyGrid(np.pad(np.full((1, 1), 100, dtype=np.int8), ((10, 89), (50, 69))),
                                GridGeometry(120, 100, 0.1)))
    path = then_arc(GOOD[:120], 0.3, math.pi / 2)                # ends at x 7.25 m after a tight turn
    path = np.delete(path, np.s_[100:104], axis=0)               # and a gap
    found = validate_path(path, (1.1, 1.0, 0.0), GOAL, 0.45, RHO, world)
    assert kinds(found) >= {"start", "goal", "gap", "curvature", "obstacle", "occupied"}, found
    # Both obstacles are named, each by every segment inside it.
    assert {v.detail.split()[-1] for v in found if v.kind == "obstacle"} == {"0", "1"}
    assert sum(v.kind == "obstacle" for v in found) >= 2 * 9
    assert set(KINDS) >= kinds(found)


# --------------------------------------------------------------------------- independence


def test_validator_shares_no_code_with_the_planner():
    tree = ast.parse(Path(validation.__file__).read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"validation.py imports from its own package: {ast.dump(node)}"
            imported.add(node.module.split(".")[0])
    assert imported <= {"__future__", "math", "dataclasses", "numpy", "shapely"}, imported


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_is_documented(kind):
    assert f"``{kind}``" in validation.__doc__
