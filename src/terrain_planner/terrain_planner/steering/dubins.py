"""Exact Dubins steering: shortest forward-only paths of bounded curvature.

A Dubins car drives forward only and turns with radius at least rho.  Between
two poses the shortest path is one of six words of at most three segments
(Dubins 1957; Shkel & Lumelsky 2001)::

    LSL  RSR  LSR  RSL  RLR  LRL

with L a left arc (+1), R a right arc (-1) and S a straight (0), the
steering signs of :mod:`terrain_planner.steering`.  From a pose to a point with
any final heading (the relaxed problem of Bui, Soueres, Boissonnat & Laumond
1994) the shortest path is of type CS or CC: ``LS``, ``RS``, ``LR`` or ``RL``,
possibly degenerate (``S``, ``L``, ``R`` or the empty path).

Every word is solved in closed form from the geometry of the turning circles,
in the frame of the start pose and in units of rho: the start sits at the
origin heading along +x, its left circle is centred at (0, 1) and its right
circle at (0, -1).  The scalar solvers use :mod:`math` on plain floats only;
only sampling (shared with Reeds-Shepp paths, in :mod:`._geometry`) uses numpy.

Tolerances
----------
Float noise at exact degeneracies is snapped, so that e.g. a goal straight
ahead gives ``S`` and not a full loop: an arc within ``_ANG_EPS`` (1e-11 rad)
of 0 or of a full turn becomes 0, end circles whose centres are within
``_LEN_EPS`` (1e-12 rho) coincide, and circles tangent, or a point on a
circle, to a relative ``_SQ_EPS`` (1e-13) count as exactly so.  The end pose of
a returned path matches the requested goal to about 1e-11 (rho + path length)
[m] at worst, in practice to float rounding; the tests hold it to 1e-9.

Headings are in radians, counter-clockwise from +x.  Headings along a path
(``end``, ``sample``) are continuous, not wrapped: the start heading plus the
signed turning, so compare them with a goal through
:func:`terrain_planner.steering.wrap_angle`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..errors import NoPathFound, fmt_tuple
from ._geometry import (ANGLE_EPS as _ANG_EPS, HALF_PI as _HALF_PI, TWO_PI as _TWO_PI, WordPath, check_point,
                        check_pose, check_positive, mod2pi, relative)

__all__ = ["DubinsPath", "WORDS", "candidates", "point_candidates", "shortest_path", "shortest_length",
           "shortest_path_to_point", "shortest_length_to_point"]

#: The six pose-to-pose words, in the order ties are broken.
WORDS = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")

#: Circles whose centres are closer than this coincide [rho].
_LEN_EPS = 1e-12
#: Relative tolerance of tangency tests on squares and cosines.  Kept at float
#: noise: near a tangency the square root turns a gap eps into an angle
#: sqrt(eps), so a looser snap could pick an arc on the wrong side.
_SQ_EPS = 1e-13


@dataclass(frozen=True)
class DubinsPath(WordPath):
    """A forward-only path of arcs of radius rho and straights (a :class:`.SteeringPath`).

    Parameters
    ----------
    start : tuple of float
        Start pose (x [m], y [m], theta [rad]).
    word : str
        One letter per segment: ``L`` (left arc), ``S`` (straight), ``R``
        (right arc); may be empty.
    lengths : tuple of float
        Arc length of each segment [m], finite and >= 0, one per letter.
    rho : float
        Turning radius of the arcs [m], > 0.

    ``end``, ``sample``, ``positions``, ``simplified`` and the rest are
    :class:`._geometry.WordPath`'s; ``reverse_length`` and ``cusps`` are 0.
    """

    start: tuple[float, float, float]
    word: str
    lengths: tuple[float, ...]
    rho: float
    signed: ClassVar[bool] = False

    @property
    def length(self) -> float:
        """Total arc length [m]."""
        return sum(self.lengths)


#: A DubinsPath from parts the solvers have checked (:meth:`._geometry.WordPath._from_parts`).
_make_path = DubinsPath._from_parts


# ---------------------------------------------------------------------------
# Pose to pose.  All six words are solved in one function (the hot path: plain
# floats, no calls but math's) from the goal in the start frame in units of
# rho: (gx, gy) and the relative heading gt.  Arcs come out as angles [rad],
# straights in rho.  Every "x % 2pi, then snap" below is mod2pi inlined.


def _solve_words(gx: float, gy: float, gt: float) -> tuple:
    """Segment lengths [rho] of LSL, RSR, LSR, RSL, RLR, LRL (None: infeasible)."""
    tp, lo, hi = _TWO_PI, _ANG_EPS, _TWO_PI - _ANG_EPS
    atan2 = math.atan2
    cg, sg = math.cos(gt), math.sin(gt)
    # Centres of the goal's circles minus the start's: left-left, right-right,
    # left(start)-right(goal), right(start)-left(goal).
    llx, lly = gx - sg, gy + cg - 1.0
    rrx, rry = gx + sg, gy - cg + 1.0
    lrx, lry = gx + sg, gy - cg - 1.0
    rlx, rly = gx - sg, gy + cg + 1.0

    # LSL / RSR: outer tangent, parallel to the line of centres.  Coincident
    # circles take direction 0: any works, and 0 avoids a spurious full loop.
    d2 = llx * llx + lly * lly
    if d2 > _LEN_EPS * _LEN_EPS:
        p, psi = math.sqrt(d2), atan2(lly, llx)
    else:
        p = psi = 0.0
    t = psi % tp
    if t < lo or t > hi:
        t = 0.0
    q = (gt - psi) % tp
    if q < lo or q > hi:
        q = 0.0
    lsl = (t, p, q)

    d2 = rrx * rrx + rry * rry
    if d2 > _LEN_EPS * _LEN_EPS:
        p, psi = math.sqrt(d2), atan2(rry, rrx)
    else:
        p = psi = 0.0
    t = -psi % tp
    if t < lo or t > hi:
        t = 0.0
    q = (psi - gt) % tp
    if q < lo or q > hi:
        q = 0.0
    rsr = (t, p, q)

    # LSR / RSL: inner tangent.  Centre offset D = p u +- 2 n with n = u turned
    # -90 deg, so |D|^2 = p^2 + 4 and angle(D) = psi -+ atan2(2, p).
    lsr = rsl = None
    dlr2 = lrx * lrx + lry * lry
    p2 = dlr2 - 4.0
    if p2 >= -_SQ_EPS:
        # Near-tangent circles: sqrt would blow 1e-16 noise up to 1e-8.
        p = math.sqrt(p2) if p2 > _SQ_EPS else 0.0
        psi = atan2(lry, lrx) + atan2(2.0, p)
        t = psi % tp
        if t < lo or t > hi:
            t = 0.0
        q = (psi - gt) % tp
        if q < lo or q > hi:
            q = 0.0
        lsr = (t, p, q)
    p2 = rlx * rlx + rly * rly - 4.0
    if p2 >= -_SQ_EPS:
        p = math.sqrt(p2) if p2 > _SQ_EPS else 0.0
        psi = atan2(rly, rlx) - atan2(2.0, p)
        t = -psi % tp
        if t < lo or t > hi:
            t = 0.0
        q = (gt - psi) % tp
        if q < lo or q > hi:
            q = 0.0
        rsl = (t, p, q)

    # RLR / LRL: the middle circle touches both end circles, so its centre is
    # 2 from each: seen from the first centre it lies at angle a = phi + s beta
    # (phi: direction of the centre line, cos beta = d / 4), and the last
    # centre lies at b = phi - s beta from it.  Both signs s give a valid path;
    # the shorter is kept (Dubins: the optimum has its middle arc > pi, but
    # near coincident circles float noise can favour the other).
    rlr = lrl = None
    d2 = rrx * rrx + rry * rry
    if d2 <= 16.0 * (1.0 + _SQ_EPS):
        d = math.sqrt(d2)
        phi = atan2(rry, rrx) if d > _LEN_EPS else 0.0
        beta = math.acos(0.25 * d) if d < 4.0 * (1.0 - _SQ_EPS) else 0.0
        for s in (-1.0, 1.0):
            a = phi + s * beta
            t = (_HALF_PI - a) % tp
            if t < lo or t > hi:
                t = 0.0
            p = (math.pi - 2.0 * s * beta) % tp
            if p < lo or p > hi:
                p = 0.0
            q = (phi - s * beta + _HALF_PI - gt) % tp
            if q < lo or q > hi:
                q = 0.0
            if rlr is None or t + p + q < rlr[0] + rlr[1] + rlr[2]:
                rlr = (t, p, q)
    d2 = llx * llx + lly * lly
    if d2 <= 16.0 * (1.0 + _SQ_EPS):
        d = math.sqrt(d2)
        phi = atan2(lly, llx) if d > _LEN_EPS else 0.0
        beta = math.acos(0.25 * d) if d < 4.0 * (1.0 - _SQ_EPS) else 0.0
        for s in (1.0, -1.0):
            a = phi + s * beta
            t = (a + _HALF_PI) % tp
            if t < lo or t > hi:
                t = 0.0
            p = (math.pi + 2.0 * s * beta) % tp
            if p < lo or p > hi:
                p = 0.0
            q = (gt - phi + s * beta + _HALF_PI) % tp
            if q < lo or q > hi:
                q = 0.0
            if lrl is None or t + p + q < lrl[0] + lrl[1] + lrl[2]:
                lrl = (t, p, q)
    return lsl, rsr, lsr, rsl, rlr, lrl


def _best_word(start, goal, rho):
    """(word, lengths [rho], total [rho]) of the shortest word; first wins ties."""
    gx, gy, gt = relative(start, goal, rho)
    turn = gt % _TWO_PI
    if abs(gx) <= _LEN_EPS and abs(gy) <= _LEN_EPS and min(turn, _TWO_PI - turn) <= _ANG_EPS:
        # The goal is the start, within the snapping tolerances: the empty path, not a loop that
        # float noise in the heading would ask for.
        return "LSL", (0.0, 0.0, 0.0), 0.0
    best_word, best, best_len = "", None, math.inf
    for word, seg in zip(WORDS, _solve_words(gx, gy, gt)):
        if seg is not None:
            total = seg[0] + seg[1] + seg[2]
            if total < best_len:
                best_word, best, best_len = word, seg, total
    if best is None:
        raise NoPathFound(f"no Dubins path from {fmt_tuple(start)} to {fmt_tuple(goal)} (rho {rho:.6g} m)")
    return best_word, best, best_len


def candidates(start, goal, rho) -> list[DubinsPath]:
    """Every feasible Dubins word between two poses, shortest first.

    Parameters
    ----------
    start, goal : sequence of float
        Poses (x [m], y [m], theta [rad]).
    rho : float
        Minimum turning radius [m], > 0.

    Returns
    -------
    list of DubinsPath
        One path per feasible word, shortest first, ties in the order LSL,
        RSR, LSR, RSL, RLR, LRL; each keeps its three letters even when a
        segment has length 0.
        LSL and RSR are always feasible; LSR/RSL need the circles apart,
        RLR/LRL need them close.  Of the two CCC paths of a word the shorter
        is returned.

    Raises
    ------
    InvalidInput
        A pose is not three finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    rho = check_positive(rho, "rho", "m")
    paths = [_make_path(start, word, (seg[0] * rho, seg[1] * rho, seg[2] * rho), rho)
             for word, seg in zip(WORDS, _solve_words(*relative(start, goal, rho)))
             if seg is not None]
    paths.sort(key=_length)     # stable: ties keep the order of WORDS
    return paths


