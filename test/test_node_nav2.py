"""The node as a Nav2 drop-in (issue 20): the lifecycle a lifecycle_manager drives, TF for starts and
goals, the services the stock behaviour trees call, the bond, and the footprint rule.

The lifecycle is driven through the node's own ``change_state`` service, as Nav2's lifecycle_manager
drives it.  TF is a stand-in transform source with the same interface as the tf2_ros one (tf2_ros is
not on the PyPI route); the node's code that uses it is the same.  The default source through a
stand-in tf2_ros module is here too; Tf2Transforms itself is in test_node_transforms.py.
"""
import math

import numpy as np
import pytest

from node_harness import RES, START, grid, map_msg, path_xy, terrain_msg, transform_msg

STUCK = 60.0
REACHABLE = (6.0, 3.5)


def _pose(x, y, yaw=0.0, frame="map"):
    from terrain_planner.ros.conversions import pose_stamped
    return pose_stamped(x, y, yaw, frame)


class StaticTransforms:
    """TF from a table: (target, source) -> the planar transform (x [m], y [m], yaw [rad])."""

    def __new__(cls, table):
        from terrain_planner.errors import TransformFailed
        from terrain_planner.ros.transforms import Transforms

        class Table(Transforms):
            description = "a static table (test)"

            def lookup(self, target, source, what, wait=True):
                if (target, source) not in table:
                    raise TransformFailed(f"no transform from {source!r} to {target!r} for the {what}")
                return table[(target, source)]
        return Table()


def _with_map_and_start(h, **params):
    """The planner started with ``params``, holding the test map and START."""
    h.start_planner(**params)
    h.send_map(map_msg())
    h.send_start(*START)
    assert h.spin_until(lambda: h.planner.latest_start() is not None and h.planner.inputs().occupancy is not None,
                        STUCK)


def _change_state(h, label):
    """Ask the node's change_state service for a transition, as the lifecycle_manager does."""
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState

    client = h.peer.create_client(ChangeState, f"{h.planner.get_fully_qualified_name()}/change_state")
    assert client.wait_for_service(timeout_sec=STUCK)
    future = client.call_async(ChangeState.Request(transition=Transition(label=label)))
    assert h.spin_until(future.done, STUCK)
    h.peer.destroy_client(client)
    return future.result().success


def _standard_client(h):
    from rclpy.action import ActionClient

    glue = next(a.glue for a in h.planner.action_servers if a.name == "compute_path_to_pose")
    return glue.action_type, ActionClient(h.peer, glue.action_type, f"{h.namespace}/compute_path_to_pose")


def _send(h, client, action_type, goal=REACHABLE, start=START, frame="map", start_frame="map"):
    msg = action_type.Goal(goal=_pose(*goal, frame=frame))
    if start is not None:
        msg.start, msg.use_start = _pose(*start, frame=start_frame), True
    future = client.send_goal_async(msg)
    assert h.spin_until(future.done, STUCK)
    return future.result()


def _result(h, handle):
    future = handle.get_result_async()
    assert h.spin_until(future.done, STUCK)
    return future.result()


def _start_unconfigured(h, **params):
    """The planner with autostart false; returns it (not connected: it has no topics yet)."""
    from rclpy.parameter import Parameter
    from terrain_planner.ros.node import PlannerNode

    overrides = [Parameter("autostart", value=False)] + [Parameter(k, value=v) for k, v in params.items()]
    h.planner = PlannerNode(context=h.ctx, namespace=h.namespace, parameter_overrides=overrides)
    h.executor.add_node(h.planner)
    return h.planner


