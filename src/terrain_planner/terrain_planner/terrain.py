"""Terrain cost t(q): polygon regions tested exactly, plus an optional cost grid.

Overlaps resolve to the highest cost: a point's cost is the maximum over every
region that covers it (boundary included) and the cost-grid cell under it, and
``default_cost`` only where nothing covers it.  A cost-grid cell of +inf is
impassable and acts as an obstacle.  All costs are divided by the smallest
finite cost present, so the cheapest terrain costs 1 and a path's cost is never
less than its length, which keeps the heuristics' lower bounds.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from .errors import InvalidInput
from .grids import CoarseMask, FlatCostMap, GridGeometry, Raster


def make_polygon(points, what: str) -> Polygon:
    """Build and check a simple polygon from (x [m], y [m]) vertices.

    Raises
    ------
    InvalidInput
        Fewer than three points, non-finite coordinates, zero area or a
        self-intersecting outline.
    """
    try:
        coords = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{what}: vertices must be [x, y] pairs of numbers ({exc})") from None
    if coords.ndim != 2 or coords.shape[1] != 2:
        raise InvalidInput(f"{what}: vertices must be a list of [x, y] pairs, got shape {coords.shape}")
    if len(coords) >= 2 and np.array_equal(coords[0], coords[-1]):
        coords = coords[:-1]  # a closed ring repeats its first vertex
    if len(coords) < 3:
        raise InvalidInput(f"{what}: a polygon needs at least 3 vertices, got {len(coords)}")
    if not np.isfinite(coords).all():
        raise InvalidInput(f"{what}: vertices contain NaN or infinite values")
    polygon = Polygon(coords)
    # The hull, not the polygon: a symmetric bowtie has zero signed area but is self-intersecting.
    if polygon.convex_hull.area <= 0:
        raise InvalidInput(f"{what}: polygon has zero area (collinear or repeated vertices)")
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        raise InvalidInput(f"{what}: polygon is not simple ({reason})")
    return polygon


@dataclass(frozen=True)
class TerrainRegion:
    """A polygon of uniform traversal cost.

    Parameters
    ----------
    polygon : shapely.geometry.Polygon
        The region [m].
    cost : float
        Relative traversal cost, finite and > 0 (1 = plain ground).
    label : str
        Name shown to users.
    """

    polygon: Polygon
    cost: float
    label: str = ""


@dataclass(frozen=True)
class CostGrid:
    """A per-cell terrain cost layer.

    Parameters
    ----------
    costs : numpy.ndarray
        (height, width) relative costs, row 0 at the origin; each > 0 and
        either finite or +inf (impassable).
    geometry : GridGeometry
        Placement in the world.
    """

    costs: np.ndarray
    geometry: GridGeometry


#: Largest ratio between the dearest and the cheapest finite terrain cost.
MAX_COST_RATIO = 1e6


class TerrainModel:
    """Evaluates normalised terrain cost at world points.

    Parameters
    ----------
    regions : sequence of TerrainRegion
    cost_grid : CostGrid or None
    default_cost : float
        Cost where no region or grid cell applies, finite and > 0.
    """

    def __init__(self, regions=(), cost_grid: CostGrid | None = None,
                 default_cost: float = 1.0) -> None:
        if not (isinstance(default_cost, (int, float)) and math.isfinite(default_cost) and default_cost > 0):
            raise InvalidInput(f"default_cost must be a finite number > 0, got {default_cost!r}")
        self.regions = tuple(regions)
        for n, region in enumerate(self.regions):
            if not (math.isfinite(region.cost) and region.cost > 0):
                raise InvalidInput(
                    f"terrain region {n} ({region.label or 'unlabelled'}): cost must be finite and > 0, "
                    f"got {region.cost}")
        self.cost_grid = cost_grid
        finite = [default_cost] + [r.cost for r in self.regions]
        self._grid: Raster | None = None
        self.impassable: Raster | None = None
        if cost_grid is not None:
            costs = np.asarray(cost_grid.costs, dtype=float)
            cost_grid.geometry.check_shape(costs, "cost grid")
            if np.isnan(costs).any() or (costs <= 0).any() or np.isneginf(costs).any():
                raise InvalidInput("cost grid values must be > 0 (or +inf for impassable); found NaN or <= 0")
            finite_cells = costs[np.isfinite(costs)]
            if finite_cells.size:
                finite.append(float(finite_cells.min()))
            # -1 marks "outside the grid", below every real cost.
            self._grid = Raster(costs, cost_grid.geometry, outside=-1.0)
            blocked = np.isinf(costs)
            if blocked.any():
                self.impassable = Raster(blocked, cost_grid.geometry, outside=False)
        #: Raw cost that normalises to 1 (the cheapest terrain present).
        self.min_cost = float(min(finite))
        if cost_grid is not None and finite_cells.size:
            finite.append(float(finite_cells.max()))
        ratio = max(finite) / self.min_cost
        if ratio > MAX_COST_RATIO:
            # Beyond this the integer path costs and the heuristic's buckets stop making sense;
            # ground that much dearer is, for a planner, ground not to drive on.
            raise InvalidInput(
                f"terrain costs span a ratio of {ratio:.3g} (from {self.min_cost:.3g} to {max(finite):.3g}); "
                f"at most {MAX_COST_RATIO:.0e} is supported: mark such ground impassable (+inf) instead")
        self.default_cost = default_cost / self.min_cost
        self._costs = np.array([r.cost for r in self.regions]) / self.min_cost
        self._tree = shapely.STRtree([r.polygon for r in self.regions]) if self.regions else None
        for region in self.regions:
            shapely.prepare(region.polygon)
        self._flat_maps: dict[tuple, FlatCostMap] = {}
        self._near: dict[tuple, list] = {}

    @property
    def is_uniform(self) -> bool:
        """True when every point costs the same (no regions, no grid)."""
        return not self.regions and self.cost_grid is None

    def flat_map(self, bounds, reach: float) -> FlatCostMap:
        """Where the cost is one value everywhere within ``reach`` [m], and that value.

        No region boundary and no change between cost-grid cells lies within
        ``reach`` of such a cell, so every action from there costs its length
        times that value, with no point tests.  Built once per (bounds, reach).
        """
        key = (tuple(bounds), round(float(reach), 9))
        if key not in self._flat_maps:
            mask = CoarseMask.for_reach(bounds, reach)
            for region in self.regions:
                mask.mark_geometry(region.polygon.boundary)  # inside and outside are each one cost
            if self.cost_grid is not None:
                c = np.asarray(self.cost_grid.costs, dtype=float)
                edge = np.ones(c.shape, dtype=bool)  # the grid's rim borders the default cost
                inner = np.zeros(c.shape, dtype=bool)
                inner[1:-1, 1:-1] = True
                edge &= ~inner
                change = np.zeros(c.shape, dtype=bool)
                change[:, 1:] |= c[:, 1:] != c[:, :-1]
                change[:, :-1] |= c[:, 1:] != c[:, :-1]
                change[1:, :] |= c[1:, :] != c[:-1, :]
                change[:-1, :] |= c[1:, :] != c[:-1, :]
                mask.mark_raster(edge | change, self.cost_grid.geometry, outside=False)
            clear = mask.clear_within(reach)
            flags = np.frombuffer(clear.flags, dtype=np.uint8).astype(bool)
            xs = clear.origin[0] + (np.arange(clear.nx) + 0.5) * clear.cell
            ys = clear.origin[1] + (np.arange(clear.ny) + 0.5) * clear.cell
            cost = np.where(flags, self.cost_on_grid(xs, ys).ravel(), np.nan)
            costs = array("d")
            costs.frombytes(np.ascontiguousarray(cost, dtype=np.float64).tobytes())
            self._flat_maps[key] = FlatCostMap(clear.origin, clear.cell, clear.nx, clear.ny, costs)
        return self._flat_maps[key]

    def cost_at(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Normalised cost at world points; +inf where impassable.

        Parameters
        ----------
        xs, ys : numpy.ndarray
            Coordinates [m], any matching shapes.
        """
        xs = np.asarray(xs, dtype=float)
        ys = np.asarray(ys, dtype=float)
        best = np.full(xs.shape, -1.0)
        if self._tree is not None:
            points = shapely.points(xs.ravel(), ys.ravel())
            hit_point, hit_region = self._tree.query(points, predicate="intersects")
            flat = best.reshape(-1)
            np.maximum.at(flat, hit_point, self._costs[hit_region])
        return self._resolve(best, xs, ys)

    def _resolve(self, regions, xs, ys) -> np.ndarray:
        """The terrain rule, in one place: the highest of the regions' cost (``regions``, -1 where none
        covers a point, or None without regions) and the cost-grid cell's, else ``default_cost``."""
        best = regions
        if self._grid is not None:
            on_grid = self._grid.at(xs, ys) / self.min_cost
            best = on_grid if best is None else np.maximum(best, on_grid)
        if best is None:
            return np.full(np.shape(xs), self.default_cost)
        return np.where(best < 0, self.default_cost, best)

    def cost_near(self, xs: np.ndarray, ys: np.ndarray, x: float, y: float, reach: float) -> np.ndarray:
        """:meth:`cost_at` for points all within ``reach`` [m] of (x, y) [m], faster.

        Only the few regions whose box comes within reach are tested, each
        with one vectorised predicate: this is the search's per-state call.
        """
        best = None
        if self._tree is not None:
            # The regions near a square of side `reach` serve every point in it: ask the tree once.
            key = (reach, math.floor(x / reach), math.floor(y / reach))
            near = self._near.get(key)
            if near is None:
                if len(self._near) > 100_000:  # bounded for long-lived worlds planned at fine levels
                    self._near.clear()
                x0, y0 = key[1] * reach, key[2] * reach
                near = self._near[key] = [(self.regions[n].polygon, float(self._costs[n])) for n in
                                          self._tree.query(shapely.box(x0 - reach, y0 - reach, x0 + 2 * reach,
                                                                       y0 + 2 * reach)).tolist()]
            for polygon, cost in near:
                here = np.where(shapely.intersects_xy(polygon, xs, ys), cost, -1.0)
                best = here if best is None else np.maximum(best, here)
        return self._resolve(best, xs, ys)

    def cost_on_grid(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Normalised cost at the nodes of a regular grid.

        Faster than :meth:`cost_at` on large grids: each region is tested only
        on the block of nodes inside its bounding box.

        Parameters
        ----------
        xs : numpy.ndarray
            (nx,) increasing x coordinates [m].
        ys : numpy.ndarray
            (ny,) increasing y coordinates [m].

        Returns
        -------
        numpy.ndarray
            (ny, nx) costs, +inf where impassable.
        """
        best = np.full((len(ys), len(xs)), -1.0)
        for region, cost in zip(self.regions, self._costs):
            x0, y0, x1, y1 = region.polygon.bounds
            c0, c1 = np.searchsorted(xs, x0, side="left"), np.searchsorted(xs, x1, side="right")
            r0, r1 = np.searchsorted(ys, y0, side="left"), np.searchsorted(ys, y1, side="right")
            if c0 >= c1 or r0 >= r1:
                continue
            gx, gy = np.meshgrid(xs[c0:c1], ys[r0:r1])
            inside = shapely.intersects_xy(region.polygon, gx, gy)
            block = best[r0:r1, c0:c1]
            block[inside] = np.maximum(block[inside], cost)
        gx, gy = np.meshgrid(xs, ys) if self._grid is not None else (None, None)
        return self._resolve(best, gx, gy)

