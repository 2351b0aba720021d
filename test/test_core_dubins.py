"""Exact Dubins steering (terrain_planner.steering.dubins).

The brute-force references here share no code with the module: they drive the
car with their own forward model (rotation about the arc centre) and search
segment lengths numerically.
"""

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, least_squares

from terrain_planner.steering.dubins import WORDS, DubinsPath, shortest_length, shortest_length_to_point
from terrain_planner.steering.dubins import candidates as dubins_words
from terrain_planner.steering.dubins import shortest_path, shortest_path_to_point
from terrain_planner.errors import InvalidInput

STEER = {"L": 1, "S": 0, "R": -1}
END_TOL = 1e-9        # [m] and [rad]: endpoints are exact up to rounding
LENGTH_TOL = 1e-7     # [m]: brute force against closed form
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------------------
# Independent references


def drive(x, y, th, steer, s, rho):
    """Pose after arc length s [m] (may be < 0: drive back) of one steering."""
    if steer == 0:
        return x + s * math.cos(th), y + s * math.sin(th), th
    # Rotate the position about the turning centre by the swept angle.
    cx, cy = x - steer * rho * math.sin(th), y + steer * rho * math.cos(th)
    a = steer * s / rho
    ca, sa = math.cos(a), math.sin(a)
    rx, ry = x - cx, y - cy
    return cx + ca * rx - sa * ry, cy + sa * rx + ca * ry, th + a


def drive_word(start, word, lengths, rho):
    pose = start
    for letter, s in zip(word, lengths):
        pose = drive(*pose, STEER[letter], s, rho)
    return pose


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def pose_error(a, b):
    """Largest of |dx| [m], |dy| [m] and the wrapped |dtheta| [rad]."""
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]), abs(wrap(a[2] - b[2])))


def brute_force_length(start, goal, rho, n=3601):
    """Shortest length [m] of any of the six words, by a dense sweep.

    The first arc length s1 runs over a grid of n values in [0, 2 pi rho].  The
    rest of each word is then forced: for CSC the last arc must turn the
    heading onto the goal's and the straight must join the two arc ends (a
    1-D root in s1); for CCC the middle circle must touch the goal's circle
    (again a 1-D root).  Sign changes on the grid are refined by brentq and
    each candidate is re-driven with `drive`; only those that reach the goal
    count.  Tangential roots (double roots) can be missed, so this is a lower
    bound on what the closed form may return, not an oracle of equality.
    """
    x0, y0, t0 = start
    xg, yg, tg = goal
    s1 = np.linspace(0.0, 2 * math.pi * rho, n)
    best = math.inf
    for word in WORDS:
        k1, k2, k3 = (STEER[c] for c in word)
        th1 = t0 + k1 * s1 / rho
        # End of the first arc, vectorised (same rotation as `drive`).
        cx0, cy0 = x0 - k1 * rho * math.sin(t0), y0 + k1 * rho * math.cos(t0)
        a = k1 * s1 / rho
        px = cx0 + np.cos(a) * (x0 - cx0) - np.sin(a) * (y0 - cy0)
        py = cy0 + np.sin(a) * (x0 - cx0) + np.cos(a) * (y0 - cy0)
        cgx, cgy = xg - k3 * rho * math.sin(tg), yg + k3 * rho * math.cos(tg)
        if k2 == 0:
            def f(s):
                # Lateral offset of the last arc's start from the straight's line.
                p1 = drive(x0, y0, t0, k1, s, rho)
                p2 = drive(xg, yg, tg, k3, -rho * (k3 * (tg - p1[2]) % (2 * math.pi)), rho)
                return math.cos(p1[2]) * (p2[1] - p1[1]) - math.sin(p1[2]) * (p2[0] - p1[0])

            b = -np.mod(k3 * (tg - th1), 2 * math.pi) * k3
            qx = cgx + np.cos(b) * (xg - cgx) - np.sin(b) * (yg - cgy)
            qy = cgy + np.sin(b) * (xg - cgx) + np.cos(b) * (yg - cgy)
            values = np.cos(th1) * (qy - py) - np.sin(th1) * (qx - px)
        else:
            def middle_centre(s):
                p = drive(x0, y0, t0, k1, s, rho)
                return p[0] - k2 * rho * math.sin(p[2]), p[1] + k2 * rho * math.cos(p[2])

            def f(s):
                # Gap between the middle circle and the goal's circle.
                mx, my = middle_centre(s)
                return math.hypot(mx - cgx, my - cgy) - 2 * rho

            mx = px - k2 * rho * np.sin(th1)
            my = py + k2 * rho * np.cos(th1)
            values = np.hypot(mx - cgx, my - cgy) - 2 * rho
        # Grid points on a root (e.g. s1 = 0 for a goal straight ahead) count too.
        roots = list(s1[np.abs(values) < 1e-12 * rho])
        for i in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0):
            lo, hi = s1[i], s1[i + 1]
            if f(lo) * f(hi) < 0:
                roots.append(brentq(f, lo, hi, xtol=1e-15, maxiter=200))
            else:   # rounding put a root on a grid point: try both ends
                roots += [lo, hi]
        for s in roots:
            p1 = drive(x0, y0, t0, k1, s, rho)
            if k2 == 0:
                s3 = rho * (k3 * (tg - p1[2]) % (2 * math.pi))
                p2 = drive(xg, yg, tg, k3, -s3, rho)
                s2 = math.cos(p1[2]) * (p2[0] - p1[0]) + math.sin(p1[2]) * (p2[1] - p1[1])
            else:
                mx, my = middle_centre(s)
                tx, ty = (mx + cgx) / 2, (my + cgy) / 2
                # Heading on the middle circle where it touches the goal's circle.
                th_t = math.atan2((tx - mx) / (k2 * rho), -(ty - my) / (k2 * rho))
                s2 = rho * (k2 * (th_t - p1[2]) % (2 * math.pi))
                s3 = rho * (k3 * (tg - th_t) % (2 * math.pi))
            if s2 < -1e-12:
                continue
            lengths = (s, max(s2, 0.0), s3)
            if pose_error(drive_word(start, word, lengths, rho), goal) < 1e-8:
                best = min(best, sum(lengths))
    return best


