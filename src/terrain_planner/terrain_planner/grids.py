"""Axis-aligned raster layers (occupancy, cost grids) in world coordinates.

A layer follows the ROS OccupancyGrid convention: ``data[row, col]`` with row 0
at the origin's y and the origin at the outer corner of cell (0, 0).  Lookups
are always by world position, so layers of different resolution and origin
combine freely.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput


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
        col = np.floor((np.asarray(xs) - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((np.asarray(ys) - self.origin[1]) / self.resolution).astype(np.int64)
        return col, row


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
        if values.shape != (geometry.height, geometry.width):
            raise InvalidInput(
                f"grid data has shape {values.shape}, expected (height, width) = "
                f"({geometry.height}, {geometry.width})")
        self.geometry = geometry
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
