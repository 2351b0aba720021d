"""``sim_robot``: a simulated TXT-1 that drives the latest ``plan`` and says how well it followed it.

The car of :mod:`..simulation` (kinematic bicycle, steering servo with rate limit, lag and dead
time) is steered by the :class:`..tracking.CurvatureTracker` along the latest ``nav_msgs/Path``
on ``plan`` (reliable, transient local, as the planner publishes it).  A new plan replaces the
one being driven and is tracked from where the car is; an empty plan (the planner's answer to a
failed request) stops the car at once.

One model step per timer tick, on the node's clock: simulated time is ticks / ``control_rate``
whatever the machine's load, so a drive's figures do not depend on how busy the machine is (a
late tick is a late step, never a longer one).  ``real_time_factor`` runs the timer that many
times faster than the control rate, for demos and tests.

Topics
------
* ``plan`` (in) nav_msgs/Path, in ``global_frame`` (or an empty frame).
* ``odom`` (out) nav_msgs/Odometry every step: pose in ``global_frame``, twist in
  ``robot_base_frame`` (signed speed, yaw rate).  The header is ``global_frame`` (map), not an
  odometry frame: the simulated car knows its pose exactly, so its odometry has no drift and
  ``odom`` coincides with ``map``; stating it in the planner's frame lets a listener compare it
  with the plan directly, without TF (the PyPI route has none).
* ``robot_pose`` (out) geometry_msgs/PoseWithCovarianceStamped, reliable transient local (as amcl
  publishes amcl_pose), at ``pose_rate`` of simulated time and whenever the car stops, so the
  planner's goals with ``use_start`` false plan from where the car really is.  Covariance zero:
  the pose is exact.
* ``tracking_report`` (out) std_msgs/String, reliable transient local: when the car finishes a
  plan, its :class:`..tracking.TrackingReport` figures as one line of JSON (also logged), plus
  ``path_length_m`` and ``drive_time_s`` (simulated).  The sim has no map, so it counts no
  collisions and the JSON has no ``collisions`` key.
* ``/tf`` (out, when ``publish_tf`` and tf2_msgs is installed) ``global_frame`` -> ``odom_frame``
  (identity) -> ``robot_base_frame`` at ``pose_rate``, for a planner on the apt route, which takes
  the robot's pose from TF.  Without tf2_msgs (the PyPI route) nothing is published there.

Parameters are read once, at start-up.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field

import numpy as np
import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ..errors import InvalidInput
from ..simulation import CarModel, CarState, Servo, advance, wrap
from ..tracking import CurvatureTracker, Progress, Reference, TrackingReport, default_time_limit, tracking_report
from . import conversions as conv

# A segment ends when the progress is this close to its end [m] (as tracking.drive).
_END_TOLERANCE = 1e-3


def _latched() -> QoSProfile:
    """Reliable, transient local, depth 1: a late subscriber gets the last message."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


@dataclass
class _Run:
    """The plan being driven and its samples so far (one row per control step, as tracking.drive)."""

    reference: Reference
    goal: tuple
    time_limit: float
    settle_time: float
    segment: int = 0
    s: float = 0.0
    phase: str = "enter"          # enter -> stand -> drive, per segment
    standing: float = 0.0
    t: float = 0.0
    catch_up: float = 1.0         # projection window for the first segment [m]
    skip_stand: bool = False
    rows: list = field(default_factory=list)


