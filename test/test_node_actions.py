"""The Nav2-style action servers in-process: round trip with feedback, cancel, preemption, error
codes, use_start, and routes through several goals.

As in test_node_cancel, nothing is decided by wall-clock time: a long plan is a walled-in goal that
searches for tens of seconds, "it is running" is read from the worker, and the timeouts only stop a
stuck test.
"""
import math

import numpy as np
import pytest

from node_harness import START, grid, map_msg, path_xy, terrain_msg

# A walled-in goal: every level searches the whole reachable lattice before giving up.
RING = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
TRAPPED = (8.5, 2.0)
REACHABLE = (6.0, 3.5)
LONG = dict(max_resolution=16, max_planning_time=60.0)
STUCK = 60.0


def _pose(x, y, yaw=0.0, frame="map"):
    from terrain_planner.ros.conversions import pose_stamped
    return pose_stamped(x, y, yaw, frame)


class Client:
    """An action client on the harness's peer node, driven by the harness's executor."""

    def __init__(self, h, route=False):
        from rclpy.action import ActionClient
        from terrain_planner_msgs.action import ComputePathThroughPoses, ComputePathToPose

        self.h = h
        self.type = ComputePathThroughPoses if route else ComputePathToPose
        name = "compute_path_through_poses" if route else "compute_path_to_pose"
        self.client = ActionClient(h.peer, self.type, f"{h.namespace}/{name}")
        assert self.client.wait_for_server(timeout_sec=STUCK)
        self.feedback = []

    def send(self, goal=None, start=None, goals=None, optimize_order=False):
        msg = self.type.Goal()
        if goals is not None:
            msg.goals = [_pose(*g) for g in goals]
            msg.optimize_order = optimize_order
        else:
            msg.goal = _pose(*goal)
        if start is not None:
            msg.start, msg.use_start = _pose(*start), True
        future = self.client.send_goal_async(msg, feedback_callback=lambda f: self.feedback.append(f.feedback))
        assert self.h.spin_until(future.done, STUCK)
        handle = future.result()
        assert handle.accepted
        return handle

    def result(self, handle):
        future = handle.get_result_async()
        assert self.h.spin_until(future.done, STUCK), "no result"
        return future.result()


def _ready(h, **params):
    h.start_planner(**params)
    h.send_map(map_msg(grid(RING)))
    h.send_terrain(terrain_msg())
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None and h.planner.inputs().terrain is not None, STUCK)


def _running(h):
    return h.spin_until(lambda: h.planner.worker.running_cancel is not None, STUCK)


def test_round_trip_returns_the_path_and_publishes_it(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.action import ComputePathToPose
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h)
    client = Client(h)
    n = len(h.statuses)
    done = client.result(client.send(goal=REACHABLE, start=START))
    assert done.status == GoalStatus.STATUS_SUCCEEDED
    r = done.result
    assert r.error_code == ComputePathToPose.Result.NONE and r.error_msg == ""
    assert r.status.code == PlannerStatus.SUCCESS and r.status.path_length > 0
    xy = path_xy(r.path)
    assert xy[0, :2] == pytest.approx(START[:2], abs=1e-6)
    assert math.dist(xy[-1, :2], REACHABLE) < 0.3
    assert r.planning_time.sec + r.planning_time.nanosec * 1e-9 > 0
    # The same path is published on `plan`, with its status on planner_status.
    h.flush()
    assert [s.code for s in h.statuses[n:]] == [PlannerStatus.SUCCESS]
    published = h.plan_for(h.statuses[-1])
    assert np.array_equal(path_xy(published), xy)


def test_feedback_during_a_long_plan_then_cancel_mid_plan(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h, **LONG)
    client = Client(h)
    handle = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    assert h.spin_until(lambda: len(client.feedback) >= 2, STUCK), "no feedback while planning"
    last = client.feedback[-1]
    assert last.level >= 1 and last.explored_states > 0 and last.elapsed > 0 and last.best_cost < 0
    cancel = handle.cancel_goal_async()
    assert h.spin_until(cancel.done, STUCK)
    done = client.result(handle)
    assert done.status == GoalStatus.STATUS_CANCELED
    assert done.result.status.code == PlannerStatus.CANCELED and done.result.error_msg
    assert h.spin_until(lambda: h.planner.worker.idle, STUCK)


