"""Messages <-> the planning core's plain data: the ROS side of the node.

Every message the node receives is checked here before the core sees it, and
every error becomes a ``PlannerStatus`` here, in :func:`status_from_error`:
the exception's ``status`` attribute names the ``PlannerStatus`` constant.
This is the only place that maps exceptions to status codes.

Conventions
-----------
* Grids (``nav_msgs/OccupancyGrid``, the cost grid of a ``TerrainLayer``)
  are read with numpy straight from the message's buffer, never cell by cell.
  Their origin must be finite, a unit quaternion, and not rotated (yaw, roll
  and pitch 0): the core works on axis-aligned grids, so a rotated origin is
  refused with ``INVALID_INPUT`` rather than planned wrongly.
* Grids larger than ``max_cells`` cells are refused before any data is read,
  so a corrupt width or height cannot make the node allocate gigabytes.
* Terrain costs (region costs, grid cells, ``default_cost``) must be finite
  and > 0, as ``TerrainLayer.msg`` documents; NaN, +-inf and values <= 0 are
  ``INVALID_INPUT``.  Impassable ground belongs in the occupancy map (or in a
  terrain mask, whose 100 % speed limit / cost 100 becomes +inf).
* Poses must be finite, with a unit quaternion (within 1e-3), in the map's
  frame or an empty frame (read as the map's); no TF lookup is done.
"""

from __future__ import annotations

import array
import dataclasses
import math

import numpy as np
import shapely
from geometry_msgs.msg import Point, Point32, Polygon, Pose, PoseStamped, Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid as OccupancyGridMsg, Path
from rclpy.serialization import deserialize_message
from std_msgs.msg import ColorRGBA, Header
from terrain_planner_msgs.msg import PlannerStatus, TerrainLayer, TerrainRegion as TerrainRegionMsg
from visualization_msgs.msg import Marker, MarkerArray

from ..errors import InvalidInput, PlannerError, fmt, truncate
from ..grids import GridGeometry
from ..maps import MASK_KINDS
from ..result import Report, report_of_error, report_of_plan, report_of_route
from ..terrain import CostGrid, TerrainLayerData, TerrainRegion, make_polygon
from ..world import OccupancyGrid, check_bounds
from ..parameters import DEFAULT_MAX_CELLS  # the largest grid accepted by default [cells]

#: Allowed deviation of a quaternion's norm from 1.
QUATERNION_NORM_TOLERANCE = 1e-3
#: Largest rotation of a grid origin still read as unrotated [rad].
ORIGIN_ROTATION_TOLERANCE = 1e-6
#: Terrain-mask interpretations (the ``terrain_mask_kind`` parameter), from :mod:`.maps`.
MASK_KINDS = tuple(MASK_KINDS)

#: Finest grid cell accepted [m]: 1 mm, finer than any robot's map; the planner's collision checks
#: sample rasters at 0.9 of their finest cell, so a 1e-5 m mask once cost seconds and gigabytes.
MIN_RESOLUTION = 1e-3
#: Most polygons a terrain layer may hold, and most vertices over all of them: reading them is
#: linear, and these bound it to about two seconds on the executor (deserialising included).
MAX_TERRAIN_REGIONS = 100_000
MAX_TERRAIN_VERTICES = 300_000
#: Largest serialised terrain layer read [bytes]: checked before rclpy deserialises it, which costs
#: about 4 s per million vertices on the executor thread (300,000 vertices take about 4 MB).
MAX_TERRAIN_BYTES = 8_000_000

_UINT32_MAX = 2 ** 32 - 1


class NoMap(PlannerError):
    """A goal arrived before any valid occupancy map (node-side condition)."""

    status = "NO_MAP"


# --------------------------------------------------------------------------- poses