def numeric_min_length(start, goal, rho):
    """Shortest length [m] found by multi-start least squares on the kinematics."""
    dist = math.hypot(goal[0] - start[0], goal[1] - start[1]) / rho

    def residual(v, word):
        end = drive_word(start, word, v * rho, rho)
        return [(end[0] - goal[0]) / rho, (end[1] - goal[1]) / rho,
                2 * math.sin((end[2] - goal[2]) / 2)]

    arcs = (0.4, 2.2, 4.0, 5.8)
    best = math.inf
    for word in WORDS:
        if word[1] == "S":
            upper = (2 * math.pi, dist + 10.0, 2 * math.pi)
            starts = itertools.product(arcs, (0.0, dist + 1.0), arcs)
        else:
            upper = (2 * math.pi,) * 3
            starts = itertools.product(arcs, (1.0, 3.5, 5.8), arcs)
        for guess in starts:
            fit = least_squares(residual, np.minimum(guess, upper), args=(word,),
                                bounds=((0, 0, 0), upper), xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if np.max(np.abs(fit.fun)) < 1e-9:
                best = min(best, fit.x.sum() * rho)
    return best


def circumradii(points, min_side):
    """Circumradius [m] of each consecutive triple of (x, y) rows.

    inf for collinear triples and for triples with a side below `min_side`
    [m]: with a side of 1e-10 m the rounding of the coordinates alone moves
    the radius by parts per million, so those say nothing.
    """
    a, b, c = points[:-2], points[1:-1], points[2:]
    ab = np.hypot(*(b - a).T)
    bc = np.hypot(*(c - b).T)
    ca = np.hypot(*(a - c).T)
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        radius = ab * bc * ca / (2 * cross)
    usable = (cross > 1e-15) & (np.minimum(ab, bc) >= min_side)
    return np.where(usable, radius, np.inf)


# ---------------------------------------------------------------------------
# Strategies

coords = st.floats(-20.0, 20.0)
headings = st.floats(-7.0, 7.0)       # unwrapped on purpose
radii = st.floats(0.2, 3.0)
poses = st.tuples(coords, coords, headings)
#: Tiny signed offsets 10^-k, k in [3, 15]: around tolerances of the snapping.
near_zero = st.builds(lambda sign, k: sign * 10.0 ** -k, st.sampled_from([-1, 1]), st.floats(3.0, 15.0))


@st.composite
def problems(draw):
    """(start, goal, rho): far goals, near goals (CCC territory) and degenerate ones."""
    rho = draw(radii)
    start = draw(poses)
    x, y, th = start
    kind = draw(st.sampled_from(["far", "near", "near", "special", "boundary"]))
    if kind == "far":
        return start, draw(poses), rho
    if kind == "boundary":
        # A goal circle 0, 2 or 4 rho from a start circle, off by a hair: where
        # LSR/RSL and RLR/LRL appear or vanish and where circles coincide.
        side, goal_side = draw(st.sampled_from([-1, 1])), draw(st.sampled_from([-1, 1]))
        gap = draw(st.sampled_from([0.0, 2.0, 4.0])) + draw(near_zero)
        a, tg = draw(st.floats(-math.pi, math.pi)), draw(headings)
        cx = x - side * rho * math.sin(th) + abs(gap) * rho * math.cos(a)
        cy = y + side * rho * math.cos(th) + abs(gap) * rho * math.sin(a)
        return start, (cx + goal_side * rho * math.sin(tg), cy - goal_side * rho * math.cos(tg), tg), rho
    if kind == "near":
        dx, dy = draw(st.floats(-4.5, 4.5)), draw(st.floats(-4.5, 4.5))
        return start, (x + dx * rho, y + dy * rho, draw(headings)), rho
    c, s = math.cos(th), math.sin(th)
    d = draw(st.floats(0.0, 6.0)) * rho
    turn = draw(st.floats(0.0, 2 * math.pi)) * rho
    goal = draw(st.sampled_from([
        start,                                            # goal = start
        (x + d * c, y + d * s, th),                       # straight ahead
        (x - d * c, y - d * s, th),                       # directly behind
        (x - d * c, y - d * s, th + math.pi),             # behind, facing back
        drive(x, y, th, 1, turn, rho),                    # on the left circle
        drive(x, y, th, -1, turn, rho),                   # on the right circle
        (x, y, th + draw(st.floats(-math.pi, math.pi))),  # turn on the spot
    ]))
    return start, goal, rho


@st.composite
def point_problems(draw):
    """(start, point, rho), with points inside, on and outside the turning circles."""
    rho = draw(radii)
    start = draw(poses)
    x, y, th = start
    kind = draw(st.sampled_from(["far", "near", "near", "circle", "start", "boundary"]))
    if kind == "far":
        return start, (draw(coords), draw(coords)), rho
    if kind == "boundary":
        # A hair inside or outside a turning circle, or the 3 rho limit of CC.
        side = draw(st.sampled_from([-1, 1]))
        cx, cy = x - side * rho * math.sin(th), y + side * rho * math.cos(th)
        r = (draw(st.sampled_from([1.0, 3.0])) + draw(near_zero)) * rho
        a = draw(st.floats(-math.pi, math.pi))
        return start, (cx + r * math.cos(a), cy + r * math.sin(a)), rho
    if kind == "start":
        return start, (x, y), rho
    if kind == "circle":
        end = drive(x, y, th, draw(st.sampled_from([-1, 1])), draw(st.floats(0.0, 2 * math.pi)) * rho, rho)
        return start, end[:2], rho
    # Near: polar around a turning centre reaches inside the circles too.
    side = draw(st.sampled_from([-1, 1]))
    cx, cy = x - side * rho * math.sin(th), y + side * rho * math.cos(th)
    r = draw(st.floats(0.0, 3.5)) * rho
    a = draw(st.floats(-math.pi, math.pi))
    return start, (cx + r * math.cos(a), cy + r * math.sin(a)), rho


# ---------------------------------------------------------------------------
# Pose to pose


@SETTINGS
@given(problems())
def test_every_word_reaches_the_goal_exactly(problem):
    start, goal, rho = problem
    words = dubins_words(start, goal, rho)
    assert {"LSL", "RSR"} <= {p.word for p in words}
    for path in words:
        assert path.word in WORDS and len(path.lengths) == 3
        assert all(s >= 0.0 for s in path.lengths)
        assert pose_error(path.end, goal) < END_TOL
        # The reference kinematics agree with the closed-form end.
        assert pose_error(drive_word(start, path.word, path.lengths, rho), goal) < END_TOL


@SETTINGS
@given(problems(), st.floats(0.01, 0.5))
def test_shortest_path_samples(problem, spacing_in_rho):
    start, goal, rho = problem
    path = shortest_path(start, goal, rho)
    spacing = spacing_in_rho * rho
    samples = path.sample(spacing)
    # Per interval: a pose carries the curvature of what follows it, the last one what precedes it.
    poses, curvature = samples.poses, samples.curvature[:-1]
    assert poses.shape == (len(samples.curvature), 3) and samples.directions.tolist() == [1] * len(curvature)
    assert len(curvature) == 0 or samples.curvature[-1] == curvature[-1]
    # Endpoints: exact start, end bit for bit, goal up to rounding.
    assert tuple(poses[0]) == tuple(float(v) for v in start)
    assert tuple(poses[-1]) == path.end
    assert pose_error(poses[-1], goal) < END_TOL
    assert pose_error(path.end, goal) < END_TOL
    # Curvature from the steering: only 0 and +-1/rho, matching the word.
    assert set(np.unique(curvature)) <= {-1 / rho, 0.0, 1 / rho}
    assert set(path.steering) <= {-1, 0, 1}
    expected = [k / rho for k in path.steering]
    runs = [curvature[0]] if len(curvature) else []
    for value in curvature[1:]:
        if value != runs[-1]:
            runs.append(value)
    assert runs == expected
    # Each interval is the exact motion of its segment, at most `spacing` long.
    dtheta = np.diff(poses[:, 2])
    chord = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    arc = np.where(curvature == 0.0, chord, np.abs(dtheta) * rho)
    assert np.all(arc <= spacing * (1 + 1e-12))
    assert np.all(dtheta[curvature == 0.0] == 0.0)
    assert np.allclose(dtheta, curvature * arc, atol=1e-12)
    for i in range(len(curvature)):
        ref = drive(*poses[i], int(round(curvature[i] * rho)), arc[i], rho)
        assert pose_error(ref, poses[i + 1]) < 1e-9
    assert arc.sum() == pytest.approx(path.length, abs=1e-9)
    # Curvature from the samples alone: no triple bends tighter than rho.
    assert np.all(circumradii(poses[:, :2], 1e-4 * rho) >= rho * (1 - 1e-6))
    # Every junction between segments is a sample.
    junction = start
    for letter, s in zip(path.word, path.lengths):
        junction = drive(*junction, STEER[letter], s, rho)
        assert np.min(np.max(np.abs(poses - junction), axis=1)) < 1e-9


@SETTINGS
@given(problems())
def test_shortest_is_the_best_word_and_no_shorter_than_the_chord(problem):
    start, goal, rho = problem
    path = shortest_path(start, goal, rho)
    words = dubins_words(start, goal, rho)
    assert path.length == pytest.approx(min(p.length for p in words), abs=1e-12)
    assert shortest_length(start, goal, rho) == pytest.approx(path.length, abs=1e-12)
    # Snapping of float noise may stop a hair short of the goal.
    assert path.length >= math.hypot(goal[0] - start[0], goal[1] - start[1]) - END_TOL
    # Simplified: no zero-length segment, no two equal letters in a row.
    assert all(s > 0.0 for s in path.lengths)
    assert all(a != b for a, b in zip(path.word, path.word[1:]))
    assert len(path.word) <= 3


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_brute_force_sweep_finds_nothing_shorter(problem):
    start, goal, rho = problem
    # The sweep accepts ends within 1e-9 of the goal, so a goal that close to the start is the start
    # to it (length ~0), where the exact solver owes a loop (hypothesis draws such goals from the
    # constants in the code, e.g. dx = dy = 1e-12).
    turn = math.remainder(goal[2] - start[2], 2 * math.pi)
    assume(math.hypot(goal[0] - start[0], goal[1] - start[1]) > 1e-8 * rho or abs(turn) > 1e-8)
    found = brute_force_length(start, goal, rho)
    assert math.isfinite(found), "the sweep found no path at all: the reference is broken"
    assert shortest_path(start, goal, rho).length <= found + LENGTH_TOL


def test_brute_force_sweep_agrees_on_random_cases():
    # The sweep is a lower bound only in principle; on generic cases it must
    # find the optimum too, or it could not catch a too-long answer.
    rng = np.random.default_rng(7)
    words = set()
    for _ in range(60):
        rho = rng.uniform(0.3, 2.0)
        start = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-4, 4))
        goal = (start[0] + rng.uniform(-4, 4) * rho, start[1] + rng.uniform(-4, 4) * rho,
                rng.uniform(-4, 4))
        path = shortest_path(start, goal, rho)
        words.add(path.word)
        assert brute_force_length(start, goal, rho) == pytest.approx(path.length, abs=LENGTH_TOL)
    assert {"RLR", "LRL"} & words, "no CCC case drawn: the sample does not cover CCC"