def test_a_newer_goal_preempts_the_running_one(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h, **LONG)
    client = Client(h)
    first = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    second = client.send(goal=REACHABLE, start=START)
    done_first, done_second = client.result(first), client.result(second)
    assert done_first.status == GoalStatus.STATUS_CANCELED, done_first.result.error_msg
    assert done_first.result.status.code == PlannerStatus.CANCELED
    assert "superseded" in done_first.result.error_msg or "canceled" in done_first.result.error_msg
    assert done_second.status == GoalStatus.STATUS_SUCCEEDED


def test_a_topic_goal_preempts_an_action_goal(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h, **LONG)
    client = Client(h)
    handle = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    n = len(h.statuses)
    h.send_start(*START)
    h.send_goal(*REACHABLE)
    done = client.result(handle)
    assert done.status == GoalStatus.STATUS_CANCELED
    h.wait_success(n)
    h.flush()
    assert PlannerStatus.SUCCESS in [s.code for s in h.statuses[n:]]


@pytest.mark.parametrize("goal,start,code,fragment", [
    ((1.0, 1.0), (-5.0, 1.0, 0.0), "START_OUTSIDE_MAP", "outside the map"),
    ((50.0, 1.0), START, "GOAL_OUTSIDE_MAP", "outside the map"),
    ((7.7, 2.0), START, "GOAL_OCCUPIED", "obstacle"),
    ((1.0, 1.0), (7.7, 2.0, 0.0), "START_OCCUPIED", "obstacle"),
    (TRAPPED, START, "NO_VALID_PATH", "no path"),
    ((1.0, 1.0, 0.0, "odom"), START, "UNKNOWN", "frame"),
])
def test_bad_goals_answer_with_nav2_error_codes(harness, goal, start, code, fragment):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.action import ComputePathToPose

    h = harness
    _ready(h, max_resolution=2)
    client = Client(h)
    done = client.result(client.send(goal=goal, start=start))
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == getattr(ComputePathToPose.Result, code), done.result.error_msg
    assert fragment in done.result.error_msg, done.result.error_msg
    assert not done.result.path.poses


