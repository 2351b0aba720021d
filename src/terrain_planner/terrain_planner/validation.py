"""An independent check that a path is drivable and collision-free.

Written apart from the planner on purpose: it uses none of the planner's
motion, lattice or collision code, only the path's own sample points and the
world's original inputs (obstacle polygons, occupancy values, bounds).  It
reports every violation it finds, not just the first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely


@dataclass(frozen=True)
class Violation:
    """One thing wrong with a path.

    Attributes
    ----------
    kind : str
        ``start``, ``goal``, ``gap``, ``reverse``, ``curvature``, ``bounds``,
        ``obstacle`` or ``occupied``.
    index : int
        Index of the path point where it occurs.
    detail : str
    """

    kind: str
    index: int
    detail: str


def _densify(points: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Points every ``spacing`` along the polyline, with the segment each came from."""
    seg = np.diff(points, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    counts = np.maximum(1, np.ceil(lengths / spacing).astype(int))
    owner = np.repeat(np.arange(len(seg)), counts)
    frac = np.concatenate([np.arange(c) / c for c in counts])
    dense = points[owner] + seg[owner] * frac[:, None]
    return np.vstack([dense, points[-1:]]), np.append(owner, len(seg) - 1)


def validate_path(path, start, goal, goal_half_width: float, min_radius: float, world,
                  max_gap: float = 0.11, sample_spacing: float = 0.01, occupied_threshold: int = 65,
                  allow_unknown: bool = True, goal_heading=None, goal_heading_tolerance=None,
                  radius_tolerance: float = 0.02) -> list[Violation]:
    """Check a densely sampled path.

    Parameters
    ----------
    path : numpy.ndarray
        (M, 3) points (x [m], y [m], theta [rad]) along the path.
    start : sequence of float
        (x [m], y [m], theta [rad]) the path must start at.
    goal : sequence of float
        (x [m], y [m]) centre of the goal square.
    goal_half_width : float
        Half-width of the goal square [m].
    min_radius : float
        Smallest allowed turning radius [m].
    world : World
        Only its original inputs are read: ``bounds``, ``obstacles`` and
        ``occupancy`` (values and geometry).
    max_gap : float
        Largest allowed distance between consecutive points [m].
    sample_spacing : float
        Spacing of the collision samples between points [m].
    occupied_threshold, allow_unknown
        How occupancy values are read (as the planner was told).
    goal_heading, goal_heading_tolerance : float, optional
        Required final heading and tolerance [rad].
    radius_tolerance : float
        Relative slack on the radius check, for the chord error of sampling.

    Returns
    -------
    list of Violation
        Empty when the path is valid.
    """
    path = np.asarray(path, dtype=float)
    out: list[Violation] = []
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] < 2:
        return [Violation("gap", 0, f"a path needs at least two (x, y) points, got shape {path.shape}")]
    xy = path[:, :2]
    if math.hypot(xy[0, 0] - start[0], xy[0, 1] - start[1]) > 1e-6:
        out.append(Violation("start", 0, f"path starts at {xy[0].round(4)}, not at the start {start[:2]}"))
    if path.shape[1] > 2 and abs(math.remainder(path[0, 2] - start[2], 2 * math.pi)) > 1e-6:
        out.append(Violation("start", 0, f"path starts with heading {path[0, 2]:.4f}, not {start[2]:.4f}"))
    end = xy[-1]
    if max(abs(end[0] - goal[0]), abs(end[1] - goal[1])) > goal_half_width + 1e-9:
        out.append(Violation("goal", len(xy) - 1,
                             f"path ends at {end.round(4)}, outside the goal square around {goal[:2]}"))
    if goal_heading is not None and path.shape[1] > 2:
        err = abs(math.remainder(path[-1, 2] - goal_heading, 2 * math.pi))
        if err > goal_heading_tolerance + 1e-9:
            out.append(Violation("goal", len(xy) - 1, f"final heading off by {err:.3f} rad"))

    step = np.diff(xy, axis=0)
    gaps = np.hypot(step[:, 0], step[:, 1])
    for i in np.flatnonzero(gaps > max_gap):
        out.append(Violation("gap", int(i), f"{gaps[i]:.3f} m between points {i} and {i + 1}"))
    if path.shape[1] > 2:
        # Forward only: each step goes the way the car faces (within the chord's half-angle).
        facing = step[:, 0] * np.cos(path[:-1, 2]) + step[:, 1] * np.sin(path[:-1, 2])
        for i in np.flatnonzero(facing < 0.5 * gaps - 1e-9):
            out.append(Violation("reverse", int(i), f"step {i} does not go the way the car faces"))
    # Turning radius of every three consecutive points: R = abc / (4 area).
    a = gaps[:-1]
    b = gaps[1:]
    c = np.hypot(xy[2:, 0] - xy[:-2, 0], xy[2:, 1] - xy[:-2, 1])
    cross = np.abs(step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(cross > 1e-12, a * b * c / (2 * cross), np.inf)
    tight = (radius < min_radius * (1 - radius_tolerance)) & (np.minimum(a, b) > 1e-9)
    for i in np.flatnonzero(tight):
        out.append(Violation("curvature", int(i + 1),
                             f"turning radius {radius[i]:.3f} m < minimum {min_radius:.3f} m"))

    dense, owner = _densify(xy, sample_spacing)
    xmin, ymin, xmax, ymax = world.bounds
    outside = (dense[:, 0] < xmin) | (dense[:, 0] > xmax) | (dense[:, 1] < ymin) | (dense[:, 1] > ymax)
    for i in np.unique(owner[outside]):
        out.append(Violation("bounds", int(i), f"segment {i} leaves the bounds {world.bounds}"))
    for n, polygon in enumerate(world.obstacles):
        hit = shapely.intersects_xy(polygon, dense[:, 0], dense[:, 1])
        for i in np.unique(owner[hit]):
            out.append(Violation("obstacle", int(i), f"segment {i} enters obstacle polygon {n}"))
    occ = world.occupancy
    if occ is not None:
        g = occ.geometry
        col = np.floor((dense[:, 0] - g.origin[0]) / g.resolution).astype(int)
        row = np.floor((dense[:, 1] - g.origin[1]) / g.resolution).astype(int)
        inside = (col >= 0) & (col < g.width) & (row >= 0) & (row < g.height)
        values = np.full(len(dense), -1, dtype=int)
        values[inside] = np.asarray(occ.data)[row[inside], col[inside]]
        bad = values >= occupied_threshold
        if not allow_unknown:
            bad |= values < 0
        for i in np.unique(owner[bad]):
            out.append(Violation("occupied", int(i), f"segment {i} crosses an occupied map cell"))
    return out
