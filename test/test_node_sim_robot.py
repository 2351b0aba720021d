"""The ``sim_robot`` node in-process (issue 21 item 5): it follows a published Path, stops on an
empty one, and the planner plans an action goal with use_start false from its ``robot_pose``.

Nothing is decided by wall-clock time: the sim takes one model step per timer tick, so what it
drives does not depend on how fast the ticks come (``real_time_factor`` only shortens the test),
and "it stays stopped" is read over a counted number of steps (Odometry messages).  The timeouts
only stop a stuck test.
"""
import json
import math

import numpy as np
import pytest

from node_harness import grid, map_msg, path_xy, pose_msg, terrain_msg, unique_namespace

STUCK = 60.0
FAST = 20.0           # real_time_factor: the drive's figures do not depend on it


def _path_msg(poses, frame="map"):
    from nav_msgs.msg import Path
    from terrain_planner.ros.conversions import pose_stamped

    msg = Path()
    msg.header.frame_id = frame
    msg.poses = [pose_stamped(x, y, yaw, frame) for x, y, yaw in poses]
    return msg


def _straight(x0=1.0, y0=1.0, length=2.0, h=0.05):
    xs = x0 + np.arange(0.0, length + 1e-9, h)
    return np.column_stack([xs, np.full_like(xs, y0), np.zeros_like(xs)])


def _curved(x0=1.0, y0=1.0, h=0.05):
    """1 m straight, a quarter circle of radius 1 m to the left, 0.5 m straight (a Dubins-like path
    whose curvature jumps at 1/1 m, within the TXT-1's 1/0.572 m)."""
    pts = [(x0 + s, y0, 0.0) for s in np.arange(0.0, 1.0, h)]
    for a in np.arange(0.0, math.pi / 2, h):
        pts.append((x0 + 1.0 + math.sin(a), y0 + 1.0 - math.cos(a), a))
    for s in np.arange(0.0, 0.5 + 1e-9, h):
        pts.append((x0 + 2.0, y0 + 1.0 + s, math.pi / 2))
    return np.array(pts)


class Sim:
    """A sim_robot node on the test's context with a peer that publishes plans and records outputs."""

    def __init__(self, ctx, executor, namespace=None, **params):
        import rclpy
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Odometry, Path
        from rclpy.parameter import Parameter
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import String
        from terrain_planner.ros.sim_robot import SimRobot

        self.executor = executor
        self.namespace = namespace or unique_namespace()
        params.setdefault("real_time_factor", FAST)
        self.node = SimRobot(context=ctx, namespace=self.namespace,
                             parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
        self.peer = rclpy.create_node("sim_test_peer", context=ctx, namespace=self.namespace)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.plan_pub = self.peer.create_publisher(Path, "plan", latched)
        self.odoms, self.poses, self.reports = [], [], []
        self.peer.create_subscription(Odometry, "odom", self.odoms.append, 100)
        self.peer.create_subscription(PoseWithCovarianceStamped, "robot_pose", self.poses.append, latched)
        self.peer.create_subscription(String, "tracking_report", lambda m: self.reports.append(json.loads(m.data)),
                                      latched)
        for node in (self.node, self.peer):
            executor.add_node(node)
        assert self.spin_until(lambda: self.plan_pub.get_subscription_count() > 0 and self.poses)

    def spin_until(self, predicate, timeout=STUCK):
        import time
        deadline = time.monotonic() + timeout
        while not predicate() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)
        return bool(predicate())

    def pose(self):
        """The latest robot_pose as (x, y, yaw)."""
        from terrain_planner.ros.conversions import pose_from_msg
        return np.array(pose_from_msg(self.poses[-1].pose.pose, "robot_pose"))

    def close(self):
        for node in (self.node, self.peer):
            self.executor.remove_node(node)
            node.destroy_node()


@pytest.fixture
def sim_factory(ros_context, ros_executor):
    made = []

    def make(**kw):
        made.append(Sim(ros_context, ros_executor, **kw))
        return made[-1]
    yield make
    for s in made:
        s.close()


