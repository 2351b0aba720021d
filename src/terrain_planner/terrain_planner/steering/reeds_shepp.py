"""Exact Reeds-Shepp steering: shortest paths of a car that drives both ways.

A Reeds-Shepp car drives forward and in reverse along arcs of radius rho and
straights.  Between two poses the shortest path is one of the 48 words of
Reeds & Shepp (1990), at most five segments with at most two cusps, in five
families::

    CSC   CCC (C|C|C, C|CC, CC|C)   CCCC (CCu|CuC, C|CuCu|C)
    CCSC (C|C[pi/2]SC, CSC[pi/2]|C)   CCSCC (C|C[pi/2]SC[pi/2]|C)

with C an arc (L left, R right), S a straight and | a cusp (change of
direction).  Each family is solved in closed form by one of the paper's
formulas 8.1-8.11 for a word starting with a forward left arc, in the frame of
the start pose and in units of rho; the other words of the family follow from
the paper's symmetries: *timeflip* (drive the word backwards: goal (-x, y,
-phi), every length negated), *reflect* (mirror left and right: goal (x, -y,
-phi), L and R swapped) and, for CCC and CCSC, *backwards* (the word read from
its end: goal rotated into the goal's frame, segments in reverse order).
That is 44 closed-form solves, the set OMPL's ``ReedsSheppStateSpace`` uses;
they cover the 48 words because the CCC formula yields C|C|C and C|CC alike
(the sign of its last arc decides which).  Steering signs are those of
:mod:`.dubins` (left +1, straight 0, right -1); a segment's
signed length is its arc length [m], negative when driven in reverse.

From a pose to a point with any final heading, :func:`shortest_path_to_point`
is also closed form: the shortest path is of type CS, C|C or C|C(pi/2)S, each
part forward or reverse (a characterisation derived for this module from the
maximum principle and checked numerically, see there).

Tolerances
----------
The sign conditions of each formula (e.g. "the first arc is driven
forward") accept float noise up to ``_ZERO`` (1e-12 rad or rho), and segment
values within ``_ZERO`` of 0 are set to exactly 0, so that a goal straight
ahead gives ``S`` and not ``LSL`` with 1e-17 rad arcs, one of them in
reverse.  Circle tangencies are accepted to ``_SQ_EPS`` (1e-12) on the
squared distances; near a tangency the end pose moves with the square of the
gap, so these cost at most ~1e-12 rho.  Where the paper's expressions cancel
(y - 1 + cos phi, and x^2 + (y - 1 - cos phi)^2 - 4 for goals nearly straight
ahead or behind) they are rewritten with 1 - cos phi = 2 sin^2(phi / 2).

A goal closer than ``START_TOL_M`` (1e-9 m) and ``START_TOL_RAD`` (1e-9 rad)
to the start is the empty path, as in :mod:`.dubins`.  Beyond
that nothing is snapped, and the distance is only Hoelder-continuous: a
lateral offset e costs about sqrt(8 e rho), so a goal 1.1e-9 m beside the
start (rho = 1 m) gets a 9.4e-5 m parallel-parking manoeuvre, and one 5e-13 m
off a turning circle a short cusped path where
:func:`.dubins.shortest_path` snaps onto the circle.  The end
pose of a returned path matches the goal to float rounding, ~1e-13 (rho +
length) [m]; the tests hold it to 1e-9.

Headings are in radians, counter-clockwise from +x.  Headings along a path
(``end``, ``sample``) are continuous, not wrapped.  The heading is always the
way the car faces: on a reverse segment it moves against its heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import NoPathFound, fmt_tuple
from ._geometry import (HALF_PI as _HALF_PI, MIRROR as _MIRROR, TWO_PI as _TWO_PI, WordPath, check_point, check_pose,
                        check_positive, relative)
from .dubins import point_candidates as _dubins_point_candidates

__all__ = ["RSPath", "FAMILY_WORDS", "START_TOL_M", "START_TOL_RAD", "candidates", "shortest_path",
           "shortest_length", "shortest_path_to_point", "shortest_length_to_point"]

#: A goal closer than this to the start [m] (and than START_TOL_RAD in heading) is the empty path.
START_TOL_M = 1e-9
#: A goal heading closer than this to the start's, modulo 2 pi [rad], counts as equal.
START_TOL_RAD = 1e-9

_PI = math.pi
#: Sign conditions accept this much noise, and smaller segment values become 0 [rad, rho].
_ZERO = 1e-12
#: Tolerance of tangency tests on squared distances [rho^2].
_SQ_EPS = 1e-12


def _m(angle: float) -> float:
    """Angle wrapped to [-pi, pi] [rad] (the paper's M; -pi and pi both occur).

    Not :func:`._geometry.wrap_angle`: the formulas' sign tests need the closed interval (M(pi) is pi,
    a forward arc, where wrap_angle gives -pi), and fmod keeps an angle already in range exact.
    """
    v = math.fmod(angle, _TWO_PI)
    if v < -_PI:
        v += _TWO_PI
    elif v > _PI:
        v -= _TWO_PI
    return v


# ---------------------------------------------------------------------------
# The base formulas.  Each takes the goal (x, y, phi) in the start frame in
# units of rho, with s = sin(phi), c = cos(phi) and omc = 1 - cos(phi)
# (shared by the symmetric calls, which only flip signs), and returns the signed segment values of its
# word (arcs in rad = rho, straights in rho) or None where the word does not
# exist.  Superscripts of the paper: p forward (+), m reverse (-).


def _lpsplp(x, y, phi, s, c, omc):
    """L+ S+ L+ (formula 8.1)."""
    xi, eta = x - s, y - omc
    t = math.atan2(eta, xi)
    if t < -_ZERO:
        return None
    v = _m(phi - t)
    if v < -_ZERO:
        return None
    return (t, math.hypot(xi, eta), v)


def _lpsprp(x, y, phi, s, c, omc):
    """L+ S+ R+ (formula 8.2): the inner tangent of circles 2 apart or more."""
    # eta = y - 1 - c; eta + 2 and eta^2 - 4 = (eta + 2)(eta - 2) from 1 - c
    # directly, without cancellation: goals nearly straight ahead or behind
    # put eta near -2, where xi^2 + eta^2 - 4 would lose the 1e-16 that sets
    # the arcs of a hair's lateral offset.
    xi, e2 = x + s, y + omc
    eta = e2 - 2.0
    u2 = xi * xi + e2 * (e2 - 4.0)
    if u2 < -_SQ_EPS:
        return None
    u = math.sqrt(u2) if u2 > 0.0 else 0.0
    t = _m(math.atan2(eta, xi) + math.atan2(2.0, u))
    v = _m(t - phi)
    if t < -_ZERO or v < -_ZERO:
        return None
    return (t, u, v)


def _lprml(x, y, phi, s, c, omc):
    """L+ R- L (formulas 8.3 and 8.4: C|C|C if the last arc is reverse, C|CC if forward)."""
    xi, eta = x - s, y - omc
    d = math.hypot(xi, eta)
    if d > 4.0 + _SQ_EPS:
        return None
    u = -2.0 * math.asin(min(0.25 * d, 1.0))
    t = _m(math.atan2(eta, xi) + 0.5 * u + _PI)
    if t < -_ZERO:
        return None
    return (t, u, _m(phi - t + u))


def _tau_omega(u, v, xi, eta, phi):
    """First and last arcs of the CCCC words given the middle ones (Reeds & Shepp, 8.7/8.8)."""
    delta = _m(u - v)
    a = math.sin(u) - math.sin(delta)
    b = math.cos(u) - math.cos(delta) - 1.0
    t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
    if 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0 < 0.0:
        t1 += _PI
    tau = _m(t1)
    return tau, _m(tau - u + v - phi)


def _lpruplumrm(x, y, phi, s, c, omc):
    """L+ R+ L- R- with equal middle arcs (formula 8.7)."""
    xi, eta = x + s, y - 1.0 - c
    r = 0.25 * (2.0 + math.hypot(xi, eta))
    if r > 1.0:
        return None
    u = math.acos(r)
    t, v = _tau_omega(u, -u, xi, eta, phi)
    if t < -_ZERO or v > _ZERO:
        return None
    return (t, u, -u, v)


def _lprumlumrp(x, y, phi, s, c, omc):
    """L+ R- L- R+ with equal middle arcs of at most pi/2 (formula 8.8)."""
    xi, eta = x + s, y - 1.0 - c
    r = (20.0 - xi * xi - eta * eta) / 16.0
    if r < 0.0 or r > 1.0:
        return None
    u = -math.acos(r)        # in [-pi/2, 0] since r >= 0
    t, v = _tau_omega(u, u, xi, eta, phi)
    if t < -_ZERO or v < -_ZERO:
        return None
    return (t, u, u, v)


def _lprmsmlm(x, y, phi, s, c, omc):
    """L+ R-(pi/2) S- L- (formula 8.9)."""
    xi, eta = x - s, y - omc
    d2 = xi * xi + eta * eta
    if d2 < 4.0:
        return None
    r = math.sqrt(d2 - 4.0)
    u = 2.0 - r
    t = _m(math.atan2(eta, xi) + math.atan2(r, -2.0))
    v = _m(phi - _HALF_PI - t)
    if t < -_ZERO or u > _ZERO or v > _ZERO:
        return None
    return (t, -_HALF_PI, u, v)


def _lprmsmrm(x, y, phi, s, c, omc):
    """L+ R-(pi/2) S- R- (formula 8.10)."""
    xi, e2 = x + s, y + omc             # e2 = eta + 2, as in _lpsprp
    eta = e2 - 2.0
    d = math.hypot(xi, eta)
    if d < 2.0:
        return None
    t = math.atan2(xi, -eta)
    u = -(xi * xi + e2 * (e2 - 4.0)) / (2.0 + d)      # 2 - d
    v = _m(t + _HALF_PI - phi)
    if t < -_ZERO or u > _ZERO or v > _ZERO:
        return None
    return (t, -_HALF_PI, u, v)


def _lprmslmrp(x, y, phi, s, c, omc):
    """L+ R-(pi/2) S- L-(pi/2) R+ (formula 8.11)."""
    xi, eta = x + s, y - 1.0 - c
    d2 = xi * xi + eta * eta
    if d2 < 4.0:
        return None
    u = 4.0 - math.sqrt(d2 - 4.0)
    if u > _ZERO:
        return None
    t = _m(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = _m(t - phi)
    if t < -_ZERO or v < -_ZERO:
        return None
    return (t, -_HALF_PI, u, -_HALF_PI, v)


def _build_table():
    """(solver, argument set, word, negate, reverse) for each of the 44 solves.

    Argument sets 0-3 are the goal as given, timeflipped, reflected and both;
    4-7 the same for the goal seen backwards (from the goal's frame).
    """
    bases = ((_lpsplp, "LSL", False), (_lpsprp, "LSR", False), (_lprml, "LRL", True),
             (_lpruplumrm, "LRLR", False), (_lprumlumrp, "LRLR", False),
             (_lprmsmlm, "LRSL", True), (_lprmsmrm, "LRSR", True), (_lprmslmrp, "LRSLR", False))
    table = []
    for solver, word, backwards in bases:
        for back in ((False, True) if backwards else (False,)):
            for k, (negate, mirror) in enumerate(((False, False), (True, False),
                                                  (False, True), (True, True))):
                w = "".join(_MIRROR[ch] for ch in word) if mirror else word
                table.append((solver, k + 4 * back, w[::-1] if back else w, negate, back))
    return tuple(table)


_TABLE = _build_table()
#: The word of each of the 44 solves, in the order candidates are tried (ties go to the first).
FAMILY_WORDS = tuple(entry[2] for entry in _TABLE)


def _arguments(x, y, phi):
    s, c = math.sin(phi), math.cos(phi)
    # 1 - cos(phi) without cancellation: the paper's y - 1 + cos(phi) loses
    # 1e-16 absolutely, which for a goal 1e-5 rho away tilts angles by 1e-11
    # and can fail a sign condition that holds.
    h = math.sin(0.5 * phi)
    omc = 2.0 * h * h
    xb, yb = x * c + y * s, x * s - y * c
    return ((x, y, phi, s, c, omc), (-x, y, -phi, -s, c, omc), (x, -y, -phi, -s, c, omc),
            (-x, -y, phi, s, c, omc), (xb, yb, phi, s, c, omc), (-xb, yb, -phi, -s, c, omc),
            (xb, -yb, -phi, -s, c, omc), (-xb, -yb, phi, s, c, omc))


def _seg_length(seg) -> float:
    """Total length [rho] of signed segment values, values within _ZERO counted as 0."""
    total = 0.0
    for v in seg:
        if v > _ZERO:
            total += v
        elif v < -_ZERO:
            total -= v
    return total


def _min_length(x: float, y: float, phi: float) -> float:
    """Shortest Reeds-Shepp length [rho] to the goal (x, y, phi) in the start frame [rho]."""
    args = _arguments(x, y, phi)
    best = math.inf
    for solver, k, _, _, _ in _TABLE:
        seg = solver(*args[k])
        if seg is not None:
            total = _seg_length(seg)
            if total < best:
                best = total
    return best


def _candidates(x, y, phi):
    """(word, signed values [rho] snapped, length [rho]) of every solve that exists, in table order."""
    args = _arguments(x, y, phi)
    out = []
    for solver, k, word, negate, reverse in _TABLE:
        seg = solver(*args[k])
        if seg is None:
            continue
        if negate:
            seg = tuple(-v for v in seg)
        if reverse:
            seg = seg[::-1]
        seg = tuple(0.0 if -_ZERO <= v <= _ZERO else v for v in seg)
        out.append((word, seg, _seg_length(seg)))
    return out


def _is_start(start, goal) -> bool:
    """Whether the goal is closer to the start than START_TOL_M [m] and START_TOL_RAD [rad]."""
    turn = (goal[2] - start[2]) % _TWO_PI
    return (math.hypot(goal[0] - start[0], goal[1] - start[1]) < START_TOL_M
            and min(turn, _TWO_PI - turn) < START_TOL_RAD)


# ---------------------------------------------------------------------------
# The path object


@dataclass(frozen=True)
class RSPath(WordPath):
    """A path of arcs of radius rho and straights, each driven forward or in reverse (a
    :class:`.SteeringPath`).

    Parameters
    ----------
    start : tuple of float
        Start pose (x [m], y [m], theta [rad]).
    word : str
        One letter per segment: ``L`` (left arc), ``S`` (straight), ``R``
        (right arc); may be empty.  L and R name the steering, whatever the
        direction of travel: reversing along ``L`` turns the heading clockwise.
    lengths : tuple of float
        Signed arc length of each segment [m], finite, one per letter:
        positive driven forward, negative driven in reverse.
    rho : float
        Turning radius of the arcs [m], > 0.

    ``end``, ``sample``, ``positions``, ``simplified``, ``cusps`` and the rest
    are :class:`._geometry.WordPath`'s.
    """

    start: tuple[float, float, float]
    word: str
    lengths: tuple[float, ...]
    rho: float

    @property
    def length(self) -> float:
        """Total arc length [m], forward and reverse: the sum of |lengths|."""
        return sum(abs(v) for v in self.lengths)

    @property
    def directions(self) -> tuple[int, ...]:
        """Direction of travel of each segment: +1 forward, -1 reverse.

        A zero-length segment takes the direction of the previous non-zero
        segment, or of the next one if none precedes it; +1 if all are zero.
        """
        own = [0 if v == 0.0 else (1 if v > 0.0 else -1) for v in self.lengths]
        out = list(own)
        last = 0
        for i, d in enumerate(own):
            if d:
                last = d
            else:
                out[i] = last
        nxt = 0
        for i in range(len(own) - 1, -1, -1):
            if own[i]:
                nxt = own[i]
            elif out[i] == 0:
                out[i] = nxt or 1
        return tuple(out)


#: An RSPath from parts the solvers have checked (:meth:`._geometry.WordPath._from_parts`).
_make_path = RSPath._from_parts


def _scaled(start, word, seg, rho) -> RSPath:
    return _make_path(start, word, tuple(v * rho for v in seg), rho)


# ---------------------------------------------------------------------------
# Pose to pose


def candidates(start, goal, rho) -> list[RSPath]:
    """Every Reeds-Shepp candidate path between two poses.

    Parameters
    ----------
    start, goal : sequence of float
        Poses (x [m], y [m], theta [rad]).
    rho : float
        Turning radius [m], > 0.

    Returns
    -------
    list of RSPath
        One path per closed-form solve that exists (at most 44, see the
        module docstring), shortest first; ties keep the order of
        ``FAMILY_WORDS`` (CSC, CCC, CCCC, CCSC, CCSCC).  Each keeps the full
        word of its family (3 to 5 letters), with zero-length segments where
        it degenerates.  Each ends at the goal up to float rounding.  The goal
        = start case is not special here: it gives zero-length words.

    Raises
    ------
    InvalidInput
        A pose is not three finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    rho = check_positive(rho, "rho", "m")
    paths = [_scaled(start, word, seg, rho) for word, seg, _ in _candidates(*relative(start, goal, rho))]
    paths.sort(key=lambda p: p.length)     # stable: ties keep the table order
    return paths


def _best(start, goal, rho):
    """(word, values [rho], length [rho]) of the shortest candidate; the first wins ties."""
    best = ("", (), math.inf)
    for cand in _candidates(*relative(start, goal, rho)):
        if cand[2] < best[2]:
            best = cand
    if best[2] == math.inf:
        raise _no_path(start, goal, rho)
    return best


def _no_path(start, goal, rho) -> NoPathFound:
    """The error of a pose pair without a solve (the 44 cover every pair: a bug if ever raised)."""
    return NoPathFound(f"no Reeds-Shepp path from {fmt_tuple(start)} to {fmt_tuple(goal)} (rho {rho:.6g} m)")


def shortest_path(start, goal, rho) -> RSPath:
    """The shortest Reeds-Shepp path between two poses.

    Parameters
    ----------
    start, goal : sequence of float
        Poses (x [m], y [m], theta [rad]).
    rho : float
        Turning radius [m], > 0.

    Returns
    -------
    RSPath
        The shortest of :func:`candidates`, simplified (zero-length segments
        dropped, equal neighbours merged), so e.g. a goal 1 m straight behind
        gives ``S`` with lengths (-1,).  The empty path (word "", lengths ())
        if the goal is closer than ``START_TOL_M`` [m] and ``START_TOL_RAD``
        [rad] to the start.

    Raises
    ------
    InvalidInput
        A pose is not three finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    rho = check_positive(rho, "rho", "m")
    if _is_start(start, goal):
        return _make_path(start, "", (), rho)
    word, seg, _ = _best(start, goal, rho)
    return _scaled(start, word, seg, rho).simplified()


def shortest_length(start, goal, rho) -> float:
    """Length of :func:`shortest_path` [m], without building any path.

    Parameters
    ----------
    start, goal : sequence of float
        Poses (x [m], y [m], theta [rad]).
    rho : float
        Turning radius [m], > 0.

    Returns
    -------
    float
        Shortest Reeds-Shepp distance [m] (forward and reverse lengths
        summed); 0 for a goal within the start tolerances.

    Raises
    ------
    InvalidInput
        A pose is not three finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    rho = check_positive(rho, "rho", "m")
    if _is_start(start, goal):
        return 0.0
    length = _min_length(*relative(start, goal, rho))
    if length == math.inf:
        raise _no_path(start, goal, rho)
    return length * rho


# ---------------------------------------------------------------------------
# Pose to point (any final heading).  Candidates in the start frame in units
# of rho, as (word, signed values); see shortest_path_to_point for why
# these suffice.


def _point_candidates(px: float, py: float) -> list:
    """(word, signed values [rho]) of every candidate path from the origin (heading +x) to (px, py)."""
    forward = list(_dubins_point_candidates(px, py))
    # Driven wholly in reverse: the forward problem from heading pi (the point
    # seen from there is (-px, -py)), mirrored: L and R swapped, values negated.
    reverse = [("".join(_MIRROR[ch] for ch in word), (-a, -b))
               for word, (a, b) in _dubins_point_candidates(-px, -py)]
    out = forward + reverse
    # The same circles and tangents with an arc driven the other way round its
    # circle: the CC words give C|C (a cusp between the arcs).
    for word, (a, b) in forward + reverse:
        firsts = (a, a - math.copysign(_TWO_PI, a)) if a != 0.0 else (a,)
        if word[1] == "S":
            out.extend((word, (a2, b)) for a2 in firsts[1:])
        else:
            seconds = (b, b - math.copysign(_TWO_PI, b)) if b != 0.0 else (b,)
            out.extend((word, (a2, b2)) for a2 in firsts for b2 in seconds
                       if a2 != a or b2 != b)
    # C|C(pi/2)S: an arc on a start circle (centre O, steering k) to the point
    # Q where it touches a circle of the other steering (centre M = O + 2 u,
    # u a unit vector), a quarter turn on that circle, then a straight along
    # u.  The straight's line lies 1 from M and parallel to OM, so it passes
    # through the point iff OM's line passes 1 from the point: u is a tangent
    # direction from O to the unit circle about the point (4 solutions).
    for k in (1.0, -1.0):
        wx, wy = px, py - k
        dist = math.hypot(wx, wy)
        if dist < 1.0:
            continue
        phi = math.atan2(wy, wx)
        g = math.asin(1.0 / dist)
        first_letter, second_letter = ("LR" if k > 0.0 else "RL")
        word = first_letter + second_letter + "S"
        for delta, sigma in ((g, -1.0), (_PI - g, -1.0), (-g, 1.0), (g - _PI, 1.0)):
            # delta = phi - angle(u); sin(delta) = -sigma / dist says which
            # quarter turn (sigma: +1 counter-clockwise about M) ends on the line.
            alpha = phi - delta
            ux, uy = math.cos(alpha), math.sin(alpha)
            mx, my = 2.0 * ux, k + 2.0 * uy
            # End of the quarter turn: M + R(sigma pi/2)(-u).
            qx, qy = mx + sigma * uy, my - sigma * ux
            heading = alpha + k * _HALF_PI + sigma * _HALF_PI
            straight = (px - qx) * math.cos(heading) + (py - qy) * math.sin(heading)
            # A quarter turn counter-clockwise is forward on L, reverse on R.
            quarter = sigma * -k * _HALF_PI
            arc = (k * alpha + _HALF_PI) % _TWO_PI      # forward arc from the start to Q
            out.append((word, (arc, quarter, straight)))
            if arc != 0.0:
                out.append((word, (arc - _TWO_PI, quarter, straight)))
    return out


def _best_to_point(start, point, rho):
    """(word, values [rho] snapped, length [rho]) of the shortest path to the point; first wins ties."""
    if math.hypot(point[0] - start[0], point[1] - start[1]) < START_TOL_M:
        return "", (), 0.0
    px, py, _ = relative(start, (point[0], point[1], start[2]), rho)
    best = ("", (), math.inf)
    for word, seg in _point_candidates(px, py):
        total = _seg_length(seg)
        if total < best[2]:
            best = (word, seg, total)
    word, seg, total = best
    if total == math.inf:
        raise _no_path(start, point, rho)
    return word, tuple(0.0 if -_ZERO <= v <= _ZERO else v for v in seg), total


def shortest_path_to_point(start, point, rho) -> RSPath:
    """The shortest Reeds-Shepp path from a pose to a point, any final heading.

    Parameters
    ----------
    start : sequence of float
        Start pose (x [m], y [m], theta [rad]).
    point : sequence of float
        Target position (x [m], y [m]).
    rho : float
        Turning radius [m], > 0.

    Returns
    -------
    RSPath
        Simplified path ending at the point (to float rounding): of type CS,
        C|C or C|C(pi/2)S (an arc, a cusp, a quarter turn the other way, a
        straight), each forward or reverse, or a degenerate form of them (C,
        S, CC); empty if the point is closer than ``START_TOL_M`` [m] to the
        start.  The point is reached to ~1e-12 rho: the Dubins candidates
        snap points within ~1e-13 rho of a turning circle onto it.

    Notes
    -----
    Closed form, from a characterisation derived for this module (not taken
    from a published theorem).  By the maximum principle, with the heading
    free at the end the adjoint of the heading vanishes there, so the path
    ends on the switching line of the Reeds-Shepp extremal; going through the
    48 Reeds-Shepp words (every optimal path to a point is an optimal path to
    its own end pose), this leaves CS, C|C and C|C(pi/2)S and their
    degenerate forms, and also CC(u)|C(u), C|C(u)C(u)|C(u), C|C(pi)|C(pi/2),
    CSC(pi/2)|C(pi/2) and C|C(pi/2)SC(pi/2)|C(pi/2).  The last two are never
    shorter: their C(pi/2)|C(pi/2) tail moves the end 2 rho along the
    straight's line at a cost of pi rho.  The first three are not generated:
    against a numeric minimisation of the Reeds-Shepp length over the final
    heading (a 5 deg scan refined by golden section) on 4.3e4 random points
    within 0.01 to 15 rho they never won, and the closed form was never more
    than 1e-12 rho longer.  The tests repeat that check with a 0.1 deg scan.

    Candidates, at most 56: the forward Dubins paths to the point
    (:func:`.dubins.shortest_path_to_point`'s CS and CC
    candidates), the same driven wholly in reverse (the forward problem from
    heading theta + pi, mirrored), both with their arcs also driven the other
    way round their circles (which makes C|C out of CC), and the 16
    C|C(pi/2)S paths (two start circles, four tangents, the first arc either
    way).  All of them reach the point; the shortest is returned, the forward
    Dubins path winning ties.

    Raises
    ------
    InvalidInput
        The pose or point is not finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    point = check_point(point, "point")
    rho = check_positive(rho, "rho", "m")
    word, seg, _ = _best_to_point(start, point, rho)
    return _scaled(start, word, seg, rho).simplified()


def shortest_length_to_point(start, point, rho) -> float:
    """Length of :func:`shortest_path_to_point` [m], without building it.

    Parameters
    ----------
    start : sequence of float
        Start pose (x [m], y [m], theta [rad]).
    point : sequence of float
        Target position (x [m], y [m]).
    rho : float
        Turning radius [m], > 0.

    Returns
    -------
    float
        Shortest Reeds-Shepp distance to the point [m], any final heading.

    Raises
    ------
    InvalidInput
        The pose or point is not finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    point = check_point(point, "point")
    rho = check_positive(rho, "rho", "m")
    return _best_to_point(start, point, rho)[2] * rho
