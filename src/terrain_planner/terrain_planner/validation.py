"""An independent check that a path is drivable and collision-free.

Written apart from the planner on purpose: it imports none of the planner's
motion, lattice, raster or collision code (only numpy and shapely) and reads
nothing but the path's own points and the world's original inputs: bounds,
obstacle polygons, occupancy values and the terrain cost grid.  The path is
treated as the polyline through its points, and every segment is tested
exactly: against each polygon with shapely, and against grid layers cell by
cell (every cell the segment passes through, found from its grid-line
crossings).  It reports every violation it finds, not just the first.

With a ``footprint`` (a polygon in the robot frame) the collision checks test
the body swept between consecutive poses instead of the segment: the convex
hull of the footprint's convex hull placed at both poses, grown by a
tolerance that covers the motion between them (see :func:`validate_path`).
With ``allow_reverse`` the car may also back up (a Reeds-Shepp car): steps
against the way it faces are reverse steps, and the cusps where it changes
gear are allowed.  :func:`path_directions` and :func:`count_cusps` tell the
gear of every step and the number of gear changes from the points alone.

Violation kinds
---------------
``malformed``
    Not an (M, 2) or (M, 3) array of at least two finite points, or an
    (M, 2) path given with a footprint (which needs headings).
``start``
    The first point (or its heading) is not the start.
``goal``
    The last point lies outside the goal square (or misses the goal heading).
``gap``
    Two consecutive points are further apart than ``max_gap``.
``reverse``
    A step goes against the way the car faces (only without
    ``allow_reverse``: the car can only drive forward then).
``heading``
    A point's heading disagrees with the direction of travel (reversed for a
    reverse step) by more than an arc of the minimum radius allows; also a
    heading change without moving (a turn on the spot).
``curvature``
    Three consecutive points turn tighter than the minimum radius (except the
    three around a cusp with ``allow_reverse``, where the path doubles back
    by design).
``curvature_rate``
    (Only when ``max_curvature_rate`` is given.)  The curvature estimated
    from consecutive points changes faster per metre than it allows: a jump
    where an arc meets a straight, which a steering servo cannot follow.
    Estimates at a cusp are left out with ``allow_reverse``.
``bounds``
    A segment (with a footprint: the footprint swept between two points)
    leaves the world's bounds.
``obstacle``
    A segment (or the swept footprint) touches an obstacle polygon.
``occupied``
    A segment passes through (the swept footprint touches) an occupied (or,
    with ``allow_unknown`` False, unknown) occupancy cell.
``impassable``
    A segment passes through (the swept footprint touches) a cost-grid cell
    of infinite cost.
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


_STILL = 1e-9   # steps at most this long [m] are standing still


def as_posed_path(path) -> np.ndarray:
    """``path`` as an (M, 3) float array of finite poses, or ValueError."""
    try:
        arr = np.asarray(path, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"the path is not an array of numbers ({exc})") from exc
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"directions need (M, 3) poses (x, y, theta) with headings, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("the path contains NaN or infinite values")
    return arr


def _directions(path: np.ndarray) -> np.ndarray:
    """Gear of every step of a checked (M, 3) array: +1, -1 or 0 (see :func:`path_directions`)."""
    step = np.diff(path[:, :2], axis=0)
    gaps = np.hypot(step[:, 0], step[:, 1])
    mid = path[:-1, 2] + 0.5 * _wrap(path[1:, 2] - path[:-1, 2])   # half-way between the two headings
    along = step[:, 0] * np.cos(mid) + step[:, 1] * np.sin(mid)
    out = np.where(along < 0, -1, 1).astype(np.int64)
    out[gaps <= _STILL] = 0
    return out


def _cusps(directions: np.ndarray) -> list[tuple[int, int]]:
    """(p, q) for every gear change: moving steps p < q of opposite gear with only standing steps between."""
    moving = np.flatnonzero(directions != 0)
    flips = np.flatnonzero(directions[moving[1:]] != directions[moving[:-1]])
    return [(int(moving[k]), int(moving[k + 1])) for k in flips]


def path_directions(path) -> np.ndarray:
    """Gear of every step of a path, from its points and headings alone.

    A step is forward when it goes the way the car faces half-way between its
    two end headings (on an arc that is exactly the chord's direction),
    reverse when it goes the opposite way, and standing when its end points
    are at most 1e-9 m apart.

    Parameters
    ----------
    path : array_like
        (M, 3) poses (x [m], y [m], theta [rad]).

    Returns
    -------
    numpy.ndarray
        (M - 1,) int: +1 forward, -1 reverse, 0 standing, step i being from
        point i to point i + 1.

    Raises
    ------
    ValueError
        If ``path`` is not an (M, 3) array of finite numbers.
    """
    return _directions(as_posed_path(path))


def count_cusps(path) -> int:
    """Number of cusps (gear changes) of a path.

    A cusp is where the direction of travel (:func:`path_directions`) flips
    between consecutive moving steps; standing steps between them (a cusp
    point given twice) do not count as steps.

    Parameters
    ----------
    path : array_like
        (M, 3) poses (x [m], y [m], theta [rad]).

    Returns
    -------
    int
        How many times the path changes between forward and reverse.

    Raises
    ------
    ValueError
        If ``path`` is not an (M, 3) array of finite numbers.
    """
    return len(_cusps(path_directions(path)))


def _footprint_hull(footprint) -> tuple[np.ndarray, float]:
    """Vertices (K, 2) of the footprint's convex hull [m] and its circumradius about the origin [m]."""
    try:
        fp = np.asarray(footprint, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"footprint must be a sequence of (x, y) vertices [m] ({exc})") from exc
    if fp.ndim != 2 or fp.shape[1] != 2 or fp.shape[0] < 3:
        raise ValueError(f"footprint must be at least three (x, y) vertices [m], got shape {fp.shape}")
    if not np.isfinite(fp).all():
        raise ValueError("footprint vertices must be finite numbers [m]")
    x, y = fp[:, 0], fp[:, 1]
    area = 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
    if not area > 1e-12:
        raise ValueError(f"footprint must have a non-zero area, got {area:.3g} m^2")
    hull = shapely.convex_hull(shapely.multipoints(fp))
    vertices = np.asarray(hull.exterior.coords)[:-1]
    return vertices, float(np.hypot(x, y).max())


def _swept_footprints(path: np.ndarray, vertices: np.ndarray):
    """Convex hulls of the footprint at poses i and i + 1, and their vertices' (M - 1, 2) lower / upper corners."""
    c, s = np.cos(path[:, 2])[:, None], np.sin(path[:, 2])[:, None]
    placed = np.stack([path[:, :1] + c * vertices[:, 0] - s * vertices[:, 1],
                       path[:, 1:2] + s * vertices[:, 0] + c * vertices[:, 1]], axis=-1)   # (M, K, 2)
    pairs = np.concatenate([placed[:-1], placed[1:]], axis=1)                               # (M - 1, 2K, 2)
    hulls = shapely.convex_hull(shapely.multipoints(pairs))
    return hulls, pairs.min(axis=1), pairs.max(axis=1)


def _footprint_grid_segments(hulls, lo: np.ndarray, hi: np.ndarray, eps: np.ndarray, geometry,
                             bad: np.ndarray, outside_bad: bool) -> np.ndarray:
    """Indices of the swept footprints (hull grown by eps) that touch a ``bad`` cell of a grid layer.

    Candidate cells are those whose closed box meets the grown hull's bounding
    box; each bad one is tested exactly (distance from the hull <= eps).  With
    ``outside_bad``, a grown hull reaching the grid's edge touches the outside.
    """
    res = float(geometry.resolution)
    ox, oy = (float(v) for v in geometry.origin)
    w, h = int(geometry.width), int(geometry.height)
    lo = lo - eps[:, None]
    hi = hi + eps[:, None]
    found = []
    if outside_bad:
        out = (lo[:, 0] <= ox) | (lo[:, 1] <= oy) | (hi[:, 0] >= ox + w * res) | (hi[:, 1] >= oy + h * res)
        found.append(np.flatnonzero(out))
    # Cell j spans [j, j + 1] in cell units, so it meets [a, b] iff ceil(a) - 1 <= j <= floor(b).
    c0 = np.maximum(np.ceil((lo[:, 0] - ox) / res - 1e-9) - 1, 0)
    c1 = np.minimum(np.floor((hi[:, 0] - ox) / res + 1e-9), w - 1)
    r0 = np.maximum(np.ceil((lo[:, 1] - oy) / res - 1e-9) - 1, 0)
    r1 = np.minimum(np.floor((hi[:, 1] - oy) / res + 1e-9), h - 1)
    nc = np.maximum(0, c1 - c0 + 1).astype(np.int64)
    nr = np.maximum(0, r1 - r0 + 1).astype(np.int64)
    c0, r0 = c0.astype(np.int64), r0.astype(np.int64)
    count = nc * nr
    ends = np.cumsum(count)
    first = 0
    while first < len(count):                     # chunks of about a million candidate cells
        last = max(first + 1, int(np.searchsorted(ends, ends[first] - count[first] + (1 << 20), side="right")))
        idx = np.arange(first, min(last, len(count)))
        first = int(idx[-1]) + 1
        cnt = count[idx]
        if cnt.sum() == 0:
            continue
        seg = np.repeat(idx, cnt)
        k = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        col = c0[seg] + k % nc[seg]
        row = r0[seg] + k // nc[seg]
        sel = bad[row, col]
        seg, col, row = seg[sel], col[sel], row[sel]
        if len(seg) == 0:
            continue
        boxes = shapely.box(ox + col * res, oy + row * res, ox + (col + 1) * res, oy + (row + 1) * res)
        found.append(seg[shapely.distance(hulls[seg], boxes) <= eps[seg]])
    return np.unique(np.concatenate(found)) if found else np.zeros(0, dtype=np.int64)


def validate_path(path, start, goal, goal_half_width: float, min_radius: float, world,
                  max_gap: float = 0.11, occupied_threshold: int = 65, allow_unknown: bool = True,
                  goal_heading=None, goal_heading_tolerance: float = 0.0,
                  radius_tolerance: float = 0.02, max_curvature_rate: float | None = None,
                  curvature_tolerance: float = 0.05, footprint=None,
                  allow_reverse: bool = False) -> list[Violation]:
    """Check a densely sampled path; return every violation found.

    Parameters
    ----------
    path : array_like
        (M, 3) points (x [m], y [m], theta [rad]) along the path, or (M, 2)
        points without headings (the heading checks are skipped then, and no
        cusp can be told: a path doubling back is a ``curvature`` violation).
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
        ``resolution``, ``origin``; or None) and ``terrain.cost_grids``
        (each with ``costs`` and ``geometry``; may be empty).  A planner ``World`` has them.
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
    footprint : sequence of (float, float), optional
        The robot's outline: at least three (x [m], y [m]) vertices in the
        robot frame (x forward, origin at the pose reference, i.e. the path's
        points), enclosing a non-zero area.  Its convex hull is what is
        checked.  When given, the path must have headings, and the bounds,
        obstacle, occupancy and cost-grid checks test, for every pair of
        consecutive points, the region swept between them instead of the
        segment: the convex hull of the footprint at both poses, grown by
        eps = ds^2 / 8 x (k + sigma R + k^2 R) (:func:`_footprint_collisions`
        says why that covers the body).
    allow_reverse : bool
        Whether the car may drive backwards (a Reeds-Shepp car).  When True, a
        step against the way the car faces (:func:`path_directions`) is a
        reverse step rather than a ``reverse`` violation, and its headings are
        checked against the reversed chord (chord + pi) with the same
        allowance; a cusp (a change of direction between consecutive moving
        steps, the heading continuous) is allowed, and the curvature and
        curvature-rate estimates at the three points around it (where the
        path doubles back by design) are not checked.  Everything else is,
        curvature on reverse arcs included (a reverse arc has the same radius
        geometrically).  Cusps are only recognised on (M, 3) paths.

    Returns
    -------
    list of Violation
        Empty when the path is valid.

    Raises
    ------
    ValueError
        If ``footprint`` is not at least three finite (x, y) vertices
        enclosing a non-zero area.
    """
    body = _footprint_hull(footprint) if footprint is not None else None
    try:
        path = np.asarray(path, dtype=float)
    except (TypeError, ValueError) as exc:
        return [Violation("malformed", 0, f"the path is not an array of numbers ({exc})")]
    malformed = _malformed(path, body)
    if malformed:
        return malformed
    gaps = np.hypot(*np.diff(path[:, :2], axis=0).T)
    out = _endpoint_violations(path, start, goal, goal_half_width, goal_heading, goal_heading_tolerance)
    out += [Violation("gap", int(i), f"{gaps[i]:.3f} m between points {i} and {i + 1} (max {max_gap} m)")
            for i in np.flatnonzero(gaps > max_gap)]
    at_cusp = np.zeros(max(0, len(path) - 2), dtype=bool)   # curvature estimate j (points j..j+2) spans a cusp
    if path.shape[1] == 3:
        out += _motion_violations(path, gaps, min_radius, radius_tolerance, allow_reverse, at_cusp)
    radius, signed = _circumradii(path[:, :2], gaps)
    out += _curvature_violations(radius, gaps, min_radius, radius_tolerance, at_cusp)
    if max_curvature_rate is not None and len(path) >= 4:
        out += _curvature_rate_violations(signed, gaps, min_radius, max_curvature_rate, curvature_tolerance, at_cusp)
    if body is not None:
        return out + _footprint_collisions(path, gaps, body, min_radius, max_curvature_rate, world,
                                           occupied_threshold, allow_unknown)
    return out + _segment_collisions(path[:, :2], world, occupied_threshold, allow_unknown)


def _malformed(path: np.ndarray, body) -> list[Violation]:
    """Why a path cannot be checked at all (shape, NaN, no headings for a footprint), or []."""
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] not in (2, 3):
        return [Violation("malformed", 0, f"a path needs at least two (x, y[, theta]) points, got shape {path.shape}")]
    finite = np.isfinite(path).all(axis=1)
    if not finite.all():
        return [Violation("malformed", int(i), f"point {i} contains NaN or infinite values")
                for i in np.flatnonzero(~finite)]
    if body is not None and path.shape[1] != 3:
        return [Violation("malformed", 0, f"a footprint needs the path's headings: give (M, 3) points "
                          f"(x, y, theta), got shape {path.shape}")]
    return []