def test_lifecycle_unconfigured_inactive_active_deactivated_cleanup_configure(harness):
    from action_msgs.msg import GoalStatus
    from rclpy.parameter import Parameter

    h = harness
    node = _start_unconfigured(h)
    assert node.lifecycle_state() == "unconfigured" and node.worker is None and node.action_servers == []
    assert h.map_pub.get_subscription_count() == 0          # no topics before activate
    assert _change_state(h, "configure")
    assert node.lifecycle_state() == "inactive" and node.worker is not None
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    assert not _send(h, client, action_type).accepted, "an inactive planner accepted a goal"
    assert _change_state(h, "activate")
    assert node.lifecycle_state() == "active"
    h.send_map(map_msg())
    assert h.spin_until(lambda: node.inputs().occupancy is not None, STUCK)
    handle = _send(h, client, action_type)
    assert handle.accepted and _result(h, handle).status == GoalStatus.STATUS_SUCCEEDED
    assert _change_state(h, "deactivate")
    assert node.lifecycle_state() == "inactive"
    assert not _send(h, client, action_type).accepted, "a deactivated planner accepted a goal"
    # Cleanup drops everything; parameters set meanwhile are read by the next configure.
    assert _change_state(h, "cleanup")
    assert node.lifecycle_state() == "unconfigured" and node.worker is None and node.inputs().occupancy is None
    node.set_parameters([Parameter("max_planning_time", value=7.5), Parameter("heuristic", value="manhattan")])
    assert _change_state(h, "configure") and _change_state(h, "activate")
    assert node.settings.max_planning_time == 7.5 and node.settings.heuristic == "manhattan"
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    h.send_map(map_msg())                    # transient local: the map comes again with the new subscription
    assert h.spin_until(lambda: node.inputs().occupancy is not None, STUCK)
    handle = _send(h, client, action_type)
    assert _result(h, handle).status == GoalStatus.STATUS_SUCCEEDED
    assert _change_state(h, "shutdown")
    assert node.lifecycle_state() == "finalized" and node.worker is None


def _long_goal(h):
    """The planner with a walled-in goal being planned (it searches for tens of seconds): the action
    type and the goal's handle."""
    ring = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
    h.start_planner(max_resolution=16, max_planning_time=60.0)
    h.send_map(map_msg(grid(ring)))
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None, STUCK)
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    return action_type, _send(h, client, action_type, goal=(8.5, 2.0))


def test_deactivate_ends_a_running_plan_aborted_not_canceled(harness):
    from action_msgs.msg import GoalStatus

    h = harness
    action_type, handle = _long_goal(h)
    assert h.spin_until(lambda: h.planner.worker.running is not None, STUCK)
    assert _change_state(h, "deactivate")
    done = _result(h, handle)
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == action_type.Result.UNKNOWN and "deactivated" in done.result.error_msg


def test_a_configure_with_bad_parameters_fails_and_says_why(harness, caplog):
    h = harness
    node = _start_unconfigured(h, footprint="[[0, 0], [1, 0]]")
    assert not _change_state(h, "configure")
    assert node.lifecycle_state() == "unconfigured" and "footprint" in node._transition_error


def test_autostart_with_bad_parameters_refuses_to_start(ros_context):
    from rclpy.parameter import Parameter
    from terrain_planner.errors import InvalidInput
    from terrain_planner.ros.node import PlannerNode

    with pytest.raises(InvalidInput, match="footprint"):
        PlannerNode(context=ros_context, parameter_overrides=[Parameter("footprint", value="[[0, 0], [1, 0]]")])


def test_with_footprint_and_robot_radius_the_footprint_is_used(harness):
    h = harness
    node = h.start_planner(footprint="[[0.45, 0.15], [0.45, -0.15], [-0.1, -0.15], [-0.1, 0.15]]",
                           robot_radius=0.3)
    assert node.settings.vehicle.robot_radius == 0.0 and len(node.settings.vehicle.footprint) == 4


def _tf_planner(h, table, **params):
    from rclpy.parameter import Parameter
    from terrain_planner.ros.node import PlannerNode

    overrides = [Parameter(k, value=v) for k, v in params.items()]
    h.planner = PlannerNode(context=h.ctx, namespace=h.namespace, parameter_overrides=overrides,
                            transforms=lambda node, timeout: StaticTransforms(table))
    h.executor.add_node(h.planner)
    assert h.spin_until(lambda: h.goal_pub.get_subscription_count() > 0, STUCK)
    h.send_map(map_msg())
    h.send_terrain(terrain_msg())
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None, STUCK)
    return h.planner


def test_tf_transforms_goals_and_starts_and_gives_the_robots_pose(harness):
    from action_msgs.msg import GoalStatus

    h = harness
    # odom sits at (1, 0.5) in map, turned a quarter; the robot at (1, 0.5) in odom.
    table = {("map", "odom"): (1.0, 0.5, math.pi / 2), ("map", "base_link"): (2.0, 1.0, 0.25)}
    _tf_planner(h, table)
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    # A goal at (3, -5) in odom is (1 + 5, 0.5 + 3) = (6, 3.5) in map.
    done = _result(h, _send(h, client, action_type, goal=(3.0, -5.0, 0.0), frame="odom"))
    assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg
    xy = path_xy(done.result.path)
    assert xy[0] == pytest.approx(START, abs=1e-6) and math.dist(xy[-1, :2], REACHABLE) < 0.3
    # use_start false: the robot's pose from TF (map <- base_link).
    done = _result(h, _send(h, client, action_type, start=None))
    assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg
    assert path_xy(done.result.path)[0] == pytest.approx((2.0, 1.0, 0.25), abs=1e-6)
    # A start in odom.
    done = _result(h, _send(h, client, action_type, start=(0.5, -0.5, 0.0), start_frame="odom"))
    assert path_xy(done.result.path)[0] == pytest.approx((1.5, 1.0, math.pi / 2), abs=1e-6)


