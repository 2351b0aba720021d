"""The Nav2-style action servers in-process, on Nav2's real types (nav2_msgs, or on the PyPI route the
test-only stand-in under test/interfaces with Jazzy's definitions) and on ours: round trip, feedback,
a client's cancel, planner_server's goal semantics (the running plan finishes, one pending goal, topic
goals never preempt), error codes, planner_id, use_start, and routes through several goals.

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
    """An action client on the harness's peer node, driven by the harness's executor.

    ``ours``: our types (with ``status``, ``order`` and progress feedback), wherever the node serves
    them; otherwise the types on the standard names, Nav2's when nav2_msgs is installed.
    """

    def __init__(self, h, route=False, ours=False):
        from rclpy.action import ActionClient

        self.h = h
        name = "compute_path_through_poses" if route else "compute_path_to_pose"
        servers = h.planner.action_servers
        if ours:
            glue = next(a.glue for a in servers if a.name.endswith(name) and a.glue.package == "terrain_planner_msgs")
        else:
            glue = next(a.glue for a in servers if a.name == name)
        self.type, self.package = glue.action_type, glue.package
        self.client = ActionClient(h.peer, self.type, f"{h.namespace}/{glue.name}")
        assert self.client.wait_for_server(timeout_sec=STUCK)
        self.feedback = []

    def send(self, goal=None, start=None, goals=None, optimize_order=False, planner_id="", accepted=True):
        msg = self.type.Goal(planner_id=planner_id)
        if goals is not None:
            msg.goals = [_pose(*g) for g in goals]
            if self.package == "terrain_planner_msgs":
                msg.optimize_order = optimize_order
        else:
            msg.goal = _pose(*goal)
        if start is not None:
            msg.start, msg.use_start = _pose(*start), True
        future = self.client.send_goal_async(msg, feedback_callback=lambda f: self.feedback.append(f.feedback))
        assert self.h.spin_until(future.done, STUCK)
        handle = future.result()
        assert handle.accepted == accepted
        return handle

    def result(self, handle):
        future = handle.get_result_async()
        assert self.h.spin_until(future.done, STUCK), "no result"
        return future.result()


@pytest.fixture
def gate(monkeypatch):
    """Plans wait for ``gate.set()`` (at most STUCK s) before planning: "a goal arrives while another
    plans" without depending on how long a plan takes."""
    import threading

    from terrain_planner import kernels
    from terrain_planner.planner import Planner

    kernels.warm_up()    # its plans are not gated (run alone, a test would wait STUCK s for each)
    event, plan = threading.Event(), Planner.plan

    def gated(self, *args, **kwargs):
        event.wait(STUCK)
        return plan(self, *args, **kwargs)
    monkeypatch.setattr(Planner, "plan", gated)
    return event


def _ready(h, **params):
    h.start_planner(**params)
    h.send_map(map_msg(grid(RING)))
    h.send_terrain(terrain_msg())
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None and h.planner.inputs().terrain is not None, STUCK)


def _running(h):
    return h.spin_until(lambda: h.planner.worker.running_cancel is not None, STUCK)


def _one_planning_one_waiting(h):
    """A ready planner, a goal being planned (gated) and a second one waiting: (client, first, second)."""
    _ready(h)
    client = Client(h)
    first = client.send(goal=REACHABLE, start=START)
    assert _running(h)
    second = client.send(goal=(6.5, 0.6), start=START)
    assert h.spin_until(lambda: h.planner.worker.pending is not None, STUCK)
    return client, first, second


def _nav2_types():
    """Whether nav2_msgs (real or the stand-in) is importable."""
    try:
        import nav2_msgs.action  # noqa: F401
    except ImportError:
        return False
    return True


def test_round_trip_on_the_standard_name_returns_the_path_and_publishes_it(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h)
    client = Client(h)
    assert client.package == ("nav2_msgs" if _nav2_types() else "terrain_planner_msgs")
    n = len(h.statuses)
    done = client.result(client.send(goal=REACHABLE, start=START, planner_id="GridBased"))
    assert done.status == GoalStatus.STATUS_SUCCEEDED
    r = done.result
    assert r.error_code == client.type.Result.NONE == 0 and r.error_msg == ""
    xy = path_xy(r.path)
    assert xy[0, :2] == pytest.approx(START[:2], abs=1e-6)
    assert math.dist(xy[-1, :2], REACHABLE) < 0.3
    assert r.planning_time.sec + r.planning_time.nanosec * 1e-9 > 0
    # The same path is published on `plan`, with its status on planner_status.
    h.flush()
    assert [s.code for s in h.statuses[n:]] == [PlannerStatus.SUCCESS]
    published = h.plan_for(h.statuses[-1])
    assert np.array_equal(path_xy(published), xy)


