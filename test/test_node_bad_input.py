"""Bad input never stops the node: each case gets exactly one planner_status with its code and a
message naming the problem, and the next valid request plans normally.

The table covers issue 4's list: OccupancyGrid data length != width x height, zero / negative
resolution, NaN and infinite values in poses, origins and costs, non-unit quaternions, a rotated
map origin, polygons with < 3 points or self-intersecting, non-positive costs, a cost grid of the
wrong size, start / goal outside the map or in an obstacle, poses in another frame; plus huge
dimensions, out-of-range cell values, NO_MAP, a goal before any start, NO_PATH and TIMEOUT.
"""
import array
import math

import pytest

from node_harness import GOAL, START, grid, map_msg, pose_msg, rect, terrain_msg

NAN, INF = float("nan"), float("inf")
BLOCK = (4.0, 0.0, 6.0, 2.6)          # the obstacle of every case's world
RING = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]


def _codes():
    from terrain_planner_msgs.msg import PlannerStatus
    return PlannerStatus


# --------------------------------------------------------------------------- bad messages


def bad_map(**change):
    """The good map with one thing broken: data=..., resolution=..., x/y=..., q=(x, y, z, w), width/height."""
    msg = map_msg(grid([BLOCK]))
    if "data" in change:
        msg.data = change["data"](msg.data)
    if "resolution" in change:
        msg.info.resolution = change["resolution"]
    if "x" in change:
        msg.info.origin.position.x = change["x"]
    if "y" in change:
        msg.info.origin.position.y = change["y"]
    if "q" in change:
        o = msg.info.origin.orientation
        o.x, o.y, o.z, o.w = change["q"]
    if "width" in change:
        msg.info.width = change["width"]
    if "height" in change:
        msg.info.height = change["height"]
    return msg


def cost_grid_layer(values, width=4, height=2, res=2.5, q=(0.0, 0.0, 0.0, 1.0), ox=0.0):
    msg = terrain_msg()
    msg.info.width, msg.info.height, msg.info.resolution = width, height, res
    msg.info.origin.position.x = ox
    o = msg.info.origin.orientation
    o.x, o.y, o.z, o.w = q
    msg.costs = array.array("f", values)
    return msg


def bad_pose(x=1.0, y=1.0, q=(0.0, 0.0, 0.0, 1.0), frame="map", cls=None):
    if cls == "cov":
        from geometry_msgs.msg import PoseWithCovarianceStamped as cls
    msg = pose_msg(x, y, 0.0, frame, cls)
    pose = msg.pose.pose if cls is not None else msg.pose
    o = pose.orientation
    o.x, o.y, o.z, o.w = q
    return msg


def send_map(msg):
    return lambda h: h.send_map(msg)


def send_terrain(msg):
    return lambda h: h.send_terrain(msg)


def send_goal(msg):
    return lambda h: h.goal_pub.publish(msg)


def send_start(msg):
    return lambda h: h.start_pub.publish(msg)


def start_then_goal(start, goal=GOAL):
    """A start the callbacks accept (stored, no goal yet, so no status) then a valid goal."""
    def act(h):
        h.send_start(*start)
        h.spin_for(0.05)
        h.send_goal(*goal)
    return act


def initialpose(msg):
    return lambda h: h.initial_pub.publish(msg)


def mask(msg):
    return lambda h: h.mask_pub.publish(msg)


def _poly(points, cost=2.0, label="patch"):
    return terrain_msg([(points, cost, label)])


