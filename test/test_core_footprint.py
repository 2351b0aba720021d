"""Footprints: parsing, geometry, and the swept-footprint collision checker against a dense oracle.

The oracle of a piece between two consecutive samples is the footprint polygon itself at 200
poses along the exact motion (arcs and straights in closed form, clothoids integrated finely).
No false negatives: whenever the oracle touches an obstacle, a true cell, the outside of a
raster whose outside is blocked, or the outside of the bounds, the checker must say blocked.
False positives only within the stated tolerances: within sqrt(2) eps of the convex hull of the
footprint at the two samples (the offset), and within ``conservatism`` of the oracle.
"""
import math

import numpy as np
import pytest
import shapely

from core_helpers import box
from terrain_planner.errors import InvalidInput
from terrain_planner.footprint import (INDEX_KEY, Footprint, FootprintChecker, cell_boxes, offset_convex,
                                       sweep_tolerance)
from terrain_planner.grids import GridGeometry
from terrain_planner.vehicle import Lattice, VehicleParams, arc_points
from terrain_planner.world import OccupancyGrid, World

RHO = 0.33 / math.tan(math.pi / 6)  # TXT-1 minimum turning radius [m]
KAPPA = 1 / RHO
SIGMA = 9.09  # TXT-1 curvature rate [1/m^2]
DS = 0.045
NAV2 = "[[0.5, 0.3], [0.5, -0.3], [-0.5, -0.3], [-0.5, 0.3]]"
TXT1 = Footprint.from_points([(-0.07, -0.125), (0.38, -0.125), (0.38, 0.125), (-0.07, 0.125)])
DENSE = 200  # oracle poses per piece


# -- parsing -----------------------------------------------------------------------------------

def test_parse_nav2_example():
    fp = Footprint.parse(NAV2)
    assert fp.vertices == ((0.5, 0.3), (0.5, -0.3), (-0.5, -0.3), (-0.5, 0.3))
    assert fp.area == pytest.approx(0.6)
    assert fp.circumradius == pytest.approx(math.hypot(0.5, 0.3))
    assert fp.is_convex


@pytest.mark.parametrize("text", ["[[1,0],[0,1],[-1,0]]", "  [ [1 , 0] ,\n[0,1],\t[-1, 0] ]  ",
                                  "[[1e0, 0.0], [0, +1], [-1., -0]]", "[[1, 0], [0, 1], [-1, 0], [1, 0]]"])
def test_parse_accepts_free_whitespace_ints_and_a_closing_point(text):
    fp = Footprint.parse(text)
    assert fp.vertices == ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0))
    assert all(isinstance(v, float) for p in fp.vertices for v in p)


@pytest.mark.parametrize("text, message", [
    ("", "is empty"),
    ("[]", "is empty"),
    ("  [ ]", "is empty"),
    ("[[0, 0], [1, 0]]", "at least 3 points"),
    ("[[0, 0], [1, 0], [nan, 1]]", "non-finite"),
    ("[[0, 0], [1, 0], [0, inf]]", "non-finite"),
    ("[[0, 0], [1, 1], [2, 2]]", "zero area"),
    ("[[0, 0], [1, 0], [1, 0]]", "zero area"),
    ("[[0, 0], [1, 1], [1, 0], [0, 1]]", "self-intersecting"),
    ("[[0, 0], [1, 0], [a, 1]]", "not a number"),
    ("[[0, 0, 0], [1, 0], [0, 1]]", "two coordinates"),
    ("[[0], [1, 0], [0, 1]]", "two coordinates"),
    ("[0, 0, 1, 0, 0, 1]", "list of [x, y] points"),
    ("[[0, 0], [1, 0], [0, 1]", "list of [x, y] points"),
    ("[[0, 0] [1, 0], [0, 1]]", "list of [x, y] points"),
    ("[[0, 0], [1, [0]], [0, 1]]", "list of [x, y] points"),
    ("0.3", "list of [x, y] points"),
])
def test_parse_errors_name_the_problem(text, message):
    with pytest.raises(InvalidInput, match=message.replace("[", r"\[").replace("]", r"\]")):
        Footprint.parse(text)


def test_parse_refuses_a_non_string():
    with pytest.raises(InvalidInput, match="must be a string"):
        Footprint.parse([[0, 0], [1, 0], [0, 1]])


def test_parse_optional():
    assert Footprint.parse_optional("") is None
    assert Footprint.parse_optional("[]") is None
    assert Footprint.parse_optional(" [ ] ") is None
    assert Footprint.parse_optional(NAV2) == Footprint.parse(NAV2)
    with pytest.raises(InvalidInput, match="at least 3 points"):
        Footprint.parse_optional("[[0, 0], [1, 0]]")


def test_from_points_names_the_input_and_checks_like_parse():
    fp = Footprint.from_points(np.array([[0, 0], [2, 0], [0, 1]]))
    assert fp.area == pytest.approx(1.0)
    with pytest.raises(InvalidInput, match="robot.footprint needs at least 3 points"):
        Footprint.from_points([[0, 0], [1, 0]], what="robot.footprint")
    with pytest.raises(InvalidInput, match="robot.footprint is self-intersecting"):
        Footprint.from_points([[0, 0], [1, 1], [1, 0], [0, 1]], what="robot.footprint")
    with pytest.raises(InvalidInput, match="two coordinates"):
        Footprint.from_points([[0, 0, 1], [1, 0, 1], [0, 1, 1]])
    with pytest.raises(InvalidInput, match="list of"):
        Footprint.from_points("abc")
    with pytest.raises(InvalidInput, match="non-finite"):
        Footprint(((0.0, 0.0), (1.0, 0.0), (0.0, float("nan"))))  # direct construction is checked too


