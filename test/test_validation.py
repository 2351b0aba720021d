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
from terrain_planner.planner import Planner, PlannerSettings
from terrain_planner.terrain import CostGrid, TerrainModel
from terrain_planner.validation import KINDS, validate_path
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
