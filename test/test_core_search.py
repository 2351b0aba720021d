"""A*, Dijkstra, terrain choices, multiresolution, budgets and typed errors."""

import dataclasses
import math
import threading
import time

import numpy as np
import pytest

from core_helpers import assert_valid, box, region, world_with
from terrain_planner.errors import (GoalInCollision, GoalOutsideMap, GridTooLarge, InvalidInput, NoPathFound,
                                    PlanningCanceled, PlanningTimeout, StartInCollision, StartOutsideMap)
from terrain_planner.grids import GridGeometry
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.terrain import CostGrid, TerrainModel, TerrainRegion, make_polygon
from terrain_planner.world import OccupancyGrid, World

START, GOAL = (1.0, 5.0, 0.0), (10.0, 5.0)


def plan(world, start=START, goal=GOAL, **settings):
    s = PlannerSettings(**settings)
    result = Planner(s).plan(world, start, goal)
    assert_valid(result, world, start, goal, s)
    return result


#: The paper's method alone: no analytic shots, no optimisation, no extra level.
PAPER = dict(paper_mode=True)


def test_open_field_is_ten_straight_steps():
    r = plan(world_with(), **PAPER)
    assert r.length == pytest.approx(8.978, abs=1e-3)
    assert list(r.actions) == [0] * 10
    assert r.generated_states == 31 and r.explored_states == 11
    assert r.travel_time == pytest.approx(r.length)
    assert np.diff(r.times) == pytest.approx(np.full(10, 0.8978), abs=1e-4)
    gaps = np.hypot(*np.diff(r.path[:, :2], axis=0).T)
    assert gaps.max() <= 0.1
    assert not r.shot and r.lattice_length == r.length and np.array_equal(r.lattice_path, r.path)


def test_open_field_by_default_is_one_shot_to_the_goal_point():
    r = plan(world_with())
    assert r.shot and r.words == ["S"] and r.explored_states == 1
    assert r.length == pytest.approx(9.0, abs=1e-9) and r.cost == pytest.approx(9.0, abs=1e-6)
    assert r.path[-1, :2] == pytest.approx(GOAL, abs=1e-9)


def test_dijkstra_explores_far_more_than_a_star():
    astar = plan(world_with(), **PAPER)
    dijkstra = plan(world_with(), heuristic="none", **PAPER)
    assert dijkstra.cost == pytest.approx(astar.cost)
    assert dijkstra.generated_states > 10 * astar.generated_states


WORLDS = {
    "costly block": world_with(regions=[region(6.0, 4, 3.5, 7, 6.5)]),
    "costly band": world_with(regions=[region(2.0, 5, 0, 6, 10)]),
    "obstacle": world_with(obstacles=[box(5, 3.5, 6, 6.5)]),
    "obstacle and mud": world_with(obstacles=[box(5, 4, 6, 10)], regions=[region(3.0, 3, 0, 8, 3)]),
}


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_admissible_heuristic_matches_dijkstra_exactly(name):
    world = WORLDS[name]
    assert plan(world, heuristic="chebyshev", **PAPER).cost == plan(world, heuristic="none", **PAPER).cost


#: How far above Dijkstra's cost the default heuristic may end, per world.  The Dubins wavefront is
#: not a lower bound: under the wall of "obstacle and mud" it misjudges the dip and ends 9 % above.
#: Upper bounds only, so a better heuristic (or the path optimisation) never fails them.
DUBINS_BOUND = {"costly block": 1.05, "costly band": 1.05, "obstacle": 1.05, "obstacle and mud": 1.10}


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_default_heuristic_stays_near_dijkstra(name):
    world = WORLDS[name]
    assert plan(world).cost <= DUBINS_BOUND[name] * plan(world, heuristic="none").cost


