"""Multi-goal routes (terrain_planner.routes): joined legs, the visiting order, errors, the CLI (no ROS)."""

import dataclasses
import itertools
import json
import math
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from core_helpers import assert_valid, box, world_with
from terrain_planner.steering.dubins import shortest_length_to_point
from terrain_planner.errors import GoalInCollision, InvalidInput, PlanningCanceled
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.routes import (EXACT_GOALS, HEURISTIC_METHOD, MAX_GOALS, cost_matrix, exact_order,
                                    heuristic_order, nearest_neighbour_order, plan_route, route_cost)
from terrain_planner.scenario import load_scenario, scenario_from_dict
from terrain_planner.validation import count_cusps, validate_path

ROOT = Path(__file__).resolve().parents[1]
DEPOT = ROOT / "config" / "scenarios" / "route_depot.yaml"


@pytest.fixture(scope="module")
def depot():
    return load_scenario(DEPOT)


def heading_gap(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def check_route(route, world, start, goals, settings):
    """Legs join exactly, each leg and the whole path pass the validator, and the sums add up."""
    pose = np.asarray(start, dtype=float)
    for leg, g in zip(route.legs, route.order):
        first = leg.path[0]
        assert first[:2] == pytest.approx(pose[:2], abs=1e-9)
        assert heading_gap(first[2], pose[2]) <= 1e-9
        assert_valid(leg, world, tuple(pose), goals[g], settings)
        pose = leg.path[-1]
    last = route.legs[-1]
    problems = validate_path(route.path, start, goals[route.order[-1]][:2], last.goal_half_width,
                             settings.vehicle.min_turning_radius, world, footprint=last.footprint,
                             allow_reverse=last.motion_model == "reeds_shepp")
    assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)
    assert sorted(route.order) == list(range(len(goals)))
    assert route.cost == sum(route.leg_costs)
    assert route.leg_costs == tuple(leg.cost for leg in route.legs)
    assert route.length == pytest.approx(sum(leg.length for leg in route.legs))
    assert len(route.path) == sum(len(leg.path) for leg in route.legs) - (len(route.legs) - 1)
    assert route.directions.shape == (len(route.path),)
    assert route.cusps == count_cusps(route.path)


@pytest.mark.parametrize("paper_mode", [False, True], ids=["default", "paper"])
@pytest.mark.parametrize("optimize", [False, True], ids=["given", "optimised"])
def test_legs_join_into_one_valid_path(depot, paper_mode, optimize):
    settings = dataclasses.replace(depot.settings, paper_mode=paper_mode)
    route = plan_route(Planner(settings), depot.world, depot.start, depot.goals, optimize_order=optimize)
    check_route(route, depot.world, depot.start, depot.goals, settings)
    assert route.planning_time > 0


def test_zigzag_order_is_beaten_and_both_costs_are_recorded(depot):
    planner = Planner(depot.settings)
    given = plan_route(planner, depot.world, depot.start, depot.goals)
    best = plan_route(planner, depot.world, depot.start, depot.goals, optimize_order=True)
    assert given.order == (0, 1, 2, 3, 4) and given.order_method == "given" and given.estimate is None
    assert given.given_order_cost == given.cost
    assert best.order_method == "exact" and best.order == best.candidate_order == (1, 2, 4, 0, 3)
    assert best.given_order_cost == pytest.approx(given.cost)
    assert best.cost == best.candidate_cost < 0.6 * best.given_order_cost
    assert best.estimate.shape == (6, 5)


def test_the_given_order_is_kept_when_it_is_already_best(depot):
    # Top row west to east, round the rack end, bottom row back: the best order, listed as such.
    goals = [depot.goals[k] for k in (1, 2, 4, 0, 3)]
    route = plan_route(Planner(depot.settings), depot.world, depot.start, goals, optimize_order=True)
    assert route.order == (0, 1, 2, 3, 4) and route.order_method == "exact"
    assert route.candidate_order == route.order and route.candidate_cost == route.given_order_cost == route.cost


