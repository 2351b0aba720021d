"""Exact Reeds-Shepp steering (terrain_planner.steering.reeds_shepp).

References: OMPL's ``ReedsSheppStateSpace`` distances for 2000 pose pairs,
precomputed by bench/rs_vs_ompl.py into test/data/reeds_shepp_ompl.json (OMPL
itself is not needed here); the Dubins module (forward-only and reverse-only
paths are Reeds-Shepp paths too); for the pose-to-point problem a brute-force
minimisation of the pose-to-pose length over the final heading; and the
kinematics, checked with a model of its own (rotation about the arc centre).
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from terrain_planner.errors import InvalidInput
from terrain_planner.steering import STEERING, advance
from terrain_planner.steering.dubins import shortest_length, shortest_length_to_point, shortest_path
from terrain_planner.steering.reeds_shepp import FAMILY_WORDS, RSPath
from terrain_planner.steering.reeds_shepp import candidates as rs_words
from terrain_planner.steering.reeds_shepp import shortest_length as rs_shortest_length
from terrain_planner.steering.reeds_shepp import shortest_length_to_point as rs_shortest_length_to_point
from terrain_planner.steering.reeds_shepp import shortest_path as rs_shortest_path
from terrain_planner.steering.reeds_shepp import shortest_path_to_point as rs_shortest_path_to_point

END_TOL = 1e-9        # [m] and [rad]
OMPL_DATA = Path(__file__).parent / "data" / "reeds_shepp_ompl.json"
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def wrap(a):
    """a wrapped to [-pi, pi] [rad]; exact for |a| <= pi (IEEE remainder), unlike (a + pi) % 2pi - pi."""
    return math.remainder(a, 2 * math.pi)


def pose_error(a, b):
    """Largest of |dx| [m], |dy| [m] and the wrapped |dtheta| [rad]."""
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]), abs(wrap(a[2] - b[2])))


def integrate(path):
    """End pose of a path, segment by segment with the steering package's closed-form step."""
    pose = path.start
    for letter, length in zip(path.word, path.lengths):
        pose = advance(*pose, STEERING[letter], length, path.rho)
    return pose


def drive(x, y, th, steer, s, rho):
    """Pose after signed arc length s [m] of one steering: an independent model."""
    if steer == 0:
        return x + s * math.cos(th), y + s * math.sin(th), th
    cx, cy = x - steer * rho * math.sin(th), y + steer * rho * math.cos(th)
    a = steer * s / rho
    ca, sa = math.cos(a), math.sin(a)
    rx, ry = x - cx, y - cy
    return cx + ca * rx - sa * ry, cy + sa * rx + ca * ry, th + a


def flipped(pose):
    return (pose[0], pose[1], pose[2] + math.pi)


# ---------------------------------------------------------------------------
# Strategies

coords = st.floats(-20.0, 20.0)
headings = st.floats(-7.0, 7.0)       # unwrapped on purpose
radii = st.floats(0.2, 3.0)
poses = st.tuples(coords, coords, headings)
near_zero = st.builds(lambda sign, k: sign * 10.0 ** -k, st.sampled_from([-1, 1]), st.floats(3.0, 15.0))