# -- geometry ----------------------------------------------------------------------------------

@pytest.mark.parametrize("radius, sides", [(0.3, 16), (0.05, 3), (1.7, 5), (0.25, 64)])
def test_circle_circumscribes_the_disk(radius, sides):
    fp = Footprint.circle(radius, sides)
    poly = shapely.Polygon(fp.vertices)
    assert len(fp.vertices) == sides and fp.is_convex
    # The boundary is nowhere closer to the centre than the radius: the disk lies inside.
    assert poly.exterior.distance(shapely.Point(0, 0)) >= radius
    assert poly.exterior.distance(shapely.Point(0, 0)) == pytest.approx(radius, rel=1e-9)
    assert fp.circumradius == pytest.approx(radius / math.cos(math.pi / sides), rel=1e-9)


@pytest.mark.parametrize("radius, sides, message", [(0.0, 16, "robot radius"), (-1, 16, "robot radius"),
                                                   (math.inf, 16, "robot radius"), ("x", 16, "robot radius"),
                                                   (0.3, 2, "sides"), (0.3, 4.5, "sides")])
def test_circle_errors(radius, sides, message):
    with pytest.raises(InvalidInput, match=message):
        Footprint.circle(radius, sides)


def test_hull_is_counter_clockwise_for_a_clockwise_footprint():
    fp = Footprint.parse(NAV2)  # clockwise
    h = fp.hull
    area = 0.5 * np.sum(h[:, 0] * np.roll(h[:, 1], -1) - np.roll(h[:, 0], -1) * h[:, 1])
    assert area == pytest.approx(0.6)  # positive: counter-clockwise
    assert sorted(map(tuple, h.tolist())) == sorted(fp.vertices)
    assert not h.flags.writeable


def test_collinear_vertex_is_convex_and_dropped_from_the_hull():
    fp = Footprint.from_points([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)])
    assert fp.is_convex and len(fp.hull) == 4


def test_non_convex_footprint_is_checked_as_its_hull():
    # An L: the notch [0.2, 0.6] x [0.2, 0.6] is outside the polygon but inside its hull.
    fp = Footprint.from_points([(0, 0), (0.6, 0), (0.6, 0.2), (0.2, 0.2), (0.2, 0.6), (0, 0.6)])
    assert not fp.is_convex
    assert fp.area == pytest.approx(0.2)
    assert len(fp.hull) == 5
    world = World((-2, -2, 2, 2), [box(0.35, 0.35, 0.4, 0.4)])
    assert not fp.polygon(0, 0, 0).intersects(world.obstacle_union)
    checker = FootprintChecker(world, fp, KAPPA, DS)
    assert checker.blocked_poses([[0, 0, 0]]).tolist() == [True]  # conservative: the notch is not free
    assert checker.blocked_poses([[-1, -1, 0]]).tolist() == [False]


def test_at_and_polygon_place_the_footprint():
    poses = np.array([[1.0, 2.0, 0.3], [-0.5, 0.1, -2.0], [0, 0, 0]])
    xy = TXT1.at(poses)
    assert xy.shape == (3, 4, 2)
    for p, corners in zip(poses, xy):
        poly = TXT1.polygon(*p)
        assert poly.is_valid and poly.area == pytest.approx(TXT1.area)
        assert shapely.equals(shapely.Polygon(corners), poly)
    # Rear axle at the origin, heading +y: the front edge is at y = 0.38.
    assert TXT1.polygon(0, 0, math.pi / 2).bounds == pytest.approx((-0.125, -0.07, 0.125, 0.38))
    with pytest.raises(InvalidInput, match="poses must be an"):
        TXT1.at([1.0, 2.0, 0.3])


def test_tolerance_formula_and_txt1_numbers():
    r = math.hypot(0.38, 0.125)
    assert TXT1.circumradius == pytest.approx(r)
    eps = sweep_tolerance(DS, KAPPA, r)
    assert eps == pytest.approx(DS ** 2 / 8 * (KAPPA + KAPPA ** 2 * r))
    assert eps == pytest.approx(0.75e-3, abs=0.01e-3)  # as the module docstring states
    assert sweep_tolerance(DS, KAPPA, r, SIGMA) == pytest.approx(1.67e-3, abs=0.01e-3)
    world = World((0, 0, 5, 5))
    checker = FootprintChecker(world, TXT1, KAPPA, DS)
    assert checker.eps == pytest.approx(eps)
    assert r + eps <= checker.margin <= r + math.sqrt(2) * eps + 1e-12
    assert checker.conservatism == pytest.approx(0.01725, abs=5e-5)
    assert FootprintChecker(world, TXT1, KAPPA, DS, SIGMA).eps == pytest.approx(1.67e-3, abs=0.01e-3)


