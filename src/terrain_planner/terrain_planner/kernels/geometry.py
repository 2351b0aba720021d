"""Compiled collision and terrain tests on plain arrays: rasters, and polygons as vertex arrays.

* :func:`polyline_blocked`: whether a polyline leaves the world's bounds or touches a true cell
  of a boolean raster, by the rule of :meth:`.grids.Raster.any_on_polylines` (each segment tests
  its end cells and the two corner cells between them).
* :func:`cost_at_point`: the terrain rule of :meth:`.terrain.TerrainModel.cost_at` (the highest
  cost of every region and grid cell covering a point, else the default), regions found through
  a bucket grid and tested by crossing number on their rings.  A point within
  :data:`EDGE_EPS` of a ring is answered NaN, "ask the exact test": shapely counts a point on the
  boundary as covered, and only its robust predicates decide that case.

:func:`pack_terrain` turns a :class:`.terrain.TerrainModel` into the arrays these read (kept per
model), :func:`pack_rasters` a world's blocked rasters.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
from numba import types
from numba.typed import List

from . import jit

#: A point nearer than this to a region's ring [m] is left to the exact (shapely) test.
EDGE_EPS = 1e-8

# Columns of a raster's geometry row.
_OX, _OY, _RES, _W, _H = range(5)


@dataclass(frozen=True)
class PackedRasters:
    """A world's blocked rasters for the kernels.

    Attributes
    ----------
    bounds : numpy.ndarray
        (4,) xmin, ymin, xmax, ymax [m].
    padded : numba.typed.List
        Per raster, its values with a one-cell border holding the outside value, as uint8
        (``Raster._padded``).
    geometry : numpy.ndarray
        (R, 5) origin x [m], origin y [m], cell [m], width, height [cells] of each raster.
    """

    bounds: np.ndarray
    padded: List
    geometry: np.ndarray


def pack_rasters(world) -> PackedRasters:
    """The blocked rasters of a :class:`.world.World` (views, no copies), kept with the world."""
    packed = world.derived.get("kernels.rasters")
    if packed is None:
        padded = List.empty_list(_UINT8_2D)
        rows = []
        for raster in world.rasters:
            padded.append(np.ascontiguousarray(raster._padded).view(np.uint8))
            g = raster.geometry
            rows.append((g.origin[0], g.origin[1], g.resolution, g.width, g.height))
        packed = world.derived["kernels.rasters"] = PackedRasters(
            np.asarray(world.bounds, dtype=np.float64), padded, np.array(rows, dtype=np.float64).reshape(-1, 5))
    return packed


@dataclass(frozen=True)
class PackedTerrain:
    """A terrain model for the kernels (:func:`pack_terrain`).

    Attributes
    ----------
    default_cost : float
        Normalised cost where nothing applies.
    region_cost : numpy.ndarray
        (N,) normalised cost of each region.
    region_box : numpy.ndarray
        (N, 4) xmin, ymin, xmax, ymax of each region [m].
    region_rings : numpy.ndarray
        (N + 1,) region n's rings are ``region_rings[n]:region_rings[n + 1]`` (exterior first).
    ring_vertices : numpy.ndarray
        (rings + 1,) ring r's vertices are ``ring_vertices[r]:ring_vertices[r + 1]``, closed
        (the first repeated last).
    vx, vy : numpy.ndarray
        Vertex coordinates [m].
    bucket : numpy.ndarray
        (5,) origin x, origin y [m], cell [m], columns, rows of the region index.
    bucket_start, bucket_regions : numpy.ndarray
        Regions whose box meets bucket b: ``bucket_regions[bucket_start[b]:bucket_start[b + 1]]``.
    grids32, grids64 : numba.typed.List
        The cost grids' raw values, by dtype.
    geometry32, geometry64 : numpy.ndarray
        (G, 5) origin x, origin y [m], cell [m], width, height of each grid.
    min_cost32, min_cost64 : numpy.ndarray
        (1,) the raw cost that normalises to 1, in each dtype (a float32 grid divides in
        float32, as numpy does).
    """

    default_cost: float
    region_cost: np.ndarray
    region_box: np.ndarray
    region_rings: np.ndarray
    ring_vertices: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    bucket: np.ndarray
    bucket_start: np.ndarray
    bucket_regions: np.ndarray
    grids32: List
    grids64: List
    geometry32: np.ndarray
    geometry64: np.ndarray
    min_cost32: np.ndarray
    min_cost64: np.ndarray

    def arrays(self) -> tuple:
        """The arguments every terrain kernel takes, in order."""
        return (self.default_cost, self.region_cost, self.region_box, self.region_rings, self.ring_vertices,
                self.vx, self.vy, self.bucket, self.bucket_start, self.bucket_regions, self.grids32,
                self.grids64, self.geometry32, self.geometry64, self.min_cost32, self.min_cost64)


_UINT8_2D = types.Array(types.uint8, 2, "C")
_PACKED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def pack_terrain(terrain) -> PackedTerrain:
    """The arrays of a :class:`.terrain.TerrainModel` (built once per model)."""
    packed = _PACKED.get(terrain)
    if packed is None:
        packed = _PACKED[terrain] = _pack(terrain)
    return packed


def _pack(terrain) -> PackedTerrain:
    import shapely

    rings, starts, region_rings = [], [0], [0]
    for region in terrain.regions:
        for ring in (region.polygon.exterior, *region.polygon.interiors):
            xy = np.asarray(ring.coords, dtype=np.float64)[:, :2]
            rings.append(xy)
            starts.append(starts[-1] + len(xy))
        region_rings.append(len(rings))
    xy = np.concatenate(rings) if rings else np.zeros((0, 2))
    boxes = shapely.bounds(terrain._polygons).reshape(-1, 4).astype(np.float64)
    bucket, bucket_start, bucket_regions = _bucket_index(boxes)
    grids32, grids64 = List.empty_list(_FLOAT32_2D), List.empty_list(_FLOAT64_2D)
    geometry32, geometry64 = [], []
    for values, grid in zip(terrain._values, terrain.cost_grids):
        g = grid.geometry
        row = (g.origin[0], g.origin[1], g.resolution, g.width, g.height)
        if values.dtype == np.float32:
            grids32.append(np.ascontiguousarray(values))
            geometry32.append(row)
        else:
            grids64.append(np.ascontiguousarray(values, dtype=np.float64))
            geometry64.append(row)
    return PackedTerrain(
        float(terrain.default_cost), np.asarray(terrain._costs, dtype=np.float64), boxes,
        np.array(region_rings, dtype=np.int64), np.array(starts, dtype=np.int64),
        np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1]), bucket, bucket_start, bucket_regions,
        grids32, grids64, np.array(geometry32, dtype=np.float64).reshape(-1, 5),
        np.array(geometry64, dtype=np.float64).reshape(-1, 5),
        np.array([terrain.min_cost], dtype=np.float32), np.array([terrain.min_cost], dtype=np.float64))


_FLOAT32_2D = types.Array(types.float32, 2, "C")
_FLOAT64_2D = types.Array(types.float64, 2, "C")


def _bucket_index(boxes: np.ndarray):
    """A uniform grid over the regions' boxes: about as many buckets as regions (at most 1024 a
    side), each listing the regions whose box meets it."""
    if not len(boxes):
        return np.array([0.0, 0.0, 1.0, 1, 1]), np.zeros(2, dtype=np.int64), np.zeros(0, dtype=np.int64)
    x0, y0 = boxes[:, 0].min(), boxes[:, 1].min()
    x1, y1 = boxes[:, 2].max(), boxes[:, 3].max()
    side = max(x1 - x0, y1 - y0, 1e-6)
    typical = float(np.median(np.maximum(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])))
    cell = max(typical, side / 1024, side / max(1.0, math.sqrt(len(boxes))) / 4, 1e-6)
    nx = max(1, math.ceil((x1 - x0) / cell) + 1)
    ny = max(1, math.ceil((y1 - y0) / cell) + 1)
    c0 = np.floor((boxes[:, 0] - x0) / cell).astype(np.int64)
    c1 = np.minimum(np.floor((boxes[:, 2] - x0) / cell).astype(np.int64), nx - 1)
    r0 = np.floor((boxes[:, 1] - y0) / cell).astype(np.int64)
    r1 = np.minimum(np.floor((boxes[:, 3] - y0) / cell).astype(np.int64), ny - 1)
    owners, cells = [], []
    for n in range(len(boxes)):
        rr, cc = np.mgrid[r0[n]:r1[n] + 1, c0[n]:c1[n] + 1]
        cells.append((rr * nx + cc).ravel())
        owners.append(np.full(cells[-1].size, n, dtype=np.int64))
    cells, owners = np.concatenate(cells), np.concatenate(owners)
    order = np.argsort(cells, kind="stable")
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    np.add.at(start, cells + 1, 1)
    return np.array([x0, y0, cell, nx, ny]), np.cumsum(start), owners[order]


@jit
def polyline_blocked(px, py, n, bounds, padded, geometry):
    """Whether the polyline through ``px[:n]``, ``py[:n]`` [m] leaves the bounds or touches a true
    cell of any raster (the rule of :meth:`.world.World.blocked_polylines` without polygons)."""
    for j in range(n):
        if not (px[j] >= bounds[0] and px[j] <= bounds[2] and py[j] >= bounds[1] and py[j] <= bounds[3]):
            return True
    for r in range(len(padded)):
        grid = padded[r]
        ox, oy, res = geometry[r, _OX], geometry[r, _OY], geometry[r, _RES]
        w, h = int(geometry[r, _W]), int(geometry[r, _H])
        prev_c = -1
        prev_r = -1
        for j in range(n):
            c = math.floor((px[j] - ox) / res) + 1
            rw = math.floor((py[j] - oy) / res) + 1
            c = 0 if c < 0 else (w + 1 if c > w + 1 else c)
            rw = 0 if rw < 0 else (h + 1 if rw > h + 1 else rw)
            if grid[rw, c]:
                return True
            if j > 0 and (grid[prev_r, c] or grid[rw, prev_c]):
                return True
            prev_c = c
            prev_r = rw
    return False


@jit
def _ring_side(x, y, vx, vy, lo, hi):
    """+1 inside the closed ring ``lo:hi``, 0 outside, -1 within EDGE_EPS of it."""
    inside = False
    eps2 = EDGE_EPS * EDGE_EPS
    for i in range(lo, hi - 1):
        ax, ay, bx, by = vx[i], vy[i], vx[i + 1], vy[i + 1]
        ex, ey = bx - ax, by - ay
        len2 = ex * ex + ey * ey
        t = ((x - ax) * ex + (y - ay) * ey) / len2 if len2 > 0 else 0.0
        t = 0.0 if t < 0 else (1.0 if t > 1 else t)
        dx, dy = x - (ax + t * ex), y - (ay + t * ey)
        if dx * dx + dy * dy <= eps2:
            return -1
        if (ay > y) != (by > y) and x < ax + (y - ay) * ex / ey:
            inside = not inside
    return 1 if inside else 0


@jit
def _region_covers(n, x, y, region_rings, ring_vertices, vx, vy):
    """1 if region n covers the point, 0 if not, -1 when only the exact test can tell."""
    first = region_rings[n]
    side = _ring_side(x, y, vx, vy, ring_vertices[first], ring_vertices[first + 1])
    if side <= 0:
        return side
    for ring in range(first + 1, region_rings[n + 1]):
        hole = _ring_side(x, y, vx, vy, ring_vertices[ring], ring_vertices[ring + 1])
        if hole != 0:
            return -1 if hole < 0 else 0
    return 1


@jit
def _grid_cost(x, y, values, geometry, i, min_cost):
    """Normalised cost of grid i at a point, or -1 outside it."""
    c = math.floor((x - geometry[i, _OX]) / geometry[i, _RES])
    r = math.floor((y - geometry[i, _OY]) / geometry[i, _RES])
    if c < 0 or r < 0 or c >= int(geometry[i, _W]) or r >= int(geometry[i, _H]):
        return -1.0
    return float(values[r, c] / min_cost[0])


@jit
def cost_at_point(x, y, default_cost, region_cost, region_box, region_rings, ring_vertices, vx, vy, bucket,
                  bucket_start, bucket_regions, grids32, grids64, geometry32, geometry64, min_cost32, min_cost64):
    """Normalised terrain cost at a point (inf where impassable), NaN when a region's edge is
    within EDGE_EPS of it (ask :meth:`.terrain.TerrainModel.cost_at`)."""
    best = -1.0
    if len(region_cost):
        c = math.floor((x - bucket[0]) / bucket[2])
        r = math.floor((y - bucket[1]) / bucket[2])
        if c >= 0 and r >= 0 and c < int(bucket[3]) and r < int(bucket[4]):
            b = r * int(bucket[3]) + c
            for k in range(bucket_start[b], bucket_start[b + 1]):
                n = bucket_regions[k]
                if region_cost[n] <= best:
                    continue
                if x < region_box[n, 0] or x > region_box[n, 2] or y < region_box[n, 1] or y > region_box[n, 3]:
                    continue
                covers = _region_covers(n, x, y, region_rings, ring_vertices, vx, vy)
                if covers < 0:
                    return math.nan
                if covers:
                    best = region_cost[n]
    for i in range(len(grids32)):
        best = max(best, _grid_cost(x, y, grids32[i], geometry32, i, min_cost32))
    for i in range(len(grids64)):
        best = max(best, _grid_cost(x, y, grids64[i], geometry64, i, min_cost64))
    return default_cost if best < 0 else best
