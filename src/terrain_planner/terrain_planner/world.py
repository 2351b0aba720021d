"""The world the car drives in: bounds, obstacles and terrain.

Obstacles come as polygons (tested exactly with shapely) and/or an occupancy
grid in the ROS convention (0 free .. 100 occupied, -1 unknown).  Impassable
cost-grid cells count as obstacles too.  The robot is a point, as in the paper:
inflate obstacles by the robot's size before planning (``inflation_radius``
does it for you).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage

from .errors import InvalidInput, fmt, fmt_tuple, truncate
from .grids import ClearMap, CoarseMask, GridGeometry, Raster
from .kernels.geometry import pack_rasters, sampled_segments_blocked
from .terrain import CostGrid, TerrainLayerData, TerrainModel, layer_terrain


@dataclass(frozen=True)
class OccupancyGrid:
    """An occupancy layer read by attribute from a map, as plain data.

    Parameters
    ----------
    data : numpy.ndarray
        (height, width) int values in -1..100 (-1 unknown), row 0 at the origin.
    geometry : GridGeometry
        Placement in the world (the origin must not be rotated).
    """

    data: np.ndarray
    geometry: GridGeometry


#: Largest coordinate magnitude of a world's bounds [m]: 1000 km, far beyond any map a car plans
#: on, and small enough that float64 still resolves 1e-9 m there (its spacing at 1e6 is 1.2e-10).
MAX_COORDINATE = 1e6


def check_bounds(bounds, what: str = "bounds") -> tuple[float, float, float, float]:
    """Checked (xmin, ymin, xmax, ymax) [m]: finite, within +-MAX_COORDINATE, xmax > xmin, ymax > ymin.

    Raises
    ------
    InvalidInput
        Naming ``what`` (e.g. ``"map"``) and the bad values.
    """
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be [xmin, ymin, xmax, ymax] in m, got {truncate(repr(bounds), 200)}") from None
    values = (xmin, ymin, xmax, ymax)
    if not all(math.isfinite(v) for v in values):
        raise InvalidInput(f"{what} must be finite, got {fmt_tuple(values)}")
    if max(abs(v) for v in values) > MAX_COORDINATE:
        raise InvalidInput(f"{what} {fmt_tuple(values)} reach beyond +-{MAX_COORDINATE:.0e} m; place the map's "
                           "origin near the robot (a local frame)")
    if xmax <= xmin or ymax <= ymin:
        raise InvalidInput(f"{what} must have xmax > xmin and ymax > ymin, got {fmt_tuple(values)}")
    return xmin, ymin, xmax, ymax


#: Most cells one inflation strip spans before the build checks its budget and cancel again:
#: about 10 ms of distance transform on this class of machine.
_INFLATION_STRIP_CELLS = 250_000


def inflate(blocked: np.ndarray, resolution: float, radius: float, check=None) -> np.ndarray:
    """Grow blocked cells by ``radius`` [m]: a cell is blocked when a blocked cell's centre lies within
    ``radius`` of its centre.

    A Euclidean distance transform, O(cells) whatever the radius (a dilation with a disk costs
    cells x disk area: 10 s for 4 m on a 30 m map at 5 cm), run in strips of rows padded by the
    radius so that each strip is exact and ``check()`` runs between strips.  The squared distance
    is compared as the disk test did, ``(dx^2 + dy^2) res^2 <= radius^2`` on whole cells, so the
    result equals the disk dilation cell for cell.

    Parameters
    ----------
    blocked : numpy.ndarray
        (H, W) bool.
    resolution : float
        Cell size [m].
    radius : float
        [m], > 0.
    check : callable, optional
        Raises to stop (a planning budget's ``check``).
    """
    height, width = blocked.shape
    reach = int(math.ceil(radius / resolution))  # no blocked cell further than this many rows counts
    # Strips at least two radii tall keep the padding's extra work within 2x; with the 10 m cap on the
    # radius (parameters), a strip of a 200 m map at 5 cm is at most 1,600 x 4,000 cells.
    rows = max(1, 2 * reach, _INFLATION_STRIP_CELLS // max(width, 1))
    out = np.zeros_like(blocked, dtype=bool)
    limit = radius * radius
    for top in range(0, height, rows):
        if check is not None:
            check()
        bottom = min(height, top + rows)
        lo, hi = max(0, top - reach), min(height, bottom + reach)
        strip = blocked[lo:hi]
        if not strip.any():
            continue
        distance = ndimage.distance_transform_edt(~strip)[top - lo:bottom - lo]
        squared = np.rint(distance * distance)  # whole cells: sqrt then square is exact to rounding
        out[top:bottom] = squared * resolution ** 2 <= limit
    return out


#: Largest inflation radius [m]: far beyond a car's half-width plus margin, and it bounds the
#: distance transform's strips (two radii tall) and so the work between two budget checks.
MAX_INFLATION_RADIUS = 10.0


def check_map_options(occupied_threshold, inflation_radius) -> tuple[int, float]:
    """Checked ``occupied_threshold`` (1..100) and ``inflation_radius`` (0..MAX_INFLATION_RADIUS [m]).

    Raises
    ------
    InvalidInput
        Naming the bad value.
    """
    try:
        threshold, radius = int(occupied_threshold), float(inflation_radius)
    except (TypeError, ValueError):
        raise InvalidInput(f"occupied_threshold and inflation_radius must be numbers, got "
                           f"{occupied_threshold!r} and {inflation_radius!r}") from None
    if threshold != occupied_threshold or not 1 <= threshold <= 100:
        raise InvalidInput(f"occupied_threshold must be an integer in 1..100, got {occupied_threshold!r}")
    if not (math.isfinite(radius) and 0 <= radius <= MAX_INFLATION_RADIUS):
        raise InvalidInput(f"inflation_radius must be a finite number in 0..{MAX_INFLATION_RADIUS:g} m, got "
                           f"{truncate(repr(inflation_radius), 40)}")
    return threshold, radius


def min_terrain_cell(bounds, occupancy: OccupancyGrid | None) -> float:
    """The finest terrain raster cell a world keeps [m]: half the occupancy map's cell, or 1/20,000
    of the world's longest side without a map (0.5 mm for 10 m); finer grids are max-pooled to it."""
    if occupancy is not None:
        return occupancy.geometry.resolution / 2
    return max(bounds[2] - bounds[0], bounds[3] - bounds[1]) / 20_000


def check_inflation(radius: float, bounds) -> None:
    """Refuse an inflation radius [m] larger than the longest side of the world's ``bounds`` [m]: one
    obstacle would cover most of the map, and building it would only cost time.

    Raises
    ------
    InvalidInput
    """
    longest = max(bounds[2] - bounds[0], bounds[3] - bounds[1])
    if radius > longest:
        raise InvalidInput(f"inflation_radius {fmt(radius)} m is larger than the map's longest side "
                           f"({fmt(longest)} m); use at most that (a robot's half-width plus a margin)")


class World:
    """Obstacles and terrain, with vectorised collision queries.

    Parameters
    ----------
    bounds : sequence of float or None
        (xmin, ymin, xmax, ymax) [m]; everything outside is forbidden.  When
        None, the occupancy grid's extent (required then).
    obstacles : sequence of shapely.geometry.Polygon
        Forbidden regions [m].
    occupancy : OccupancyGrid or None
        Occupancy layer.
    occupied_threshold : int
        Cells with a value >= this (1..100) are obstacles.
    allow_unknown : bool
        Whether unknown (-1) cells may be driven through, as Nav2's
        ``allow_unknown``.
    terrain : TerrainModel or None
        Terrain costs; uniform cost 1 when None.
    inflation_radius : float
        Obstacles grow by this much [m] (robot half-width plus margin); at
        most the world's longest side.
    check : callable, optional
        Called between the build's stages, raises to stop it (a planning
        budget's ``check``: the build honours the budget and a cancel).
    """

    def __init__(self, bounds=None, obstacles=(), occupancy: OccupancyGrid | None = None,
                 occupied_threshold: int = 65, allow_unknown: bool = True,
                 terrain: TerrainModel | None = None, inflation_radius: float = 0.0, check=None) -> None:
        if bounds is None:
            if occupancy is None:
                raise InvalidInput("a world needs bounds or an occupancy grid")
            bounds = occupancy.geometry.bounds
        self.bounds = check_bounds(bounds)
        occupied_threshold, inflation_radius = check_map_options(occupied_threshold, inflation_radius)
        check_inflation(inflation_radius, self.bounds)
        check = check if check is not None else (lambda: None)
        terrain = terrain if terrain is not None else TerrainModel()
        # Collision checks sample rasters at 0.9 of their finest cell: a terrain grid much finer than
        # the map (a 1e-5 m mask) would make every plan sample that finely.  Finer than half the map's
        # cell (or 1/20,000 of the world without a map), it is max-pooled: conservative, never cheaper.
        self.terrain = terrain.coarsened(min_terrain_cell(self.bounds, occupancy), check)
        self.obstacles = tuple(obstacles)
        self.occupied_threshold = int(occupied_threshold)
        self.allow_unknown = bool(allow_unknown)
        self.inflation_radius = float(inflation_radius)
        self.occupancy = occupancy
        union = shapely.union_all(self.obstacles) if self.obstacles else None
        check()
        if union is not None and inflation_radius > 0:
            union = union.buffer(inflation_radius)
            check()
        if union is not None:
            shapely.prepare(union)
        self._union = union
        self._occupied: Raster | None = None
        if occupancy is not None:
            data = np.asarray(occupancy.data)
            g = occupancy.geometry
            g.check_shape(data, "occupancy data")
            blocked = data >= occupied_threshold
            if not allow_unknown:
                blocked |= data < 0
            check()
            if inflation_radius > 0 and blocked.any():
                blocked = inflate(blocked, g.resolution, inflation_radius, check)
            # Beyond the grid's edge is unknown space.
            self._occupied = Raster(blocked, g, outside=not allow_unknown)
        self._rasters = [r for r in (self._occupied, *self.terrain.impassable_rasters) if r is not None]
        self._clear_maps: dict[tuple, ClearMap] = {}
        #: Structures derived from this world by other modules (a footprint's obstacle index), kept
        #: with it so that they live exactly as long as the world does.
        self.derived: dict = {}

    @property
    def obstacle_union(self):
        """Every obstacle polygon, inflated, as one prepared shapely geometry (None without any)."""
        return self._union

    @property
    def rasters(self) -> tuple[Raster, ...]:
        """The boolean raster layers that forbid travel: occupancy (inflated) and impassable terrain."""
        return tuple(self._rasters)

    @property
    def finest_resolution(self) -> float:
        """Smallest cell size of any raster layer [m], or inf without rasters."""
        return min((r.geometry.resolution for r in self._rasters), default=math.inf)

    def clear_map(self, reach: float, cells_per_reach: int = 8, margin: float = 0.0) -> ClearMap:
        """Where no obstacle and no edge of the world lies within ``reach + margin`` [m].

        The search skips the swept-arc collision check of states in a clear
        cell: every action from there ends within ``reach`` (its length).
        Cells are ``reach / cells_per_reach`` (at most about a million of
        them); the connection checker asks for one cell per reach of a 5 cm
        piece, which builds in a millisecond.  ``margin`` widens the clearance
        without changing the cells: a footprint reaches its circumradius
        beyond the pose [m].  Built once per (reach, cells, margin) and kept.
        """
        key = (round(float(reach), 9), int(cells_per_reach), round(float(margin), 9))
        if key not in self._clear_maps:
            mask = CoarseMask.for_reach(self.bounds, reach, divisions=cells_per_reach)
            for raster in self._rasters:
                mask.mark_raster(raster.values, raster.geometry, raster.outside)
            mask.mark_geometry(self._union)
            self._clear_maps[key] = mask.clear_within(reach + margin)
        return self._clear_maps[key]

    def clear_caches(self) -> None:
        """Forget the clearance maps and derived structures (as a new world would have none): for
        timing a build from scratch."""
        self._clear_maps.clear()
        self.derived.clear()

    def inside_bounds(self, xs, ys) -> np.ndarray:
        """Whether points lie inside the world's bounds."""
        xmin, ymin, xmax, ymax = self.bounds
        xs = np.asarray(xs)
        ys = np.asarray(ys)
        return (xs >= xmin) & (xs <= xmax) & (ys >= ymin) & (ys <= ymax)

    def blocked_points(self, xs, ys) -> np.ndarray:
        """Whether each point is outside the bounds or inside an obstacle."""
        xs = np.asarray(xs, dtype=float)
        ys = np.asarray(ys, dtype=float)
        blocked = ~self.inside_bounds(xs, ys)
        if self._union is not None:
            blocked |= shapely.intersects_xy(self._union, xs, ys)
        for raster in self._rasters:
            blocked |= raster.at(xs, ys)
        return blocked

    def blocked_segments(self, x0, y0, x1, y1) -> np.ndarray:
        """Whether each straight segment leaves the bounds or touches an obstacle.

        Polygons are tested exactly; raster layers at points half a cell apart.

        Parameters
        ----------
        x0, y0, x1, y1 : numpy.ndarray
            (m,) end points [m].

        Returns
        -------
        numpy.ndarray
            (m,) bool.
        """
        x0, y0, x1, y1 = (np.asarray(v, dtype=float) for v in (x0, y0, x1, y1))
        blocked = ~(self.inside_bounds(x0, y0) & self.inside_bounds(x1, y1))
        if self._rasters:
            length = float(np.hypot(x1 - x0, y1 - y0).max(initial=0.0))
            n = max(1, math.ceil(2 * length / self.finest_resolution))
            frac = np.linspace(0.0, 1.0, n + 1)
            # Compiled: the samples x0 + frac (x1 - x0) looked up in every raster, without the
            # (m, n + 1) arrays of them.
            rasters = pack_rasters(self)
            sampled_segments_blocked(np.ascontiguousarray(x0), np.ascontiguousarray(y0), np.ascontiguousarray(x1),
                                     np.ascontiguousarray(y1), frac, blocked, rasters.padded, rasters.geometry)
        if self._union is not None:
            lines = shapely.linestrings(np.stack([np.stack([x0, y0], -1), np.stack([x1, y1], -1)], axis=1))
            blocked |= shapely.intersects(self._union, lines)
        return blocked

    def blocked_polylines(self, points: np.ndarray) -> np.ndarray:
        """Whether each polyline leaves the bounds or touches an obstacle.

        Parameters
        ----------
        points : numpy.ndarray
            (m, n, 2) vertices [m], consecutive ones no further apart than the
            finest raster cell.

        Returns
        -------
        numpy.ndarray
            (m,) bool.
        """
        blocked = ~self.inside_bounds(points[..., 0], points[..., 1]).all(axis=-1)
        for raster in self._rasters:
            blocked |= raster.any_on_polylines(points)
        if self._union is not None:
            lines = shapely.linestrings(points)
            blocked |= shapely.intersects(self._union, lines)
        return blocked


def world_from_inputs(occupancy: OccupancyGrid, layer: TerrainLayerData | None = None, mask: CostGrid | None = None,
                      occupied_threshold: int = 65, allow_unknown: bool = True, inflation_radius: float = 0.0,
                      check=None) -> World:
    """The world of a map, an optional terrain layer and an optional mask's cost grid, as the node and
    a scenario with a map build it: bounds the map's, terrain by :func:`.terrain.layer_terrain`,
    within ``check`` (a planning budget's).

    Raises
    ------
    InvalidInput
        Bad map options, an inflation larger than the map, terrain costs beyond the ratio.
    """
    return World(None, (), occupancy, occupied_threshold=occupied_threshold, allow_unknown=allow_unknown,
                 terrain=layer_terrain(layer, mask), inflation_radius=inflation_radius, check=check)


def path_cost(world: World, path, spacing: float = 0.05) -> float:
    """Integral of the normalised terrain cost along a path [m].

    The path is the polyline through its points; each segment is cut into
    pieces at most ``spacing`` long and each piece costs its length times the
    terrain cost at its midpoint (the search's rule for its actions).  With
    uniform terrain this is the polyline's length.

    Parameters
    ----------
    world : World
    path : array_like
        (M, 2) or (M, 3) points (x [m], y [m][, theta [rad]]), M >= 1.
    spacing : float
        Longest piece [m], > 0.

    Returns
    -------
    float
        [normalised m]; +inf when the path crosses impassable terrain.
    """
    xy = np.asarray(path, dtype=float)[:, :2]
    if len(xy) < 2:
        return 0.0
    seg = np.diff(xy, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    if world.terrain.is_uniform:
        return float(lengths.sum()) * world.terrain.default_cost
    pieces = np.maximum(1, np.ceil(lengths / spacing).astype(np.int64))
    owner = np.repeat(np.arange(len(seg)), pieces)
    first = np.cumsum(pieces) - pieces
    frac = (np.arange(len(owner)) - first[owner] + 0.5) / pieces[owner]
    mid = xy[owner] + seg[owner] * frac[:, None]
    t = world.terrain.cost_at(mid[:, 0], mid[:, 1])
    return float((t * (lengths / pieces)[owner]).sum())