def test_our_types_carry_the_status_and_the_progress(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h, **LONG)
    client = Client(h, ours=True)
    done = client.result(client.send(goal=REACHABLE, start=START))
    assert done.status == GoalStatus.STATUS_SUCCEEDED
    assert done.result.status.code == PlannerStatus.SUCCESS and done.result.status.path_length > 0
    handle = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    assert h.spin_until(lambda: len(client.feedback) >= 2, STUCK), "no feedback while planning"
    last = client.feedback[-1]
    assert last.level >= 1 and last.explored_states > 0 and last.elapsed > 0 and last.best_cost < 0
    assert h.spin_until(handle.cancel_goal_async().done, STUCK)
    assert client.result(handle).status == GoalStatus.STATUS_CANCELED


@pytest.mark.parametrize("ours", [False, True], ids=["standard", "ours"])
def test_a_clients_cancel_mid_plan_is_canceled_with_error_code_none(harness, ours):
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h, **LONG)
    client = Client(h, ours=ours)
    handle = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    cancel = handle.cancel_goal_async()
    assert h.spin_until(cancel.done, STUCK)
    done = client.result(handle)
    assert done.status == GoalStatus.STATUS_CANCELED
    assert done.result.error_code == 0, "planner_server answers a client's cancel with NONE"
    assert "canceled by its client" in done.result.error_msg
    assert h.spin_until(lambda: h.planner.worker.idle, STUCK)


def test_a_second_goal_waits_and_the_first_succeeds_not_canceled(harness, gate):
    from action_msgs.msg import GoalStatus

    h = harness
    client, first, second = _one_planning_one_waiting(h)
    assert not h.planner.worker.running.cancel.is_set(), "the running plan was cancelled"
    gate.set()
    done_first, done_second = client.result(first), client.result(second)
    assert done_first.status == GoalStatus.STATUS_SUCCEEDED, done_first.result.error_msg
    assert math.dist(path_xy(done_first.result.path)[-1, :2], REACHABLE) < 0.3
    assert done_second.status == GoalStatus.STATUS_SUCCEEDED
    assert math.dist(path_xy(done_second.result.path)[-1, :2], (6.5, 0.6)) < 0.3


def test_a_newer_pending_goal_aborts_the_older_pending_one(harness, gate):
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h)
    client = Client(h)
    first = client.send(goal=REACHABLE, start=START)
    assert _running(h)
    second = client.send(goal=(6.5, 0.6), start=START)
    third = client.send(goal=(2.0, 3.0), start=START)
    done_second = client.result(second)                 # answered at once, before the gate opens
    assert done_second.status == GoalStatus.STATUS_ABORTED
    assert done_second.result.error_code == client.type.Result.UNKNOWN
    assert "superseded by newer request" in done_second.result.error_msg
    gate.set()
    assert client.result(first).status == GoalStatus.STATUS_SUCCEEDED
    assert client.result(third).status == GoalStatus.STATUS_SUCCEEDED


def test_under_latest_a_newer_goal_aborts_the_running_one_never_canceled(harness):
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h, request_policy="latest", **LONG)
    client = Client(h)
    first = client.send(goal=TRAPPED, start=START)
    assert _running(h)
    second = client.send(goal=REACHABLE, start=START)
    done_first, done_second = client.result(first), client.result(second)
    assert done_first.status == GoalStatus.STATUS_ABORTED, done_first.result.error_msg
    assert done_first.result.error_code == client.type.Result.UNKNOWN
    assert "superseded by newer request" in done_first.result.error_msg
    assert done_second.status == GoalStatus.STATUS_SUCCEEDED


@pytest.mark.parametrize("policy", ["queue", "latest"])
def test_a_topic_goal_never_preempts_an_action_goal(harness, gate, policy):
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h, request_policy=policy)
    client = Client(h)
    handle = client.send(goal=REACHABLE, start=START)
    assert _running(h)
    n = len(h.statuses)
    h.send_start(*START)
    h.send_goal(6.5, 0.6)
    assert h.spin_until(lambda: h.planner.worker.pending is not None, STUCK)
    assert not h.planner.worker.running.cancel.is_set()
    gate.set()
    done = client.result(handle)
    assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg
    path = h.plan_for(h.wait_success(n + 1))   # then the topic goal is planned
    assert math.dist(path_xy(path)[-1, :2], (6.5, 0.6)) < 0.3