def boundary_goals(seed):
    """Goals whose circles are 0, 2 or 4 rho from a start circle, off by 10^-k."""
    rng = np.random.default_rng(seed)
    for side, goal_side, gap, sign, k in itertools.product(
            (-1, 1), (-1, 1), (0.0, 2.0, 4.0), (-1, 1), (3, 5, 7, 9, 11, 13, 15)):
        rho = rng.uniform(0.2, 3.0)
        x, y, th = rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-7, 7)
        a, tg = rng.uniform(-math.pi, math.pi), rng.uniform(-7, 7)
        d = abs(gap + sign * 10.0 ** -k) * rho
        cx = x - side * rho * math.sin(th) + d * math.cos(a)
        cy = y + side * rho * math.cos(th) + d * math.sin(a)
        yield (x, y, th), (cx + goal_side * rho * math.sin(tg), cy - goal_side * rho * math.cos(tg), tg), rho


def test_near_tangent_circles_every_word_exact_and_none_beaten():
    # Feasibility of LSR/RSL (gap 2) and RLR/LRL (gap 4) and coincident circles
    # (gap 0) flip here: a word admitted past its limit would miss the goal.
    for start, goal, rho in boundary_goals(5):
        for path in dubins_words(start, goal, rho):
            assert pose_error(path.end, goal) < END_TOL, (path, goal)
        best = shortest_path(start, goal, rho)
        assert pose_error(best.end, goal) < END_TOL
        assert best.length <= brute_force_length(start, goal, rho, n=721) + LENGTH_TOL