@pytest.mark.parametrize("seed", range(6))
def test_offset_contains_the_grown_hull_and_stays_close(seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(int(rng.integers(3, 9)), 2)) * rng.uniform(0.05, 1, 2)
    if seed == 0:
        pts = np.array([[0, 0], [1, 0.05], [1, -0.05]])  # very acute corner (5.7 degrees)
    hull = Footprint.from_points(shapely.get_coordinates(shapely.MultiPoint(pts).convex_hull)[:-1]).hull
    eps = float(rng.uniform(1e-4, 0.05))
    grown = offset_convex(hull, eps)
    poly = shapely.Polygon(grown)
    assert poly.is_valid
    assert poly.contains(shapely.Polygon(hull).buffer(eps, quad_segs=64))
    # No point of it lies further than sqrt(2) eps from the hull.
    assert shapely.Polygon(hull).hausdorff_distance(poly) <= math.sqrt(2) * eps * (1 + 1e-9)
    assert len(grown) <= 2 * len(hull)


def test_checker_validates_its_parameters():
    world = World((0, 0, 5, 5))
    for kwargs, message in [(dict(max_curvature=-1), "max_curvature"), (dict(spacing=0), "spacing"),
                            (dict(spacing=math.nan), "spacing"), (dict(max_curvature_rate=-0.1), "max_curvature_rate"),
                            (dict(max_curvature="a"), "max_curvature")]:
        args = dict(max_curvature=KAPPA, spacing=DS) | kwargs
        with pytest.raises(InvalidInput, match=message):
            FootprintChecker(world, TXT1, **args)
    with pytest.raises(InvalidInput, match="Footprint"):
        FootprintChecker(world, [[0, 0], [1, 0], [0, 1]], KAPPA, DS)
    checker = FootprintChecker(world, TXT1, KAPPA, DS)
    with pytest.raises(InvalidInput, match="paths must be"):
        checker.blocked_paths(np.zeros((4, 3)))
    with pytest.raises(InvalidInput, match="primitives must be"):
        checker.primitive_sweeps(np.zeros((4, 3, 3)))


# -- the obstacle index ------------------------------------------------------------------------

def test_cell_boxes_cover_exactly_the_true_cells():
    rng = np.random.default_rng(3)
    values = rng.random((37, 53)) < 0.3
    values[5:15, 10:20] = True  # a block: stacked runs merge
    g = GridGeometry(53, 37, 0.0625, (-1.25, 0.5))
    boxes = cell_boxes(values, g)
    rows, cols = np.nonzero(values)
    cells = shapely.union_all(shapely.box(-1.25 + cols * 0.0625, 0.5 + rows * 0.0625,
                                          -1.25 + (cols + 1) * 0.0625, 0.5 + (rows + 1) * 0.0625))
    merged = shapely.union_all(shapely.box(*boxes.T))
    assert len(boxes) < len(rows)
    assert shapely.symmetric_difference(cells, merged).area == 0
    assert merged.area == pytest.approx(values.sum() * 0.0625 ** 2)
    assert cell_boxes(np.zeros((3, 4), bool), GridGeometry(4, 3, 1.0)).shape == (0, 4)


def test_index_is_built_once_per_world():
    world = World((0, 0, 5, 5), [box(1, 1, 2, 2)])
    a = FootprintChecker(world, TXT1, KAPPA, DS)
    b = FootprintChecker(world, Footprint.circle(0.2), KAPPA, 0.02)
    assert world.derived[INDEX_KEY] is a.index is b.index


def test_outside_of_a_raster_is_blocked_when_unknown_is():
    occ = OccupancyGrid(np.zeros((40, 40), np.int8), GridGeometry(40, 40, 0.05, (1.0, 1.0)))  # 1..3 m
    for allow_unknown, expected in [(False, [False, True, True]), (True, [False, False, False])]:
        world = World((0, 0, 5, 5), occupancy=occ, allow_unknown=allow_unknown)
        checker = FootprintChecker(world, Footprint.circle(0.1), KAPPA, DS)
        # Inside the raster; straddling its edge; wholly outside it.
        assert checker.blocked_poses([[2, 2, 0], [2.95, 2, 0], [4, 4, 0]]).tolist() == expected


def test_world_without_obstacles_checks_the_bounds_only():
    world = World((0, 0, 5, 5))
    checker = FootprintChecker(world, TXT1, KAPPA, DS)
    assert checker.index.tree is None
    assert checker.blocked_poses([[1, 1, 0], [4.7, 1, 0], [0.1, 1, 0]]).tolist() == [False, True, False]
    assert checker.blocked_poses([[0.06, 1, 0]]).tolist() == [True]
    lattice = Lattice(VehicleParams(), 2, sample_spacing=DS)
    table = checker.primitive_sweeps(lattice.primitives)
    assert checker.blocked_primitives(table, 0, 2.5, 2.5) == [False] * 3
    assert checker.blocked_primitives(table, 0, 4.5, 2.5) == [True] * 3


# -- gates and cells ---------------------------------------------------------------------------

def _straight(x0, x1, y=0.0, spacing=DS):
    n = math.ceil((x1 - x0) / spacing)
    xs = np.linspace(x0, x1, n + 1)
    return np.column_stack([xs, np.full_like(xs, y), np.zeros_like(xs)])


def _rect(length, width, rear=0.07):
    return Footprint.from_points([(-rear, -width / 2), (length - rear, -width / 2), (length - rear, width / 2),
                                  (-rear, width / 2)])


