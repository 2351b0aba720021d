"""The node compiles or loads its kernels when it starts, before it accepts goals, and logs how long
(issue 19, item 3).

The kernels may be warm already in this process (another test planned before), so the test clears
the once-per-process flag first: only a warm-up the node itself runs can set it again.
"""
import re

import pytest

from node_harness import Harness

#: The start-up log line.
LOGGED = re.compile(r"compiled kernels loaded in \d+\.\d\d s, ")


@pytest.fixture
def cold_flag(monkeypatch):
    """``kernels.is_warm()`` false for the test: its events replaced by fresh ones."""
    from terrain_planner import kernels

    monkeypatch.setattr(kernels, "_done", type(kernels._done)())
    monkeypatch.setattr(kernels, "_warming", type(kernels._warming)())
    return kernels


def test_node_warms_its_kernels_before_it_subscribes(ros_context, ros_executor, cold_flag, monkeypatch):
    import rclpy.node
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    kernels = cold_flag
    warm_at_subscription = []
    subscribe = rclpy.node.Node.create_subscription

    def recording(self, msg_type, topic, *args, **kwargs):
        if type(self).__name__ == "PlannerNode":
            warm_at_subscription.append((topic, kernels.is_warm()))
        return subscribe(self, msg_type, topic, *args, **kwargs)

    monkeypatch.setattr(rclpy.node.Node, "create_subscription", recording)
    h = Harness(ros_context, ros_executor)
    logs = []
    # /rosout keeps a publisher's last messages for late subscribers (transient local).
    h.peer.create_subscription(Log, "/rosout", logs.append, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert not kernels.is_warm()
    try:
        node = h.start_planner()
        assert kernels.is_warm(), "the node did not warm its kernels up"
        assert warm_at_subscription and all(warm for _, warm in warm_at_subscription), warm_at_subscription
        assert node.kernels_time >= 0.0
        name = node.get_logger().name
        mine = lambda: [m.msg for m in logs if m.name == name and LOGGED.match(m.msg)]  # noqa: E731
        assert h.spin_until(lambda: mine(), 10.0), [(m.name, m.msg) for m in logs]
        line = mine()[0]
        # A second warm-up in this process finds the compiled code in memory; the first says where from.
        assert line.endswith(("already loaded in this process",)) or "cache" in line, line
        assert f"{node.kernels_time:.2f} s" in line
    finally:
        h.close()