# (id, action, code name, message fragment, planner parameters)
CASES = [
    # OccupancyGrid
    ("map-data-too-short", send_map(bad_map(data=lambda d: d[:-1])), "INVALID_INPUT", "data has 15999 values", {}),
    ("map-data-too-long", send_map(bad_map(data=lambda d: d + array.array("b", [0]))), "INVALID_INPUT",
     "data has 16001", {}),
    ("map-zero-resolution", send_map(bad_map(resolution=0.0)), "INVALID_INPUT", "resolution", {}),
    ("map-negative-resolution", send_map(bad_map(resolution=-0.05)), "INVALID_INPUT", "resolution", {}),
    ("map-nan-resolution", send_map(bad_map(resolution=NAN)), "INVALID_INPUT", "resolution", {}),
    ("map-inf-resolution", send_map(bad_map(resolution=INF)), "INVALID_INPUT", "resolution", {}),
    ("map-nan-origin", send_map(bad_map(x=NAN)), "INVALID_INPUT", "origin contains NaN", {}),
    ("map-inf-origin", send_map(bad_map(y=-INF)), "INVALID_INPUT", "origin contains NaN or infinite", {}),
    ("map-non-unit-quaternion", send_map(bad_map(q=(0.0, 0.0, 0.0, 2.0))), "INVALID_INPUT", "not unit length", {}),
    ("map-zero-quaternion", send_map(bad_map(q=(0.0, 0.0, 0.0, 0.0))), "INVALID_INPUT", "not unit length", {}),
    ("map-nan-quaternion", send_map(bad_map(q=(0.0, 0.0, NAN, 1.0))), "INVALID_INPUT", "NaN", {}),
    ("map-rotated-origin", send_map(bad_map(q=(0.0, 0.0, math.sin(0.15), math.cos(0.15)))), "INVALID_INPUT",
     "rotated", {}),
    ("map-rolled-origin", send_map(bad_map(q=(math.sin(0.15), 0.0, 0.0, math.cos(0.15)))), "INVALID_INPUT",
     "rotated", {}),
    ("map-zero-width", send_map(bad_map(width=0, data=lambda d: array.array("b"))), "INVALID_INPUT",
     "width and height must be > 0", {}),
    ("map-huge", send_map(bad_map(width=100_000, height=100_000, data=lambda d: array.array("b"))),
     "INVALID_INPUT", "more than the 50000000", {}),
    ("map-cell-value-out-of-range", send_map(bad_map(data=lambda d: array.array("b", [120]) + d[1:])),
     "INVALID_INPUT", "outside -1..100", {}),
    # TerrainLayer
    ("terrain-two-points", send_terrain(_poly([(1.0, 1.0), (2.0, 2.0)])), "INVALID_INPUT", "at least 3", {}),
    ("terrain-no-points", send_terrain(_poly([])), "INVALID_INPUT", "at least 3", {}),
    ("terrain-self-intersecting", send_terrain(_poly([(0.0, 0.0), (3.0, 3.0), (3.0, 0.0), (0.0, 1.0)])),
     "INVALID_INPUT", "not simple", {}),
    # A symmetric bowtie's signed areas cancel; it is still reported as what it is.
    ("terrain-bowtie", send_terrain(_poly([(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)])),
     "INVALID_INPUT", "terrain region 0 (patch): polygon is not simple (Self-intersection", {}),
    ("terrain-collinear", send_terrain(_poly([(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)])), "INVALID_INPUT",
     "zero area", {}),
    ("terrain-nan-vertex", send_terrain(_poly([(0.0, 0.0), (NAN, 1.0), (2.0, 0.0)])), "INVALID_INPUT",
     "NaN", {}),
    ("terrain-zero-cost", send_terrain(_poly(rect(1, 1, 2, 2), 0.0)), "INVALID_INPUT", "finite and > 0", {}),
    ("terrain-negative-cost", send_terrain(_poly(rect(1, 1, 2, 2), -2.0)), "INVALID_INPUT", "finite and > 0", {}),
    ("terrain-nan-cost", send_terrain(_poly(rect(1, 1, 2, 2), NAN)), "INVALID_INPUT", "finite and > 0", {}),
    ("terrain-inf-cost", send_terrain(_poly(rect(1, 1, 2, 2), INF)), "INVALID_INPUT", "finite and > 0", {}),
    ("terrain-zero-default-cost", send_terrain(terrain_msg(default_cost=0.0)), "INVALID_INPUT",
     "default_cost", {}),
    ("terrain-grid-wrong-size", send_terrain(cost_grid_layer([1.0] * 7)), "INVALID_INPUT",
     "has 7 values but", {}),
    ("terrain-grid-nan", send_terrain(cost_grid_layer([1.0] * 7 + [NAN])), "INVALID_INPUT",
     "not finite and > 0", {}),
    ("terrain-grid-inf", send_terrain(cost_grid_layer([INF] + [1.0] * 7)), "INVALID_INPUT",
     "not finite and > 0", {}),
    ("terrain-grid-zero", send_terrain(cost_grid_layer([0.0] + [1.0] * 7)), "INVALID_INPUT",
     "not finite and > 0", {}),
    ("terrain-grid-zero-resolution", send_terrain(cost_grid_layer([1.0] * 8, res=0.0)), "INVALID_INPUT",
     "resolution", {}),
    ("terrain-grid-rotated", send_terrain(cost_grid_layer([1.0] * 8, q=(0.0, 0.0, 0.6, 0.8))),
     "INVALID_INPUT", "rotated", {}),
    ("terrain-grid-nan-origin", send_terrain(cost_grid_layer([1.0] * 8, ox=NAN)), "INVALID_INPUT", "NaN", {}),
    ("terrain-other-frame", send_terrain(terrain_msg(frame="odom")), "INVALID_INPUT", "frame 'odom'", {}),
    ("mask-wrong-size", mask(bad_map(data=lambda d: d[:100])), "INVALID_INPUT", "terrain_mask: data has 100", {}),
    # Poses
    ("goal-nan", send_goal(bad_pose(x=NAN)), "INVALID_INPUT", "goal_pose: position contains NaN", {}),
    ("goal-inf", send_goal(bad_pose(y=INF)), "INVALID_INPUT", "goal_pose: position contains NaN or infinite", {}),
    ("goal-non-unit-quaternion", send_goal(bad_pose(q=(0.0, 0.0, 0.5, 0.5))), "INVALID_INPUT",
     "not unit length", {}),
    ("goal-zero-quaternion", send_goal(bad_pose(q=(0.0, 0.0, 0.0, 0.0))), "INVALID_INPUT", "not unit length", {}),
    ("goal-nan-quaternion", send_goal(bad_pose(q=(NAN, 0.0, 0.0, 1.0))), "INVALID_INPUT", "NaN", {}),
    ("goal-other-frame", send_goal(bad_pose(frame="odom")), "TF_ERROR", "no transform from 'odom' to 'map'", {}),
    ("start-nan", send_start(bad_pose(x=NAN)), "INVALID_INPUT", "start_pose: position contains NaN", {}),
    ("start-inf", send_start(bad_pose(x=INF)), "INVALID_INPUT", "start_pose: position contains", {}),
    ("start-non-unit-quaternion", send_start(bad_pose(q=(0.0, 0.0, 0.0, 1.5))), "INVALID_INPUT",
     "not unit length", {}),
    ("start-other-frame", send_start(bad_pose(frame="base_link")), "TF_ERROR", "no transform from 'base_link'", {}),
    ("initialpose-nan", initialpose(bad_pose(y=NAN, cls="cov")), "INVALID_INPUT", "initialpose", {}),
    # The core's checks of start and goal
    ("start-outside-map", start_then_goal((-1.0, 1.0, 0.0)), "START_OUTSIDE_MAP", "outside the map", {}),
    ("goal-outside-map", start_then_goal(START, (11.0, 1.0)), "GOAL_OUTSIDE_MAP", "outside the map", {}),
    ("start-in-obstacle", start_then_goal((5.0, 1.0, 0.0)), "START_IN_COLLISION", "inside an obstacle", {}),
    ("goal-in-obstacle", start_then_goal(START, (5.0, 1.0)), "GOAL_IN_COLLISION", "inside an obstacle", {}),
    ("goal-unreachable", start_then_goal(START, (8.5, 2.0)), "NO_PATH", "no path up to resolution 2",
     {"max_resolution": 2, "ring": True}),
    ("expansion-budget", start_then_goal(START, GOAL), "TIMEOUT", "expansion budget", {"max_iterations": 1}),
]


