"""Property tests on random worlds: every path valid, budgets kept."""

import time

import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from core_helpers import assert_valid, box, region, world_with
from terrain_planner.errors import NoPathFound, PlannerError, PlanningTimeout
from terrain_planner.planner import Planner, PlannerSettings

coord = st.floats(0.5, 11.5)


@st.composite
def worlds(draw):
    obstacles = []
    for _ in range(draw(st.integers(0, 4))):
        x, y = draw(coord), draw(st.floats(0.5, 9.5))
        w, h = draw(st.floats(0.2, 2.5)), draw(st.floats(0.2, 2.5))
        obstacles.append(box(x, y, min(x + w, 12), min(y + h, 10)))
    regions = []
    for _ in range(draw(st.integers(0, 4))):
        x, y = draw(coord), draw(st.floats(0.5, 9.5))
        w, h = draw(st.floats(0.5, 4)), draw(st.floats(0.5, 4))
        regions.append(region(draw(st.floats(1.1, 6.0)), x, y, min(x + w, 12), min(y + h, 10)))
    world = world_with(obstacles=obstacles, regions=regions)
    start = (draw(st.floats(0.5, 4)), draw(st.floats(0.5, 9.5)), draw(st.floats(-3.14, 3.14)))
    goal = (draw(st.floats(8, 11.5)), draw(st.floats(0.5, 9.5)))
    return world, start, goal


COMMON = dict(max_examples=25, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@seed(20261213)
@settings(**COMMON)
@given(worlds())
def test_every_returned_path_is_valid(case):
    world, start, goal = case
    results = {}
    for heuristic in ("dubins", "chebyshev", "none"):
        s = PlannerSettings(heuristic=heuristic, max_resolution=2, max_planning_time=10.0)
        try:
            results[heuristic] = Planner(s).plan(world, start, goal)
        except PlannerError as exc:
            results[heuristic] = type(exc)
            continue
        assert_valid(results[heuristic], world, start, goal, s)
    # Where Dijkstra finds a path, so does every heuristic (all search the same lattice to exhaustion).
    # Exact cost equality with an admissible heuristic does NOT hold in general: a cell keeps its first
    # equal-cost arrival, and A* and Dijkstra meet those in different orders (hypothesis found the open
    # field with start (1, 1, 0) and goal (8, 5): chebyshev 8.98 m, Dijkstra 9.88 m).
    if not isinstance(results["none"], type):
        assert not isinstance(results["chebyshev"], type)
        assert not isinstance(results["dubins"], type) or results["dubins"] is PlanningTimeout


@seed(7)
@settings(**COMMON)
@given(worlds(), st.floats(0.005, 0.08))
def test_planning_never_overruns_its_time_budget(case, budget):
    world, start, goal = case
    s = PlannerSettings(heuristic="none", max_resolution=6, max_planning_time=budget)
    started = time.monotonic()
    try:
        Planner(s).plan(world, start, goal)
    except PlannerError as exc:
        assert not isinstance(exc, PlanningTimeout) or "time budget" in str(exc)
    assert time.monotonic() - started <= budget + 0.05
