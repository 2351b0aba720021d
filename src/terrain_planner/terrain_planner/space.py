"""The search space of one resolution level: the (x, y, theta) cell grid and the goal region.

The search keeps one state per cell of a :class:`CellGrid` (and direction of arrival), the
wavefront heuristics grow over the same cells, and both stop in a :class:`GoalRegion`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .grids import cell_index, cell_indices
from .steering import wrap_angle
from .vehicle import Lattice
from .world import World


@dataclass(frozen=True)
class CellGrid:
    """The (x, y, theta) cell grid of one resolution level.

    Parameters
    ----------
    origin : tuple of float
        Outer corner of cell (0, 0) (x [m], y [m]).
    dx : float
        Cell edge [m].
    nx, ny : int
        Cells along x and y.
    n_headings : int
        Heading layers; layer k is centred on heading k * 2 pi / n_headings [rad].
    """

    origin: tuple[float, float]
    dx: float
    nx: int
    ny: int
    n_headings: int

    @classmethod
    def for_world(cls, world: World, lattice: Lattice) -> "CellGrid":
        xmin, ymin, xmax, ymax = world.bounds
        dx = lattice.dx
        nx = max(1, math.ceil((xmax - xmin) / dx - 1e-9))
        ny = max(1, math.ceil((ymax - ymin) / dx - 1e-9))
        return cls((xmin, ymin), dx, nx, ny, lattice.n_headings)

    @property
    def size(self) -> int:
        """Number of (x, y, theta) nodes."""
        return self.nx * self.ny * self.n_headings

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates along x (nx,) and y (ny,) [m]."""
        return (self.origin[0] + (np.arange(self.nx) + 0.5) * self.dx,
                self.origin[1] + (np.arange(self.ny) + 0.5) * self.dx)

    def cell_of(self, x, y):
        """Column and row of positions [m] (clipped into the grid)."""
        ix = np.clip(cell_indices(x, self.origin[0], self.dx), 0, self.nx - 1)
        iy = np.clip(cell_indices(y, self.origin[1], self.dx), 0, self.ny - 1)
        return ix, iy

    def flat_cell_function(self):
        """A fast ``f(x, y) -> row-major cell`` for one position [m], clipped as :meth:`cell_of` (the search's call).

        The rule is :func:`.grids.cell_index`, written out here with the grid's numbers bound, because the
        search calls it four times per expanded state.
        """
        x0, y0 = self.origin
        dx, nx, ny = self.dx, self.nx, self.ny
        floor = math.floor

        def flat_cell(x: float, y: float) -> int:
            ix = floor((x - x0) / dx)
            iy = floor((y - y0) / dx)
            return (iy if 0 <= iy < ny else (0 if iy < 0 else ny - 1)) * nx + \
                (ix if 0 <= ix < nx else (0 if ix < 0 else nx - 1))
        return flat_cell

    def heading_layer(self, theta):
        """Nearest heading layer of a heading [rad]."""
        k = np.rint(np.asarray(theta) * self.n_headings / (2 * math.pi)).astype(np.int64)
        return k % self.n_headings


@dataclass(frozen=True)
class GoalRegion:
    """Where the search may stop.

    Parameters
    ----------
    x, y : float
        Centre [m].
    half_width : float
        The region is the square |x' - x| <= half_width, |y' - y| <= half_width [m].
    heading : float or None
        Required heading [rad], or None for any heading.
    heading_tolerance : float
        Allowed heading error when ``heading`` is set [rad].
    """

    x: float
    y: float
    half_width: float
    heading: float | None = None
    heading_tolerance: float = math.pi / 4

    def contains(self, x, y, theta=None):
        """Whether states lie in the region (vectorised)."""
        inside = (np.abs(np.asarray(x) - self.x) <= self.half_width) & \
                 (np.abs(np.asarray(y) - self.y) <= self.half_width)
        if self.heading is not None and theta is not None:
            err = np.abs(wrap_angle(np.asarray(theta) - self.heading))
            inside &= err <= self.heading_tolerance + 1e-9
        return inside

    def cell_ranges(self, grid: CellGrid) -> tuple[slice, slice]:
        """Rows and columns of the cells the region overlaps."""
        ix0, iy0 = grid.cell_of(self.x - self.half_width, self.y - self.half_width)
        ix1, iy1 = grid.cell_of(self.x + self.half_width, self.y + self.half_width)
        return slice(int(iy0), int(iy1) + 1), slice(int(ix0), int(ix1) + 1)

    def seed_ranges(self, grid: CellGrid) -> tuple[slice, slice]:
        """Rows and columns of the cells a wavefront grows from.

        The cells whose centre lies in the region, or the cell holding the goal
        when no centre does.  With the default region (one cell wide) this is a
        single cell, the paper's wavefront goal, which makes the heuristic exact
        along a straight approach.
        """
        def axis(centre: float, origin: float, n: int) -> slice:
            lo = math.ceil((centre - self.half_width - origin) / grid.dx - 0.5)
            hi = math.floor((centre + self.half_width - origin) / grid.dx - 0.5)
            lo, hi = max(lo, 0), min(hi, n - 1)
            if lo > hi:
                lo = hi = min(max(cell_index(centre, origin, grid.dx), 0), n - 1)
            return slice(lo, hi + 1)
        return (axis(self.y, grid.origin[1], grid.ny), axis(self.x, grid.origin[0], grid.nx))

    def heading_layers(self, grid: CellGrid) -> np.ndarray:
        """Heading layers a goal state may end in."""
        layers = np.arange(grid.n_headings)
        if self.heading is None:
            return layers
        centre = layers * 2 * math.pi / grid.n_headings
        err = np.abs(wrap_angle(centre - self.heading))
        return layers[err <= self.heading_tolerance + math.pi / grid.n_headings + 1e-9]
