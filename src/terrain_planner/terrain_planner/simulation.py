"""A simulated car that drives a plan: the kinematic bicycle and its steering servo (issue 21).

The car is a kinematic bicycle whose reference point is the rear axle's centre, the pose the
planner plans (x [m], y [m], yaw [rad]).  Its front wheel is steered by a servo; the curvature
of the path the rear axle then traces is kappa = tan(steer) / L [1/m] (L the wheelbase).  The
simulation is sampled at ``control_rate``: once a step the tracker commands a steering angle,
the :class:`Servo` turns towards it (dead time, then first-order lag, then the rate limit, then
the steering limit) and the car drives the step's distance with the servo's steer held, which
is an arc of constant curvature integrated exactly by :func:`advance`.

Modelled on what Autoware's simple_planning_simulator calls a delayed steering model (dead time
plus first-order lag with a rate limit); speed has no dynamics here: the car drives the
commanded speed times (1 + ``speed_error``) at once.

Nothing here imports ROS.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from .errors import InvalidInput

#: The TXT-1's figures (:class:`.vehicle.VehicleParams` defaults): wheelbase [m], steering
#: limit [rad], servo rate [rad/s], speed [m/s].
TXT1 = {"wheelbase": 0.33, "max_steer": math.pi / 6, "max_steering_rate": 3.0, "speed": 1.0}

# Relative slack on the rate limit: a request this close to the limit is not "at" it.
_RATE_SLACK = 1e-6


def wrap(angle):
    """Angle(s) wrapped to [-pi, pi) [rad]."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _number(name: str, value, low: float | None = None, high: float | None = None, low_open: bool = False,
            allow_inf: bool = False) -> float:
    """``value`` as a float within its bounds, or InvalidInput naming the field and the value."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidInput(f"CarModel.{name} must be a number, got {value!r}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        raise InvalidInput(f"CarModel.{name} must be finite, got {value!r}")
    if low is not None and (value < low or (low_open and value == low)):
        raise InvalidInput(f"CarModel.{name} must be {'>' if low_open else '>='} {low:g}, got {value:.6g}")
    if high is not None and value >= high:
        raise InvalidInput(f"CarModel.{name} must be < {high:.6g}, got {value:.6g}")
    return value


@dataclass(frozen=True)
class CarModel:
    """The simulated car: geometry, steering servo, control rate, speed and deliberate errors.

    Parameters
    ----------
    wheelbase : float
        Distance L between the axles [m], > 0.
    max_steer : float
        Steering limit phi_max [rad], in (0, pi/2).
    max_steering_rate : float
        The servo's rate limit [rad/s], > 0 (the vehicle block's ``max_steering_rate``).
    steering_lag : float
        Time constant of the servo's first-order lag [s], >= 0; 0 for none.
    dead_time : float
        The servo's dead time [s], >= 0, rounded to whole control steps; 0 for none.
    control_rate : float
        Control and integration rate [Hz], > 0 (default 50).
    speed : float
        Commanded cruise speed [m/s], > 0 (default 1).
    max_lateral_accel : float
        Lateral acceleration limit [m/s^2], > 0 (default inf): where the reference's curvature
        kappa asks for more, the car slows to sqrt(max_lateral_accel / |kappa|).
    speed_error : float
        Fraction e > -1: the car drives (1 + e) times the commanded speed (default 0).
    initial_error : tuple of float
        (dx [m], dy [m], dyaw [rad]) of the car's start pose from the path's first pose, in the
        frame of that pose (x forward, y left); default (0, 0, 0).
    """

    wheelbase: float = TXT1["wheelbase"]
    max_steer: float = TXT1["max_steer"]
    max_steering_rate: float = TXT1["max_steering_rate"]
    steering_lag: float = 0.0
    dead_time: float = 0.0
    control_rate: float = 50.0
    speed: float = TXT1["speed"]
    max_lateral_accel: float = math.inf
    speed_error: float = 0.0
    initial_error: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        checks = {
            "wheelbase": dict(low=0.0, low_open=True),
            "max_steer": dict(low=0.0, low_open=True, high=math.pi / 2),
            "max_steering_rate": dict(low=0.0, low_open=True),
            "steering_lag": dict(low=0.0),
            "dead_time": dict(low=0.0),
            "control_rate": dict(low=0.0, low_open=True),
            "speed": dict(low=0.0, low_open=True),
            "max_lateral_accel": dict(low=0.0, low_open=True, allow_inf=True),
            "speed_error": dict(low=-1.0, low_open=True),
        }
        for name, bounds in checks.items():
            object.__setattr__(self, name, _number(name, getattr(self, name), **bounds))
        error = self.initial_error
        try:
            error = tuple(error)
        except TypeError:
            raise InvalidInput(f"CarModel.initial_error must be (dx, dy, dyaw), got {error!r}") from None
        if len(error) != 3:
            raise InvalidInput(f"CarModel.initial_error must be 3 numbers (dx [m], dy [m], dyaw [rad]), "
                               f"got {len(error)}: {error!r}")
        object.__setattr__(self, "initial_error",
                           tuple(_number(f"initial_error[{k}]", v) for k, v in enumerate(error)))

    @classmethod
    def txt1(cls, **overrides) -> CarModel:
        """The TXT-1 (wheelbase 0.33 m, steering limit pi/6 rad, servo 3 rad/s, 1 m/s) with any
        field replaced by ``overrides``."""
        return replace(cls(), **overrides)

    @classmethod
    def from_vehicle(cls, vehicle, **kw) -> CarModel:
        """The car a :class:`.vehicle.VehicleParams` describes (its wheelbase, steering limit,
        servo rate and velocity as ``speed``), other fields from ``kw``."""
        base = dict(wheelbase=vehicle.wheelbase, max_steer=vehicle.max_steer,
                    max_steering_rate=vehicle.max_steering_rate, speed=vehicle.velocity)
        base.update(kw)
        return cls(**base)

    @property
    def dt(self) -> float:
        """Control period 1 / control_rate [s]."""
        return 1.0 / self.control_rate

    @property
    def dead_steps(self) -> int:
        """The dead time in whole control steps."""
        return int(math.floor(self.dead_time * self.control_rate + 0.5 + 1e-9))   # half a step rounds up

    @property
    def min_turning_radius(self) -> float:
        """rho = L / tan(phi_max) [m]."""
        return self.wheelbase / math.tan(self.max_steer)

    @property
    def max_curvature(self) -> float:
        """1 / rho [1/m]."""
        return math.tan(self.max_steer) / self.wheelbase

    @property
    def servo_delay(self) -> float:
        """How far the servo's output trails a ramp command [s]: the dead time (in steps) plus the
        lag's time constant (a first-order lag follows a ramp that much late) plus half a step
        (the steer is held over the step, so it acts, on average, half a step late)."""
        return self.dead_steps * self.dt + self.steering_lag + 0.5 * self.dt


class Servo:
    """The steering actuator as a state machine, stepped once per control period.

    Each :meth:`update` passes the command through, in order: a dead-time buffer (the command
    given ``dead_steps`` updates ago comes out), a first-order lag of time constant tau (the
    steer moves (u - steer)(1 - exp(-dt / tau)) towards it, the exact step of
    steer' = (u - steer) / tau; all the way with tau = 0), the rate limit (at most
    ``max_steering_rate * dt`` per step) and the steering limit (+-``max_steer``).

    Parameters
    ----------
    model : CarModel
    steer : float
        Initial steering angle [rad]; the dead-time buffer starts full of it.

    Attributes
    ----------
    steer : float
        The current steering angle [rad].
    saturated : bool
        Whether the last update was cut by the rate limit.
    """

    def __init__(self, model: CarModel, steer: float = 0.0) -> None:
        if not isinstance(model, CarModel):
            raise InvalidInput(f"Servo needs a CarModel, got {type(model).__name__}")
        steer = float(steer)
        if not (math.isfinite(steer) and abs(steer) <= model.max_steer):
            raise InvalidInput(f"Servo steer must be within +-{model.max_steer:.6g} rad, got {steer!r}")
        self.model = model
        self.steer = steer
        self.saturated = False
        self._buffer = deque([steer] * model.dead_steps)
        self._gain = 1.0 if model.steering_lag == 0 else -math.expm1(-model.dt / model.steering_lag)
        self._max_step = model.max_steering_rate * model.dt

    def update(self, command: float) -> float:
        """Advance the servo one control step towards ``command`` [rad]; returns the steer [rad]
        held over the coming step."""
        command = float(command)
        if not math.isfinite(command):
            raise InvalidInput(f"steering command must be finite, got {command!r}")
        if self._buffer:
            self._buffer.append(command)
            command = self._buffer.popleft()
        # A command beyond the lock is the lock (so the rate limit is not blamed for what the lock holds).
        command = max(-self.model.max_steer, min(self.model.max_steer, command))
        change = (command - self.steer) * self._gain
        self.saturated = abs(change) > self._max_step * (1 + _RATE_SLACK)
        change = max(-self._max_step, min(self._max_step, change))
        self.steer = max(-self.model.max_steer, min(self.model.max_steer, self.steer + change))
        return self.steer

    def settled(self, command: float, tolerance: float = 1e-4) -> bool:
        """Whether the steer and every command still in the dead-time buffer are within
        ``tolerance`` [rad] of ``command`` [rad]: updating further would change nothing."""
        return abs(self.steer - command) <= tolerance and all(abs(c - command) <= tolerance for c in self._buffer)


@dataclass(frozen=True)
class CarState:
    """The car's pose and steering.

    Attributes
    ----------
    x, y : float
        Rear axle centre [m].
    yaw : float
        Heading, the way the car faces [rad], in [-pi, pi).
    steer : float
        Front wheel angle [rad], + left.
    """

    x: float
    y: float
    yaw: float
    steer: float = 0.0

    @property
    def pose(self) -> np.ndarray:
        """(x [m], y [m], yaw [rad])."""
        return np.array([self.x, self.y, self.yaw])


def advance(state: CarState, steer: float, signed_distance: float, wheelbase: float) -> CarState:
    """Drive the kinematic bicycle one step with the steering held: an exact arc.

    The rear axle traces curvature kappa = tan(steer) / L; driving a signed arc length d
    (negative in reverse) turns the heading by kappa d and moves the axle along the chord
    2 sin(kappa d / 2) / kappa, in the direction half-way between the two headings.

    Parameters
    ----------
    state : CarState
        Pose before the step (its ``steer`` is replaced).
    steer : float
        Steering angle held over the step [rad].
    signed_distance : float
        Arc length driven [m], negative in reverse.
    wheelbase : float
        L [m], > 0.

    Returns
    -------
    CarState
        The pose after the step, with ``steer``.
    """
    kappa = math.tan(steer) / wheelbase
    turn = kappa * signed_distance
    half = 0.5 * turn
    # sin(h) / h, stable for a straight step.
    chord = signed_distance * (math.sin(half) / half if abs(half) > 1e-9 else 1.0 - half * half / 6.0)
    mid = state.yaw + half
    yaw = (state.yaw + turn + math.pi) % (2 * math.pi) - math.pi
    return CarState(state.x + chord * math.cos(mid), state.y + chord * math.sin(mid), yaw, steer)