def yaw_from_quaternion(q, what: str) -> float:
    """Heading of a quaternion about z [rad], after checking it.

    Parameters
    ----------
    q : geometry_msgs.msg.Quaternion
    what : str
        Name used in error messages, e.g. ``"goal_pose orientation"``.

    Raises
    ------
    InvalidInput
        NaN or infinite components, or a norm further than 1e-3 from 1.
    """
    comps = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(c) for c in comps):
        raise InvalidInput(f"{what}: quaternion contains NaN or infinite values {comps}")
    norm = math.sqrt(sum(c * c for c in comps))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise InvalidInput(f"{what}: quaternion is not unit length (norm {norm:.6g}); "
                           f"expected 1 within {QUATERNION_NORM_TOLERANCE}")
    x, y, z, w = (c / norm for c in comps)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Unit quaternion of a rotation by ``yaw`` [rad] about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def check_frame(frame_id: str, map_frame: str | None, what: str) -> None:
    """Refuse data in a frame other than the map's.

    An empty ``frame_id`` is read as the map's frame; with ``map_frame`` None
    (no map yet) nothing is checked.

    Raises
    ------
    InvalidInput
    """
    if map_frame is not None and frame_id and frame_id != map_frame:
        raise InvalidInput(f"{what} is in frame {frame_id!r} but the map is in {map_frame!r}; "
                           "map layers must be in the map's frame")


def pose_from_msg(pose: Pose, what: str) -> tuple[float, float, float]:
    """A checked planar pose (x [m], y [m], yaw [rad]) from a ``geometry_msgs/Pose``, in the frame of
    the enclosing message (the node's :mod:`.transforms` brings it into the map's).

    Parameters
    ----------
    pose : geometry_msgs.msg.Pose
    what : str
        Topic name for messages, e.g. ``"goal_pose"``.

    Raises
    ------
    InvalidInput
        NaN or infinite coordinates, a non-unit quaternion.
    """
    p = pose.position
    if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
        raise InvalidInput(f"{what}: position contains NaN or infinite values ({p.x}, {p.y}, {p.z})")
    yaw = yaw_from_quaternion(pose.orientation, f"{what} orientation")
    return (float(p.x), float(p.y), yaw)


def pose_stamped(x: float, y: float, yaw: float, frame_id: str, stamp=None) -> PoseStamped:
    """A ``PoseStamped`` at (x [m], y [m]) with heading ``yaw`` [rad]."""
    msg = PoseStamped()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.pose.position.x = float(x)
    msg.pose.position.y = float(y)
    msg.pose.orientation = quaternion_from_yaw(float(yaw))
    return msg


# --------------------------------------------------------------------------- grids


def grid_geometry_from_info(info: MapMetaData, what: str, max_cells: int = DEFAULT_MAX_CELLS) -> GridGeometry:
    """Check a ``nav_msgs/MapMetaData`` and turn it into a core ``GridGeometry``.

    Raises
    ------
    InvalidInput
        Zero size, more than ``max_cells`` cells, a resolution that is not a
        finite number > 0 [m/cell], a non-finite origin, a non-unit or rotated
        origin quaternion.
    """
    width, height = int(info.width), int(info.height)
    if width <= 0 or height <= 0:
        raise InvalidInput(f"{what}: width and height must be > 0 cells, got {width} x {height}")
    if width * height > max_cells:
        raise InvalidInput(f"{what}: {width} x {height} = {width * height} cells is more than the "
                           f"{max_cells} accepted (parameter max_map_cells)")
    res = float(info.resolution)
    if not (math.isfinite(res) and res >= MIN_RESOLUTION):
        raise InvalidInput(f"{what}: resolution must be a finite number >= {MIN_RESOLUTION} m/cell, got {fmt(res, 6)}"
                           " (finer cells would make every collision check sample that finely)")
    # The field is float32: map_server's 0.05 arrives as 0.0500000007.  The shortest decimal that
    # float32 holds is what the sender meant, and keeps cell edges where the map file puts them.
    res = float(np.format_float_positional(np.float32(res), unique=True, trim="-"))
    o = info.origin.position
    if not all(math.isfinite(v) for v in (o.x, o.y, o.z)):
        raise InvalidInput(f"{what}: origin contains NaN or infinite values ({o.x}, {o.y}, {o.z})")
    q = info.origin.orientation
    yaw_from_quaternion(q, f"{what} origin orientation")  # finite and unit
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    # Rotation angle of the (normalised) quaternion, whatever its axis.
    angle = 2.0 * math.atan2(math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z) / norm, abs(q.w) / norm)
    if angle > ORIGIN_ROTATION_TOLERANCE:
        raise InvalidInput(f"{what}: the origin is rotated by {angle:.6g} rad; rotated grids are not "
                           "supported (publish the grid axis-aligned with its frame)")
    geometry = GridGeometry(width, height, res, (float(o.x), float(o.y)))
    check_bounds(geometry.bounds, f"{what}: bounds")  # refused now, not at every plan after
    return geometry