def test_one_waiting_goal_per_action_and_one_for_the_topics(harness, gate):
    """planner_server has one pending goal per action server: a waiting route is not replaced by a
    newer to-pose goal, and a topic goal waits in a slot of its own."""
    from action_msgs.msg import GoalStatus
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    _ready(h)
    client, routes = Client(h), Client(h, route=True)
    first = client.send(goal=REACHABLE, start=START)
    assert _running(h)
    route = routes.send(goals=[(6.5, 0.6), (2.0, 3.0)], start=START)
    second = client.send(goal=(6.5, 0.6), start=START)
    n = len(h.statuses)
    h.send_start(*START)
    h.send_goal(2.0, 3.0)
    assert h.spin_until(lambda: len(h.planner.worker.pending_jobs) == 3, STUCK)
    gate.set()
    for c, handle in ((client, first), (routes, route), (client, second)):
        done = c.result(handle)
        assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg
    successes = lambda: [s for s in h.statuses[n:] if s.code == PlannerStatus.SUCCESS]  # noqa: E731
    assert h.spin_until(lambda: len(successes()) == 4, STUCK), [(s.code, s.message) for s in h.statuses[n:]]
    path = h.plan_for(successes()[-1])         # the topic goal, last
    assert math.dist(path_xy(path)[-1, :2], (2.0, 3.0)) < 0.3
    h.flush()
    assert PlannerStatus.CANCELED not in [s.code for s in h.statuses[n:]]


@pytest.mark.parametrize("goal,start,code,fragment", [
    ((1.0, 1.0), (-5.0, 1.0, 0.0), "START_OUTSIDE_MAP", "outside the map"),
    ((50.0, 1.0), START, "GOAL_OUTSIDE_MAP", "outside the map"),
    ((7.7, 2.0), START, "GOAL_OCCUPIED", "obstacle"),
    ((1.0, 1.0), (7.7, 2.0, 0.0), "START_OCCUPIED", "obstacle"),
    (TRAPPED, START, "NO_VALID_PATH", "no path"),
    ((1.0, 1.0, 0.0, "odom"), START, "TF_ERROR", "no transform from 'odom' to 'map'"),
    ((1.0, 1.0), (1.0, 1.0, 0.0, "base_link"), "TF_ERROR", "no transform from 'base_link' to 'map'"),
])
def test_bad_goals_answer_with_nav2_error_codes(harness, goal, start, code, fragment):
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h, max_resolution=2)
    client = Client(h)
    done = client.result(client.send(goal=goal, start=start))
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == getattr(client.type.Result, code), done.result.error_msg
    assert fragment in done.result.error_msg, done.result.error_msg
    assert not done.result.path.poses


@pytest.mark.parametrize("route", [False, True], ids=["to_pose", "through_poses"])
def test_an_unknown_planner_id_is_invalid_planner(harness, route):
    from action_msgs.msg import GoalStatus

    h = harness
    _ready(h, planner_ids=["GridBased", "Terrain"])
    client = Client(h, route=route)
    kwargs = dict(goals=[REACHABLE]) if route else dict(goal=REACHABLE)
    done = client.result(client.send(start=START, planner_id="Smac", **kwargs))
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == client.type.Result.INVALID_PLANNER == (301 if route else 201)
    assert "'Smac'" in done.result.error_msg and "'GridBased', 'Terrain'" in done.result.error_msg
    for known in ("", "GridBased", "Terrain"):
        done = client.result(client.send(start=START, planner_id=known, **kwargs))
        assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg


