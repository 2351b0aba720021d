"""In-process harness for the planner node tests: a private context, an executor, the node
under test and a peer node that publishes its inputs and records its outputs.

Worlds are small (10 x 4 m at 0.05 m, 200 x 80 cells) so each plan takes milliseconds.
Every harness lives in its own namespace, so other processes on the same ROS domain (another test
run, a demo) cannot talk to it; the node's relative topic names make that work.

Nothing here waits a fixed time to conclude that something did not happen: ``Harness.flush``
sends a marker whose status is known to come after every earlier one, and ``thread_cpu`` measures
a thread's work in its own CPU time, which load on the machine does not stretch.
"""
from __future__ import annotations

import itertools
import math
import os
import time

import numpy as np

RES = 0.05
WIDTH, HEIGHT = 200, 80          # 10 x 4 m
START = (1.0, 1.0, 0.0)
_NAMESPACES = itertools.count()


def unique_namespace():
    """A namespace no other process or test uses."""
    return f"/node_test_{os.getpid()}_{next(_NAMESPACES)}"


GOAL = (9.0, 1.0)
_MARKERS = itertools.count(1)


def thread_cpu(thread):
    """CPU time [s] a live ``threading.Thread`` has used (Linux: its pthread CPU clock).

    Unlike wall-clock time it grows only while the thread runs, not while a loaded machine keeps it
    waiting, so a bound on it fails only when the thread does more work than it should.
    """
    return time.clock_gettime(time.pthread_getcpuclockid(thread.ident))


def grid(blocks=(), width=WIDTH, height=HEIGHT, res=RES):
    """Occupancy values (height, width) int8: 0 free, 100 inside each (x0, y0, x1, y1) block [m]."""
    data = np.zeros((height, width), dtype=np.int8)
    for x0, y0, x1, y1 in blocks:
        data[int(round(y0 / res)):int(round(y1 / res)), int(round(x0 / res)):int(round(x1 / res))] = 100
    return data


def map_msg(data=None, res=RES, origin=(0.0, 0.0), frame="map"):
    """A nav_msgs/OccupancyGrid of ``data`` (default: free 10 x 4 m)."""
    from terrain_planner.ros.conversions import occupancy_to_msg
    from terrain_planner.grids import GridGeometry
    from terrain_planner.world import OccupancyGrid

    data = grid() if data is None else data
    h, w = data.shape
    return occupancy_to_msg(OccupancyGrid(data, GridGeometry(w, h, res, origin)), frame)