def _buffer_array(values, dtype) -> np.ndarray:
    """A numpy view of a message's array.array field (a copy for other sequences)."""
    if isinstance(values, array.array):
        return np.frombuffer(values, dtype=dtype) if len(values) else np.zeros(0, dtype=dtype)
    return np.asarray(values, dtype=dtype)


def occupancy_from_msg(msg: OccupancyGridMsg, max_cells: int = DEFAULT_MAX_CELLS,
                       what: str = "map") -> OccupancyGrid:
    """Check a ``nav_msgs/OccupancyGrid`` and turn it into the core's ``OccupancyGrid``.

    Parameters
    ----------
    msg : nav_msgs.msg.OccupancyGrid
    max_cells : int
        Largest accepted width x height [cells].
    what : str
        Topic name for messages.

    Returns
    -------
    world.OccupancyGrid
        (height, width) int8 values -1..100, row 0 at the origin (a copy, not
        a view of the message).

    Raises
    ------
    InvalidInput
        See :func:`grid_geometry_from_info`; also data length != width x
        height and values outside -1..100.
    """
    geometry = grid_geometry_from_info(msg.info, what, max_cells)
    data = _buffer_array(msg.data, np.int8)
    expected = geometry.width * geometry.height
    if data.size != expected:
        raise InvalidInput(f"{what}: data has {data.size} values but width x height = "
                           f"{geometry.width} x {geometry.height} = {expected}")
    bad = (data < -1) | (data > 100)
    if bad.any():
        raise InvalidInput(f"{what}: {int(bad.sum())} cells hold values outside -1..100 "
                           f"(e.g. {int(data[bad][0])})")
    return OccupancyGrid(data=data.reshape(geometry.height, geometry.width).copy(), geometry=geometry)


def occupancy_to_msg(grid: OccupancyGrid, frame_id: str, stamp=None) -> OccupancyGridMsg:
    """A ``nav_msgs/OccupancyGrid`` holding a core ``OccupancyGrid`` (unrotated origin)."""
    msg = OccupancyGridMsg()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
        msg.info.map_load_time = stamp
    msg.info = _info(grid.geometry, msg.info)
    values = array.array("b")
    values.frombytes(np.ascontiguousarray(grid.data, dtype=np.int8).tobytes())
    msg.data = values
    return msg


def _info(g: GridGeometry, info: MapMetaData | None = None) -> MapMetaData:
    info = info if info is not None else MapMetaData()
    info.resolution = float(g.resolution)
    info.width = int(g.width)
    info.height = int(g.height)
    info.origin.position.x = float(g.origin[0])
    info.origin.position.y = float(g.origin[1])
    info.origin.orientation.w = 1.0
    return info


# --------------------------------------------------------------------------- terrain


