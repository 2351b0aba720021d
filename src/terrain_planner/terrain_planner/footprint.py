"""The robot's footprint polygon, and exact collision checks of its swept area.

A footprint is a polygon in the robot frame [m]: origin at the pose reference
(the rear axle centre), x forward, y to the left.  It is given as Nav2's
``footprint`` string, as a YAML list of points, or as a circumscribed regular
polygon for Nav2's ``robot_radius``.  A non-convex footprint is checked as its
convex hull: conservative (an obstacle in a notch of the polygon counts as a
collision), never optimistic.

Exactness of the swept check
----------------------------
The planner hands the checker poses sampled along its motions, consecutive ones
at most ``spacing`` = ds [m] of arc length apart, along curves whose curvature
obeys |kappa| <= kappa_max [1/m] and |dkappa/ds| <= sigma [1/m^2] (sigma = 0 on
arcs and straights).  A body point b at distance r = |b| from the reference
point sits at p(s) = c(s) + Rot(theta(s)) b, so with c' = t, c'' = kappa n and
theta' = kappa::

    p'' = kappa n + kappa' J Rot(theta) b - kappa^2 Rot(theta) b
    |p''| <= kappa_max + sigma r + kappa_max^2 r        [1/m per unit arc length^2]

A curve whose second derivative is bounded by a stays within a ds^2 / 8 of the
chord between its end points (apply the scalar bound f(s) <= a s (ds - s) / 2 to
every direction of the difference to the linear interpolant).  With R the
footprint's circumradius every vertex of the footprint therefore stays within::

    eps = ds^2 / 8 * (kappa_max + sigma R + kappa_max^2 R)      [m]

of the segment between its positions at the two poses p0, p1.  The footprint at
any intermediate pose is the convex hull of its vertices there, each a point of
hull(F(p0) u F(p1)) plus a vector no longer than eps, so it lies in
hull(F(p0) u F(p1)) (+) disk(eps).  As hull(A (+) B) = hull(A) (+) B for convex B,
that is contained in hull(G(p0) u G(p1)), where G is the footprint's hull offset
outward by eps once, in the robot frame: each edge moves out by eps, each corner
is cut by one tangent (mitre) or, where the hull turns by more than 90 degrees,
by two, so G's vertices lie at most sqrt(2) eps from the hull's.  That convex
polygon is what is tested: **no collision is ever missed**, between samples
included.  Reverse motion (s decreasing) obeys the same bound, with ds = |s1 - s0|.

The other way round the check is conservative, and to first order in ds: on
the inside of a turn hull(F(p0) u F(p1)) fills in the concave side of the swept
area.  A point of the hull is (1 - l) q0 + l q1 with q0 = c0 + Rot0 b0 and
q1 = c1 + Rot1 b1 (b0, b1 in the hull of the footprint); the footprint at arc
length l ds holds c + Rot ((1 - l) b0 + l b1), which is at most
kappa_max ds^2 / 8 (the chord) + 2 l (1 - l) kappa_max ds R (the rotations) away.
So a reported collision has an obstacle within::

    delta = kappa_max ds^2 / 8 + R kappa_max ds / 2 + sqrt(2) eps      [m]

of the footprint's swept area: 21 mm for the TXT-1 numbers below on arcs (23
mm with clothoids), where the tested region of one full-lock piece actually
reaches about 6 mm beyond the swept area, on the inside of the turn (most of it
from the hull), and that of a straight piece about 1 mm (sqrt(2) eps, at its
corners).  Halving the spacing halves the first-order term.  Touching counts as
a collision (closed sets), as everywhere in the planner.  Floating-point
rounding (1e-16 m) is below all of this.

For the TXT-1 (rho = 0.572 m, kappa_max = 1.748 /m), ``spacing`` 0.05 m (what
the planner builds its checker for) and the outline of ``config/txt1.yaml``,
0.48 x 0.36 m with the rear axle 0.075 m ahead of its rear edge
(R = |(0.405, 0.18)| = 0.443 m)::

    eps = 0.05^2 / 8 * (1.748 + 1.748^2 * 0.443) = 0.97 mm       (arcs, straights)
    eps = ... + 0.05^2 / 8 * 9.09 * 0.443         = 2.23 mm       (clothoids, sigma 9.09 /m^2)

Obstacles
---------
One index per world (cached in ``world.derived``): a shapely STRtree over the
parts of the world's inflated obstacle union, every true cell of each raster
layer (merged into boxes: horizontal runs per row, then runs stacked in
consecutive rows), and, for a layer whose outside counts as blocked, the boxes of
the world's bounds that lie beyond the layer's extent.  Touching a true cell is a
closed-box intersection, exact.  The bounds are convex, so a convex swept polygon
is inside them iff all its vertices are.

The search precomputes, per lattice heading and action, the union of the
primitive's piece regions relative to its start (:meth:`FootprintChecker.primitive_sweeps`)
and translates it to each state it checks; the answer is the same as checking
the primitive's pieces one by one.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from .errors import InvalidInput
from .world import World

#: Key of the obstacle index in ``World.derived``.
INDEX_KEY = ("footprint_index",)

#: Footprints with a smaller area [m^2] are refused as degenerate.
MIN_AREA = 1e-12

_EXAMPLE = "[[0.5, 0.3], [0.5, -0.3], [-0.5, -0.3], [-0.5, 0.3]]"


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of (N, 2) points, counter-clockwise, without collinear or repeated vertices.

    Andrew's monotone chain; starts at the lowest-x (then lowest-y) point.
    """
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float).tolist())))
    if len(pts) < 3:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _shoelace(xy: np.ndarray) -> float:
    """Signed area of a closed ring given by its (N, 2) vertices [m^2] (positive counter-clockwise)."""
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _checked_vertices(points, what: str) -> tuple[tuple[float, float], ...]:
    """Vertices of a footprint as float pairs, or InvalidInput naming what is wrong."""
    try:
        xy = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be a list of [x, y] points in m like {_EXAMPLE}, got {points!r}") from None
    if xy.size == 0:
        raise InvalidInput(f"{what} is empty: it needs at least 3 points [x, y] in m, like {_EXAMPLE}")
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise InvalidInput(f"{what} must be a list of [x, y] points in m (two coordinates each), got {points!r}")
    if not np.isfinite(xy).all():
        raise InvalidInput(f"{what} has a non-finite coordinate: {xy.tolist()}")
    if len(xy) > 3 and np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]  # a closed ring: the closing point repeats the first
    if len(xy) < 3:
        raise InvalidInput(f"{what} needs at least 3 points, got {len(xy)}: {xy.tolist()}")
    hull = _convex_hull(xy)
    if len(hull) < 3 or _shoelace(hull) < MIN_AREA:
        raise InvalidInput(f"{what} has zero area (its points are collinear or repeated): {xy.tolist()}")
    polygon = shapely.Polygon(xy)
    if not polygon.is_valid:
        raise InvalidInput(f"{what} is self-intersecting ({shapely.is_valid_reason(polygon)}): {xy.tolist()}")
    if abs(_shoelace(xy)) < MIN_AREA:
        raise InvalidInput(f"{what} has zero area: {xy.tolist()}")
    return tuple((float(x), float(y)) for x, y in xy)