def test_points_near_the_circles_are_reached_and_optimal():
    rng = np.random.default_rng(9)
    headings_grid = np.linspace(-math.pi, math.pi, 720, endpoint=False)
    for side, radius, sign, k in itertools.product((-1, 1), (1.0, 3.0), (-1, 1), (3, 5, 7, 9, 11, 13, 15)):
        rho = rng.uniform(0.2, 3.0)
        x, y, th = rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-7, 7)
        a = rng.uniform(-math.pi, math.pi)
        r = (radius + sign * 10.0 ** -k) * rho
        point = (x - side * rho * math.sin(th) + r * math.cos(a), y + side * rho * math.cos(th) + r * math.sin(a))
        path = shortest_path_to_point((x, y, th), point, rho)
        assert np.hypot(*(np.array(path.end[:2]) - point)) < END_TOL, (path, point)
        best = min(shortest_path((x, y, th), (point[0], point[1], h), rho).length for h in headings_grid)
        assert path.length <= best + 1e-9


@pytest.mark.parametrize("start, goal, rho", [
    ((0.0, 0.0, 0.0), (0.5, 0.3, 2.5), 1.0),           # close, sharp turn: CCC
    ((1.0, -2.0, 0.4), (0.2, -1.5, -2.0), 0.6),        # close: CCC
    ((0.0, 0.0, 0.0), (-3.0, 0.0, 0.0), 1.0),           # directly behind
    ((0.0, 0.0, 0.0), (-1.0, 0.0, math.pi), 1.0),       # behind, facing back: CCC
    ((2.0, 3.0, -1.0), (9.0, -4.0, 2.0), 1.5),          # far: CSC
])
def test_least_squares_finds_nothing_shorter(start, goal, rho):
    found = numeric_min_length(start, goal, rho)
    length = shortest_path(start, goal, rho).length
    assert length <= found + LENGTH_TOL
    assert found == pytest.approx(length, abs=LENGTH_TOL)