@pytest.mark.parametrize("name, action, code, fragment, params", CASES, ids=[c[0] for c in CASES])
def test_bad_input_gets_status_and_node_recovers(harness, name, action, code, fragment, params):
    PlannerStatus = _codes()
    h = harness
    params = dict(params)
    blocks = [BLOCK] + (RING if params.pop("ring", False) else [])
    h.start_planner(**params)
    h.send_map(map_msg(grid(blocks)))
    h.send_terrain(terrain_msg())
    h.send_start(*START)     # stored: no goal yet, so no status
    h.spin_for(0.05)
    assert not h.statuses

    status = h.expect_one_status(lambda: action(h))
    assert status.code == getattr(PlannerStatus, code), (status.code, status.message)
    assert fragment in status.message, status.message
    assert status.header.frame_id == "map"

    # The node is alive and the next valid request plans normally (on the last good map).
    if params:  # back to the defaults so the valid request can succeed
        from rclpy.parameter import Parameter
        from terrain_planner.parameters import defaults as parameter_defaults
        defaults = parameter_defaults()
        assert all(r.successful for r in h.planner.set_parameters(
            [Parameter(k, value=defaults[k]) for k in params]))
    n = len(h.statuses)
    h.send_start(*START)
    h.send_goal(*GOAL)
    h.wait_success(n)
    assert h.planner.worker.thread.is_alive()