def _check_cost(value: float, what: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise InvalidInput(f"{what}: cost must be finite and > 0, got {value}")
    return value


def terrain_from_bytes(data: bytes, max_cells: int = DEFAULT_MAX_CELLS) -> TerrainLayer:
    """A ``TerrainLayer`` from its serialised bytes (a raw subscription's), refused by size first: at
    most MAX_TERRAIN_BYTES for its polygons and the rest, plus 4 bytes a cell of a ``max_cells`` cost
    grid (a float32 array deserialises in a copy; polygons cost about 4 s per million vertices).

    Raises
    ------
    InvalidInput
        A larger message.
    """
    limit = MAX_TERRAIN_BYTES + 4 * int(max_cells)
    if len(data) > limit:
        raise InvalidInput(f"terrain layer of {len(data)} bytes is larger than the {limit} accepted (polygons of "
                           f"at most {MAX_TERRAIN_VERTICES} vertices and a cost grid of at most {max_cells} cells)")
    return deserialize_message(data, TerrainLayer)


def make_polygons(point_arrays: list, whats: list) -> list:
    """:func:`..terrain.make_polygon` for many polygons at once: the same checks and messages, in a
    few vectorised shapely calls (50,000 triangles in tens of ms rather than seconds, on the executor
    thread)."""
    if not point_arrays:
        return []
    arrays = []
    for points in point_arrays:
        if len(points) >= 2 and np.array_equal(points[0], points[-1]):
            points = points[:-1]  # a closed ring repeats its first vertex
        arrays.append(points)
    counts = np.array([len(a) for a in arrays])
    coords = np.concatenate(arrays) if counts.sum() else np.zeros((0, 2))
    if (counts < 3).any() or not np.isfinite(coords).all():
        bad = next(n for n, a in enumerate(arrays) if len(a) < 3 or not np.isfinite(a).all())
        make_polygon(point_arrays[bad], whats[bad])  # raises the one-polygon message
    rings = shapely.linearrings(coords, indices=np.repeat(np.arange(len(arrays)), counts))
    polygons = shapely.polygons(rings)
    good = (shapely.area(shapely.convex_hull(polygons)) > 0) & shapely.is_valid(polygons)
    if not good.all():
        bad = int(np.flatnonzero(~good)[0])
        make_polygon(point_arrays[bad], whats[bad])  # raises the one-polygon message
    return list(polygons)


def terrain_from_msg(msg: TerrainLayer, max_cells: int = DEFAULT_MAX_CELLS) -> TerrainLayerData:
    """Check a ``TerrainLayer`` and turn it into core terrain data.

    Raises
    ------
    InvalidInput
        A default or region cost that is not finite and > 0; a polygon with
        fewer than 3 points, non-finite points, zero area or a
        self-intersecting outline; a cost grid whose geometry is bad (see
        :func:`grid_geometry_from_info`), whose size is not width x height or
        whose values are not finite and > 0.
    """
    default_cost = _check_cost(msg.default_cost, "terrain default_cost")
    if len(msg.regions) > MAX_TERRAIN_REGIONS:
        raise InvalidInput(f"terrain layer has {len(msg.regions)} regions; at most {MAX_TERRAIN_REGIONS} are "
                           "accepted (merge small polygons, or send a cost grid)")
    whats = [f"terrain region {n} ({truncate(region.label, 60) or 'unlabelled'})" for n, region in enumerate(msg.regions)]
    costs = [_check_cost(region.cost, what) for region, what in zip(msg.regions, whats)]
    vertices = sum(len(region.polygon.points) for region in msg.regions)
    if vertices > MAX_TERRAIN_VERTICES:
        raise InvalidInput(f"terrain layer has {vertices} polygon vertices; at most {MAX_TERRAIN_VERTICES} are "
                           "accepted (simplify the polygons, or send a cost grid)")
    points = [np.array([(p.x, p.y) for p in region.polygon.points], dtype=float).reshape(-1, 2)
              for region in msg.regions]
    regions = [TerrainRegion(polygon, cost, region.label) for polygon, cost, region in
               zip(make_polygons(points, whats), costs, msg.regions)]
    cost_grid = None
    costs = _buffer_array(msg.costs, np.float32)
    if costs.size:
        geometry = grid_geometry_from_info(msg.info, "terrain cost grid", max_cells)
        expected = geometry.width * geometry.height
        if costs.size != expected:
            raise InvalidInput(f"terrain cost grid has {costs.size} values but info.width x info.height = "
                               f"{geometry.width} x {geometry.height} = {expected}")
        bad = ~(np.isfinite(costs) & (costs > 0))
        if bad.any():
            raise InvalidInput(f"terrain cost grid: {int(bad.sum())} cells are not finite and > 0 "
                               f"(e.g. {float(costs[bad][0])})")
        cost_grid = CostGrid(costs.astype(np.float64).reshape(geometry.height, geometry.width), geometry)
    return TerrainLayerData(tuple(regions), cost_grid, default_cost, msg.header.frame_id)


def terrain_to_msg(regions, default_cost: float = 1.0, cost_grid: CostGrid | None = None,
                   frame_id: str = "map", stamp=None) -> TerrainLayer:
    """A ``TerrainLayer`` from plain data.

    Parameters
    ----------
    regions : iterable of (points, cost, label)
        Polygon vertices [(x [m], y [m]), ...], relative cost, name.
    default_cost : float
    cost_grid : terrain.CostGrid, optional
    frame_id : str
    stamp : builtin_interfaces.msg.Time, optional
    """
    msg = TerrainLayer()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.default_cost = float(default_cost)
    out = []
    for points, cost, label in regions:
        polygon = Polygon(points=[Point32(x=float(x), y=float(y), z=0.0) for x, y in points])
        out.append(TerrainRegionMsg(label=str(label), cost=float(cost), polygon=polygon))
    msg.regions = out
    if cost_grid is not None:
        msg.info = _info(cost_grid.geometry)
        values = array.array("f")
        values.frombytes(np.ascontiguousarray(cost_grid.costs, dtype=np.float32).tobytes())
        msg.costs = values
    return msg


# --------------------------------------------------------------------------- results


def path_to_msg(result, frame_id: str, stamp) -> Path:
    """A ``nav_msgs/Path`` of ``result.path`` (poses sampled along the arcs).

    Parameters
    ----------
    result : result.PlanResult or None
        None gives an empty path (published when a plan failed).
    frame_id : str
        The map frame.
    stamp : builtin_interfaces.msg.Time
    """
    msg = Path(header=_header(frame_id, stamp))
    if result is not None:
        header = msg.header
        poses = []
        for x, y, theta in np.asarray(result.path, dtype=float):
            pose = PoseStamped(header=header)
            pose.pose.position.x = float(x)
            pose.pose.position.y = float(y)
            pose.pose.orientation = quaternion_from_yaw(float(theta))
            poses.append(pose)
        msg.poses = poses
    return msg


def _header(frame_id: str, stamp) -> Header:
    """A header; ``stamp`` None leaves the time zero."""
    return Header(frame_id=frame_id) if stamp is None else Header(frame_id=frame_id, stamp=stamp)


def _points(xy: np.ndarray) -> list:
    out = []
    for x, y in xy:
        p = Point()
        p.x = float(x)
        p.y = float(y)
        out.append(p)
    return out


def _marker(header: Header, ns: str, marker_id: int, kind: int, rgba, scale) -> Marker:
    m = Marker(header=header, ns=ns, id=marker_id, type=kind, action=Marker.ADD)
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = (float(s) for s in scale)
    m.color = ColorRGBA(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]), a=float(rgba[3]))
    return m