@pytest.mark.parametrize("rho", [0.5716, 2.0])
def test_fixed_cases(rho):
    start = (0.0, 0.0, 0.0)
    # goal = start: the empty path.
    path = shortest_path(start, start, rho)
    assert (path.word, path.lengths, path.length) == ("", (), 0.0)
    samples = path.sample(0.1)
    assert samples.poses.shape == (1, 3) and samples.curvature.shape == (1,) and samples.directions.shape == (0,)
    # Straight ahead.
    path = shortest_path(start, (5.0, 0.0, 0.0), rho)
    assert path.word == "S" and path.length == pytest.approx(5.0, abs=1e-12)
    # Quarter and half turns on the circles.
    for goal, word, length in [((rho, rho, math.pi / 2), "L", math.pi / 2 * rho),
                               ((rho, -rho, -math.pi / 2), "R", math.pi / 2 * rho),
                               ((0.0, 2 * rho, math.pi), "L", math.pi * rho)]:
        path = shortest_path(start, goal, rho)
        assert path.word == word and path.length == pytest.approx(length, abs=1e-12)
    # Directly behind, same heading, far: half turn, straight back, half turn.
    path = shortest_path(start, (-6 * rho, 0.0, 0.0), rho)
    assert path.word in ("LSL", "RSR")
    assert path.length == pytest.approx(6 * rho + 2 * math.pi * rho, abs=1e-12)
    # A turn on the spot by +pi/2: mirror images must have equal length.
    left = shortest_path(start, (0.0, 0.0, math.pi / 2), rho)
    right = shortest_path(start, (0.0, 0.0, -math.pi / 2), rho)
    assert left.length == pytest.approx(right.length, abs=1e-12)
    assert pose_error(left.end, (0.0, 0.0, math.pi / 2)) < END_TOL