def _endpoint_violations(path, start, goal, goal_half_width, goal_heading, goal_heading_tolerance) -> list:
    """The path starts at the start (and its heading) and ends in the goal square (and heading)."""
    out, xy, has_heading = [], path[:, :2], path.shape[1] == 3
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
    return out


def _motion_violations(path, gaps, min_radius, radius_tolerance, allow_reverse, at_cusp) -> list:
    """Forward only (or either way with ``allow_reverse``, marking the cusps in ``at_cusp``), headings
    along the path.  On an arc of radius R >= min_radius the chord from one point to the next points
    half-way between their headings, at asin(c / 2R) from each (backwards for a reverse step)."""
    out = []
    step = np.diff(path[:, :2], axis=0)
    moving = gaps > _STILL
    chord = np.arctan2(step[:, 1], step[:, 0])
    if allow_reverse:
        directions = _directions(path)
        chord = np.where(directions < 0, chord + math.pi, chord)
        for p, q in _cusps(directions):
            at_cusp[p:q] = True
    before = np.abs(_wrap(chord - path[:-1, 2]))
    after = np.abs(_wrap(path[1:, 2] - chord))
    allowed = np.arcsin(np.minimum(1.0, gaps / (2 * min_radius))) * (1 + radius_tolerance) + 1e-6
    if allow_reverse:
        wrong = moving & ((before > allowed) | (after > allowed))
    else:
        for i in np.flatnonzero(moving & (before > math.pi / 2)):
            out.append(Violation("reverse", int(i), f"step {i} goes {before[i]:.3f} rad away from the way "
                                 "the car faces: the car drives forward only"))
        wrong = moving & (before <= math.pi / 2) & ((before > allowed) | (after > allowed))
    for i in np.flatnonzero(wrong):
        way = "reverse step's direction (chord + pi)" if allow_reverse and directions[i] < 0 else "step's direction"
        out.append(Violation("heading", int(i), f"headings at points {i}, {i + 1} differ from the {way} "
                             f"by {before[i]:.3f}, {after[i]:.3f} rad; an arc of radius "
                             f"{min_radius:.3f} m allows {allowed[i]:.3f} rad"))
    # A heading flip while standing still is a turn on the spot.
    for i in np.flatnonzero(~moving & (np.abs(_wrap(path[1:, 2] - path[:-1, 2])) > 1e-6)):
        out.append(Violation("heading", int(i), f"heading changes between points {i} and {i + 1} "
                             "without moving"))
    return out