def test_goal_before_map_waits_for_the_map(harness):
    PlannerStatus = _codes()
    h = harness
    h.start_planner()
    h.send_start(*START)
    h.spin_for(0.05)
    status = h.expect_one_status(lambda: h.send_goal(*GOAL))
    assert status.code == PlannerStatus.NO_MAP and "no map received yet" in status.message
    n = len(h.statuses)
    h.send_map(map_msg())          # the kept goal is planned now
    h.wait_success(n)


def test_goal_before_start_waits_for_the_start(harness):
    PlannerStatus = _codes()
    h = harness
    h.start_planner(replan_on_start=False)   # the waiting goal is planned even so
    h.send_map(map_msg())
    status = h.expect_one_status(lambda: h.send_goal(*GOAL))
    assert status.code == PlannerStatus.INVALID_INPUT and "no start pose received yet" in status.message
    n = len(h.statuses)
    h.send_start(*START)
    h.wait_success(n)


def test_rejected_map_keeps_previous_map(harness):
    """A bad map does not replace the good one: obstacles of the good map still count."""
    PlannerStatus = _codes()
    h = harness
    h.start_planner()
    h.send_map(map_msg(grid([BLOCK])))
    h.send_start(*START)
    # Depth 1: a second map sent before the first is taken would replace it; wait for the first.
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None, 2.0)
    status = h.expect_one_status(lambda: h.send_map(bad_map(resolution=-1.0)))
    assert "keeping the previous map" in status.message
    status = h.expect_one_status(lambda: h.send_goal(5.0, 1.0))
    assert status.code == PlannerStatus.GOAL_IN_COLLISION


def test_random_malformed_messages(harness):
    """Seeded random garbage on every input topic: a non-success status each, then a plan."""
    import numpy as np

    PlannerStatus = _codes()
    h = harness
    h.start_planner()
    h.send_map(map_msg(grid([BLOCK])))
    h.send_start(*START)
    h.spin_for(0.05)
    rng = np.random.default_rng(7)
    weird = [NAN, INF, -INF, 0.0, -1.0, 1e308, -1e-300]
    for _ in range(40):
        kind = rng.integers(4)
        if kind == 0:
            msg = bad_map()
            msg.info.width, msg.info.height = int(rng.integers(0, 300)), int(rng.integers(0, 300))
            msg.info.resolution = float(rng.choice(weird + [0.05]))
            send = h.map_pub.publish
            if msg.info.resolution == 0.05 and msg.info.width * msg.info.height == 16000:
                continue  # accidentally valid
        elif kind == 1:
            pts = [(float(rng.choice(weird + [1.0, 2.0])), float(rng.normal())) for _ in range(rng.integers(0, 5))]
            msg = _poly(pts, float(rng.choice(weird)))   # every one of these costs is invalid
            send = h.terrain_pub.publish
        else:
            q = tuple(float(v) for v in rng.choice(weird + [0.5], size=4))
            msg = bad_pose(x=float(rng.choice([NAN, INF, -INF])), q=q, frame=str(rng.choice(["map", "odom", ""])))
            send = h.goal_pub.publish if kind == 2 else h.start_pub.publish
        status = h.expect_one_status(lambda: send(msg), settle=0.0)
        assert status.code != PlannerStatus.SUCCESS
    n = len(h.statuses)
    h.send_start(*START)
    h.send_goal(*GOAL)
    h.wait_success(n)
