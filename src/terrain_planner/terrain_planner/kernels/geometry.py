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

from . import jit, jit_inline

#: A point nearer than this to a region's ring [m] is left to the exact (shapely) test.
EDGE_EPS = 1e-8

# Columns of a raster's geometry row.
_OX, _OY, _RES, _W, _H, _OFFSET = range(6)


@dataclass(frozen=True)
class PackedRasters:
    """A world's blocked rasters for the kernels.

    Attributes
    ----------
    bounds : numpy.ndarray
        (4,) xmin, ymin, xmax, ymax [m].
    padded : numpy.ndarray
        Every raster's values with a one-cell border holding the outside value
        (``Raster._padded``), as uint8, row-major, one after the other (a view when there is one).
    geometry : numpy.ndarray
        (R, 6) origin x [m], origin y [m], cell [m], width, height [cells] and offset in ``padded``
        of each raster.
    """

    bounds: np.ndarray
    padded: np.ndarray
    geometry: np.ndarray


def pack_rasters(world) -> PackedRasters:
    """The blocked rasters of a :class:`.world.World` (views, no copies), kept with the world."""
    packed = world.derived.get("kernels.rasters")
    if packed is None:
        padded, rows = _concatenated([np.ascontiguousarray(r._padded).view(np.uint8) for r in world.rasters],
                                     [r.geometry for r in world.rasters], np.uint8)
        packed = world.derived["kernels.rasters"] = PackedRasters(np.asarray(world.bounds, dtype=np.float64),
                                                                  padded, rows)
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
        Regions whose box meets bucket b: ``bucket_regions[bucket_start[b]:bucket_start[b + 1]]``;
        the bucket after the grid's holds the large regions, for every point.
    grids32, grids64 : numpy.ndarray
        The cost grids' raw values, by dtype, row-major one after the other (a view when there is
        one of a dtype).
    geometry32, geometry64 : numpy.ndarray
        (G, 6) origin x, origin y [m], cell [m], width, height and offset of each grid.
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
    grids32: np.ndarray
    grids64: np.ndarray
    geometry32: np.ndarray
    geometry64: np.ndarray
    min_cost32: np.ndarray
    min_cost64: np.ndarray
    #: Whether the kernels can test this terrain (every region part a polygon, the grids float32
    #: or float64); else the callers ask the terrain model.
    compilable: bool = True

    def arrays(self) -> tuple:
        """The arguments every terrain kernel takes, in order."""
        return (self.default_cost, self.region_cost, self.region_box, self.region_rings, self.ring_vertices,
                self.vx, self.vy, self.bucket, self.bucket_start, self.bucket_regions, self.grids32,
                self.grids64, self.geometry32, self.geometry64, self.min_cost32, self.min_cost64)


_PACKED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def pack_terrain(terrain) -> PackedTerrain:
    """The arrays of a :class:`.terrain.TerrainModel` (built once per model)."""
    packed = _PACKED.get(terrain)
    if packed is None:
        packed = _PACKED[terrain] = _pack(terrain)
    return packed


def _pack(terrain) -> PackedTerrain:
    """Vectorised: 20,000 regions pack in tens of milliseconds (a loop over them took 1.3 s, with
    no look at a planning budget).  A region of several parts is one region per part, each with
    its cost (a point is covered by a multi-part region where one of its parts covers it)."""
    import shapely

    parts, owner_region = shapely.get_parts(terrain._polygons, return_index=True)
    # Only polygons are tested here; anything else (a collection with lines in it) is shapely's,
    # as are grids of a float type numpy divides in another precision.
    compilable = bool((shapely.get_type_id(parts) == 3).all()) and all(
        v.dtype in (np.dtype(np.float32), np.dtype(np.float64)) for v in terrain._values)
    rings, owner = shapely.get_rings(parts, return_index=True)   # exterior first, then holes
    xy, ring_of = shapely.get_coordinates(rings, return_index=True)
    ring_vertices = np.zeros(len(rings) + 1, dtype=np.int64)
    ring_vertices[1:] = np.cumsum(np.bincount(ring_of, minlength=len(rings)))
    region_rings = np.zeros(len(parts) + 1, dtype=np.int64)
    region_rings[1:] = np.cumsum(np.bincount(owner, minlength=len(parts)))
    boxes = shapely.bounds(parts).reshape(-1, 4).astype(np.float64)
    bucket, bucket_start, bucket_regions = _bucket_index(boxes)
    by_dtype = {np.float32: ([], []), np.float64: ([], [])}
    for values, grid in zip(terrain._values, terrain.cost_grids):
        dtype = np.float32 if values.dtype == np.float32 else np.float64
        by_dtype[dtype][0].append(np.ascontiguousarray(values, dtype=dtype))
        by_dtype[dtype][1].append(grid.geometry)
    grids32, geometry32 = _concatenated(*by_dtype[np.float32], np.float32)
    grids64, geometry64 = _concatenated(*by_dtype[np.float64], np.float64)
    xy = xy.reshape(-1, 2)
    return PackedTerrain(
        float(terrain.default_cost), np.asarray(terrain._costs, dtype=np.float64)[owner_region], boxes, region_rings,
        ring_vertices, np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1]), bucket, bucket_start,
        bucket_regions, grids32, grids64, geometry32, geometry64,
        np.array([terrain.min_cost], dtype=np.float32), np.array([terrain.min_cost], dtype=np.float64), compilable)