def _circumradii(xy, gaps) -> tuple[np.ndarray, np.ndarray]:
    """Circumradius R = abc / (4 area) of every three consecutive points [m] (0 where they double back
    on one line, inf where straight), and the signed curvature 1 / R [1/m] (left > 0)."""
    step = np.diff(xy, axis=0)
    a, b = gaps[:-1], gaps[1:]
    c = np.hypot(xy[2:, 0] - xy[:-2, 0], xy[2:, 1] - xy[:-2, 1])
    turn = step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0]
    cross = np.abs(turn)
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(cross > 1e-12, a * b * c / (2 * cross), np.inf)
    # Three points doubling back on one line have zero area but turn by pi.
    back = (cross <= 1e-12) & ((step[:-1] * step[1:]).sum(axis=1) < 0)
    radius[back] = 0.0
    with np.errstate(divide="ignore", invalid="ignore"):   # radius 0 (doubling back) is masked
        signed = np.where(radius > 0, np.sign(turn) / radius, 0.0)
    return radius, signed


def _curvature_violations(radius, gaps, min_radius, radius_tolerance, at_cusp) -> list:
    """No turn tighter than ``min_radius`` (but where the path doubles back at a cusp)."""
    tight = (radius < min_radius * (1 - radius_tolerance)) & (np.minimum(gaps[:-1], gaps[1:]) > 1e-9) & ~at_cusp
    return [Violation("curvature", int(i + 1),
                      f"turning radius {radius[i]:.3f} m at point {i + 1} < minimum {min_radius:.3f} m")
            for i in np.flatnonzero(tight)]