def _length(path: DubinsPath) -> float:
    return path.length


def shortest_path(start, goal, rho) -> DubinsPath:
    """The shortest forward path of turning radius >= rho between two poses.

    Parameters
    ----------
    start, goal : sequence of float
        Poses (x [m], y [m], theta [rad]).
    rho : float
        Minimum turning radius [m], > 0.

    Returns
    -------
    DubinsPath
        The shortest of :func:`candidates`, simplified (zero-length segments
        dropped), so its word may be e.g. ``LSL``, ``LS``, ``L``, ``S`` or
        empty (goal = start).  Ties go to the earlier word of ``WORDS``.

    Raises
    ------
    InvalidInput
        A pose is not three finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    rho = check_positive(rho, "rho", "m")
    word, seg, _ = _best_word(start, goal, rho)
    return _simple_path(start, word, seg, rho)


def shortest_length(start, goal, rho) -> float:
    """Length of :func:`shortest_path` [m], without building the path.

    Parameters
    ----------
    start, goal : sequence of float
        Poses (x [m], y [m], theta [rad]).
    rho : float
        Minimum turning radius [m], > 0.

    Returns
    -------
    float
        Shortest Dubins distance [m].
    """
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    rho = check_positive(rho, "rho", "m")
    return _best_word(start, goal, rho)[2] * rho


def _simple_path(start, word, seg, rho) -> DubinsPath:
    """A DubinsPath of `word` with lengths `seg` [rho], zero segments dropped."""
    if len(seg) == 3 and seg[0] and seg[1] and seg[2]:   # the common case, fast
        return _make_path(start, word, (seg[0] * rho, seg[1] * rho, seg[2] * rho), rho)
    letters = []
    lengths = []
    for letter, value in zip(word, seg):
        if value > 0.0:
            # A zero middle segment (LSL with p = 0, RLR with a zero middle
            # arc) leaves two arcs on one circle: merge them into one.
            if letters and letters[-1] == letter:
                lengths[-1] += value * rho
            else:
                letters.append(letter)
                lengths.append(value * rho)
    return _make_path(start, "".join(letters), tuple(lengths), rho)


# ---------------------------------------------------------------------------
# Pose to point (any final heading).  Solvers take the point in the start
# frame in units of rho and return (word, lengths in rho) candidates.


def point_candidates(px: float, py: float):
    """(word, lengths [rho]) of every forward candidate from the origin (heading +x) to the point
    (px, py) [rho]: the CS and CC words of Bui et al. that exist there."""
    # LS / RS: tangent from the point to the left / right circle.  The centre
    # offset V = p u -+ n (n = u turned -90 deg), so angle(V) = psi -+ atan2(1, p).
    for steer, cy in ((1.0, 1.0), (-1.0, -1.0)):
        vx, vy = px, py - cy
        p2 = vx * vx + vy * vy - 1.0
        if p2 >= -_SQ_EPS:
            # A point on the circle up to noise: a pure arc, not a 1e-8 straight.
            p = math.sqrt(p2) if p2 > _SQ_EPS else 0.0
            psi = math.atan2(vy, vx) + steer * math.atan2(1.0, p)
            yield ("LS" if steer > 0 else "RS"), (mod2pi(steer * psi), p)
    # LR / RL: the second circle touches the first (centres 2 apart) and passes
    # through the point (its centre 1 from it): two circle intersections.
    for steer, cy in ((1.0, 1.0), (-1.0, -1.0)):
        vx, vy = px, py - cy
        r = math.hypot(vx, vy)
        if r < 1.0 - _SQ_EPS or r > 3.0 + _SQ_EPS:
            continue   # inside the first circle or beyond reach: cos_g > 1
        # Law of cosines in the triangle first centre, middle centre, point.
        cos_g = (3.0 + r * r) / (4.0 * r)
        gamma = math.acos(cos_g) if cos_g < 1.0 - _SQ_EPS else 0.0
        phi = math.atan2(vy, vx)
        for sign in (1.0, -1.0):
            a = phi + sign * gamma          # first centre -> middle centre
            mx = 2.0 * math.cos(a)
            my = cy + 2.0 * math.sin(a)
            c = math.atan2(py - my, px - mx)  # middle centre -> point
            if steer > 0:
                # Left start arc ends heading a + pi/2; on the right circle the
                # heading at the point is c - pi/2.
                yield "LR", (mod2pi(a + _HALF_PI), mod2pi(a - c + math.pi))
            else:
                yield "RL", (mod2pi(_HALF_PI - a), mod2pi(c - a + math.pi))
            if gamma == 0.0:
                break   # both intersections coincide


def _best_to_point(start, point, rho):
    x0, y0, t0 = start
    c, s = math.cos(t0), math.sin(t0)
    dx = (point[0] - x0) / rho
    dy = (point[1] - y0) / rho
    px, py = c * dx + s * dy, c * dy - s * dx
    best_word, best, best_len = "", (), math.inf
    for word, seg in point_candidates(px, py):
        total = seg[0] + seg[1]
        if total < best_len:
            best_word, best, best_len = word, seg, total
    if best_len == math.inf:
        raise NoPathFound(f"no Dubins path from {fmt_tuple(start)} to the point {fmt_tuple(point)} "
                          f"(rho {rho:.6g} m)")
    return best_word, best, best_len


def shortest_path_to_point(start, point, rho) -> DubinsPath:
    """The shortest forward path from a pose to a point, any final heading.

    Parameters
    ----------
    start : sequence of float
        Start pose (x [m], y [m], theta [rad]).
    point : sequence of float
        Target position (x [m], y [m]).
    rho : float
        Minimum turning radius [m], > 0.

    Returns
    -------
    DubinsPath
        Simplified path of type ``LS``, ``RS``, ``LR`` or ``RL`` or a
        degenerate form of them (``S``, ``L``, ``R``; empty when the point is
        the start).  A point inside the left turning circle has no ``LS``
        path and usually gets ``RS`` or ``RL``; one inside the right circle
        mirrors that.  Closed form: the best of at most six candidates.

    Raises
    ------
    InvalidInput
        The pose or point is not finite numbers, or rho is not finite and > 0.
    """
    start = check_pose(start, "start")
    point = check_point(point, "point")
    rho = check_positive(rho, "rho", "m")
    word, seg, _ = _best_to_point(start, point, rho)
    return _simple_path(start, word, seg, rho)


def shortest_length_to_point(start, point, rho) -> float:
    """Length of :func:`shortest_path_to_point` [m], without building the path.

    Parameters
    ----------
    start : sequence of float
        Start pose (x [m], y [m], theta [rad]).
    point : sequence of float
        Target position (x [m], y [m]).
    rho : float
        Minimum turning radius [m], > 0.

    Returns
    -------
    float
        Shortest distance to the point [m].
    """
    start = check_pose(start, "start")
    point = check_point(point, "point")
    rho = check_positive(rho, "rho", "m")
    return _best_to_point(start, point, rho)[2] * rho
