"""TF through tf2_ros (ros/transforms.Tf2Transforms), with a stand-in ``tf2_ros`` module.

tf2_ros has no PyPI wheel, so the PyPI route never imports it; apt Nav2 has it.  The stand-in has the
three names the code uses, with tf2_ros's signatures (``Buffer.lookup_transform(target, source, time,
timeout=Duration)`` returning a geometry_msgs TransformStamped, ``TransformListener(buffer, node)``,
``TransformException``), so the code that reads a transform, waits for it and reports its failure
runs as it does on a robot.  What it cannot show is the real listener filling the buffer from /tf.
"""
import math
import sys
import types

import pytest

from node_harness import START, map_msg, path_xy


class _LookupError(Exception):
    pass


def _transform(x, y, yaw, flip=False):
    from geometry_msgs.msg import TransformStamped

    t = TransformStamped()
    t.transform.translation.x, t.transform.translation.y = x, y
    sign = -1.0 if flip else 1.0          # q and -q are the same rotation
    t.transform.rotation.z, t.transform.rotation.w = sign * math.sin(yaw / 2), sign * math.cos(yaw / 2)
    return t


@pytest.fixture
def fake_tf2(monkeypatch):
    """A ``tf2_ros`` module whose buffers answer from ``module.table`` and log their lookups."""
    module = types.ModuleType("tf2_ros")
    module.table, module.lookups, module.listeners = {}, [], []
    module.TransformException = _LookupError

    class Buffer:
        def lookup_transform(self, target, source, time, timeout=None):
            module.lookups.append((target, source, time.nanoseconds, timeout.nanoseconds))
            if (target, source) not in module.table:
                raise _LookupError(f'"{source}" passed to lookupTransform argument source_frame does not exist.')
            return module.table[(target, source)]

    class TransformListener:
        def __init__(self, buffer, node):
            self.buffer, self.node, self.unregistered = buffer, node, False
            module.listeners.append(self)

        def unregister(self):
            self.unregistered = True

    module.Buffer, module.TransformListener = Buffer, TransformListener
    monkeypatch.setitem(sys.modules, "tf2_ros", module)
    return module


def test_without_tf2_ros_there_is_no_tf(monkeypatch):
    from terrain_planner.ros.transforms import NoTransforms, make_transforms

    monkeypatch.setitem(sys.modules, "tf2_ros", None)           # import tf2_ros raises ImportError
    assert isinstance(make_transforms(object(), 0.5), NoTransforms)


def test_a_lookup_reads_the_latest_transform_waiting_transform_tolerance(fake_tf2):
    from terrain_planner.ros.transforms import Tf2Transforms, make_transforms

    node = object()
    tf = make_transforms(node, 0.25)
    assert isinstance(tf, Tf2Transforms) and fake_tf2.listeners[0].node is node
    fake_tf2.table[("map", "odom")] = _transform(1.0, -2.0, 2.5)
    assert tf.lookup("map", "odom", "goal") == pytest.approx((1.0, -2.0, 2.5))
    # Time() is "the latest", as planner_server asks; the wait is transform_tolerance, or none.
    assert fake_tf2.lookups[-1] == ("map", "odom", 0, 250_000_000)
    tf.lookup("map", "odom", "goal", wait=False)
    assert fake_tf2.lookups[-1][3] == 0
    fake_tf2.table[("map", "odom")] = _transform(0.0, 0.0, -3.0, flip=True)
    assert tf.lookup("map", "odom", "goal")[2] == pytest.approx(-3.0)


def test_poses_and_the_robots_pose_come_through_tf(fake_tf2):
    from terrain_planner.ros.transforms import make_transforms

    tf = make_transforms(object(), 0.1)
    fake_tf2.table[("map", "odom")] = _transform(1.0, 0.5, math.pi / 2)
    fake_tf2.table[("map", "base_link")] = _transform(2.0, 1.0, 0.25)
    assert tf.to_map((3.0, -5.0, 0.5), "odom", "map", "goal") == pytest.approx((6.0, 3.5, math.pi / 2 + 0.5))
    assert tf.to_map((3.0, -5.0, 0.5), "map", "map", "goal") == (3.0, -5.0, 0.5)
    tf.check("anything", "map", "goal")                          # TF may learn the frame later
    # The pose topics do not count when TF is there: the robot is where TF says.
    assert tf.robot_pose("map", "base_link", ((9.0, 9.0, 0.0), "map")) == pytest.approx((2.0, 1.0, 0.25))


def test_a_failed_lookup_is_transform_failed_naming_both_frames_and_the_wait(fake_tf2):
    from terrain_planner.errors import TransformFailed
    from terrain_planner.ros.transforms import make_transforms

    tf = make_transforms(object(), 0.5)
    with pytest.raises(TransformFailed) as caught:
        tf.robot_pose("map", "chassis", None)
    text = str(caught.value)
    assert "from 'chassis' to 'map'" in text and "robot's pose" in text and "0.5 s" in text
    assert "source_frame does not exist" in text                 # tf2's own reason is kept


def test_destroy_unregisters_the_listener_and_tolerates_an_older_tf2_ros(fake_tf2):
    from terrain_planner.ros.transforms import make_transforms

    tf = make_transforms(object(), 0.5)
    tf.destroy()
    assert fake_tf2.listeners[0].unregistered
    del fake_tf2.TransformListener.unregister
    make_transforms(object(), 0.5).destroy()


def test_the_node_plans_a_goal_in_odom_through_tf2_ros(harness, fake_tf2):
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient
    from terrain_planner.ros.conversions import pose_stamped
    from terrain_planner.ros.transforms import Tf2Transforms

    h = harness
    fake_tf2.table[("map", "odom")] = _transform(1.0, 0.5, math.pi / 2)
    h.start_planner(transform_tolerance=0.3)
    assert isinstance(h.planner.transforms, Tf2Transforms)
    assert fake_tf2.listeners[-1].node is h.planner
    h.send_map(map_msg())
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None, 60.0)
    glue = next(a.glue for a in h.planner.action_servers if a.name == "compute_path_to_pose")
    client = ActionClient(h.peer, glue.action_type, f"{h.namespace}/compute_path_to_pose")
    assert client.wait_for_server(timeout_sec=60.0)
    # (3, -5) in odom is (6, 3.5) in map.
    goal = glue.action_type.Goal(goal=pose_stamped(3.0, -5.0, 0.0, "odom"), start=pose_stamped(*START, "map"),
                                 use_start=True)
    sent = client.send_goal_async(goal)
    assert h.spin_until(sent.done, 60.0) and sent.result().accepted
    done = sent.result().get_result_async()
    assert h.spin_until(done.done, 60.0)
    assert done.result().status == GoalStatus.STATUS_SUCCEEDED, done.result().result.error_msg
    assert math.dist(path_xy(done.result().result.path)[-1, :2], (6.0, 3.5)) < 0.3
    assert ("map", "odom", 0, 300_000_000) in fake_tf2.lookups