@pytest.mark.parametrize("as_grid", [False, True])
def test_gate(as_grid):
    # A gate 0.30 m wide in a wall at x in [2.0, 2.2]: y in [-0.15, 0.15] is open.
    if as_grid:
        res = 0.05
        occ = np.zeros((80, 100), np.int8)  # x 0..5, y -2..2
        occ[:, 40:44] = 100
        occ[37:43, 40:44] = 0  # rows 37..42: y in [-0.15, 0.15]
        world = World((0, -2, 5, 2), occupancy=OccupancyGrid(occ, GridGeometry(100, 80, res, (0.0, -2.0))))
    else:
        world = World((0, -2, 5, 2), [box(2.0, -2.5, 2.2, -0.15), box(2.0, 0.15, 2.2, 2.5)])
    path = _straight(0.5, 4.0)
    free = lambda fp: not FootprintChecker(world, fp, KAPPA, DS).blocked_sweeps(path).any()  # noqa: E731
    assert free(_rect(0.45, 0.25))
    assert not free(_rect(0.45, 0.31))
    assert free(_rect(0.001, 0.001, rear=0.0))
    # Off-centre by 0.05 m the 0.25 m footprint still passes (0.025 m to spare), by 0.1 m not.
    checker = FootprintChecker(world, _rect(0.45, 0.25), KAPPA, DS)
    assert not checker.blocked_sweeps(_straight(0.5, 4.0, y=0.02)).any()
    assert checker.blocked_sweeps(_straight(0.5, 4.0, y=0.1)).any()
    # The wide footprint is blocked in the sweep only, not at the samples ahead of the gate.
    wide = FootprintChecker(world, _rect(0.45, 0.31), KAPPA, DS)
    assert not wide.blocked_poses(_straight(0.5, 1.5)).any()
    assert wide.blocked_paths(path[None]).tolist() == [True]


def test_point_sized_footprint_passes_where_a_wide_one_does_not():
    world = World((0, -1, 4, 1), [box(1.5, -1.5, 1.6, -0.005), box(1.5, 0.005, 1.6, 1.5)])  # a 1 cm slit
    path = _straight(0.5, 3.0)
    tiny = FootprintChecker(world, _rect(0.002, 0.002, rear=0.001), KAPPA, DS)
    wide = FootprintChecker(world, _rect(0.45, 0.25), KAPPA, DS)
    assert not tiny.blocked_sweeps(path).any()
    assert wide.blocked_sweeps(path).any()


def test_a_cell_touched_only_by_a_corner_counts():
    res = 0.0625  # exact binary fractions: the touching case is exact
    occ = np.zeros((32, 32), np.int8)
    occ[20, 20] = 100  # the cell [1.25, 1.3125] x [1.25, 1.3125]
    world = World((0, 0, 2, 2), occupancy=OccupancyGrid(occ, GridGeometry(32, 32, res)))
    square = Footprint.from_points([(0, 0), (0.25, 0), (0.25, 0.25), (0, 0.25)])
    checker = FootprintChecker(world, square, KAPPA, DS)
    # Corner exactly on the cell's corner: touching is a collision.
    assert checker.blocked_poses([[1.0, 1.0, 0.0]]).tolist() == [True]
    assert checker.blocked_poses([[1.0 - 1e-6, 1.0 - 1e-6, 0.0]]).tolist() == [False]
    # A diamond (square at 45 degrees) whose corner reaches 1 mm into the cell while the pose
    # reference, the centre of the footprint and all the point robot's samples miss it.
    diamond = Footprint.from_points([(-0.1, 0), (0, -0.1), (0.1, 0), (0, 0.1)])
    checker = FootprintChecker(world, diamond, KAPPA, DS)
    pose = np.array([[1.25 + 0.03, 1.25 - 0.1 + 0.001, 0.0]])
    assert checker.blocked_poses(pose).tolist() == [True]
    assert not world.blocked_points(pose[:, 0], pose[:, 1]).any()
    # The sweep along x: only the corner enters the cell in the middle, between samples.
    path = np.column_stack([np.linspace(1.1, 1.46, 9), np.full(9, 1.151), np.zeros(9)])
    sweeps = checker.blocked_sweeps(path)
    assert sweeps.any() and not checker.blocked_poses(path[[0, -1]]).any()
    assert not world.blocked_polylines(path[None, :, :2]).any()


# -- exactness against the dense oracle --------------------------------------------------------

def _integrate(start, pieces, spacing, dense=DENSE):
    """Samples and dense poses of a motion made of (kappa0, sigma, signed length) pieces.

    Headings in closed form, positions by Simpson's rule on the dense grid (error ~1e-13 m).
    Each piece is cut into ceil(length / spacing) equal intervals, each into ``dense`` steps.
    Returns the (M, 3) samples and an (M - 1, dense + 1, 3) array of dense poses per interval.
    """
    x, y, th = start
    samples, intervals = [np.array([x, y, th])], []
    for k0, sig, length in pieces:
        n = max(1, math.ceil(abs(length) / spacing * (1 - 1e-12)))
        h = length / (n * dense)
        for i in range(n):
            u = (i * dense + np.arange(dense + 1)) * h  # signed arc length from the piece's start
            um = u[:-1] + h / 2
            th_u = th + k0 * u + sig * u * u / 2
            th_m = th + k0 * um + sig * um * um / 2
            dx = h / 6 * (np.cos(th_u[:-1]) + 4 * np.cos(th_m) + np.cos(th_u[1:]))
            dy = h / 6 * (np.sin(th_u[:-1]) + 4 * np.sin(th_m) + np.sin(th_u[1:]))
            px = samples[-1][0] + np.concatenate([[0.0], np.cumsum(dx)])
            py = samples[-1][1] + np.concatenate([[0.0], np.cumsum(dy)])
            block = np.column_stack([px, py, th_u])
            intervals.append(block)
            samples.append(block[-1])
        x, y = samples[-1][:2]
        th = th + k0 * length + sig * length * length / 2
        samples[-1] = np.array([x, y, th])
        intervals[-1][-1] = samples[-1]
    return np.array(samples), np.array(intervals)