@dataclass(frozen=True)
class Footprint:
    """The robot's outline in its own frame.

    Parameters
    ----------
    vertices : tuple of (float, float)
        Polygon corners (x [m], y [m]) in the robot frame: origin at the pose
        reference (rear axle centre), x forward.  Either orientation; at
        least 3, finite, not self-intersecting, non-zero area (checked; a
        closing point equal to the first is dropped).  A non-convex polygon is
        checked for collision as its convex hull (conservative).
    """

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "vertices", _checked_vertices(self.vertices, "footprint"))

    @classmethod
    def parse(cls, text: str, what: str = "footprint") -> "Footprint":
        """A footprint from Nav2's string format ``"[[x, y], [x, y], ...]"`` [m].

        Whitespace is free and integers are allowed, as in the ``footprint``
        parameter of Nav2's costmap.

        Raises
        ------
        InvalidInput
            When the text does not parse, is empty (see :meth:`parse_optional`),
            has fewer than 3 points, a non-finite coordinate, zero area, or
            crosses itself; the message names the problem.
        """
        if not isinstance(text, str):
            raise InvalidInput(f"{what} must be a string like {_EXAMPLE!r}, got {text!r}")
        s = text.strip()
        if not s:
            raise InvalidInput(f"{what} is empty: it needs at least 3 points [x, y] in m, like {_EXAMPLE!r}")
        if not (s.startswith("[") and s.endswith("]")):
            raise InvalidInput(f"{what} must be a list of [x, y] points in m like {_EXAMPLE!r}, got {text!r}")
        inner = s[1:-1].strip()
        if not inner:
            raise InvalidInput(f"{what} is empty ({text!r}): it needs at least 3 points [x, y] in m, like "
                               f"{_EXAMPLE!r}")
        if not re.fullmatch(r"\[[^\[\]]*\](\s*,\s*\[[^\[\]]*\])*", inner):
            raise InvalidInput(f"{what} must be a list of [x, y] points in m like {_EXAMPLE!r}, got {text!r}")
        points = []
        for i, body in enumerate(re.findall(r"\[([^\[\]]*)\]", inner)):
            fields = [f.strip() for f in body.split(",")]
            if len(fields) != 2:
                raise InvalidInput(f"{what} point {i} [{body}] must have two coordinates x, y [m], in {text!r}")
            try:
                points.append((float(fields[0]), float(fields[1])))
            except ValueError:
                raise InvalidInput(f"{what} point {i} [{body}] has a coordinate that is not a number, "
                                   f"in {text!r}") from None
        return cls.from_points(points, what)

    @classmethod
    def parse_optional(cls, text: str, what: str = "footprint") -> "Footprint | None":
        """:meth:`parse`, but None for an empty string or ``"[]"`` (no footprint given)."""
        if isinstance(text, str) and text.replace(" ", "").replace("\t", "").strip() in ("", "[]"):
            return None
        return cls.parse(text, what)

    @classmethod
    def from_points(cls, points, what: str = "footprint") -> "Footprint":
        """A footprint from a sequence of (x [m], y [m]) points, e.g. a YAML list.

        Raises
        ------
        InvalidInput
            As :meth:`parse`, with ``what`` naming the input in the message.
        """
        return cls(_checked_vertices(points, what))

    @classmethod
    def circle(cls, radius: float, sides: int = 16) -> "Footprint":
        """A regular polygon circumscribing the circle of ``radius`` [m] about the origin.

        Conservative for Nav2's ``robot_radius``: the disk lies inside it (its
        corners reach radius / cos(pi / sides), grown by 1e-12 relative against
        rounding).  ``sides`` >= 3.
        """
        try:
            r = float(radius)
        except (TypeError, ValueError):
            raise InvalidInput(f"robot radius must be a number [m], got {radius!r}") from None
        if not (math.isfinite(r) and r > 0):
            raise InvalidInput(f"robot radius must be a finite number > 0 m, got {radius!r}")
        if not (isinstance(sides, (int, np.integer)) and sides >= 3):
            raise InvalidInput(f"a circle's polygon needs an integer number of sides >= 3, got {sides!r}")
        corner = r / math.cos(math.pi / sides) * (1 + 1e-12)
        angles = 2 * math.pi * np.arange(sides) / sides
        return cls(tuple(zip((corner * np.cos(angles)).tolist(), (corner * np.sin(angles)).tolist())))

    @cached_property
    def hull(self) -> np.ndarray:
        """(V, 2) convex hull of the vertices [m], counter-clockwise, no collinear vertices (read-only)."""
        h = _convex_hull(np.array(self.vertices))
        h.setflags(write=False)
        return h

    @property
    def circumradius(self) -> float:
        """Largest distance of a vertex from the pose reference [m]."""
        return float(np.hypot(*np.array(self.vertices).T).max())

    @property
    def area(self) -> float:
        """Area of the polygon itself [m^2] (not of its hull)."""
        return abs(_shoelace(np.array(self.vertices)))

    @property
    def is_convex(self) -> bool:
        """Whether the polygon equals its convex hull (up to 1e-12 relative area)."""
        return _shoelace(self.hull) - self.area <= 1e-12 * _shoelace(self.hull)

    def at(self, poses) -> np.ndarray:
        """World coordinates of the hull's vertices at poses.

        Parameters
        ----------
        poses : array_like
            (M, 3) poses (x [m], y [m], theta [rad]).

        Returns
        -------
        numpy.ndarray
            (M, V, 2) hull vertices [m], counter-clockwise.
        """
        return _place(self.hull, _poses(poses))

    def polygon(self, x: float, y: float, theta: float) -> shapely.Polygon:
        """The footprint polygon itself (not its hull) at pose (x [m], y [m], theta [rad])."""
        return shapely.Polygon(_place(np.array(self.vertices), np.array([[x, y, theta]], dtype=float))[0])