def markers_to_msg(result, start, goal, goal_half_width: float, frame_id: str, stamp,
                   max_arcs: int, samples: int = 4) -> MarkerArray:
    """Markers drawn like the paper's figures.

    In order: a DELETEALL marker (clears what an earlier plan drew), the
    explored arcs as one blue LINE_LIST (at most ``max_arcs`` arcs, an even
    subsample of the search tree beyond), the path's lattice states as yellow
    squares (CUBE_LIST), the start as a pink ARROW and the goal region as a
    green CUBE of the goal region's size.

    Parameters
    ----------
    result : result.PlanResult or None
        None draws only the start and goal (a failed plan).
    start, goal : sequence of float or None
        (x [m], y [m], yaw [rad]); None leaves the marker out.
    goal_half_width : float
        Half-width of the goal region [m].
    frame_id : str
    stamp : builtin_interfaces.msg.Time
    max_arcs : int
        Cap on the explored arcs drawn (0 draws none).
    samples : int
        Segments per arc in the LINE_LIST.
    """
    header = _header(frame_id, stamp)
    markers = [Marker(header=header, action=Marker.DELETEALL)]
    if result is not None:
        tree = np.asarray(result.tree)
        if max_arcs > 0 and len(tree):
            if len(tree) > max_arcs:
                keep = np.unique(np.linspace(0, len(tree) - 1, max_arcs).round().astype(np.int64))
                # explored_arcs walks the whole tree; give it only the subsample.
                result = _with_tree(result, tree[keep])
            arcs = result.explored_arcs(samples)  # (G, samples + 1, 2)
            segments = np.stack([arcs[:, :-1], arcs[:, 1:]], axis=2).reshape(-1, 2)
            lines = _marker(header, "explored", 0, Marker.LINE_LIST, (0.1, 0.35, 1.0, 0.7), (0.01, 0.0, 0.0))
            lines.points = _points(segments)
            markers.append(lines)
        size = max(0.02, min(0.1, 0.3 * float(result.step))) if result.step > 0 else 0.05
        squares = _marker(header, "path", 0, Marker.CUBE_LIST, (1.0, 0.9, 0.0, 1.0), (size, size, 0.01))
        squares.points = _points(np.asarray(result.states)[:, :2])
        markers.append(squares)
    if start is not None:
        arrow = _marker(header, "start", 0, Marker.ARROW, (1.0, 0.41, 0.71, 1.0), (0.4, 0.08, 0.08))
        arrow.pose.position.x, arrow.pose.position.y = float(start[0]), float(start[1])
        arrow.pose.orientation = quaternion_from_yaw(float(start[2]))
        markers.append(arrow)
    if goal is not None:
        side = 2.0 * max(goal_half_width, 0.01)
        cube = _marker(header, "goal", 0, Marker.CUBE, (0.0, 0.8, 0.0, 0.5), (side, side, 0.02))
        cube.pose.position.x, cube.pose.position.y = float(goal[0]), float(goal[1])
        markers.append(cube)
    return MarkerArray(markers=markers)


