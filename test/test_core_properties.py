"""Property tests on random worlds (hypothesis, fixed seeds, bounded examples).

* Every path the planner returns passes the independent validator, on worlds of obstacle polygons,
  terrain polygons, occupancy grids (occupied and unknown cells) and cost grids (impassable cells).
* The reported cost is the path's cost: recomputed here from the regions and cells themselves.
* Admissible heuristic vs Dijkstra: see :func:`test_admissible_heuristic_against_dijkstra` for what
  holds and what does not on this lattice.
* Planning stops within 50 ms of its time budget.
"""

import math
import time

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from core_helpers import assert_valid, box, region, world_with
from terrain_planner.errors import PlannerError, PlanningTimeout
from terrain_planner.grids import GridGeometry
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.terrain import CostGrid, TerrainModel
from terrain_planner.validation import count_cusps, path_directions, validate_path
from terrain_planner.vehicle import VehicleParams
from terrain_planner.world import OccupancyGrid, World, path_cost as core_path_cost

coord = st.floats(0.5, 11.5)
OCC = GridGeometry(120, 100, 0.1)        # occupancy layer: 12 x 10 m at 0.1 m
COSTS = GridGeometry(12, 10, 1.0)        # cost grid: 12 x 10 m at 1 m


@st.composite
def rects(draw, min_size, max_size):
    """(x0, y0, x1, y1) [m] inside the 12 x 10 m world."""
    x, y = draw(coord), draw(st.floats(0.5, 9.5))
    w, h = draw(st.floats(min_size, max_size)), draw(st.floats(min_size, max_size))
    return x, y, min(x + w, 12.0), min(y + h, 10.0)


@st.composite
def endpoints(draw):
    start = (draw(st.floats(0.5, 4)), draw(st.floats(0.5, 9.5)), draw(st.floats(-3.14, 3.14)))
    goal = (draw(st.floats(8, 11.5)), draw(st.floats(0.5, 9.5)))
    return start, goal


@st.composite
def worlds(draw):
    """Obstacle polygons and terrain polygons only."""
    obstacles = [box(*r) for r in draw(st.lists(rects(0.2, 2.5), max_size=4))]
    regions = [region(draw(st.floats(1.1, 6.0)), *r) for r in draw(st.lists(rects(0.5, 4.0), max_size=4))]
    world = world_with(obstacles=obstacles, regions=regions)
    return (world,) + draw(endpoints())


@st.composite
def grid_worlds(draw):
    """Everything: polygons, an occupancy grid with occupied and unknown cells, a cost grid with
    impassable cells, and a random allow_unknown.  The start and goal are kept clear (0.3 m round
    them) so that most examples plan rather than stop at a collision check."""
    start, goal = draw(endpoints())
    clear = [shapely.Point(p[:2]).buffer(0.3) for p in (start, goal)]
    obstacles = [b for b in (box(*r) for r in draw(st.lists(rects(0.2, 1.5), max_size=2)))
                 if not any(b.intersects(c) for c in clear)]
    regions = [region(draw(st.floats(1.1, 4.0)), *r) for r in draw(st.lists(rects(0.5, 3.0), max_size=2))]
    data = np.zeros((OCC.height, OCC.width), dtype=np.int8)
    for value in (100, -1, 70, 30):                  # occupied, unknown, above and below threshold
        for x0, y0, x1, y1 in draw(st.lists(rects(0.1, 1.5), max_size=3)):
            data[int(y0 * 10):int(math.ceil(y1 * 10)), int(x0 * 10):int(math.ceil(x1 * 10))] = value
    costs = np.array(draw(st.lists(st.sampled_from([1.0] * 6 + [1.5, 3.0, math.inf]),
                                   min_size=COSTS.width * COSTS.height, max_size=COSTS.width * COSTS.height)))
    costs = costs.reshape(COSTS.height, COSTS.width)
    for x, y, *_ in (start, goal):
        data[max(0, int((y - 0.3) * 10)):int((y + 0.3) * 10) + 1, max(0, int((x - 0.3) * 10)):int((x + 0.3) * 10) + 1] = 0
        costs[int(y), int(x)] = min(costs[int(y), int(x)], 3.0)
    allow_unknown = draw(st.booleans())
    default_cost = draw(st.sampled_from([1.0, 2.0]))
    terrain = TerrainModel(regions, CostGrid(costs, COSTS), default_cost)
    world = World((0, 0, 12, 10), obstacles, OccupancyGrid(data, OCC), allow_unknown=allow_unknown,
                  terrain=terrain)
    return world, allow_unknown, default_cost, start, goal


