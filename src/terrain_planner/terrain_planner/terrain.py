"""Terrain cost t(q): polygon regions tested exactly, plus any number of cost grids.

Overlaps resolve to the highest cost: a point's cost is the maximum over every
region that covers it (boundary included) and the cell under it of every cost
grid that covers it, and ``default_cost`` only where nothing covers it.  Grids
of any extent, origin and resolution combine by this rule as they are, with no
merged raster.  A cost-grid cell of +inf is impassable and acts as an obstacle.
All costs are divided by the smallest finite cost present, so the cheapest
terrain costs 1 and a path's cost is never less than its length, which keeps
the heuristics' lower bounds.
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


#: Polygons whose outlines are taken in one shapely call when a flat-cost map is built.
_BOUNDARY_BATCH = 2_000

#: Largest ratio between the dearest and the cheapest finite terrain cost.
MAX_COST_RATIO = 1e6

# Work between two calls of a ``check`` callable: about 10-30 ms each on this class of machine, so
# that a cancel is honoured well within 50 ms of CPU.
#: (point, region) pairs whose exact test runs in one batch [pairs].
_PAIRS_PER_CHECK = 65_536
#: Grid cells one band of a raster operation spans [cells].
_CELLS_PER_CHECK = 250_000
#: Up to this many regions near a state, cost_near tests them one by one; beyond, it first keeps
#: the (point, region) pairs with the point in the region's box (the measured break-even).
_NEAR_REGIONS_ONE_BY_ONE = 6


def _grid_values(grid: CostGrid, n: int) -> np.ndarray:
    """The checked cost array of grid ``n``: float32 or float64 as given (no copy then), else float64."""
    values = np.asarray(grid.costs)
    if values.dtype.kind != "f" or values.itemsize < 4:
        try:
            values = values.astype(np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidInput(f"cost grid {n}: values must be numbers ({exc})") from None
    grid.geometry.check_shape(values, f"cost grid {n}")
    ok = values > 0  # False for NaN, <= 0 and -inf; +inf (impassable) passes
    if not ok.all():
        row, col = np.unravel_index(int(np.argmin(ok)), values.shape)
        raise InvalidInput(f"cost grid {n}: values must be > 0 (or +inf for impassable); found "
                           f"{float(values[row, col]):.6g} at row {row}, column {col}")
    return values


def _grid_at(values: np.ndarray, g: GridGeometry, xs, ys) -> np.ndarray:
    """Raw costs of a grid at world points [m]; -1 outside it (below every real cost)."""
    col, row = g.cell_of(xs, ys)
    c = np.clip(col, 0, g.width - 1)
    r = np.clip(row, 0, g.height - 1)
    return np.where((c == col) & (r == row), values[r, c], -1.0)


def _grid_axes(g: GridGeometry, xs: np.ndarray, ys: np.ndarray):
    """For a regular grid of nodes (xs, ys) [m]: the nodes a grid covers along each axis, and its cell there.

    Returns (columns of the nodes inside, the grid's columns there, rows inside, the grid's rows there).
    """
    col, row = g.cell_of(xs, ys)
    in_x = np.flatnonzero((col >= 0) & (col < g.width))
    in_y = np.flatnonzero((row >= 0) & (row < g.height))
    return in_x, col[in_x], in_y, row[in_y]


@dataclass(frozen=True)
class TerrainLayerData:
    """A terrain layer as plain data: polygons, an optional cost grid and the default cost.

    Attributes
    ----------
    regions : tuple of TerrainRegion
    cost_grid : CostGrid or None
    default_cost : float
        [dimensionless], finite and > 0.
    frame_id : str
        Frame of the polygons and grid ('' = the map's).
    """

    regions: tuple
    cost_grid: CostGrid | None
    default_cost: float
    frame_id: str = ""


def layer_terrain(layer: TerrainLayerData | None, mask: CostGrid | None = None) -> "TerrainModel":
    """The terrain model of a terrain layer and an optional mask cost grid (:func:`merge_terrain`: the
    highest cost of whatever covers a point, for any extents and resolutions); uniform cost 1 without
    either.

    Raises
    ------
    InvalidInput
        The costs together span more than the terrain model's ratio.
    """
    if layer is None:
        return merge_terrain((), 1.0, None, mask)
    return merge_terrain(layer.regions, layer.default_cost, layer.cost_grid, mask)


def merge_terrain(layer_regions=(), layer_default_cost: float = 1.0, layer_grid: CostGrid | None = None,
                  mask_grid: CostGrid | None = None) -> "TerrainModel":
    """The terrain model of a terrain layer (regions, default cost, optional cost grid) and an optional mask.

    Nothing is resampled and nothing dropped: the layer's grid and the mask
    are two grids of one model, which takes the highest cost of whatever
    covers a point, for any extents and resolutions.

    Parameters
    ----------
    layer_regions : sequence of TerrainRegion
    layer_default_cost : float
        Cost where nothing covers a point, finite and > 0.
    layer_grid, mask_grid : CostGrid or None
    """
    grids = tuple(g for g in (layer_grid, mask_grid) if g is not None)
    return TerrainModel(layer_regions, grids, layer_default_cost)


class TerrainModel:
    """Evaluates normalised terrain cost at world points.

    Parameters
    ----------
    regions : sequence of TerrainRegion
    cost_grids : sequence of CostGrid, or one CostGrid, or None
        Any number of grids, of any extents and resolutions.
    default_cost : float
        Cost where no region or grid cell applies, finite and > 0.
    cost_grid : CostGrid or None
        One more grid (the keyword of older callers).
    min_cost : float, optional
        The raw cost that normalises to 1; by default the cheapest cost
        present.  At most that (a normalised cost below 1 would break the
        heuristics' lower bounds); :meth:`coarsened` passes its original's so
        that coarsening keeps the units.

    Raises
    ------
    InvalidInput
        A cost that is not finite and > 0 (grids may hold +inf), a grid whose
        array does not match its geometry, or costs spanning more than
        :data:`MAX_COST_RATIO`.
    """

    def __init__(self, regions=(), cost_grids=(), default_cost: float = 1.0, *,
                 cost_grid: CostGrid | None = None, min_cost: float | None = None) -> None:
        if not (isinstance(default_cost, (int, float)) and math.isfinite(default_cost) and default_cost > 0):
            raise InvalidInput(f"default_cost must be a finite number > 0, got {default_cost!r}")
        self.regions = tuple(regions)
        raw = np.array([r.cost for r in self.regions], dtype=float)
        bad = ~(np.isfinite(raw) & (raw > 0))
        if bad.any():
            n = int(np.argmax(bad))
            raise InvalidInput(
                f"terrain region {n} ({self.regions[n].label or 'unlabelled'}): cost must be finite and > 0, "
                f"got {self.regions[n].cost}")
        if cost_grids is None:
            cost_grids = ()
        elif isinstance(cost_grids, CostGrid):
            cost_grids = (cost_grids,)
        #: Every cost grid, as given.
        self.cost_grids: tuple[CostGrid, ...] = tuple(cost_grids) + ((cost_grid,) if cost_grid is not None else ())
        self._raw_default = float(default_cost)
        self._values = tuple(_grid_values(g, n) for n, g in enumerate(self.cost_grids))
        lows, highs = [float(default_cost)], [float(default_cost)]
        if raw.size:
            lows.append(float(raw.min()))
            highs.append(float(raw.max()))
        impassable = []
        for values, grid in zip(self._values, self.cost_grids):
            finite = np.isfinite(values)
            if finite.any():  # min/max over the finite cells without copying them out
                lows.append(float(np.min(values, where=finite, initial=np.inf)))
                highs.append(float(np.max(values, where=finite, initial=-np.inf)))
            if not finite.all():
                impassable.append(Raster(~finite, grid.geometry, outside=False))
        #: One boolean raster per grid with impassable (+inf) cells, true there.
        self.impassable_rasters: tuple[Raster, ...] = tuple(impassable)
        cheapest = min(lows)
        if min_cost is not None:
            if not (math.isfinite(min_cost) and 0 < min_cost <= cheapest):
                raise InvalidInput(f"min_cost must be finite, > 0 and at most the cheapest cost present "
                                   f"({cheapest:.6g}), got {min_cost!r}")
            cheapest = float(min_cost)
        #: Raw cost that normalises to 1 (the cheapest terrain present, unless given).
        self.min_cost = float(cheapest)
        ratio = max(highs) / self.min_cost
        if ratio > MAX_COST_RATIO:
            # Beyond this the integer path costs and the heuristic's buckets stop making sense;
            # ground that much dearer is, for a planner, ground not to drive on.
            raise InvalidInput(
                f"terrain costs span a ratio of {ratio:.3g} (from {self.min_cost:.3g} to {max(highs):.3g}); "
                f"at most {MAX_COST_RATIO:.0e} is supported: mark such ground impassable (+inf) instead")
        self.default_cost = default_cost / self.min_cost
        self._costs = raw / self.min_cost
        self._polygons = np.array([r.polygon for r in self.regions], dtype=object)
        shapely.prepare(self._polygons)
        self._tree = shapely.STRtree(self._polygons) if self.regions else None
        self._boxes = shapely.bounds(self._polygons).reshape(-1, 4)  # (n, 4) xmin, ymin, xmax, ymax
        self._flat_maps: dict[tuple, FlatCostMap] = {}
        self._near: dict[tuple, tuple] = {}

    @property
    def cost_grid(self) -> CostGrid | None:
        """The one cost grid, or None without any (older callers; :attr:`cost_grids` holds them all).

        Raises
        ------
        TypeError
            With several grids, so that no caller silently reads only one.
        """
        if len(self.cost_grids) > 1:
            raise TypeError(f"this terrain has {len(self.cost_grids)} cost grids: read cost_grids")
        return self.cost_grids[0] if self.cost_grids else None

    @property
    def is_uniform(self) -> bool:
        """True when every point costs the same (no regions, no grid)."""
        return not self.regions and not self.cost_grids

    def coarsened(self, min_cell: float, check=None) -> "TerrainModel":
        """This terrain with every cost grid finer than ``min_cell`` [m] max-pooled to cells of at least that.

        A grid of cell ``res`` < ``min_cell`` becomes one with the same origin
        and cells ``k res`` for the integer ``k = ceil(min_cell / res)``; each
        coarse cell holds the highest cost of the fine cells in its block, so
        an impassable fine cell makes its block impassable and no point the
        fine grid covers costs less than before (conservative).  A rim block
        that sticks out past the fine grid's edge newly covers ground: there it
        holds max(pooled, default cost), which is never below what that ground
        cost before (the regions and other grids still apply by the max rule;
        the exact cost the ground had without this grid would need a raster of
        everything else, so the default cost stands in for it).  Costs keep
        their normalisation (:attr:`min_cost`).

        Parameters
        ----------
        min_cell : float
            Smallest cell wanted [m], finite and > 0.
        check : callable, optional
            Called between bands of work; raises to stop (a planning budget's ``check``).

        Returns
        -------
        TerrainModel
            ``self`` when no grid is finer than ``min_cell``.
        """
        if not (isinstance(min_cell, (int, float)) and math.isfinite(min_cell) and min_cell > 0):
            raise InvalidInput(f"min_cell must be a finite number > 0 m, got {min_cell!r}")
        # A grid within rounding of min_cell is not finer: k would be 1.
        finer = [g.geometry.resolution < min_cell * (1 - 1e-9) for g in self.cost_grids]
        if not any(finer):
            return self
        grids = []
        for grid, values, fine in zip(self.cost_grids, self._values, finer):
            if not fine:
                grids.append(grid)
                continue
            k = max(2, math.ceil(min_cell / grid.geometry.resolution - 1e-9))
            grids.append(self._pooled(values, grid.geometry, k, check))
        return TerrainModel(self.regions, grids, self._raw_default, min_cost=self.min_cost)

    def _pooled(self, values: np.ndarray, g: GridGeometry, k: int, check) -> CostGrid:
        """Max-pool a grid by ``k`` (see :meth:`coarsened`), in bands of rows: no copy of the fine grid."""
        height, width = values.shape
        out = np.full((-(-height // k), -(-width // k)), -np.inf)
        col_starts = np.arange(0, width, k)
        rows = max(1, _CELLS_PER_CHECK // width)
        for top in range(0, height, rows):
            if check is not None:
                check()
            bottom = min(height, top + rows)
            across = np.maximum.reduceat(values[top:bottom], col_starts, axis=1)  # (rows, coarse width)
            block = np.arange(top, bottom) // k
            starts = np.flatnonzero(np.r_[True, block[1:] != block[:-1]])
            j = block[starts]
            out[j] = np.maximum(out[j], np.maximum.reduceat(across, starts, axis=0))
        if width % k:
            out[:, -1] = np.maximum(out[:, -1], self._raw_default)
        if height % k:
            out[-1, :] = np.maximum(out[-1, :], self._raw_default)
        return CostGrid(out, GridGeometry(out.shape[1], out.shape[0], k * g.resolution, g.origin))

    def flat_map(self, bounds, reach: float, check=None) -> FlatCostMap:
        """Where the cost is one value everywhere within ``reach`` [m], and that value.

        No region boundary, no edge between cells of different cost and no
        grid's rim lies within ``reach`` of such a cell, so every action from
        there costs its length times that value, with no point tests.  Built
        once per (bounds, reach).

        Parameters
        ----------
        bounds : tuple of float
            (xmin, ymin, xmax, ymax) of the world [m].
        reach : float
            [m], > 0.
        check : callable, optional
            Called every few milliseconds of work; raises to stop (a planning
            budget's ``check``).  Nothing is kept when it raises.
        """
        key = (tuple(bounds), round(float(reach), 9))
        if key not in self._flat_maps:
            mask = CoarseMask.for_reach(bounds, reach)
            if self.regions:
                # Inside and outside a region are each one cost: only its boundary changes it.  In
                # batches: one shapely call over 50,000 polygons is ~50 ms without a look at the budget.
                for first in range(0, len(self._polygons), _BOUNDARY_BATCH):
                    mask.mark_lines(shapely.boundary(self._polygons[first:first + _BOUNDARY_BATCH]), check)
                    if check is not None:
                        check()
            for values, grid in zip(self._values, self.cost_grids):
                self._mark_changes(mask, values, grid.geometry, check)
            if check is not None:
                check()
            clear = mask.clear_within(reach)
            if check is not None:
                check()
            flags = np.frombuffer(clear.flags, dtype=np.uint8).reshape(clear.ny, clear.nx).astype(bool)
            xs = clear.origin[0] + (np.arange(clear.nx) + 0.5) * clear.cell
            ys = clear.origin[1] + (np.arange(clear.ny) + 0.5) * clear.cell
            cost = np.where(flags, self._on_grid(xs, ys, flags, check), np.nan)
            costs = array("d")
            costs.frombytes(np.ascontiguousarray(cost, dtype=np.float64).tobytes())
            self._flat_maps[key] = FlatCostMap(clear.origin, clear.cell, clear.nx, clear.ny, costs)
        return self._flat_maps[key]

    @staticmethod
    def _mark_changes(mask: CoarseMask, values: np.ndarray, g: GridGeometry, check) -> None:
        """Mark a grid's rim and every edge between two of its cells of different cost, in bands of rows."""
        x0, y0, x1, y1 = g.bounds
        for box in ((x0, y0, x1, y0), (x0, y1, x1, y1), (x0, y0, x0, y1), (x1, y0, x1, y1)):
            mask.mark_boxes(*(np.array([v]) for v in box))
        res = g.resolution
        height, width = values.shape
        rows = max(1, _CELLS_PER_CHECK // width)
        for top in range(0, height, rows):
            if check is not None:
                check()
            bottom = min(height, top + rows)
            band = values[top:min(height, bottom + 1)]  # one more row: the edges to the next band
            r, c = np.nonzero(band[:bottom - top, 1:] != band[:bottom - top, :-1])
            ex = g.origin[0] + (c + 1) * res  # the edge between columns c and c + 1
            ey = g.origin[1] + (r + top) * res
            mask.mark_boxes(ex, ey, ex, ey + res)
            r, c = np.nonzero(band[1:] != band[:-1])
            ex = g.origin[0] + c * res
            ey = g.origin[1] + (r + top + 1) * res  # the edge between rows r and r + 1
            mask.mark_boxes(ex, ey, ex + res, ey)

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
            flat_x, flat_y, flat = xs.reshape(-1), ys.reshape(-1), best.reshape(-1)
            for lo in range(0, flat.size, _PAIRS_PER_CHECK // 8):
                hi = min(flat.size, lo + _PAIRS_PER_CHECK // 8)
                # Boxes from the tree, then the exact test on the prepared polygons (a tree query with
                # a predicate would test unprepared polygons against each point).
                point, region = self._tree.query(shapely.points(flat_x[lo:hi], flat_y[lo:hi]))
                point += lo
                hit = shapely.intersects_xy(self._polygons[region], flat_x[point], flat_y[point])
                np.maximum.at(flat, point[hit], self._costs[region[hit]])
        return self._resolve(best, xs, ys)

    def _resolve(self, regions, xs, ys) -> np.ndarray:
        """The terrain rule, in one place: the highest of the regions' cost (``regions``, -1 where none
        covers a point, or None without regions) and every covering grid cell's, else ``default_cost``."""
        best = regions
        for values, grid in zip(self._values, self.cost_grids):
            on_grid = _grid_at(values, grid.geometry, xs, ys) / self.min_cost  # still < 0 outside
            best = on_grid if best is None else np.maximum(best, on_grid)
        if best is None:
            return np.full(np.shape(xs), self.default_cost)
        return np.where(best < 0, self.default_cost, best)

    def cost_near(self, xs: np.ndarray, ys: np.ndarray, x: float, y: float, reach: float) -> np.ndarray:
        """:meth:`cost_at` for points all within ``reach`` [m] of (x, y) [m], faster.

        Only the few regions whose box comes within reach are considered, and
        of those only the (point, region) pairs with the point in the region's
        box are tested, in one vectorised predicate: this is the search's
        per-state call.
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
                found = self._tree.query(shapely.box(x0 - reach, y0 - reach, x0 + 2 * reach, y0 + 2 * reach))
                near = self._near[key] = (self._polygons[found], self._costs[found], self._boxes[found].T[..., None])
            polygons, costs, boxes = near
            if len(costs) <= _NEAR_REGIONS_ONE_BY_ONE:  # few: one predicate per region has the least overhead
                for polygon, cost in zip(polygons.tolist(), costs.tolist()):
                    here = np.where(shapely.intersects_xy(polygon, xs, ys), cost, -1.0)
                    best = here if best is None else np.maximum(best, here)
            else:  # many: test only the (point, region) pairs with the point in the region's box
                xs = np.asarray(xs, dtype=float)
                ys = np.asarray(ys, dtype=float)
                px, py = xs.reshape(-1), ys.reshape(-1)
                bx0, by0, bx1, by1 = boxes
                region, point = np.nonzero((bx0 <= px) & (px <= bx1) & (by0 <= py) & (py <= by1))
                hit = shapely.intersects_xy(polygons[region], px[point], py[point])
                best = np.full(px.size, -1.0)
                np.maximum.at(best, point[hit], costs[region[hit]])
                best = best.reshape(xs.shape)
        return self._resolve(best, xs, ys)

    def cost_on_grid(self, xs: np.ndarray, ys: np.ndarray, check=None) -> np.ndarray:
        """Normalised cost at the nodes of a regular grid.

        Faster than :meth:`cost_at` on large grids: each region is tested only
        on the nodes inside its bounding box, all regions in batches of one
        vectorised test, and each cost grid is read along the axes.

        Parameters
        ----------
        xs : numpy.ndarray
            (nx,) increasing x coordinates [m].
        ys : numpy.ndarray
            (ny,) increasing y coordinates [m].
        check : callable, optional
            Called every few milliseconds of work; raises to stop (a planning
            budget's ``check``).

        Returns
        -------
        numpy.ndarray
            (ny, nx) costs, +inf where impassable.
        """
        return self._on_grid(np.asarray(xs, dtype=float), np.asarray(ys, dtype=float), None, check)

    def _on_grid(self, xs: np.ndarray, ys: np.ndarray, want, check) -> np.ndarray:
        """:meth:`cost_on_grid`, exact only at the nodes where ``want`` ((ny, nx) bool, or None: all) is true."""
        ny, nx = len(ys), len(xs)
        best = self._regions_on_grid(xs, ys, want, check).reshape(ny, nx)
        for values, grid in zip(self._values, self.cost_grids):
            in_x, cols, in_y, rows = _grid_axes(grid.geometry, xs, ys)
            if not (in_x.size and in_y.size):
                continue
            band = max(1, _CELLS_PER_CHECK // in_x.size)
            for lo in range(0, in_y.size, band):
                if check is not None:
                    check()
                r = in_y[lo:lo + band]
                here = values[np.ix_(rows[lo:lo + band], cols)] / self.min_cost
                best[np.ix_(r, in_x)] = np.maximum(best[np.ix_(r, in_x)], here)
        return np.where(best < 0, self.default_cost, best)

    def _regions_on_grid(self, xs: np.ndarray, ys: np.ndarray, want, check) -> np.ndarray:
        """Highest normalised region cost at each grid node ((ny * nx,) flat, -1 where none covers it).

        Every (node, region) pair with the node in the region's box is one
        exact test; the pairs are numbered region by region and tested in
        batches of :data:`_PAIRS_PER_CHECK`, so a region of any size is split
        between batches and the work between two checks is bounded.
        """
        ny, nx = len(ys), len(xs)
        best = np.full(ny * nx, -1.0)
        if not self.regions or not (nx and ny):
            return best
        bx0, by0, bx1, by1 = self._boxes.T
        c0, c1 = np.searchsorted(xs, bx0, side="left"), np.searchsorted(xs, bx1, side="right")
        r0, r1 = np.searchsorted(ys, by0, side="left"), np.searchsorted(ys, by1, side="right")
        width = np.maximum(c1 - c0, 0)
        pairs = width * np.maximum(r1 - r0, 0)
        want_flat = None
        if want is not None:
            # A summed-area table finds the regions whose box holds no wanted node: they need no pairs.
            table = np.zeros((ny + 1, nx + 1), dtype=np.int64)
            np.cumsum(np.cumsum(want, axis=0), axis=1, out=table[1:, 1:])
            wanted = table[r1, c1] - table[r0, c1] - table[r1, c0] + table[r0, c0]
            pairs = np.where(wanted > 0, pairs, 0)
            want_flat = want.reshape(-1)
        if check is not None:
            check()
        used = np.flatnonzero(pairs)
        if not used.size:
            return best
        ends = np.cumsum(pairs[used])
        for lo in range(0, int(ends[-1]), _PAIRS_PER_CHECK):
            if check is not None:
                check()
            k = np.arange(lo, min(int(ends[-1]), lo + _PAIRS_PER_CHECK))
            owner = np.searchsorted(ends, k, side="right")  # position in `used`
            region = used[owner]
            local = k - (ends[owner] - pairs[region])
            w = width[region]
            node = (r0[region] + local // w) * nx + c0[region] + local % w
            if want_flat is not None:
                keep = want_flat[node]
                node, region = node[keep], region[keep]
            hit = shapely.intersects_xy(self._polygons[region], xs[node % nx], ys[node // nx])
            np.maximum.at(best, node[hit], self._costs[region[hit]])
        return best