def test_detours_round_costly_terrain_when_cheaper():
    for mode in (PAPER, {}):
        r = plan(WORLDS["costly block"], heuristic="none", **mode)
        # The terrain integral samples every 4.5 cm (as the search costs its actions), so an
        # optimised path along the block's edge may clip a corner by less than a sample.
        inside = (r.path[:, 0] > 4.01) & (r.path[:, 0] < 6.99) & (r.path[:, 1] > 3.51) & (r.path[:, 1] < 6.49)
        assert not inside.any()
        assert r.cost == pytest.approx(r.length)


def test_crosses_costly_terrain_when_cheaper():
    r = plan(WORLDS["costly band"], **PAPER)
    assert r.length == pytest.approx(8.978, abs=1e-3)   # straight through: the band spans the map
    assert r.cost == pytest.approx(r.length + 1.0 * 1.0, abs=0.05)  # 1 m of band at t = 2
    r = plan(WORLDS["costly band"])
    assert r.length == pytest.approx(9.0, abs=1e-3)     # straight through, to the goal point
    assert r.cost == pytest.approx(r.length + 1.0 * 1.0, abs=0.05)


def test_a_shot_through_mud_loses_to_the_way_round():
    # A mud band across the straight line, open at the top: the straight shot costs 9 + 9 x 1 m.
    world = world_with(regions=[region(10.0, 5, 0, 6, 7.5)])
    r = plan(world)
    assert r.shot and r.path[-1, :2] == pytest.approx(GOAL, abs=1e-9)
    inside = (r.path[:, 0] > 5.01) & (r.path[:, 0] < 5.99) & (r.path[:, 1] < 7.49)
    assert not inside.any(), "the straight shot through the mud was taken"
    assert r.cost == pytest.approx(r.length, abs=0.05) and r.cost < 9.0 + 9.0 * 1.0


def test_cost_is_normalised_by_the_cheapest_terrain():
    cheap = world_with(default_cost=2.0, regions=[region(4.0, 4, 3.5, 7, 6.5)])
    r = plan(cheap)
    assert r.cost >= r.length - 1e-9


def test_multiresolution_threads_a_gap_the_coarse_lattice_cannot():
    world = world_with(bounds=(0, 0, 12, 6), obstacles=[box(6, 0, 6.3, 2.0), box(6, 2.4, 6.3, 6)])
    with pytest.raises(NoPathFound):
        Planner(PlannerSettings(max_resolution=1, **PAPER)).plan(world, (1, 3, 0), (10, 3))
    r = plan(world, start=(1, 3, 0), goal=(10, 3), max_resolution=3, **PAPER)
    assert r.resolution == 2
    assert [lv["found"] for lv in r.levels] == [False, True]
    assert [lv["outcome"] for lv in r.levels] == ["NO_PATH", "path"]
    # The failed level keeps its own statistics: the same as a plan that stops at level 1.
    with pytest.raises(NoPathFound) as only_one:
        Planner(PlannerSettings(max_resolution=1, **PAPER)).plan(world, (1, 3, 0), (10, 3))
    failed = r.levels[0]
    assert failed["explored"] == only_one.value.explored_states > 0
    assert failed["generated"] == only_one.value.generated_states > failed["explored"]
    assert failed["cost"] is None and failed["time"] > 0
    assert only_one.value.levels[0]["explored"] == failed["explored"]
    assert r.explored_states == sum(lv["explored"] for lv in r.levels)
    assert r.generated_states == sum(lv["generated"] for lv in r.levels)
    assert r.levels[1]["explored"] > 0 and r.levels[1]["cost"] == r.cost


def test_anytime_keeps_the_cheapest_level():
    world = world_with(obstacles=[box(5, 3.0, 6, 7.0)])
    first = plan(world, max_resolution=3, **PAPER)
    anytime = plan(world, max_resolution=3, anytime=True, max_planning_time=30.0, **PAPER)
    assert len(anytime.levels) == 3
    assert anytime.cost <= first.cost
    assert anytime.cost == min(lv["cost"] for lv in anytime.levels if lv["found"])