COMMON = dict(deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

# Each property below is run inside a plain test that counts the examples on which the property
# was really checked (a path found, costs compared, ...) and fails when fewer than the test's floor
# did: a property that holds only because planning failed everywhere tests nothing.  The examples
# are fixed (@seed, derandomize, and no "local constants": test/conftest.py), so each count is the
# same on every run, alone or in the full suite; the floors sit a little under the counts measured,
# so that a small change of the planner does not trip them but a broken one (every plan failing) does.
# Floors, and (in the comments) the counts measured at 288460b.
FLOOR_EVERY = 19                # of 25: 24 found a path with each of dubins, chebyshev and none
FLOOR_GRIDS = 24                # of 30: 30
FLOOR_ADMISSIBLE = 18           # of 25: 23 found a path with both at the same level
FLOOR_OPTIMISED = 22            # of 30: 27
FLOOR_OPTIMISED_GRIDS = 18      # of 25: 23
FLOOR_CONTINUOUS = 18           # of 30: 22 found a path continuous in curvature
FLOOR_FOOTPRINT = {"dubins": 14, "reeds_shepp": 14}   # of 20 drawn for each: 17 and 18
# Only 2 of the 18 Reeds-Shepp paths reverse, so the reverse cost rules are checked on those 2:
# the floor is the count itself, and a planner change that reverses less must say so here.
FLOOR_REVERSING = 2


def at_least(cases, floor, what):
    """Fail unless ``floor`` or more examples ``what`` (the property was checked on them)."""
    assert len(cases) >= floor, (f"only {len(cases)} examples {what}, fewer than the floor of {floor}: "
                                 "the property was barely tested")
    print(f"{len(cases)} examples {what} (floor {floor})")


def _plan(world, start, goal, heuristic, **kwargs):
    """The result, or the PlannerError's class.  The budget is far beyond any of these plans, so that
    a loaded machine cannot turn a path into a TIMEOUT and lower a floor's count (9 of 13 once, in a
    fresh clone's CI run beside other test runs, with 10 s)."""
    s = PlannerSettings(heuristic=heuristic, max_resolution=2, max_planning_time=60.0, **kwargs)
    try:
        return Planner(s).plan(world, start, goal), s
    except PlannerError as exc:
        return type(exc), s


def path_cost(world, default_cost, path, spacing=0.005):
    """Integral of the normalised terrain cost along ``path`` [m], recomputed from the world's
    regions and cost grid (not the planner's terrain code), and the sum of the cost jumps met.

    ``default_cost`` is the raw default the world was built with.  As documented: the highest cost
    covering a point wins, the default applies where nothing does, and every cost is divided by the
    cheapest one present."""
    xy = np.asarray(path)[:, :2]
    seg = np.diff(xy, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    n = np.maximum(1, np.ceil(lengths / spacing).astype(int))
    owner = np.repeat(np.arange(len(seg)), n)
    frac = (np.concatenate([np.arange(k) for k in n]) + 0.5) / n[owner]
    mid = xy[owner] + seg[owner] * frac[:, None]
    terrain = world.terrain
    raw = np.full(len(mid), -np.inf)
    cheapest = [default_cost]
    for r in terrain.regions:
        raw = np.where(shapely.intersects_xy(r.polygon, mid[:, 0], mid[:, 1]), np.maximum(raw, r.cost), raw)
        cheapest.append(r.cost)
    grid = terrain.cost_grid
    if grid is not None:
        g = grid.geometry
        col = np.floor((mid[:, 0] - g.origin[0]) / g.resolution).astype(int)
        row = np.floor((mid[:, 1] - g.origin[1]) / g.resolution).astype(int)
        inside = (col >= 0) & (col < g.width) & (row >= 0) & (row < g.height)
        cell = np.full(len(mid), -np.inf)
        cell[inside] = grid.costs[row[inside], col[inside]]
        raw = np.maximum(raw, cell)
        finite = grid.costs[np.isfinite(grid.costs)]
        if finite.size:
            cheapest.append(float(finite.min()))
    t = np.where(raw == -np.inf, default_cost, raw) / min(cheapest)
    ds = lengths[owner] / n[owner]
    return float((t * ds).sum()), float(np.abs(np.diff(t)).sum())


def check_cost(result, world, default_cost=1.0):
    """The reported cost equals the recomputed one, up to where the planner's 5 cm samples fall at
    cost boundaries (each jump of size d can shift the integral by d x 5 cm) and the chords of the
    sampled path being shorter than its arcs (by (5 cm / rho)^2 / 24 < 0.04 %)."""
    recomputed, jumps = path_cost(world, default_cost, result.path)
    assert math.isfinite(result.cost) and result.cost >= result.length - 1e-6
    # The core's own path_cost (the planner's terrain code) agrees with this independent one.
    assert abs(core_path_cost(world, result.path) - recomputed) <= 1e-3 * recomputed + 0.05 * jumps + 1e-6
    assert abs(result.cost - recomputed) <= 1e-3 * result.cost + 0.05 * jumps + 1e-6, (result.cost, recomputed)


def test_every_returned_path_is_valid():
    found = {"dubins": [], "chebyshev": [], "none": []}

    @seed(20261213)
    @settings(max_examples=25, **COMMON)
    @given(worlds())
    def prop(case):
        world, start, goal = case
        results = {}
        for heuristic in ("dubins", "chebyshev", "none"):
            results[heuristic], s = _plan(world, start, goal, heuristic)
            if not isinstance(results[heuristic], type):
                assert_valid(results[heuristic], world, start, goal, s)
                check_cost(results[heuristic], world)
                found[heuristic].append(case)
        # Where Dijkstra finds a path, so does every heuristic (all search the same lattice to exhaustion).
        if not isinstance(results["none"], type):
            assert not isinstance(results["chebyshev"], type)
            assert not isinstance(results["dubins"], type) or results["dubins"] is PlanningTimeout

    prop()
    for heuristic, cases in found.items():
        at_least(cases, FLOOR_EVERY, f"found a path with heuristic {heuristic!r}")


def test_paths_on_occupancy_and_cost_grids_are_valid():
    found = []

    @seed(20261214)
    @settings(max_examples=30, **COMMON)
    @given(grid_worlds(), st.sampled_from(["dubins", "chebyshev", "manhattan"]))
    def prop(case, heuristic):
        world, allow_unknown, default_cost, start, goal = case
        result, s = _plan(world, start, goal, heuristic)
        if isinstance(result, type):
            return
        problems = validate_path(result.path, start, goal, result.goal_half_width, s.vehicle.min_turning_radius,
                                 world, allow_unknown=allow_unknown)
        assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)
        check_cost(result, world, default_cost)
        found.append(case)

    prop()
    at_least(found, FLOOR_GRIDS, "found a path")


# Measured on 138 random worlds of worlds() (seeded numpy, max_resolution 2, same level found): the
# chebyshev cost / Dijkstra cost ratio ranged 0.80 .. 1.077; Dijkstra is NOT a lower bound here, and
# neither is chebyshev's.  See the test's docstring.  Hypothesis's own examples later found 1.105
# (start (2.25, 5, 1.25), goal (8, 2)), so the guard allows 15 %.
ADMISSIBLE_SLACK = 0.15


def test_admissible_heuristic_against_dijkstra():
    """What holds between A* with the admissible ``chebyshev`` heuristic and Dijkstra (``none``).

    The issue asks that with an admissible heuristic the cost *equal* Dijkstra's on the same
    lattice.  That holds for textbook A* over a graph, but this search keeps at most one state per
    (cell, heading) and drops later arrivals that are not cheaper: the first equal-or-better arrival
    wins, and A* and Dijkstra meet arrivals in different orders, so they keep different states and
    find different paths.  Neither is optimal over all lattice paths; either may be cheaper (the open
    field from (1, 1, 0) to (8, 5): chebyshev 8.98 m, Dijkstra 9.88 m).  What we assert:

    * both find a path, or neither does (each searches the reachable cells to exhaustion);
    * both reported costs are the true costs of their paths (:func:`check_cost`);
    * chebyshev's cost is at most ``1 + ADMISSIBLE_SLACK`` times Dijkstra's.  This is an observed
      bound (worst 7.7 % over 138 random worlds, 10.5 % in one of hypothesis's), not a theorem: a
      regression guard against a broken heuristic or cost, not proof of optimality.
    """
    compared = []

    @seed(20261215)
    @settings(max_examples=25, **COMMON)
    @given(worlds())
    def prop(case):
        world, start, goal = case
        astar, s = _plan(world, start, goal, "chebyshev", paper_mode=True)   # the lattice's property
        dijkstra, _ = _plan(world, start, goal, "none", paper_mode=True)
        assert isinstance(astar, type) == isinstance(dijkstra, type), (astar, dijkstra)
        if isinstance(astar, type):
            assert astar is dijkstra
            return
        check_cost(astar, world)
        check_cost(dijkstra, world)
        if astar.resolution == dijkstra.resolution:
            assert astar.cost <= dijkstra.cost * (1 + ADMISSIBLE_SLACK), (astar.cost, dijkstra.cost)
            compared.append(case)

    prop()
    at_least(compared, FLOOR_ADMISSIBLE, "found a path with both, at the same level (costs compared)")


def check_optimised(result, world, start, goal, s, default_cost=1.0, allow_unknown=True):
    """What path optimisation promises, checked independently of it."""
    for path in (result.path, result.lattice_path):
        heading = goal[2] if s.goal_heading else None
        problems = validate_path(path, start, goal, result.goal_half_width, s.vehicle.min_turning_radius, world,
                                 allow_unknown=allow_unknown, goal_heading=heading,
                                 goal_heading_tolerance=s.goal_heading_tolerance)
        assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)
    check_cost(result, world, default_cost)
    assert result.cost <= result.lattice_cost + 1e-9 and result.length <= result.lattice_length * 1.5
    assert result.path[0] == pytest.approx(start, abs=1e-9)
    if result.shot:  # the path ends on the goal point (and heading) itself
        assert math.dist(result.path[-1, :2], goal[:2]) <= 0.01
        if s.goal_heading:
            assert abs(math.remainder(result.path[-1, 2] - goal[2], 2 * math.pi)) <= 1e-6