def _placed(vertices, poses):
    """(..., V, 2) the vertices at poses (..., 3), computed here independently of the module."""
    v = np.asarray(vertices, float)
    c, s = np.cos(poses[..., 2:3]), np.sin(poses[..., 2:3])
    return np.stack([poses[..., 0:1] + c * v[:, 0] - s * v[:, 1], poses[..., 1:2] + s * v[:, 0] + c * v[:, 1]], -1)


def _random_motion(rng, sigma_max, kappa_max=KAPPA):
    """Two or three pieces: arcs, straights, reverse arcs, and clothoids when sigma_max > 0."""
    pieces = []
    for _ in range(int(rng.integers(2, 4))):
        kind = rng.choice(["left", "right", "straight", "any", "clothoid"] if sigma_max > 0 else
                          ["left", "right", "straight", "any"])
        length = float(rng.choice([rng.uniform(0.02, 0.6), DS * int(rng.integers(1, 8))]))  # often whole pieces
        length *= -1 if rng.random() < 0.35 else 1  # reverse
        if kind == "clothoid":
            k0 = float(rng.uniform(-kappa_max, kappa_max))
            sig = float(rng.uniform(-sigma_max, sigma_max))
            # Keep |kappa| <= kappa_max along the piece.
            room = (kappa_max - k0 * np.sign(sig * length)) / abs(sig) if sig else abs(length)
            length = math.copysign(min(abs(length), room), length)
            pieces.append((k0, sig, length))
        else:
            k0 = {"left": 1.0, "right": -1.0, "straight": 0.0}.get(kind, float(rng.uniform(-1, 1))) * kappa_max
            pieces.append((k0, 0.0, length))
    return pieces


def _forbidden_sets(world, occ=None, grid=None, allow_unknown=True):
    """The forbidden region as one shapely geometry, built here from the inputs: obstacles, true
    cells, the outside of a raster when unknown is blocked, and the outside of the bounds."""
    parts = []
    if world.obstacle_union is not None:
        parts.append(world.obstacle_union)
    if occ is not None:
        blocked = occ >= world.occupied_threshold
        if not allow_unknown:
            blocked |= occ < 0
        rows, cols = np.nonzero(blocked)
        (ox, oy), res = grid.origin, grid.resolution
        parts.extend(shapely.box(ox + cols * res, oy + rows * res, ox + (cols + 1) * res, oy + (rows + 1) * res))
        if not allow_unknown:
            parts.append(shapely.difference(shapely.box(*world.bounds), shapely.box(*grid.bounds)))
    xmin, ymin, xmax, ymax = world.bounds
    frame = shapely.difference(shapely.box(xmin - 10, ymin - 10, xmax + 10, ymax + 10), shapely.box(*world.bounds))
    parts.append(frame)
    region = shapely.union_all([p for p in parts if not p.is_empty])
    shapely.prepare(region)
    return region


def _snap(rng, geoms, near, eps, tol):
    """Move each geometry that does not overlap ``near`` to a random distance from it: overlapping it
    by less than eps (the hardest case), or within tol, 3 tol or 2 cm of it."""
    out = []
    for g in geoms:
        d = shapely.distance(near, g)
        if d > 0:
            a, b = np.array(shapely.shortest_line(near, g).coords)
            target = rng.choice([-rng.uniform(0, eps), rng.uniform(-0.3 * tol, 0.3 * tol), rng.uniform(0, 3 * tol),
                                 rng.uniform(0, 0.02)])
            g = shapely.affinity.translate(g, *((target - d) * (b - a) / d))
        out.append(g)
    return out


class _Tally:
    """Counts of the oracle's cases, so that the tests are seen to meet each kind."""

    def __init__(self):
        self.touching = self.near_miss_free = self.free = self.blocked_within_tolerance = 0