def _with_tree(result, tree):
    return dataclasses.replace(result, tree=tree)


def _count(value) -> int:
    return int(min(max(int(value), 0), _UINT32_MAX))


def status_from_report(report: Report, frame_id: str, stamp) -> PlannerStatus:
    """The ``PlannerStatus`` of a :class:`..result.Report`: field for field (counts clamped to uint32)."""
    figures = report.figures()
    for name in ("explored_states", "generated_states", "resolution", "cusps"):
        figures[name] = _count(figures[name])
    return PlannerStatus(header=_header(frame_id, stamp), code=status_code(report.status),
                         message=truncate(report.message), **figures)


def status_from_result(result, frame_id: str, stamp, message: str = "") -> PlannerStatus:
    """A SUCCESS ``PlannerStatus`` with the statistics of a ``PlanResult``."""
    return status_from_report(report_of_plan(result, message), frame_id, stamp)


#: Code -> name of every PlannerStatus constant, read from the message definition itself.
STATUS_NAMES = {getattr(PlannerStatus, name): name for name in dir(PlannerStatus)
                if name.isupper() and isinstance(getattr(PlannerStatus, name), int)}


def status_from_route(route, settings, frame_id: str, stamp) -> PlannerStatus:
    """A SUCCESS ``PlannerStatus`` of a route (``routes.RouteResult``)."""
    return status_from_report(report_of_route(route, settings.vehicle.velocity, settings.search_heuristic),
                              frame_id, stamp)


def status_code(status) -> int:
    """The ``PlannerStatus`` code of a status name, or of an exception (a core ``PlannerError`` names
    its code in ``status``; anything else is an unexpected failure, reported as INVALID_INPUT)."""
    name = status if isinstance(status, str) else getattr(status, "status", "INVALID_INPUT")
    return int(getattr(PlannerStatus, name, PlannerStatus.INVALID_INPUT))


def status_from_error(exc: BaseException, heuristic: str, frame_id: str, stamp,
                      planning_time: float = 0.0, prefix: str = "") -> PlannerStatus:
    """The ``PlannerStatus`` of a failure (:func:`..result.report_of_error`).

    Parameters
    ----------
    exc : BaseException
        Usually a core ``PlannerError``.
    heuristic : str
        Heuristic of the settings in use.
    frame_id : str
    stamp : builtin_interfaces.msg.Time
    planning_time : float
        Time spent before the failure [s].
    prefix : str
        Put before the exception text, e.g. ``"map rejected: "``.
    """
    return status_from_report(report_of_error(exc, heuristic, planning_time, prefix), frame_id, stamp)
