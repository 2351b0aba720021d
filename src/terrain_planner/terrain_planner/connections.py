"""Collision and terrain cost of a steering connection: a path given by its sampled poses.

The analytic expansion of the search and the path optimisation both try exact
connections (Dubins or continuous-curvature paths) between poses.  Both ask
this module the same two questions the search asks of its lattice actions,
with the same rules:

* **Collision.**  The connection is the polyline through its samples (at most
  the lattice's ``sample_spacing`` apart, and no further than the finest raster
  cell), tested against obstacle polygons exactly and against rasters cell by
  cell, as :meth:`.world.World.blocked_polylines` tests an action.  A sample in
  a clear cell of the world's clearance map for one piece's length has no
  obstacle within that length of it, so the piece from it skips the exact
  test.  Before that, the samples about one reach apart are looked up
  as points: a connection through an obstacle is usually refused there, at a
  small fraction of the cost of the full test.
* **Cost.**  Each piece between consecutive samples costs its arc length times
  the terrain cost at its chord's midpoint: the integral of the normalised
  terrain cost, as the search costs an action.  The arc length of a piece is
  recovered from its chord and the heading change along it, which is exact on
  circular arcs and straights.
"""

from __future__ import annotations

import math

import numpy as np

from .collision import Collision, EdgeCost
from .errors import InvalidInput
from .kernels.geometry import pack_rasters, pack_terrain, path_cost, points_blocked
from .steering import SteeringPath
from .vehicle import MotionModel
from .world import World


_NO_DIRECTIONS = np.zeros(0, dtype=np.int64)


def piece_lengths(poses: np.ndarray) -> np.ndarray:
    """Arc length of each piece between consecutive poses [m].

    Parameters
    ----------
    poses : numpy.ndarray
        (M, 3) poses (x [m], y [m], theta [rad]) with continuous (unwrapped)
        headings, sampled along arcs and straights.

    Returns
    -------
    numpy.ndarray
        (M - 1,) lengths: chord x (dtheta / 2) / sin(dtheta / 2).
    """
    chord = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    half = 0.5 * np.abs(np.diff(poses[:, 2]))
    safe = np.where(half > 1e-9, half, 1.0)
    return np.where(half > 1e-9, chord * safe / np.sin(safe), chord)