def _check_pieces(checker, fp, samples, intervals, forbidden, tally):
    """The three claims, per piece (consecutive samples)."""
    blocked = checker.blocked_sweeps(samples)
    assert blocked.shape == (len(samples) - 1,)
    polys = shapely.polygons(_placed(fp.vertices, intervals))  # the footprint itself at every dense pose
    touch = shapely.intersects(forbidden, polys).any(axis=1)
    # A non-convex footprint is checked as its hull: the tolerance holds for the hull's sweep.
    dist = shapely.distance(forbidden, shapely.polygons(_placed(fp.hull, intervals))).min(axis=1)
    ends = _placed(fp.hull, samples)
    hulls = shapely.convex_hull(shapely.multipoints(np.concatenate([ends[:-1], ends[1:]], axis=1)))
    hull_dist = shapely.distance(forbidden, hulls)
    # Where the oracle can lag the true swept area: half a dense step of the fastest body point.
    lag = checker.spacing / (2 * DENSE) * (1 + checker.max_curvature * fp.circumradius)
    for i in range(len(blocked)):
        if touch[i]:
            tally.touching += 1
            assert blocked[i], f"piece {i}: the footprint touches an obstacle but the sweep is free"
        if blocked[i]:
            assert hull_dist[i] <= math.sqrt(2) * checker.eps * (1 + 1e-9) + 1e-9, (i, hull_dist[i], checker.eps)
            assert dist[i] <= checker.conservatism + lag + 1e-9, (i, dist[i], checker.conservatism)
            if not touch[i]:
                tally.blocked_within_tolerance += 1
        else:
            tally.free += 1
            tally.near_miss_free += bool(dist[i] < 0.005)
    # The bound itself: every vertex stays within eps of the chord between its two sample positions.
    v = _placed(fp.hull, intervals)  # (pieces, DENSE + 1, V, 2)
    a, b = v[:, :1], v[:, -1:]
    ab = b - a
    t = np.clip(((v - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0, 1)
    off = np.hypot(*np.moveaxis(v - a - t[..., None] * ab, -1, 0))
    assert off.max() <= checker.eps * (1 + 1e-9) + 1e-12, (off.max(), checker.eps)
    # The batch form agrees with the per-piece form.
    assert checker.blocked_paths(samples[None]).tolist() == [bool(blocked.any())]
    # Poses: the hull at each sample.
    at_samples = shapely.intersects(forbidden, shapely.polygons(_placed(fp.hull, samples)))
    assert checker.blocked_poses(samples).tolist() == at_samples.tolist()


FOOTPRINTS = [TXT1, Footprint.parse(NAV2), Footprint.circle(0.2, 8),
              Footprint.from_points([(0, 0), (0.3, -0.02), (0.05, 0.15)]),  # acute, offset from the reference
              Footprint.from_points([(-0.1, -0.2), (0.4, -0.2), (0.4, 0.2), (0.3, 0.2), (0.3, -0.1), (-0.1, -0.1)])]


@pytest.mark.parametrize("seed", range(24))
def test_sweeps_against_the_oracle_polygon_world(seed):
    rng = np.random.default_rng(seed)
    fp = FOOTPRINTS[seed % len(FOOTPRINTS)]
    sigma = SIGMA if seed % 3 == 2 else 0.0
    samples, intervals = _integrate((3.0, 3.0, float(rng.uniform(-math.pi, math.pi))), _random_motion(rng, sigma),
                                    DS)
    swept = shapely.union_all(shapely.polygons(_placed(fp.vertices, intervals.reshape(-1, 3))))
    probe = World((0, 0, 6, 6))
    checker = FootprintChecker(probe, fp, KAPPA, DS, sigma)
    tol = checker.conservatism
    shapes = []
    for _ in range(12):
        c = np.array(shapely.get_coordinates(swept.exterior.interpolate(rng.random(), normalized=True))[0])
        c += rng.normal(size=2) * 0.1
        pts = c + rng.normal(size=(int(rng.integers(3, 6)), 2)) * rng.uniform(0.005, 0.1)
        shapes.append(shapely.MultiPoint(pts).convex_hull.buffer(0))
    shapes = [s for s in _snap(rng, shapes, swept, checker.eps, tol) if s.area > 0]
    bounds = (0, 0, 6, 6) if seed % 4 else tuple(np.array(swept.bounds) + [-0.01, -0.01, 0.002, 0.01])
    world = World(bounds, shapes)
    checker = FootprintChecker(world, fp, KAPPA, DS, sigma)
    tally = _Tally()
    _check_pieces(checker, fp, samples, intervals, _forbidden_sets(world), tally)


@pytest.mark.parametrize("seed", range(16))
def test_sweeps_against_the_oracle_grid_world(seed):
    rng = np.random.default_rng(100 + seed)
    fp = FOOTPRINTS[seed % len(FOOTPRINTS)]
    sigma = SIGMA if seed % 3 == 1 else 0.0
    samples, intervals = _integrate((2.5, 2.5, float(rng.uniform(-math.pi, math.pi))), _random_motion(rng, sigma),
                                    DS)
    swept = shapely.union_all(shapely.polygons(_placed(fp.vertices, intervals.reshape(-1, 3))))
    res = 0.05
    allow_unknown = seed % 4 != 3
    # A raster of 5 m or, without unknown allowed, 3.4 m square: the outside then counts.
    size = 100 if allow_unknown else 68
    occ = np.zeros((size, size), np.int8)
    occ[rng.random((size, size)) < 0.004] = 100
    occ[rng.random((size, size)) < 0.002] = -1
    # Cells near the swept area, then the whole grid shifted to bring the nearest one to about eps.
    for _ in range(25):
        c = np.array(shapely.get_coordinates(swept.exterior.interpolate(rng.random(), normalized=True))[0])
        c += rng.normal(size=2) * 0.08
        col, row = int((c[0] - 0.0) // res), int((c[1] - 0.0) // res)
        if 0 <= row < size and 0 <= col < size:
            occ[row, col] = 100
    origin = np.array([rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)]) + (0.0 if allow_unknown else 0.8)
    geometry = GridGeometry(size, size, res, tuple(origin))
    world = World((0, 0, 5, 5), occupancy=OccupancyGrid(occ, geometry), allow_unknown=allow_unknown)
    cells = _forbidden_sets(world, occ, geometry, allow_unknown)
    d = shapely.distance(swept, cells)
    if d > 0:
        a, b = np.array(shapely.shortest_line(swept, cells).coords)
        checker = FootprintChecker(world, fp, KAPPA, DS, sigma)
        target = rng.choice([-rng.uniform(0, 1), rng.uniform(0, 2)]) * checker.eps
        origin = origin + (target - d) * (b - a) / d
        geometry = GridGeometry(size, size, res, tuple(origin))
        world = World((0, 0, 5, 5), occupancy=OccupancyGrid(occ, geometry), allow_unknown=allow_unknown)
        cells = _forbidden_sets(world, occ, geometry, allow_unknown)
    checker = FootprintChecker(world, fp, KAPPA, DS, sigma)
    tally = _Tally()
    _check_pieces(checker, fp, samples, intervals, cells, tally)


def test_oracle_cases_cover_every_kind():
    """Over a batch of seeds the oracle test meets touching, near-miss and tolerance cases."""
    tally = _Tally()
    for seed in range(30):
        rng = np.random.default_rng(1000 + seed)
        fp = FOOTPRINTS[seed % 3]
        samples, intervals = _integrate((3.0, 3.0, float(rng.uniform(-math.pi, math.pi))),
                                        _random_motion(rng, 0.0), DS)
        swept = shapely.union_all(shapely.polygons(_placed(fp.vertices, intervals.reshape(-1, 3))))
        shapes = [shapely.Point(shapely.get_coordinates(swept.exterior.interpolate(rng.random(), normalized=True))[0]
                                + rng.normal(size=2) * 0.2).buffer(0.03, quad_segs=3) for _ in range(4)]
        eps = sweep_tolerance(DS, KAPPA, fp.circumradius)
        shapes = _snap(rng, shapes, swept, eps, 2 * eps)
        world = World((0, 0, 6, 6), shapes)
        checker = FootprintChecker(world, fp, KAPPA, DS)
        _check_pieces(checker, fp, samples, intervals, _forbidden_sets(world), tally)
    assert tally.touching >= 50
    assert tally.blocked_within_tolerance >= 10
    assert tally.near_miss_free >= 10
    assert tally.free >= 60


@pytest.mark.parametrize("turn, direction", [(1, 1), (-1, 1), (1, -1), (-1, -1)])
@pytest.mark.parametrize("fp", [TXT1, _rect(0.002, 0.002, rear=0.001)], ids=["txt1", "point"])
def test_worst_case_between_samples_is_caught(turn, direction, fp):
    """A full-lock piece of exactly ``spacing``: the point of the swept area furthest outside the
    chord of the footprint's outer corner (its sagitta, 0.61 mm for the TXT-1) is caught, though
    the hull of the footprints at the two samples misses it."""
    theta0 = 0.3
    n = 3
    start = np.array([2.0, 2.0, theta0])
    rel = arc_points(theta0, turn, direction * n * DS, RHO, n)
    samples = rel + (2.0, 2.0, 0.0)
    centre = start[:2] + turn * RHO * np.array([-math.sin(theta0), math.cos(theta0)])
    # The body point furthest from the turning centre, and its radius.
    corners = _placed(fp.vertices, samples[:1])[0] - centre
    far = corners[np.argmax(np.hypot(*corners.T))]
    radius = float(np.hypot(*far))
    # Where that corner is mid-way along the middle piece, just inside its radius: in the swept area.
    angle = math.atan2(far[1], far[0]) + turn * direction * 1.5 * DS / RHO
    tip = centre + (radius - 1e-7) * np.array([math.cos(angle), math.sin(angle)])
    outward = (tip - centre) / np.linalg.norm(tip - centre)
    side = np.array([-outward[1], outward[0]])
    spike = shapely.Polygon([tip, tip + 0.02 * outward + 0.002 * side, tip + 0.02 * outward - 0.002 * side])
    world = World((0, 0, 5, 5), [spike])
    checker = FootprintChecker(world, fp, KAPPA, DS)
    _, dense = _integrate(start, [(turn * KAPPA, 0.0, direction * n * DS)], DS)
    assert shapely.intersects(spike, shapely.polygons(_placed(fp.vertices, dense[1]))).any()  # the oracle touches
    ends = _placed(fp.vertices, samples[1:3]).reshape(-1, 2)
    assert not shapely.intersects(spike, shapely.MultiPoint(ends).convex_hull)  # the bare hull misses it
    assert checker.blocked_sweeps(samples).tolist() == [False, True, False]
    assert checker.blocked_paths(samples[None]).tolist() == [True]


# -- the search's primitives -------------------------------------------------------------------

def _relative(lattice, reverse):
    rel = lattice.primitives
    if not reverse:
        return rel
    rho, n = lattice.vehicle.min_turning_radius, lattice.samples_per_action
    back = np.empty_like(rel)
    for k in range(lattice.n_headings):
        for a, action in enumerate((-1, 0, 1)):
            back[k, a] = arc_points(float(lattice.heading(k)), action, -lattice.step, rho, n)
    return np.concatenate([rel, back], axis=1)  # (K, 6, n + 1, 3)


def _mixed_world(rng, res=0.05):
    shapes = [shapely.Point(rng.uniform(0.5, 7.5), rng.uniform(0.5, 5.5)).buffer(rng.uniform(0.05, 0.5), quad_segs=4)
              for _ in range(10)]
    shapes += [box(x, y, x + rng.uniform(0.02, 0.8), y + rng.uniform(0.02, 0.8))
               for x, y in zip(rng.uniform(0, 8, 6), rng.uniform(0, 6, 6))]
    h, w = int(6 / res), int(8 / res)
    occ = np.zeros((h, w), np.int8)
    occ[rng.random((h, w)) < 0.0015] = 100
    for _ in range(6):  # thin walls
        r, c = rng.integers(0, h), rng.integers(0, w)
        occ[r, c:c + rng.integers(1, 40)] = 100
    geometry = GridGeometry(w, h, res, (float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-0.1, 0.1))))
    return World((0, 0, 8, 6), shapes, OccupancyGrid(occ, geometry)), occ, geometry


