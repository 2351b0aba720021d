"""The bond Nav2's lifecycle_manager keeps with every node it manages, when ``bond`` is installed.

Nav2's nodes form a bond (bond_core's protocol) when they activate: both
sides publish ``bond/msg/Status`` on ``bond`` with the bond's id (the node's
name), every heartbeat period; the manager declares the node dead, and brings
the system down, when a heartbeat is missing for longer than the timeout.
Nav2's nodes use a period of 0.1 s and a timeout of 4 s; so does
:class:`Bond`.  A broken bond is published as ``active: false``.

Without the ``bond`` package (the PyPI route) there is no bond: set the
manager's ``bond_timeout`` to 0.0 (README, "Nav2").
"""

from __future__ import annotations

import uuid

#: Nav2's heartbeat period and timeout [s] (nav2_util::LifecycleNode::createBond).
HEARTBEAT_PERIOD = 0.1
HEARTBEAT_TIMEOUT = 4.0


def bond_available() -> bool:
    """Whether ``bond.msg.Status`` can be imported."""
    try:
        from bond.msg import Status  # noqa: F401
    except ImportError:
        return False
    return True


class Bond:
    """One side of a bond: heartbeats on ``topic`` from :meth:`__init__` until :meth:`destroy`.

    Parameters
    ----------
    node : rclpy.node.Node
    bond_id : str
        The bond's id: the node's name, as the lifecycle_manager expects.
    topic : str
        ``bond``, relative to the node's namespace, as in Nav2.
    """

    def __init__(self, node, bond_id: str, topic: str = "bond") -> None:
        from bond.msg import Status

        self._status = Status
        self._node = node
        self.bond_id = bond_id
        self.instance_id = str(uuid.uuid4())
        self._publisher = node.create_publisher(Status, topic, 10)
        self._timer = node.create_timer(HEARTBEAT_PERIOD, lambda: self._publish(True))
        self._publish(True)

    def _publish(self, active: bool) -> None:
        msg = self._status(id=self.bond_id, instance_id=self.instance_id, active=active,
                           heartbeat_timeout=HEARTBEAT_TIMEOUT, heartbeat_period=HEARTBEAT_PERIOD)
        msg.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(msg)

    def destroy(self) -> None:
        """Break the bond (tell the other side, unless ROS is already shut down), then stop the heartbeats."""
        try:
            self._publish(False)
        except Exception:  # noqa: BLE001 - the context is gone (Ctrl-C): the manager sees the heartbeats stop
            pass
        finally:
            self._node.destroy_timer(self._timer)
            self._node.destroy_publisher(self._publisher)