class ConnectionChecker:
    """Answers "is this connection free, and what does it cost?" for one world and level.

    Parameters
    ----------
    world : World
    reach : float
        The level's action length [m]: the clearance and flat-cost maps of
        that reach (which the search has already built) serve here too.
    spacing : float
        Largest gap between samples of a connection [m]: the lattice's
        ``sample_spacing``, already fitted to the finest raster cell; <= reach.
    footprint : FootprintChecker, optional
        Checks the robot's swept footprint between samples; a point robot
        without it.
    motion : MotionModel, optional
        Its ``reverse_penalty`` is the cost factor of pieces driven in
        reverse, its ``change_direction_penalty`` the cost of each cusp inside
        a connection [m]; without it, reversing costs nothing extra.
    check : callable, optional
        A planning budget's ``check``: building the flat-cost map (the first plan on a new terrain)
        calls it every few milliseconds and stops when it raises.
    """

    def __init__(self, world: World, reach: float, spacing: float, footprint=None,
                 motion: MotionModel | None = None, check=None) -> None:
        self.world = world
        self.reach = float(reach)
        self.spacing = float(spacing)
        self.footprint = footprint
        self.motion = motion
        # Read in every cost: plain floats, looked up once.
        self._reverse_factor = 1.0 if motion is None else motion.reverse_penalty
        self._cusp = 0.0 if motion is None else motion.change_direction_penalty
        #: The collision rule and the edge cost, the search's own (:mod:`.collision`).
        self.collision = Collision(world, footprint)
        self.clear = self.collision.clear_map(self.reach)
        self._clear_flags = np.frombuffer(self.clear.flags, dtype=np.uint8)
        self._clear_grid = np.array([*self.clear.origin, self.clear.cell, self.clear.nx, self.clear.ny], dtype=float)
        # Clear within one piece: optimised paths run close to obstacles, where the reach-wide map
        # is marked but this one, with cells of one piece (at most ~0.1 m), still spares most pieces
        # the exact test.
        self.piece_clear = self.collision.clear_map(self.spacing, cells_per_reach=1)
        if check is not None:  # each map may take milliseconds on a new world
            check()
        # Where one cost holds all around a cell (the search's flat-cost map), no point test is needed.
        self.edge_cost = EdgeCost(world, self.reach, check)
        self._compiled = None
        if footprint is None and world.obstacle_union is None and pack_terrain(world.terrain).compilable:
            # A point robot among rasters: the whole of cost() in one kernel call.
            rasters, flat = pack_rasters(world), self.edge_cost.flat
            grid = lambda m: np.array([*m.origin, m.cell, m.nx, m.ny], dtype=float)  # noqa: E731
            self._compiled = (
                rasters.bounds, self._clear_flags, self._clear_grid,
                np.frombuffer(self.piece_clear.flags, dtype=np.uint8), grid(self.piece_clear), rasters.padded,
                rasters.geometry, np.zeros(0) if flat is None else np.frombuffer(flat.costs, dtype=np.float64),
                np.zeros(5) if flat is None else grid(flat), self.edge_cost.uniform, self.edge_cost.default,
                *pack_terrain(world.terrain).arrays()[1:])
        #: Connections asked about, and how many were free [count].
        self.checked = 0
        self.free = 0

    def cost_of(self, connection: SteeringPath) -> tuple[np.ndarray, float]:
        """A connection's poses at this checker's spacing, (M, 3) [m, m, rad], and its cost
        (:meth:`cost`), penalties included when it drives in reverse."""
        samples = connection.sample(self.spacing)
        if connection.reverse_length > 0:
            return samples.poses, self.cost(samples.poses, connection.length, samples.directions)
        return samples.poses, self.cost(samples.poses, connection.length)

    def surely_blocked(self, connection: SteeringPath) -> bool:
        """A cheap first look: whether poses about a reach apart along it already hit an obstacle.

        False does not mean free (:meth:`cost` decides); it saves sampling a long connection
        finely when a coarse look suffices to refuse it.
        """
        if connection.length < 4 * self.reach or not self.collision.points_refuse:
            return False
        xy = connection.positions(self.reach)
        return self._any_point_blocked(xy[:, 0], xy[:, 1])

    def _any_point_blocked(self, xs: np.ndarray, ys: np.ndarray) -> bool:
        """Whether a point [m] is outside the bounds, or outside the clear cells and in an obstacle
        (compiled, :func:`.kernels.geometry.points_blocked`; shapely for obstacle polygons)."""
        rasters = pack_rasters(self.world)
        clear = self.clear
        verdict = points_blocked(np.ascontiguousarray(xs), np.ascontiguousarray(ys), rasters.bounds,
                                 self._clear_flags, self._clear_grid, rasters.padded, rasters.geometry,
                                 self.world.obstacle_union is not None)
        if verdict >= 0:
            return bool(verdict)
        near = ~clear.clear_at(xs, ys)
        return bool(self.world.blocked_points(xs[near], ys[near]).any())

    def cost(self, poses: np.ndarray, length: float | None = None, directions: np.ndarray | None = None) -> float:
        """Terrain cost of the path through ``poses`` [normalised m], or inf when it collides.

        Parameters
        ----------
        poses : numpy.ndarray
            (M, 3) samples (x [m], y [m], theta [rad], headings unwrapped),
            consecutive ones at most ``spacing`` apart.
        length : float, optional
            The path's exact length [m]: the pieces' lengths are scaled to it
            (on clothoids the chord-and-turn estimate is short by ~1e-7).
        directions : numpy.ndarray, optional
            (M - 1,) +1 / -1 per piece: reverse pieces cost the motion model's
            ``reverse_penalty`` times their terrain cost, and each change of
            direction its ``change_direction_penalty``.  Forward throughout when
            omitted.
        """
        self.checked += 1
        if len(poses) < 2:
            self.free += 1
            return 0.0
        if self._compiled is not None:
            if directions is not None and len(directions) != len(poses) - 1:
                raise InvalidInput(f"directions must be one per piece: {len(directions)} for {len(poses)} poses")
            total = path_cost(np.ascontiguousarray(poses, dtype=np.float64), math.nan if length is None else length,
                              _NO_DIRECTIONS if directions is None else np.ascontiguousarray(directions, dtype=np.int64),
                              self._reverse_factor, self._cusp, max(1, int(self.reach / self.spacing)), *self._compiled)
            if total == total:  # else a midpoint on a region's edge: the rules below, shapely's test
                self.free += total < math.inf
                return total
        xy = poses[:, :2]
        world = self.world
        if not world.inside_bounds(xy[:, 0], xy[:, 1]).all():
            return math.inf
        # A cheap refusal first: points about one reach apart that fall in an obstacle.
        stride = max(1, int(self.reach / self.spacing))
        coarse = xy[::stride]
        if self.collision.points_refuse and self._any_point_blocked(coarse[:, 0], coarse[:, 1]):
            return math.inf
        clear = self.piece_clear.clear_at(xy[:, 0], xy[:, 1])
        near = ~(clear[:-1] | clear[1:])  # a piece with either end in a clear cell is free
        if near.any() and self.collision.any_blocked(poses[:-1][near], poses[1:][near]):
            return math.inf
        lengths = piece_lengths(poses)
        if length is not None and lengths.sum() > 0:
            lengths *= length / lengths.sum()
        extra = 0.0
        if directions is not None:
            directions = np.asarray(directions)
            lengths = np.where(directions < 0, lengths * self._reverse_factor, lengths)
            extra = self._cusp * int(np.count_nonzero(directions[1:] != directions[:-1]))
        total = self.edge_cost.of_pieces(xy, lengths) + extra
        if total < math.inf:
            self.free += 1
        return total