class Follower:
    """The car and the tracker, stepped one control period at a time (no ROS).

    The steps are those of :func:`..tracking.drive`: a car at rest at a plan's first pose, given
    the plan, drives exactly the samples ``drive`` would and ends with the same report.  Unlike
    ``drive`` a plan may be replaced at any step: the new one is tracked from the car's pose and
    steer (without standing first when the car is already moving in the new plan's first gear).

    Parameters
    ----------
    model : CarModel
    pose : tuple of float
        Initial (x [m], y [m], yaw [rad]).
    tracker : object, optional
        ``command(state, reference, progress) -> steer``; the CurvatureTracker for ``model`` by
        default.
    goal_tolerance : float
        Half-width of the goal square for ``reached_goal`` [m].

    Attributes
    ----------
    state : CarState
    velocity : float
        Signed speed over the last step [m/s] (negative in reverse, 0 standing).
    steps : int
        Control steps taken since start-up.
    last_drive : dict
        ``path_length_m`` [m] and ``drive_time_s`` (simulated, standing included) [s] of the
        plan finished last; empty before.
    """

    def __init__(self, model: CarModel, pose=(0.0, 0.0, 0.0), tracker=None, goal_tolerance: float = 0.1) -> None:
        if not isinstance(model, CarModel):
            raise InvalidInput(f"Follower needs a CarModel, got {type(model).__name__}")
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise InvalidInput(f"initial pose must be finite, got ({x}, {y}, {yaw})")
        if not (math.isfinite(goal_tolerance) and goal_tolerance > 0):
            raise InvalidInput(f"goal_tolerance must be a finite number > 0 [m], got {goal_tolerance!r}")
        self.model = model
        self.tracker = CurvatureTracker.for_model(model) if tracker is None else tracker
        self.goal_tolerance = float(goal_tolerance)
        self.state = CarState(x, y, float(wrap(yaw)), 0.0)
        self.servo = Servo(model, 0.0)
        self.velocity = 0.0
        self.steps = 0
        self.last_drive: dict = {}
        self._run: _Run | None = None
        dt = model.dt
        self._settle_time = 2 * model.max_steer / model.max_steering_rate + model.dead_steps * dt \
            + 5 * model.steering_lag + 2 * dt

    @property
    def driving(self) -> bool:
        """Whether a plan is being followed."""
        return self._run is not None

    @property
    def reference(self) -> Reference | None:
        """The plan being followed, or None."""
        return None if self._run is None else self._run.reference

    @property
    def progress(self) -> float:
        """Arc length reached along the plan being followed [m] (0 without one)."""
        return 0.0 if self._run is None else self._run.s

    def follow(self, poses) -> None:
        """Follow (M, 3) planned poses (x [m], y [m], yaw [rad]) from now on, replacing any plan;
        None or no poses stop the car.

        Raises
        ------
        InvalidInput
            Poses a :class:`..tracking.Reference` refuses (then the car stops too).
        """
        moving_direction = int(np.sign(self.velocity))
        self._run = None
        self.velocity = 0.0
        if poses is None or len(poses) == 0:
            return
        reference = Reference.from_poses(poses)
        end = np.asarray(poses, dtype=float)[-1]
        time_limit = default_time_limit(reference, self.model, self._settle_time)
        # The car may have driven on while the plan was made: look for it as far along as it is
        # from the plan's start (a point at arc length s lies within s of the start).
        away = math.hypot(self.state.x - reference.x[0], self.state.y - reference.y[0])
        self._run = _Run(reference, (float(end[0]), float(end[1])), time_limit, self._settle_time,
                         catch_up=1.0 + 2 * away,
                         skip_stand=moving_direction != 0 and moving_direction == reference.directions[0])

    def stop(self) -> None:
        """Stop now and forget the plan."""
        self.follow(None)

    def step(self) -> TrackingReport | None:
        """One control step; the report when this step finished the plan, else None."""
        self.steps += 1
        run = self._run
        if run is None:
            self.velocity = 0.0
            return None
        model, ref, tracker = self.model, run.reference, self.tracker
        dt = model.dt
        while True:
            lo, hi = ref.segment_range(run.segment)
            direction = ref.directions[run.segment]
            if run.phase == "enter":
                window = run.catch_up if run.segment == 0 else 1.0
                run.s = ref.project(self.state.x, self.state.y, lo, run.segment, window=window)
                run.standing = 0.0
                run.phase = "drive" if (run.segment == 0 and run.skip_stand) else "stand"
            if run.phase == "stand":
                if run.standing < run.settle_time and run.t < run.time_limit:
                    prog = self._progress(run, model.speed)
                    command = tracker.command(self.state, ref, prog)
                    if not (self.servo.settled(command) and (run.segment == 0 or run.standing > 0)):
                        steer = self.servo.update(command)
                        self.state = CarState(self.state.x, self.state.y, self.state.yaw, steer)
                        run.rows.append((run.t, self.state.x, self.state.y, self.state.yaw, steer, command,
                                         ref.curvature_at(run.s, run.segment), prog.cross_track,
                                         prog.heading_error, 0.0, direction, run.s, False))
                        run.t += dt
                        run.standing += dt
                        self.velocity = 0.0
                        return None
                run.phase = "drive"
            if run.t < run.time_limit:
                remaining = hi - run.s
                if remaining > _END_TOLERANCE:
                    speed = model.speed
                    if math.isfinite(model.max_lateral_accel):
                        kappa = ref.max_abs_curvature(run.s, run.s + speed * (model.servo_delay + dt), run.segment)
                        if kappa > 0:
                            speed = min(speed, math.sqrt(model.max_lateral_accel / kappa))
                    prog = self._progress(run, speed)
                    command = tracker.command(self.state, ref, prog)
                    steer = self.servo.update(command)
                    distance = min(speed * (1 + model.speed_error) * dt, remaining)
                    run.rows.append((run.t, self.state.x, self.state.y, self.state.yaw, steer, command,
                                     ref.curvature_at(run.s, run.segment), prog.cross_track, prog.heading_error,
                                     distance / dt, direction, run.s, self.servo.saturated))
                    self.state = advance(self.state, steer, direction * distance, model.wheelbase)
                    self.velocity = direction * distance / dt
                    run.t += dt
                    run.s = ref.project(self.state.x, self.state.y, run.s + distance, run.segment)
                    return None
            if run.segment == len(ref.segments) - 1:
                return self._finish(run)
            # Next segment (after a time-out too, as drive does: only projected, not driven).
            run.segment += 1
            run.phase = "enter"

    def _progress(self, run: _Run, speed: float):
        e_y, e_psi = run.reference.errors(self.state, run.s, run.segment)
        return Progress(run.s, run.segment, run.reference.directions[run.segment], e_y, e_psi, speed)

    def _finish(self, run: _Run) -> TrackingReport:
        ref, state = run.reference, self.state
        last = len(ref.segments) - 1
        e_y, e_psi = ref.errors(state, run.s, last)
        rows = run.rows + [(run.t, state.x, state.y, state.yaw, state.steer, run.rows[-1][5] if run.rows else 0.0,
                            ref.curvature_at(run.s, last), e_y, e_psi, 0.0, ref.directions[last], run.s, False)]
        t, x, y, yaw, steer, _, _, ey, epsi, v, direction, _, saturated = (np.array(c) for c in zip(*rows))
        self._run = None
        self.velocity = 0.0
        self.last_drive = {"path_length_m": float(ref.length), "drive_time_s": float(run.t)}
        return tracking_report(self.model, ref, t, x, y, yaw, steer, ey, epsi, v, direction, saturated.astype(bool),
                       None, None, run.goal, self.goal_tolerance, 0.1)