def test_float_noise_does_not_add_loops():
    # Goals computed through trigonometry carry rounding; the answer must stay
    # the obvious one, not a full extra turn.
    rng = np.random.default_rng(3)
    for _ in range(300):
        rho = rng.uniform(0.2, 3.0)
        start = (rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(-7, 7))
        d = rng.uniform(0.0, 30.0)
        ahead = drive(*start, 0, d, rho)
        path = shortest_path(start, ahead, rho)
        assert path.length == pytest.approx(d, abs=1e-9)
        assert path.word in ("S", "")
        steer = int(rng.choice([-1, 1]))
        s = rng.uniform(0.0, math.pi / 2) * rho
        arc = drive(*start, steer, s, rho)
        path = shortest_path(start, arc, rho)
        assert path.length == pytest.approx(s, abs=1e-9)
        assert pose_error(path.end, arc) < 1e-9


# ---------------------------------------------------------------------------
# Pose to point


@SETTINGS
@given(point_problems())
def test_point_paths_reach_the_point_and_are_cs_or_cc(problem):
    start, point, rho = problem
    path = shortest_path_to_point(start, point, rho)
    assert path.word in ("LS", "RS", "LR", "RL", "L", "R", "S", "")
    assert all(s > 0.0 for s in path.lengths)
    end = path.end
    assert abs(end[0] - point[0]) < END_TOL and abs(end[1] - point[1]) < END_TOL
    poses = path.sample(0.1 * rho).poses
    assert np.max(np.abs(poses[-1, :2] - point)) < END_TOL
    assert np.all(circumradii(poses[:, :2], 1e-4 * rho) >= rho * (1 - 1e-6))
    assert path.length >= math.hypot(point[0] - start[0], point[1] - start[1]) - END_TOL
    assert shortest_length_to_point(start, point, rho) == pytest.approx(path.length, abs=1e-12)
    # The pose-to-pose solver, told the heading this path arrives with, finds
    # a path exactly as long: neither can beat the other.
    to_pose = shortest_path(start, (point[0], point[1], end[2]), rho)
    assert to_pose.length == pytest.approx(path.length, abs=1e-9)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point_problems())