def test_goal_heading_is_met():
    goal = (10.0, 5.0, math.pi / 2)
    s = PlannerSettings(goal_heading=True, goal_heading_tolerance=0.2, max_resolution=2)
    r = Planner(s).plan(world_with(), START, goal)
    assert_valid(r, world_with(), START, goal, s)
    assert r.shot  # the path ends on the goal pose itself
    assert r.path[-1] == pytest.approx(goal, abs=1e-9)
    lattice = Planner(dataclasses.replace(s, **PAPER)).plan(world_with(), START, goal)
    assert abs(math.remainder(lattice.path[-1, 2] - math.pi / 2, 2 * math.pi)) <= 0.2 + 1e-9


def test_occupancy_grid_paths_avoid_occupied_cells():
    geometry = GridGeometry(240, 200, 0.05, (0.0, 0.0))
    data = np.zeros((200, 240), dtype=np.int8)
    data[60:140, 100:120] = 100      # a 1 x 4 m block in the way
    data[0:200, 170:174] = -1        # unknown strip: forbidden below
    world = World(None, occupancy=OccupancyGrid(data, geometry), allow_unknown=True)
    s = PlannerSettings()
    r = Planner(s).plan(world, START, GOAL)
    assert_valid(r, world, START, GOAL, s)
    strict = World(None, occupancy=OccupancyGrid(data, geometry), allow_unknown=False)
    with pytest.raises(NoPathFound):
        Planner(PlannerSettings(max_resolution=1)).plan(strict, START, GOAL)


def test_expansion_budget_raises():
    with pytest.raises(PlanningTimeout, match="expansion budget"):
        Planner(PlannerSettings(max_iterations=5, heuristic="none", **PAPER)).plan(world_with(), START, GOAL)


def big_world():
    """60 x 60 m where the goal (59, 1) is walled in: every level searches everything, so budgets
    and cancels always find the planner still running, however fast it gets."""
    rng = np.random.default_rng(3)
    return world_with(bounds=(0, 0, 60, 60),
                      regions=[region(float(rng.uniform(1.5, 4)), *xy, *(xy + 4)) for xy in rng.uniform(0, 55, (20, 2))],
                      obstacles=[box(30, 0, 31, 58), box(57, 0, 58, 3.5), box(57, 3, 60, 3.5)])


@pytest.mark.parametrize("budget", [0.05, 0.3])
def test_time_budget_raises_within_bounds(budget):
    settings = PlannerSettings(max_planning_time=budget, max_resolution=6, heuristic="none")
    world = big_world()  # building the world is not part of the plan's budget
    cpu = time.thread_time()
    with pytest.raises(PlanningTimeout, match="time budget"):
        Planner(settings).plan(world, (1, 1, 0), (59, 1))
    # The budget is wall time, so the planning thread can have used no more CPU than that, however
    # loaded the machine; the wall-clock overrun is measured by make soak.
    assert time.thread_time() - cpu <= budget + 0.05


class CancelAfterChecks:
    """A cancel event set by another thread once the planner has asked it ``checks`` times.

    The planner asks ``is_set()`` at every budget check (every state, every wavefront pass), so the
    cancel lands in the middle of the search however fast or loaded the machine, where a timer's
    wall-clock delay could land before the search has begun or after it has ended.
    """

    def __init__(self, checks, planning_thread):
        self.event = threading.Event()
        self.asked = 0
        self.checks = checks
        self.underway = threading.Event()        # the planner has asked `checks` times
        self.clock = time.pthread_getcpuclockid(planning_thread.ident)
        self.cpu_at_cancel = None                # the planning thread's CPU time when set [s]
        self.canceller = threading.Thread(target=self._cancel, daemon=True)
        self.canceller.start()

    def _cancel(self):
        if self.underway.wait(60.0):             # the wall-clock timeout only ends a stuck test
            self.cpu_at_cancel = time.clock_gettime(self.clock)
            self.event.set()

    def is_set(self):
        self.asked += 1
        if self.asked == self.checks:
            self.underway.set()
        return self.event.is_set()