#: name, default, description (units in brackets).  Floats are written with a decimal point: ROS
#: parameters are typed.
PARAMETERS = (
    ("speed", 1.0, "commanded speed [m/s]"),
    ("speed_error", 0.0, "the car drives (1 + speed_error) x speed"),
    ("control_rate", 50.0, "control and integration rate [Hz]: one step per timer tick"),
    ("real_time_factor", 1.0, "timer rate / control_rate: > 1 simulates faster than real time"),
    ("wheelbase", 0.33, "axle distance L [m]"),
    ("max_steering_angle", math.pi / 6, "steering limit [rad]"),
    ("max_steering_rate", 3.0, "servo rate limit [rad/s]"),
    ("steering_lag", 0.0, "servo first-order lag time constant [s]; 0 none"),
    ("dead_time", 0.0, "servo dead time [s], rounded to steps; 0 none"),
    ("max_lateral_accel", 0.0, "slow down where the path's curvature asks for more [m/s^2]; 0 no limit"),
    ("x", 0.0, "initial x [m] in global_frame"),
    ("y", 0.0, "initial y [m] in global_frame"),
    ("yaw", 0.0, "initial heading [rad]"),
    ("goal_tolerance", 0.1, "half-width of the goal square for reached_goal [m]"),
    ("pose_rate", 10.0, "robot_pose and TF rate in simulated time [Hz]; 0 every step"),
    ("global_frame", "map", "the plan's and the pose's frame"),
    ("odom_frame", "odom", "TF: global_frame -> odom_frame (identity) -> robot_base_frame; '' skips it"),
    ("robot_base_frame", "base_link", "the car's frame (rear axle centre)"),
    ("publish_tf", True, "publish the pose on /tf (needs tf2_msgs)"),
)