@pytest.mark.parametrize("shape", ["straight", "curved"])
def test_the_sim_follows_a_published_path_and_its_pose_ends_at_the_end(sim_factory, shape):
    """From rest at the path's start the sim drives exactly what tracking.drive drives (one model step
    per tick, so the same samples and the same report), and its last robot_pose is the path's end
    within the tracker's bound: 1 mm on a straight (drive stops within 1 mm of a segment's end), and
    on the curve, whose curvature jumps by 1/1 m twice, within the junction bound's |dC| for a jump
    to full lock (test_core_tracking: 91 mm at 1 m/s), which a smaller jump stays within."""
    from terrain_planner.simulation import CarModel
    from terrain_planner.tracking import drive

    poses = _straight() if shape == "straight" else _curved()
    sim = sim_factory(x=float(poses[0, 0]), y=float(poses[0, 1]), yaw=float(poses[0, 2]))
    sim.plan_pub.publish(_path_msg(poses))
    assert sim.spin_until(lambda: sim.reports), "no tracking_report"
    got = sim.reports[-1]
    want = drive(poses, CarModel.txt1()).report.to_dict()
    want.pop("collisions")
    assert "collisions" not in got                         # no map in the sim: nothing was counted
    for key, value in want.items():
        assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
    assert got["reached_goal"] is True
    assert got["path_length_m"] == pytest.approx(2.0 if shape == "straight" else 1.5 + math.pi / 2, abs=1e-6)
    end = sim.pose()
    assert sim.spin_until(lambda: np.allclose(sim.pose(), end)) and not sim.node.follower.driving
    bound = 1e-3 if shape == "straight" else 0.091
    assert math.hypot(*(end[:2] - poses[-1, :2])) <= bound
    assert got["max_cross_track_m"] <= bound
    if shape == "curved":
        assert got["max_cross_track_m"] > 1e-3              # the jumps do cost something
    # Odometry: the pose in the map frame, the car's twist in base_link, standing still at the end.
    odom = sim.odoms[-1]
    assert (odom.header.frame_id, odom.child_frame_id) == ("map", "base_link")
    assert odom.twist.twist.linear.x == 0.0
    moving = [o.twist.twist.linear.x for o in sim.odoms if o.twist.twist.linear.x != 0.0]
    assert moving and max(moving) == pytest.approx(1.0)


def test_an_empty_plan_stops_the_car_and_a_new_plan_is_tracked_from_where_it_is(sim_factory):
    from nav_msgs.msg import Path

    sim = sim_factory(x=1.0, y=1.0, yaw=0.0)
    sim.plan_pub.publish(_path_msg(_straight(length=8.0)))
    assert sim.spin_until(lambda: sim.node.follower.state.x > 1.5), "the car never moved"
    sim.plan_pub.publish(Path(header=_path_msg([]).header))
    assert sim.spin_until(lambda: not sim.node.follower.driving), "the empty plan did not stop the car"
    stopped = sim.node.follower.state
    def at_stop(o):
        return (o.pose.pose.position.x, o.pose.pose.position.y) == (stopped.x, stopped.y)
    # Odometry of steps before the stop may still be on its way: count from the first one at the stop.
    since = lambda: next((k for k, o in enumerate(sim.odoms) if at_stop(o)), len(sim.odoms))  # noqa: E731
    assert sim.spin_until(lambda: len(sim.odoms) - since() >= 50), "fewer than 50 steps after the stop"
    assert (sim.node.follower.state.x, sim.node.follower.state.y) == (stopped.x, stopped.y)
    after = sim.odoms[since():]
    # The first carries the speed of the step that brought the car there; every later one stands.
    assert all(at_stop(o) for o in after) and all(o.twist.twist.linear.x == 0.0 for o in after[1:])
    assert not sim.reports                                   # a dropped plan is not a finished one
    assert sim.spin_until(lambda: sim.pose()[0] == pytest.approx(stopped.x, abs=1e-9))
    assert stopped.x < 9.0 - 1.0
    # A new plan that starts behind the car (made from an older pose) is tracked from where it is.
    sim.plan_pub.publish(_path_msg(_straight(x0=1.0, y0=1.0, length=3.0)))
    assert sim.spin_until(lambda: sim.reports), "the new plan never finished"
    assert math.hypot(*(sim.pose()[:2] - (4.0, 1.0))) < 1e-3


