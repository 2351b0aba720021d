"""Axis-aligned raster layers (occupancy, cost grids) in world coordinates.

A layer follows the ROS OccupancyGrid convention: ``data[row, col]`` with row 0
at the origin's y and the origin at the outer corner of cell (0, 0).  Lookups
are always by world position, so layers of different resolution and origin
combine freely.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInput
from .kernels.geometry import mark_raster_cells


# World-to-cell indexing lives here and only here: floor((value - origin) / cell).  Python's
# ``a // b`` can differ from it by one cell near edges, which once let a state skip its sweep.
def cell_index(value: float, origin: float, cell: float) -> int:
    """Index of the cell of edge ``cell`` [m] holding a coordinate ``value`` [m] (may be out of range)."""
    return math.floor((value - origin) / cell)


def cell_indices(values, origin: float, cell: float) -> np.ndarray:
    """:func:`cell_index` of an array of coordinates [m], as int64."""
    return np.floor((np.asarray(values, dtype=float) - origin) / cell).astype(np.int64)


@dataclass(frozen=True)
class GridGeometry:
    """Where a raster lies in the world.

    Parameters
    ----------
    width, height : int
        Number of columns and rows [cells].
    resolution : float
        Cell edge length [m/cell], > 0.
    origin : tuple of float
        World position of the outer corner of cell (0, 0) (x [m], y [m]).
    """

    width: int
    height: int
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not (isinstance(self.width, (int, np.integer)) and isinstance(self.height, (int, np.integer))
                and self.width > 0 and self.height > 0):
            raise InvalidInput(f"grid size must be positive integers, got {self.width} x {self.height}")
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise InvalidInput(f"grid resolution must be a finite number > 0 m/cell, got {self.resolution}")
        if len(self.origin) != 2 or not all(math.isfinite(v) for v in self.origin):
            raise InvalidInput(f"grid origin must be two finite numbers [m], got {self.origin}")

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Extent (xmin, ymin, xmax, ymax) [m]."""
        x0, y0 = self.origin
        return (x0, y0, x0 + self.width * self.resolution, y0 + self.height * self.resolution)

    def cell_of(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Column and row of world points (may lie outside the grid)."""
        return (cell_indices(xs, self.origin[0], self.resolution),
                cell_indices(ys, self.origin[1], self.resolution))

    def check_shape(self, values, what: str) -> None:
        """Raise InvalidInput unless ``values`` is (height, width) [cells]."""
        shape = np.shape(values)
        if shape != (self.height, self.width):
            raise InvalidInput(f"{what} has shape {shape}, expected (height, width) = ({self.height}, {self.width})")


class Raster:
    """A 2-D array of values sampled by world position.

    Parameters
    ----------
    values : numpy.ndarray
        (height, width) array, row 0 at the origin's y.
    geometry : GridGeometry
        Placement of the array in the world.
    outside : scalar
        Value reported for points outside the array.
    """

    def __init__(self, values: np.ndarray, geometry: GridGeometry, outside) -> None:
        geometry.check_shape(values, "grid data")
        self.geometry = geometry
        self.values = values
        self.outside = outside
        # A one-cell border holding `outside` lets a clipped index answer
        # every out-of-grid lookup without a mask.
        self._padded = np.pad(values, 1, constant_values=outside)

    def at(self, xs, ys) -> np.ndarray:
        """Values at world points (x [m], y [m])."""
        col, row = self.geometry.cell_of(xs, ys)
        g = self.geometry
        return self._padded[np.clip(row + 1, 0, g.height + 1), np.clip(col + 1, 0, g.width + 1)]

    def any_on_polylines(self, points: np.ndarray) -> np.ndarray:
        """Whether each polyline touches a true cell (boolean rasters only).

        Parameters
        ----------
        points : numpy.ndarray
            (m, n, 2) vertices of m polylines [m].  Consecutive vertices must be
            at most one cell apart, so that each segment crosses at most one
            row and one column boundary.

        Returns
        -------
        numpy.ndarray
            (m,) bool.  Each segment tests the cells of both ends and the two
            corner cells between them, which covers every cell the segment
            passes through (conservative only at exact corner crossings).
        """
        g = self.geometry
        col, row = g.cell_of(points[..., 0], points[..., 1])
        col = np.clip(col + 1, 0, g.width + 1)
        row = np.clip(row + 1, 0, g.height + 1)
        grid = self._padded
        hit = grid[row, col].any(axis=-1)
        hit |= grid[row[:, :-1], col[:, 1:]].any(axis=-1)
        hit |= grid[row[:, 1:], col[:, :-1]].any(axis=-1)
        return hit


class CoarseMask:
    """A coarse boolean grid over a world's bounds, marked where something might be.

    The search asks one question per expanded state: is there anything
    (an obstacle, a terrain region) within one action's reach of it?  Marking
    every coarse cell that overlaps such a thing, then growing the marks by the
    reach, answers it with one lookup.  Marks are conservative: a cell is
    marked if it *might* overlap, so an unmarked answer is exact.

    Parameters
    ----------
    bounds : tuple of float
        (xmin, ymin, xmax, ymax) of the world [m].
    cell : float
        Coarse cell edge [m], > 0.
    """

    def __init__(self, bounds, cell: float) -> None:
        xmin, ymin, xmax, ymax = bounds
        self.origin = (float(xmin), float(ymin))
        self.cell = float(cell)
        self.nx = max(1, math.ceil((xmax - xmin) / cell))
        self.ny = max(1, math.ceil((ymax - ymin) / cell))
        self.marked = np.zeros((self.ny, self.nx), dtype=bool)
        # The last column and row may reach past the bounds, where nothing may go.
        if self.origin[0] + self.nx * cell > xmax:
            self.marked[:, -1] = True
        if self.origin[1] + self.ny * cell > ymax:
            self.marked[-1, :] = True

    @classmethod
    def for_reach(cls, bounds, reach: float, max_cells: int = 1_000_000, divisions: int = 8) -> "CoarseMask":
        """A mask with cells ``reach / divisions`` [m] (an eighth by default), and no more than
        about ``max_cells``.

        Every mask made for the same bounds, reach and divisions has the same
        cells, so the search finds a state's cell once for all of them.
        """
        xmin, ymin, xmax, ymax = bounds
        area = max((xmax - xmin) * (ymax - ymin), 0.0)
        return cls(bounds, max(reach / divisions, math.sqrt(area / max_cells)))

    def _span(self, lo: np.ndarray, hi: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
        """Coarse index range [first, last] covering closed intervals [lo, hi] [m]."""
        n = self.nx if axis == 0 else self.ny
        first = cell_indices(lo, self.origin[axis], self.cell)
        last = cell_indices(hi, self.origin[axis], self.cell)
        return np.clip(first, 0, n - 1), np.clip(last, 0, n - 1)

    def mark_boxes(self, x0, y0, x1, y1) -> None:
        """Mark every coarse cell overlapping the closed boxes [x0, x1] x [y0, y1] [m].

        Boxes may be larger than a coarse cell (a 1 m cost grid under a 5 cm
        mask): every cell of each box's span is marked, one offset at a time.
        """
        c0, c1 = self._span(np.asarray(x0, float), np.asarray(x1, float), 0)
        r0, r1 = self._span(np.asarray(y0, float), np.asarray(y1, float), 1)
        if not c0.size:
            return
        for dr in range(int((r1 - r0).max()) + 1):
            for dc in range(int((c1 - c0).max()) + 1):
                self.marked[np.minimum(r0 + dr, r1), np.minimum(c0 + dc, c1)] = True

    def mark_geometry(self, geometry) -> None:
        """Mark every coarse cell that a shapely geometry touches.

        Lines mark the cells along them; polygons their boundary's cells and
        the cells whose centre lies inside.  Work grows with the boundary's
        length and each part's own box, not with the whole geometry's box.
        """
        import shapely

        if geometry is None or geometry.is_empty:
            return
        for part in shapely.get_parts(geometry):
            if isinstance(part, shapely.Polygon):
                for ring in [part.exterior, *part.interiors]:
                    self._mark_line(ring)
                x0, y0, x1, y1 = part.bounds
                c0, c1 = (int(v) for v in self._span(np.array(x0), np.array(x1), 0))
                r0, r1 = (int(v) for v in self._span(np.array(y0), np.array(y1), 1))
                cols, rows = np.meshgrid(np.arange(c0, c1 + 1), np.arange(r0, r1 + 1))
                cx = self.origin[0] + (cols + 0.5) * self.cell
                cy = self.origin[1] + (rows + 0.5) * self.cell
                self.marked[rows, cols] |= shapely.intersects_xy(part, cx, cy)
            else:  # a line, ring or point
                self._mark_line(part)

    def mark_lines(self, lines, check=None, points_per_check: int = 150_000) -> None:
        """Mark the cells that an array of shapely lines (or any geometries' outlines) passes through.

        Vectorised over the lines: each is cut into pieces of at most one
        cell, whose ends mark their cells; growing those marks by one cell
        covers the cells a piece cuts through between its ends (a piece of at
        most a cell crosses at most one row and one column boundary).

        Parameters
        ----------
        lines : numpy.ndarray
            Line geometries (LineString, LinearRing, their multi-parts).
        check : callable, optional
            Called between batches of about ``points_per_check`` points;
            raises to stop.
        """
        import shapely
        from scipy import ndimage

        lines = np.asarray(lines, dtype=object).reshape(-1)
        if not lines.size:
            return
        # Points each line will have once cut, to batch the work.
        estimate = np.cumsum(shapely.length(lines) / self.cell + shapely.get_num_coordinates(lines) + 1)
        hits = np.zeros((self.ny, self.nx), dtype=bool)
        start = 0
        while start < len(lines):
            if check is not None:
                check()
            done = estimate[start - 1] if start else 0.0
            stop = max(start + 1, int(np.searchsorted(estimate, done + points_per_check, side="right")))
            pts = shapely.get_coordinates(shapely.segmentize(lines[start:stop], self.cell))
            col = np.clip(cell_indices(pts[:, 0], self.origin[0], self.cell), 0, self.nx - 1)
            row = np.clip(cell_indices(pts[:, 1], self.origin[1], self.cell), 0, self.ny - 1)
            hits[row, col] = True
            start = stop
        self.marked |= ndimage.maximum_filter(hits.view(np.uint8), size=3, mode="constant").view(bool)

    def _mark_line(self, line) -> None:
        """Mark the cells a line passes through (and their neighbours, for corner cuts)."""
        import shapely

        if line.is_empty:
            return
        pts = shapely.get_coordinates(shapely.segmentize(line, self.cell / 2))
        col = cell_indices(pts[:, 0], self.origin[0], self.cell)
        row = cell_indices(pts[:, 1], self.origin[1], self.cell)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                self.marked[np.clip(row + dr, 0, self.ny - 1), np.clip(col + dc, 0, self.nx - 1)] = True

    def mark_raster(self, values: np.ndarray, geometry: GridGeometry, outside: bool) -> None:
        """Mark coarse cells overlapping a true raster cell.

        With ``outside`` true, the world beyond the raster counts as marked too.
        """
        # Compiled: the closed box of every true cell, as mark_boxes would mark it.
        mark_raster_cells(np.ascontiguousarray(values).view(np.uint8), float(geometry.origin[0]),
                          float(geometry.origin[1]), float(geometry.resolution), self.marked, self.origin[0],
                          self.origin[1], self.cell)
        if outside:
            gx0, gy0, gx1, gy1 = geometry.bounds
            xs = self.origin[0] + np.arange(self.nx + 1) * self.cell
            ys = self.origin[1] + np.arange(self.ny + 1) * self.cell
            out_x = (xs[:-1] < gx0) | (xs[1:] > gx1)
            out_y = (ys[:-1] < gy0) | (ys[1:] > gy1)
            self.marked |= out_x[None, :] | out_y[:, None]

    def clear_within(self, reach: float) -> "ClearMap":
        """Where nothing marked lies within ``reach`` [m] of any point of a cell.

        Beyond the bounds counts as marked, so a clear cell's reach also stays
        inside the world.
        """
        # ceil(reach / cell) cells would do in exact arithmetic; one more absorbs the rounding of
        # positions near cell edges (x + offset, origin + c * res) wherever it may fall.
        r = math.ceil(reach / self.cell) + 1
        padded = np.pad(self.marked, r, constant_values=True)
        from scipy import ndimage

        grown = ndimage.maximum_filter(padded.view(np.uint8), size=2 * r + 1, mode="nearest")[r:-r, r:-r]
        return ClearMap(self.origin, self.cell, self.nx, self.ny, (grown == 0).ravel().tobytes())


@dataclass(frozen=True)
class CoarseLookup:
    """A coarse grid answering one value per cell from pure Python, for the search loop.

    Attributes
    ----------
    origin : tuple of float
        Corner of cell (0, 0) [m].
    cell : float
        Cell edge [m].
    nx, ny : int
        Cells along x and y.
    """

    origin: tuple[float, float]
    cell: float
    nx: int
    ny: int

    def index(self, x: float, y: float) -> int:
        """Row-major index of the cell holding a point [m], or -1 outside the grid."""
        col = cell_index(x, self.origin[0], self.cell)
        row = cell_index(y, self.origin[1], self.cell)
        return row * self.nx + col if 0 <= col < self.nx and 0 <= row < self.ny else -1


@dataclass(frozen=True)
class ClearMap(CoarseLookup):
    """Answer of :meth:`CoarseMask.clear_within`.

    Attributes
    ----------
    flags : bytes
        One byte per cell, 1 = clear (bytes index fast from Python).
    """

    flags: bytes = b""

    def is_clear(self, x: float, y: float) -> bool:
        """Whether the point's cell is clear (False outside the grid)."""
        i = self.index(x, y)
        return i >= 0 and self.flags[i] == 1

    def clear_at(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """:meth:`is_clear` of many points [m] at once (same flooring, False outside)."""
        col = cell_indices(xs, self.origin[0], self.cell)
        row = cell_indices(ys, self.origin[1], self.cell)
        inside = (col >= 0) & (col < self.nx) & (row >= 0) & (row < self.ny)
        flags = np.frombuffer(self.flags, dtype=np.uint8)
        out = np.zeros(np.shape(col), dtype=bool)
        out[inside] = flags[row[inside] * self.nx + col[inside]] == 1
        return out


@dataclass(frozen=True)
class FlatCostMap(CoarseLookup):
    """Answer of :meth:`terrain.TerrainModel.flat_map`.

    Attributes
    ----------
    costs : array.array
        Per cell, the one normalised cost found everywhere within reach, or
        NaN where it may vary.
    """

    costs: array = field(default_factory=lambda: array("d"))

    def cost(self, x: float, y: float) -> float:
        """The cost all around a point, or NaN when it varies (or outside the grid)."""
        i = self.index(x, y)
        return self.costs[i] if i >= 0 else math.nan