class SimRobot(Node):
    """The ``sim_robot`` node (module docstring).

    Parameters
    ----------
    **kwargs
        Passed to ``rclpy.node.Node`` (``context``, ``namespace``, ``parameter_overrides``...).

    Raises
    ------
    InvalidInput
        Parameters that make no valid car (e.g. a negative wheelbase), naming the value.

    Attributes
    ----------
    follower : Follower
    reports : list of dict
        Every tracking report published, oldest first.
    """

    def __init__(self, **kwargs) -> None:
        super().__init__("sim_robot", **kwargs)
        for name, default, text in PARAMETERS:
            self.declare_parameter(name, default)
        p = {name: self.get_parameter(name).value for name, _, _ in PARAMETERS}
        lateral = float(p["max_lateral_accel"])
        model = CarModel(wheelbase=p["wheelbase"], max_steer=p["max_steering_angle"],
                         max_steering_rate=p["max_steering_rate"], steering_lag=p["steering_lag"],
                         dead_time=p["dead_time"], control_rate=p["control_rate"], speed=p["speed"],
                         max_lateral_accel=lateral if lateral > 0 else math.inf, speed_error=p["speed_error"])
        factor = p["real_time_factor"]
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not (0 < factor < math.inf):
            raise InvalidInput(f"real_time_factor must be a finite number > 0, got {factor!r}")
        pose_rate = p["pose_rate"]
        if isinstance(pose_rate, bool) or not isinstance(pose_rate, (int, float)) or not 0 <= pose_rate < math.inf:
            raise InvalidInput(f"pose_rate must be a finite number >= 0 [Hz], got {pose_rate!r}")
        self.follower = Follower(model, (p["x"], p["y"], p["yaw"]), goal_tolerance=p["goal_tolerance"])
        self.global_frame = str(p["global_frame"])
        self.base_frame = str(p["robot_base_frame"])
        self.odom_frame = str(p["odom_frame"])
        self._pose_every = 1 if pose_rate == 0 else max(1, int(round(model.control_rate / pose_rate)))
        self.reports: list = []

        self._odom_pub = self.create_publisher(Odometry, "odom", 10)
        self._pose_pub = self.create_publisher(PoseWithCovarianceStamped, "robot_pose", _latched())
        self._report_pub = self.create_publisher(String, "tracking_report", _latched())
        self._tf_pub = None
        if p["publish_tf"]:
            try:
                from tf2_msgs.msg import TFMessage
            except ImportError:
                self.get_logger().info("tf2_msgs is not installed: no TF published (robot_pose carries the pose)")
            else:
                # As tf2_ros.TransformBroadcaster publishes.
                self._tf_type = TFMessage
                self._tf_pub = self.create_publisher(TFMessage, "/tf", QoSProfile(
                    depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.create_subscription(Path, "plan", self._on_plan, _latched())
        self._timer = self.create_timer(1.0 / (model.control_rate * factor), self._tick)
        s = self.follower.state
        self.get_logger().info(
            f"sim_robot at ({s.x:.3f}, {s.y:.3f}, {s.yaw:.3f}) in {self.global_frame!r}: L {model.wheelbase} m, "
            f"steering limit {model.max_steer:.4f} rad, servo {model.max_steering_rate} rad/s (lag "
            f"{model.steering_lag} s, dead time {model.dead_time} s), {model.speed} m/s, {model.control_rate} Hz "
            f"x {factor} real time; waiting for a plan")
        self._publish_pose()

    # ---------------------------------------------------------------- inputs

    def _on_plan(self, msg: Path) -> None:
        was = self.follower.driving
        try:
            frame = msg.header.frame_id
            if frame and frame != self.global_frame:
                raise InvalidInput(f"the plan is in frame {frame!r} but global_frame is {self.global_frame!r}")
            poses = np.array([conv.pose_from_msg(ps.pose, f"plan.poses[{k}]") for k, ps in enumerate(msg.poses)],
                             dtype=float).reshape(-1, 3)
            self.follower.follow(poses)
        except InvalidInput as exc:
            self.follower.stop()
            self.get_logger().warning(f"plan refused, stopped: {exc}")
            self._publish_pose()
            return
        if not self.follower.driving:
            self.get_logger().info("empty plan: stopped" + (" (the plan being driven is dropped)" if was else ""))
            self._publish_pose()
            return
        ref = self.follower.reference
        self.get_logger().info(f"following a new plan: {len(msg.poses)} poses, {ref.length:.3f} m, "
                               f"{ref.cusps} cusps" + (" (replaces the plan being driven)" if was else ""))

    # ---------------------------------------------------------------- the loop

    def _tick(self) -> None:
        moving = self.follower.driving
        report = self.follower.step()
        self._publish_odom()
        if report is not None:
            self._publish_report(report)
        if (self.follower.steps % self._pose_every == 0) or (moving and not self.follower.driving):
            self._publish_pose()

    def _publish_report(self, report: TrackingReport) -> None:
        figures = report.to_dict()
        figures.pop("collisions")  # no map here: nothing was counted
        figures.update(self.follower.last_drive)
        self.reports.append(figures)
        self._report_pub.publish(String(data=json.dumps(figures, separators=(", ", ": "))))
        self.get_logger().info(
            f"plan finished in {figures['drive_time_s']:.2f} s: cross-track max {figures['max_cross_track_m']:.4f} m "
            f"(rms {figures['rms_cross_track_m']:.4f} m), heading max {figures['max_heading_error_rad']:.4f} rad, "
            f"{figures['steering_rate_saturated_s']:.2f} s at the servo's rate limit, lateral accel max "
            f"{figures['max_lateral_accel']:.3f} m/s^2, jerk max {figures['max_lateral_jerk']:.3f} m/s^3, "
            f"stopped {figures['final_position_error_m']:.4f} m from the end, "
            f"{'reached' if figures['reached_goal'] else 'did not reach'} the goal")

    def _publish_odom(self) -> None:
        s, f = self.follower.state, self.follower
        msg = Odometry()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.global_frame
        msg.child_frame_id = self.base_frame
        msg.pose.pose.position.x, msg.pose.pose.position.y = float(s.x), float(s.y)
        msg.pose.pose.orientation = conv.quaternion_from_yaw(float(s.yaw))
        msg.twist.twist.linear.x = float(f.velocity)
        msg.twist.twist.angular.z = float(f.velocity * math.tan(s.steer) / f.model.wheelbase)
        self._odom_pub.publish(msg)

    def _publish_pose(self) -> None:
        s = self.follower.state
        stamp = self.get_clock().now().to_msg()
        msg = PoseWithCovarianceStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = self.global_frame
        msg.pose.pose.position.x, msg.pose.pose.position.y = float(s.x), float(s.y)
        msg.pose.pose.orientation = conv.quaternion_from_yaw(float(s.yaw))
        self._pose_pub.publish(msg)
        if self._tf_pub is not None:
            self._publish_tf(stamp, s)

    def _publish_tf(self, stamp, s: CarState) -> None:
        from geometry_msgs.msg import TransformStamped

        def transform(parent, child, x, y, yaw):
            t = TransformStamped()
            t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
            t.transform.translation.x, t.transform.translation.y = float(x), float(y)
            t.transform.rotation = conv.quaternion_from_yaw(float(yaw))
            return t
        if self.odom_frame:
            chain = [transform(self.global_frame, self.odom_frame, 0.0, 0.0, 0.0),
                     transform(self.odom_frame, self.base_frame, s.x, s.y, s.yaw)]
        else:
            chain = [transform(self.global_frame, self.base_frame, s.x, s.y, s.yaw)]
        self._tf_pub.publish(self._tf_type(transforms=chain))


def main(args=None) -> int:
    """``ros2 run terrain_planner sim_robot [--ros-args -p x:=1.0 ...]``."""
    from .node import run_node

    rclpy.init(args=args)
    return run_node(SimRobot, "sim_robot: cannot start: ", 1)


if __name__ == "__main__":
    sys.exit(main())