def rect(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def terrain_msg(regions=(), default_cost=1.0, frame="map"):
    """A TerrainLayer of (points, cost, label) regions."""
    from terrain_planner.ros.conversions import terrain_to_msg

    return terrain_to_msg(list(regions), default_cost, None, frame)


def pose_msg(x, y, yaw=0.0, frame="map", cls=None):
    """A PoseStamped (or PoseWithCovarianceStamped with cls) at (x, y, yaw)."""
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from terrain_planner.ros.conversions import pose_stamped

    ps = pose_stamped(x, y, yaw, frame)
    if cls is PoseWithCovarianceStamped:
        msg = PoseWithCovarianceStamped()
        msg.header = ps.header
        msg.pose.pose = ps.pose
        return msg
    return ps


def transform_msg(x, y, yaw, flip=False):
    """A geometry_msgs TransformStamped: (x [m], y [m]) and a turn of ``yaw`` [rad] about z, its
    quaternion negated with ``flip`` (q and -q are the same rotation)."""
    from geometry_msgs.msg import TransformStamped

    t = TransformStamped()
    t.transform.translation.x, t.transform.translation.y = x, y
    sign = -1.0 if flip else 1.0
    t.transform.rotation.z, t.transform.rotation.w = sign * math.sin(yaw / 2), sign * math.cos(yaw / 2)
    return t


def path_xy(path):
    """(N, 3) x [m], y [m], yaw [rad] of a nav_msgs/Path."""
    out = []
    for p in path.poses:
        q = p.pose.orientation
        out.append((p.pose.position.x, p.pose.position.y, 2 * math.atan2(q.z, q.w)))
    return np.array(out).reshape(-1, 3)


def blocked_along(path, data, res=RES, origin=(0.0, 0.0), threshold=65):
    """Indices of path poses that lie in an occupied cell of ``data`` (or outside it)."""
    xy = path_xy(path)
    col = np.floor((xy[:, 0] - origin[0]) / res).astype(int)
    row = np.floor((xy[:, 1] - origin[1]) / res).astype(int)
    h, w = data.shape
    outside = (col < 0) | (col >= w) | (row < 0) | (row >= h)
    hit = np.zeros(len(xy), dtype=bool)
    hit[outside] = True
    inside = ~outside
    hit[inside] = data[row[inside], col[inside]] >= threshold
    return np.flatnonzero(hit)


class Harness:
    """Planner node + peer node on one private context and executor.

    Parameters
    ----------
    ctx : rclpy.context.Context
    executor : rclpy.executors.Executor
    """

    def __init__(self, ctx, executor):
        import rclpy
        from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
        from nav_msgs.msg import OccupancyGrid, Path
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from terrain_planner_msgs.msg import PlannerStatus, TerrainLayer
        from visualization_msgs.msg import MarkerArray

        self.ctx, self.executor = ctx, executor
        self.namespace = unique_namespace()
        self.peer = rclpy.create_node("node_test_peer", context=ctx, namespace=self.namespace)
        executor.add_node(self.peer)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        p = self.peer
        self.map_pub = p.create_publisher(OccupancyGrid, "map", latched)
        self.terrain_pub = p.create_publisher(TerrainLayer, "terrain", latched)
        self.mask_pub = p.create_publisher(OccupancyGrid, "terrain_mask", latched)
        self.start_pub = p.create_publisher(PoseStamped, "start_pose", 10)
        self.initial_pub = p.create_publisher(PoseWithCovarianceStamped, "initialpose", 10)
        self.goal_pub = p.create_publisher(PoseStamped, "goal_pose", 10)
        self.statuses, self.plans, self.markers = [], [], []
        p.create_subscription(PlannerStatus, "planner_status", self.statuses.append, 10)
        p.create_subscription(Path, "plan", self.plans.append, latched)
        p.create_subscription(MarkerArray, "explored_states", self.markers.append, latched)
        self.planner = None

    def start_planner(self, cli_args=None, **params):
        """Create the PlannerNode with parameter overrides and wait until it is connected."""
        from rclpy.parameter import Parameter
        from terrain_planner.ros.node import PlannerNode

        overrides = [Parameter(k, value=v) for k, v in params.items()]
        self.planner = PlannerNode(context=self.ctx, namespace=self.namespace, parameter_overrides=overrides,
                                   cli_args=cli_args)
        self.executor.add_node(self.planner)
        connected = lambda: all(pub.get_subscription_count() > 0 for pub in (  # noqa: E731
            self.start_pub, self.initial_pub, self.goal_pub, self.planner.status_publisher))
        assert self.spin_until(connected, 5.0), "planner node did not connect"
        return self.planner

    def our_action(self, name):
        """Full name of one of our (terrain_planner_msgs) actions: the standard name, or under
        ``terrain_planner/`` when Nav2's types take it (nav2_msgs installed, nav2_actions auto)."""
        served = {a.name: a.glue.package for a in self.planner.action_servers}
        prefix = "" if served.get(name) == "terrain_planner_msgs" else "terrain_planner/"
        return f"{self.namespace}/{prefix}{name}"

    def service(self, name):
        """Full name of one of the planner node's services, e.g. ``set_parameters``."""
        return f"{self.planner.get_fully_qualified_name()}/{name}"

    def spin_until(self, predicate, timeout=5.0):
        deadline = time.monotonic() + timeout
        while not predicate() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)
        return bool(predicate())

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    # inputs
    def send_map(self, msg):
        self.map_pub.publish(msg)

    def send_terrain(self, msg):
        self.terrain_pub.publish(msg)

    def send_start(self, x, y, yaw=0.0, frame="map"):
        self.start_pub.publish(pose_msg(x, y, yaw, frame))

    def send_goal(self, x, y, yaw=0.0, frame="map"):
        self.goal_pub.publish(pose_msg(x, y, yaw, frame))

    def flush(self, timeout=10.0):
        """Return once every status the node has published so far has arrived.

        Waits until the planner's worker is idle (no pending request, no running plan: its statuses
        are published), then sends a marker, a goal_pose with a NaN position, which the node refuses
        at once (INVALID_INPUT) keeping its start, goal and any plan. The marker's status is
        published after every earlier status on the same publisher, and a reliable subscription
        delivers them in order, so when it arrives nothing earlier is still on its way. The marker's
        status is removed from ``statuses``; whatever arrived before it stays.
        """
        from terrain_planner.ros.conversions import pose_stamped

        if self.planner is not None:
            idle = lambda: self.planner.worker.idle  # noqa: E731
            assert self.spin_until(idle, timeout), "the planner's worker is still busy"
        n = len(self.statuses)
        tag = float(1000 + next(_MARKERS))          # tells this marker's status from any other
        msg = pose_stamped(0.0, tag, 0.0, "map")
        msg.pose.position.x = math.nan
        self.goal_pub.publish(msg)
        mark = f"(nan, {tag}, 0.0)"
        is_marker = lambda s: mark in s.message  # noqa: E731
        assert self.spin_until(lambda: any(is_marker(s) for s in self.statuses[n:]), timeout), \
            f"the flush marker got no status; got {[(s.code, s.message) for s in self.statuses[n:]]}"
        k = next(i for i in range(n, len(self.statuses)) if is_marker(self.statuses[i]))
        del self.statuses[k]
        assert len(self.statuses) == k, \
            f"statuses after the flush marker: {[(s.code, s.message) for s in self.statuses[k:]]}"

    def expect_one_status(self, action, timeout=5.0, settle=None):
        """Run ``action()``; return the single status it causes (fails on none or several).

        After the first status, ``flush`` makes sure no second one is still on its way (``settle``
        is accepted for old callers and ignored: no fixed wait decides that).
        """
        n = len(self.statuses)
        action()
        assert self.spin_until(lambda: len(self.statuses) > n, timeout), "no planner_status arrived"
        self.flush()
        new = self.statuses[n:]
        assert len(new) == 1, f"expected one status, got {[(s.code, s.message) for s in new]}"
        return new[0]

    def wait_success(self, since, timeout=5.0):
        """The first SUCCESS status after index ``since``."""
        from terrain_planner_msgs.msg import PlannerStatus

        ok = lambda: any(s.code == PlannerStatus.SUCCESS for s in self.statuses[since:])  # noqa: E731
        assert self.spin_until(ok, timeout), \
            f"no SUCCESS; got {[(s.code, s.message) for s in self.statuses[since:]]}"
        return next(s for s in self.statuses[since:] if s.code == PlannerStatus.SUCCESS)

    def plan_for(self, status, timeout=2.0):
        """The plan published with ``status`` (same stamp): topics may deliver in any order."""
        def match():
            return next((p for p in reversed(self.plans) if p.header.stamp == status.header.stamp), None)
        assert self.spin_until(lambda: match() is not None, timeout), "no plan with the status's stamp"
        return match()

    def close(self):
        for node in (self.planner, self.peer):
            if node is not None:
                self.executor.remove_node(node)
                node.destroy_node()
