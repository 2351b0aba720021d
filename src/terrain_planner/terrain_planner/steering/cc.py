"""Continuous-curvature (CC) steering for a forward-only car, after Fraichard and Scheuer.

A Dubins path jumps from zero to full curvature where an arc meets a straight; a real
vehicle cannot turn its steering wheel infinitely fast.  The paths built here are G2:
the curvature kappa(s) is continuous, ``|kappa| <= kappa_max`` and
``|dkappa/ds| <= sigma_max``.  They follow T. Fraichard and A. Scheuer, "From Reeds and
Shepp's to continuous-curvature paths", IEEE Trans. Robotics 20(6), 2004, in the
forward-only ("CC-Dubins") form.  They are exact (they reach the goal pose up to rounding)
but not optimal: the shortest G2 path is not known in closed form.

Conventions: poses are ``(x [m], y [m], theta [rad])``, theta counter-clockwise from +x;
curvature is positive to the left; arc length s [m]; sharpness sigma = dkappa/ds [1/m^2].

Building block: the CC turn
---------------------------
A CC turn of deflection ``delta`` [rad] starts and ends at curvature 0:

* ``delta >= delta_min = kappa^2 / sigma`` (regular turn): a clothoid from 0 up to
  kappa at sharpness sigma (length kappa/sigma, deflection delta_min/2), a circular arc at
  kappa (deflection ``delta - delta_min``), and the mirror clothoid back to 0;
* ``0 < delta < delta_min`` (elementary turn): two symmetric clothoids, 0 -> kappa' -> 0,
  each of deflection delta/2.  Their sharpness sigma' is *not* sigma: it is chosen, as in
  Fraichard-Scheuer, so that the turn starts and ends on the same CC circle as a regular
  turn (see below).  It satisfies ``sigma' <= sigma`` and hence
  ``kappa' = sqrt(sigma' delta) <= kappa`` (checked numerically on a dense grid for every
  ``kappa^2/sigma <= pi``; it grows monotonically from 0 at delta = 0 to sigma at
  delta = delta_min, where the elementary turn becomes the regular one);
* ``delta = 0``: a straight of length ``2 R_Omega sin(mu)``.

So the turn's length is continuous in delta, and every turn, whatever its deflection,
links two configurations of one circle.  Let (x_i, y_i, theta_i) be the end of the first
clothoid started at the origin with heading 0, and ``Omega = (x_i - sin(theta_i)/kappa,
y_i + cos(theta_i)/kappa)`` the centre of its osculating circle there.  Then:

* ``R_Omega = |Omega|`` is the radius of the *CC circle* of the turn, centred on Omega;
* ``mu = atan2(x_Omega, y_Omega)`` is the angle between the start heading and the
  tangent to the CC circle at the start (the turn starts heading mu *into* the circle and
  ends heading mu *out of* it).

For a left turn starting at pose q, the CC circle's centre is q's frame point
``(x_Omega, +y_Omega)``; a left turn *ending* at q has its centre at ``(-x_Omega, +y_Omega)``
in q's frame (right turns: ``y_Omega -> -y_Omega``).  These depend only on
(kappa, sigma) and are computed once and cached (:func:`cc_turn_geometry`).

Peak-curvature clamp: the construction above needs the single clothoid to deflect at most
pi/2, i.e. ``kappa^2/sigma <= pi``; beyond about 4.55 the elementary turns would need a
sharpness above sigma.  When ``kappa_max^2/sigma_max > pi`` the turns therefore peak at
``kappa = sqrt(pi sigma_max) < kappa_max`` instead: still feasible, only less tight.  For
the TXT-1 (kappa_max = 1.7495 /m) this happens for sigma_max < 0.974 /m^2.

Words
-----
:func:`candidates` returns, when they exist: LSL, RSR (the straight needs centre distance
``d >= 2 R_Omega sin(mu)``), LSR, RSL (``d >= 2 R_Omega``), LRL and RLR with both
middle-circle choices (``d <= 4 R_Omega``), and the special words "" (goal = start),
"S" (goal straight ahead with the same heading), "L"/"R" (goal on the end of a single
CC turn).  Each turn may have any deflection in [0, 2 pi).  Not covered: words of four or
more pieces, and paths better than these six (the true G2 optimum).  The special words use
tolerances of 1e-10 m and 1e-10 rad; turn deflections within 1e-11 rad of 0 or 2 pi are 0.

Known gap: a short S-bend whose Dubins LSR/RSL circles are between 2 rho and 2 R_Omega
apart has no CC-LSR/RSL (R_Omega > rho = 1/kappa_max), so the CC path takes another word,
often with a loop.  On random pose pairs with the TXT-1 curvature, 0.3 % of the pairs get
a path over 1.5 times the Dubins length at sigma_max = 20 /m^2 (2 % at 5 /m^2); the share
vanishes as sigma_max grows.  Every returned path is still exact and feasible.

Segments
--------
A path is a tuple of :class:`Clothoid` ``(kappa0, sigma, length)``, :class:`Arc`
``(kappa, length)`` and :class:`Straight` ``(length)``; positions come from the Fresnel
integrals in closed form (``scipy.special.fresnel``), never from step-by-step integration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Union

import numpy as np
from scipy.special import fresnel

from ..errors import InvalidInput, NoPathFound, fmt_tuple
from ..kernels.sampling import sample_segments
from ._geometry import (TWO_PI as _TWO_PI, Samples, check_number, check_point, check_pose,
                        check_positive, mod2pi, wrap_angle)

__all__ = [
    "Arc", "CCPath", "CCTurnGeometry", "Clothoid", "Segment", "Straight", "candidates", "shortest_path",
    "shortest_length", "shortest_path_to_point", "shortest_length_to_point", "cc_turn", "cc_turn_geometry",
    "cc_turn_length", "MAX_DELTA_MIN",
]

_SQRT_PI = math.sqrt(math.pi)

#: Largest ``kappa^2/sigma`` [rad] (the deflection of a turn made of two full clothoids)
#: used for the CC turns; above it the peak curvature is lowered (module docstring).
MAX_DELTA_MIN = math.pi

#: Tolerances of the special words "" / "S" / "T": position [m] and heading [rad].
_SPECIAL_POS_EPS = 1e-10
_SPECIAL_HEADING_EPS = 1e-10


# --------------------------------------------------------------------------- Fresnel

def _fresnel_xy_scalar(u: float, sigma: float) -> tuple[float, float]:
    """Position after arc length ``u`` along a clothoid with curvature 0 at u = 0.

    Parameters
    ----------
    u : float
        Signed arc length from the zero-curvature point [m].
    sigma : float
        Sharpness [1/m^2], non-zero; heading ``theta(u) = sigma u^2 / 2`` [rad].

    Returns
    -------
    x, y : float
        ``int_0^u (cos, sin)(sigma t^2 / 2) dt`` [m], in the frame where heading is 0
        at zero curvature: ``sqrt(pi/|sigma|) (C(z), sgn(sigma) S(z))`` with
        ``z = u / sqrt(pi/|sigma|)`` and C, S the Fresnel integrals of scipy.
    """
    if u == 0.0:
        return 0.0, 0.0
    a = math.sqrt(math.pi / abs(sigma))
    s_int, c_int = fresnel(u / a)
    return a * float(c_int), math.copysign(a, sigma) * float(s_int)


# --------------------------------------------------------------------------- segments

@dataclass(frozen=True)
class Straight:
    """A straight line segment.

    Parameters
    ----------
    length : float
        Arc length [m], >= 0.
    """

    length: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.length) and self.length >= 0.0):
            raise InvalidInput(f"Straight.length must be finite and >= 0 m, got {self.length!r}")

    kappa_start = property(lambda self: 0.0, doc="Curvature at the start [1/m].")
    kappa_end = property(lambda self: 0.0, doc="Curvature at the end [1/m].")
    sharpness = property(lambda self: 0.0, doc="dkappa/ds [1/m^2].")
    deflection = property(lambda self: 0.0, doc="Heading change [rad].")

    def advance(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """Pose at the end of the segment when started at ``pose`` [m, m, rad]."""
        x, y, th = pose
        return x + self.length * math.cos(th), y + self.length * math.sin(th), th


@dataclass(frozen=True)
class Arc:
    """A circular arc of constant curvature.

    Parameters
    ----------
    kappa : float
        Curvature [1/m], non-zero, > 0 turning left.
    length : float
        Arc length [m], >= 0.
    """

    kappa: float
    length: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.kappa) and self.kappa != 0.0):
            raise InvalidInput(f"Arc.kappa must be finite and non-zero, got {self.kappa!r}")
        if not (math.isfinite(self.length) and self.length >= 0.0):
            raise InvalidInput(f"Arc.length must be finite and >= 0 m, got {self.length!r}")

    kappa_start = property(lambda self: self.kappa, doc="Curvature at the start [1/m].")
    kappa_end = property(lambda self: self.kappa, doc="Curvature at the end [1/m].")
    sharpness = property(lambda self: 0.0, doc="dkappa/ds [1/m^2].")
    deflection = property(lambda self: self.kappa * self.length, doc="Heading change [rad].")

    def advance(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """Pose at the end of the segment when started at ``pose`` [m, m, rad]."""
        x, y, th = pose
        half = 0.5 * self.kappa * self.length
        chord = 2.0 * math.sin(half) / self.kappa
        return (x + chord * math.cos(th + half), y + chord * math.sin(th + half),
                th + 2.0 * half)


@dataclass(frozen=True)
class Clothoid:
    """A clothoid: curvature linear in arc length, ``kappa(s) = kappa0 + sigma s``.

    Parameters
    ----------
    kappa0 : float
        Curvature at the start [1/m].
    sigma : float
        Sharpness dkappa/ds [1/m^2], non-zero.
    length : float
        Arc length [m], >= 0.

    Notes
    -----
    Positions are closed form: with ``a = kappa0/sigma`` the heading is
    ``theta0 - sigma a^2/2 + sigma (s + a)^2 / 2``, so the position is the Fresnel
    clothoid from its zero-curvature point, between ``u = a`` and ``u = a + s``.  The
    clothoids of CC turns have ``a = 0`` (rising) or ``a = -length`` (falling to 0);
    for ``|a|`` much larger than the length the difference loses precision.
    """

    kappa0: float
    sigma: float
    length: float

    def __post_init__(self) -> None:
        if not math.isfinite(self.kappa0):
            raise InvalidInput(f"Clothoid.kappa0 must be finite, got {self.kappa0!r}")
        if not (math.isfinite(self.sigma) and self.sigma != 0.0):
            raise InvalidInput(f"Clothoid.sigma must be finite and non-zero, got {self.sigma!r}")
        if not (math.isfinite(self.length) and self.length >= 0.0):
            raise InvalidInput(f"Clothoid.length must be finite and >= 0 m, got {self.length!r}")

    kappa_start = property(lambda self: self.kappa0, doc="Curvature at the start [1/m].")
    kappa_end = property(lambda self: self.kappa0 + self.sigma * self.length,
                         doc="Curvature at the end [1/m].")
    sharpness = property(lambda self: self.sigma, doc="dkappa/ds [1/m^2].")
    deflection = property(
        lambda self: self.length * (self.kappa0 + 0.5 * self.sigma * self.length),
        doc="Heading change [rad].")

    def advance(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """Pose at the end of the segment when started at ``pose`` [m, m, rad]."""
        x, y, th = pose
        lx, ly = _clothoid_end(self.kappa0, self.sigma, self.length)
        c, n = math.cos(th), math.sin(th)
        return x + c * lx - n * ly, y + n * lx + c * ly, th + self.deflection


@lru_cache(maxsize=4096)
def _clothoid_end(kappa0: float, sigma: float, length: float) -> tuple[float, float]:
    """End position [m] of a clothoid started at the origin with heading 0 (cached:
    the clothoids of regular CC turns repeat from call to call)."""
    a = kappa0 / sigma
    if a == 0.0:
        return _fresnel_xy_scalar(length, sigma)
    x1, y1 = _fresnel_xy_scalar(length + a, sigma)
    x0, y0 = _fresnel_xy_scalar(a, sigma)
    phi = -0.5 * sigma * a * a                   # heading at the zero-curvature point
    c, n = math.cos(phi), math.sin(phi)
    return c * (x1 - x0) - n * (y1 - y0), n * (x1 - x0) + c * (y1 - y0)


Segment = Union[Clothoid, Arc, Straight]
_SEGMENT_TYPES = (Clothoid, Arc, Straight)


# --------------------------------------------------------------------------- the path

@dataclass(frozen=True)
class CCPath:
    """A forward G2 path: clothoids, arcs and straights joined with continuous curvature.

    Parameters
    ----------
    start : tuple of float
        Start pose (x [m], y [m], theta [rad]).
    segments : tuple of Clothoid, Arc, Straight
        The pieces in driving order (empty: the path of length 0 at ``start``).
    kappa_max : float
        Curvature bound the path was built for [1/m].
    sigma_max : float
        Sharpness bound the path was built for [1/m^2].
    word : str
        Name of the word, e.g. "LSR", "LRL", "S", "L" or "" (informative only).

    Notes
    -----
    Headings are not wrapped: along the path and at :attr:`end` they are
    ``start[2]`` plus the signed turning so far, so compare headings modulo 2 pi.
    """

    start: tuple[float, float, float]
    segments: tuple[Segment, ...]
    kappa_max: float
    sigma_max: float
    word: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", check_pose(self.start, "CCPath.start"))
        check_positive(self.kappa_max, "kappa_max", "1/m")
        check_positive(self.sigma_max, "sigma_max", "1/m^2")
        segments = tuple(self.segments)
        for i, seg in enumerate(segments):
            if not isinstance(seg, _SEGMENT_TYPES):
                raise InvalidInput(f"CCPath.segments[{i}] must be a Clothoid, Arc or "
                                   f"Straight, got {type(seg).__name__}")
        object.__setattr__(self, "segments", segments)

    @cached_property
    def length(self) -> float:
        """Total arc length [m]."""
        return math.fsum(seg.length for seg in self.segments)

    @cached_property
    def junctions(self) -> tuple[tuple[float, float, float], ...]:
        """Poses at the start of each segment and at the end, closed form [m, m, rad]."""
        poses = [self.start]
        for seg in self.segments:
            poses.append(seg.advance(poses[-1]))
        return tuple(poses)

    @property
    def end(self) -> tuple[float, float, float]:
        """Final pose (x [m], y [m], theta [rad]), closed form; theta unwrapped."""
        return self.junctions[-1]

    @property
    def reverse_length(self) -> float:
        """Arc length driven in reverse [m]: 0, the CC paths here drive forward only."""
        return 0.0

    @property
    def cusps(self) -> int:
        """Changes of direction: 0."""
        return 0

    @property
    def end_directions(self) -> tuple[int, int]:
        """Direction of travel (+1) of the first and last segment; (0, 0) for the empty path."""
        return (1, 1) if self.segments else (0, 0)

    def sample(self, spacing: float) -> Samples:
        """Poses, curvatures and directions at most ``spacing`` [m] (> 0) of arc apart: the first
        pose :attr:`start` and the last :attr:`end` exactly, every segment junction a pose, each
        segment in equal pieces, headings unwrapped; the curvature is continuous, so one value at
        a junction; directions all +1."""
        poses, kappa = self._sample(spacing)
        return Samples(poses, kappa, np.ones(len(poses) - 1, dtype=np.int64))

    def positions(self, step: float) -> np.ndarray:
        """(M, 2) positions (x [m], y [m]) along the path at most ``step`` [m] of arc apart, ends included."""
        return self._sample(check_positive(step, "step", "m"))[0][:, :2]

    def _sample(self, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """(M, 3) poses and (M,) curvatures [1/m] (:meth:`sample`)."""
        spacing = check_positive(spacing, "spacing", "m")
        junctions = self.junctions
        segs = self.segments
        if not segs:
            return np.array([self.start], dtype=float), np.zeros(1)
        # Compiled (numpy's arithmetic, scipy's Fresnel integrals): a rebuild samples thousands.
        return sample_segments(np.array(junctions, dtype=float), np.array([seg.length for seg in segs]),
                               np.array([seg.kappa_start for seg in segs], dtype=float),
                               np.array([seg.sharpness for seg in segs], dtype=float), float(segs[-1].kappa_end),
                               float(spacing))


# --------------------------------------------------------------------------- CC turns

@dataclass(frozen=True)
class CCTurnGeometry:
    """What a CC turn's shape depends on, for one (kappa_max, sigma_max).

    Parameters
    ----------
    kappa_max : float
        Requested curvature bound [1/m].
    sigma_max : float
        Requested sharpness bound [1/m^2].
    kappa : float
        Peak curvature of regular turns [1/m]: kappa_max, or ``sqrt(pi sigma_max)`` when
        ``kappa_max^2/sigma_max > MAX_DELTA_MIN`` (module docstring).
    sigma : float
        Sharpness of regular turns [1/m^2] (= sigma_max).
    clothoid_length : float
        Length of each clothoid of a regular turn, kappa/sigma [m].
    delta_min : float
        Smallest deflection of a regular turn, kappa^2/sigma [rad].
    x_omega, y_omega : float
        CC circle centre in the frame of the turn's start (left turn) [m].
    r_omega : float
        CC circle radius R_Omega [m].
    mu : float
        Angle between the start heading and the CC circle's tangent [rad].
    """

    kappa_max: float
    sigma_max: float
    kappa: float
    sigma: float
    clothoid_length: float
    delta_min: float
    x_omega: float
    y_omega: float
    r_omega: float
    mu: float

    @property
    def clamped(self) -> bool:
        """True when the turns peak below kappa_max (``kappa < kappa_max``)."""
        return self.kappa < self.kappa_max


@lru_cache(maxsize=64)
def _geometry(kappa_max: float, sigma_max: float) -> CCTurnGeometry:
    kappa = min(kappa_max, math.sqrt(MAX_DELTA_MIN * sigma_max))
    sigma = sigma_max
    length = kappa / sigma
    xi, yi = _fresnel_xy_scalar(length, sigma)
    theta_i = 0.5 * kappa * length
    x_om = xi - math.sin(theta_i) / kappa
    y_om = yi + math.cos(theta_i) / kappa
    return CCTurnGeometry(kappa_max, sigma_max, kappa, sigma, length, kappa * length,
                          x_om, y_om, math.hypot(x_om, y_om), math.atan2(x_om, y_om))


def cc_turn_geometry(kappa_max: float, sigma_max: float) -> CCTurnGeometry:
    """CC circle radius R_Omega, angle mu and the rest, computed once per bounds.

    Parameters
    ----------
    kappa_max : float
        Curvature bound [1/m], > 0.
    sigma_max : float
        Sharpness bound [1/m^2], > 0.

    Returns
    -------
    CCTurnGeometry
        Cached: calls with the same bounds return the same object.

    Raises
    ------
    InvalidInput
        On a non-finite or non-positive bound.
    """
    return _geometry(check_positive(kappa_max, "kappa_max", "1/m"),
                     check_positive(sigma_max, "sigma_max", "1/m^2"))


def _elementary_d(delta: float) -> float:
    """``C(z) cos(delta/2) + S(z) sin(delta/2)`` with ``z = sqrt(delta/pi)`` [-].

    Chord of two symmetric clothoids of total deflection delta and sharpness sigma' is
    ``2 sqrt(pi/sigma') * D``.
    """
    s_int, c_int = fresnel(math.sqrt(delta / math.pi))
    return float(c_int) * math.cos(0.5 * delta) + float(s_int) * math.sin(0.5 * delta)


def _turn_length(g: CCTurnGeometry, delta: float) -> float:
    """Length [m] of a CC turn of deflection ``delta`` in [0, 2 pi) [rad]."""
    if delta == 0.0:
        return 2.0 * g.x_omega
    if delta >= g.delta_min:
        return 2.0 * g.clothoid_length + (delta - g.delta_min) / g.kappa
    chord = 2.0 * g.r_omega * math.sin(0.5 * delta + g.mu)
    return chord * math.sqrt(delta / math.pi) / _elementary_d(delta)


def _turn_segments(g: CCTurnGeometry, delta: float, direction: int) -> tuple[Segment, ...]:
    if delta == 0.0:
        return (Straight(2.0 * g.x_omega),)
    if delta >= g.delta_min:
        k, sig, length = direction * g.kappa, direction * g.sigma, g.clothoid_length
        arc = delta - g.delta_min
        middle = (Arc(k, arc / g.kappa),) if arc > 0.0 else ()
        return (Clothoid(0.0, sig, length),) + middle + (Clothoid(k, -sig, length),)
    chord = 2.0 * g.r_omega * math.sin(0.5 * delta + g.mu)
    sharp = math.pi * (2.0 * _elementary_d(delta) / chord) ** 2
    half = math.sqrt(delta / sharp)
    peak = sharp * half
    return (Clothoid(0.0, direction * sharp, half),
            Clothoid(direction * peak, -direction * sharp, half))


def cc_turn(delta: float, direction: int, kappa_max: float,
            sigma_max: float) -> tuple[Segment, ...]:
    """Segments of a CC turn: curvature 0 -> peak -> 0, deflection ``delta``.

    Parameters
    ----------
    delta : float
        Deflection (heading change in the turning direction) [rad], in [0, 2 pi).
    direction : int
        +1 turns left (positive curvature), -1 turns right.
    kappa_max : float
        Curvature bound [1/m], > 0.
    sigma_max : float
        Sharpness bound [1/m^2], > 0.

    Returns
    -------
    tuple of Segment
        ``delta >= delta_min``: (Clothoid, Arc, Clothoid), the arc left out at exactly
        delta_min; ``0 < delta < delta_min``: two symmetric clothoids of sharpness
        ``sigma' <= sigma_max`` that keep the turn's ends on the CC circle; ``delta`` within
        1e-11 of 0: one Straight of length ``2 R_Omega sin(mu)``.  Started at pose q, the
        turn ends at the pose whose "turn-ending" CC circle centre (frame point
        ``(-x_omega, direction * y_omega)``) equals q's "turn-starting" one
        ``(x_omega, direction * y_omega)``.

    Raises
    ------
    InvalidInput
        Bad bounds, non-finite delta or delta outside [0, 2 pi), direction not +-1.
    """
    g = cc_turn_geometry(kappa_max, sigma_max)
    delta = check_number(delta, "delta", "rad")
    if not 0.0 <= delta < _TWO_PI:
        raise InvalidInput(f"delta must be in [0, 2 pi) rad, got {delta!r}")
    if direction not in (1, -1):
        raise InvalidInput(f"direction must be +1 (left) or -1 (right), got {direction!r}")
    return _turn_segments(g, mod2pi(delta), int(direction))


def cc_turn_length(delta: float, kappa_max: float, sigma_max: float) -> float:
    """Length [m] of the CC turn of deflection ``delta`` [rad] in [0, 2 pi) (see cc_turn)."""
    g = cc_turn_geometry(kappa_max, sigma_max)
    delta = check_number(delta, "delta", "rad")
    if not 0.0 <= delta < _TWO_PI:
        raise InvalidInput(f"delta must be in [0, 2 pi) rad, got {delta!r}")
    return _turn_length(g, mod2pi(delta))


# --------------------------------------------------------------------------- words
# A candidate is (length, word, pieces) with pieces a tuple of ("T", direction, delta)
# and ("S", length) items; only the chosen candidates are turned into segments.

def _start_centre(g, pose, d):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    return x + c * g.x_omega - s * d * g.y_omega, y + s * g.x_omega + c * d * g.y_omega


def _end_centre(g, pose, d):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    return x - c * g.x_omega - s * d * g.y_omega, y - s * g.x_omega + c * d * g.y_omega


def _letter(d: int) -> str:
    return "L" if d > 0 else "R"


def _csc(g, start, goal, c1, c2, d1, d2):
    """The TST word with turn directions d1, d2 between centres c1, c2, or None."""
    vx, vy = c2[0] - c1[0], c2[1] - c1[1]
    dist = math.hypot(vx, vy)
    if d1 == d2:
        straight = dist - 2.0 * g.x_omega
        if straight < 0.0:
            return None
        psi = math.atan2(vy, vx)
    else:
        sq = dist * dist - 4.0 * g.y_omega * g.y_omega
        if sq < 0.0:
            return None
        straight = math.sqrt(sq) - 2.0 * g.x_omega
        if straight < 0.0:
            return None
        psi = math.atan2(vy, vx) + d1 * math.atan2(2.0 * g.y_omega, straight + 2.0 * g.x_omega)
    delta1 = mod2pi(d1 * (psi - start[2]))
    delta2 = mod2pi(d2 * (goal[2] - psi))
    length = _turn_length(g, delta1) + straight + _turn_length(g, delta2)
    word = _letter(d1) + "S" + _letter(d2)
    return length, word, (("T", d1, delta1), ("S", straight), ("T", d2, delta2))


def _ccc(g, start, goal, c1, c2, d):
    """The two TTT words (outer turns d, middle -d) between centres c1, c2."""
    vx, vy = c2[0] - c1[0], c2[1] - c1[1]
    dist = math.hypot(vx, vy)
    four_r = 4.0 * g.r_omega
    if dist > four_r:
        return []
    base = math.atan2(vy, vx)
    h = math.sqrt(max(0.0, four_r * four_r / 4.0 - dist * dist / 4.0))
    beta = math.atan2(g.y_omega, g.x_omega)      # pi/2 - mu
    out = []
    for side in (1.0, -1.0):
        mx = c1[0] + 0.5 * vx - side * h * math.sin(base)
        my = c1[1] + 0.5 * vy + side * h * math.cos(base)
        th1 = math.atan2(my - c1[1], mx - c1[0]) + d * beta
        th2 = math.atan2(c2[1] - my, c2[0] - mx) - d * beta
        delta1 = mod2pi(d * (th1 - start[2]))
        delta_m = mod2pi(-d * (th2 - th1))
        delta3 = mod2pi(d * (goal[2] - th2))
        length = _turn_length(g, delta1) + _turn_length(g, delta_m) + _turn_length(g, delta3)
        word = _letter(d) + _letter(-d) + _letter(d)
        out.append((length, word, (("T", d, delta1), ("T", -d, delta_m), ("T", d, delta3))))
    return out


def _special(g, start, goal):
    """The words "", "S", "L"/"R" when they apply (each at most once)."""
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    dth = wrap_angle(goal[2] - start[2])
    c, s = math.cos(start[2]), math.sin(start[2])
    ahead, lateral = c * dx + s * dy, -s * dx + c * dy
    out = []
    if abs(dth) <= _SPECIAL_HEADING_EPS and abs(lateral) <= _SPECIAL_POS_EPS:
        if abs(ahead) <= _SPECIAL_POS_EPS:
            out.append((0.0, "", ()))
        elif ahead > 0.0:
            out.append((ahead, "S", (("S", ahead),)))
    for d in (1, -1):
        cs = _start_centre(g, start, d)
        ce = _end_centre(g, goal, d)
        if math.hypot(ce[0] - cs[0], ce[1] - cs[1]) <= _SPECIAL_POS_EPS:
            delta = mod2pi(d * (goal[2] - start[2]))
            if delta > 0.0:
                out.append((_turn_length(g, delta), _letter(d), (("T", d, delta),)))
    return out


def _candidates(g, start, goal):
    out = _special(g, start, goal)
    starts = {d: _start_centre(g, start, d) for d in (1, -1)}
    ends = {d: _end_centre(g, goal, d) for d in (1, -1)}
    for d1 in (1, -1):
        for d2 in (1, -1):
            cand = _csc(g, start, goal, starts[d1], ends[d2], d1, d2)
            if cand is not None:
                out.append(cand)
        out.extend(_ccc(g, start, goal, starts[d1], ends[d1], d1))
    return out


def _best(cands):
    """The shortest candidate; the first listed (special words first) wins near-ties."""
    shortest = min(c[0] for c in cands)
    limit = shortest + 1e-12 * (1.0 + shortest)
    return next(c for c in cands if c[0] <= limit)


def _build(g, start, cand) -> CCPath:
    _, word, pieces = cand
    segments: list[Segment] = []
    for piece in pieces:
        if piece[0] == "S":
            new = (Straight(piece[1]),) if piece[1] > 0.0 else ()
        else:
            new = _turn_segments(g, piece[2], piece[1])
        for seg in new:
            if seg.length <= 0.0:
                continue
            if isinstance(seg, Straight) and segments and isinstance(segments[-1], Straight):
                segments[-1] = Straight(segments[-1].length + seg.length)
            else:
                segments.append(seg)
    return CCPath(start, tuple(segments), g.kappa_max, g.sigma_max, word)


def _inputs(start, goal, kappa_max, sigma_max):
    start = check_pose(start, "start")
    goal = check_pose(goal, "goal")
    return cc_turn_geometry(kappa_max, sigma_max), start, goal


def candidates(start, goal, kappa_max: float, sigma_max: float) -> list[CCPath]:
    """Every CC-Dubins candidate from ``start`` to ``goal``, shortest first.

    Parameters
    ----------
    start, goal : sequence of 3 float
        Poses (x [m], y [m], theta [rad]).
    kappa_max : float
        Curvature bound [1/m], > 0.
    sigma_max : float
        Sharpness bound [1/m^2], > 0.

    Returns
    -------
    list of CCPath
        The words of the module docstring that exist for these poses (LSL/RSR/LSR/RSL at
        most once, LRL/RLR up to twice, plus "", "S", "L", "R" in their special cases).
        Never empty: when LSL and RSR both fail, LRL and RLR exist.

    Raises
    ------
    InvalidInput
        Non-finite poses, wrong sizes, non-finite or non-positive bounds.
    """
    g, start, goal = _inputs(start, goal, kappa_max, sigma_max)
    paths = [_build(g, start, c) for c in _candidates(g, start, goal)]
    return sorted(paths, key=lambda p: p.length)


def shortest_path(start, goal, kappa_max: float, sigma_max: float) -> CCPath:
    """The shortest of :func:`candidates` (a G2 path, not the G2 optimum).

    Parameters
    ----------
    start, goal : sequence of 3 float
        Poses (x [m], y [m], theta [rad]).
    kappa_max : float
        Curvature bound [1/m], > 0.
    sigma_max : float
        Sharpness bound [1/m^2], > 0.

    Returns
    -------
    CCPath
        The path (length 0 with no segments when goal = start within 1e-10).

    Raises
    ------
    InvalidInput
        As :func:`candidates`.
    NoPathFound
        No word exists (not for finite input, since some word always does).
    """
    g, start, goal = _inputs(start, goal, kappa_max, sigma_max)
    cands = _candidates(g, start, goal)
    if not cands:
        raise _no_path(start, goal, g)
    return _build(g, start, _best(cands))


def shortest_length(start, goal, kappa_max: float, sigma_max: float) -> float:
    """Length of :func:`shortest_path` [m] (built: the CC words have no cheaper length)."""
    return shortest_path(start, goal, kappa_max, sigma_max).length


def _no_path(start, goal, g: CCTurnGeometry) -> NoPathFound:
    return NoPathFound(f"no continuous-curvature path from {fmt_tuple(start)} to {fmt_tuple(goal)} "
                       f"(kappa_max {g.kappa_max:.6g} 1/m, sigma_max {g.sigma_max:.6g} 1/m^2)")


#: Headings tried by the fallback of :func:`shortest_path_to_point` [rad].
_FALLBACK_HEADINGS = 32


def shortest_path_to_point(start, point, kappa_max: float, sigma_max: float) -> CCPath:
    """Shortest "CC turn then straight" path to a point, final heading free.

    Parameters
    ----------
    start : sequence of 3 float
        Start pose (x [m], y [m], theta [rad]).
    point : sequence of 2 float
        Target position (x [m], y [m]).
    kappa_max : float
        Curvature bound [1/m], > 0.
    sigma_max : float
        Sharpness bound [1/m^2], > 0.

    Returns
    -------
    CCPath
        The better of the left and the right "T S" path (word "LS" / "RS"; a point dead
        ahead gives "S", the start itself "").  A T S path in direction d exists when the
        point is at least R_Omega from that direction's CC circle centre.  When the point
        is inside both circles (close beside the start), the fallback is the shortest
        :func:`shortest_path` to the point with one of 32 evenly spaced final
        headings or the heading of the chord start->point: exact and G2, but only an
        approximation of the best such path.

    Raises
    ------
    InvalidInput
        Non-finite start or point, wrong sizes, bad bounds.
    NoPathFound
        No word reaches the point (not for finite input).
    """
    start = check_pose(start, "start")
    px, py = check_point(point, "point")
    g = cc_turn_geometry(kappa_max, sigma_max)
    dx, dy = px - start[0], py - start[1]
    c, s = math.cos(start[2]), math.sin(start[2])
    ahead, lateral = c * dx + s * dy, -s * dx + c * dy
    if abs(lateral) <= _SPECIAL_POS_EPS and ahead >= -_SPECIAL_POS_EPS:
        if ahead <= _SPECIAL_POS_EPS:
            return CCPath(start, (), g.kappa_max, g.sigma_max, "")
        return CCPath(start, (Straight(ahead),), g.kappa_max, g.sigma_max, "S")
    best = None
    for d in (1, -1):
        cx, cy = _start_centre(g, start, d)
        vx, vy = px - cx, py - cy
        sq = vx * vx + vy * vy - g.y_omega * g.y_omega
        if sq < 0.0:
            continue
        straight = math.sqrt(sq) - g.x_omega
        if straight < 0.0:
            continue
        psi = math.atan2(vy, vx) + d * math.atan2(g.y_omega, straight + g.x_omega)
        delta = mod2pi(d * (psi - start[2]))
        length = _turn_length(g, delta) + straight
        if best is None or length < best[0]:
            best = (length, _letter(d) + "S", (("T", d, delta), ("S", straight)))
    if best is not None:
        return _build(g, start, best)
    headings = [math.atan2(dy, dx)] + [k * _TWO_PI / _FALLBACK_HEADINGS
                                       for k in range(_FALLBACK_HEADINGS)]
    cands = []
    for heading in headings:
        cands.extend(_candidates(g, start, (px, py, heading)))
    if not cands:
        raise _no_path(start, (px, py), g)
    return _build(g, start, _best(cands))


def shortest_length_to_point(start, point, kappa_max: float, sigma_max: float) -> float:
    """Length of :func:`shortest_path_to_point` [m] (built, as :func:`shortest_length`)."""
    return shortest_path_to_point(start, point, kappa_max, sigma_max).length