def _curvature_rate_violations(signed, gaps, min_radius, max_curvature_rate, curvature_tolerance, at_cusp) -> list:
    """The curvature changes no faster per metre than sigma_max allows, with the tolerance."""
    ds = gaps[1:-1]  # estimate k sits on point k + 1; consecutive ones are one segment apart
    allowed = (1 + curvature_tolerance) * max_curvature_rate * ds + curvature_tolerance / min_radius
    change = np.abs(np.diff(signed))
    skip = at_cusp[:-1] | at_cusp[1:]
    return [Violation("curvature_rate", int(i + 1),
                      f"curvature changes by {change[i]:.3f} 1/m between points {i + 1} and {i + 2}, "
                      f"{ds[i]:.3f} m apart: more than sigma_max {max_curvature_rate:.3f} 1/m^2 allows "
                      f"({allowed[i]:.3f} 1/m with the tolerance)")
            for i in np.flatnonzero((change > allowed) & ~skip)]


def _segment_collisions(xy, world, occupied_threshold: int, allow_unknown: bool) -> list[Violation]:
    """Bounds, obstacle, occupancy and cost-grid violations of a point robot, segment by segment.  Bounds
    are a box, so a segment is inside iff both ends are."""
    out = []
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
    for grid in getattr(getattr(world, "terrain", None), "cost_grids", ()):
        impassable = np.isposinf(np.asarray(grid.costs, dtype=float))
        if impassable.any():
            for i in _grid_segments(xy, grid.geometry, impassable, outside_bad=False):
                out.append(Violation("impassable", int(i), f"segment {i} passes through an impassable "
                                     "(infinite-cost) terrain cell"))
    return out


