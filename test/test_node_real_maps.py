"""The planner node on Nav2's real maps: an OccupancyGrid and a speed-filter mask published as
map_server publishes them (reliable, transient local, before the planner starts), in-process on a
private context and namespace (node_harness.Harness).

Paths are checked against an independent reading of the original PGM (test_core_real_maps.raw_pgm), and
the conversions are counted: each map message is converted once, not once per plan.
"""
from collections import Counter

import numpy as np
import pytest

from node_harness import blocked_along, path_xy
from test_core_real_maps import MAPS, SCENARIOS, original
from terrain_planner.scenario import load_scenario


@pytest.fixture
def calls(monkeypatch):
    """Counts of the node's conversions: map messages, mask cost grids and World builds."""
    import terrain_planner.ros.conversions as conv
    import terrain_planner.ros.node as node_module

    counts = Counter()
    occupancy_from_msg, mask_cost_grid, world = conv.occupancy_from_msg, node_module.mask_cost_grid, \
        node_module.world_from_inputs

    def counted_occupancy(msg, max_cells=conv.DEFAULT_MAX_CELLS, what="map"):
        counts[what] += 1
        return occupancy_from_msg(msg, max_cells, what)

    def counted_mask(grid, kind):
        counts["mask_cost_grid"] += 1
        return mask_cost_grid(grid, kind)

    def counted_world(*args, **kwargs):
        counts["World"] += 1
        return world(*args, **kwargs)

    monkeypatch.setattr(conv, "occupancy_from_msg", counted_occupancy)
    monkeypatch.setattr(node_module, "mask_cost_grid", counted_mask)
    monkeypatch.setattr(node_module, "world_from_inputs", counted_world)
    return counts


def map_server_msg(name):
    """The OccupancyGrid map_server publishes for config/maps/NAME.yaml (frame 'map')."""
    from terrain_planner.ros.conversions import occupancy_to_msg
    from terrain_planner.maps import load_map

    return occupancy_to_msg(load_map(MAPS / f"{name}.yaml").grid, "map")


def independent_occupancy(name, allow_unknown):
    """(blocked values, resolution, origin) from the raw PGM: 100 where occupied (or unknown when not allowed)."""
    meta, pixels = original(name)
    p = 1.0 - pixels / 255.0
    blocked = p > meta["occupied_thresh"]
    if not allow_unknown:
        blocked |= p >= meta["free_thresh"]
    return np.where(blocked, 100, 0), float(meta["resolution"]), tuple(float(v) for v in meta["origin"][:2])


def plan_query(h, query, timeout=30.0):
    """Send a query's start and goal; the SUCCESS status and its plan."""
    n = len(h.statuses)
    h.send_start(*query.start)
    h.spin_for(0.05)
    h.send_goal(*query.goal)
    status = h.wait_success(n, timeout)
    return status, h.plan_for(status, timeout)


def start_on_maps(h, name):
    """Publish the map and its mask first (latched), then start the planner as the scenario sets it up."""
    scenario = load_scenario(SCENARIOS[f"{name}_speed"])
    h.map_pub.publish(map_server_msg(name))
    h.mask_pub.publish(map_server_msg(f"{name}_speed"))
    h.spin_for(0.1)
    m = scenario.raw["map"]
    # replan_on_start off: a new start must not replan the previous goal, so each status is one query.
    node = h.start_planner(terrain_mask_kind="speed_percent", allow_unknown=m["allow_unknown"],
                           occupied_threshold=m["occupied_threshold"], max_planning_time=10.0,
                           replan_on_start=False)
    # Large latched messages may still be on their way (a bound, not a timing assertion).
    assert h.spin_until(lambda: node.inputs().occupancy is not None and node.inputs().mask is not None, 30.0), \
        "the latched map and mask did not arrive"
    return scenario


def check_path(scenario, query, name, path, status):
    data, res, origin = independent_occupancy(name, scenario.raw["map"]["allow_unknown"])
    xy = path_xy(path)
    assert np.allclose(xy[0, :2], query.start[:2], atol=1e-6)
    assert np.hypot(*np.diff(xy[:, :2], axis=0).T).max() <= 0.051
    assert blocked_along(path, data, res, origin).size == 0, "path crosses an occupied cell of the original map"
    # The node merges the mask as the scenario file does: same plan as offline (where the zones are
    # checked, in test_core_real_maps, against the mask read independently).
    from terrain_planner.planner import Planner
    offline = Planner(scenario.settings).plan(scenario.world, query.start, query.goal)
    assert status.path_cost == pytest.approx(offline.cost, rel=1e-6)
    assert status.path_length == pytest.approx(offline.length, rel=1e-6)


def test_node_plans_the_depot_and_converts_each_map_once(harness, calls):
    h = harness
    scenario = start_on_maps(h, "depot")
    for query in scenario.queries:
        status, path = plan_query(h, query)
        check_path(scenario, query, "depot", path, status)
    # Four plans, one map message and one mask message: each converted once, one World.
    assert calls["map"] == 1 and calls["terrain_mask"] == 1
    assert calls["mask_cost_grid"] == 1 and calls["World"] == 1

    # A new mask message (map_server republishing it): converted once more, the world rebuilt once,
    # and the replan it triggers plus the next query reuse it.
    n = len(h.statuses)
    h.mask_pub.publish(map_server_msg("depot_speed"))
    h.wait_success(n, 30.0)
    status, path = plan_query(h, scenario.queries[1])
    check_path(scenario, scenario.queries[1], "depot", path, status)
    assert calls["terrain_mask"] == 2 and calls["mask_cost_grid"] == 2 and calls["World"] == 2
    assert calls["map"] == 1


def test_node_plans_the_warehouse_of_1_7_million_cells(harness, calls):
    h = harness
    scenario = start_on_maps(h, "warehouse")
    assert h.planner.inputs().occupancy.data.size == 1006 * 1674
    for query in scenario.queries[:2]:   # round the crossing, and across it
        status, path = plan_query(h, query)
        check_path(scenario, query, "warehouse", path, status)
    assert calls["map"] == 1 and calls["terrain_mask"] == 1
    assert calls["mask_cost_grid"] == 1 and calls["World"] == 1
