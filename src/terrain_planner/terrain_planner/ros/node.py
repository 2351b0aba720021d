"""The ``terrain_planner`` node: a lifecycle node and a thin adapter over the planning core.

Maps, terrain and poses come in, are checked and converted once
(:mod:`.conversions`), and the core's :class:`..worker.PlanningWorker` plans
on its own thread, so the executor thread keeps answering subscriptions,
parameter services, lifecycle transitions and action requests during a long
plan.  Parameters come from the table in :mod:`..parameters`; the action
servers are in :mod:`.actions`, the services in :mod:`.services`, frames in
:mod:`.transforms`.

Lifecycle (as Nav2's planner_server)
------------------------------------
* unconfigured: parameters only.  ``autostart`` (default true) configures and
  activates at once, so ``ros2 run`` plans straight away; under Nav2's
  lifecycle_manager set it false.
* configure: reads the parameters into settings, starts the worker, the TF
  listener, the publishers and the action servers (which refuse goals until
  active).
* activate: subscribes to the inputs, serves ``is_path_valid`` and the
  costmap clear, forms a bond with the lifecycle manager (when ``bond`` is
  installed), accepts goals.
* deactivate: refuses goals (logged), ends the running and pending requests
  (ABORTED, "deactivated"), unsubscribes, stops publishing.
* cleanup / shutdown: release everything, inputs included; a configure after
  a cleanup reads the parameters anew.

Requests
--------
A planning request is a (start, goal) pair, made by a new goal, by a new start
(when ``replan_on_start``), by a new map, terrain layer or terrain mask (when
``replan_on_map_update``), or by an action goal (a goal or a route).  Under
``request_policy: queue`` (the default, planner_server's) a running plan
finishes; the worker holds at most one pending request and a newer one
replaces it (the older is answered CANCELED at once, its action goal
ABORTED).  Under ``latest`` a newer request also cancels the running plan.  A
topic request never replaces or cancels an action goal.  Every request gets
exactly one ``planner_status`` (and an action goal exactly one result).

Policies
--------
* A bad map, terrain layer or mask is rejected: one log line, an
  INVALID_INPUT status saying why, and the previous good one stays in use.
* A bad start or goal (NaN, non-unit quaternion) is rejected with
  INVALID_INPUT, one in a frame that cannot be transformed with TF_ERROR; the
  previous start/goal and any running plan are kept.
* A goal that arrives before a map (NO_MAP) or before a start (INVALID_INPUT,
  "no start pose received yet") is kept and planned as soon as the missing
  input arrives.
* A request that reaches the planner and fails (NO_PATH, TIMEOUT, collision,
  outside the map...) publishes an empty ``plan``, so nobody follows a path to
  an old goal; a CANCELED request publishes nothing but its status.
* The core ``World`` is built lazily, once per map / terrain / mask /
  map-parameter change (or after a costmap clear), and reused, so the
  planner's heuristic cache serves replans from a new start.  One ``Planner``
  exists per parameter set.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import time
import traceback
from dataclasses import dataclass

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg, Path
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from terrain_planner_msgs.msg import PlannerStatus, TerrainLayer
from visualization_msgs.msg import MarkerArray

from . import conversions as conv
from .. import kernels
from .actions import serve_actions
from .bond import Bond, bond_available
from .services import PlannerServices, service_types
from .transforms import NoTransforms, Transforms, compose, make_transforms
from ..errors import InvalidInput, PlannerError, TransformFailed, UnexpectedError, UnknownPlanner, fmt_tuple
from ..parameters import BY_NAME, PARAMETERS, MapOptions, Param, footprint_overrides_radius, \
    map_options_from_values, settings_from_values, values_from_settings
from ..validation import invalid_pose_indices
from ..planner import Planner
from ..result import PlanResult, describe_levels
from ..settings import PlannerSettings
from ..routes import RouteResult, plan_route
from ..search import Budget
from ..worker import Job, PlanningWorker
from ..maps import mask_cost_grid
from ..terrain import TerrainLayerData, layer_terrain
from ..world import World, check_inflation, world_from_inputs


# --------------------------------------------------------------------------- parameters


#: Parameters read once, when the node is made.
READ_ONLY = ("nav2_actions", "autostart")


def _descriptor(p: Param) -> ParameterDescriptor:
    """The ROS descriptor of a table row: its description, range and choices."""
    descriptor = ParameterDescriptor(description=p.description, read_only=p.name in READ_ONLY)
    if p.choices:
        descriptor.additional_constraints = "one of: " + ", ".join(p.choices)
    if p.limits is not None:
        low, high = p.limits
        if isinstance(p.default, float):
            descriptor.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
        else:
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
    return descriptor


def parameters_from_settings(settings: PlannerSettings) -> list[Parameter]:
    """Node parameters that reproduce a ``PlannerSettings`` (e.g. a scenario's)."""
    return [Parameter(name, value=value) for name, value in values_from_settings(settings).items()]


# --------------------------------------------------------------------------- requests


@dataclass(frozen=True)
class PlanRequest:
    """One planning request.

    Attributes
    ----------
    seq : int
        Running number, for the log and for cancelling it.
    trigger : str
        What made it: ``goal_pose``, ``start_pose``, ``initialpose``, ``map``,
        ``terrain``, ``terrain_mask``, ``compute_path_to_pose`` or
        ``compute_path_through_poses``.
    start : tuple of float or None
        (x [m], y [m], yaw [rad]); None = the robot's pose when planning starts (an action goal
        with ``use_start`` false).
    goals : tuple of tuple
        One goal (x [m], y [m], yaw [rad]), or a route's goals in the given order.
    start_frame : str
        Header frame as received ('' = the map's); each pose is transformed into the map's frame
        when planning starts.
    goal_frames : tuple of str
    optimize_order : bool
        A route's visiting order is chosen by cost.
    """

    seq: int
    trigger: str
    start: tuple | None
    goals: tuple
    start_frame: str
    goal_frames: tuple
    optimize_order: bool = False

    @property
    def goal(self) -> tuple:
        """The (last) goal [m, m, rad]."""
        return self.goals[-1]

    @property
    def is_route(self) -> bool:
        return len(self.goals) > 1 or self.trigger == "compute_path_through_poses"

    def describe_start(self) -> str:
        return "the robot's pose" if self.start is None else fmt_tuple(self.start)


@dataclass(frozen=True)
class PlanRecord:
    """The last successful plan, for in-process tools (the demo draws it).

    Attributes
    ----------
    request : PlanRequest
        With its start and goals in the map's frame, as planned.
    world : World
        The world it was planned in.
    result : PlanResult
        The plan (a route's last leg).
    goal_half_width : float
        [m].
    route : RouteResult or None
        The whole route, for a route request.
    """

    request: PlanRequest
    world: World
    result: PlanResult
    goal_half_width: float
    route: RouteResult | None = None


@dataclass(frozen=True)
class Outcome:
    """What a request ended with, for the front end that made it (an action server).

    Attributes
    ----------
    request : PlanRequest or None
        None when the request was refused before it got a number.
    status : PlannerStatus
        Also published on ``planner_status``.
    path : nav_msgs.msg.Path
        Also published on ``plan`` (empty on failure; not published when CANCELED).
    route : RouteResult or None
    """

    request: PlanRequest | None
    status: PlannerStatus
    path: Path
    route: RouteResult | None = None


@dataclass(frozen=True)
class _Inputs:
    """What the worker needs for one plan, copied under the lock."""

    occupancy: object
    map_frame: str | None
    terrain: TerrainLayerData | None
    mask: object
    mask_frame: str
    versions: tuple
    map_options: MapOptions
    planner: Planner
    settings: PlannerSettings
    publish_explored: bool
    max_markers: int
    robot_base_frame: str
    generation: int


@dataclass(frozen=True)
class NodeInputs:
    """The node's latest accepted inputs (:meth:`PlannerNode.inputs`).

    Attributes
    ----------
    occupancy : world.OccupancyGrid or None
    terrain : terrain.TerrainLayerData or None
    mask : terrain.CostGrid or None
        The mask's terrain costs, as read by ``terrain_mask_kind``.
    versions : tuple of int
        How many maps, terrain layers and masks were accepted.
    """

    occupancy: object
    terrain: TerrainLayerData | None
    mask: object
    versions: tuple


def _kernel_cache_counts() -> tuple[int, int, list]:
    """How many (kernel, argument types) pairs numba has loaded from its cache and compiled so far in
    this process, and the cache directories: summed over the dispatchers of every kernel module
    imported (a kernel another one calls compiles with it, and is loaded with it)."""
    from numba.core.dispatcher import Dispatcher

    seen, hits, misses, paths = set(), 0, 0, []
    for name, module in list(sys.modules.items()):
        if not name.startswith(kernels.__name__) or module is None:
            continue
        for value in list(vars(module).values()):
            if isinstance(value, Dispatcher) and id(value) not in seen:
                seen.add(id(value))
                stats = value.stats
                hits += sum(stats.cache_hits.values())
                misses += sum(stats.cache_misses.values())
                if stats.cache_path not in paths and (stats.cache_hits or stats.cache_misses):
                    paths.append(stats.cache_path)
    return hits, misses, paths


def warm_up_kernels(logger) -> float:
    """Compile or load the compiled kernels (:func:`..kernels.warm_up`) and log how long it took and
    whether numba's cache served them.

    Parameters
    ----------
    logger : rclpy logger

    Returns
    -------
    float
        Seconds it took [s].
    """
    hits, misses, _ = _kernel_cache_counts()
    seconds = kernels.warm_up()
    hits_after, misses_after, paths = _kernel_cache_counts()
    loaded, compiled = hits_after - hits, misses_after - misses
    where = ", ".join(paths) or "none"
    if compiled and loaded:
        how = f"{loaded} loaded from the cache and {compiled} compiled (cache: {where})"
    elif compiled:
        how = f"compiled, no usable cache yet ({compiled} kernels; cache: {where}; later starts load them)"
    elif loaded:
        how = f"from the cache ({where})"
    else:
        how = "already loaded in this process"
    logger.info(f"compiled kernels loaded in {seconds:.2f} s, {how}")
    return seconds


#: The triggers of action requests (PlanRequest.trigger).
ACTION_TRIGGERS = ("compute_path_to_pose", "compute_path_through_poses")


def _latched(depth: int = 1) -> QoSProfile:
    """Reliable, transient local: late subscribers get the last message(s)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


class PlannerNode(LifecycleNode):
    """The ``terrain_planner`` node, a lifecycle node (module docstring).

    Parameters
    ----------
    transforms : callable, optional
        ``transforms(node, timeout) -> Transforms``, called at configure: where poses in other
        frames and the robot's pose come from.  Default: TF when ``tf2_ros`` is installed
        (:func:`.transforms.make_transforms`).
    **kwargs
        Passed to ``rclpy.lifecycle.LifecycleNode`` (``context``, ``cli_args``,
        ``parameter_overrides``, ``namespace``...).

    Raises
    ------
    InvalidInput
        With ``autostart``, when the parameters (defaults, overrides or parameter file) do not
        make valid settings, e.g. an unknown heuristic, or ``nav2_actions: on`` without nav2_msgs.
        Without it the configure transition fails instead, saying why in the log.

    Attributes
    ----------
    kernels_time : float
        How long compiling or loading the compiled kernels took at start-up [s]: before the node
        can be configured, so no goal waits for the JIT.
    worker : PlanningWorker or None
        The planning thread, from configure to cleanup.
    action_servers : list
        From configure to cleanup.
    """

    def __init__(self, *, transforms=None, **kwargs) -> None:
        super().__init__("terrain_planner", **kwargs)
        self._cv = threading.Condition()
        # Held from a request's "is the node active?" to its hand-over to the worker, and by deactivate
        # from "not active" to cancelling every request: no request slips in between (inputs run in a
        # callback group of their own, beside the lifecycle's).
        self._admission = threading.RLock()
        # Inputs are stored only while subscribed, and only by a callback that began in the current
        # epoch (deactivate and cleanup start a new one): a callback already running outlives the
        # destruction of its subscription.
        self._accepting_inputs = False
        self._epoch = 0
        for p in PARAMETERS:
            default = list(p.default) if isinstance(p.default, tuple) else p.default
            self.declare_parameter(p.name, default, _descriptor(p))
        self._values = self._read_parameters()
        self._make_transforms = transforms or make_transforms
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        # The JIT's cost is paid here, before the node can be configured and hand in work, so the
        # first goal plans as fast as the later ones.
        self.kernels_time = warm_up_kernels(self.get_logger())

        self._active = False
        self._configured = False
        self._settings: PlannerSettings | None = None
        self._map_options: MapOptions | None = None
        self._planner: Planner | None = None
        self.worker: PlanningWorker | None = None
        self.action_servers: list = []
        self.planner_services: PlannerServices | None = None
        self._transforms: Transforms = NoTransforms()
        self._subscriptions_made: list = []
        self._publishers_made: list = []
        self._bond: Bond | None = None
        self._transition_error = ""
        self._plan_pub = self._markers_pub = self._status_pub = None
        self._generation = 0   # configurations so far: a request of an older one leaves no trace
        self._seq = 0
        self._forget_inputs()
        if self._values["autostart"]:
            self._autostart()
        else:
            self.get_logger().info("unconfigured (autostart is false): waiting for the lifecycle manager to "
                                   "configure and activate the node")

    def _autostart(self) -> None:
        """Configure and activate now; a failure is the constructor's (``ros2 run`` reports it)."""
        for name, trigger in (("configure", self.trigger_configure), ("activate", self.trigger_activate)):
            if trigger() != TransitionCallbackReturn.SUCCESS:
                reason = self._transition_error or f"the {name} transition failed"
                self.destroy_node()   # nothing of a node that cannot start is left behind
                raise InvalidInput(reason)

    def _forget_inputs(self) -> None:
        """No map, terrain, mask or poses (at start and after cleanup)."""
        with self._cv:
            self._epoch += 1
            self._occupancy = None
            self._map_frame: str | None = None
            self._terrain: TerrainLayerData | None = None
            self._mask = None
            self._mask_frame = ""
            self._versions = [0, 0, 0]  # map, terrain, mask
            self._start: tuple | None = None   # ((x, y, yaw), frame)
            self._goal: tuple | None = None
            self._goal_waiting = False  # a goal that could not be planned yet (no map / no start)
            #: The last successful plan (PlanRecord) or None; set by the worker.
            self.last_plan: PlanRecord | None = None

    def _read_parameters(self) -> dict:
        values = {}
        for p in PARAMETERS:
            value = self.get_parameter(p.name).value
            values[p.name] = tuple(value) if isinstance(p.default, tuple) and value is not None else value
        return values

    # ----------------------------------------------------------------- lifecycle

    @property
    def is_active(self) -> bool:
        """Whether the node is in the active state (accepting goals)."""
        return self._active

    def lifecycle_state(self) -> str:
        """The state's label: ``unconfigured``, ``inactive``, ``active``, ``finalized``..."""
        return self._state_machine.current_state[1]

    def _transition(self, name: str, step) -> TransitionCallbackReturn:
        """Run one transition's work; a refusal (InvalidInput) fails it, anything else errors it,
        each said in the log (rclpy would swallow the exception)."""
        self._transition_error = ""
        try:
            step()
        except InvalidInput as exc:
            self._transition_error = str(exc)
            self.get_logger().error(f"{name} failed: {exc}")
            return TransitionCallbackReturn.FAILURE
        except Exception as exc:  # noqa: BLE001
            self._transition_error = f"{type(exc).__name__}: {exc}"
            self.get_logger().error(f"{name} failed: {self._transition_error}\n{traceback.format_exc()}")
            return TransitionCallbackReturn.ERROR
        return TransitionCallbackReturn.SUCCESS

    def on_configure(self, state) -> TransitionCallbackReturn:
        result = self._transition("configure", self._configure)
        if result != TransitionCallbackReturn.SUCCESS:
            self._release()
        return result

    def on_activate(self, state) -> TransitionCallbackReturn:
        result = self._transition("activate", self._activate)
        if result != TransitionCallbackReturn.SUCCESS:
            self._deactivate()
            return result
        return super().on_activate(state)   # enables the lifecycle publishers

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self._transition("deactivate", self._deactivate)
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self._transition("cleanup", self._release)
        self.get_logger().info("cleaned up: unconfigured, inputs dropped")
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        # The action servers stay until destroy_node: the goals just ended still get their results,
        # which the executor sends after this callback (they refuse new goals meanwhile).
        self._transition("shutdown", lambda: self._release(keep_action_servers=True))
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state) -> TransitionCallbackReturn:
        self._release(keep_action_servers=True)
        return TransitionCallbackReturn.SUCCESS   # back to unconfigured

    def _configure(self) -> None:
        for server in self.action_servers:   # kept by an error's cleanup for the results it sent
            server.destroy()
        self.action_servers = []
        values = self._read_parameters()
        settings, options = settings_from_values(values), map_options_from_values(values)
        if footprint_overrides_radius(values):
            self.get_logger().info(f"footprint and robot_radius ({values['robot_radius']} m) are both set: the "
                                   "footprint is used, as in Nav2")
        with self._cv:
            self._values, self._settings, self._map_options = values, settings, options
            self._planner = Planner(settings)
            self._generation += 1
        self.worker = PlanningWorker(policy=str(values["request_policy"]), on_error=lambda job, text:
                                     self.get_logger().error(f"request #{job.seq}: reporting its result failed\n{text}"))
        self._transforms = self._make_transforms(self, float(values["transform_tolerance"]))
        self._plan_pub = self.create_lifecycle_publisher(Path, "plan", _latched())
        self._markers_pub = self.create_lifecycle_publisher(MarkerArray, "explored_states", _latched())
        self._status_pub = self.create_lifecycle_publisher(
            PlannerStatus, "planner_status",
            QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self._publishers_made = [self._plan_pub, self._markers_pub, self._status_pub]
        # The action servers exist from now on and refuse goals until the node is active.
        self.action_servers = serve_actions(self, str(values["nav2_actions"]))
        self._configured = True
        s = settings
        self.get_logger().info(
            f"configured: v {s.vehicle.velocity} m/s, L {s.vehicle.wheelbase} m, phi_max {s.vehicle.max_steer:.4f} "
            f"rad (rho {s.vehicle.min_turning_radius:.3f} m), heuristic {s.heuristic}, levels 1..{s.max_resolution}, "
            f"budget {s.max_planning_time} s, {values['request_policy']} policy; frames "
            f"{values['global_frame']!r} <- {values['robot_base_frame']!r} by {self._transforms.description}")

    def _activate(self) -> None:
        with self._cv:
            self._accepting_inputs = True
        # The inputs share one callback group: read one at a time, in order of arrival, under any
        # executor (run_node spins one thread).
        inputs = MutuallyExclusiveCallbackGroup()
        subscribe = lambda *args, **kwargs: self._subscriptions_made.append(  # noqa: E731
            self.create_subscription(*args, callback_group=inputs, **kwargs))
        subscribe(OccupancyGridMsg, "map", self._on_map, _latched())
        # Raw: a layer's size is checked before rclpy spends seconds deserialising it on this thread.
        subscribe(TerrainLayer, "terrain", self._on_terrain, _latched(), raw=True)
        subscribe(OccupancyGridMsg, "terrain_mask", self._on_mask, _latched())
        # Poses: reliable and volatile, as RViz's tools publish them; robot_pose transient local, as
        # amcl publishes amcl_pose (remap robot_pose:=amcl_pose).
        subscribe(PoseStamped, "start_pose", lambda m: self._on_start(m, "start_pose"), 10)
        subscribe(PoseWithCovarianceStamped, "initialpose", lambda m: self._on_start(m, "initialpose"), 10)
        subscribe(PoseWithCovarianceStamped, "robot_pose", lambda m: self._on_start(m, "robot_pose"), _latched())
        subscribe(PoseStamped, "goal_pose", self._on_goal, 10)
        self.planner_services = PlannerServices(self, service_types(str(self._values["nav2_actions"])),
                                        str(self._values["costmap_clear_service"]))
        if bond_available():
            self._bond = Bond(self, self.get_name())
        self._active = True
        served = ", ".join(f"{a.name} ({a.glue.package})" for a in self.action_servers)
        bond = "bond formed on 'bond'" if self._bond is not None else \
            "no bond (the bond package is not installed: set the lifecycle manager's bond_timeout to 0.0)"
        self.get_logger().info(
            f"active: actions {served}; services {', '.join(self.planner_services.names)} ({self.planner_services.types.package}); "
            f"{bond}; waiting for map, start_pose/initialpose/robot_pose and goal_pose")

    def _deactivate(self) -> None:
        """Refuse goals, end every request, unsubscribe (inputs held are kept until cleanup)."""
        with self._cv:
            self._accepting_inputs = False
            self._epoch += 1
        with self._admission:
            was_active, self._active = self._active, False
            if self.worker is not None:
                self.worker.cancel_all("the planner was deactivated")
        if self.worker is not None:
            # Their statuses and results go out before publishing stops (stopped at the next budget check).
            deadline = time.monotonic() + 5.0
            while not self.worker.idle and time.monotonic() < deadline:
                time.sleep(0.005)
        with self._cv:
            self._goal, self._goal_waiting = None, False
        for sub in self._subscriptions_made:
            self.destroy_subscription(sub)
        self._subscriptions_made = []
        if self.planner_services is not None:
            self.planner_services.destroy()
            self.planner_services = None
        if self._bond is not None:
            self._bond.destroy()
            self._bond = None
        if was_active:
            self.get_logger().info("deactivated: goals are refused until the node is activated again")

    def _release(self, keep_action_servers: bool = False) -> None:
        """Back to unconfigured: everything configure and activate made is gone, inputs too (the
        action servers, refusing goals, are kept with ``keep_action_servers``, for the results of
        the goals just ended)."""
        self._deactivate()
        if self.worker is not None:
            self.worker.stop(timeout=5.0)
            self.worker = None
        if not keep_action_servers:
            for server in self.action_servers:
                server.destroy()
            self.action_servers = []
        for publisher in self._publishers_made:
            self.destroy_lifecycle_publisher(publisher)
        self._publishers_made = []
        self._plan_pub = self._markers_pub = self._status_pub = None
        self._transforms.destroy()
        self._transforms = NoTransforms()
        self._configured = False
        self._forget_inputs()

    # ----------------------------------------------------------------- parameters

    def _check_parameters(self, params) -> SetParametersResult:
        """On-set callback: accept a change only if it makes valid settings."""
        try:
            values = dict(self._values)
            values.update({p.name: p.value for p in params if p.name in BY_NAME})
            settings_from_values(values)
            options = map_options_from_values(values)
            with self._cv:
                occupancy, layer, mask = self._occupancy, self._terrain, self._mask
            if occupancy is not None:
                check_inflation(options.inflation_radius, occupancy.geometry.bounds)
            if mask is not None and options.terrain_mask_kind != mask[1]:
                # The mask read another way, with the layer: their costs' ratio is checked now too.
                layer_terrain(layer, mask_cost_grid(mask[0], options.terrain_mask_kind))
        except InvalidInput as exc:
            self.get_logger().warning(f"parameter change rejected: {exc}")
            return SetParametersResult(successful=False, reason=str(exc))
        except Exception as exc:  # never let a callback raise
            return SetParametersResult(successful=False, reason=f"{type(exc).__name__}: {exc}")
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params) -> None:
        """Post-set callback: rebuild the settings (and, lazily, the world) when configured; otherwise
        the next configure reads them."""
        try:
            values = self._read_parameters()
            with self._cv:
                self._values = values
                if self._configured:
                    settings = settings_from_values(values)
                    if settings != self._settings:
                        self._settings = settings
                        self._planner = Planner(settings)  # its heuristic cache is per settings
                    self._map_options = map_options_from_values(values)  # part of the worker's world key
            if self.worker is not None:
                self.worker.policy = str(values["request_policy"])
            changed = ", ".join(f"{p.name}={p.value!r}" for p in params if p.name in BY_NAME)
            if changed:
                self.get_logger().info(f"parameters set: {changed}" + ("" if self._configured else
                                                                       " (read at the next configure)"))
        except Exception as exc:  # validated in _check_parameters; this is a last guard
            self.get_logger().error(f"applying parameters failed: {exc}")

    # ----------------------------------------------------------------- statuses

    def _now(self):
        return self.get_clock().now().to_msg()

    def _publish_status(self, status: PlannerStatus) -> None:
        if self._status_pub is None:   # not configured: the request's caller gets the status itself
            return
        try:
            self._status_pub.publish(status)
        except Exception as exc:  # context shut down while the worker finished
            if rclpy.ok(context=self.context):
                self.get_logger().error(f"publishing planner_status failed: {exc}")

    def reject(self, exc: BaseException, what: str, prefix: str = "") -> PlannerStatus:
        """Log one line and publish the status of an input that was refused; return it (the front
        ends' way to answer a request the node never planned)."""
        with self._cv:
            frame = self._map_frame or ""
            heuristic = (self._settings or PlannerSettings()).heuristic
        status = conv.status_from_error(exc, heuristic, frame, self._now(), prefix=prefix)
        if isinstance(exc, PlannerError):
            self.get_logger().warning(f"{what}: {status.message}")
        else:
            self.get_logger().error(f"{what}: {status.message}\n{traceback.format_exc()}")
        self._publish_status(status)
        return status

    # ----------------------------------------------------------------- callbacks

    def _current(self, epoch: int, what: str) -> bool:
        """Whether an input whose callback began in ``epoch`` may be stored (call under ``_cv``); if
        not, it says so in the log (a latched input comes again on the next activate)."""
        if self._accepting_inputs and epoch == self._epoch:
            return True
        self.get_logger().info(f"{what}: arrived while the node was deactivated or cleaned up: not kept")
        return False

    def _on_map(self, msg: OccupancyGridMsg) -> None:
        epoch = self._epoch
        try:
            with self._cv:
                max_cells = self._map_options.max_map_cells
            grid = conv.occupancy_from_msg(msg, max_cells, "map")
            with self._cv:
                inflation = self._map_options.inflation_radius
            check_inflation(inflation, grid.geometry.bounds)  # a map smaller than it would fail every plan
            with self._cv:
                global_frame = str(self._values["global_frame"])
            frame = msg.header.frame_id or global_frame
            if frame != global_frame:
                raise InvalidInput(f"the map is in frame {frame!r} but global_frame is {global_frame!r}: plans are "
                                   "made in global_frame (set it to the map's frame)")
            with self._cv:
                if not self._current(epoch, "map"):
                    return
                self._occupancy, self._map_frame = grid, frame
                self._versions[0] += 1
            g = grid.geometry
            self.get_logger().info(f"map: {g.width} x {g.height} cells of {g.resolution:.6g} m in frame {frame!r}, "
                                   f"bounds {fmt_tuple(g.bounds)}")
            self._replan_after_update("map")
        except Exception as exc:
            kept = "keeping the previous map" if self._occupancy is not None else "no map yet"
            self.reject(exc, "map", prefix=f"map rejected ({kept}): ")

    def _on_terrain(self, data: bytes) -> None:
        """A raw TerrainLayer: refused by size before it is deserialised, then checked and converted."""
        epoch = self._epoch
        try:
            with self._cv:
                max_cells, map_frame = self._map_options.max_map_cells, self._map_frame
            layer = conv.terrain_from_msg(conv.terrain_from_bytes(data, max_cells), max_cells)
            conv.check_frame(layer.frame_id, map_frame, "terrain layer")
            with self._cv:
                mask = None if self._mask is None else self._mask[2]
            layer_terrain(layer, mask)  # the costs together (their ratio) are refused now, not at each plan
            with self._cv:
                if not self._current(epoch, "terrain"):
                    return
                self._terrain = layer
                self._versions[1] += 1
            grid = "no cost grid" if layer.cost_grid is None else \
                f"a {layer.cost_grid.geometry.width} x {layer.cost_grid.geometry.height} cost grid"
            self.get_logger().info(f"terrain: {len(layer.regions)} regions, {grid}, default cost {layer.default_cost}")
            self._replan_after_update("terrain")
        except Exception as exc:
            kept = "keeping the previous terrain" if self._terrain is not None else "no terrain yet"
            self.reject(exc, "terrain", prefix=f"terrain rejected ({kept}): ")

    def _on_mask(self, msg: OccupancyGridMsg) -> None:
        epoch = self._epoch
        try:
            with self._cv:
                max_cells, map_frame = self._map_options.max_map_cells, self._map_frame
                kind = self._map_options.terrain_mask_kind
            grid = conv.occupancy_from_msg(msg, max_cells, "terrain_mask")
            conv.check_frame(msg.header.frame_id, map_frame, "terrain_mask")
            # Converted once per message (and here, so it fails now rather than at plan time).
            costs = mask_cost_grid(grid, kind)
            with self._cv:
                layer = self._terrain
            layer_terrain(layer, costs)  # the costs together (their ratio) are refused now, not at each plan
            with self._cv:
                if not self._current(epoch, "terrain_mask"):
                    return
                self._mask, self._mask_frame = (grid, kind, costs), msg.header.frame_id
                self._versions[2] += 1
            self.get_logger().info(f"terrain_mask: {grid.geometry.width} x {grid.geometry.height} cells "
                                   f"of {grid.geometry.resolution:.6g} m, read as {kind}")
            self._replan_after_update("terrain_mask")
        except Exception as exc:
            kept = "keeping the previous mask" if self._mask is not None else "no mask yet"
            self.reject(exc, "terrain_mask", prefix=f"terrain_mask rejected ({kept}): ")

    def _on_start(self, msg, topic: str) -> None:
        epoch = self._epoch
        try:
            with self._cv:
                map_frame = self._map_frame
            pose = msg.pose.pose if isinstance(msg, PoseWithCovarianceStamped) else msg.pose
            start = conv.pose_from_msg(pose, topic)
            self._transforms.check(msg.header.frame_id, map_frame, topic)
            with self._cv:
                if not self._current(epoch, topic):
                    return
                self._start = (start, msg.header.frame_id)
                plan = self._goal is not None and (self._values["replan_on_start"] or self._goal_waiting)
            line = f"{topic}: start {fmt_tuple(start)}" + ("" if plan else " stored")
            if topic == "robot_pose" and not plan:   # a localiser (or sim_robot) publishes it at several Hz
                self.get_logger().debug(line)
            else:
                self.get_logger().info(line)
            if plan:
                self._request_plan(topic)
        except Exception as exc:
            self.reject(exc, topic, prefix=f"{topic} rejected: ")

    def _on_goal(self, msg: PoseStamped) -> None:
        epoch = self._epoch
        try:
            with self._cv:
                map_frame = self._map_frame
            goal = conv.pose_from_msg(msg.pose, "goal_pose")
            self._transforms.check(msg.header.frame_id, map_frame, "goal_pose")
            with self._cv:
                if not self._current(epoch, "goal_pose"):
                    return
                self._goal = (goal, msg.header.frame_id)
            self.get_logger().info(f"goal_pose: goal {fmt_tuple(goal)}")
            self._request_plan("goal_pose")
        except Exception as exc:
            self.reject(exc, "goal_pose", prefix="goal_pose rejected: ")

    def _replan_after_update(self, topic: str) -> None:
        with self._cv:
            plan = self._goal is not None and self._start is not None and \
                (self._values["replan_on_map_update"] or self._goal_waiting)
        if plan:
            self._request_plan(topic)

    # ----------------------------------------------------------------- requests

    def latest_start(self) -> tuple | None:
        """The latest start from ``start_pose`` / ``initialpose`` / ``robot_pose``: ((x, y, yaw), frame), or
        None."""
        with self._cv:
            return self._start

    @property
    def settings(self) -> PlannerSettings:
        """The settings plans are made with now (rebuilt when parameters change)."""
        with self._cv:
            return self._settings

    def inputs(self) -> NodeInputs:
        """What the node holds now: its latest accepted map, terrain layer and mask, and their versions."""
        with self._cv:
            return NodeInputs(self._occupancy, self._terrain, None if self._mask is None else self._mask[2],
                              tuple(self._versions))

    @property
    def status_publisher(self):
        """The ``planner_status`` publisher (for its subscription count)."""
        return self._status_pub

    @property
    def transforms(self) -> Transforms:
        """Where poses in other frames and the robot's pose come from (:mod:`.transforms`)."""
        return self._transforms

    def map_frame(self) -> str | None:
        """The frame of the latest map, or None before one."""
        with self._cv:
            return self._map_frame

    def _request_plan(self, trigger: str) -> None:
        """The topic interface: plan the current (start, goal); a goal without a map or a start is
        kept and planned when the missing input arrives."""
        with self._cv:
            if self._occupancy is None:
                self._goal_waiting = True
                missing = conv.NoMap("no map received yet on 'map'; the goal is kept and planned "
                                     "when a map arrives")
            elif self._start is None:
                self._goal_waiting = True
                missing = InvalidInput("no start pose received yet on start_pose or initialpose; the goal "
                                       "is kept and planned when a start arrives")
            else:
                missing = None
                self._goal_waiting = False
                start, goal = self._start, self._goal
        if missing is not None:
            self.reject(missing, trigger)
            return
        self.plan_request(trigger, start, [goal])

    def plan_request(self, trigger: str, start, goals, optimize_order: bool = False, progress=None,
                     on_done=None) -> int | None:
        """Hand one request to the worker; latest wins (a running plan is cancelled, a pending one
        answered CANCELED).

        Parameters
        ----------
        trigger : str
            What made it (PlanRequest.trigger).
        start : tuple or None
            ((x [m], y [m], yaw [rad]), frame); None = the robot's pose when planning starts.
        goals : sequence of tuple
            ((x, y, yaw), frame) each: one goal, or a route's.
        optimize_order : bool
            For a route: visit the goals in the order of least cost.
        progress : callable, optional
            ``progress(budget, leg)`` from the worker thread while planning.
        on_done : callable, optional
            ``on_done(Outcome)``, exactly once, after the status is published.

        Returns
        -------
        int or None
            The request's number (for :meth:`cancel_request`), or None when it
            was answered at once (no map yet, not active).
        """
        with self._admission:
            return self._admit(trigger, start, goals, optimize_order, progress, on_done)

    def _admit(self, trigger, start, goals, optimize_order, progress, on_done) -> int | None:
        # plan_request's body, under the admission lock.
        with self._cv:
            if not self._active:
                missing = InvalidInput(f"the planner is not active (lifecycle state {self.lifecycle_state()}); "
                                       "it takes no requests until it is activated")
            elif trigger in ACTION_TRIGGERS:
                # An action client drives the node now: the topic goal is not replanned on later map or
                # start updates (which would preempt the client's goals).
                self._goal, self._goal_waiting = None, False
            if self._active and self._occupancy is None:
                missing = conv.NoMap("no map received yet on 'map'")
            elif self._active:
                missing = None
                self._seq += 1
                request = PlanRequest(self._seq, trigger, None if start is None else tuple(start[0]),
                                      tuple(tuple(g[0]) for g in goals), "" if start is None else start[1],
                                      tuple(g[1] for g in goals), bool(optimize_order))
                inputs = _Inputs(self._occupancy, self._map_frame, self._terrain, self._mask, self._mask_frame,
                                 tuple(self._versions), self._map_options, self._planner, self._settings,
                                 bool(self._values["publish_explored"]), int(self._values["max_explored_markers"]),
                                 str(self._values["robot_base_frame"]), self._generation)
                worker = self.worker
        if missing is not None:
            status = self.reject(missing, trigger)
            if on_done is not None:
                on_done(Outcome(None, status, Path(header=status.header)))
            return None
        goals_text = " -> ".join(fmt_tuple(g) for g in request.goals)
        self.get_logger().info(f"request #{request.seq} ({trigger}): start {request.describe_start()} -> {goals_text}"
                               + (" (order optimised)" if optimize_order and request.is_route else ""))
        # One waiting request per action and one for the topics (planner_server has one pending goal per
        # action server); action goals outrank topic goals, so a topic request never cancels one.
        action = trigger in ACTION_TRIGGERS
        job = Job(request.seq, lambda worker, cancel: self._plan(worker, cancel, request, inputs, progress),
                  lambda result, error: self._finish(request, inputs, result, error, on_done), trigger,
                  priority=1 if action else 0, slot=trigger if action else "topics")
        worker.submit(job)
        return request.seq

    def cancel_request(self, seq: int) -> bool:
        """Cancel request ``seq`` (an action client's cancel); it is answered CANCELED."""
        worker = self.worker
        return worker is not None and worker.cancel(seq, f"request #{seq} was canceled by its client")

    def check_planner_id(self, planner_id: str) -> None:
        """Refuse a planner_id that is not empty and not one of ``planner_ids`` (Nav2's rule).

        Raises
        ------
        UnknownPlanner
        """
        with self._cv:
            known = tuple(self._values["planner_ids"])
        if planner_id and planner_id not in known:
            raise UnknownPlanner(f"planner_id {planner_id!r} is not one of this server's planner_ids "
                                 f"({', '.join(map(repr, known))}); leave it empty for the default")

    def path_validity(self, path_msg) -> tuple[bool, list]:
        """Nav2's ``is_path_valid``: whether a path is collision-free on the latest map, terrain and
        footprint (:func:`..validation.invalid_pose_indices`), from the pose closest to the robot on
        (all of it when the robot's pose is unknown), and the poses whose step collides.

        Raises
        ------
        PlannerError
            No map yet, a pose that is not a finite unit-quaternion pose, or a frame with no
            transform.
        """
        with self._cv:
            occupancy, layer, map_frame = self._occupancy, self._terrain, self._map_frame
            mask, options, settings = self._mask, self._map_options, self._settings
        if occupancy is None or settings is None:
            raise conv.NoMap("no map received yet on 'map'")
        if not path_msg.poses:
            return False, []
        # One lookup per frame (this is the executor thread: a missing transform waits once, not per pose).
        frames: dict = {}
        poses = []
        for n, p in enumerate(path_msg.poses):
            pose, frame = conv.pose_from_msg(p.pose, f"path pose {n}"), p.header.frame_id or path_msg.header.frame_id
            if frame and frame != map_frame:
                if frame not in frames:
                    frames[frame] = self._transforms.lookup(map_frame, frame, "path", wait=False)
                pose = compose(frames[frame], pose)
            poses.append(pose)
        # The validator reads the map itself, not the planner's inflated rasters: no inflation needed.
        world = world_from_inputs(occupancy, layer, None if mask is None else mask[2], options.occupied_threshold,
                                  options.allow_unknown)
        # As planner_server: from the pose closest to the robot on (the stretch behind it is driven).
        xy = np.asarray(poses, dtype=float)
        try:
            robot = self._transforms.robot_pose(map_frame, str(self._values["robot_base_frame"]), self.latest_start(),
                                                wait=False)
            first = int(np.argmin(np.hypot(xy[:, 0] - robot[0], xy[:, 1] - robot[1])))
        except TransformFailed:
            first = 0
        outline = settings.footprint
        indices = invalid_pose_indices(xy[first:], world, settings.vehicle.min_turning_radius,
                                       None if outline is None else outline.vertices, options.occupied_threshold,
                                       options.allow_unknown)
        indices = [first + i for i in indices]
        return not indices, indices

    def clear_world(self) -> None:
        """Nav2's costmap clear: drop the cached world, so the next plan rebuilds it from the latest
        inputs."""
        worker = self.worker
        if worker is not None:
            worker.forget_world()
        self.get_logger().info("cached world dropped (costmap clear): the next plan rebuilds it from the latest map")

    # ----------------------------------------------------------------- worker side

    def _world_for(self, inputs: _Inputs, check) -> World:
        """The core World of the inputs (built by the worker once per change, within the request's
        budget: ``check`` raises on a timeout or a cancel)."""
        map_frame = inputs.map_frame
        if inputs.terrain is not None:
            conv.check_frame(inputs.terrain.frame_id, map_frame, "terrain layer")
        mask = None
        if inputs.mask is not None:
            conv.check_frame(inputs.mask_frame, map_frame, "terrain_mask")
            grid, kind, mask = inputs.mask
            if kind != inputs.map_options.terrain_mask_kind:  # the parameter changed after the mask arrived
                mask = mask_cost_grid(grid, inputs.map_options.terrain_mask_kind)
        o = inputs.map_options
        started = time.monotonic()
        world = world_from_inputs(inputs.occupancy, inputs.terrain, mask, o.occupied_threshold, o.allow_unknown,
                                  o.inflation_radius, check)
        self.get_logger().info(f"world built in {time.monotonic() - started:.3f} s (map v{inputs.versions[0]}, "
                               f"terrain v{inputs.versions[1]}, mask v{inputs.versions[2]})")
        return world

    def _plan(self, worker: PlanningWorker, cancel, request: PlanRequest, inputs: _Inputs, progress):
        """A job's ``run``: on the worker thread.  Whatever fails comes out as a PlannerError (an
        unexpected exception wrapped with the stage it came from) with the time spent."""
        s = inputs.settings
        self.get_logger().info(
            f"request #{request.seq}: planning with {s.search_heuristic}, {s.motion.name}"
            f"{', footprint' if s.footprint is not None else ''}, levels 1..{s.max_resolution}"
            f"{' (anytime)' if s.anytime else ''}, budget {s.max_planning_time} s / {s.max_iterations} states")
        started = time.monotonic()
        stage = "building the world"
        try:
            # The world's build counts against the request's budget and honours its cancel.
            budget = Budget(s.max_planning_time, s.max_iterations, cancel, started=started)
            world = worker.world((inputs.versions, inputs.map_options), lambda: self._world_for(inputs, budget.check))
            stage = "transforming the poses"
            request = self._in_map_frame(request, inputs)
            stage = "planning"
            if request.is_route:
                leg_progress = None if progress is None else (lambda leg, budget: progress(budget, leg))
                route = plan_route(inputs.planner, world, request.start, request.goals, request.optimize_order,
                                   cancel, leg_progress)
                return world, route.legs[-1], route, time.monotonic() - started, request
            step = None if progress is None else (lambda budget: progress(budget, 0))
            result = inputs.planner.plan(world, request.start, request.goal, cancel=cancel, progress=step,
                                         started=started)
            return world, result, None, time.monotonic() - started, request
        except PlannerError as exc:
            exc.planning_time = time.monotonic() - started
            raise
        except Exception as exc:
            wrapped = UnexpectedError(stage, exc, traceback.format_exc())
            wrapped.planning_time = time.monotonic() - started
            raise wrapped from exc

    def _in_map_frame(self, request: PlanRequest, inputs: _Inputs) -> PlanRequest:
        """The request with its start and goals in the map's frame, the robot's pose looked up now
        (worker thread, when planning starts, as planner_server takes it).

        Raises
        ------
        TransformFailed
        """
        frame = inputs.map_frame
        if request.start is None:
            start = self._transforms.robot_pose(frame, inputs.robot_base_frame, self.latest_start())
        else:
            start = self._transforms.to_map(request.start, request.start_frame, frame, "start pose")
        single = len(request.goals) == 1
        goals = tuple(self._transforms.to_map(g, f, frame, "goal pose" if single else f"goals[{n}]")
                      for n, (g, f) in enumerate(zip(request.goals, request.goal_frames)))
        return dataclasses.replace(request, start=tuple(start), goals=goals, start_frame=frame,
                                   goal_frames=(frame,) * len(goals))

    def _finish(self, request: PlanRequest, inputs: _Inputs, done, error, on_done) -> None:
        """A job's ``finish``: publish the plan, markers and status, then tell the front end (always,
        even when publishing failed: an action goal must get its result)."""
        told = []

        def tell(outcome: Outcome) -> None:
            told.append(outcome)
            if on_done is not None:
                on_done(outcome)
        try:
            self._report(request, inputs, done, error, tell)
        finally:
            if not told:  # reporting itself failed: the request still gets its status and an empty plan
                failure = error if isinstance(error, PlannerError) else UnexpectedError(
                    "reporting the plan", error or RuntimeError("reporting the plan failed"))
                status = conv.status_from_error(failure, inputs.settings.heuristic, inputs.map_frame or "",
                                                self._now(), failure.planning_time)
                path = Path(header=status.header)
                if status.code != PlannerStatus.CANCELED:
                    self._publish(self._plan_pub, path)
                self._publish_status(status)
                if on_done is not None:
                    on_done(Outcome(request, status, path))

    def _report(self, request: PlanRequest, inputs: _Inputs, done, error, on_done) -> None:
        """Publish a request's plan, markers and status, then ``on_done(Outcome)``."""
        s = inputs.settings
        frame = inputs.map_frame or ""
        stamp = self._now()  # the plan and the status share it, so a listener can pair them
        if error is not None:
            if not isinstance(error, PlannerError):  # the worker's own, or a job that bypassed _plan
                error = UnexpectedError("planning", error)
            status = conv.status_from_error(error, s.heuristic, frame, stamp, error.planning_time)
            path = conv.path_to_msg(None, frame, stamp)
            # Published before anything that could fail (a log line): nobody may follow an old path.
            if status.code != PlannerStatus.CANCELED:
                self._publish(self._plan_pub, path)
                if inputs.publish_explored:
                    self._publish(self._markers_pub, conv.markers_to_msg(
                        None, request.start, request.goal, s.goal_half_width(), frame, stamp, 0))
            self._publish_status(status)
            self._log_failure(request, status, error)
            on_done(Outcome(request, status, path))
            return
        world, result, route, elapsed, request = done
        half = result.goal_half_width
        if route is None:
            levels = describe_levels(result.levels)
            self.get_logger().info(
                f"request #{request.seq}: SUCCESS at resolution {result.resolution} ({levels}): "
                f"length {result.length:.3f} m, cost {result.cost:.3f} (lattice {result.lattice_length:.3f} m, "
                f"{result.lattice_cost:.3f}; optimised in {result.optimize_time:.3f} s), "
                f"travel time {result.travel_time:.3f} s, "
                f"explored {result.explored_states}, generated {result.generated_states}, "
                f"{result.planning_time:.3f} s (heuristics {result.heuristic_time:.3f} s)")
            note = f"; {result.curvature_note}" if result.curvature_note else ""
            status = conv.status_from_result(result, frame, stamp, message=levels + note)
            path = conv.path_to_msg(result, frame, stamp)
        else:
            status = conv.status_from_route(route, s, frame, stamp)
            self.get_logger().info(f"request #{request.seq}: SUCCESS: {status.message}")
            path = conv.path_to_msg(route, frame, stamp)
        if inputs.generation == self._generation:   # not a plan of a configuration cleaned up since
            self.last_plan = PlanRecord(request, world, result, half, route)
        self._publish(self._plan_pub, path)
        if inputs.publish_explored:
            # A route draws its last leg's search, from the route's start to the goal visited last.
            last = request.goal if route is None else request.goals[route.order[-1]]
            self._publish(self._markers_pub, conv.markers_to_msg(
                result, request.start, last, half, frame, stamp, inputs.max_markers))
        self._publish_status(status)
        on_done(Outcome(request, status, path, route))

    def _log_failure(self, request: PlanRequest, status: PlannerStatus, error: PlannerError) -> None:
        """One log line for a failed request: INFO for the planner's own answers, ERROR with the
        traceback for an unexpected one (two call sites: rclpy fixes a call site's severity)."""
        text = (f"request #{request.seq}: {code_name(status.code)} after {status.planning_time:.3f} s, explored "
                f"{status.explored_states}, generated {status.generated_states}: {status.message}")
        try:
            if isinstance(error, UnexpectedError):
                self.get_logger().error(text + (f"\n{error.trace}" if error.trace else ""))
            else:
                self.get_logger().info(text)
        except Exception:  # noqa: BLE001 - a log line must never cost a request its answer
            pass

    def _publish(self, publisher, msg) -> None:
        if publisher is None:   # released (cleanup): nobody is subscribed to a destroyed publisher
            return
        try:
            publisher.publish(msg)
        except Exception as exc:
            if rclpy.ok(context=self.context):
                self.get_logger().error(f"publishing on {publisher.topic_name} failed: {exc}")

    # ----------------------------------------------------------------- shutdown

    def destroy_node(self) -> None:
        """Stop the worker (cancelling a running plan), release everything, then destroy the node."""
        try:
            self._release()
        finally:
            super().destroy_node()