def test_point_path_beats_every_one_of_720_final_headings(problem):
    start, point, rho = problem
    relaxed = shortest_path_to_point(start, point, rho).length
    best = min(shortest_path(start, (point[0], point[1], h), rho).length
               for h in np.linspace(-math.pi, math.pi, 720, endpoint=False))
    assert relaxed <= best + 1e-9


def test_point_path_is_close_to_the_heading_grid_on_random_cases():
    # Away from the start the best of 720 headings is within a grid step of the
    # relaxed optimum, so a relaxed answer that is too long shows up here.
    rng = np.random.default_rng(11)
    for _ in range(80):
        rho = rng.uniform(0.3, 2.0)
        start = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-4, 4))
        point = (start[0] + rng.uniform(-4, 4) * rho, start[1] + rng.uniform(-4, 4) * rho)
        relaxed = shortest_path_to_point(start, point, rho).length
        best = min(shortest_path(start, (point[0], point[1], h), rho).length
                   for h in np.linspace(-math.pi, math.pi, 720, endpoint=False))
        assert relaxed <= best + 1e-9
        assert best - relaxed < 0.05 * rho


@pytest.mark.parametrize("rho", [0.5716, 2.0])
def test_point_fixed_cases(rho):
    start = (1.0, -2.0, 0.7)
    c, s = math.cos(0.7), math.sin(0.7)

    def world(u, v):   # start frame [rho] -> world [m]
        return (1.0 + rho * (c * u - s * v), -2.0 + rho * (s * u + c * v))

    # The start itself: empty path.
    path = shortest_path_to_point(start, start[:2], rho)
    assert path.word == "" and path.length == 0.0
    # Straight ahead.
    path = shortest_path_to_point(start, world(3.0, 0.0), rho)
    assert path.word == "S" and path.length == pytest.approx(3.0 * rho, abs=1e-9)
    # On the turning circles: a pure arc.
    for point, word, length in [(world(1.0, 1.0), "L", math.pi / 2),
                                (world(1.0, -1.0), "R", math.pi / 2),
                                (world(0.0, 2.0), "L", math.pi)]:
        path = shortest_path_to_point(start, point, rho)
        assert path.word == word and path.length == pytest.approx(length * rho, abs=1e-9)
    # Inside the left circle: no LS exists; the answer is two turns.
    point = world(0.2, 0.5)
    path = shortest_path_to_point(start, point, rho)
    assert path.word == "RL"
    assert np.hypot(*(np.array(path.end[:2]) - point)) < END_TOL
    # Mirror: inside the right circle.
    path = shortest_path_to_point(start, world(0.2, -0.5), rho)
    assert path.word == "LR"
    # Directly behind: left and right are mirror images, of equal length.
    path = shortest_path_to_point(start, world(-3.0, 0.0), rho)
    assert path.word in ("LS", "RS")
    # Tangent from (-3, 0) to the circle about (0, 1): 3 long; the arc turns
    # past the half turn by twice the angle atan(1/3) the tangent makes.
    assert path.length == pytest.approx((3.0 + math.pi + 2 * math.atan(1 / 3)) * rho, abs=1e-9)


# ---------------------------------------------------------------------------
# DubinsPath itself and bad input