@pytest.mark.parametrize("level, reverse, fp_index", [(1, False, 0), (2, False, 1), (2, True, 0), (3, True, 2),
                                                      (4, False, 3), (1, True, 4)])
def test_blocked_primitives_agree_with_blocked_paths_and_the_oracle(level, reverse, fp_index):
    rng = np.random.default_rng(level * 10 + reverse)
    fp = FOOTPRINTS[fp_index]
    world, occ, geometry = _mixed_world(rng)
    lattice = Lattice(VehicleParams(), level, sample_spacing=DS)
    rel = _relative(lattice, reverse)
    n = lattice.samples_per_action
    spacing = lattice.step / n
    checker = FootprintChecker(world, fp, KAPPA, spacing)
    table = checker.primitive_sweeps(rel)
    assert table.n_actions == rel.shape[1]
    # States near obstacles (the planner asks only those): not clear in the widened clearance map.
    clear = world.clear_map(lattice.step, margin=checker.margin)
    xs, ys = rng.uniform(-0.3, 8.3, 6000), rng.uniform(-0.3, 6.3, 6000)
    keep = ~clear.clear_at(xs, ys)
    xs, ys = xs[keep][:400], ys[keep][:400]
    ms = rng.integers(0, lattice.n_headings, len(xs))
    got = np.array([checker.blocked_primitives(table, int(m), float(x), float(y)) for m, x, y in zip(ms, xs, ys)])
    paths = rel[ms] + np.stack([xs, ys, np.zeros_like(xs)], -1)[:, None, None, :]
    want = checker.blocked_paths(paths.reshape(-1, n + 1, 3)).reshape(got.shape)
    assert (got == want).all()
    assert 0.1 < got.mean() < 0.95, got.mean()
    # Against the oracle: each primitive's footprint at 200 poses per piece, in closed form.
    forbidden = _forbidden_sets(world, occ, geometry, world.allow_unknown)
    acts = [-1, 0, 1] * (2 if reverse else 1)
    for i in range(0, len(xs), 12):
        m, x, y = int(ms[i]), xs[i], ys[i]
        for a, action in enumerate(acts):
            length = lattice.step if a < 3 else -lattice.step
            dense = arc_points(float(lattice.heading(m)), action, length, RHO, n * DENSE) + (x, y, 0.0)
            polys = shapely.polygons(_placed(fp.vertices, dense))
            if shapely.intersects(forbidden, polys).any():
                assert got[i, a], (m, x, y, a)
            if got[i, a]:
                lag = spacing / (2 * DENSE) * (1 + KAPPA * fp.circumradius)
                hulls = shapely.polygons(_placed(fp.hull, dense))
                assert shapely.distance(forbidden, hulls).min() <= checker.conservatism + lag + 1e-9