def code_name(code: int) -> str:
    """The name of a PlannerStatus code (``SUCCESS``, ``NO_PATH``...), or the number."""
    return conv.STATUS_NAMES.get(code, str(code))


def run_node(make_node, refusal: str, refused_code: int) -> int:
    """Spin one node until Ctrl-C or shutdown: the body of every executable's ``main``.

    ``rclpy.init`` must have been called.  A node that cannot be made (bad
    parameters, a bad scenario file) is reported in one line starting with
    ``refusal``, without a traceback, and gives ``refused_code``.
    """
    try:
        node = make_node()
    except Exception as exc:
        print(f"{refusal}{exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return refused_code
    try:
        # One thread: rclpy's multi-threaded executor lost goal_pose messages under the soak's goal
        # spam (997 of 1,000 received); inputs are read fast enough (the largest terrain layer
        # accepted, 100,000 regions, in about a second) for parameters to stay answerable.
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # A SIGINT between making the node and spinning shuts the context down before spin can make
        # its executor (RCLError: context not valid): that is a clean stop, anything else is not.
        if rclpy.ok(context=node.context):
            raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(args=None) -> int:
    """``ros2 run terrain_planner planner_node [--ros-args ...]``."""
    rclpy.init(args=args)
    return run_node(PlannerNode, "terrain_planner: cannot start: ", 1)


if __name__ == "__main__":
    sys.exit(main())