def test_use_start_false_takes_the_robots_pose_from_the_pose_topics_without_tf(harness):
    from action_msgs.msg import GoalStatus
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from node_harness import pose_msg

    h = harness
    # amcl publishes amcl_pose transient local, before the planner starts: it must still arrive.
    amcl = h.peer.create_publisher(PoseWithCovarianceStamped, "robot_pose", QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    _ready(h, replan_on_start=False)
    client = Client(h)
    done = client.result(client.send(goal=REACHABLE))            # no pose yet
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == client.type.Result.TF_ERROR and "robot's pose is unknown" in done.result.error_msg
    h.executor.remove_node(h.planner)          # restart the planner: the latched pose comes with the subscription
    h.planner.destroy_node()
    amcl.publish(pose_msg(2.0, 3.0, 0.5, cls=PoseWithCovarianceStamped))
    _ready(h, replan_on_start=False)
    assert h.spin_until(lambda: h.planner.latest_start() is not None, STUCK), "the latched robot_pose never arrived"
    client = Client(h)
    done = client.result(client.send(goal=REACHABLE))
    assert done.status == GoalStatus.STATUS_SUCCEEDED
    assert path_xy(done.result.path)[0] == pytest.approx((2.0, 3.0, 0.5), abs=1e-6)
    h.send_start(2.5, 3.0, 0.0)                 # the latest of the pose topics wins
    assert h.spin_until(lambda: h.planner.latest_start()[0][0] == 2.5, STUCK)
    done = client.result(client.send(goal=REACHABLE))
    assert path_xy(done.result.path)[0] == pytest.approx((2.5, 3.0, 0.0), abs=1e-6)
    # use_start true plans from the goal's own start, whatever the topics said.
    done = client.result(client.send(goal=REACHABLE, start=(1.0, 1.0, 0.0)))
    assert path_xy(done.result.path)[0] == pytest.approx((1.0, 1.0, 0.0), abs=1e-6)


def test_a_route_joins_its_legs_and_its_optimised_order_is_no_dearer(harness):
    from action_msgs.msg import GoalStatus
    from terrain_planner.validation import validate_path

    h = harness
    _ready(h)
    client = Client(h, route=True, ours=True)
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
    # The standard name's type plans the same route in the given order.
    nav2 = Client(h, route=True)
    done = nav2.result(nav2.send(goals=goals, start=START))
    assert done.status == GoalStatus.STATUS_SUCCEEDED
    assert np.array_equal(path_xy(done.result.path), path_xy(given.result.path))


def test_a_route_without_goals_is_nav2s_no_viapoints_given(harness):
    h = harness
    _ready(h)
    client = Client(h, route=True)
    done = client.result(client.send(goals=[], start=START))
    assert done.result.error_code == client.type.Result.NO_VIAPOINTS_GIVEN == 309


@pytest.mark.skipif(not _nav2_types(), reason="nav2_msgs is not installed (apt route without Nav2)")
def test_with_nav2_msgs_nav2s_types_take_the_standard_names(harness):
    h = harness
    _ready(h, nav2_actions="auto")
    served = {(a.name, a.glue.package) for a in h.planner.action_servers}
    assert served == {("compute_path_to_pose", "nav2_msgs"), ("compute_path_through_poses", "nav2_msgs"),
                      ("terrain_planner/compute_path_to_pose", "terrain_planner_msgs"),
                      ("terrain_planner/compute_path_through_poses", "terrain_planner_msgs")}


def test_nav2_actions_on_without_nav2_msgs_is_refused_by_name(ros_context, monkeypatch):
    import sys

    from terrain_planner.errors import InvalidInput
    from terrain_planner.ros.node import PlannerNode
    from rclpy.parameter import Parameter

    monkeypatch.setitem(sys.modules, "nav2_msgs", None)   # "import nav2_msgs" fails
    monkeypatch.setitem(sys.modules, "nav2_msgs.action", None)
    with pytest.raises(InvalidInput, match="nav2_actions is 'on' but nav2_msgs cannot be imported"):
        PlannerNode(context=ros_context, parameter_overrides=[Parameter("nav2_actions", value="on")])


def test_nav2_actions_off_serves_ours_under_the_standard_names(harness):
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


def test_on_a_threaded_executor_a_waiting_goals_accepted_cancel_ends_it_canceled(threaded_harness, gate,
                                                                                 monkeypatch):
    """A waiting goal's cancel finishes its request inside the cancel callback; the goal must not
    execute until rclpy has applied the cancel, even with the thread preempted in between (a
    group-less task ran it on another thread: ABORTED, the cancel refused, or no result at all)."""
    import time

    from action_msgs.msg import GoalStatus
    from rclpy.action import CancelResponse
    from terrain_planner.ros.actions import PlanActionServer

    accept = PlanActionServer._cancel

    def preempted(self, goal_handle):
        answer = accept(self, goal_handle)
        if answer == CancelResponse.ACCEPT:
            time.sleep(0.3)      # the thread loses the core before rclpy applies CANCEL_GOAL
        return answer
    monkeypatch.setattr(PlanActionServer, "_cancel", preempted)
    h = threaded_harness
    client, first, second = _one_planning_one_waiting(h)
    cancel = second.cancel_goal_async()
    assert h.spin_until(cancel.done, STUCK)
    assert len(cancel.result().goals_canceling) == 1
    done = client.result(second)
    assert done.status == GoalStatus.STATUS_CANCELED and done.result.error_code == 0, done.result.error_msg
    gate.set()
    assert client.result(first).status == GoalStatus.STATUS_SUCCEEDED