def test_optimised_order_never_costs_more_than_the_given_one():
    # Random goals round a block: the matrix may misjudge an order; the planned costs decide.
    world = world_with(bounds=(0, 0, 10, 8), obstacles=[box(4.5, 2.5, 5.5, 5.5)])
    start = (1.0, 1.0, 0.0)
    rng = np.random.default_rng(7)
    for _ in range(3):
        goals = [tuple(p) for p in rng.uniform((1.5, 1.0), (9.0, 7.0), size=(4, 2))
                 if not (4.3 <= p[0] <= 5.7 and 2.3 <= p[1] <= 5.7)]
        planner = Planner(PlannerSettings())
        given = plan_route(planner, world, start, goals)
        best = plan_route(planner, world, start, goals, optimize_order=True)
        assert best.given_order_cost == pytest.approx(given.cost)
        assert best.cost <= given.cost + 1e-9
        check_route(best, world, start, goals, planner.settings)


def test_the_matrix_is_the_wavefront_but_never_below_the_exact_bound(depot):
    planner = Planner(depot.settings)
    goals = depot.goals
    e = cost_matrix(planner, depot.world, depot.start, goals)
    rho = depot.settings.vehicle.min_turning_radius
    for j, g in enumerate(goals):
        assert e[0, j] >= shortest_length_to_point(depot.start, g[:2], rho) - 1e-12
        assert e[j + 1, j] == 0
        for i, other in enumerate(goals):
            if i != j:
                assert e[i + 1, j] >= math.dist(other[:2], g[:2]) - 1e-12
    # (4, 6) -> (4, 2) is 4 m as the crow flies; the wavefront goes round the racks.
    assert e[2, 3] > 2.5 * math.dist(goals[1], goals[3])
    # With no wavefront (Dijkstra's zero heuristic) only the bounds are left.
    zero = cost_matrix(Planner(dataclasses.replace(depot.settings, heuristic="none")), depot.world,
                       depot.start, goals)
    assert zero[0, 0] == pytest.approx(shortest_length_to_point(depot.start, goals[0][:2], rho))
    assert zero[2, 3] == pytest.approx(math.dist(goals[1], goals[3]))


def brute_force(estimate):
    n = estimate.shape[1]
    return min(route_cost(estimate, p) for p in itertools.permutations(range(n)))


@pytest.mark.parametrize("n", range(1, EXACT_GOALS + 1))
def test_exact_order_matches_brute_force(n):
    rng = np.random.default_rng(n)
    for _ in range(4 if n < 8 else 2):
        e = rng.uniform(1.0, 20.0, size=(n + 1, n))
        order = exact_order(e)
        assert sorted(order) == list(range(n))
        assert route_cost(e, order) == pytest.approx(brute_force(e), rel=1e-12)


def test_exact_order_avoids_unreachable_entries_and_prefers_the_given_order_on_ties():
    e = np.ones((4, 3))
    assert exact_order(e) == (0, 1, 2)
    e[0, 0] = math.inf   # the start cannot reach goal 0 directly
    order = exact_order(e)
    assert order[0] != 0 and math.isfinite(route_cost(e, order))
    with pytest.raises(InvalidInput, match="at most 8"):
        exact_order(np.ones((10, 9)))
    with pytest.raises(InvalidInput, match=r"\(n \+ 1\) x n"):
        exact_order(np.ones((3, 3)))


@pytest.mark.parametrize("n", [9, 12, 20, MAX_GOALS])
def test_heuristic_order_is_a_permutation_no_worse_than_nearest_neighbour(n):
    rng = np.random.default_rng(100 + n)
    for _ in range(2):
        # Points in the plane plus noise: asymmetric, roughly metric, as a real matrix.
        pts = rng.uniform(0, 30, size=(n + 1, 2))
        e = np.hypot(*(pts[:, None, :] - pts[None, 1:, :]).transpose(2, 0, 1)) * rng.uniform(1, 1.3, (n + 1, n))
        order = heuristic_order(e)
        assert sorted(order) == list(range(n))
        assert route_cost(e, order) <= route_cost(e, nearest_neighbour_order(e)) + 1e-9
        assert route_cost(e, order) <= route_cost(e, range(n)) + 1e-9