def _concatenated(arrays, geometries, dtype):
    """Arrays one after the other (the array itself when there is one), and (n, 6) rows of each
    one's origin x, origin y, cell, width, height and offset."""
    offsets = np.cumsum([0] + [a.size for a in arrays])[:-1]
    rows = np.array([(g.origin[0], g.origin[1], g.resolution, g.width, g.height, o)
                     for g, o in zip(geometries, offsets)], dtype=np.float64).reshape(-1, 6)
    if len(arrays) == 1:
        return arrays[0].reshape(-1), rows
    return (np.concatenate([a.reshape(-1) for a in arrays]) if arrays else np.zeros(0, dtype=dtype)), rows


#: A region whose box spans more buckets than this is kept in the last bucket, which every point
#: looks in: a few large regions among many small ones must not fill memory with their spans.
LARGE_REGION_BUCKETS = 64


def _bucket_index(boxes: np.ndarray):
    """A uniform grid over the regions' boxes: about as many buckets as regions (at most 1024 a
    side), each listing the regions whose box meets it, and one last bucket of the large regions
    (:data:`LARGE_REGION_BUCKETS`), which every point looks in.  Empty regions are in none."""
    real = ~np.isnan(boxes).any(axis=1)
    if not real.any():
        return np.array([0.0, 0.0, 1.0, 1, 1]), np.zeros(3, dtype=np.int64), np.zeros(0, dtype=np.int64)
    ids = np.flatnonzero(real)
    b = boxes[ids]
    x0, y0 = b[:, 0].min(), b[:, 1].min()
    x1, y1 = b[:, 2].max(), b[:, 3].max()
    side = max(x1 - x0, y1 - y0, 1e-6)
    typical = float(np.median(np.maximum(b[:, 2] - b[:, 0], b[:, 3] - b[:, 1])))
    cell = max(typical, side / 1024, side / max(1.0, math.sqrt(len(b))) / 4, 1e-6)
    nx = max(1, math.ceil((x1 - x0) / cell) + 1)
    ny = max(1, math.ceil((y1 - y0) / cell) + 1)
    c0 = np.floor((b[:, 0] - x0) / cell).astype(np.int64)
    c1 = np.minimum(np.floor((b[:, 2] - x0) / cell).astype(np.int64), nx - 1)
    r0 = np.floor((b[:, 1] - y0) / cell).astype(np.int64)
    r1 = np.minimum(np.floor((b[:, 3] - y0) / cell).astype(np.int64), ny - 1)
    width, height = c1 - c0 + 1, r1 - r0 + 1
    counts = width * height
    large = counts > LARGE_REGION_BUCKETS
    counts[large] = 0
    # Every (region, bucket) pair of each small region's span, without a loop over the regions.
    owners = np.repeat(np.arange(len(b), dtype=np.int64), counts)
    k = np.arange(owners.size, dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)
    cells = (r0[owners] + k // width[owners]) * nx + c0[owners] + k % width[owners]
    cells = np.concatenate([cells, np.full(int(large.sum()), nx * ny, dtype=np.int64)])
    owners = np.concatenate([owners, np.flatnonzero(large)])
    order = np.argsort(cells, kind="stable")
    start = np.zeros(nx * ny + 2, dtype=np.int64)
    np.add.at(start, cells + 1, 1)
    return np.array([x0, y0, cell, nx, ny]), np.cumsum(start), ids[owners[order]]


@jit_inline
def _padded_cell(x, y, geometry, r):
    """(row, column) of raster r's padded array holding the point (x [m], y [m]): its border cell
    for a point beyond the raster (``Raster._padded``'s clipped lookup)."""
    w, h = int(geometry[r, _W]), int(geometry[r, _H])
    c = math.floor((x - geometry[r, _OX]) / geometry[r, _RES]) + 1
    rw = math.floor((y - geometry[r, _OY]) / geometry[r, _RES]) + 1
    return (0 if rw < 0 else (h + 1 if rw > h + 1 else rw)), (0 if c < 0 else (w + 1 if c > w + 1 else c))


@jit_inline
def _in_rasters(x, y, padded, geometry):
    """Whether any raster is true at the point (x [m], y [m]) (``Raster.at``)."""
    for r in range(geometry.shape[0]):
        rw, c = _padded_cell(x, y, geometry, r)
        if padded[int(geometry[r, _OFFSET]) + rw * (int(geometry[r, _W]) + 2) + c]:
            return True
    return False


@jit_inline
def polyline_blocked(px, py, n, bounds, padded, geometry):
    """Whether the polyline through ``px[:n]``, ``py[:n]`` [m] leaves the bounds or touches a true
    cell of any raster (the rule of :meth:`.world.World.blocked_polylines` without polygons)."""
    for j in range(n):
        if not (px[j] >= bounds[0] and px[j] <= bounds[2] and py[j] >= bounds[1] and py[j] <= bounds[3]):
            return True
    for r in range(geometry.shape[0]):
        offset, stride = int(geometry[r, _OFFSET]), int(geometry[r, _W]) + 2
        prev_c = -1
        prev_r = -1
        for j in range(n):
            rw, c = _padded_cell(px[j], py[j], geometry, r)
            if padded[offset + rw * stride + c]:
                return True
            if j > 0 and (padded[offset + prev_r * stride + c] or padded[offset + rw * stride + prev_c]):
                return True
            prev_c = c
            prev_r = rw
    return False


@jit
def _ring_side(x, y, vx, vy, lo, hi):
    """+1 inside the closed ring ``lo:hi``, 0 outside, -1 within EDGE_EPS of it."""
    inside = False
    eps = EDGE_EPS
    for i in range(lo, hi - 1):
        ax, ay, bx, by = vx[i], vy[i], vx[i + 1], vy[i + 1]
        # Most edges are decided by their box: not beside the point, or wholly right of it.
        if (ay > y + eps and by > y + eps) or (ay < y - eps and by < y - eps):
            continue
        if ax < x - eps and bx < x - eps:
            continue
        if ax > x + eps and bx > x + eps and (ay > y) != (by > y):
            inside = not inside
            continue
        ex, ey = bx - ax, by - ay
        len2 = ex * ex + ey * ey
        t = ((x - ax) * ex + (y - ay) * ey) / len2 if len2 > 0 else 0.0
        t = 0.0 if t < 0 else (1.0 if t > 1 else t)
        dx, dy = x - (ax + t * ex), y - (ay + t * ey)
        if dx * dx + dy * dy <= eps * eps:
            return -1
        if (ay > y) != (by > y) and x < ax + (y - ay) * ex / ey:
            inside = not inside
    return 1 if inside else 0


@jit
def _region_covers(n, x, y, region_rings, ring_vertices, vx, vy):
    """1 if region n covers the point, 0 if not, -1 when only the exact test can tell."""
    first = region_rings[n]
    if first == region_rings[n + 1]:
        return 0  # an empty polygon covers nothing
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
    return float(values[int(geometry[i, _OFFSET]) + r * int(geometry[i, _W]) + c] / min_cost[0])


@jit_inline
def cost_at_point(x, y, default_cost, region_cost, region_box, region_rings, ring_vertices, vx, vy, bucket,
                  bucket_start, bucket_regions, grids32, grids64, geometry32, geometry64, min_cost32, min_cost64):
    """Normalised terrain cost at a point (inf where impassable), NaN when a region's edge is
    within EDGE_EPS of it (ask :meth:`.terrain.TerrainModel.cost_at`)."""
    best = -1.0
    if len(region_cost):
        nbx, nby = int(bucket[3]), int(bucket[4])
        c = math.floor((x - bucket[0]) / bucket[2])
        r = math.floor((y - bucket[1]) / bucket[2])
        inside = c >= 0 and r >= 0 and c < nbx and r < nby
        for b in (r * nbx + c if inside else nbx * nby, nbx * nby):  # the point's bucket, the large regions'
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
            if not inside:
                break
    for i in range(geometry32.shape[0]):
        best = max(best, _grid_cost(x, y, grids32, geometry32, i, min_cost32))
    for i in range(geometry64.shape[0]):
        best = max(best, _grid_cost(x, y, grids64, geometry64, i, min_cost64))
    return default_cost if best < 0 else best


@jit
def costs_at_points(xs, ys, out, default_cost, region_cost, region_box, region_rings, ring_vertices, vx, vy,
                    bucket, bucket_start, bucket_regions, grids32, grids64, geometry32, geometry64, min_cost32,
                    min_cost64):
    """:func:`cost_at_point` of each point into ``out``; returns how many are NaN (ask shapely)."""
    unsure = 0
    for i in range(len(xs)):
        out[i] = cost_at_point(xs[i], ys[i], default_cost, region_cost, region_box, region_rings, ring_vertices,
                               vx, vy, bucket, bucket_start, bucket_regions, grids32, grids64, geometry32,
                               geometry64, min_cost32, min_cost64)
        if out[i] != out[i]:
            unsure += 1
    return unsure


@jit
def segments_blocked(x0, y0, x1, y1, bounds, padded, geometry):
    """Whether any segment (x0, y0)-(x1, y1) [m], each at most one raster cell long, leaves the
    bounds or touches a true raster cell (:func:`polyline_blocked` of each)."""
    px = np.empty(2)
    py = np.empty(2)
    for i in range(len(x0)):
        px[0], py[0], px[1], py[1] = x0[i], y0[i], x1[i], y1[i]
        if polyline_blocked(px, py, 2, bounds, padded, geometry):
            return True
    return False


@jit
def points_blocked(xs, ys, bounds, clear_flags, clear_grid, padded, geometry, polygons):
    """Whether a point [m] leaves the bounds or, outside the clear cells of ``clear_grid``
    (origin x, origin y, cell [m], columns, rows), lies in a true raster cell: 1 yes, 0 no, -1
    when a point outside the clear cells must also be tested against obstacle ``polygons`` (by
    shapely; the rule of :meth:`.world.World.blocked_points`)."""
    unsure = False
    cnx, cny = int(clear_grid[3]), int(clear_grid[4])
    for i in range(len(xs)):
        x, y = xs[i], ys[i]
        if not (x >= bounds[0] and x <= bounds[2] and y >= bounds[1] and y <= bounds[3]):
            return 1
        col = math.floor((x - clear_grid[0]) / clear_grid[2])
        row = math.floor((y - clear_grid[1]) / clear_grid[2])
        if 0 <= col < cnx and 0 <= row < cny and clear_flags[row * cnx + col] == 1:
            continue
        if _in_rasters(x, y, padded, geometry):
            return 1
        if polygons:
            unsure = True
    return -1 if unsure else 0


@jit
def _block_sum(a, lo, n):
    """numpy's pairwise sum of a block of n <= 128 values."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r = np.empty(8)
    for j in range(8):
        r[j] = a[lo + j]
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


#: numpy before 2.0 reduces a long array in buffers of 8,192 values, added one after the other;
#: numpy 2 sums it whole.  Read when the kernel is compiled (the cache is per numpy version).
_NUMPY_BUFFER = 8192 if int(np.__version__.split(".")[0]) < 2 else 0


@jit
def pairwise_sum(a, lo, n):
    """numpy's sum of ``a[lo:lo + n]`` for a contiguous float64 array, so that a compiled total
    rounds as ``ndarray.sum``: its pairwise summation (:func:`_tree_sum`), buffer by buffer on
    numpy 1."""
    if _NUMPY_BUFFER and n > _NUMPY_BUFFER:
        total = 0.0
        for first in range(lo, lo + n, _NUMPY_BUFFER):
            total += _tree_sum(a, first, min(_NUMPY_BUFFER, lo + n - first))
        return total
    return _tree_sum(a, lo, n)


@jit
def _tree_sum(a, lo, n):
    """numpy's pairwise summation of ``a[lo:lo + n]`` (blocks of 128, eight accumulators, halves
    cut at a multiple of 8).  Its recursion runs on an explicit stack: numba's cache cannot reload
    a recursive function (it segfaulted here)."""
    if n <= 128:
        return _block_sum(a, lo, n)
    starts = np.empty(128, dtype=np.int64)
    sizes = np.empty(128, dtype=np.int64)
    split = np.zeros(128, dtype=np.bool_)
    values = np.empty(128)
    top, count = 0, 0
    starts[0], sizes[0] = lo, n
    while top >= 0:
        size = sizes[top]
        if size <= 128:
            values[count] = _block_sum(a, starts[top], size)
            count += 1
            top -= 1
        elif not split[top]:
            split[top] = True
            half = size // 2
            half -= half % 8
            first = starts[top]
            # The right half below the left, so that the left is summed first.
            starts[top + 1], sizes[top + 1], split[top + 1] = first + half, size - half, False
            starts[top + 2], sizes[top + 2], split[top + 2] = first, half, False
            top += 2
        else:  # both halves summed: left + right, as numpy adds them
            values[count - 2] = values[count - 2] + values[count - 1]
            count -= 1
            top -= 1
    return values[0]


@jit
def _clear(x, y, flags, grid):
    col = math.floor((x - grid[0]) / grid[2])
    row = math.floor((y - grid[1]) / grid[2])
    return 0 <= col < int(grid[3]) and 0 <= row < int(grid[4]) and flags[row * int(grid[3]) + col] == 1


@jit
def path_cost(poses, length, directions, reverse_factor, cusp, stride, bounds, clear_flags, clear_grid,
              piece_flags, piece_grid, padded, raster_geometry, flat_costs, flat_grid, uniform, default_cost,
              region_cost,
              region_box, region_rings, ring_vertices, vx, vy, bucket, bucket_start, bucket_regions, grids32,
              grids64, geometry32, geometry64, min_cost32, min_cost64):
    """Cost of the path through (M >= 2, 3) ``poses`` [normalised m], inf when it collides, for a
    point robot among rasters: :meth:`.connections.ConnectionChecker.cost` step for step (a coarse
    look at every ``stride``-th sample, then the pieces near an obstacle, then length x the cost
    at each chord's midpoint).  ``length`` NaN: no exact length to scale to; ``directions`` empty:
    forward throughout.  NaN when a midpoint lies within EDGE_EPS of a terrain region's edge."""
    m = poses.shape[0]
    for i in range(m):
        x, y = poses[i, 0], poses[i, 1]
        if not (x >= bounds[0] and x <= bounds[2] and y >= bounds[1] and y <= bounds[3]):
            return math.inf
    px = np.empty(2)
    py = np.empty(2)
    for i in range(0, m, stride):
        px[0], py[0] = poses[i, 0], poses[i, 1]
        if not _clear(px[0], py[0], clear_flags, clear_grid) and polyline_blocked(px, py, 1, bounds, padded,
                                                                                  raster_geometry):
            return math.inf
    clear_prev = _clear(poses[0, 0], poses[0, 1], piece_flags, piece_grid)
    for i in range(m - 1):
        clear_next = _clear(poses[i + 1, 0], poses[i + 1, 1], piece_flags, piece_grid)
        if not (clear_prev or clear_next):
            px[0], py[0], px[1], py[1] = poses[i, 0], poses[i, 1], poses[i + 1, 0], poses[i + 1, 1]
            if polyline_blocked(px, py, 2, bounds, padded, raster_geometry):
                return math.inf
        clear_prev = clear_next
    lengths = np.empty(m - 1)
    for i in range(m - 1):
        chord = np.hypot(poses[i + 1, 0] - poses[i, 0], poses[i + 1, 1] - poses[i, 1])
        half = 0.5 * abs(poses[i + 1, 2] - poses[i, 2])
        lengths[i] = chord * half / np.sin(half) if half > 1e-9 else chord
    if length == length:
        total = pairwise_sum(lengths, 0, m - 1)
        if total > 0:
            scale = length / total
            for i in range(m - 1):
                lengths[i] *= scale
    extra = 0.0
    if len(directions):
        changes = 0
        for i in range(m - 1):
            if directions[i] < 0:
                lengths[i] = lengths[i] * reverse_factor
            if i > 0 and directions[i] != directions[i - 1]:
                changes += 1
        extra = cusp * changes
    if uniform:
        return pairwise_sum(lengths, 0, m - 1) * default_cost + extra
    for i in range(m - 1):
        mx = 0.5 * (poses[i, 0] + poses[i + 1, 0])
        my = 0.5 * (poses[i, 1] + poses[i + 1, 1])
        t = math.nan
        col = math.floor((mx - flat_grid[0]) / flat_grid[2])
        row = math.floor((my - flat_grid[1]) / flat_grid[2])
        if 0 <= col < int(flat_grid[3]) and 0 <= row < int(flat_grid[4]):
            t = flat_costs[row * int(flat_grid[3]) + col]
        if t != t:
            t = cost_at_point(mx, my, default_cost, region_cost, region_box, region_rings, ring_vertices, vx, vy,
                              bucket, bucket_start, bucket_regions, grids32, grids64, geometry32, geometry64,
                              min_cost32, min_cost64)
            if t != t:
                return math.nan
        lengths[i] = t * lengths[i]
    return pairwise_sum(lengths, 0, m - 1) + extra


@jit
def primitive_edges(m, x, y, rel, lengths, factors, mid, edges, scale, default_cost, region_cost, region_box,
                    region_rings, ring_vertices, vx, vy, bucket, bucket_start, bucket_regions, grids32, grids64,
                    geometry32, geometry64, min_cost32, min_cost64):
    """Integer cost (``scale`` per normalised m, rounded up; -1 impassable) of each primitive from
    the state (x [m], y [m], heading index m) into ``edges``: its length x the mean cost at its
    chords' midpoints, as :meth:`.collision.EdgeCost.primitives` computes it (numpy's pairwise
    mean).  False when a midpoint lies on a region's edge (the Python rule decides then).  One
    call per state: a call passing the terrain's arrays costs ~0.1 us, per midpoint too much."""
    n_samples = rel.shape[2]
    for a in range(rel.shape[1]):
        for j in range(n_samples - 1):
            # The midpoint of each chord, from the absolute samples (as numpy rounds them).
            mx = 0.5 * ((rel[m, a, j + 1, 0] + x) + (rel[m, a, j, 0] + x))
            my = 0.5 * ((rel[m, a, j + 1, 1] + y) + (rel[m, a, j, 1] + y))
            mid[j] = cost_at_point(mx, my, default_cost, region_cost, region_box, region_rings, ring_vertices,
                                   vx, vy, bucket, bucket_start, bucket_regions, grids32, grids64, geometry32,
                                   geometry64, min_cost32, min_cost64)
            if mid[j] != mid[j]:
                return False
        v = lengths[a] * (_block_sum(mid, 0, n_samples - 1) / (n_samples - 1))
        edges[a] = math.ceil(v * factors[a] * scale) if math.isfinite(v) else -1
    return True


@jit
def mark_raster_cells(values, origin_x, origin_y, res, marked, mask_x, mask_y, mask_cell):
    """Mark in ``marked`` (ny, nx) every coarse cell (corner ``mask_x``, ``mask_y``, edge
    ``mask_cell`` [m]) that overlaps the closed box of a true cell of ``values`` (origin, cell
    ``res`` [m]): :meth:`.grids.CoarseMask.mark_raster`'s boxes, cell for cell, without the index
    arrays of every true cell."""
    ny, nx = marked.shape
    for row in range(values.shape[0]):
        y0 = origin_y + row * res
        r0 = min(max(math.floor((y0 - mask_y) / mask_cell), 0), ny - 1)
        r1 = min(max(math.floor((y0 + res - mask_y) / mask_cell), 0), ny - 1)
        for col in range(values.shape[1]):
            if not values[row, col]:
                continue
            x0 = origin_x + col * res
            c0 = min(max(math.floor((x0 - mask_x) / mask_cell), 0), nx - 1)
            c1 = min(max(math.floor((x0 + res - mask_x) / mask_cell), 0), nx - 1)
            for r in range(r0, r1 + 1):
                for c in range(c0, c1 + 1):
                    marked[r, c] = True


@jit
def sampled_segments_blocked(x0, y0, x1, y1, frac, blocked, padded, geometry):
    """Set ``blocked[i]`` where segment i, sampled at the fractions ``frac`` of its length, has a
    sample in a true raster cell (:meth:`.world.World.blocked_segments`' raster test)."""
    for i in range(len(x0)):
        if blocked[i]:
            continue
        dx, dy = x1[i] - x0[i], y1[i] - y0[i]
        for j in range(len(frac)):
            if _in_rasters(x0[i] + frac[j] * dx, y0[i] + frac[j] * dy, padded, geometry):
                blocked[i] = True
                break