def test_optimised_paths_keep_their_promises():
    found = []

    @seed(20261216)
    @settings(max_examples=30, **COMMON)
    @given(worlds(), st.booleans(), st.floats(-3.14, 3.14))
    def prop(case, use_heading, goal_heading):
        world, start, goal = case
        goal = (*goal, goal_heading) if use_heading else goal
        result, s = _plan(world, start, goal, "dubins", goal_heading=use_heading, goal_heading_tolerance=0.3,
                          continuous_curvature=False)
        if not isinstance(result, type):
            check_optimised(result, world, start, goal, s)
            found.append(case)

    prop()
    at_least(found, FLOOR_OPTIMISED, "found a path")


def test_optimised_paths_on_grids_keep_their_promises():
    found = []

    @seed(20261217)
    @settings(max_examples=25, **COMMON)
    @given(grid_worlds())
    def prop(case):
        world, allow_unknown, default_cost, start, goal = case
        result, s = _plan(world, start, goal, "dubins", continuous_curvature=False)
        if not isinstance(result, type):
            check_optimised(result, world, start, goal, s, default_cost, allow_unknown)
            found.append(case)

    prop()
    at_least(found, FLOOR_OPTIMISED_GRIDS, "found a path")


def test_continuous_curvature_paths_pass_the_curvature_check():
    """By default the path is continuous in curvature, or says why not; either way it is valid, and
    a continuous one passes the validator's curvature-rate check (a Dubins one would not)."""
    continuous = []

    @seed(20261218)
    @settings(max_examples=30, **COMMON)
    @given(st.one_of(worlds().map(lambda c: (c[0], True, 1.0, c[1], c[2])), grid_worlds()))
    def prop(case):
        world, allow_unknown, default_cost, start, goal = case
        result, s = _plan(world, start, goal, "dubins")
        if isinstance(result, type):
            return
        sigma = s.vehicle.curvature_rate
        rate = sigma if result.continuous_curvature else None
        problems = validate_path(result.path, start, goal, result.goal_half_width, s.vehicle.min_turning_radius,
                                 world, allow_unknown=allow_unknown, max_curvature_rate=rate)
        assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)
        check_cost(result, world, default_cost)
        if result.continuous_curvature:
            kappa = result.curvature
            assert np.abs(kappa).max() <= 1 / s.vehicle.min_turning_radius + 1e-9
            ds = np.hypot(*np.diff(result.path[:, :2], axis=0).T)
            # ds: chords, a hair short of arcs
            assert (np.abs(np.diff(kappa)) <= sigma * ds * (1 + 1e-3) + 1e-9).all()
            continuous.append(case)
        else:
            assert result.curvature_note

    prop()
    # The floor counts continuous paths: the curvature-rate checks above run on those only.
    at_least(continuous, FLOOR_CONTINUOUS, "found a path continuous in curvature")