def _footprint_collisions(path: np.ndarray, gaps: np.ndarray, body, min_radius: float,
                          max_curvature_rate: float | None, world, occupied_threshold: int,
                          allow_unknown: bool) -> list[Violation]:
    """Bounds, obstacle, occupancy and cost-grid violations of the footprint swept between consecutive poses.

    For every pair of consecutive points i, i + 1 the region swept between them
    is tested instead of the segment: the convex hull H of the footprint placed
    at both poses, grown by

        eps = ds^2 / 8 x (k + sigma R + k^2 R),

    with k = 1 / ``min_radius``, sigma = ``max_curvature_rate`` (0 if not
    given), R the footprint's circumradius (largest vertex distance from the
    origin) and ds the arc length between the points, bounded by that of an
    arc of radius ``min_radius`` through them (a hair more than the chord).
    Why this covers the body: a body point b (|b| <= R) moves as q(s) = p(s) +
    Rot(theta(s)) b with |p'| = 1, theta' = kappa, |kappa| <= k, |kappa'| <=
    sigma, so q'' = kappa n + kappa' J Rot b - kappa^2 Rot b and |q''| <= k +
    sigma R + k^2 R.  A curve whose second derivative is at most M stays within
    M ds^2 / 8 of its chord, so each vertex stays within eps of the segment
    between its two placements, which lies in H; and the body at any pose in
    between is the convex hull of its vertices there, hence inside H grown by
    eps.  (This holds for motion that obeys the curvature limits, i.e. a path
    that passes the motion checks.)  Touching counts, all sets being closed:
    against polygons the test is shapely's exact distance(H, polygon) <= eps;
    against grids, every cell whose closed box is within eps of H (with
    ``allow_unknown`` False, reaching the grid's edge touches the unknown
    outside); against the bounds, H's vertices moved out by eps (the grown
    hull's bounding box) must lie inside them.
    """
    vertices, circumradius = body
    k = 1.0 / min_radius
    sigma = float(max_curvature_rate) if max_curvature_rate is not None else 0.0
    arc = 2 * min_radius * np.arcsin(np.minimum(1.0, gaps / (2 * min_radius)))   # >= the arc length
    eps = arc ** 2 / 8 * (k + sigma * circumradius + k * k * circumradius)
    hulls, lo, hi = _swept_footprints(path, vertices)

    def swept(i):
        return f"the footprint swept between points {i} and {i + 1}"

    out: list[Violation] = []
    xmin, ymin, xmax, ymax = world.bounds
    outside = ((lo[:, 0] - eps < xmin) | (lo[:, 1] - eps < ymin)
               | (hi[:, 0] + eps > xmax) | (hi[:, 1] + eps > ymax))
    for i in np.flatnonzero(outside):
        out.append(Violation("bounds", int(i), f"{swept(i)} leaves the bounds {tuple(world.bounds)}"))
    obstacles = list(getattr(world, "obstacles", ()) or ())
    if obstacles:
        tree = shapely.STRtree(hulls)
        grow = float(eps.max())
        for n, polygon in enumerate(obstacles):
            x0, y0, x1, y1 = polygon.bounds
            near = tree.query(shapely.box(x0 - grow, y0 - grow, x1 + grow, y1 + grow))
            near = near[shapely.distance(hulls[near], polygon) <= eps[near]]
            for i in np.sort(near):
                out.append(Violation("obstacle", int(i), f"{swept(i)} touches obstacle polygon {n}"))
    occ = getattr(world, "occupancy", None)
    if occ is not None:
        values = np.asarray(occ.data)
        bad = values >= occupied_threshold
        if not allow_unknown:
            bad = bad | (values < 0)
        for i in _footprint_grid_segments(hulls, lo, hi, eps, occ.geometry, bad, outside_bad=not allow_unknown):
            what = "an occupied" if allow_unknown else "an occupied or unknown"
            out.append(Violation("occupied", int(i), f"{swept(i)} touches {what} map cell"))
    for grid in getattr(getattr(world, "terrain", None), "cost_grids", ()):
        impassable = np.isposinf(np.asarray(grid.costs, dtype=float))
        if impassable.any():
            for i in _footprint_grid_segments(hulls, lo, hi, eps, grid.geometry, impassable, outside_bad=False):
                out.append(Violation("impassable", int(i), f"{swept(i)} touches an impassable "
                                     "(infinite-cost) terrain cell"))
    return out