def test_cancel_from_another_thread_stops_quickly():
    world = big_world()
    cancel = CancelAfterChecks(2000, threading.current_thread())
    clock = time.pthread_getcpuclockid(threading.get_ident())
    with pytest.raises(PlanningCanceled) as info:
        Planner(PlannerSettings(max_planning_time=30, max_resolution=6, heuristic="none")).plan(
            world, (1, 1, 0), (59, 1), cancel=cancel)
    cancel.canceller.join(5.0)
    assert cancel.cpu_at_cancel is not None and cancel.asked > 2000
    assert info.value.explored_states >= 1000    # it was cancelled while searching
    # CPU the planning thread spent after the cancel: a budget check comes every state or wavefront pass.
    assert time.clock_gettime(clock) - cancel.cpu_at_cancel < 0.05


BAD = [
    (StartOutsideMap, dict(start=(-1, 5, 0))),
    (GoalOutsideMap, dict(goal=(13, 5))),
    (StartInCollision, dict(start=(5.5, 5, 0))),
    (GoalInCollision, dict(goal=(5.2, 4.8))),
    (InvalidInput, dict(start=(float("nan"), 5, 0))),
    (InvalidInput, dict(goal=(10, float("inf")))),
    (InvalidInput, dict(start=(1, 5))),
]


@pytest.mark.parametrize("error,change", BAD, ids=[f"{e.__name__}-{sorted(c)[0]}" for e, c in BAD])
def test_bad_requests_raise_typed_errors(error, change):
    world = world_with(obstacles=[box(5, 4, 6, 6)])
    args = dict(start=START, goal=GOAL) | change
    with pytest.raises(error) as info:
        Planner().plan(world, args["start"], args["goal"])
    assert str(info.value)  # a message a user can act on


BAD_INPUTS = {
    "two-point polygon": lambda: make_polygon([[0, 0], [1, 1]], "p"),
    "self-intersecting polygon": lambda: make_polygon([[0, 0], [1, 1], [1, 0], [0, 1]], "p"),
    "NaN vertex": lambda: make_polygon([[0, 0], [1, float("nan")], [1, 0]], "p"),
    "zero area polygon": lambda: make_polygon([[0, 0], [1, 1], [2, 2]], "p"),
    "negative cost": lambda: TerrainModel([TerrainRegion(make_polygon([[0, 0], [1, 0], [1, 1]], "p"), -1.0)]),
    "zero default cost": lambda: TerrainModel(default_cost=0.0),
    "cost grid wrong size": lambda: TerrainModel(cost_grid=CostGrid(np.ones((3, 4)), GridGeometry(3, 3, 0.1))),
    "cost grid NaN": lambda: TerrainModel(cost_grid=CostGrid(np.full((3, 3), np.nan), GridGeometry(3, 3, 0.1))),
    "zero resolution": lambda: GridGeometry(3, 3, 0.0),
    "occupancy wrong size": lambda: World(None, occupancy=OccupancyGrid(np.zeros((2, 2)), GridGeometry(3, 3, 0.1))),
    "inverted bounds": lambda: World((0, 0, -1, 5)),
    "unknown heuristic": lambda: PlannerSettings(heuristic="astar"),
    "negative time budget": lambda: PlannerSettings(max_planning_time=-1.0),
    "zero resolution levels": lambda: PlannerSettings(max_resolution=0),
}


@pytest.mark.parametrize("name", sorted(BAD_INPUTS))
def test_invalid_input_is_rejected_before_planning(name):
    with pytest.raises(InvalidInput):
        BAD_INPUTS[name]()


