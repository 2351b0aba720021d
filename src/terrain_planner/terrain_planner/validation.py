"""An independent check that a path is drivable and collision-free.

Written apart from the planner on purpose: it imports none of the planner's
motion, lattice, raster or collision code (only numpy and shapely) and reads
nothing but the path's own points and the world's original inputs: bounds,
obstacle polygons, occupancy values and the terrain cost grid.  The path is
treated as the polyline through its points, and every segment is tested
exactly: against each polygon with shapely, and against grid layers cell by
cell (every cell the segment passes through, found from its grid-line
crossings).  It reports every violation it finds, not just the first.

Violation kinds
---------------
``malformed``
    Not an (M, 2) or (M, 3) array of at least two finite points.
``start``
    The first point (or its heading) is not the start.
``goal``
    The last point lies outside the goal square (or misses the goal heading).
``gap``
    Two consecutive points are further apart than ``max_gap``.
``reverse``
    A step goes against the way the car faces (it can only drive forward).
``heading``
    A point's heading disagrees with the direction of travel by more than an
    arc of the minimum radius allows.
``curvature``
    Three consecutive points turn tighter than the minimum radius.
``curvature_rate``
    (Only when ``max_curvature_rate`` is given.)  The curvature estimated
    from consecutive points changes faster per metre than it allows: a jump
    where an arc meets a straight, which a steering servo cannot follow.
``bounds``
    A segment leaves the world's bounds.
``obstacle``
    A segment touches an obstacle polygon.
``occupied``
    A segment passes through an occupied (or, with ``allow_unknown`` False,
    unknown) occupancy cell.
``impassable``
    A segment passes through a cost-grid cell of infinite cost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

KINDS = ("malformed", "start", "goal", "gap", "reverse", "heading", "curvature", "curvature_rate", "bounds",
         "obstacle", "occupied", "impassable")


@dataclass(frozen=True)
class Violation:
    """One thing wrong with a path.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    index : int
        Index of the path point (or of the segment from that point) where it
        occurs.
    detail : str
        What is wrong, with the numbers.
    """

    kind: str
    index: int
    detail: str


def _wrap(angle):
    """Angle(s) wrapped to [-pi, pi) [rad]."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _cells_crossed(xy: np.ndarray, origin, resolution: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every grid cell each polyline segment passes through.

    A segment is cut at each x and y grid line it crosses; the midpoint of
    every piece (and each end point) lies inside one cell it passes through,
    so together they name all of them (a segment that only touches a cell
    corner is not counted as entering the diagonal cell).

    Parameters
    ----------
    xy : numpy.ndarray
        (M, 2) polyline vertices [m].
    origin : tuple of float
        Outer corner of cell (0, 0) [m].
    resolution : float
        Cell edge [m].

    Returns
    -------
    segment, col, row : numpy.ndarray
        One entry per (segment, cell) sample; cells may repeat.
    """
    u = (xy - np.asarray(origin, dtype=float)) / resolution   # positions in cell units
    p0, p1 = u[:-1], u[1:]
    d = p1 - p0
    n_seg = len(d)
    pieces_seg = [np.arange(n_seg), np.arange(n_seg)]
    pieces_t = [np.zeros(n_seg), np.ones(n_seg)]
    for axis in (0, 1):
        lo = np.minimum(p0[:, axis], p1[:, axis])
        hi = np.maximum(p0[:, axis], p1[:, axis])
        first = np.floor(lo) + 1                        # first grid line strictly above lo
        count = np.maximum(0, np.ceil(hi) - first).astype(np.int64)   # lines strictly inside (lo, hi)
        if count.sum() == 0:
            continue
        seg = np.repeat(np.arange(n_seg), count)
        k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        line = first[seg] + k
        pieces_seg.append(seg)
        pieces_t.append((line - p0[seg, axis]) / d[seg, axis])
    seg = np.concatenate(pieces_seg)
    t = np.concatenate(pieces_t)
    order = np.lexsort((t, seg))
    seg, t = seg[order], t[order]
    same = seg[1:] == seg[:-1]
    mid_seg = seg[1:][same]
    mid_t = 0.5 * (t[1:][same] + t[:-1][same])
    all_seg = np.concatenate([seg, mid_seg])
    all_t = np.concatenate([t, mid_t])
    pts = p0[all_seg] + d[all_seg] * all_t[:, None]
    cells = np.floor(pts).astype(np.int64)
    return all_seg, cells[:, 0], cells[:, 1]


def _grid_segments(xy: np.ndarray, geometry, bad: np.ndarray, outside_bad: bool) -> np.ndarray:
    """Indices of the segments that pass through a ``bad`` cell of a grid layer."""
    seg, col, row = _cells_crossed(xy, geometry.origin, float(geometry.resolution))
    inside = (col >= 0) & (col < geometry.width) & (row >= 0) & (row < geometry.height)
    hit = np.full(len(seg), bool(outside_bad))
    hit[inside] = bad[row[inside], col[inside]]
    return np.unique(seg[hit])


def validate_path(path, start, goal, goal_half_width: float, min_radius: float, world,
                  max_gap: float = 0.11, occupied_threshold: int = 65, allow_unknown: bool = True,
                  goal_heading=None, goal_heading_tolerance: float = 0.0,
                  radius_tolerance: float = 0.02, max_curvature_rate: float | None = None,
                  curvature_tolerance: float = 0.05) -> list[Violation]:
    """Check a densely sampled path; return every violation found.

    Parameters
    ----------
    path : array_like
        (M, 3) points (x [m], y [m], theta [rad]) along the path, or (M, 2)
        points without headings (the heading checks are skipped then).
    start : sequence of float
        (x [m], y [m][, theta [rad]]) the path must start at.
    goal : sequence of float
        (x [m], y [m]) centre of the goal square.
    goal_half_width : float
        Half-width of the goal square [m].
    min_radius : float
        Smallest allowed turning radius [m].
    world : object
        Only these attributes are read: ``bounds`` (xmin, ymin, xmax, ymax)
        [m], ``obstacles`` (shapely polygons), ``occupancy`` (``data``
        (height, width) and ``geometry`` with ``width``, ``height``,
        ``resolution``, ``origin``; or None) and ``terrain.cost_grid``
        (``costs`` and ``geometry``; or None).  A planner ``World`` has them.
    max_gap : float
        Largest allowed distance between consecutive points [m].
    occupied_threshold : int
        Occupancy values >= this are obstacles (as the planner was told).
    allow_unknown : bool
        Whether unknown (-1) occupancy cells may be driven through.  Outside
        the occupancy grid counts as unknown.
    goal_heading : float, optional
        Required final heading [rad].
    goal_heading_tolerance : float
        Allowed final heading error [rad].
    radius_tolerance : float
        Relative slack on the radius and heading checks, for rounding in the
        path's points.
    max_curvature_rate : float, optional
        Largest allowed change of curvature per metre sigma_max [1/m^2]; when
        given, the curvature of every three consecutive points (the signed
        circumcircle) is estimated and the change between consecutive
        estimates, over the arc length between them, must stay within it.
    curvature_tolerance : float
        Slack of that check: a change of ``(1 + curvature_tolerance) x
        sigma_max x ds + curvature_tolerance / min_radius`` is allowed between
        estimates ds apart, for the estimate's error (the circle through three
        points of a clothoid is not its curvature at the middle one) and the
        rounding of the points.  With 5 cm samples that is about 0.09 /m beside
        a Dubins junction's jump of 1 / min_radius (1.75 /m for the TXT-1).

    Returns
    -------
    list of Violation
        Empty when the path is valid.
    """
    try:
        path = np.asarray(path, dtype=float)
    except (TypeError, ValueError) as exc:
        return [Violation("malformed", 0, f"the path is not an array of numbers ({exc})")]
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] not in (2, 3):
        return [Violation("malformed", 0, f"a path needs at least two (x, y[, theta]) points, got shape {path.shape}")]
    finite = np.isfinite(path).all(axis=1)
    if not finite.all():
        bad = np.flatnonzero(~finite)
        return [Violation("malformed", int(i), f"point {i} contains NaN or infinite values") for i in bad]
    out: list[Violation] = []
    xy = path[:, :2]
    has_heading = path.shape[1] == 3

    # Endpoints.
    if math.hypot(xy[0, 0] - start[0], xy[0, 1] - start[1]) > 1e-6:
        out.append(Violation("start", 0, f"path starts at {xy[0].round(4)}, not at the start {tuple(start[:2])}"))
    if has_heading and len(start) > 2 and abs(_wrap(path[0, 2] - start[2])) > 1e-6:
        out.append(Violation("start", 0, f"path starts with heading {path[0, 2]:.4f} rad, not {start[2]:.4f} rad"))
    end = xy[-1]
    if max(abs(end[0] - goal[0]), abs(end[1] - goal[1])) > goal_half_width + 1e-9:
        out.append(Violation("goal", len(xy) - 1, f"path ends at {end.round(4)}, outside the goal square of "
                             f"half-width {goal_half_width:.4f} m around {tuple(goal[:2])}"))
    if goal_heading is not None and has_heading:
        err = abs(float(_wrap(path[-1, 2] - goal_heading)))
        if err > goal_heading_tolerance + 1e-9:
            out.append(Violation("goal", len(xy) - 1, f"final heading off by {err:.3f} rad "
                                 f"(tolerance {goal_heading_tolerance:.3f} rad)"))

    # Continuity.
    step = np.diff(xy, axis=0)
    gaps = np.hypot(step[:, 0], step[:, 1])
    for i in np.flatnonzero(gaps > max_gap):
        out.append(Violation("gap", int(i), f"{gaps[i]:.3f} m between points {i} and {i + 1} (max {max_gap} m)"))

    # Motion: forward only, headings along the path.  On an arc of radius R >= min_radius the chord
    # from one point to the next points half-way between their headings, at asin(c / 2R) from each.
    if has_heading:
        moving = gaps > 1e-9
        chord = np.arctan2(step[:, 1], step[:, 0])
        before = np.abs(_wrap(chord - path[:-1, 2]))
        after = np.abs(_wrap(path[1:, 2] - chord))
        allowed = np.arcsin(np.minimum(1.0, gaps / (2 * min_radius))) * (1 + radius_tolerance) + 1e-6
        for i in np.flatnonzero(moving & (before > math.pi / 2)):
            out.append(Violation("reverse", int(i), f"step {i} goes {before[i]:.3f} rad away from the way "
                                 "the car faces: the car drives forward only"))
        wrong = moving & (before <= math.pi / 2) & ((before > allowed) | (after > allowed))
        for i in np.flatnonzero(wrong):
            out.append(Violation("heading", int(i), f"headings at points {i}, {i + 1} differ from the step's "
                                 f"direction by {before[i]:.3f}, {after[i]:.3f} rad; an arc of radius "
                                 f"{min_radius:.3f} m allows {allowed[i]:.3f} rad"))
        # A heading flip while standing still is a turn on the spot.
        for i in np.flatnonzero(~moving & (np.abs(_wrap(path[1:, 2] - path[:-1, 2])) > 1e-6)):
            out.append(Violation("heading", int(i), f"heading changes between points {i} and {i + 1} "
                                 "without moving"))

    # Curvature: circumradius of every three consecutive points, R = abc / (4 area).
    a, b = gaps[:-1], gaps[1:]
    c = np.hypot(xy[2:, 0] - xy[:-2, 0], xy[2:, 1] - xy[:-2, 1])
    cross = np.abs(step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(cross > 1e-12, a * b * c / (2 * cross), np.inf)
    # Three points doubling back on one line have zero area but turn by pi.
    back = (cross <= 1e-12) & ((step[:-1] * step[1:]).sum(axis=1) < 0)
    radius[back] = 0.0
    tight = (radius < min_radius * (1 - radius_tolerance)) & (np.minimum(a, b) > 1e-9)
    for i in np.flatnonzero(tight):
        out.append(Violation("curvature", int(i + 1),
                             f"turning radius {radius[i]:.3f} m at point {i + 1} < minimum {min_radius:.3f} m"))

    if max_curvature_rate is not None and len(xy) >= 4:
        signed = np.where(radius > 0, np.sign(step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0]) / radius, 0.0)
        ds = gaps[1:-1]  # estimate k sits on point k + 1; consecutive ones are one segment apart
        allowed = (1 + curvature_tolerance) * max_curvature_rate * ds + curvature_tolerance / min_radius
        change = np.abs(np.diff(signed))
        for i in np.flatnonzero(change > allowed):
            out.append(Violation("curvature_rate", int(i + 1),
                                 f"curvature changes by {change[i]:.3f} 1/m between points {i + 1} and {i + 2}, "
                                 f"{ds[i]:.3f} m apart: more than sigma_max {max_curvature_rate:.3f} 1/m^2 allows "
                                 f"({allowed[i]:.3f} 1/m with the tolerance)"))

    # Collisions, segment by segment.  Bounds are a box, so a segment is inside iff both ends are.
    xmin, ymin, xmax, ymax = world.bounds
    outside = (xy[:, 0] < xmin) | (xy[:, 0] > xmax) | (xy[:, 1] < ymin) | (xy[:, 1] > ymax)
    for i in np.flatnonzero(outside[:-1] | outside[1:]):
        out.append(Violation("bounds", int(i), f"segment {i} leaves the bounds {tuple(world.bounds)}"))
    obstacles = list(getattr(world, "obstacles", ()) or ())
    if obstacles:
        segments = shapely.linestrings(np.stack([xy[:-1], xy[1:]], axis=1))
        tree = shapely.STRtree(segments)
        for n, polygon in enumerate(obstacles):
            for i in np.sort(tree.query(polygon, predicate="intersects")):
                out.append(Violation("obstacle", int(i), f"segment {i} touches obstacle polygon {n}"))
    occ = getattr(world, "occupancy", None)
    if occ is not None:
        values = np.asarray(occ.data)
        bad = values >= occupied_threshold
        if not allow_unknown:
            bad = bad | (values < 0)
        for i in _grid_segments(xy, occ.geometry, bad, outside_bad=not allow_unknown):
            what = "an occupied" if allow_unknown else "an occupied or unknown"
            out.append(Violation("occupied", int(i), f"segment {i} passes through {what} map cell"))
    terrain = getattr(world, "terrain", None)
    grid = getattr(terrain, "cost_grid", None)
    if grid is not None:
        impassable = np.isposinf(np.asarray(grid.costs, dtype=float))
        if impassable.any():
            for i in _grid_segments(xy, grid.geometry, impassable, outside_bad=False):
                out.append(Violation("impassable", int(i), f"segment {i} passes through an impassable "
                                     "(infinite-cost) terrain cell"))
    return out
