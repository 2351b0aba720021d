"""What the steering families share: input checks, angle wraps, the arc step and the samples.

One place each for

* the checks of a pose, a point and a positive number (a string is never a number here, so
  ``"1"`` and ``"123"`` are refused, not read as 1 or as three digits);
* the two angle wraps: :func:`wrap_angle` to [-pi, pi) for headings, :func:`mod2pi` to
  [0, 2 pi) with float noise snapped, for turning angles;
* the closed-form step along an arc or a straight (:func:`advance`, one pose; :func:`arc_samples`,
  many), and :class:`WordPath`, what Dubins and Reeds-Shepp paths share: a word of arcs of one
  radius and straights, each driven forward or in reverse, its checks, end, samples and walk;
* :class:`Samples`, the one shape every family's ``sample`` returns.

Headings are in radians, counter-clockwise from +x; ``steer`` is the signed curvature in units of
1 / rho: +1 a full left arc, 0 straight, -1 a full right arc (fractions for gentler arcs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import InvalidInput, truncate
from ..kernels.sampling import sample_word as _sample_word
from ..kernels.sampling import walk_word as _walk_word

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
#: Turning angles within this of 0 or of a full turn are snapped to 0 [rad].
ANGLE_EPS = 1e-11
#: Steering sign of each segment letter: left +1, straight 0, right -1.
STEERING = {"L": 1, "S": 0, "R": -1}
#: The letter swap of a mirror image: left and right exchanged.
MIRROR = {"L": "R", "R": "L", "S": "S"}


@dataclass(frozen=True)
class Samples:
    """A path sampled along its length: what every family's ``sample(spacing)`` returns.

    Attributes
    ----------
    poses : numpy.ndarray
        (M, 3) poses (x [m], y [m], theta [rad]), M >= 1: the first is the path's start and the
        last its end, exactly; every junction between segments (so every cusp) is a pose; each
        segment is cut into equal pieces of at most the spacing.  Headings are continuous
        (unwrapped) and are the way the car faces, also in reverse.
    curvature : numpy.ndarray
        (M,) signed curvature [1/m] at each pose (left > 0); where it jumps (a Dubins path's
        junctions) a pose takes the curvature of what follows it, and the last pose that of what
        precedes it.  A steering curvature, whatever the direction of travel.
    directions : numpy.ndarray
        (M - 1,) int, the direction of travel from pose i to pose i + 1: +1 forward, -1 reverse.
    """

    poses: np.ndarray
    curvature: np.ndarray
    directions: np.ndarray


# ---------------------------------------------------------------------------
# Checks


def _shown(value) -> str:
    """A value for a message, cut to a sane length."""
    return truncate(repr(value), 80)


def check_number(value, name: str, unit: str) -> float:
    """``value`` as a finite float, or InvalidInput naming ``name`` [``unit``]."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError
        out = float(value)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a number [{unit}], got {_shown(value)}") from None
    if not math.isfinite(out):
        raise InvalidInput(f"{name} must be finite [{unit}], got {out:.6g}")
    return out


def check_positive(value, name: str, unit: str) -> float:
    """``value`` as a finite float > 0 (a radius, a curvature bound, a spacing), or InvalidInput."""
    out = check_number(value, name, unit)
    if out <= 0.0:
        raise InvalidInput(f"{name} must be > 0 {unit}, got {out:.6g}")
    return out


def check_pose(value, name: str) -> tuple[float, float, float]:
    """A pose (x [m], y [m], theta [rad]) as three finite floats, or InvalidInput naming ``name``."""
    try:
        # float() would take "1", and "123" would unpack into three numbers.
        if isinstance(value, (str, bytes)):
            raise TypeError
        x, y, theta = value
        if isinstance(x, str) or isinstance(y, str) or isinstance(theta, str):
            raise TypeError
        x, y, theta = float(x), float(y), float(theta)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a pose (x [m], y [m], theta [rad]), got {_shown(value)}") from None
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(theta)):
        raise InvalidInput(f"{name} must be finite, got ({x:.6g}, {y:.6g}, {theta:.6g})")
    return x, y, theta


def check_point(value, name: str) -> tuple[float, float]:
    """A point (x [m], y [m]) as two finite floats, or InvalidInput naming ``name``."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError
        x, y = value
        if isinstance(x, str) or isinstance(y, str):
            raise TypeError
        x, y = float(x), float(y)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a point (x [m], y [m]), got {_shown(value)}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidInput(f"{name} must be finite, got ({x:.6g}, {y:.6g})")
    return x, y


# ---------------------------------------------------------------------------
# Angles


def wrap_angle(theta):
    """A heading, or an array of them, wrapped to [-pi, pi) [rad]."""
    if not isinstance(theta, float):
        theta = np.asarray(theta)
    return (theta + math.pi) % TWO_PI - math.pi


def mod2pi(angle: float) -> float:
    """A turning angle in [0, 2 pi) [rad], float noise within ANGLE_EPS of 0 or 2 pi snapped to 0."""
    a = angle % TWO_PI
    if a < ANGLE_EPS or a > TWO_PI - ANGLE_EPS:
        return 0.0
    return a


def relative(start, goal, rho: float) -> tuple[float, float, float]:
    """The goal in the start's frame in units of rho: (gx, gy, relative heading [rad])."""
    x0, y0, t0 = start
    x1, y1, t1 = goal
    c, s = math.cos(t0), math.sin(t0)
    dx = (x1 - x0) / rho
    dy = (y1 - y0) / rho
    return c * dx + s * dy, c * dy - s * dx, t1 - t0


