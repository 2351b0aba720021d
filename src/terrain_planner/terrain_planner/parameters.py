"""The node's parameters as one table: ROS name, where the value goes, type, range, description.

:data:`PARAMETERS` feeds the node's parameter descriptors, the settings the
core plans with (:func:`settings_from_values`), the map options, the values
that reproduce a scenario's settings (:func:`values_from_settings`) and the
README's parameter table (:func:`markdown_table`; a test keeps README equal
to it).  Nothing here imports ROS.

A row's ``target`` says where its value goes: ``vehicle.FIELD`` (a
:class:`.vehicle.VehicleParams` field), ``settings.FIELD`` (a
:class:`.settings.PlannerSettings` field), ``map.FIELD`` (:class:`MapOptions`)
or ``node`` (read by the node itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .errors import InvalidInput
from .footprint import Footprint
from .heuristics import HEURISTICS
from .maps import MASK_KINDS
from .settings import PlannerSettings
from .search import COST_MODELS
from .vehicle import MOTION_MODELS, VehicleParams
from .world import MAX_INFLATION_RADIUS, check_map_options

#: Largest map, cost grid or mask accepted by default [cells].
DEFAULT_MAX_CELLS = 50_000_000
_INT_MAX = 2 ** 31 - 1


@dataclass(frozen=True)
class Param:
    """One node parameter.

    Attributes
    ----------
    name : str
        The ROS parameter name.
    target : str
        ``vehicle.FIELD``, ``settings.FIELD``, ``map.FIELD`` or ``node``.
    default : bool, int, float, str or tuple of str
        Also fixes the parameter's ROS type (a tuple: a string array).
    description : str
        With units.
    limits : tuple or None
        Inclusive (low, high) range of a number.
    choices : tuple or None
        Allowed values of a string.
    """

    name: str
    target: str
    default: object
    description: str
    limits: tuple | None = None
    choices: tuple | None = None

    @property
    def type_name(self) -> str:
        """``bool``, ``int``, ``double``, ``string`` or ``string_array``, as ROS names them."""
        return {bool: "bool", int: "int", float: "double", str: "string", tuple: "string_array"}[type(self.default)]


@dataclass(frozen=True)
class MapOptions:
    """The parameters that shape the core ``World`` built from the maps.

    Attributes
    ----------
    occupied_threshold : int
        Occupancy values >= this are obstacles.
    allow_unknown : bool
    inflation_radius : float
        [m].
    terrain_mask_kind : str
        A key of :data:`.maps.MASK_KINDS`.
    max_map_cells : int
        [cells].
    """

    occupied_threshold: int = 65
    allow_unknown: bool = True
    inflation_radius: float = 0.0
    terrain_mask_kind: str = "speed_percent"
    max_map_cells: int = DEFAULT_MAX_CELLS


_TXT1 = VehicleParams()
_DEFAULTS = PlannerSettings()

#: Every parameter of the node, in the README's order; defaults are the TXT-1's.
PARAMETERS: tuple[Param, ...] = (
    Param("velocity", "vehicle.velocity", _TXT1.velocity, "forward speed v [m/s]", (0.001, 100.0)),
    Param("wheelbase", "vehicle.wheelbase", _TXT1.wheelbase, "axle distance L [m]", (0.001, 100.0)),
    Param("max_steering_angle", "vehicle.max_steer", _TXT1.max_steer,
          "phi_max [rad], in (0, pi/2); rho = L / tan(phi_max)", (0.001, 1.5707)),
    Param("max_steering_rate", "vehicle.max_steering_rate", _TXT1.max_steering_rate,
          "how fast the steering turns [rad/s]; the curvature may change by rate / (v L) per metre (9.09 1/m^2 "
          "for the TXT-1, an estimate: docs/beyond_the_paper.md, \"Continuous curvature\")", (0.001, 1000.0)),
    Param("max_curvature_rate", "vehicle.max_curvature_rate", _TXT1.max_curvature_rate,
          "that bound directly [1/m^2]; 0 = from max_steering_rate", (0.0, 10000.0)),
    Param("footprint", "vehicle.footprint", "[]",
          "the robot's outline in Nav2's format \"[[x, y], ...]\" [m], robot frame (x forward, origin at the rear "
          "axle's centre); \"[]\" = use robot_radius; with both set the footprint is used, as in Nav2. txt1.yaml sets the TXT-1's (an estimate: "
          "docs/beyond_the_paper.md, \"Footprint and reverse gear\")"),
    Param("robot_radius", "vehicle.robot_radius", _TXT1.robot_radius,
          "a round robot's radius [m] when footprint is \"[]\" (checked as the 16-gon round that circle); "
          "0 = a point", (0.0, 100.0)),
    Param("heuristic", "settings.heuristic", _DEFAULTS.heuristic,
          "cost-to-goal heuristic: manhattan, dubins, reeds_shepp (the paper's wavefronts), chebyshev "
          "(admissible), none (Dijkstra)", choices=tuple(HEURISTICS)),
    Param("max_resolution", "settings.max_resolution", _DEFAULTS.max_resolution,
          "highest resolution level i tried (4 i headings)", (1, 64)),
    Param("max_planning_time", "settings.max_planning_time", 2.0,
          "budget of one plan, heuristics included [s] (of each leg of a route)", (0.001, 3600.0)),
    Param("max_iterations", "settings.max_iterations", _DEFAULTS.max_iterations,
          "budget of explored states over all levels [count]", (1, _INT_MAX)),
    Param("max_grid_states", "settings.max_grid_states", _DEFAULTS.max_grid_states,
          "largest (x, y, theta) grid of one level, about 50 bytes a state (so 1.5 GB) [states]; finer levels "
          "are not tried", (1, _INT_MAX)),
    Param("goal_tolerance", "settings.goal_tolerance", _DEFAULTS.goal_tolerance,
          "half-width of the square goal region [m]; 0 = half a cell of each level (the paper's)", (0.0, 100.0)),
    Param("use_goal_heading", "settings.goal_heading", _DEFAULTS.goal_heading,
          "also require the goal pose's heading"),
    Param("goal_heading_tolerance", "settings.goal_heading_tolerance", _DEFAULTS.goal_heading_tolerance,
          "allowed heading error at the goal with use_goal_heading [rad]", (0.0, math.pi)),
    Param("anytime", "settings.anytime", _DEFAULTS.anytime,
          "keep refining to finer levels while time lasts, return the cheapest path"),
    Param("cost_model", "settings.cost_model", _DEFAULTS.cost_model,
          "integral (g = terrain-weighted length, the ranking that is optimal) or paper_eq5 (the paper's eq. 5 "
          "as printed)", choices=tuple(COST_MODELS)),
    Param("analytic_expansion", "settings.analytic_expansion", _DEFAULTS.analytic_expansion,
          "exact Dubins (Reeds-Shepp) shots from the search to the goal point (integral cost model only)"),
    Param("optimize_path", "settings.optimize_path", _DEFAULTS.optimize_path,
          "replace the lattice path by cheaper exact Dubins (Reeds-Shepp) connections"),
    Param("continuous_curvature", "settings.continuous_curvature", _DEFAULTS.continuous_curvature,
          "publish clothoid turns within max_steering_rate; where none is collision-free (or the path "
          "reverses), the exact arcs, said so in the status"),
    Param("refine_grid_states", "settings.refine_grid_states", _DEFAULTS.refine_grid_states,
          "once a level finds a path, also search the next one when its grid has at most this many states "
          "(small maps), keep the cheaper [states]; 0 = off", (0, _INT_MAX)),
    Param("motion_model", "settings.motion_model", _DEFAULTS.motion_model,
          "dubins (forward only, the paper's car) or reeds_shepp (reverse gear too)", choices=tuple(MOTION_MODELS)),
    Param("reverse_penalty", "settings.reverse_penalty", _DEFAULTS.reverse_penalty,
          "factor on the cost of every metre driven in reverse (>= 1; Smac's default 2)", (1.0, 1000.0)),
    Param("change_direction_penalty", "settings.change_direction_penalty", _DEFAULTS.change_direction_penalty,
          "cost added per change between forward and reverse [m]", (0.0, 1000.0)),
    Param("paper_mode", "settings.paper_mode", _DEFAULTS.paper_mode,
          "the paper's method unchanged: every addition above off (a point robot, forward only)"),
    Param("occupied_threshold", "map.occupied_threshold", 65,
          "OccupancyGrid values >= this are obstacles [0..100 scale]", (1, 100)),
    Param("allow_unknown", "map.allow_unknown", True,
          "unknown cells (-1) may be driven through (Nav2's allow_unknown)"),
    Param("inflation_radius", "map.inflation_radius", 0.0,
          "grow obstacles by this much [m]: a safety margin with a footprint, or the robot's size for a point "
          "robot; at most the map's longest side", (0.0, MAX_INFLATION_RADIUS)),
    Param("terrain_mask_kind", "map.terrain_mask_kind", "speed_percent",
          "how terrain_mask values read: Nav2 speed-filter percent (cost = 100 / speed limit) or cost "
          "(1 + v / 10; 100 impassable)", choices=tuple(MASK_KINDS)),
    Param("max_map_cells", "map.max_map_cells", DEFAULT_MAX_CELLS,
          "larger maps, terrain grids and masks are refused (INVALID_INPUT) rather than exhausting memory "
          "[cells]", (1, _INT_MAX)),
    Param("replan_on_start", "node", True, "a new start pose replans the current goal (topic interface)"),
    Param("replan_on_map_update", "node", True,
          "a new map, terrain layer or mask replans the current goal (topic interface)"),
    Param("publish_explored", "node", True, "publish the explored_states markers"),
    Param("max_explored_markers", "node", 5000,
          "most explored arcs drawn in explored_states (an even subsample beyond) [count]", (0, 1_000_000)),
    Param("autostart", "node", True,
          "configure and activate at start, so that `ros2 run` plans at once; false under Nav2's "
          "lifecycle_manager, which drives the transitions"),
    Param("request_policy", "node", "queue",
          "queue: a running plan finishes and the newest request waits for it (Nav2's planner_server); "
          "latest: a newer request cancels the running plan (topic-driven use). Topic goals never replace or "
          "cancel action goals", choices=("queue", "latest")),
    Param("planner_ids", "node", ("GridBased",),
          "the planner_id values action goals may name (an empty one means the first); another is "
          "INVALID_PLANNER (201)"),
    Param("global_frame", "node", "map",
          "the frame plans are made in; a map in another frame is refused"),
    Param("robot_base_frame", "node", "base_link",
          "the robot's frame, looked up in TF for an action goal with use_start false"),
    Param("transform_tolerance", "node", 0.3,
          "longest wait for a transform from TF [s] (read at configure)", (0.0, 60.0)),
    Param("costmap_clear_service", "node", "global_costmap/clear_entirely_global_costmap",
          "name of the service that drops the cached world (Nav2's ClearEntireCostmap, which the stock "
          "behaviour trees call; read at activate); \"\" = none"),
    Param("nav2_actions", "node", "auto",
          "also serve nav2_msgs' ComputePathToPose and ComputePathThroughPoses under the same names: auto "
          "(when nav2_msgs is installed), on (required), off", choices=("auto", "on", "off")),
)

BY_NAME = {p.name: p for p in PARAMETERS}


def _check_table() -> None:
    """Every target names a real field, once."""
    known = {"vehicle": {f.name for f in fields(VehicleParams)}, "settings": {f.name for f in fields(PlannerSettings)},
             "map": {f.name for f in fields(MapOptions)}}
    seen = set()
    for p in PARAMETERS:
        if p.target == "node":
            continue
        group, _, name = p.target.partition(".")
        if name not in known.get(group, ()) or p.target in seen:
            raise AssertionError(f"parameter {p.name}: bad or repeated target {p.target!r}")
        seen.add(p.target)


_check_table()


def _to_core(p: Param, value):
    """A parameter value as the core field wants it (footprint string -> vertices)."""
    if isinstance(p.default, tuple):
        return tuple(str(v) for v in value)
    if p.name == "footprint":
        outline = Footprint.parse_optional(str(value))
        return () if outline is None else outline.vertices
    return type(p.default)(value)


def _to_ros(p: Param, value):
    """A core field's value as the parameter holds it (vertices -> Nav2's footprint string)."""
    if p.name == "footprint":
        return "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in value) + "]"
    return type(p.default)(value)


def check_values(values: dict) -> None:
    """Raise InvalidInput for a value outside its row's choices or range (ROS descriptors check ranges
    too; a parameter file or override reaches the node before them)."""
    for name, value in values.items():
        p = BY_NAME.get(name)
        if p is None:
            continue
        if isinstance(p.default, tuple) and (isinstance(value, str) or not value
                                             or not all(isinstance(v, str) and v for v in value)):
            raise InvalidInput(f"{name} must be a non-empty list of non-empty strings, got {value!r}")
        if p.choices and value not in p.choices:
            raise InvalidInput(f"{name} must be one of {', '.join(p.choices)}, got {value!r}")
        if p.limits is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
            low, high = p.limits
            if not (low <= value <= high):
                raise InvalidInput(f"{name} must be in [{low}, {high}], got {value!r}")


def _group(values: dict, group: str) -> dict:
    return {p.target.split(".", 1)[1]: _to_core(p, values[p.name])
            for p in PARAMETERS if p.target.startswith(group + ".") and p.name in values}


def settings_from_values(values: dict) -> PlannerSettings:
    """The core's ``PlannerSettings`` from parameter values (name -> value; missing ones default).

    Raises
    ------
    InvalidInput
        From ``VehicleParams`` / ``PlannerSettings`` or the table, naming the bad value.
    """
    check_values(values)
    vehicle = _group(values, "vehicle")
    if footprint_overrides_radius(values):
        vehicle["robot_radius"] = 0.0
    vehicle = VehicleParams(**vehicle)
    return PlannerSettings(vehicle=vehicle, **_group(values, "settings"))


def footprint_overrides_radius(values: dict) -> bool:
    """Whether both ``footprint`` and ``robot_radius`` are set, so the footprint is used (Nav2's rule).

    Raises
    ------
    InvalidInput
        The footprint does not parse, naming the problem.
    """
    outline = Footprint.parse_optional(str(values.get("footprint", "[]")))
    return outline is not None and float(values.get("robot_radius", 0.0)) > 0


def map_options_from_values(values: dict) -> MapOptions:
    """The map-handling options from parameter values.

    Raises
    ------
    InvalidInput
    """
    check_values(values)
    options = MapOptions(**_group(values, "map"))
    check_map_options(options.occupied_threshold, options.inflation_radius)
    return options


def values_from_settings(settings: PlannerSettings) -> dict:
    """Parameter values (name -> value) that reproduce a ``PlannerSettings`` (e.g. a scenario's)."""
    out = {}
    for p in PARAMETERS:
        group, _, name = p.target.partition(".")
        source = {"vehicle": settings.vehicle, "settings": settings}.get(group)
        if source is not None:
            out[p.name] = _to_ros(p, getattr(source, name))
    return out


def defaults() -> dict:
    """Every parameter's default value (name -> value)."""
    return {p.name: p.default for p in PARAMETERS}


def markdown_table() -> str:
    """The README's parameter table."""
    def show(value):
        if isinstance(value, bool):
            return str(value).lower()
        if isinstance(value, float):
            return f"{value:.4g}"
        if isinstance(value, str):
            return f'"{value}"' if value.startswith("[") or not value else value
        if isinstance(value, tuple):
            return "[" + ", ".join(f'"{v}"' for v in value) + "]"
        return str(value)
    lines = ["| name | type | default | meaning |", "|---|---|---|---|"]
    for p in PARAMETERS:
        lines.append(f"| `{p.name}` | {p.type_name} | {show(p.default)} | {p.description} |")
    return "\n".join(lines)
