"""TF through tf2_ros (ros/transforms.Tf2Transforms), with a stand-in ``tf2_ros`` module.

tf2_ros has no PyPI wheel, so the PyPI route never imports it; apt Nav2 has it.  The stand-in has the
three names the code uses, with tf2_ros's signatures (``Buffer.lookup_transform(target, source, time,
timeout=Duration)`` returning a geometry_msgs TransformStamped, ``TransformListener(buffer, node)``,
``TransformException``), so the code that reads a transform, waits for it and reports its failure
runs as it does on a robot (the stand-in is conftest's ``fake_tf2``; the node planning through it is in
test_node_nav2).  What it cannot show is the real listener filling the buffer from /tf.
"""
import math
import sys

import pytest

from node_harness import transform_msg


def test_without_tf2_ros_there_is_no_tf(monkeypatch):
    from terrain_planner.ros.transforms import NoTransforms, make_transforms

    monkeypatch.setitem(sys.modules, "tf2_ros", None)           # import tf2_ros raises ImportError
    assert isinstance(make_transforms(object(), 0.5), NoTransforms)


def test_a_lookup_reads_the_latest_transform_waiting_transform_tolerance(fake_tf2):
    from terrain_planner.ros.transforms import Tf2Transforms, make_transforms

    node = object()
    tf = make_transforms(node, 0.25)
    assert isinstance(tf, Tf2Transforms) and fake_tf2.listeners[0].node is node
    fake_tf2.table[("map", "odom")] = transform_msg(1.0, -2.0, 2.5)
    assert tf.lookup("map", "odom", "goal") == pytest.approx((1.0, -2.0, 2.5))
    # Time() is "the latest", as planner_server asks; the wait is transform_tolerance, or none.
    assert fake_tf2.lookups[-1] == ("map", "odom", 0, 250_000_000)
    tf.lookup("map", "odom", "goal", wait=False)
    assert fake_tf2.lookups[-1][3] == 0
    fake_tf2.table[("map", "odom")] = transform_msg(0.0, 0.0, -3.0, flip=True)
    assert tf.lookup("map", "odom", "goal")[2] == pytest.approx(-3.0)


def test_poses_and_the_robots_pose_come_through_tf(fake_tf2):
    from terrain_planner.ros.transforms import make_transforms

    tf = make_transforms(object(), 0.1)
    fake_tf2.table[("map", "odom")] = transform_msg(1.0, 0.5, math.pi / 2)
    fake_tf2.table[("map", "base_link")] = transform_msg(2.0, 1.0, 0.25)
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