# ---------------------------------------------------------------------------
# Arcs and straights


def advance(x: float, y: float, theta: float, steer, length: float, rho: float) -> tuple[float, float, float]:
    """The pose after one arc or straight, in closed form.

    Parameters
    ----------
    x, y : float
        Start position [m].
    theta : float
        Start heading [rad].
    steer : int or float
        Signed curvature in units of 1 / rho (+1 full left, 0 straight, -1 full right).
    length : float
        Signed arc length [m]: negative drives it in reverse.
    rho : float
        Turning radius at full lock [m].

    Returns
    -------
    tuple of float
        End pose (x [m], y [m], theta [rad]); theta is not wrapped.
    """
    if steer == 0:
        return x + length * math.cos(theta), y + length * math.sin(theta), theta
    end = theta + steer * length / rho
    # The arc's centre lies rho / steer to the side the car turns to.
    radius = rho / steer
    return (x + radius * (math.sin(end) - math.sin(theta)),
            y - radius * (math.cos(end) - math.cos(theta)), end)


def arc_samples(x: float, y: float, theta: float, steer, s: np.ndarray, rho: float) -> np.ndarray:
    """Poses along one arc or straight at the arc lengths ``s`` [m] from its start.

    Parameters are those of :func:`advance`, with ``s`` an array of signed arc lengths [m].

    Returns
    -------
    numpy.ndarray
        (len(s), 3) poses (x [m], y [m], theta [rad]).
    """
    if steer == 0:
        return np.column_stack([x + s * math.cos(theta), y + s * math.sin(theta), np.full(len(s), theta)])
    heading = theta + steer * s / rho
    radius = rho / steer
    return np.column_stack([x + radius * (np.sin(heading) - math.sin(theta)),
                            y - radius * (np.cos(heading) - math.cos(theta)), heading])


def sample_word(start, word: str, lengths, rho: float, spacing) -> Samples:
    """Samples of a word of arcs (radius rho) and straights, each segment forward or in reverse.

    Parameters
    ----------
    start : tuple of float
        Start pose (x [m], y [m], theta [rad]).
    word : str
        One letter per segment, ``L``, ``S`` or ``R``.
    lengths : tuple of float
        Signed arc length of each segment [m]: negative in reverse; zero-length ones add no pose.
    rho : float
        Turning radius [m].
    spacing : float
        Largest arc length between consecutive samples [m], > 0.

    Returns
    -------
    Samples
        Every junction a pose, the last bit for bit the closed-form end.
    """
    spacing = check_positive(spacing, "spacing", "m")
    _check_word(word, lengths)
    # Compiled (kernels.sampling.sample_word): the arithmetic of the numpy version it replaced.
    poses, curvature, directions = _sample_word(np.asarray(start, dtype=float), _steers(word),
                                                np.asarray(lengths, dtype=float), float(rho), spacing)
    return Samples(poses, curvature, directions)


def walk_word(start, word: str, lengths, rho: float, step: float) -> np.ndarray:
    """(M, 2) positions (x [m], y [m]) along a word at most ``step`` [m] of arc apart, ends
    included, its segments forward or in reverse (signed ``lengths`` [m], as :func:`sample_word`);
    each in closed form from the segment's start (compiled: :func:`.kernels.sampling.walk_word`)."""
    step = check_positive(step, "step", "m")
    _check_word(word, lengths)
    return _walk_word(np.asarray(start, dtype=float), _steers(word), np.asarray(lengths, dtype=float), float(rho),
                      step)


def _check_word(word: str, lengths) -> None:
    """One length per letter: the kernels index both by segment."""
    if len(word) != len(lengths):
        raise InvalidInput(f"a word of {len(word)} segments ({truncate(repr(word), 40)}) needs as many lengths, "
                           f"got {len(lengths)}")


def _steers(word: str) -> np.ndarray:
    """The steering of each letter of a word, as the kernels take it."""
    return np.array([STEERING[letter] for letter in word], dtype=float)