def test_the_node_plans_a_goal_in_odom_through_tf2_ros(harness, fake_tf2):
    """The default transform source, with tf2_ros importable (conftest's stand-in)."""
    from action_msgs.msg import GoalStatus
    from terrain_planner.ros.transforms import Tf2Transforms

    h = harness
    fake_tf2.table[("map", "odom")] = transform_msg(1.0, 0.5, math.pi / 2)
    h.start_planner(transform_tolerance=0.3)
    assert isinstance(h.planner.transforms, Tf2Transforms) and fake_tf2.listeners[-1].node is h.planner
    h.send_map(map_msg())
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None, STUCK)
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    # (3, -5) in odom is (6, 3.5) in map.
    done = _result(h, _send(h, client, action_type, goal=(3.0, -5.0, 0.0), frame="odom"))
    assert done.status == GoalStatus.STATUS_SUCCEEDED, done.result.error_msg
    assert math.dist(path_xy(done.result.path)[-1, :2], REACHABLE) < 0.3
    assert ("map", "odom", 0, 300_000_000) in fake_tf2.lookups


def test_a_frame_without_a_transform_is_tf_error_naming_the_frames(harness):
    from action_msgs.msg import GoalStatus

    h = harness
    _tf_planner(h, {}, robot_base_frame="chassis")
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    done = _result(h, _send(h, client, action_type, frame="odom"))
    assert done.status == GoalStatus.STATUS_ABORTED
    assert done.result.error_code == action_type.Result.TF_ERROR == 202
    assert "no transform from 'odom' to 'map'" in done.result.error_msg
    done = _result(h, _send(h, client, action_type, start=None))
    assert done.result.error_code == action_type.Result.TF_ERROR
    assert "'chassis'" in done.result.error_msg and "'map'" in done.result.error_msg