def test_path_properties_and_simplified():
    path = DubinsPath((0.0, 0.0, 0.0), "LSL", (0.0, 2.0, 0.0), 1.0)
    assert path.length == 2.0 and path.steering == (1, 0, 1)
    assert path.end == (2.0, 0.0, 0.0)
    simple = path.simplified()
    assert (simple.word, simple.lengths) == ("S", (2.0,))
    merged = DubinsPath((0.0, 0.0, 0.0), "LSL", (1.0, 0.0, 0.5), 2.0).simplified()
    assert (merged.word, merged.lengths) == ("L", (1.5,))
    assert DubinsPath((0.0, 0.0, 0.0), "RLR", (1.0, 1.0, 1.0), 1.0).steering == (-1, 1, -1)
    # Any sequences in, float tuples stored: equal paths compare equal.
    loose = DubinsPath([0, 0, 0], "LS", [1, 2], 1)
    assert loose == DubinsPath((0.0, 0.0, 0.0), "LS", (1.0, 2.0), 1.0)
    assert isinstance(loose.start, tuple) and isinstance(loose.lengths, tuple)
    # Frozen.
    with pytest.raises(AttributeError):
        loose.rho = 2.0


BAD_POSES = [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (0.0, 0.0, -math.inf), (0.0, 0.0),
             (0.0, 0.0, 0.0, 0.0), "abc", "123", None, (0.0, "1", 0.0)]


@pytest.mark.parametrize("bad", BAD_POSES)
def test_bad_poses_raise(bad):
    good = (1.0, 2.0, 0.3)
    for call in (lambda: shortest_path(bad, good, 1.0), lambda: shortest_path(good, bad, 1.0),
                 lambda: dubins_words(bad, good, 1.0), lambda: shortest_length(good, bad, 1.0),
                 lambda: shortest_path_to_point(bad, (1.0, 1.0), 1.0)):
        with pytest.raises(InvalidInput, match="start|goal"):
            call()


@pytest.mark.parametrize("bad", [(math.nan, 1.0), (1.0, math.inf), (1.0,), (1.0, 2.0, 3.0), None, "12"])
def test_bad_points_raise(bad):
    with pytest.raises(InvalidInput, match="point"):
        shortest_path_to_point((0.0, 0.0, 0.0), bad, 1.0)
    with pytest.raises(InvalidInput, match="point"):
        shortest_length_to_point((0.0, 0.0, 0.0), bad, 1.0)


@pytest.mark.parametrize("rho", [0.0, -1.0, math.nan, math.inf, "1", None])
def test_bad_radius_raises(rho):
    for call in (lambda: shortest_path((0, 0, 0), (1, 1, 0), rho),
                 lambda: dubins_words((0, 0, 0), (1, 1, 0), rho),
                 lambda: shortest_path_to_point((0, 0, 0), (1, 1), rho),
                 lambda: DubinsPath((0.0, 0.0, 0.0), "S", (1.0,), rho)):
        with pytest.raises(InvalidInput, match="rho"):
            call()


@pytest.mark.parametrize("spacing", [0.0, -0.1, math.nan, math.inf, "0.1", None])
def test_bad_spacing_raises(spacing):
    path = shortest_path((0, 0, 0), (3, 1, 1), 1.0)
    with pytest.raises(InvalidInput, match="spacing"):
        path.sample(spacing)
    with pytest.raises(InvalidInput, match="step"):
        path.positions(spacing)


@pytest.mark.parametrize("word, lengths", [("LXL", (1.0, 1.0, 1.0)), ("LS", (1.0,)),
                                           ("L", (-1.0,)), ("S", (math.nan,)), ("S", ("x",)),
                                           ("S", None), (None, ())])
def test_bad_paths_raise(word, lengths):
    with pytest.raises(InvalidInput):
        DubinsPath((0.0, 0.0, 0.0), word, lengths, 1.0)


def test_a_goal_within_the_tolerances_of_the_start_is_the_empty_path():
    # Found by hypothesis: 2e-13 m to the side and 1e-12 rad off once gave a full loop (1.37 m).
    path = shortest_path((0.0, 0.0, 0.0), (0.0, 2.1875e-13, 1e-12), 0.21875)
    assert path.word == "" and path.length == 0.0
    assert shortest_path((1.0, 2.0, 0.5), (1.0, 2.0, 0.5 + 2 * math.pi), 1.0).length == 0.0
    # Beyond them, a real turn on the spot still needs its loop.
    assert shortest_path((0.0, 0.0, 0.0), (0.0, 0.0, 1e-3), 1.0).length > 6.0