@st.composite
def problems(draw):
    """(start, goal, rho): far goals, near goals (the cusped words) and degenerate ones."""
    rho = draw(radii)
    start = draw(poses)
    x, y, th = start
    kind = draw(st.sampled_from(["far", "near", "near", "special", "tiny"]))
    if kind == "far":
        return start, draw(poses), rho
    if kind == "near":
        dx, dy = draw(st.floats(-4.5, 4.5)), draw(st.floats(-4.5, 4.5))
        return start, (x + dx * rho, y + dy * rho, draw(headings)), rho
    if kind == "tiny":
        # A hair off the start in position and/or heading.
        return start, (x + draw(near_zero) * rho * draw(st.sampled_from([0, 1])),
                       y + draw(near_zero) * rho * draw(st.sampled_from([0, 1])),
                       th + draw(near_zero) * draw(st.sampled_from([0, 1]))), rho
    c, s = math.cos(th), math.sin(th)
    d = draw(st.floats(0.0, 6.0)) * rho
    turn = draw(st.floats(-2 * math.pi, 2 * math.pi)) * rho
    goal = draw(st.sampled_from([
        start,
        (x + d * c, y + d * s, th),                       # straight ahead
        (x - d * c, y - d * s, th),                       # straight behind
        (x - d * c, y - d * s, th + math.pi),             # behind, facing back
        (x - d * s, y + d * c, th),                       # beside, parallel (parking)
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
    kind = draw(st.sampled_from(["far", "near", "near", "circle", "axis", "boundary"]))
    if kind == "far":
        return start, (draw(coords), draw(coords)), rho
    side = draw(st.sampled_from([-1, 1]))
    cx, cy = x - side * rho * math.sin(th), y + side * rho * math.cos(th)
    if kind == "axis":
        d = draw(st.floats(-6.0, 6.0)) * rho
        return start, (x + d * math.cos(th), y + d * math.sin(th)), rho
    if kind == "circle":
        end = drive(x, y, th, side, draw(st.floats(-math.pi, math.pi)) * rho, rho)
        return start, end[:2], rho
    if kind == "boundary":
        # A hair off a turning circle or off the circles 1 and 3 rho about a turning centre.
        r = (draw(st.sampled_from([1.0, 3.0])) + draw(near_zero)) * rho
    else:
        r = draw(st.floats(0.0, 4.0)) * rho
    a = draw(st.floats(-math.pi, math.pi))
    return start, (cx + r * math.cos(a), cy + r * math.sin(a)), rho


# ---------------------------------------------------------------------------
# Pose to pose


@SETTINGS
@given(problems())
def test_every_word_reaches_the_goal_exactly(problem):
    start, goal, rho = problem
    words = rs_words(start, goal, rho)
    assert words, "CSC always exists"
    lengths = [p.length for p in words]
    assert lengths == sorted(lengths)
    for path in words:
        assert path.word in FAMILY_WORDS and len(path.lengths) == len(path.word)
        assert pose_error(integrate(path), goal) <= END_TOL
        assert pose_error(path.end, goal) <= END_TOL
        # The independent kinematics agree.
        pose = start
        for letter, length in zip(path.word, path.lengths):
            pose = drive(*pose, STEERING[letter], length, rho)
        assert pose_error(pose, goal) <= END_TOL
    best = rs_shortest_path(start, goal, rho)
    assert pose_error(integrate(best), goal) <= END_TOL
    assert best.length == pytest.approx(rs_shortest_length(start, goal, rho), abs=1e-12 * (1 + rho))
    if best.word:
        assert best.length == pytest.approx(lengths[0], abs=1e-12 * (1 + rho))
    # Simplified: no zero segments, no equal neighbours driven the same way.
    assert all(v != 0.0 for v in best.lengths)
    for (a, la), (b, lb) in zip(zip(best.word, best.lengths), zip(best.word[1:], best.lengths[1:])):
        assert a != b or (la > 0) != (lb > 0)


@SETTINGS
@given(problems())
def test_no_longer_than_forward_or_reverse_dubins_and_no_shorter_than_the_bounds(problem):
    start, goal, rho = problem
    length = rs_shortest_length(start, goal, rho)
    slack = 1e-9 * (1 + rho)
    # The Dubins paths are compared at their own ends: the Dubins module snaps goals within
    # ~1e-12 rho of a degenerate case (e.g. onto a turning circle), and reaching the exact goal
    # can cost a manoeuvre of ~sqrt(1e-12) rho more.
    forward = shortest_path(start, goal, rho)
    assert pose_error(forward.end, goal) <= END_TOL
    assert rs_shortest_length(start, forward.end, rho) <= forward.length + slack
    # Reverse only: the forward problem between the flipped poses, driven backwards.
    reverse = shortest_path(flipped(start), flipped(goal), rho)
    assert rs_shortest_length(start, flipped(reverse.end), rho) <= reverse.length + slack
    chord = math.hypot(goal[0] - start[0], goal[1] - start[1])
    assert length >= chord - slack
    assert length >= rho * abs(wrap(goal[2] - start[2])) - slack


@SETTINGS
@given(problems())
def test_symmetric_and_invariant(problem):
    start, goal, rho = problem
    length = rs_shortest_length(start, goal, rho)
    # The distance is only 1/2-Hoelder near degenerate goals (a lateral offset e costs about
    # sqrt(8 e rho)), so the ~1e-15 m rounding of a change of frame may show as ~1e-7 m.
    slack = 1e-6 * (1 + rho)
    # Any path driven backwards from its end is a path back.
    assert rs_shortest_length(goal, start, rho) == pytest.approx(length, abs=slack)
    # Rigid motions and a change of scale.
    a, tx, ty = 0.7, 3.0, -2.0
    c, s = math.cos(a), math.sin(a)

    def move(p):
        return (c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty, p[2] + a)

    # The snap of goals within 1e-9 m (and rad) of the start to the empty path is not
    # invariant under moves and scaling: keep clear of it.
    near = math.hypot(goal[0] - start[0], goal[1] - start[1]) < 3e-9 and abs(wrap(goal[2] - start[2])) < 3e-9
    if not near:
        assert rs_shortest_length(move(start), move(goal), rho) == pytest.approx(length, abs=slack)
        scaled = rs_shortest_length(tuple(2 * v for v in start[:2]) + (start[2],),
                                    tuple(2 * v for v in goal[:2]) + (goal[2],), 2 * rho)
        assert scaled == pytest.approx(2 * length, abs=2 * slack)


def test_agrees_with_ompl():
    data = json.loads(OMPL_DATA.read_text())
    rho = data["rho"]
    rows = data["rows"]
    assert len(rows) == 2000
    diffs = [abs(rs_shortest_length(r[0:3], r[3:6], rho) - r[6]) for r in rows]
    # OMPL's distance is rho times the same closed forms; observed worst 7e-15 m.
    assert max(diffs) < 1e-9, max(diffs)


def test_ompl_cases_paths_reach_their_goals():
    data = json.loads(OMPL_DATA.read_text())
    rho = data["rho"]
    for r in data["rows"][::10]:
        path = rs_shortest_path(r[0:3], r[3:6], rho)
        assert pose_error(integrate(path), r[3:6]) <= END_TOL
        assert path.length == pytest.approx(r[6], abs=1e-9)


@pytest.mark.parametrize("rho", [0.572, 2.0])
def test_fixed_cases(rho):
    # Straight back 1 m: one reverse straight, no cusp.
    back = rs_shortest_path((0, 0, 0), (-1, 0, 0), rho)
    assert (back.word, back.lengths) == ("S", (-1.0,))
    assert back.directions == (-1,) and back.cusps == 0
    assert back.reverse_length == 1.0 and back.length == 1.0
    ahead = rs_shortest_path((1, 2, 0.5), (1 + 3 * math.cos(0.5), 2 + 3 * math.sin(0.5), 0.5), rho)
    assert ahead.word == "S" and ahead.lengths[0] == pytest.approx(3.0) and ahead.cusps == 0
    # Straight behind at any distance: the distance, in reverse; beside Dubins' loop.
    for d in (0.1, 1.0, 7.0):
        path = rs_shortest_path((0, 0, 1.0), (-d * math.cos(1.0), -d * math.sin(1.0), 1.0), rho)
        assert path.word == "S" and path.lengths[0] == pytest.approx(-d)
        assert shortest_length((0, 0, 1.0), (-d * math.cos(1.0), -d * math.sin(1.0), 1.0), rho) > d
    # Turning around on the spot: a three-point turn, L+ R- L+ of pi/3 each (Reeds & Shepp).
    turn = rs_shortest_path((0, 0, 0), (0, 0, math.pi), rho)
    assert turn.cusps == 2 and len(turn.word) == 3
    assert turn.directions == (1, -1, 1) or turn.directions == (-1, 1, -1)
    assert turn.length == pytest.approx(math.pi * rho)
    assert all(abs(v) == pytest.approx(math.pi / 3 * rho) for v in turn.lengths)
    assert turn.reverse_length == pytest.approx(math.pi / 3 * rho) or \
        turn.reverse_length == pytest.approx(2 * math.pi / 3 * rho)
    # A quarter circle ahead-left: one forward arc.
    arc = rs_shortest_path((0, 0, 0), (rho, rho, math.pi / 2), rho)
    assert arc.word == "L" and arc.lengths[0] == pytest.approx(math.pi / 2 * rho)
    # The same quarter circle driven back: one reverse arc.
    arc = rs_shortest_path((rho, rho, math.pi / 2), (0, 0, 0), rho)
    assert arc.word == "L" and arc.lengths[0] == pytest.approx(-math.pi / 2 * rho)
    assert arc.directions == (-1,) and arc.reverse_length == pytest.approx(math.pi / 2 * rho)
    # Parallel parking 0.5 rho to the left: cusped, shorter than forward Dubins.
    park = rs_shortest_path((0, 0, 0), (0, 0.5 * rho, 0), rho)
    assert park.cusps >= 1
    assert park.length < shortest_length((0, 0, 0), (0, 0.5 * rho, 0), rho)


def test_a_hair_off_a_turning_circle_costs_a_manoeuvre():
    # 5e-13 m off the end of a 1e-6 rad right arc: Dubins snaps to the arc, Reeds-Shepp
    # reaches the goal exactly, which takes a cusped CCC of ~1.5e-6 m (lateral offsets cost
    # about the square root of their size).
    goal = (1e-6, 0.0, -1e-6)
    path = rs_shortest_path((0, 0, 0), goal, 1.0)
    assert pose_error(integrate(path), goal) < 1e-15
    assert path.cusps >= 1 and path.length == pytest.approx(1.5e-6, rel=1e-3)
    assert shortest_length((0, 0, 0), goal, 1.0) == pytest.approx(1e-6)
    assert rs_shortest_length((0, 0, 0), (0, 1e-6, 0), 1.0) == pytest.approx(math.sqrt(8e-6), rel=1e-3)


def test_a_goal_within_the_tolerances_of_the_start_is_the_empty_path():
    for goal in [(1.0, 2.0, 0.3), (1.0 + 5e-10, 2.0 - 5e-10, 0.3 + 5e-10), (1.0, 2.0, 0.3 + 2 * math.pi),
                 (1.0, 2.0, 0.3 - 4 * math.pi - 1e-10)]:
        path = rs_shortest_path((1.0, 2.0, 0.3), goal, 0.8)
        assert (path.word, path.lengths) == ("", ())
        assert rs_shortest_length((1.0, 2.0, 0.3), goal, 0.8) == 0.0
        assert path.sample(0.1).poses.shape == (1, 3)
        assert path.cusps == 0 and path.directions == () and path.length == 0.0
    # Just beyond: a tiny path, not a loop.
    for goal in [(1.0 + 1e-7, 2.0, 0.3), (1.0, 2.0 + 1e-7, 0.3), (1.0, 2.0, 0.3 + 1e-7)]:
        path = rs_shortest_path((1.0, 2.0, 0.3), goal, 0.8)
        assert path.word and path.length < 1e-3
        assert pose_error(integrate(path), goal) <= END_TOL


# ---------------------------------------------------------------------------
# The path object and sampling


def test_directions_cusps_and_lengths_of_hand_made_paths():
    path = RSPath((0, 0, 0), "LSRL", (1.0, 0.0, -2.0, 0.5), 1.0)
    assert path.directions == (1, 1, -1, 1)
    assert path.cusps == 2
    assert path.length == 3.5 and path.reverse_length == 2.0
    assert path.steering == (1, 0, -1, 1)
    # Leading zeros take the next direction; a zero between cusps the previous one.
    path = RSPath((0, 0, 0), "SLSR", (0.0, -1.0, 0.0, 2.0), 1.0)
    assert path.directions == (-1, -1, -1, 1) and path.cusps == 1
    assert RSPath((0, 0, 0), "SS", (0.0, 0.0), 1.0).directions == (1, 1)
    # simplified: zero segments dropped, same letter and direction merged, cusps kept.
    path = RSPath((0, 0, 0), "LLSSLL", (1.0, 0.5, 0.0, 0.0, -1.0, -0.25), 1.0).simplified()
    assert (path.word, path.lengths) == ("LL", (1.5, -1.25))
    assert path.cusps == 1
    assert RSPath((0, 0, 0), "SLS", (2.0, 0.0, 1.0), 1.0).simplified().lengths == (3.0,)


@SETTINGS
@given(problems(), st.floats(0.01, 0.5))
def test_samples(problem, spacing_in_rho):
    start, goal, rho = problem
    path = rs_shortest_path(start, goal, rho)
    spacing = spacing_in_rho * rho
    samples = path.sample(spacing)
    # Per interval: a pose carries the curvature of what follows it, the last one what precedes it.
    poses, kappa, directions = samples.poses, samples.curvature[:-1], samples.directions
    assert poses.shape == (len(kappa) + 1, 3) and directions.shape == kappa.shape
    assert len(kappa) == 0 or samples.curvature[-1] == kappa[-1]
    assert tuple(poses[0]) == tuple(float(v) for v in start)
    assert tuple(poses[-1]) == path.end
    assert pose_error(poses[-1], goal) <= END_TOL
    # Every segment boundary is a sample (bit for bit, from the same closed-form step).
    rows = {tuple(p) for p in poses}
    pose = path.start
    for letter, length in zip(path.word, path.lengths):
        pose = advance(*pose, STEERING[letter], length, rho)
        assert pose in rows
    # Directions and curvature per interval, run by run, match the segments.
    def runs(values):
        out = []
        for v in values:
            if not out or v != out[-1][0]:
                out.append([v, 0])
            out[-1][1] += 1
        return out

    expected = [(d, k / rho) for d, k in zip(path.directions, path.steering)]
    pairs = list(zip(directions.tolist(), kappa.tolist()))
    assert [p for p, _ in runs(pairs)] == [e for e, _ in runs(expected)]
    assert sum(1 for a, b in zip(directions[:-1], directions[1:]) if a != b) == path.cusps
    # Each interval: at most `spacing` of arc, moving along (+1) or against (-1) the heading,
    # turning by kappa times the signed arc length, and consistent with the independent model.
    d = np.diff(poses, axis=0)
    chord = np.hypot(d[:, 0], d[:, 1])
    arc = np.where(kappa == 0.0, chord, np.abs(d[:, 2]) * rho)
    assert np.all(arc <= spacing * (1 + 1e-9) + 1e-12)
    assert np.allclose(d[:, 2], kappa * directions * arc, atol=1e-9)
    mid = poses[:-1, 2] + d[:, 2] / 2
    along = d[:, 0] * np.cos(mid) + d[:, 1] * np.sin(mid)
    assert np.all(along * directions >= -1e-12)
    assert np.allclose(np.abs(along), chord, atol=1e-9)
    for i in range(0, len(kappa), max(1, len(kappa) // 20)):
        k = int(round(kappa[i] * rho))
        ref = drive(*poses[i], k, directions[i] * arc[i], rho)
        assert pose_error(ref, poses[i + 1]) < 1e-9
        assert abs(ref[2] - poses[i + 1][2]) < 1e-9      # continuous headings, not wrapped


def test_three_point_turn_samples():
    turn = rs_shortest_path((2.0, -1.0, 0.4), (2.0, -1.0, 0.4 + math.pi), 1.0)
    samples = turn.sample(0.1)
    poses, directions = samples.poses, samples.directions
    assert list(np.unique(directions)) == [-1, 1]
    changes = np.flatnonzero(directions[1:] != directions[:-1]) + 1
    assert len(changes) == 2
    # The cusps are samples: the car stops there and the heading is continuous through them.
    ends = []
    pose = turn.start
    for letter, length in zip(turn.word, turn.lengths):
        pose = advance(*pose, STEERING[letter], length, 1.0)
        ends.append(pose)
    assert [tuple(poses[i]) for i in changes] == ends[:2]
    assert np.max(np.abs(np.diff(poses[:, 2]))) <= 0.1 + 1e-12
    assert poses[-1][2] == pytest.approx(0.4 + math.pi)


# ---------------------------------------------------------------------------
# Pose to point


def brute_force_to_point(start, point, rho, n=3600):
    """Shortest pose-to-pose length [m] over the final heading: a 0.1 deg scan, then golden
    section within one step of each of the 4 best local minima of the scan."""
    def f(h):
        return rs_shortest_length(start, (point[0], point[1], h), rho)

    step = 2 * math.pi / n
    values = [f(i * step) for i in range(n)]
    minima = sorted((i for i in range(n) if values[i] <= values[i - 1] and values[i] <= values[(i + 1) % n]),
                    key=lambda i: values[i])[:4]
    best = min(values)
    g = (math.sqrt(5) - 1) / 2
    for i in minima:
        a, b = (i - 1) * step, (i + 1) * step
        c, d = b - g * (b - a), a + g * (b - a)
        fc, fd = f(c), f(d)
        while b - a > 1e-10:
            if fc <= fd:
                b, d, fd = d, c, fc
                c = b - g * (b - a)
                fc = f(c)
            else:
                a, c, fc = c, d, fd
                d = a + g * (b - a)
                fd = f(d)
        best = min(best, fc, fd)
    return best


@SETTINGS
@given(point_problems())
def test_point_paths_reach_the_point_and_beat_the_dubins_paths(problem):
    start, point, rho = problem
    path = rs_shortest_path_to_point(start, point, rho)
    end = integrate(path)
    assert max(abs(end[0] - point[0]), abs(end[1] - point[1])) <= END_TOL
    length = rs_shortest_length_to_point(start, point, rho)
    assert path.length == pytest.approx(length, abs=1e-12 * (1 + rho))
    slack = 1e-9 * (1 + rho)
    assert length <= shortest_length_to_point(start, point, rho) + slack
    assert length <= shortest_length_to_point(flipped(start), point, rho) + slack
    assert length >= math.hypot(point[0] - start[0], point[1] - start[1]) - slack
    # No final heading does better (a few random ones here; the brute force below scans them all).
    for h in (0.0, 1.0, 2.5, -2.0, end[2]):
        assert length <= rs_shortest_length(start, (point[0], point[1], h), rho) + slack
    assert path.cusps <= 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point_problems())
def test_point_length_equals_the_minimum_over_final_headings(problem):
    start, point, rho = problem
    length = rs_shortest_length_to_point(start, point, rho)
    if math.hypot(point[0] - start[0], point[1] - start[1]) < 1e-9:
        assert length == 0.0      # snapped: the brute force would manoeuvre onto the exact point
        return
    assert length == pytest.approx(brute_force_to_point(start, point, rho), abs=1e-6)


def test_point_fixed_cases():
    rho = 0.572
    assert rs_shortest_length_to_point((0, 0, 0), (0, 0), rho) == 0.0
    assert rs_shortest_path_to_point((1, 1, 2), (1, 1), rho).word == ""
    behind = rs_shortest_path_to_point((0, 0, 0.3), (-2 * math.cos(0.3), -2 * math.sin(0.3)), rho)
    assert behind.word == "S" and behind.lengths[0] == pytest.approx(-2.0)
    ahead = rs_shortest_path_to_point((0, 0, 0.3), (2 * math.cos(0.3), 2 * math.sin(0.3)), rho)
    assert ahead.word == "S" and ahead.lengths[0] == pytest.approx(2.0)
    # Beside the car, inside a turning circle: out forward, back in reverse (or the mirror).
    side = rs_shortest_path_to_point((0, 0, 0), (0, 0.3 * rho), rho)
    assert len(side.word) == 2 and side.cusps == 1
    assert side.length < shortest_length_to_point((0, 0, 0), (0, 0.3 * rho), rho)
    # Far ahead-left: the forward Dubins path.
    far = rs_shortest_path_to_point((0, 0, 0), (10, 3), rho)
    assert far.word == "LS" and far.reverse_length == 0.0
    assert far.length == pytest.approx(shortest_length_to_point((0, 0, 0), (10, 3), rho))


@pytest.mark.parametrize("problem", [((0, 0, 0), (0, 2.0)), ((0, 0, 0), (0.3, -1.9)),
                                     ((0, 0, 1.0), (-0.5, 1.2)), ((3, -2, -2.0), (3.2, -2.9))])
def test_point_cases_against_the_brute_force(problem):
    start, point = problem
    assert rs_shortest_length_to_point(start, point, 1.0) == pytest.approx(
        brute_force_to_point(start, point, 1.0), abs=1e-6)


# ---------------------------------------------------------------------------
# Bad input


@pytest.mark.parametrize("bad", [None, "abc", (1, 2), (1, 2, 3, 4), (1, float("nan"), 0),
                                 (float("inf"), 0, 0), ("1", 2, 3)])
def test_bad_poses_raise(bad):
    with pytest.raises(InvalidInput):
        rs_shortest_path(bad, (0, 0, 0), 1.0)
    with pytest.raises(InvalidInput):
        rs_shortest_length((0, 0, 0), bad, 1.0)
    with pytest.raises(InvalidInput):
        rs_words(bad, (0, 0, 0), 1.0)
    with pytest.raises(InvalidInput):
        rs_shortest_length_to_point(bad, (0, 0), 1.0)


@pytest.mark.parametrize("bad", [None, "ab", (1,), (1, 2, 3), (float("nan"), 0)])
def test_bad_points_raise(bad):
    with pytest.raises(InvalidInput):
        rs_shortest_path_to_point((0, 0, 0), bad, 1.0)
    with pytest.raises(InvalidInput):
        rs_shortest_length_to_point((0, 0, 0), bad, 1.0)


@pytest.mark.parametrize("rho", [0.0, -1.0, float("nan"), float("inf"), "1", None])
def test_bad_radius_raises(rho):
    with pytest.raises(InvalidInput):
        rs_shortest_length((0, 0, 0), (1, 1, 1), rho)
    with pytest.raises(InvalidInput):
        rs_shortest_path_to_point((0, 0, 0), (1, 1), rho)


@pytest.mark.parametrize("spacing", [0.0, -0.1, float("nan"), float("inf"), "0.1", None])
def test_bad_spacing_raises(spacing):
    path = rs_shortest_path((0, 0, 0), (1, 1, 1), 1.0)
    with pytest.raises(InvalidInput):
        path.sample(spacing)
    with pytest.raises(InvalidInput):
        path.positions(spacing)


@pytest.mark.parametrize("word, lengths", [("LX", (1, 1)), ("LS", (1,)), ("L", (float("nan"),)),
                                           ("L", ("a",)), (3, ()), ("L", "1")])
def test_bad_paths_raise(word, lengths):
    with pytest.raises(InvalidInput):
        RSPath((0, 0, 0), word, lengths, 1.0)