def test_more_than_eight_goals_use_the_stated_heuristic(depot):
    goals = [(x, y) for y in (2.0, 6.0) for x in (2.0, 4.0, 6.0, 8.0, 10.5)]
    rng = np.random.default_rng(3)
    goals = [goals[k] for k in rng.permutation(len(goals))]
    planner = Planner(depot.settings)
    route = plan_route(planner, depot.world, depot.start, goals, optimize_order=True)
    assert len(goals) > EXACT_GOALS
    assert route.order_method == HEURISTIC_METHOD and route.order == route.candidate_order
    assert route.cost < 0.5 * route.given_order_cost
    check_route(route, depot.world, depot.start, goals, planner.settings)


def test_reverse_gear_route_keeps_the_gear_changes_valid():
    # The dead-end aisle: the first leg must back out; the second drives into the aisle's mouth.
    aisle = load_scenario(ROOT / "config" / "scenarios" / "dead_end_aisle.yaml")
    goals = [(1.0, 1.0), (2.0, 3.4), (7.5, 0.6)]
    planner = Planner(aisle.settings)
    route = plan_route(planner, aisle.world, aisle.start, goals)
    check_route(route, aisle.world, aisle.start, goals, aisle.settings)
    assert (route.directions < 0).any() and route.cusps >= 1


def test_goal_headings_are_met_and_carried_into_the_next_leg(depot):
    settings = dataclasses.replace(depot.settings, goal_heading=True, goal_heading_tolerance=0.2)
    goals = [(4.0, 6.0, 0.0), (8.0, 6.0, -math.pi / 2), (11.0, 2.0, -math.pi / 2)]
    route = plan_route(Planner(settings), depot.world, depot.start, goals, optimize_order=True)
    check_route(route, depot.world, depot.start, goals, settings)
    for leg, g in zip(route.legs, route.order):
        assert heading_gap(leg.path[-1, 2], goals[g][2]) <= 0.2 + 1e-9
    with pytest.raises(InvalidInput, match="goal 1 has no heading"):
        plan_route(Planner(settings), depot.world, depot.start, [(4.0, 6.0, 0.0), (8.0, 6.0)])


@pytest.mark.parametrize("goals,needle", [
    ([], "at least one goal"),
    (None, "must be a list"),
    ([(4.0, 6.0), (8.0,)], "goal 1 must be 2 or 3 numbers"),
    ([(4.0, 6.0, 0.0, 1.0)], "goal 0 must be 2 or 3 numbers"),
    ([(4.0, math.nan)], "goal 0 contains NaN"),
    ([(4.0, "6")], "goal 0 must contain numbers"),
    ([(4.0, 6.0)] * (MAX_GOALS + 1), f"at most {MAX_GOALS} goals"),
])
def test_bad_goals_are_refused(depot, goals, needle):
    for optimize in (False, True):
        with pytest.raises(InvalidInput, match=needle):
            plan_route(Planner(depot.settings), depot.world, depot.start, goals, optimize_order=optimize)


def test_a_leg_that_cannot_be_planned_is_named_with_its_status(depot):
    goals = [(4.0, 6.0), (5.0, 4.0), (8.0, 6.0)]   # goal 1 lies in the rack row
    with pytest.raises(GoalInCollision, match=r"leg 2 of 3 \(goal 0 -> goal 1\): goal \(5.000, 4.000\)") as failed:
        plan_route(Planner(depot.settings), depot.world, depot.start, goals)
    assert failed.value.status == "GOAL_IN_COLLISION" and failed.value.leg == 2
    with pytest.raises(GoalInCollision, match=r"leg \d of 3 \(.* -> goal 1\)"):
        plan_route(Planner(depot.settings), depot.world, depot.start, goals, optimize_order=True)


def test_a_cancel_ends_the_route(depot):
    cancel = threading.Event()
    cancel.set()
    for optimize in (False, True):
        with pytest.raises(PlanningCanceled):
            plan_route(Planner(depot.settings), depot.world, depot.start, depot.goals, optimize, cancel)


