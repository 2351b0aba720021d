"""Continuous-curvature (CC) steering: clothoids, CC turns, CC-Dubins words (no ROS).

The references here are independent of the module: numerical quadrature of the heading
for positions, a textbook Dubins solver (checked against exact arc propagation) for
lengths.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.special import fresnel

from terrain_planner.steering.cc import MAX_DELTA_MIN, Arc, CCPath, Clothoid, Straight
from terrain_planner.steering.cc import candidates as cc_paths
from terrain_planner.steering.cc import cc_turn, cc_turn_geometry, cc_turn_length
from terrain_planner.steering.cc import shortest_path as cc_shortest_path
from terrain_planner.steering.cc import shortest_path_to_point as cc_shortest_path_to_point
from terrain_planner.errors import InvalidInput

KAPPA = math.tan(math.pi / 6) / 0.33          # TXT-1: rho = 0.5716 m
SIGMAS = (0.5, 1.0, 5.0, 20.0, 1e3)
COMMON = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
EPS = 1e-9


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


# --------------------------------------------------------------------------- references

def integrate_segment(pose, kappa0, sigma, length):
    """End of a segment by quadrature of x' = cos(theta(s)), y' = sin(theta(s))."""
    x, y, th = pose

    def heading(s):
        return th + kappa0 * s + 0.5 * sigma * s * s

    opts = dict(epsabs=1e-13, epsrel=1e-13, limit=500)
    dx = quad(lambda s: math.cos(heading(s)), 0.0, length, **opts)[0]
    dy = quad(lambda s: math.sin(heading(s)), 0.0, length, **opts)[0]
    return x + dx, y + dy, heading(length)


def segment_data(seg):
    if isinstance(seg, Clothoid):
        return seg.kappa0, seg.sigma, seg.length
    if isinstance(seg, Arc):
        return seg.kappa, 0.0, seg.length
    return 0.0, 0.0, seg.length


def integrate_path(path):
    pose = path.start
    for seg in path.segments:
        pose = integrate_segment(pose, *segment_data(seg))
    return pose


def _mod(a):
    return a % (2 * math.pi)


def propagate(x, y, th, turn, length, rho):
    """Exact Dubins step: turn +1 left, -1 right (circle centre form), 0 straight."""
    if turn == 0:
        return x + length * math.cos(th), y + length * math.sin(th), th
    cx, cy = x - turn * rho * math.sin(th), y + turn * rho * math.cos(th)
    th1 = th + turn * length / rho
    return cx + turn * rho * math.sin(th1), cy - turn * rho * math.cos(th1), th1


def dubins_words(q0, q1, rho):
    """Textbook Dubins words (Shkel and Lumelsky's normalised form): {word: (t, p, q)}.

    t, q are the arc angles [rad] and p the straight length over rho [-]; every word is
    checked here against exact arc propagation, so the reference cannot silently drift.
    """
    dx, dy = q1[0] - q0[0], q1[1] - q0[1]
    d = math.hypot(dx, dy) / rho
    phi = math.atan2(dy, dx)
    a, b = _mod(q0[2] - phi), _mod(q1[2] - phi)
    sa, sb, ca, cb = math.sin(a), math.sin(b), math.cos(a), math.cos(b)
    cab = math.cos(a - b)
    out = {}
    p2 = 2 + d * d - 2 * cab + 2 * d * (sa - sb)
    if p2 >= 0:
        tmp = math.atan2(cb - ca, d + sa - sb)
        out["LSL"] = (_mod(-a + tmp), math.sqrt(p2), _mod(b - tmp))
    p2 = 2 + d * d - 2 * cab + 2 * d * (sb - sa)
    if p2 >= 0:
        tmp = math.atan2(ca - cb, d - sa + sb)
        out["RSR"] = (_mod(a - tmp), math.sqrt(p2), _mod(-b + tmp))
    p2 = -2 + d * d + 2 * cab + 2 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2, p)
        out["LSR"] = (_mod(-a + tmp), p, _mod(-b + tmp))
    p2 = d * d - 2 + 2 * cab - 2 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2, p)
        out["RSL"] = (_mod(a - tmp), p, _mod(b - tmp))
    tmp = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8
    if abs(tmp) <= 1:
        p = _mod(2 * math.pi - math.acos(tmp))
        t = _mod(a - math.atan2(ca - cb, d - sa + sb) + p / 2)
        out["RLR"] = (t, p, _mod(a - b - t + p))
    tmp = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8
    if abs(tmp) <= 1:
        p = _mod(2 * math.pi - math.acos(tmp))
        t = _mod(-a - math.atan2(ca - cb, d + sa - sb) + p / 2)
        out["LRL"] = (t, p, _mod(b - a - t + p))
    for word, params in out.items():
        pose = tuple(q0)
        for letter, value in zip(word, params):
            action = {"L": 1, "S": 0, "R": -1}[letter]
            pose = propagate(*pose, action, value * rho, rho)
        assert math.hypot(pose[0] - q1[0], pose[1] - q1[1]) < 1e-8 * max(1.0, d * rho), word
        assert abs(wrap(pose[2] - q1[2])) < 1e-8, word
    return out


def dubins_length(q0, q1, rho, word=None):
    words = dubins_words(q0, q1, rho)
    if word is not None:
        return rho * sum(words[word]) if word in words else math.inf
    return rho * min(sum(v) for v in words.values())


# --------------------------------------------------------------------------- checks

def assert_reaches(path, goal):
    end = path.end
    assert math.hypot(end[0] - goal[0], end[1] - goal[1]) < 1e-7, (path.word, end, goal)
    assert abs(wrap(end[2] - goal[2])) < 1e-9, (path.word, end, goal)


def assert_feasible(path, spacing=0.05):
    k, s = path.kappa_max, path.sigma_max
    segs = path.segments
    for seg in segs:
        assert seg.length >= 0
        assert abs(seg.kappa_start) <= k * (1 + EPS) and abs(seg.kappa_end) <= k * (1 + EPS)
        assert abs(seg.sharpness) <= s * (1 + EPS), (seg, s)
    if segs:
        assert segs[0].kappa_start == 0.0 and abs(segs[-1].kappa_end) < 1e-12
    for a, b in zip(segs, segs[1:]):
        assert abs(a.kappa_end - b.kappa_start) < 1e-9 * max(1.0, k), (a, b)
    samples = path.sample(spacing)
    poses, kappa = samples.poses, samples.curvature
    assert poses.shape == (len(kappa), 3) and samples.directions.tolist() == [1] * (len(poses) - 1)
    assert np.all(np.abs(kappa) <= k * (1 + EPS))
    assert np.all(np.abs(np.diff(kappa)) <= s * spacing * (1 + EPS) + EPS)
    steps = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    assert np.all(steps <= spacing * (1 + EPS))
    # dkappa/ds from the samples alone: a step's arc length from its chord and turn
    # (exact on an arc; the error is far below the 1e-3 margin on a short clothoid piece)
    arc = steps / np.sinc(np.diff(poses[:, 2]) / (2 * np.pi))
    assert np.all(np.abs(np.diff(kappa)) <= s * arc * (1 + 1e-3) + 1e-9)


def poses_strategy(span=6.0):
    coord = st.floats(-span, span, allow_nan=False)
    heading = st.floats(-7.0, 7.0, allow_nan=False)
    return st.tuples(coord, coord, heading)


# --------------------------------------------------------------------------- clothoids

@pytest.mark.parametrize("kappa0, sigma, length", [
    (0.0, 1.0, 1.7495), (0.0, -3.0, 0.8), (0.0, 0.01, 5.0), (0.0, 1e4, 1e-3),
    (1.7495, -1.0, 1.7495), (-2.0, 4.0, 0.5), (0.3, 0.2, 3.0), (0.0, 2.0, 4.0),
])
def test_clothoid_end_matches_fresnel_and_quadrature(kappa0, sigma, length):
    start = (0.4, -1.2, 0.9)
    seg = Clothoid(kappa0, sigma, length)
    end = seg.advance(start)
    ref = integrate_segment(start, kappa0, sigma, length)
    assert end == pytest.approx(ref, abs=1e-9)
    if kappa0 == 0.0:
        # the closed form written out here: x + sqrt(pi/|s|) R(theta) (C(z), sgn(s) S(z))
        a = math.sqrt(math.pi / abs(sigma))
        s_int, c_int = fresnel(length / a)
        lx, ly = a * c_int, math.copysign(a, sigma) * s_int
        c, n = math.cos(start[2]), math.sin(start[2])
        assert end[:2] == pytest.approx((start[0] + c * lx - n * ly,
                                         start[1] + n * lx + c * ly), abs=1e-12)
    # every sample lies on the curve too
    samples = CCPath(start, (seg,), 10.0, 1e5).sample(length / 7)
    poses, kappa = samples.poses, samples.curvature
    for pose, k, s in zip(poses, kappa, np.linspace(0, length, len(poses))):
        ref = integrate_segment(start, kappa0, sigma, s)
        assert tuple(pose) == pytest.approx(ref, abs=1e-9)
        assert k == pytest.approx(kappa0 + sigma * s, abs=1e-12)


@seed(7)
@settings(max_examples=60, **COMMON)
@given(kappa0=st.floats(-3, 3), sigma=st.floats(0.05, 50).flatmap(
    lambda v: st.sampled_from([v, -v])), length=st.floats(0.0, 3.0))
def test_clothoid_end_matches_quadrature_random(kappa0, sigma, length):
    seg = Clothoid(kappa0, sigma, length)
    assert seg.advance((0.0, 0.0, 0.0)) == pytest.approx(
        integrate_segment((0.0, 0.0, 0.0), kappa0, sigma, length), abs=1e-7)


def test_arc_and_straight_ends():
    assert Arc(2.0, math.pi / 4).advance((0, 0, 0)) == pytest.approx((0.5, 0.5, math.pi / 2))
    assert Arc(2.0, math.pi / 2).advance((0, 0, 0)) == pytest.approx((0.0, 1.0, math.pi))
    assert Arc(-1.0, 1e-9).advance((1, 2, 0.3)) == pytest.approx(
        integrate_segment((1, 2, 0.3), -1.0, 0.0, 1e-9), abs=1e-15)
    assert Straight(2.0).advance((1, 1, math.pi / 2)) == pytest.approx((1, 3, math.pi / 2))


# --------------------------------------------------------------------------- CC turns

def test_turn_geometry_is_cached_and_tends_to_the_circle():
    g = cc_turn_geometry(KAPPA, 5.0)
    assert cc_turn_geometry(KAPPA, 5.0) is g
    assert g.r_omega == pytest.approx(math.hypot(g.x_omega, g.y_omega))
    assert g.mu == pytest.approx(math.atan2(g.x_omega, g.y_omega))
    assert 1 / KAPPA < g.r_omega and 0 < g.mu < math.pi / 2
    assert g.delta_min == pytest.approx(KAPPA ** 2 / 5.0) and not g.clamped
    # mu, R_Omega of the definition: the osculating circle at the clothoid's end
    end = Clothoid(0.0, 5.0, KAPPA / 5.0).advance((0.0, 0.0, 0.0))
    centre = (end[0] - math.sin(end[2]) / KAPPA, end[1] + math.cos(end[2]) / KAPPA)
    assert centre == pytest.approx((g.x_omega, g.y_omega), abs=1e-12)
    big = cc_turn_geometry(KAPPA, 1e8)
    assert big.r_omega == pytest.approx(1 / KAPPA, rel=1e-7) and big.mu < 1e-7
    low = cc_turn_geometry(KAPPA, 0.5)               # kappa^2/sigma = 6.1 > pi: clamped
    assert low.clamped and low.kappa == pytest.approx(math.sqrt(math.pi * 0.5))
    assert low.delta_min == pytest.approx(MAX_DELTA_MIN)


def _turn_deflections(g):
    dm = g.delta_min
    return [0.0, 1e-12, 1e-9, 1e-4, 0.3 * dm, dm * (1 - 1e-9), dm, dm * (1 + 1e-9), 1.0,
            math.pi, 4.0, 2 * math.pi - 1e-3, 2 * math.pi - 1e-10]


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("direction", (1, -1))
def test_turn_deflection_bounds_and_circle(sigma, direction):
    g = cc_turn_geometry(KAPPA, sigma)
    for delta in _turn_deflections(g):
        segs = cc_turn(delta, direction, KAPPA, sigma)
        path = CCPath((0.0, 0.0, 0.0), segs, KAPPA, sigma)
        turned = sum(seg.deflection for seg in segs)
        if delta < 1e-11:
            assert segs == (Straight(2 * g.x_omega),)
        else:
            assert turned == pytest.approx(direction * delta, abs=1e-12)
        assert path.length == pytest.approx(cc_turn_length(delta, KAPPA, sigma), rel=1e-12)
        kinds = [type(s) for s in segs]
        if delta >= g.delta_min * (1 + 1e-9):
            assert kinds == [Clothoid, Arc, Clothoid]
        elif 1e-11 < delta < g.delta_min:
            assert kinds == [Clothoid, Clothoid]
        assert_feasible(path, spacing=0.02)
        # the turn starts and ends on the same CC circle, heading mu in, then mu out
        end = path.end
        c, n = math.cos(end[2]), math.sin(end[2])
        centre_end = (end[0] - c * g.x_omega - n * direction * g.y_omega,
                      end[1] - n * g.x_omega + c * direction * g.y_omega)
        assert centre_end == pytest.approx((g.x_omega, direction * g.y_omega), abs=1e-10)
        assert end == pytest.approx(integrate_path(path), abs=1e-9)


@pytest.mark.parametrize("ratio", [0.01, 0.2, 1.0, 2.0, 3.0, math.pi, 4.0, 20.0])
def test_elementary_turns_never_exceed_the_bounds(ratio):
    """sigma' <= sigma_max and kappa' <= kappa_max for every small deflection."""
    kappa, sigma = 1.3, 1.3 ** 2 / ratio
    g = cc_turn_geometry(kappa, sigma)
    previous = 0.0
    for delta in np.linspace(1e-6, g.delta_min * (1 - 1e-12), 400):
        first, second = cc_turn(float(delta), 1, kappa, sigma)
        assert first.sigma <= sigma * (1 + 1e-12)
        assert first.kappa_end <= kappa * (1 + 1e-12)
        assert first.sigma >= previous                 # grows with delta up to sigma
        previous = first.sigma
    assert previous == pytest.approx(sigma, rel=1e-6)


def test_turn_length_is_continuous_in_delta():
    g = cc_turn_geometry(KAPPA, 2.0)
    for at in (0.0, g.delta_min):
        below = cc_turn_length(max(0.0, at - 1e-9), KAPPA, 2.0)
        above = cc_turn_length(at + 1e-9, KAPPA, 2.0)
        assert below == pytest.approx(above, abs=1e-7)


# --------------------------------------------------------------------------- CC-Dubins

@seed(11)
@settings(max_examples=120, **COMMON)
@given(start=poses_strategy(), goal=poses_strategy(), sigma=st.sampled_from(SIGMAS))
def test_every_candidate_reaches_the_goal_and_is_feasible(start, goal, sigma):
    paths = cc_paths(start, goal, KAPPA, sigma)
    assert paths
    lengths = [p.length for p in paths]
    assert lengths == sorted(lengths)
    for path in paths:
        assert path.start == start
        assert_reaches(path, goal)
        assert_feasible(path)
    best = cc_shortest_path(start, goal, KAPPA, sigma)
    assert best.length == pytest.approx(lengths[0], abs=1e-12)


@seed(5)
@settings(max_examples=25, **COMMON)
@given(start=poses_strategy(3.0), goal=poses_strategy(3.0), sigma=st.sampled_from(SIGMAS))
def test_closed_form_end_matches_integration(start, goal, sigma):
    for path in cc_paths(start, goal, KAPPA, sigma)[:3]:
        ref = integrate_path(path)
        assert path.end[:2] == pytest.approx(ref[:2], abs=1e-7)
        assert path.end[2] == pytest.approx(ref[2], abs=1e-9)


def test_all_words_occur():
    rng = np.random.default_rng(3)
    words = set()
    for _ in range(300):
        start = (*rng.uniform(-3, 3, 2), rng.uniform(-4, 4))
        goal = (*rng.uniform(-3, 3, 2), rng.uniform(-4, 4))
        words |= {p.word for p in cc_paths(start, goal, KAPPA, 2.0)}
    assert {"LSL", "RSR", "LSR", "RSL", "LRL", "RLR"} <= words


def test_samples_are_a_consistent_curve():
    path = cc_shortest_path((0.0, 0.0, 0.3), (1.5, 1.0, -2.5), KAPPA, 3.0)
    samples = path.sample(0.01)
    poses, kappa = samples.poses, samples.curvature
    assert tuple(poses[0]) == path.start and tuple(poses[-1]) == path.end
    for junction in path.junctions:
        assert np.any(np.all(poses == np.array(junction), axis=1))
    # chord directions follow the mean heading; heading changes follow the curvature
    chord = np.arctan2(np.diff(poses[:, 1]), np.diff(poses[:, 0]))
    mid = 0.5 * (poses[1:, 2] + poses[:-1, 2])
    assert np.max(np.abs(wrap(chord - mid))) < 1e-4
    steps = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    turn_rate = np.diff(poses[:, 2]) / steps
    assert np.max(np.abs(turn_rate - 0.5 * (kappa[1:] + kappa[:-1]))) < 1e-3
    # coarse spacing still includes every junction and stays within it
    coarse = path.sample(10.0).poses
    assert len(coarse) == len(path.segments) + 1


@seed(3)
@settings(max_examples=150, **COMMON)
@given(start=poses_strategy(), goal=poses_strategy(), sigma=st.sampled_from(SIGMAS))
def test_never_shorter_than_dubins(start, goal, sigma):
    """A G2 path with |kappa| <= kappa_max is a Dubins-feasible path: never shorter than
    the Dubins optimum."""
    rho = 1 / KAPPA
    best = cc_shortest_path(start, goal, KAPPA, sigma)
    if best.word in ("", "S"):
        # goal = start or dead ahead within 1e-10: exact answers the discontinuous
        # Dubins reference may miss by a loop
        assert_reaches(best, goal)
    else:
        assert best.length >= dubins_length(start, goal, rho) - 1e-9
        # every candidate, not only the best (word by word it does not hold: a CC word
        # can end with a small elementary turn where the same Dubins word needs ~2 pi)
        for path in cc_paths(start, goal, KAPPA, sigma):
            assert path.length >= dubins_length(start, goal, rho) - 1e-9


def _random_pairs(n, seed_=0, span=4.0):
    rng = np.random.default_rng(seed_)
    pairs = []
    while len(pairs) < n:
        start = (*rng.uniform(-span, span, 2), rng.uniform(-math.pi, math.pi))
        goal = (*rng.uniform(-span, span, 2), rng.uniform(-math.pi, math.pi))
        if math.hypot(goal[0] - start[0], goal[1] - start[1]) > 1.0:
            pairs.append((start, goal))
    return pairs


def test_tends_to_dubins_as_sharpness_grows():
    rho = 1 / KAPPA
    pairs = _random_pairs(150)
    dub = np.array([dubins_length(s, g, rho) for s, g in pairs])
    medians = []
    for sigma in (2.0, 20.0, 200.0, 2e3, 2e5):
        cc = np.array([cc_shortest_path(s, g, KAPPA, sigma).length for s, g in pairs])
        assert np.all(cc >= dub - 1e-9)
        medians.append(float(np.median(cc - dub)))
    assert all(a > b for a, b in zip(medians, medians[1:])), medians
    cc = np.array([cc_shortest_path(s, g, KAPPA, 2e5).length for s, g in pairs])
    assert np.max(cc - dub) < 1e-3
    # word by word too: CC-LSL -> Dubins LSL
    for s, g in pairs[:40]:
        for path in cc_paths(s, g, KAPPA, 2e5):
            if path.word in ("LSL", "RSR", "LSR", "RSL"):
                ref = dubins_length(s, g, rho, path.word)
                if ref < math.inf:
                    assert path.length == pytest.approx(ref, abs=1e-3), path.word


# --------------------------------------------------------------------------- degenerate

@pytest.mark.parametrize("sigma", SIGMAS)
def test_goal_equal_to_start(sigma):
    start = (1.0, -2.0, 0.5)
    for goal in (start, (1.0, -2.0, 0.5 + 2 * math.pi)):
        path = cc_shortest_path(start, goal, KAPPA, sigma)
        assert path.length == 0.0 and path.segments == () and path.word == ""
        samples = path.sample(0.1)
        poses, kappa = samples.poses, samples.curvature
        assert poses.tolist() == [list(start)] and kappa.tolist() == [0.0]
        assert path.end == start
    # every candidate still reaches it (the others are full loops)
    for path in cc_paths(start, start, KAPPA, sigma):
        assert_reaches(path, start)


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("distance", (1e-3, 0.05, 3.0))
def test_straight_ahead(sigma, distance):
    th = 2.0
    start = (0.5, 0.5, th)
    goal = (0.5 + distance * math.cos(th), 0.5 + distance * math.sin(th), th)
    path = cc_shortest_path(start, goal, KAPPA, sigma)
    assert path.word == "S" and path.length == pytest.approx(distance, rel=1e-12)
    assert_reaches(path, goal)
    # slightly beside the line: a real pair of small turns, not the straight
    offset = (goal[0] - 1e-4 * math.sin(th), goal[1] + 1e-4 * math.cos(th), th)
    near = cc_shortest_path(start, offset, KAPPA, sigma)
    assert near.word != "S" and near.length >= distance
    assert_reaches(near, offset)
    assert_feasible(near, spacing=0.01)


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("delta", (1e-7, 0.01, 0.5, math.pi, 2 * math.pi - 1e-2,
                                   2 * math.pi - 1e-7))
@pytest.mark.parametrize("direction", (1, -1))
def test_goal_at_the_end_of_one_turn(sigma, delta, direction):
    start = (0.0, 0.0, 0.7)
    turn = CCPath(start, cc_turn(delta, direction, KAPPA, sigma), KAPPA, sigma)
    goal = turn.end
    paths = cc_paths(start, goal, KAPPA, sigma)
    single = [p for p in paths if p.word == ("L" if direction > 0 else "R")]
    assert len(single) == 1
    assert single[0].length == pytest.approx(turn.length, rel=1e-12)
    best = cc_shortest_path(start, goal, KAPPA, sigma)
    assert best.length <= turn.length + 1e-12
    for path in paths:
        assert_reaches(path, goal)
        assert_feasible(path, spacing=0.05)


@pytest.mark.parametrize("sigma", SIGMAS)
def test_small_and_near_full_deflections(sigma):
    for dth in (1e-6, 0.05, -0.05, 2 * math.pi - 1e-6, math.pi, -math.pi + 1e-9):
        for goal in ((2.0, 0.3, dth), (0.2, 0.1, dth), (-1.0, 0.0, dth), (0.0, 0.0, dth)):
            start = (0.0, 0.0, 0.0)
            for path in cc_paths(start, goal, KAPPA, sigma):
                assert_reaches(path, goal)
                assert_feasible(path, spacing=0.05)


# --------------------------------------------------------------------------- to a point

@seed(13)
@settings(max_examples=80, **COMMON)
@given(start=poses_strategy(), point=st.tuples(st.floats(-6, 6), st.floats(-6, 6)),
       sigma=st.sampled_from(SIGMAS))
def test_to_point_reaches_the_point(start, point, sigma):
    path = cc_shortest_path_to_point(start, point, KAPPA, sigma)
    end = path.end
    assert math.hypot(end[0] - point[0], end[1] - point[1]) < 1e-7
    assert_feasible(path)
    assert path.length >= math.hypot(point[0] - start[0], point[1] - start[1]) - 1e-9
    if path.word in ("LS", "RS"):
        # no shorter than the free-heading Dubins optimum (turn then straight)
        rho = 1 / KAPPA
        best_dubins = math.inf
        for d in (1, -1):
            cx = start[0] - d * rho * math.sin(start[2])
            cy = start[1] + d * rho * math.cos(start[2])
            r = math.hypot(point[0] - cx, point[1] - cy)
            if r >= rho:
                straight = math.sqrt(r * r - rho * rho)
                psi = math.atan2(point[1] - cy, point[0] - cx) + d * math.atan2(rho, straight)
                best_dubins = min(best_dubins, rho * _mod(d * (psi - start[2])) + straight)
        assert path.length >= best_dubins - 1e-9
        # ... and a pose goal with the reached heading gives a path no longer than it,
        # when its straight can hold the zero-deflection end turn (TST with delta2 = 0)
        g = cc_turn_geometry(KAPPA, sigma)
        if isinstance(path.segments[-1], Straight) and (
                path.segments[-1].length >= 2 * g.x_omega + 1e-9):
            assert cc_shortest_path(start, (*point, end[2]), KAPPA, sigma).length <= (
                path.length + 1e-9)


def test_to_point_special_cases():
    sigma = 2.0
    g = cc_turn_geometry(KAPPA, sigma)
    start = (1.0, 1.0, math.pi / 2)
    ahead = cc_shortest_path_to_point(start, (1.0, 1.0 + 0.01), KAPPA, sigma)
    assert ahead.word == "S" and ahead.length == pytest.approx(0.01)
    same = cc_shortest_path_to_point(start, (1.0, 1.0), KAPPA, sigma)
    assert same.length == 0.0
    # just ahead and a little to the left, inside both CC circles: the documented fallback
    beside = (1.0 - 0.05 * g.x_omega, 1.0 + g.x_omega)
    for d in (1, -1):
        centre = (1.0 - d * g.y_omega, 1.0 + g.x_omega)
        assert math.hypot(beside[0] - centre[0], beside[1] - centre[1]) < g.r_omega
    path = cc_shortest_path_to_point(start, beside, KAPPA, sigma)
    assert path.word not in ("LS", "RS")
    assert path.end[:2] == pytest.approx(beside, abs=1e-7)
    assert_feasible(path)
    # a point far on the left: a left turn then a straight
    left = cc_shortest_path_to_point(start, (-5.0, 2.0), KAPPA, sigma)
    assert left.word == "LS" and left.end[:2] == pytest.approx((-5.0, 2.0), abs=1e-9)


# --------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("call", [
    lambda: cc_shortest_path((0, 0, math.nan), (1, 1, 0), KAPPA, 1.0),
    lambda: cc_shortest_path((0, 0, 0), (1, math.inf, 0), KAPPA, 1.0),
    lambda: cc_shortest_path((0, 0), (1, 1, 0), KAPPA, 1.0),
    lambda: cc_shortest_path(None, (1, 1, 0), KAPPA, 1.0),
    lambda: cc_shortest_path((0, 0, "a"), (1, 1, 0), KAPPA, 1.0),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), 0.0, 1.0),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), -1.0, 1.0),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), KAPPA, 0.0),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), KAPPA, -2.0),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), KAPPA, math.inf),
    lambda: cc_paths((0, 0, 0), (1, 1, 0), math.nan, 1.0),
    lambda: cc_shortest_path_to_point((0, 0, 0), (1, 1, 0), KAPPA, 1.0),
    lambda: cc_shortest_path_to_point((0, 0, 0), (1, math.nan), KAPPA, 1.0),
    lambda: cc_turn(-0.1, 1, KAPPA, 1.0),
    lambda: cc_turn(2 * math.pi, 1, KAPPA, 1.0),
    lambda: cc_turn(1.0, 0, KAPPA, 1.0),
    lambda: cc_turn_length(math.nan, KAPPA, 1.0),
    lambda: cc_turn_geometry(KAPPA, 0.0),
    lambda: CCPath((0, 0, 0), ((1.0, 2.0),), KAPPA, 1.0),
    lambda: CCPath((0, 0, 0), (), 0.0, 1.0),
    lambda: Clothoid(0.0, 0.0, 1.0),
    lambda: Clothoid(0.0, 1.0, -1.0),
    lambda: Arc(0.0, 1.0),
    lambda: Straight(math.nan),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), KAPPA, 1.0).sample(0.0),
    lambda: cc_shortest_path((0, 0, 0), (1, 1, 0), KAPPA, 1.0).sample(math.nan),
])
def test_bad_input_raises(call):
    with pytest.raises(InvalidInput):
        call()