def _poses(poses, what: str = "poses") -> np.ndarray:
    p = np.asarray(poses, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InvalidInput(f"{what} must be an (M, 3) array of (x, y, theta), got shape {p.shape}")
    return p


def _place(shape: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(..., V, 2) world coordinates of robot-frame points ``shape`` (V, 2) at poses (..., 3)."""
    c = np.cos(poses[..., 2])[..., None]
    s = np.sin(poses[..., 2])[..., None]
    gx, gy = shape[:, 0], shape[:, 1]
    return np.stack([poses[..., 0, None] + c * gx - s * gy, poses[..., 1, None] + s * gx + c * gy], axis=-1)


def offset_convex(hull: np.ndarray, eps: float) -> np.ndarray:
    """A convex polygon containing ``hull (+) disk(eps)``, its vertices within sqrt(2) eps of the hull's.

    Every edge of the counter-clockwise ``hull`` (V, 2) moves out by ``eps`` [m];
    at a corner turning by beta the offset edges meet at one mitre point
    (beta <= 90 degrees) or are joined by a third edge tangent to the circle of
    radius eps about the corner (two points; beta > 90 degrees).  Each point lies
    eps / cos(beta / 2k) from its corner, k the number of points there.
    """
    if eps <= 0:
        return np.array(hull, dtype=float)
    prev = np.roll(hull, 1, axis=0)
    nxt = np.roll(hull, -1, axis=0)
    d_in, d_out = hull - prev, nxt - hull
    a_in = np.arctan2(-d_in[:, 0], d_in[:, 1])  # outward normal (dy, -dx) of a counter-clockwise edge
    a_out = np.arctan2(-d_out[:, 0], d_out[:, 1])
    beta = (a_out - a_in) % (2 * math.pi)
    out = []
    for v, a0, b in zip(hull, a_in, beta):
        k = 1 if b <= math.pi / 2 + 1e-9 else 2
        half = b / (2 * k)
        reach = eps / math.cos(half) * (1 + 1e-12)
        for j in range(k):
            phi = a0 + half * (2 * j + 1)
            out.append((v[0] + reach * math.cos(phi), v[1] + reach * math.sin(phi)))
    return np.array(out)


def sweep_tolerance(spacing: float, max_curvature: float, circumradius: float,
                    max_curvature_rate: float = 0.0) -> float:
    """The swept-footprint bound eps = ds^2 / 8 (kappa + sigma R + kappa^2 R) [m] (module docstring).

    Parameters
    ----------
    spacing : float
        ds, the largest arc length between consecutive poses [m].
    max_curvature : float
        kappa_max [1/m].
    circumradius : float
        R [m].
    max_curvature_rate : float
        sigma [1/m^2].
    """
    k, r = max_curvature, circumradius
    return spacing * spacing / 8.0 * (k + max_curvature_rate * r + k * k * r)


class _ObstacleIndex:
    """Every forbidden region of a world as shapely geometries in one STRtree.

    Attributes
    ----------
    geoms : numpy.ndarray
        (N,) prepared shapely geometries: obstacle parts, then boxes.
    bounds : numpy.ndarray
        (N, 4) their bounding boxes (xmin, ymin, xmax, ymax) [m].
    tree : shapely.STRtree or None
        None when there is nothing but the bounds.
    n_parts, n_boxes : int
        How many obstacle parts and raster / outside boxes [count].
    """

    def __init__(self, world: World) -> None:
        geoms = []
        union = world.obstacle_union
        parts = [] if union is None else [p for p in shapely.get_parts(union) if not p.is_empty]
        geoms.extend(parts)
        boxes = [np.empty((0, 4))]
        xmin, ymin, xmax, ymax = world.bounds
        for raster in world.rasters:
            boxes.append(cell_boxes(np.asarray(raster.values, dtype=bool), raster.geometry))
            if raster.outside:
                gx0, gy0, gx1, gy1 = raster.geometry.bounds
                outside = [(xmin, ymin, min(gx0, xmax), ymax), (max(gx1, xmin), ymin, xmax, ymax),
                           (xmin, ymin, xmax, min(gy0, ymax)), (xmin, max(gy1, ymin), xmax, ymax)]
                boxes.append(np.array([b for b in outside if b[0] < b[2] and b[1] < b[3]]).reshape(-1, 4))
        boxes = np.concatenate(boxes)
        geoms.extend(shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3]).tolist())
        self.geoms = np.array(geoms, dtype=object)
        shapely.prepare(self.geoms)
        self.bounds = shapely.bounds(self.geoms).reshape(-1, 4)
        #: The same as Python lists, for the search's per-state loop.
        self.bounds_list = [tuple(b) for b in self.bounds.tolist()]
        self.geoms_list = self.geoms.tolist()
        self.n_parts, self.n_boxes = len(parts), len(boxes)
        self.tree = shapely.STRtree(self.geoms) if len(self.geoms) else None


def cell_boxes(values: np.ndarray, geometry) -> np.ndarray:
    """Boxes (xmin, ymin, xmax, ymax) [m] whose union is exactly the true cells of a boolean layer.

    Runs of true cells along each row, then equal runs in consecutive rows stacked into one box.
    """
    h, w = values.shape
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = values
    step = np.diff(padded, axis=1)
    rows, c0 = np.nonzero(step == 1)
    _, c1 = np.nonzero(step == -1)  # one past the run's last cell; same row order as the starts
    if not rows.size:
        return np.empty((0, 4))
    order = np.lexsort((rows, c1, c0))
    rows, c0, c1 = rows[order], c0[order], c1[order]
    new = np.ones(len(rows), dtype=bool)
    new[1:] = (c0[1:] != c0[:-1]) | (c1[1:] != c1[:-1]) | (rows[1:] != rows[:-1] + 1)
    first = np.flatnonzero(new)
    last = np.append(first[1:], len(rows)) - 1
    res = geometry.resolution
    ox, oy = geometry.origin
    return np.column_stack([ox + c0[first] * res, oy + rows[first] * res,
                            ox + c1[first] * res, oy + (rows[last] + 1) * res])


def obstacle_index(world: World) -> _ObstacleIndex:
    """The world's obstacle index for footprint checks, built on first use and kept in ``world.derived``."""
    index = world.derived.get(INDEX_KEY)
    if index is None:
        index = world.derived[INDEX_KEY] = _ObstacleIndex(world)
    return index


@dataclass(frozen=True)
class PrimitiveSweeps:
    """Swept regions of a lattice's primitives relative to their start, for :meth:`FootprintChecker.blocked_primitives`.

    Attributes
    ----------
    relative : numpy.ndarray
        (K, A, n + 1, 3) the primitives' samples (dx [m], dy [m], theta [rad]).
    regions : list
        [heading][action] -> prepared shapely Polygon, the union of the piece
        hulls (the grown-hull sweeps of consecutive samples), relative to the
        start [m].
    bounds : list
        [heading][action] -> (xmin, ymin, xmax, ymax) of that polygon [m].
    reach : list
        [heading] -> (xmin, ymin, xmax, ymax) over all actions [m].

    Notes
    -----
    The table depends on the footprint, the primitives and eps, not on the
    world: checkers of the same footprint and bounds may share it.
    """

    relative: np.ndarray
    regions: list
    bounds: list
    reach: list

    @property
    def n_actions(self) -> int:
        """A, the number of actions per heading."""
        return self.relative.shape[1]


class FootprintChecker:
    """Collision checks of a footprint and of its swept area for one world.

    Parameters
    ----------
    world : World
    footprint : Footprint
        Checked as its convex hull.
    max_curvature : float
        kappa_max = 1 / rho of the motions it will be given [1/m], >= 0.
    spacing : float
        Largest arc length between consecutive poses it will be given [m], > 0.
    max_curvature_rate : float
        sigma, the largest |dkappa/ds| of those motions [1/m^2], >= 0 (0 on
        arcs and straights, sigma_max on clothoids).

    Notes
    -----
    The sweeps are exact in the sense of the module docstring: never a missed
    collision for motions obeying the stated bounds; a reported one has an
    obstacle within ``conservatism`` of the swept footprint hull.
    """

    def __init__(self, world: World, footprint: Footprint, max_curvature: float, spacing: float,
                 max_curvature_rate: float = 0.0) -> None:
        if not isinstance(footprint, Footprint):
            raise InvalidInput(f"footprint must be a Footprint, got {footprint!r}")
        for name, value in (("max_curvature", max_curvature), ("spacing", spacing),
                            ("max_curvature_rate", max_curvature_rate)):
            if not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
                raise InvalidInput(f"{name} must be a finite number, got {value!r}")
        if max_curvature < 0:
            raise InvalidInput(f"max_curvature must be >= 0 1/m, got {max_curvature}")
        if not spacing > 0:
            raise InvalidInput(f"spacing must be > 0 m, got {spacing}")
        if max_curvature_rate < 0:
            raise InvalidInput(f"max_curvature_rate must be >= 0 1/m^2, got {max_curvature_rate}")
        self.world = world
        self.footprint = footprint
        self.max_curvature = float(max_curvature)
        self.spacing = float(spacing)
        self.max_curvature_rate = float(max_curvature_rate)
        #: The bound eps [m] (module docstring).
        self.eps = sweep_tolerance(self.spacing, self.max_curvature, footprint.circumradius,
                                   self.max_curvature_rate)
        #: (G, 2) the footprint's hull offset outward by eps, robot frame [m], counter-clockwise.
        self.grown = offset_convex(footprint.hull, self.eps)
        self.grown.setflags(write=False)
        self._index = obstacle_index(world)
        self._tree = self._index.tree

    @property
    def index(self):
        """The world's obstacle index this checker tests against (:func:`obstacle_index`, one per world)."""
        return self._index

    @property
    def conservatism(self) -> float:
        """Bound delta [m] on how far from the swept footprint hull a reported obstacle may lie.

        kappa_max ds^2 / 8 + R kappa_max ds / 2 + sqrt(2) eps (module docstring).
        """
        k, ds, r = self.max_curvature, self.spacing, self.footprint.circumradius
        return k * ds * ds / 8 + r * k * ds / 2 + math.sqrt(2) * self.eps

    @property
    def margin(self) -> float:
        """How far beyond the pose reference a swept region can reach [m].

        The largest vertex distance of the grown hull: at least circumradius +
        eps (the offset's corners may add up to sqrt(2) eps, not more).
        """
        return float(np.hypot(self.grown[:, 0], self.grown[:, 1]).max())

    # -- whole-array checks ------------------------------------------------------------------

    def _blocked_geoms(self, geoms: np.ndarray) -> np.ndarray:
        out = np.zeros(len(geoms), dtype=bool)
        if self._tree is not None and len(geoms):
            hit = self._tree.query(geoms, predicate="intersects")
            out[hit[0]] = True
        return out

    def _outside(self, xy: np.ndarray) -> np.ndarray:
        """Whether any of the (..., V, 2) points leaves the bounds, per leading index."""
        xmin, ymin, xmax, ymax = self.world.bounds
        x, y = xy[..., 0], xy[..., 1]
        return ~((x >= xmin) & (x <= xmax) & (y >= ymin) & (y <= ymax)).all(axis=-1)

    def blocked_poses(self, poses) -> np.ndarray:
        """Whether the footprint's hull at each pose touches an obstacle or a true cell, or leaves the bounds.

        Parameters
        ----------
        poses : array_like
            (M, 3) poses (x [m], y [m], theta [rad]).

        Returns
        -------
        numpy.ndarray
            (M,) bool.
        """
        xy = self.footprint.at(poses)
        blocked = self._outside(xy)
        return blocked | self._blocked_geoms(shapely.polygons(xy))

    def _sweep_hulls(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grown vertices (..., M, G, 2) at poses (..., M, 3), and the (..., M - 1) piece hull polygons."""
        xy = _place(self.grown, poses)
        pairs = np.concatenate([xy[..., :-1, :, :], xy[..., 1:, :, :]], axis=-2)  # (..., M - 1, 2G, 2)
        # The hull of a line string through the points is their hull (and builds faster than a multipoint).
        return xy, shapely.convex_hull(shapely.linestrings(pairs))

    def blocked_sweeps(self, poses) -> np.ndarray:
        """Whether the swept footprint between each pair of consecutive poses is blocked.

        Parameters
        ----------
        poses : array_like
            (M, 3) poses (x [m], y [m], theta [rad]), M >= 1, consecutive
            ones at most ``spacing`` of arc length apart along a motion obeying
            ``max_curvature`` (and ``max_curvature_rate``); forward or reverse.

        Returns
        -------
        numpy.ndarray
            (M - 1,) bool: the grown hull of the two footprints touches an
            obstacle or a true cell, or leaves the bounds.
        """
        p = _poses(poses)
        if len(p) < 2:
            return np.zeros(0, dtype=bool)
        xy, hulls = self._sweep_hulls(p)
        out = self._outside(xy)
        return (out[:-1] | out[1:]) | self._blocked_geoms(hulls)

    def blocked_paths(self, poses) -> np.ndarray:
        """Whether any sweep along each of a batch of paths is blocked.

        Parameters
        ----------
        poses : array_like
            (m, n, 3) poses of m paths (x [m], y [m], theta [rad]), as for
            :meth:`blocked_sweeps`; n >= 1.

        Returns
        -------
        numpy.ndarray
            (m,) bool.
        """
        p = np.asarray(poses, dtype=float)
        if p.ndim != 3 or p.shape[2] != 3:
            raise InvalidInput(f"paths must be an (m, n, 3) array of (x, y, theta), got shape {p.shape}")
        m, n = p.shape[:2]
        if n < 2:
            return self.blocked_poses(p.reshape(-1, 3)) if n else np.zeros(m, dtype=bool)
        xy, hulls = self._sweep_hulls(p)
        out = self._outside(xy).any(axis=-1)
        return out | self._blocked_geoms(hulls.ravel()).reshape(m, n - 1).any(axis=-1)

    # -- the search's hot path ---------------------------------------------------------------

    def primitive_sweeps(self, relative) -> PrimitiveSweeps:
        """Precomputed swept regions of a lattice's primitives, relative to their start.

        Parameters
        ----------
        relative : array_like
            (K, A, n + 1, 3) samples (dx [m], dy [m], theta [rad]) of each
            action from each heading index, relative to the start position
            (absolute headings), as ``Lattice.primitives``; consecutive
            samples at most ``spacing`` apart.

        Returns
        -------
        PrimitiveSweeps
        """
        rel = np.asarray(relative, dtype=float)
        if rel.ndim != 4 or rel.shape[3] != 3 or rel.shape[2] < 2:
            raise InvalidInput(f"primitives must be a (K, A, n + 1, 3) array with n >= 1, got shape {rel.shape}")
        K, A = rel.shape[:2]
        xy, hulls = self._sweep_hulls(rel)  # (K, A, n + 1, G, 2), (K, A, n)
        lo, hi = xy.min(axis=(2, 3)), xy.max(axis=(2, 3))  # (K, A, 2): the bounds of the grown vertices
        regions, bounds, reach = [], [], []
        for k in range(K):
            row_r, row_b = [], []
            for a in range(A):
                # One polygon (consecutive hulls share a footprint), holes kept if a primitive loops.
                region = shapely.union_all(hulls[k, a])
                shapely.prepare(region)
                row_r.append(region)
                row_b.append((float(lo[k, a, 0]), float(lo[k, a, 1]), float(hi[k, a, 0]), float(hi[k, a, 1])))
            regions.append(row_r)
            bounds.append(row_b)
            b = np.array(row_b)
            reach.append((b[:, 0].min(), b[:, 1].min(), b[:, 2].max(), b[:, 3].max()))
        return PrimitiveSweeps(rel, regions, bounds, reach)

    def blocked_primitives(self, table: PrimitiveSweeps, m: int, x: float, y: float) -> list[bool]:
        """Whether each primitive from a state is blocked.

        Parameters
        ----------
        table : PrimitiveSweeps
            From :meth:`primitive_sweeps`.
        m : int
            Heading index of the state.
        x, y : float
            Position of the state [m].

        Returns
        -------
        list of bool
            One per action (length A), as :meth:`blocked_paths` of the
            primitives translated to (x, y).

        Notes
        -----
        The search's hot path: the bounds from the precomputed boxes, one
        STRtree query with the box around all the actions, then for each
        action whose own box meets a candidate's the exact test of its
        translated region against those candidates (prepared).  About 15 us
        per call for A = 3 and 25 us for A = 6 near obstacles, on polygon and
        5 cm grid worlds alike (2-core machine under load).
        """
        xmin, ymin, xmax, ymax = self.world.bounds
        out = [not (x + b0 >= xmin and y + b1 >= ymin and x + b2 <= xmax and y + b3 <= ymax)
               for b0, b1, b2, b3 in table.bounds[m]]
        tree = self._tree
        if tree is None or all(out):
            return out
        r0, r1, r2, r3 = table.reach[m]
        cand = tree.query(shapely.box(x + r0, y + r1, x + r2, y + r3)).tolist()
        if not cand:
            return out
        # Plain Python from here: a few candidates, and scalar shapely calls, beat numpy's per-call cost.
        boxes, geoms = self._index.bounds_list, self._index.geoms_list
        shift = (x, y)
        for a, (b0, b1, b2, b3) in enumerate(table.bounds[m]):
            if out[a]:
                continue
            x0, y0, x1, y1 = x + b0, y + b1, x + b2, y + b3
            near = [i for i in cand if boxes[i][0] <= x1 and boxes[i][2] >= x0 and boxes[i][1] <= y1
                    and boxes[i][3] >= y0]
            if near:
                region = shapely.transform(table.regions[m][a], lambda c: c + shift)
                out[a] = any(geoms[i].intersects(region) for i in near)
        return out