def test_use_start_false_takes_the_latest_start_pose(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.action import ComputePathToPose

    h = harness
    _ready(h, replan_on_start=False)
    client = Client(h)
    done = client.result(client.send(goal=REACHABLE))            # no start yet
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == ComputePathToPose.Result.UNKNOWN and "start" in done.result.error_msg
    h.send_start(2.0, 3.0, 0.5)
    assert h.spin_until(lambda: h.planner.latest_start() is not None, STUCK)
    done = client.result(client.send(goal=REACHABLE))
    assert done.status == GoalStatus.STATUS_SUCCEEDED
    assert path_xy(done.result.path)[0] == pytest.approx((2.0, 3.0, 0.5), abs=1e-6)
    # use_start true plans from the goal's own start, whatever the topic said.
    done = client.result(client.send(goal=REACHABLE, start=(1.0, 1.0, 0.0)))
    assert path_xy(done.result.path)[0] == pytest.approx((1.0, 1.0, 0.0), abs=1e-6)


def test_a_route_joins_its_legs_and_its_optimised_order_is_no_dearer(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner.validation import validate_path

    h = harness
    _ready(h)
    client = Client(h, route=True)
    goals = [(6.0, 3.5), (1.5, 3.2), (6.5, 0.6), (2.0, 0.8)]       # zig-zag across the map
    given = client.result(client.send(goals=goals, start=START))
    best = client.result(client.send(goals=goals, start=START, optimize_order=True))
    for done in (given, best):
        assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg
        r = done.result
        assert sorted(r.order) == [0, 1, 2, 3] and len(r.leg_costs) == 4
        assert r.status.path_cost == pytest.approx(sum(r.leg_costs))
        xy = path_xy(r.path)
        # One drivable path: consecutive poses close together, headings continuous at the joints.
        assert np.hypot(*np.diff(xy[:, :2], axis=0).T).max() < 0.11
        problems = validate_path(xy, START, goals[r.order[-1]], 0.6, 0.5716 * 0.99, h.planner.last_plan.world)
        assert not [p for p in problems if p.kind not in ("goal",)], problems
    assert list(given.result.order) == [0, 1, 2, 3]
    assert best.result.status.path_cost <= given.result.status.path_cost + 1e-9


def test_a_route_without_goals_is_nav2s_no_viapoints_given(harness):
    from terrain_planner_msgs.action import ComputePathThroughPoses

    h = harness
    _ready(h)
    client = Client(h, route=True)
    done = client.result(client.send(goals=[], start=START))
    assert done.result.error_code == ComputePathThroughPoses.Result.NO_VIAPOINTS_GIVEN


def _fake_nav2(monkeypatch):
    """A stand-in nav2_msgs whose action types are ours: the adapter is the same code for both, so
    what differs (names, which fields exist) is what this checks."""
    import sys
    import types

    from terrain_planner_msgs.action import ComputePathThroughPoses, ComputePathToPose

    package, action = types.ModuleType("nav2_msgs"), types.ModuleType("nav2_msgs.action")
    action.ComputePathToPose, action.ComputePathThroughPoses = ComputePathToPose, ComputePathThroughPoses
    package.action = action
    monkeypatch.setitem(sys.modules, "nav2_msgs", package)
    monkeypatch.setitem(sys.modules, "nav2_msgs.action", action)


def test_with_nav2_msgs_nav2s_types_take_the_standard_names(harness, monkeypatch):
    from action_msgs.msg import GoalStatus

    _fake_nav2(monkeypatch)
    h = harness
    _ready(h, nav2_actions="auto")
    served = {(a.name, a.glue.package) for a in h.planner.action_servers}
    assert served == {("compute_path_to_pose", "nav2_msgs"), ("compute_path_through_poses", "nav2_msgs"),
                      ("terrain_planner/compute_path_to_pose", "terrain_planner_msgs"),
                      ("terrain_planner/compute_path_through_poses", "terrain_planner_msgs")}
    client = Client(h)              # on compute_path_to_pose: the "Nav2" server
    done = client.result(client.send(goal=REACHABLE, start=START))
    assert done.status == GoalStatus.STATUS_SUCCEEDED and done.result.path.poses


def test_nav2_actions_on_without_nav2_msgs_is_refused_by_name(ros_context, monkeypatch):
    import sys

    from terrain_planner.errors import InvalidInput
    from terrain_planner.ros.node import PlannerNode
    from rclpy.parameter import Parameter

    monkeypatch.setitem(sys.modules, "nav2_msgs", None)   # "import nav2_msgs" fails
    with pytest.raises(InvalidInput, match="nav2_actions is 'on' but nav2_msgs cannot be imported"):
        PlannerNode(context=ros_context, parameter_overrides=[Parameter("nav2_actions", value="on")])


def test_nav2_actions_off_serves_ours_under_the_standard_names(harness, monkeypatch):
    _fake_nav2(monkeypatch)
    h = harness
    h.start_planner(nav2_actions="off")
    assert {(a.name, a.glue.package) for a in h.planner.action_servers} == {
        ("compute_path_to_pose", "terrain_planner_msgs"), ("compute_path_through_poses", "terrain_planner_msgs")}


def test_an_action_goal_is_not_preempted_by_an_old_topic_goal_replanned_on_a_map_update(harness):
    """An action goal replaces the stored topic goal: a later map update replans nothing."""
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h, **LONG)
    n = len(h.statuses)
    h.send_start(*START)
    h.send_goal(*REACHABLE)                   # a topic goal, planned
    h.wait_success(n)
    client = Client(h)
    handle = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    h.send_terrain(terrain_msg())             # would replan the topic goal (replan_on_map_update)
    # The terrain callback bumps the version and then asks for its replans, in one call.
    assert h.spin_until(lambda: h.planner.inputs().versions[1] >= 2, STUCK)
    assert h.planner.worker.running is not None and h.planner.worker.pending is None, "the action goal was preempted"
    cancel = handle.cancel_goal_async()
    assert h.spin_until(cancel.done, STUCK)
    assert client.result(handle).status == GoalStatus.STATUS_CANCELED