def test_blocked_primitives_on_a_grid_only_world_and_at_the_bounds():
    rng = np.random.default_rng(7)
    occ = np.zeros((120, 160), np.int8)
    occ[rng.random((120, 160)) < 0.01] = 100
    world = World(occupancy=OccupancyGrid(occ, GridGeometry(160, 120, 0.05)), allow_unknown=False)
    lattice = Lattice(VehicleParams(), 2, sample_spacing=DS)
    checker = FootprintChecker(world, TXT1, KAPPA, lattice.step / lattice.samples_per_action)
    table = checker.primitive_sweeps(lattice.primitives)
    xs, ys = rng.uniform(-0.2, 8.2, 500), rng.uniform(-0.2, 6.2, 500)
    ms = rng.integers(0, lattice.n_headings, 500)
    got = np.array([checker.blocked_primitives(table, int(m), float(x), float(y)) for m, x, y in zip(ms, xs, ys)])
    paths = lattice.primitives[ms] + np.stack([xs, ys, np.zeros_like(xs)], -1)[:, None, None, :]
    want = checker.blocked_paths(paths.reshape(-1, lattice.samples_per_action + 1, 3)).reshape(got.shape)
    assert (got == want).all()
    # A state whose footprint pokes out of the bounds is blocked whatever the action.
    assert checker.blocked_primitives(table, 0, 0.05, 3.0) == [True] * 3