@seed(7)
@settings(max_examples=25, **COMMON)
@given(worlds(), st.floats(0.005, 0.08))
def test_planning_never_overruns_its_time_budget(case, budget):
    """The budget is wall-clock; a share of the machine's CPU is not this test's to control, so the
    overrun is measured in the planning thread's own CPU time: it grows only with work done past
    the deadline (an unchecked loop), not with time spent descheduled.  ``make soak`` reports the
    wall-clock overrun over a thousand plans."""
    world, start, goal = case
    s = PlannerSettings(heuristic="none", max_resolution=6, max_planning_time=budget)
    cpu = time.thread_time()
    try:
        Planner(s).plan(world, start, goal)
    except PlannerError as exc:
        assert not isinstance(exc, PlanningTimeout) or "time budget" in str(exc)
    assert time.thread_time() - cpu <= budget + 0.05


#: The TXT-1 outline estimate of config/txt1.yaml [m], rear axle at the origin.
TXT1_FOOTPRINT = ((0.405, 0.18), (0.405, -0.18), (-0.075, -0.18), (-0.075, 0.18))


def check_reverse_cost(result, world, s, default_cost=1.0):
    """The cost is the terrain integral with reverse runs weighted by reverse_penalty, plus one
    change_direction_penalty per cusp, recomputed from the path's own points (the validator's
    directions) and the world's inputs."""
    directions = path_directions(result.path)
    moving = np.flatnonzero(directions != 0)
    assert np.array_equal(result.directions[:-1][moving], directions[moving])
    assert result.cusps == count_cusps(result.path)
    cuts = np.flatnonzero(np.diff(result.directions[:-1])) + 1
    total, jumps = 0.0, 0
    for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, len(result.path) - 1]):
        run_cost, run_jumps = path_cost(world, default_cost, result.path[lo:hi + 1])
        factor = s.reverse_penalty if result.directions[lo] < 0 and s.motion_model == "reeds_shepp" else 1.0
        total += factor * run_cost
        jumps += run_jumps * factor
    if s.motion_model == "reeds_shepp":
        total += s.change_direction_penalty * result.cusps
    assert abs(result.cost - total) <= 1e-3 * result.cost + 0.05 * jumps + 1e-6, (result.cost, total)


