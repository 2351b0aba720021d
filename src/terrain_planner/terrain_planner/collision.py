"""One collision rule and one edge cost, for the search's primitives and the connections alike.

* **Collision** (:class:`Collision`): a point robot's motion is the polyline through its samples,
  tested against obstacle polygons exactly and rasters cell by cell
  (:meth:`.world.World.blocked_polylines`); a robot with a footprint sweeps its outline between
  samples (:class:`.footprint.FootprintChecker`, the lattice's primitives from per-heading sweeps
  built once).  Clearance maps widened by the footprint's reach spare the exact tests where
  nothing is near.
* **Edge cost** (:class:`EdgeCost`): each piece between consecutive samples costs its arc length
  times the terrain cost at its chord's midpoint, the integral of the normalised terrain cost;
  where the flat-cost map says one cost holds all around, that cost, with no point test.

The search (:func:`.search.astar`) and the connection checker
(:class:`.connections.ConnectionChecker`) both ask these two; they take arrays and give arrays
(or lists, for the search's inner loop), the seam where compiled kernels can replace them.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import shapely

from .grids import cell_indices
from .kernels.geometry import costs_at_points, pack_rasters, pack_terrain, segments_blocked
from .vehicle import Lattice
from .world import World


class Collision:
    """Whether motions of a robot (a point, or a footprint) hit an obstacle of one world.

    Parameters
    ----------
    world : World
    footprint : FootprintChecker, optional
        The robot's swept-footprint checker; a point robot (the paper's) without it.
    """

    def __init__(self, world: World, footprint=None) -> None:
        self.world = world
        self.footprint = footprint
        #: How far beyond its reference point the robot reaches [m] (0 for a point).
        self.margin = 0.0 if footprint is None else footprint.margin
        #: Whether a pose whose reference point is in an obstacle collides (the outline holds it).
        self.points_refuse = footprint is None or bool(
            shapely.Polygon(footprint.footprint.hull).covers(shapely.Point(0.0, 0.0)))

    def clear_map(self, reach: float, cells_per_reach: int = 8):
        """The world's clearance map for motions of ``reach`` [m], widened by :attr:`margin`."""
        return self.world.clear_map(reach, cells_per_reach=cells_per_reach, margin=self.margin)

    def blocked_pieces(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Whether the motion from each pose to the next is blocked.

        Parameters
        ----------
        starts, ends : numpy.ndarray
            (m, 3) poses (x [m], y [m], theta [rad], headings unwrapped), each piece short
            (at most a connection's sample spacing).

        Returns
        -------
        numpy.ndarray
            (m,) bool.
        """
        if self.footprint is not None:
            return self.footprint.blocked_paths(np.stack([starts, ends], axis=1))
        return self.world.blocked_polylines(np.stack([starts[:, :2], ends[:, :2]], axis=1))

    def any_blocked(self, starts: np.ndarray, ends: np.ndarray) -> bool:
        """Whether any of the motions of :meth:`blocked_pieces` is blocked: compiled for a point
        robot among rasters (:func:`.kernels.geometry.segments_blocked`), else that method's."""
        if self.footprint is None and self.world.obstacle_union is None:
            rasters = pack_rasters(self.world)
            return bool(segments_blocked(np.ascontiguousarray(starts[:, 0]), np.ascontiguousarray(starts[:, 1]),
                                         np.ascontiguousarray(ends[:, 0]), np.ascontiguousarray(ends[:, 1]),
                                         rasters.bounds, rasters.padded, rasters.geometry))
        return bool(self.blocked_pieces(starts, ends).any())

    def primitives(self, lattice: Lattice, sweeps=None) -> Callable[[int, float, float], list]:
        """``free(m, x, y)``: whether each primitive of the lattice from the state (x [m], y [m],
        heading index m) is collision-free, as a list of bool (the search's call).

        ``sweeps`` is ``footprint.primitive_sweeps(lattice.primitives)`` when the caller keeps it.
        """
        if self.footprint is not None:
            blocked = self.footprint.blocked_primitives
            table = self.footprint.primitive_sweeps(lattice.primitives) if sweeps is None else sweeps
            return lambda m, x, y: [not b for b in blocked(table, m, x, y)]
        polylines = self.world.blocked_polylines
        rel = lattice.primitives[:, :, :, :2]  # (K, A, n + 1, 2)
        return lambda m, x, y: (~polylines(rel[m] + (x, y))).tolist()


class EdgeCost:
    """Length times the terrain cost at the chord's midpoint, for one world and reach.

    Parameters
    ----------
    world : World
    reach : float
        The level's action length [m]: the flat-cost map of that reach (one per terrain, kept).
    check : callable, optional
        A planning budget's ``check``, called while the flat-cost map is built.
    """

    def __init__(self, world: World, reach: float, check=None) -> None:
        terrain = world.terrain
        self.terrain = terrain
        self.reach = float(reach)
        self.uniform = terrain.is_uniform
        self.default = terrain.default_cost
        #: Where one cost holds within ``reach`` of a cell, that cost (None on uniform terrain).
        self.flat = None if terrain.is_uniform else terrain.flat_map(world.bounds, self.reach, check)
        self._flat_costs = None if self.flat is None else np.frombuffer(self.flat.costs, dtype=np.float64)

    def of_pieces(self, xy: np.ndarray, lengths: np.ndarray) -> float:
        """Cost of a polyline [normalised m]: each piece's length times the cost at its chord's
        midpoint, summed (inf through impassable terrain).

        Parameters
        ----------
        xy : numpy.ndarray
            (M, 2) samples [m].
        lengths : numpy.ndarray
            (M - 1,) arc length of each piece [m] (penalty factors applied).
        """
        if self.uniform:
            return float(lengths.sum()) * self.default
        mid = 0.5 * (xy[:-1] + xy[1:])
        flat = self.flat
        col = cell_indices(mid[:, 0], flat.origin[0], flat.cell)
        row = cell_indices(mid[:, 1], flat.origin[1], flat.cell)
        inside = (col >= 0) & (col < flat.nx) & (row >= 0) & (row < flat.ny)
        t = np.full(len(mid), np.nan)
        t[inside] = self._flat_costs[row[inside] * flat.nx + col[inside]]
        varies = np.isnan(t)
        if varies.any():
            t[varies] = self.costs_at(mid[varies, 0], mid[varies, 1])
        return float((t * lengths).sum())

    def costs_at(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """:meth:`.terrain.TerrainModel.cost_at` of points [m], compiled
        (:func:`.kernels.geometry.costs_at_points`); the few within 1e-8 m of a region's edge by
        shapely."""
        packed = pack_terrain(self.terrain)
        if not packed.compilable:
            return self.terrain.cost_at(xs, ys)
        out = np.empty(len(xs))
        if costs_at_points(np.ascontiguousarray(xs), np.ascontiguousarray(ys), out, *packed.arrays()):
            unsure = np.isnan(out)
            out[unsure] = self.terrain.cost_at(xs[unsure], ys[unsure])
        return out

    def primitives(self, lattice: Lattice) -> Callable[[int, float, float], list]:
        """``costs(m, x, y)``: the terrain cost of each primitive of the lattice from a state
        [normalised m], as a list of float (inf where impassable; the search's call where the
        cost varies within reach).  A primitive's chords are of equal length, so its cost is its
        length times the mean of the costs at their midpoints."""
        rel = lattice.primitives[:, :, :, :2]  # (K, A, n + 1, 2)
        lengths = np.array(lattice.lengths)
        cost_near, reach = self.terrain.cost_near, self.reach

        def costs(m: int, x: float, y: float) -> list:
            pts = rel[m] + (x, y)
            mid = 0.5 * (pts[:, 1:] + pts[:, :-1])
            return (lengths * cost_near(mid[..., 0], mid[..., 1], x, y, reach).mean(axis=1)).tolist()
        return costs