class WordPath:
    """The base of :class:`.dubins.DubinsPath` and :class:`.reeds_shepp.RSPath`: a word of arcs of
    radius ``rho`` and straights, each segment with a signed arc length (negative in reverse).

    Subclasses are frozen dataclasses with the fields ``start``, ``word``, ``lengths`` and ``rho``;
    ``signed`` says whether a length may be negative.
    """

    #: Whether segments may be driven in reverse (negative lengths).
    signed: ClassVar[bool] = True

    def __post_init__(self) -> None:
        # Store plain floats in tuples whatever sequence types came in, so equality, hashing and
        # the solvers see one representation.
        name = type(self).__name__
        object.__setattr__(self, "start", check_pose(self.start, f"{name}.start"))
        object.__setattr__(self, "rho", check_positive(self.rho, "rho", "m"))
        if not isinstance(self.word, str) or any(c not in STEERING for c in self.word):
            raise InvalidInput(f"{name}.word must use only the letters L, S, R, got {_shown(self.word)}")
        try:
            if isinstance(self.lengths, (str, bytes)):
                raise TypeError
            lengths = tuple(float(v) for v in self.lengths)
        except (TypeError, ValueError):
            raise InvalidInput(f"{name}.lengths must be numbers [m], got {_shown(self.lengths)}") from None
        if len(lengths) != len(self.word):
            raise InvalidInput(f"{name} has {len(self.word)} letters ({self.word!r}) but {len(lengths)} lengths")
        if not all(math.isfinite(v) and (self.signed or v >= 0.0) for v in lengths):
            rule = "finite" if self.signed else "finite and >= 0"
            raise InvalidInput(f"{name}.lengths must be {rule} [m], got {_shown(self.lengths)}")
        object.__setattr__(self, "lengths", lengths)

    @classmethod
    def _from_parts(cls, start, word: str, lengths: tuple, rho: float):
        """A path from already validated parts, skipping ``__post_init__``: the solvers build
        thousands per plan from inputs checked on entry, and re-validating would cost more than
        the solve."""
        path = object.__new__(cls)
        object.__setattr__(path, "start", start)
        object.__setattr__(path, "word", word)
        object.__setattr__(path, "lengths", lengths)
        object.__setattr__(path, "rho", rho)
        return path

    @property
    def reverse_length(self) -> float:
        """Arc length driven in reverse [m]."""
        return float(-sum(v for v in self.lengths if v < 0.0))

    @property
    def steering(self) -> tuple[int, ...]:
        """Steering sign of each segment: +1 left, 0 straight, -1 right."""
        return tuple(STEERING[c] for c in self.word)

    @property
    def cusps(self) -> int:
        """Number of direction changes between consecutive non-zero segments."""
        signs = [v > 0.0 for v in self.lengths if v != 0.0]
        return sum(1 for a, b in zip(signs, signs[1:]) if a != b)

    @property
    def end_directions(self) -> tuple[int, int]:
        """Direction of travel (+1 / -1) of the first and last non-empty segment; (0, 0) if there is none."""
        signs = [1 if v > 0.0 else -1 for v in self.lengths if v != 0.0]
        return (signs[0], signs[-1]) if signs else (0, 0)

    @property
    def end(self) -> tuple[float, float, float]:
        """End pose (x [m], y [m], theta [rad]) in closed form; theta not wrapped."""
        x, y, theta = self.start
        for letter, length in zip(self.word, self.lengths):
            x, y, theta = advance(x, y, theta, STEERING[letter], length, self.rho)
        return x, y, theta

    def simplified(self):
        """The same motion without zero-length segments, equal neighbours merged.

        Neighbours merge only if they have the same letter *and* the same direction: ``L`` +1 m
        then ``L`` -1 m is a cusp and stays; ``LSL`` with lengths (0, 2, 0) [m] becomes ``S`` (2,).
        """
        word: list[str] = []
        lengths: list[float] = []
        for letter, length in zip(self.word, self.lengths):
            if length == 0.0:
                continue
            if word and word[-1] == letter and (lengths[-1] > 0.0) == (length > 0.0):
                lengths[-1] += length
            else:
                word.append(letter)
                lengths.append(length)
        return self._from_parts(self.start, "".join(word), tuple(lengths), self.rho)

    def sample(self, spacing: float) -> Samples:
        """Poses, curvatures and directions of travel along the path (:func:`sample_word`).

        Parameters
        ----------
        spacing : float
            Largest arc length between consecutive samples [m], > 0.

        Returns
        -------
        Samples
            The first pose is ``start`` and the last ``end``, both exactly; every junction between
            segments (so every cusp) is a pose; each segment is cut into equal pieces of at most
            ``spacing``.  Zero-length segments add no pose, so a zero-length path gives one.
            Headings are the car's, also in reverse.  The curvature is the steering's, +1/rho
            left, 0 straight, -1/rho right, whatever the direction of travel (dtheta/ds of the
            signed arc length); directions +1 forward, -1 in reverse.
        """
        return sample_word(self.start, self.word, self.lengths, self.rho, spacing)

    def positions(self, step: float) -> np.ndarray:
        """(M, 2) positions (x [m], y [m]) along the path at most ``step`` [m] of arc apart, ends
        included (:func:`walk_word`)."""
        return walk_word(self.start, self.word, self.lengths, self.rho, step)
