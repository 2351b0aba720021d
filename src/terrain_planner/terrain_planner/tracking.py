"""Closed-loop path following: a simulated car drives a planned path and the errors are measured.

:class:`Reference` turns a plan's poses into arc length, headings, signed curvature and
direction of travel, split into segments at the cusps.  A tracker (:class:`CurvatureTracker`,
or :class:`PurePursuit` to compare against) turns the car's state and its progress along the
reference into a steering command, and :func:`drive` runs the loop with the car of
:mod:`.simulation` at its control rate, returning every sample and a :class:`TrackingReport`.

Conventions: arc length s [m] grows along the path in either gear; the curvature is taken in
the motion's sense, kappa = d(yaw) / d(signed distance), so it is the curvature the steering
must make, tan(steer) / L, forward and in reverse alike.  Cross-track error is + left of the
reference (seen facing its heading), heading error is the car's yaw minus the reference's.

Nothing here imports ROS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInput
from .simulation import CarModel, CarState, Servo, advance, wrap
from .validation import as_posed_path, invalid_pose_indices, path_directions

# Steps shorter than this are standing still (a cusp point given twice) [m].
_STILL = 1e-9


# 4-point Gauss-Legendre nodes on [0, 1] and their weights: exact for a step's heading polynomial
# far below a micrometre.
_GL_U = (0.5 - 0.4305681557970263, 0.5 - 0.1699905217924281, 0.5 + 0.1699905217924281, 0.5 + 0.4305681557970263)
_GL_W = (0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269)


def _clothoid_step(x, y, yaw, k0, k1, d, span):
    """Pose after signed distance ``d`` [m] along a step of signed length ``span`` [m] whose
    curvature goes linearly from ``k0`` to ``k1`` [1/m] (an arc when they are equal), from
    (x, y, yaw); numpy arrays or floats."""
    rate = (k1 - k0) / np.where(span == 0, 1.0, span)
    cx = 0.0
    cy = 0.0
    for u, w in zip(_GL_U, _GL_W):
        tau = u * d
        theta = yaw + k0 * tau + 0.5 * rate * tau * tau
        cx = cx + w * np.cos(theta)
        cy = cy + w * np.sin(theta)
    return x + d * cx, y + d * cy, yaw + k0 * d + 0.5 * rate * d * d


@dataclass(frozen=True)
class Reference:
    """A planned path as the tracker reads it: knots at the path's poses, arcs between them.

    Each step's curvature is the heading change over its signed arc length (exact for the
    planner's arcs, the mean curvature of a clothoid's step); the knot curvatures interpolate
    those linearly between step midpoints, and between two knots the reference is the clothoid
    piece from the first knot's pose whose curvature goes linearly from one knot's to the next
    (an arc inside an arc, a clothoid's own step inside a clothoid).  What it misses the next
    knot by (sub-millimetre where a clothoid meets an arc) is spread linearly over the step, so
    the reference is continuous in position and heading: a tracker's feedback sees no jumps.

    Attributes
    ----------
    s : numpy.ndarray
        (K,) arc length at each knot [m], from 0, increasing (a cusp's knot counts once).
    x, y : numpy.ndarray
        (K,) knot positions [m].
    yaw : numpy.ndarray
        (K,) knot headings, unwrapped [rad].
    step_curvature : numpy.ndarray
        (K - 1,) signed curvature of each step, in the motion's sense [1/m].
    curvature : numpy.ndarray
        (K,) signed curvature at each knot [1/m]: within a segment, the step curvatures
        interpolated linearly between step midpoints (a clothoid's linear curvature is exact).
    step_direction : numpy.ndarray
        (K - 1,) +1 forward, -1 reverse.
    segments : tuple of (int, int)
        First and last knot of each segment (runs of one direction; they share the cusp knot).
    directions : tuple of int
        Direction of each segment.
    step_k0, step_k1 : numpy.ndarray
        (K - 1,) curvature at the start and the end of each step, within its segment [1/m].
    step_residual : numpy.ndarray
        (K - 1, 2) what each step's clothoid piece misses the next knot by [m], spread over the step.
    """

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    step_curvature: np.ndarray
    curvature: np.ndarray
    step_direction: np.ndarray
    segments: tuple
    directions: tuple
    step_residual: np.ndarray = field(repr=False, default=None)
    step_k0: np.ndarray = field(repr=False, default=None)
    step_k1: np.ndarray = field(repr=False, default=None)

    @classmethod
    def from_poses(cls, poses) -> Reference:
        """The reference of (M, 3) poses (x [m], y [m], yaw [rad]), as ``PlanResult.path``
        gives them (reverse steps face against travel).

        Standing steps (a point repeated) are dropped; the gear of each step comes from
        :func:`.validation.path_directions`.

        Raises
        ------
        InvalidInput
            Not an (M, 3) array of finite poses, or fewer than two distinct positions.
        """
        try:
            arr = as_posed_path(poses)
        except ValueError as exc:
            raise InvalidInput(f"poses: {exc}") from None
        gaps = np.hypot(*np.diff(arr[:, :2], axis=0).T)
        keep = np.concatenate([[True], gaps > _STILL])
        arr = arr[keep]
        if len(arr) < 2:
            raise InvalidInput(f"a reference needs two distinct positions, got {len(arr)}")
        direction = path_directions(arr)
        yaw = arr[0, 2] + np.concatenate([[0.0], np.cumsum(wrap(np.diff(arr[:, 2])))])
        turn = np.diff(yaw)
        chord = np.hypot(*np.diff(arr[:, :2], axis=0).T)
        half = 0.5 * turn
        safe = np.where(np.abs(half) < 1e-9, 1.0, half)
        # Arc length of the arc with that chord and that turn.
        length = np.where(np.abs(half) < 1e-9, chord, chord * safe / np.sin(safe))
        kappa = turn / (direction * length)
        s = np.concatenate([[0.0], np.cumsum(length)])
        flips = np.flatnonzero(direction[1:] != direction[:-1]) + 1    # first step of each new gear
        starts = np.concatenate([[0], flips])
        ends = np.concatenate([flips, [len(direction)]])
        segments = tuple((int(a), int(b)) for a, b in zip(starts, ends))
        curvature = np.empty(len(s))
        k0 = np.empty(len(kappa))
        k1 = np.empty(len(kappa))
        for a, b in segments:
            mids = 0.5 * (s[a:b] + s[a + 1:b + 1])
            inside = np.interp(s[a:b + 1], mids, kappa[a:b])
            curvature[a:b + 1] = inside      # a cusp's knot keeps the later segment's value
            k0[a:b], k1[a:b] = inside[:-1], inside[1:]
        span = direction * length
        ex, ey, _ = _clothoid_step(arr[:-1, 0], arr[:-1, 1], yaw[:-1], k0, k1, span, span)
        residual = np.column_stack([arr[1:, 0] - ex, arr[1:, 1] - ey])
        return cls(s, arr[:, 0].copy(), arr[:, 1].copy(), yaw, kappa, curvature, direction, segments,
                   tuple(int(direction[a]) for a, _ in segments), residual, k0, k1)

    @property
    def length(self) -> float:
        """Total arc length [m]."""
        return float(self.s[-1])

    @property
    def cusps(self) -> int:
        """Changes of direction."""
        return len(self.segments) - 1

    def segment_range(self, segment: int) -> tuple[float, float]:
        """Arc lengths [m] at which a segment starts and ends."""
        a, b = self.segments[segment]
        return float(self.s[a]), float(self.s[b])

    def _step(self, s: float, segment: int) -> int:
        a, b = self.segments[segment]
        return int(min(max(np.searchsorted(self.s, s, side="right") - 1, a), b - 1))

    def pose(self, s: float, segment: int | None = None) -> tuple[float, float, float]:
        """Interpolated pose at arc length ``s`` [m] (clamped to the segment, or the path):
        (x [m], y [m], yaw [rad], unwrapped), on the step's arc."""
        segment = self.segment_at(s) if segment is None else segment
        lo, hi = self.segment_range(segment)
        s = min(max(s, lo), hi)
        i = self._step(s, segment)
        direction = self.step_direction[i]
        span = self.s[i + 1] - self.s[i]
        d = direction * (s - self.s[i])
        k0, k1 = self.step_k0[i], self.step_k1[i]
        x, y, yaw = _clothoid_step(float(self.x[i]), float(self.y[i]), float(self.yaw[i]), float(k0), float(k1), d,
                                   direction * span)
        u = (s - self.s[i]) / span
        return float(x + u * self.step_residual[i, 0]), float(y + u * self.step_residual[i, 1]), float(yaw)

    def curvature_at(self, s: float, segment: int | None = None) -> float:
        """Signed curvature at arc length ``s`` [1/m], interpolated within the segment (clamped)."""
        segment = self.segment_at(s) if segment is None else segment
        lo, hi = self.segment_range(segment)
        s = min(max(s, lo), hi)
        i = self._step(s, segment)
        u = (s - self.s[i]) / (self.s[i + 1] - self.s[i])
        return float(self.step_k0[i] + u * (self.step_k1[i] - self.step_k0[i]))

    def max_abs_curvature(self, s0: float, s1: float, segment: int) -> float:
        """Largest |curvature| [1/m] between arc lengths ``s0`` and ``s1`` of a segment."""
        a, b = self.segments[segment]
        inside = self.step_k0[a:b][(self.s[a:b] >= s0) & (self.s[a:b] <= s1)]
        ends = (abs(self.curvature_at(s0, segment)), abs(self.curvature_at(s1, segment)))
        return float(max(max(ends), np.abs(inside).max() if inside.size else 0.0))

    def direction_at(self, s: float) -> int:
        """+1 forward, -1 reverse at arc length ``s`` [m]."""
        return self.directions[self.segment_at(s)]

    def segment_at(self, s: float) -> int:
        """The segment holding arc length ``s`` [m] (the earlier one at a cusp)."""
        for k, (_, b) in enumerate(self.segments):
            if s <= self.s[b]:
                return k
        return len(self.segments) - 1

    def project(self, x: float, y: float, s_guess: float, segment: int, window: float = 1.0) -> float:
        """Arc length [m] of the point of a segment nearest (x, y), searched within ``window`` [m]
        of ``s_guess`` (so a path that passes near itself is not jumped along), then refined on
        the step's arc by Newton's method."""
        lo, hi = self.segment_range(segment)
        a, b = self.segments[segment]
        near = slice(max(a, int(np.searchsorted(self.s, s_guess - window)) - 1),
                     min(b, int(np.searchsorted(self.s, s_guess + window))) + 1)
        k = int(np.argmin(np.hypot(self.x[near] - x, self.y[near] - y)))
        s = float(self.s[near][k])
        d = self.directions[segment]
        for _ in range(4):
            px, py, yaw = self.pose(s, segment)
            c, n = math.cos(yaw), math.sin(yaw)
            along = (x - px) * c + (y - py) * n
            lateral = -(x - px) * n + (y - py) * c
            kappa = self.curvature_at(s, segment)
            step = d * along / max(0.2, 1.0 - kappa * lateral)
            s = min(max(s + step, lo), hi)
            if abs(step) < 1e-10:
                break
        return s

    def errors(self, state: CarState, s: float, segment: int) -> tuple[float, float]:
        """(cross-track [m], + left; heading error [rad], car minus reference) at arc length s."""
        px, py, yaw = self.pose(s, segment)
        lateral = -(state.x - px) * math.sin(yaw) + (state.y - py) * math.cos(yaw)
        return lateral, float(wrap(state.yaw - yaw))


@dataclass(frozen=True)
class Progress:
    """Where the car is along the reference, as the trackers read it.

    Attributes
    ----------
    s : float
        Arc length of the nearest reference point [m].
    segment : int
        The segment being driven.
    direction : int
        +1 forward, -1 reverse.
    cross_track : float
        Lateral error [m], + left of the reference.
    heading_error : float
        Car yaw minus reference yaw [rad].
    speed : float
        Commanded speed, >= 0 [m/s].
    """

    s: float
    segment: int
    direction: int
    cross_track: float
    heading_error: float
    speed: float


@dataclass(frozen=True)
class CurvatureTracker:
    """Curvature feed-forward plus linear feedback on lateral and heading error.

    The law (the kinematic Frenet-frame law of Samson's path following, linearised)::

        kappa_cmd = kappa_ref(s + v T_p) - k_y e_y - d k_psi sin(e_psi)
        k_y = lambda^2,  k_psi = 2 zeta lambda,  lambda = omega_n / v_design  [1/m]
        steer_cmd = atan(L kappa_cmd), clipped to +-max_steer

    with e_y the cross-track error, e_psi the heading error and d = +1 forward, -1 in reverse.
    Why these gains: along the signed distance sigma the errors obey e_y' = sin(e_psi) and
    e_psi' = kappa - kappa_ref, so the law makes e_y'' + 2 zeta lambda e_y' + lambda^2 e_y = 0
    in the distance the car covers (the d flips the damping term so that it damps in time in
    reverse too): critically damped (zeta = 1, no overshoot, the impulse response is one-signed)
    at lambda = omega_n / v_design per metre, omega_n in time at the design speed (1 m/s).  omega_n = 2 rad/s because:

    * the servo needs headroom: a continuous-curvature path planned for sigma_max = r / (v L)
      asks the servo for r cos^2(steer), all of its rate r where the steer crosses 0 and 4 %
      less at 0.2 rad, so the feedback may ask for a sliver only.  Its curvature for an error e
      is about lambda^2 e, changing at about omega_n times that: a steering rate of
      L omega_n^3 e / v^2, 2.6 mrad/s per mm of error for the TXT-1 (L 0.33 m, 1 m/s) at
      2 rad/s, 8 times that at 4 rad/s.  (Measured: at 2 rad/s the CC paths of the two-walls
      and exp2_large_area worlds never reach the rate limit at 1, 2 or 3 m/s; at 3 to 4 rad/s
      they do, for 0.02 to 0.2 s.)
    * the loop must be slower than the servo's delay tau (dead time, lag, half a step):
      omega_n tau = 0.02 rad at 50 Hz without lag, about 1 degree of phase;
    * stiffer buys little: a heading kick eps (where a clothoid meets an arc the held steer is
      off for a step) peaks at eps / (e lambda) of lateral error, 0.18 m per rad at lambda = 2
      1/m, and the error after a Dubins curvature jump is set by the servo's rate, not by the
      gains (the same 40 mm at 2, 3 and 4 rad/s on the two-walls world).

    The feed-forward is read ahead by the servo's delay T_p (:attr:`.simulation.CarModel.servo_delay`:
    dead time, lag, half a step), so a lagging servo still meets a curvature change where the
    path has it.

    Parameters
    ----------
    wheelbase : float
        L [m].
    max_steer : float
        Steering limit [rad].
    natural_frequency : float
        omega_n [rad/s], > 0.
    damping : float
        zeta, > 0 (1 critically damped).
    design_speed : float
        v_design [m/s] at which omega_n holds (the gains are per metre, lambda = omega_n /
        v_design: at speed v the loop runs at omega_n v / v_design in time, as damped; measured,
        keeping lambda = 2 1/m at 2 and 3 m/s tracks Dubins paths 1.5 to 2 times closer than
        keeping 2 rad/s, and CC paths still never reach the rate limit).
    preview : float
        T_p [s], >= 0.
    """

    wheelbase: float = 0.33
    max_steer: float = math.pi / 6
    natural_frequency: float = 2.0
    damping: float = 1.0
    design_speed: float = 1.0
    preview: float = 0.01

    def __post_init__(self) -> None:
        for name, low, open_ in (("wheelbase", 0.0, True), ("max_steer", 0.0, True), ("natural_frequency", 0.0, True),
                                 ("damping", 0.0, True), ("design_speed", 0.0, True), ("preview", 0.0, False)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value < low or (open_ and value == low):
                raise InvalidInput(f"CurvatureTracker.{name} must be a finite number {'>' if open_ else '>='} "
                                   f"{low:g}, got {value!r}")

    @classmethod
    def for_model(cls, model: CarModel, **overrides) -> CurvatureTracker:
        """The tracker for a car: its wheelbase, steering limit and servo delay as preview (the
        gains stay per metre: lambda = 2 1/m at any speed, omega_n v / v_design in time)."""
        base = dict(wheelbase=model.wheelbase, max_steer=model.max_steer, preview=model.servo_delay)
        base.update(overrides)
        return cls(**base)

    @property
    def gains(self) -> tuple[float, float]:
        """(k_y [1/m^2], k_psi [1/m])."""
        lam = self.natural_frequency / self.design_speed
        return lam * lam, 2 * self.damping * lam

    def curvature_command(self, state: CarState, reference: Reference, progress: Progress) -> float:
        """kappa_cmd [1/m] before the steering limit."""
        k_y, k_psi = self.gains
        ahead = progress.s + progress.speed * self.preview
        kappa = reference.curvature_at(ahead, progress.segment)
        return kappa - k_y * progress.cross_track - progress.direction * k_psi * math.sin(progress.heading_error)

    def command(self, state: CarState, reference: Reference, progress: Progress) -> float:
        """Steering command [rad], within +-max_steer."""
        steer = math.atan(self.wheelbase * self.curvature_command(state, reference, progress))
        return max(-self.max_steer, min(self.max_steer, steer))


@dataclass(frozen=True)
class PurePursuit:
    """The geometric core of Nav2's Regulated Pure Pursuit, to compare against.

    The look-ahead distance is l = speed x ``lookahead_time``, clamped to [``min_lookahead``,
    ``max_lookahead``] (Nav2's defaults 1.5 s, 0.3 m, 0.9 m); the goal point is where the
    segment being driven first leaves the circle of radius l round the rear axle (its end if it
    never does), and the command is the curvature of the arc through it tangent to the car,
    kappa = 2 y_car / l^2 (y_car the point's lateral offset in the car's frame), the same arc
    forward and in reverse.  No curvature feed-forward, no regulation of speed.

    Parameters
    ----------
    wheelbase : float
        L [m].
    max_steer : float
        Steering limit [rad].
    lookahead_time : float
        [s], > 0.
    min_lookahead, max_lookahead : float
        Clamp of the look-ahead distance [m], 0 < min <= max.
    """

    wheelbase: float = 0.33
    max_steer: float = math.pi / 6
    lookahead_time: float = 1.5
    min_lookahead: float = 0.3
    max_lookahead: float = 0.9

    def __post_init__(self) -> None:
        for name in ("wheelbase", "max_steer", "lookahead_time", "min_lookahead", "max_lookahead"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InvalidInput(f"PurePursuit.{name} must be a finite number > 0, got {value!r}")
        if self.min_lookahead > self.max_lookahead:
            raise InvalidInput(f"PurePursuit.min_lookahead {self.min_lookahead:g} m exceeds max_lookahead "
                               f"{self.max_lookahead:g} m")

    @classmethod
    def for_model(cls, model: CarModel, **overrides) -> PurePursuit:
        """The tracker for a car: its wheelbase and steering limit."""
        base = dict(wheelbase=model.wheelbase, max_steer=model.max_steer)
        base.update(overrides)
        return cls(**base)

    def lookahead(self, speed: float) -> float:
        """Look-ahead distance [m] at a speed [m/s]."""
        return min(self.max_lookahead, max(self.min_lookahead, speed * self.lookahead_time))

    def command(self, state: CarState, reference: Reference, progress: Progress) -> float:
        """Steering command [rad], within +-max_steer."""
        l = self.lookahead(progress.speed)
        a, b = reference.segments[progress.segment]
        lo, hi = reference.segment_range(progress.segment)
        i = max(a, int(np.searchsorted(reference.s, progress.s, side="right")))
        far = np.hypot(reference.x[i:b + 1] - state.x, reference.y[i:b + 1] - state.y) >= l
        if far.any():
            s1 = float(reference.s[i + int(np.argmax(far))])
            s0 = max(progress.s, float(reference.s[max(a, i + int(np.argmax(far)) - 1)]))
            for _ in range(12):   # bisect for the circle's crossing, to 0.05 m / 4096
                mid = 0.5 * (s0 + s1)
                px, py, _ = reference.pose(mid, progress.segment)
                if math.hypot(px - state.x, py - state.y) >= l:
                    s1 = mid
                else:
                    s0 = mid
            px, py, _ = reference.pose(s1, progress.segment)
        else:
            px, py, _ = reference.pose(hi, progress.segment)
        dx, dy = px - state.x, py - state.y
        y_car = -dx * math.sin(state.yaw) + dy * math.cos(state.yaw)
        dist2 = max(dx * dx + dy * dy, 1e-12)
        steer = math.atan(self.wheelbase * 2 * y_car / dist2)
        return max(-self.max_steer, min(self.max_steer, steer))


@dataclass(frozen=True)
class TrackingReport:
    """How well the car followed the path.

    Attributes
    ----------
    max_cross_track_m : float
        Largest |cross-track error| over the drive [m].
    rms_cross_track_m : float
        Root mean square cross-track error over the control steps [m].
    max_heading_error_rad : float
        Largest |heading error| [rad].
    steering_rate_saturated_s : float
        Time spent moving with the servo cut by its rate limit [s].
    max_lateral_accel : float
        Largest |v^2 tan(steer) / L| [m/s^2].
    max_lateral_jerk : float
        Largest |v^2 d(kappa)/dt| between consecutive moving steps [m/s^3]: the steering's part
        (this car changes speed at once, which would show as jumps that no servo causes).
    final_position_error_m : float
        Distance from where the car stopped to the path's last position [m].
    reached_goal : bool
        Whether the car stopped inside the goal square (and within the heading tolerance when
        the goal has a heading).
    collisions : int
        Driven poses (one a control step, so the count grows with ``control_rate``) whose step to
        the next collides with the world (:func:`.validation.invalid_pose_indices`, with the
        footprint); 0 without a world.  Any count above 0 means the car touched something.
    """

    max_cross_track_m: float
    rms_cross_track_m: float
    max_heading_error_rad: float
    steering_rate_saturated_s: float
    max_lateral_accel: float
    max_lateral_jerk: float
    final_position_error_m: float
    reached_goal: bool
    collisions: int

    def to_dict(self) -> dict:
        """The figures as plain Python values, keyed by field name."""
        return {
            "max_cross_track_m": float(self.max_cross_track_m),
            "rms_cross_track_m": float(self.rms_cross_track_m),
            "max_heading_error_rad": float(self.max_heading_error_rad),
            "steering_rate_saturated_s": float(self.steering_rate_saturated_s),
            "max_lateral_accel": float(self.max_lateral_accel),
            "max_lateral_jerk": float(self.max_lateral_jerk),
            "final_position_error_m": float(self.final_position_error_m),
            "reached_goal": bool(self.reached_goal),
            "collisions": int(self.collisions),
        }


@dataclass(frozen=True)
class Drive:
    """One closed-loop drive: a sample per control step (the state at time t, the steer held
    over the step that follows) and a last one where the car stopped.

    Attributes
    ----------
    t : numpy.ndarray
        Time [s].
    x, y, yaw : numpy.ndarray
        The car's pose [m, m, rad].
    steer, steer_command : numpy.ndarray
        The servo's steer over the step, and the tracker's command [rad].
    planned_curvature : numpy.ndarray
        The reference's curvature at the car's progress [1/m].
    cross_track, heading_error : numpy.ndarray
        [m] (+ left), [rad].
    speed : numpy.ndarray
        Speed over the step, >= 0 [m/s] (0 while stopped).
    direction : numpy.ndarray
        +1 forward, -1 reverse (the segment being driven).
    progress : numpy.ndarray
        Arc length along the reference [m].
    saturated : numpy.ndarray
        Whether the servo was cut by its rate limit at that step.
    report : TrackingReport
    reference : Reference
    model : CarModel
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    steer: np.ndarray
    steer_command: np.ndarray
    planned_curvature: np.ndarray
    cross_track: np.ndarray
    heading_error: np.ndarray
    speed: np.ndarray
    direction: np.ndarray
    progress: np.ndarray
    saturated: np.ndarray
    report: TrackingReport
    reference: Reference = field(repr=False)
    model: CarModel = field(repr=False)

    @property
    def poses(self) -> np.ndarray:
        """(N, 3) driven poses (x [m], y [m], yaw [rad])."""
        return np.column_stack([self.x, self.y, self.yaw])

    @property
    def planned_steer(self) -> np.ndarray:
        """atan(L kappa_planned) [rad]: the steer the path asks for at each sample."""
        return np.arctan(self.model.wheelbase * self.planned_curvature)


def _goal(goal, poses: np.ndarray) -> tuple:
    if goal is None:
        return (float(poses[-1, 0]), float(poses[-1, 1]))
    try:
        values = tuple(float(v) for v in goal)
    except (TypeError, ValueError):
        raise InvalidInput(f"goal must be (x, y) or (x, y, theta), got {goal!r}") from None
    if len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
        raise InvalidInput(f"goal must be 2 or 3 finite numbers (x, y[, theta]), got {goal!r}")
    return values


def _footprint_vertices(footprint):
    if footprint is None:
        return None
    return getattr(footprint, "vertices", footprint)


def drive(poses, model: CarModel | None = None, tracker=None, world=None, footprint=None, goal=None,
          goal_tolerance: float = 0.1, heading_tolerance: float = 0.1, time_limit: float | None = None) -> Drive:
    """Drive a planned path in closed loop and measure how well the car follows it.

    Each control step: project the car onto the segment being driven, command the steering
    (``tracker.command``), step the :class:`.simulation.Servo`, and drive the step with the
    servo's steer held (:func:`.simulation.advance`) at the commanded speed times
    (1 + ``speed_error``), the commanded speed being the model's, lowered where the curvature
    within the preview asks for more than ``max_lateral_accel``.  A segment ends when the car's
    progress reaches its end (the last step is cut short to stop there, within 1 mm); before
    each segment, the first included, the car stands while the servo turns to the segment's
    first command (at most the lock-to-lock time plus the delays; on a cusp one control step
    at least), then drives.

    Parameters
    ----------
    poses : array_like
        (M, 3) planned poses (x [m], y [m], yaw [rad]), e.g. ``PlanResult.path``.
    model : CarModel, optional
        The car; the TXT-1 by default.
    tracker : object, optional
        Anything with ``command(state, reference, progress) -> steer [rad]``;
        :meth:`CurvatureTracker.for_model` of ``model`` by default.
    world : World, optional
        To count collisions of the driven poses (none counted without).
    footprint : sequence of (float, float) or Footprint, optional
        The outline for the collision count; None for a point robot.
    goal : sequence of float, optional
        (x, y) or (x, y, theta) [m, m, rad]; the path's last position by default.
    goal_tolerance : float
        Half-width of the goal square [m] (as the planner's ``goal_half_width``), > 0.
    heading_tolerance : float
        Allowed heading error at a goal with a heading [rad], > 0.
    time_limit : float, optional
        Longest drive [s]; by default 3 x the path's length / speed plus the servo's settling
        time at every segment start.

    Returns
    -------
    Drive

    Raises
    ------
    InvalidInput
        Bad poses, model, goal or tolerances.
    """
    model = CarModel.txt1() if model is None else model
    if not isinstance(model, CarModel):
        raise InvalidInput(f"model must be a CarModel, got {type(model).__name__}")
    for name, value in (("goal_tolerance", goal_tolerance), ("heading_tolerance", heading_tolerance)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
            raise InvalidInput(f"{name} must be a finite number > 0, got {value!r}")
    reference = Reference.from_poses(poses)
    goal = _goal(goal, np.asarray(poses, dtype=float))
    tracker = CurvatureTracker.for_model(model) if tracker is None else tracker
    if not callable(getattr(tracker, "command", None)):
        raise InvalidInput(f"tracker must have command(state, reference, progress), got {type(tracker).__name__}")

    dt, L = model.dt, model.wheelbase
    settle_time = 2 * model.max_steer / model.max_steering_rate + model.dead_steps * dt + 5 * model.steering_lag \
        + 2 * dt
    if time_limit is None:
        time_limit = default_time_limit(reference, model, settle_time)
    elif isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) or not time_limit > 0:
        raise InvalidInput(f"time_limit must be a number > 0 s, got {time_limit!r}")
    preview_time = model.servo_delay + dt

    x0, y0, yaw0 = reference.x[0], reference.y[0], reference.yaw[0]
    ex, ey, eyaw = model.initial_error
    state = CarState(x0 + ex * math.cos(yaw0) - ey * math.sin(yaw0), y0 + ex * math.sin(yaw0) + ey * math.cos(yaw0),
                     float(wrap(yaw0 + eyaw)), 0.0)
    servo = Servo(model, 0.0)
    rows = []
    t = 0.0
    s = 0.0
    end_tolerance = 1e-3

    def progress_at(segment, s, speed):
        e_y, e_psi = reference.errors(state, s, segment)
        return Progress(s, segment, reference.directions[segment], e_y, e_psi, speed)

    for segment in range(len(reference.segments)):
        lo, hi = reference.segment_range(segment)
        direction = reference.directions[segment]
        s = reference.project(state.x, state.y, lo, segment)
        # Stand while the servo turns to the segment's first command.
        standing = 0.0
        while standing < settle_time and t < time_limit:
            prog = progress_at(segment, s, model.speed)
            command = tracker.command(state, reference, prog)
            if servo.settled(command) and (segment == 0 or standing > 0):   # a cusp: one step standing at least
                break
            steer = servo.update(command)
            state = CarState(state.x, state.y, state.yaw, steer)
            rows.append((t, state.x, state.y, state.yaw, steer, command, reference.curvature_at(s, segment),
                         prog.cross_track, prog.heading_error, 0.0, direction, s, False))
            t += dt
            standing += dt
        while t < time_limit:
            remaining = hi - s
            if remaining <= end_tolerance:
                break
            speed = model.speed
            if math.isfinite(model.max_lateral_accel):
                kappa = reference.max_abs_curvature(s, s + speed * preview_time, segment)
                if kappa > 0:
                    speed = min(speed, math.sqrt(model.max_lateral_accel / kappa))
            prog = progress_at(segment, s, speed)
            command = tracker.command(state, reference, prog)
            steer = servo.update(command)
            distance = min(speed * (1 + model.speed_error) * dt, remaining)
            rows.append((t, state.x, state.y, state.yaw, steer, command, reference.curvature_at(s, segment),
                         prog.cross_track, prog.heading_error, distance / dt, direction, s, servo.saturated))
            state = advance(state, steer, direction * distance, L)
            t += dt
            s = reference.project(state.x, state.y, s + distance, segment)
    last = len(reference.segments) - 1
    e_y, e_psi = reference.errors(state, s, last)
    rows.append((t, state.x, state.y, state.yaw, state.steer, rows[-1][5] if rows else 0.0,
                 reference.curvature_at(s, last), e_y, e_psi, 0.0, reference.directions[last], s, False))
    cols = [np.array(c) for c in zip(*rows)]
    (t_a, x_a, y_a, yaw_a, steer_a, cmd_a, kappa_a, ey_a, epsi_a, v_a, dir_a, s_a, sat_a) = cols
    report = tracking_report(model, reference, t_a, x_a, y_a, yaw_a, steer_a, ey_a, epsi_a, v_a, dir_a,
                             sat_a.astype(bool), world, _footprint_vertices(footprint), goal, goal_tolerance,
                             heading_tolerance)
    return Drive(t_a, x_a, y_a, yaw_a, steer_a, cmd_a, kappa_a, ey_a, epsi_a, v_a, dir_a.astype(np.int64), s_a,
                 sat_a.astype(bool), report, reference, model)


def default_time_limit(reference: Reference, model: CarModel, settle_time: float) -> float:
    """How long a drive may take before it counts as stuck [s]: three times the path at the slowest
    speed the car drives (the commanded speed with its speed error, lowered where the lateral
    acceleration limit asks for it on the path's tightest curvature), plus the servo's settling
    before each segment."""
    speed = model.speed * (1.0 + model.speed_error)
    kappa = float(np.abs(reference.curvature).max(initial=0.0))
    if math.isfinite(model.max_lateral_accel) and kappa > 0:
        speed = min(speed, math.sqrt(model.max_lateral_accel / kappa) * (1.0 + model.speed_error))
    return 3 * reference.length / speed + len(reference.segments) * settle_time


def tracking_report(model, reference, t, x, y, yaw, steer, e_y, e_psi, v, direction, saturated, world, footprint,
                    goal, goal_tolerance, heading_tolerance) -> TrackingReport:
    """The figures of one drive from its samples (:func:`drive`'s, or a node's that steps the same
    loop): arrays per control step of time t [s], pose x, y [m], yaw [rad], steer [rad], the errors
    e_y [m] and e_psi [rad], speed v [m/s], direction (+1 / -1) and whether the servo's rate limit
    cut the command; ``world`` and ``footprint`` for the collision count (None: none counted)."""
    dt, L = model.dt, model.wheelbase
    kappa = np.tan(steer) / L
    a_lat = v * v * kappa
    moving = v > 0
    both = moving[1:] & moving[:-1] & (direction[1:] == direction[:-1])
    jerk = (v[1:] ** 2) * np.abs(np.diff(kappa)) / dt
    fx, fy, fyaw = x[-1], y[-1], yaw[-1]
    inside = abs(fx - goal[0]) <= goal_tolerance and abs(fy - goal[1]) <= goal_tolerance
    if len(goal) == 3:
        inside = inside and abs(float(wrap(fyaw - goal[2]))) <= heading_tolerance
    collisions = 0
    if world is not None:
        driven = np.column_stack([x, y, yaw])
        keep = np.concatenate([[True], np.hypot(np.diff(x), np.diff(y)) > _STILL])
        collisions = len(invalid_pose_indices(driven[keep], world, model.min_turning_radius, footprint))
    return TrackingReport(
        max_cross_track_m=float(np.abs(e_y).max()),
        rms_cross_track_m=float(np.sqrt(np.mean(e_y ** 2))),
        max_heading_error_rad=float(np.abs(e_psi).max()),
        steering_rate_saturated_s=float(np.count_nonzero(saturated & moving) * dt),
        max_lateral_accel=float(np.abs(a_lat).max()),
        max_lateral_jerk=float(jerk[both].max()) if both.any() else 0.0,
        final_position_error_m=float(math.hypot(fx - reference.x[-1], fy - reference.y[-1])),
        reached_goal=bool(inside),
        collisions=int(collisions),
    )