def test_a_plan_in_another_frame_or_a_single_pose_stops_the_car(sim_factory):
    sim = sim_factory(x=1.0, y=1.0)
    sim.plan_pub.publish(_path_msg(_straight(length=8.0)))
    assert sim.spin_until(lambda: sim.node.follower.state.x > 1.3)
    sim.plan_pub.publish(_path_msg(_straight(length=8.0), frame="odom"))
    assert sim.spin_until(lambda: not sim.node.follower.driving)
    sim.plan_pub.publish(_path_msg(_straight(length=8.0)))
    assert sim.spin_until(lambda: sim.node.follower.driving)
    sim.plan_pub.publish(_path_msg([(2.0, 1.0, 0.0)]))
    assert sim.spin_until(lambda: not sim.node.follower.driving)
    assert not sim.reports


def test_bad_parameters_refuse_to_start_naming_the_value(ros_context):
    from rclpy.parameter import Parameter
    from terrain_planner.errors import InvalidInput
    from terrain_planner.ros.sim_robot import SimRobot

    for name, value, words in (("wheelbase", -0.3, "wheelbase"), ("real_time_factor", 0.0, "real_time_factor"),
                               ("control_rate", 0.0, "control_rate")):
        with pytest.raises(InvalidInput, match=words):
            SimRobot(context=ros_context, namespace=unique_namespace(),
                     parameter_overrides=[Parameter(name, value=value)])


def test_an_action_goal_without_start_plans_from_the_sims_robot_pose(harness, ros_context, ros_executor):
    """The planner (as Harness.start_planner starts it) and the sim in one namespace: a goal with
    use_start false plans from the sim's robot_pose, the sim drives that plan to its end, and the
    next such goal plans from where the car stopped."""
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient

    h = harness
    sim = Sim(ros_context, ros_executor, namespace=h.namespace, x=2.0, y=1.5, yaw=0.3)
    try:
        h.start_planner(replan_on_start=False)
        h.send_map(map_msg(grid()))
        h.send_terrain(terrain_msg())
        assert h.spin_until(lambda: h.planner.inputs().occupancy is not None
                            and h.planner.inputs().terrain is not None, STUCK)
        assert h.spin_until(lambda: h.planner.latest_start() is not None, STUCK), "robot_pose never reached the planner"
        glue = next(a.glue for a in h.planner.action_servers if a.name == "compute_path_to_pose")
        client = ActionClient(h.peer, glue.action_type, f"{h.namespace}/{glue.name}")
        assert client.wait_for_server(timeout_sec=STUCK)

        def plan_to(x, y):
            goal = glue.action_type.Goal()
            goal.goal = pose_msg(x, y, 0.0)
            goal.use_start = False
            future = client.send_goal_async(goal)
            assert h.spin_until(future.done, STUCK) and future.result().accepted
            result = future.result().get_result_async()
            assert h.spin_until(result.done, STUCK)
            assert result.result().status == GoalStatus.STATUS_SUCCEEDED, result.result().result.error_msg
            return path_xy(result.result().result.path)

        first = plan_to(7.0, 2.0)
        assert first[0] == pytest.approx((2.0, 1.5, 0.3), abs=1e-6)
        assert sim.spin_until(lambda: sim.reports), "the sim never finished the planned path"
        report = sim.reports[-1]
        assert report["reached_goal"] and report["max_cross_track_m"] < 0.091
        end = sim.node.follower.state
        assert math.hypot(end.x - first[-1, 0], end.y - first[-1, 1]) < 0.01
        assert h.spin_until(lambda: h.planner.latest_start()[0][:2] == pytest.approx((end.x, end.y), abs=1e-9), STUCK)
        second = plan_to(3.0, 2.5)
        assert second[0] == pytest.approx((end.x, end.y, end.yaw), abs=1e-6)
        client.destroy()
    finally:
        sim.close()