def test_a_map_in_another_frame_than_global_frame_is_refused(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    h.start_planner()
    status = h.expect_one_status(lambda: h.send_map(map_msg(frame="odom")))
    assert status.code == PlannerStatus.INVALID_INPUT and "global_frame is 'map'" in status.message
    assert h.planner.inputs().occupancy is None


def _service(h, name):
    from terrain_planner.ros.services import service_types

    types = service_types("auto")
    srv = types.is_path_valid if name == "is_path_valid" else types.clear
    client = h.peer.create_client(srv, f"{h.namespace}/{name}")
    assert client.wait_for_service(timeout_sec=STUCK)
    return srv, client


def _call(h, client, request):
    future = client.call_async(request)
    assert h.spin_until(future.done, STUCK)
    return future.result()


def test_is_path_valid_true_on_a_good_path_false_with_indices_through_a_wall(harness):
    from nav_msgs.msg import Path

    h = harness
    _with_map_and_start(h)
    n = len(h.statuses)
    h.send_goal(*REACHABLE)
    path = h.plan_for(h.wait_success(n))
    srv, client = _service(h, "is_path_valid")
    answer = _call(h, client, srv.Request(path=path))
    assert answer.is_valid and list(answer.invalid_pose_indices) == []
    # A wall across the path's middle: the poses whose step crosses it are named.
    xy = path_xy(path)
    mid = xy[len(xy) // 2]
    wall = (mid[0] - 0.2, 0.0, mid[0] + 0.2, 4.0)
    h.send_map(map_msg(grid([wall])))
    assert h.spin_until(lambda: h.planner.inputs().versions[0] == 2, STUCK)
    answer = _call(h, client, srv.Request(path=path))
    assert not answer.is_valid
    bad = list(answer.invalid_pose_indices)
    # Every step that crosses the wall's centre line is named, and only steps at the wall are.
    centre = [i for i in range(len(xy) - 1) if min(xy[i, 0], xy[i + 1, 0]) <= mid[0] <= max(xy[i, 0], xy[i + 1, 0])]
    assert centre and set(centre) <= set(bad), (centre, bad)
    assert all(max(xy[i, 0], xy[i + 1, 0]) >= wall[0] - RES and min(xy[i, 0], xy[i + 1, 0]) <= wall[2] + RES
               for i in bad), bad
    assert not _call(h, client, srv.Request(path=Path())).is_valid      # an empty path is not valid
    # Once the robot is past the wall, the stretch behind it is not checked (planner_server's rule).
    far = xy[max(bad) + 5]
    h.send_start(float(far[0]), float(far[1]), float(far[2]))
    assert h.spin_until(lambda: h.planner.latest_start()[0][0] == pytest.approx(far[0]), STUCK)
    answer = _call(h, client, srv.Request(path=path))
    assert answer.is_valid and list(answer.invalid_pose_indices) == []


def test_the_clear_service_makes_the_next_plan_rebuild_its_world(harness):
    h = harness
    _with_map_and_start(h)
    n = len(h.statuses)
    h.send_goal(*REACHABLE)
    h.wait_success(n)
    first = h.planner.last_plan.world
    n = len(h.statuses)
    h.send_goal(6.5, 0.6)
    h.wait_success(n)
    assert h.planner.last_plan.world is first          # cached: the inputs did not change
    srv, client = _service(h, "global_costmap/clear_entirely_global_costmap")
    _call(h, client, srv.Request())
    n = len(h.statuses)
    h.send_goal(*REACHABLE)
    h.wait_success(n)
    assert h.planner.last_plan.world is not first, "the clear did not drop the cached world"


def test_the_clear_service_takes_its_name_from_the_parameter(harness):
    h = harness
    h.start_planner(costmap_clear_service="my_costmap/clear")
    assert "my_costmap/clear" in h.planner.planner_services.names
    _service(h, "my_costmap/clear")


def test_a_bond_heartbeats_while_active_and_breaks_on_deactivate(harness):
    pytest.importorskip("bond.msg")
    from bond.msg import Status

    h = harness
    beats = []
    h.peer.create_subscription(Status, "bond", beats.append, 10)
    node = h.start_planner()
    assert h.spin_until(lambda: len(beats) >= 3, STUCK), "no heartbeats on bond"
    assert {b.id for b in beats} == {node.get_name()} and all(b.active for b in beats)
    assert beats[0].heartbeat_timeout == pytest.approx(4.0) and beats[0].heartbeat_period == pytest.approx(0.1)
    assert _change_state(h, "deactivate")
    assert h.spin_until(lambda: any(not b.active for b in beats), STUCK), "the bond was not broken"
    count = len(beats)
    h.spin_for(0.3)
    assert len(beats) == count, "heartbeats went on after deactivate"


def test_nav2_params_yaml_configures_the_node_for_a_lifecycle_manager(harness):
    from pathlib import Path as FilePath

    import yaml

    path = FilePath(__file__).resolve().parents[1] / "config" / "nav2_params.yaml"
    params = yaml.safe_load(path.read_text())["/**/planner_server"]["ros__parameters"]
    h = harness
    node = h.planner = __import__("terrain_planner.ros.node", fromlist=["PlannerNode"]).PlannerNode(
        context=h.ctx, namespace=h.namespace,
        cli_args=["--ros-args", "-r", "__node:=planner_server", "--params-file", str(path)])
    h.executor.add_node(node)
    assert node.lifecycle_state() == "unconfigured"
    assert _change_state(h, "configure") and _change_state(h, "activate")
    s = node.settings
    assert s.goal_heading and s.goal_heading_tolerance < 0.25
    assert s.vehicle.footprint and tuple(params["planner_ids"]) == tuple(node._values["planner_ids"])
    assert np.isfinite(s.max_planning_time)


def test_a_shutdown_while_a_goal_plans_still_answers_the_goal(harness):
    from action_msgs.msg import GoalStatus

    h = harness
    action_type, handle = _long_goal(h)
    result = handle.get_result_async()
    assert h.spin_until(lambda: h.planner.worker.running is not None, STUCK)
    assert _change_state(h, "shutdown")
    assert h.spin_until(result.done, STUCK), "the goal got no result"
    assert result.result().status == GoalStatus.STATUS_ABORTED


def test_a_cancel_after_the_plan_returned_is_refused_not_reported_canceled(harness, monkeypatch):
    """A client's cancel that lands once the plan's answer is decided is rejected: the goal ends
    with the plan it got (SUCCEEDED), never CANCELED with a path."""
    import threading

    from action_msgs.msg import GoalStatus
    from terrain_planner.ros.node import PlannerNode

    h = harness
    h.start_planner()
    h.send_map(map_msg())
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None, STUCK)
    reporting, release = threading.Event(), threading.Event()
    report = PlannerNode._report

    def held(self, *args, **kwargs):   # the plan has returned; its result is not stored yet
        reporting.set()
        release.wait(STUCK)
        return report(self, *args, **kwargs)
    monkeypatch.setattr(PlannerNode, "_report", held)
    action_type, client = _standard_client(h)
    assert client.wait_for_server(timeout_sec=STUCK)
    handle = _send(h, client, action_type)
    assert h.spin_until(reporting.is_set, STUCK)
    cancel = handle.cancel_goal_async()
    assert h.spin_until(cancel.done, STUCK)
    assert not cancel.result().goals_canceling, "a cancel was accepted after the plan returned"
    release.set()
    done = _result(h, handle)
    assert done.status == GoalStatus.STATUS_SUCCEEDED and done.result.path.poses


# --- Deactivate and cleanup against input callbacks already running (a MultiThreadedExecutor runs the
# inputs' group beside the lifecycle's). The sleeps stand for a thread losing its core, or a large map's
# conversion: they widen a window, they do not time anything.

def test_a_topic_request_admitted_as_deactivate_begins_is_ended_by_it(threaded_harness, monkeypatch):
    import threading
    import time

    from terrain_planner import worker as worker_module
    from terrain_planner_msgs.msg import PlannerStatus

    submit, admitted = worker_module.PlanningWorker.submit, threading.Event()

    def preempted(self, job):
        if job.label == "goal_pose":
            admitted.set()
            time.sleep(0.5)      # between "the node is active" and the hand-over
        return submit(self, job)
    monkeypatch.setattr(worker_module.PlanningWorker, "submit", preempted)
    h = threaded_harness
    _with_map_and_start(h, replan_on_start=False)
    n = len(h.statuses)
    h.send_goal(*REACHABLE)
    assert h.spin_until(admitted.is_set, STUCK)
    assert _change_state(h, "deactivate")
    h.spin_for(1.0)
    statuses = h.statuses[n:]
    assert len(statuses) == 1, [s.message for s in statuses]      # the request was answered, once
    assert statuses[0].code != PlannerStatus.SUCCESS and "deactivated" in statuses[0].message
    assert h.planner.last_plan is None, "a plan was made while the node was inactive"


def test_a_map_converted_across_a_cleanup_is_not_kept(threaded_harness, monkeypatch):
    import threading
    import time

    from terrain_planner.ros import conversions as conv

    h = threaded_harness
    h.start_planner()
    convert, converting = conv.occupancy_from_msg, threading.Event()

    def slow(msg, *args, **kwargs):
        grid_ = convert(msg, *args, **kwargs)
        converting.set()
        time.sleep(0.5)
        return grid_
    monkeypatch.setattr(conv, "occupancy_from_msg", slow)
    h.send_map(map_msg())
    assert h.spin_until(converting.is_set, STUCK)
    assert _change_state(h, "deactivate") and _change_state(h, "cleanup")
    h.spin_for(1.0)
    assert h.planner.inputs().occupancy is None, "a map received before the cleanup outlived it"


def test_a_goal_pose_read_across_a_deactivate_is_not_planned_on_reactivation(threaded_harness, monkeypatch):
    import threading
    import time

    from terrain_planner.ros import conversions as conv

    h = threaded_harness
    _with_map_and_start(h)
    read, reading = conv.pose_from_msg, threading.Event()

    def slow(pose, what, *args, **kwargs):
        p = read(pose, what, *args, **kwargs)
        if what == "goal_pose":
            reading.set()
            time.sleep(0.5)
        return p
    monkeypatch.setattr(conv, "pose_from_msg", slow)
    n = len(h.statuses)
    h.send_goal(*REACHABLE)
    assert h.spin_until(reading.is_set, STUCK)
    assert _change_state(h, "deactivate")
    h.spin_for(1.0)
    assert _change_state(h, "activate")       # the latched map comes again: replan_on_map_update
    h.spin_for(1.0)
    assert h.planner.last_plan is None and len(h.statuses) == n, \
        "the goal sent before the deactivate was planned after the activate"