def invalid_pose_indices(path, world, min_radius: float, footprint=None, occupied_threshold: int = 65,
                         allow_unknown: bool = True) -> list[int]:
    """The collision rules of :func:`validate_path` alone, for a path being followed (Nav2's
    ``is_path_valid``): which poses start a step that leaves the bounds or touches an obstacle, an
    occupied (or, without ``allow_unknown``, unknown) cell or impassable terrain.

    The start, goal, spacing and curvature rules are left out: the robot has moved along the path
    since it was planned, and another planner's path may be sparser.

    Parameters
    ----------
    path : array_like
        (M, 3) poses (x [m], y [m], theta [rad]), M >= 1; a single pose is checked where it stands.
    world : object
        As :func:`validate_path` reads it.
    min_radius : float
        Smallest turning radius [m], for the footprint's sweep allowance.
    footprint : sequence of (float, float), optional
        The robot's outline (as :func:`validate_path`); None for a point robot.
    occupied_threshold : int
    allow_unknown : bool

    Returns
    -------
    list of int
        Sorted indices i: the robot collides between pose i and pose i + 1 (at pose i for a single
        pose; a non-finite pose is invalid itself).  Empty when the path is collision-free.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 3 or len(path) == 0:
        raise ValueError(f"a path is an (M, 3) array of poses, M >= 1, got shape {path.shape}")
    finite = np.isfinite(path).all(axis=1)
    if not finite.all():
        return [int(i) for i in np.flatnonzero(~finite)]
    single = len(path) == 1
    if single:
        path = np.vstack([path, path])
    if footprint is not None:
        body = _footprint_hull(footprint)
        gaps = np.hypot(*np.diff(path[:, :2], axis=0).T)
        found = _footprint_collisions(path, gaps, body, min_radius, None, world, occupied_threshold, allow_unknown)
    else:
        found = _segment_collisions(path[:, :2], world, occupied_threshold, allow_unknown)
    return sorted({0 if single else v.index for v in found})