def test_warm_replan_reuses_the_heuristic():
    world = WORLDS["obstacle and mud"]
    planner = Planner()
    cold = planner.plan(world, START, GOAL)
    warm = planner.plan(world, (2.0, 2.0, 0.5), GOAL)
    assert cold.heuristic_time > 0 and warm.heuristic_time == 0.0
    assert_valid(warm, world, (2.0, 2.0, 0.5), GOAL, planner.settings)
    # The same world object and goal reuse it; another world (even an equal one) or goal does not.
    assert planner.plan(world, START, GOAL).heuristic_time == 0.0
    assert planner.plan(world_with(), START, GOAL).heuristic_time > 0
    assert planner.plan(world, START, (GOAL[0], GOAL[1] - 1.0)).heuristic_time > 0


def test_terrain_cost_ratio_beyond_the_supported_range_is_refused():
    from terrain_planner.terrain import MAX_COST_RATIO, TerrainModel

    TerrainModel([region(MAX_COST_RATIO, 1, 1, 2, 2)])  # the limit itself is fine
    with pytest.raises(InvalidInput, match="ratio"):
        TerrainModel([region(10 * MAX_COST_RATIO, 1, 1, 2, 2)])
    with pytest.raises(InvalidInput, match="impassable"):
        TerrainModel([region(1e-3, 1, 1, 2, 2)], default_cost=1e4)


def test_a_level_whose_grid_is_too_big_is_not_tried():
    # 60 x 60 m: level 1 has 67 x 67 x 4 = 17,956 states, level 2 four times... over this cap.
    world = big_world()
    settings = PlannerSettings(max_resolution=3, max_grid_states=20_000, heuristic="none")
    with pytest.raises(GridTooLarge, match="resolution 2 needs a grid of .* more than max_grid_states"):
        Planner(settings).plan(world, (1, 1, 0), (59, 1))   # the goal is walled in: i = 1 fails
    with pytest.raises(InvalidInput, match="max_grid_states"):
        PlannerSettings(max_grid_states=0)


def test_a_u_turn_too_tight_for_clothoids_keeps_the_dubins_path_and_says_so():
    # The end of a dead-end corridor 3 mm larger, each way, than a Dubins U-turn: a semicircle of
    # radius rho fits, a clothoid turn (whose circle's centre lies beyond rho, and which needs room
    # ahead to wind up the steering) does not.
    rho = PlannerSettings().vehicle.min_turning_radius
    world = world_with(bounds=(0, 0, 3 + rho + 0.003, 2 * rho + 0.003))
    start, goal = (3.0, 0.0015, 0.0), (0.5, 0.0015 + 2 * rho)
    s = PlannerSettings()
    r = Planner(s).plan(world, start, goal)
    assert_valid(r, world, start, goal, s)
    assert not r.continuous_curvature and "too tight a place for the clothoids" in r.curvature_note
    # With 20 cm more ahead and 5 cm more across, the same U-turn is continuous in curvature.
    roomy = world_with(bounds=(0, 0, 3 + rho + 0.2, 2 * rho + 0.05))
    start, goal = (3.0, 0.025, 0.0), (0.5, 0.025 + 2 * rho)
    ok = Planner(s).plan(roomy, start, goal)
    assert ok.continuous_curvature and not ok.curvature_note
    assert ok.length > r.length   # clothoids cost a little length


def test_a_start_inside_the_goal_square_drives_to_the_goal_point():
    # Found by the node's cancel test: the lattice path is empty there, and the optimiser and the
    # clothoid rebuild once raised on an empty chain.
    world = world_with()
    start, goal = (9.8, 5.0, math.pi / 2), (10.0, 5.2)
    r = plan(world, start=start, goal=goal)
    assert r.shot and r.path[-1, :2] == pytest.approx(goal, abs=1e-9) and r.length > 0
    lattice = Planner(PlannerSettings(**PAPER)).plan(world, start, goal)   # one state: nothing to validate
    assert lattice.length == 0.0 and len(lattice.states) == 1