def test_footprint_and_reverse_paths_pass_the_validator():
    """With the TXT-1 footprint, forward only or with reverse gear (cheap reversing too, so that
    many paths reverse): every path returned passes the validator's swept-footprint check against
    the world's original inputs (and its reverse rules: reverse steps and cusps only with reverse
    gear), and costs what its pieces say."""
    found = {"dubins": [], "reeds_shepp": []}
    reversing = []

    # One run of the property per motion model, so that each model gets its own examples.
    @seed(20261219)
    @settings(max_examples=20, **COMMON)
    @given(st.one_of(worlds().map(lambda c: (c[0], True, 1.0, c[1], c[2])), grid_worlds()),
           st.booleans(), st.sampled_from([(1.0, 0.0), (1.2, 0.5), (2.0, 1.0), (1.0, 2.0)]))
    def prop(case, use_heading, penalties):
        motion_model = current[0]
        world, allow_unknown, default_cost, start, goal = case
        goal = (*goal, 0.0) if use_heading else goal
        result, s = _plan(world, start, goal, "dubins", vehicle=VehicleParams(footprint=TXT1_FOOTPRINT),
                          motion_model=motion_model, goal_heading=use_heading, goal_heading_tolerance=0.3,
                          reverse_penalty=penalties[0], change_direction_penalty=penalties[1])
        if isinstance(result, type):
            return
        assert result.footprint == TXT1_FOOTPRINT and result.motion_model == motion_model
        problems = validate_path(result.path, start, goal, result.goal_half_width, s.vehicle.min_turning_radius,
                                 world, allow_unknown=allow_unknown, footprint=TXT1_FOOTPRINT,
                                 allow_reverse=motion_model == "reeds_shepp",
                                 goal_heading=goal[2] if use_heading else None,
                                 goal_heading_tolerance=s.goal_heading_tolerance)
        assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)
        if motion_model == "dubins":
            assert result.cusps == 0 and (result.directions > 0).all()
        check_reverse_cost(result, world, s, default_cost)
        if not result.continuous_curvature:  # the optimisation never makes it dearer, gear changes included
            assert result.cost <= result.lattice_cost + 1e-9, (result.cost, result.lattice_cost)
        found[motion_model].append(case)
        if (result.directions < 0).any():
            reversing.append(case)

    current = [None]
    for motion_model in found:
        current[0] = motion_model
        prop()
    for motion_model, cases in found.items():
        at_least(cases, FLOOR_FOOTPRINT[motion_model], f"found a path with motion model {motion_model!r}")
    # The reverse rules and reverse costs are tested only where a path reverses.
    at_least(reversing, FLOOR_REVERSING, "found a path that reverses")
