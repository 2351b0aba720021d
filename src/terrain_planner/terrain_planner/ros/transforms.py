"""Poses in other frames, and the robot's own pose: TF when ``tf2_ros`` is installed, else none.

One interface, :class:`Transforms`: :meth:`~Transforms.to_map` brings a pose
into the map's frame, :meth:`~Transforms.robot_pose` says where the robot is,
:meth:`~Transforms.check` refuses at once a frame that can never be
transformed.  Every failure is a :class:`..errors.TransformFailed` (TF_ERROR,
Nav2's 202) naming both frames.

* :class:`Tf2Transforms` (apt Nav2 has tf2_ros) looks transforms up in a
  ``tf2_ros.Buffer`` filled by a ``TransformListener``; the robot's pose is
  the ``global_frame`` <- ``robot_base_frame`` transform, as planner_server
  takes it.
* :class:`NoTransforms` (the PyPI route has no tf2_ros) knows only the map's
  frame; the robot's pose is the latest one received on ``robot_pose``,
  ``start_pose`` or ``initialpose``.

Transforms are planar, as the planner is: a transform's translation in x, y
and the yaw of its rotation.
"""

from __future__ import annotations

import math

from ..errors import TransformFailed


def compose(transform: tuple, pose: tuple) -> tuple:
    """``pose`` (x [m], y [m], yaw [rad]) in a frame, expressed in the frame ``transform`` maps it to.

    Parameters
    ----------
    transform : tuple of float
        (x [m], y [m], yaw [rad]) of the pose's frame in the target frame.
    pose : tuple of float
    """
    tx, ty, ta = transform
    x, y, yaw = pose
    c, s = math.cos(ta), math.sin(ta)
    return (tx + c * x - s * y, ty + s * x + c * y, math.atan2(math.sin(ta + yaw), math.cos(ta + yaw)))


class Transforms:
    """Where poses in other frames come from (module docstring).

    Subclasses give :meth:`lookup`; the rest is shared.
    """

    #: One line for the log at start-up.
    description = ""

    def lookup(self, target: str, source: str, what: str, wait: bool = True) -> tuple:
        """The planar transform (x [m], y [m], yaw [rad]) of frame ``source`` in frame ``target``;
        ``wait`` False: only what is known now (on the executor thread, which also fills a TF
        buffer, a wait could not be served).

        Raises
        ------
        TransformFailed
            Naming both frames and ``what`` needed it.
        """
        raise NotImplementedError

    def check(self, frame: str, map_frame: str | None, what: str) -> None:
        """Refuse now a pose whose frame can never be transformed into the map's (default: any frame
        may become transformable later, so nothing is refused here)."""

    def to_map(self, pose: tuple, frame: str, map_frame: str, what: str) -> tuple:
        """``pose`` (x [m], y [m], yaw [rad]) in frame ``frame`` ('' = the map's), in ``map_frame``.

        Raises
        ------
        TransformFailed
        """
        if not frame or frame == map_frame:
            return tuple(pose)
        return compose(self.lookup(map_frame, frame, what), pose)

    def robot_pose(self, map_frame: str, base_frame: str, latest, wait: bool = True) -> tuple:
        """Where the robot is (x [m], y [m], yaw [rad]) in ``map_frame``.

        Parameters
        ----------
        map_frame, base_frame : str
        latest : tuple or None
            The latest pose received on the robot pose topics, ((x, y, yaw), frame), which a source
            without TF falls back on.
        wait : bool
            As in :meth:`lookup`.

        Raises
        ------
        TransformFailed
        """
        return self.lookup(map_frame, base_frame, f"robot's pose ({base_frame!r} in {map_frame!r})", wait)

    def destroy(self) -> None:
        """Release what the source holds (subscriptions)."""


class NoTransforms(Transforms):
    """No TF: poses must be in the map's frame; the robot's pose comes from the pose topics."""

    description = "no TF (tf2_ros is not installed): poses must be in the map's frame"

    def lookup(self, target: str, source: str, what: str, wait: bool = True) -> tuple:
        raise TransformFailed(f"no transform from {source!r} to {target!r} for the {what}: tf2_ros is not "
                              f"installed (the PyPI route has no TF), so poses must be in the map's frame {target!r}")

    def check(self, frame: str, map_frame: str | None, what: str) -> None:
        if frame and map_frame is not None and frame != map_frame:
            self.lookup(map_frame, frame, what)

    def robot_pose(self, map_frame: str, base_frame: str, latest, wait: bool = True) -> tuple:
        if latest is None:
            raise TransformFailed(f"the robot's pose is unknown: tf2_ros is not installed, so there is no "
                                  f"{base_frame!r} -> {map_frame!r} transform, and nothing has been received on "
                                  "robot_pose, start_pose or initialpose")
        pose, frame = latest
        return self.to_map(pose, frame, map_frame, "robot's pose")


class Tf2Transforms(Transforms):
    """TF through ``tf2_ros``: a buffer and a listener on the node.

    Parameters
    ----------
    node : rclpy.node.Node
    timeout : float
        Longest wait for a transform [s] (the node's ``transform_tolerance``).
    """

    def __init__(self, node, timeout: float) -> None:
        import tf2_ros
        from rclpy.duration import Duration

        self._tf2 = tf2_ros
        self._timeout = Duration(seconds=float(timeout))
        self._seconds = float(timeout)
        self.buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buffer, node)
        self.description = f"TF (tf2_ros), waiting up to {self._seconds} s for a transform"

    def lookup(self, target: str, source: str, what: str, wait: bool = True) -> tuple:
        from rclpy.duration import Duration
        from rclpy.time import Time

        try:
            stamped = self.buffer.lookup_transform(target, source, Time(),
                                                   timeout=self._timeout if wait else Duration(seconds=0.0))
        except self._tf2.TransformException as exc:
            raise TransformFailed(f"no transform from {source!r} to {target!r} for the {what} within "
                                  f"{self._seconds} s: {exc}") from exc
        t, q = stamped.transform.translation, stamped.transform.rotation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        return (float(t.x), float(t.y), yaw)

    def destroy(self) -> None:
        try:
            self.listener.unregister()
        except Exception:  # noqa: BLE001 - an older tf2_ros without unregister: the node's teardown frees it
            pass


def make_transforms(node, timeout: float) -> Transforms:
    """TF when ``tf2_ros`` can be imported, else :class:`NoTransforms`."""
    try:
        import tf2_ros  # noqa: F401
    except ImportError:
        return NoTransforms()
    return Tf2Transforms(node, timeout)