def test_progress_names_the_leg_being_planned(depot):
    class Reporting(Planner):
        """Reports once per plan: the small depot's legs end before the budget's first report."""
        def plan(self, world, start, goal, cancel=None, progress=None):
            if progress is not None:
                progress("budget")
            return super().plan(world, start, goal, cancel, progress)
    seen = []
    plan_route(Reporting(depot.settings), depot.world, depot.start, depot.goals[:3],
               progress=lambda leg, budget: seen.append((leg, budget)))
    assert seen == [(0, "budget"), (1, "budget"), (2, "budget")]


def test_scenario_goals_are_loaded_and_checked(depot):
    assert depot.goals == ((8.0, 2.0), (4.0, 6.0), (8.0, 6.0), (4.0, 2.0), (11.0, 4.0))
    base = {"start": [1, 1, 0], "goal": [2, 2], "bounds": [0, 0, 5, 5]}
    assert scenario_from_dict(base).goals == ()
    assert scenario_from_dict({**base, "goals": [[1, 2], [3, 4, 0.5]]}).goals == ((1.0, 2.0), (3.0, 4.0, 0.5))
    with pytest.raises(InvalidInput, match=r"goals\[1\] must be a list of 2 or 3 numbers"):
        scenario_from_dict({**base, "goals": [[1, 2], [3]]})
    with pytest.raises(InvalidInput, match="goals must be a list"):
        scenario_from_dict({**base, "goals": {"a": 1}})


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "terrain_planner", *args], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


def test_cli_route_and_optimize_order_json():
    given = run_cli("plan", str(DEPOT), "--route", "--json")
    assert given.returncode == 0, given.stderr
    g = json.loads(given.stdout)
    best_run = run_cli("plan", str(DEPOT), "--optimize-order", "--json")
    assert best_run.returncode == 0, best_run.stderr
    b = json.loads(best_run.stdout)
    for out in (g, b):
        for key in ("order", "leg_costs", "given_order_cost", "order_method", "cost", "length_m", "path",
                    "direction"):
            assert key in out, key
        assert out["found"] and out["status"] == "SUCCESS" and out["route"] is True
        assert out["cost"] == pytest.approx(sum(out["leg_costs"]))
        assert len(out["path"]) == len(out["direction"])
        assert out["path"][0][:2] == pytest.approx([1.0, 6.0])
    assert g["order"] == [0, 1, 2, 3, 4] and g["order_method"] == "given" and g["estimate"] is None
    assert b["order_method"] == "exact" and b["order"] == [1, 2, 4, 0, 3]
    assert b["given_order_cost"] == pytest.approx(g["cost"]) and b["cost"] < b["given_order_cost"]
    assert len(b["estimate"]) == 6 and len(b["estimate"][0]) == 5


def test_cli_route_summary_and_exit_codes(tmp_path):
    done = run_cli("plan", str(DEPOT), "--optimize-order")
    assert done.returncode == 0, done.stderr
    assert "order [1, 2, 4, 0, 3] (exact)" in done.stdout and "leg 5: goal 0 -> goal 3" in done.stdout
    assert "given order [0, 1, 2, 3, 4]: cost" in done.stdout
    none = run_cli("plan", "config/scenarios/exp1_open.yaml", "--route")
    assert none.returncode == 2 and "has no goals" in none.stderr
    none_json = run_cli("plan", "config/scenarios/exp1_open.yaml", "--optimize-order", "--json")
    assert none_json.returncode == 2 and json.loads(none_json.stdout)["status"] == "INVALID_INPUT"
    blocked = tmp_path / "blocked.yaml"
    blocked.write_text("start: [1, 1, 0]\ngoal: [2, 1]\nbounds: [0, 0, 6, 3]\ngoals: [[2, 1], [4, 1.5]]\n"
                       "obstacles: [[[3.5, 1], [4.5, 1], [4.5, 2], [3.5, 2]]]\n")
    failed = run_cli("plan", str(blocked), "--route", "--json")
    assert failed.returncode == 1
    out = json.loads(failed.stdout)
    assert out["found"] is False and out["status"] == "GOAL_IN_COLLISION" and "leg 2 of 2" in out["message"]
