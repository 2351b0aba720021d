"""Dubins-car kinematics and the per-resolution motion lattice (paper eq. 1-4).

The vehicle drives forward only at a constant speed v and picks one of three
angular velocities omega in {-v/rho, 0, +v/rho} for one time step dt.  Every
action is integrated exactly: a turning action is a circular arc of radius rho,
the straight action a segment, so successor states never drift off the arc.

Resolution level i (paper eq. 2-4)::

    dtheta = 2 pi / (4 i)                       [rad]
    dt     = L dtheta / (v tan(phi_max))        [s]   (each turn sweeps dtheta)
    step   = v dt = rho dtheta                  [m]   (arc length of any action)
    dx     = step                               [m]   (cell size of the lattice)

Choice of dx: the paper writes ``dx = dt / i`` without units.  We read it as
``dx = v dt(1) / i``: the distance one action covers at level 1, divided by i,
which equals the action length at level i.  At i = 1 this is 0.8978 m for the
TXT-1, so the goal region (a dx square) admits exactly the ten-step, 8.98 m
path of the paper's open scenario, and one straight action moves one cell.

Motion models: a :class:`MotionModel` is how the car may move, built once from the settings
(:meth:`MotionModel.from_settings`): its :class:`Primitive` table (the paper's three actions,
the same in reverse for ``reeds_shepp``, or any other, e.g. gentler arcs), the steering family of
its exact connections, the reverse and direction-change penalties, the lower bound and the
heuristic neighbourhood.  The search, its shots, the heuristics, the optimiser, routes, the
connection checker and the planner read it instead of the setting's name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import InvalidInput, truncate
from .steering import Dubins, ReedsShepp, Steering, arc_samples

#: Steering actions: right, straight, left (sign of omega).
ACTIONS = (-1, 0, 1)


@dataclass(frozen=True)
class Primitive:
    """One motion of the lattice: hold a steering along an arc, driving one way.

    Parameters
    ----------
    steering : int or float
        Signed curvature as a fraction of the vehicle's largest, 1 / rho: -1 full right, 0
        straight, +1 full left (e.g. 0.5 half the curvature), in [-1, 1].
    direction : int
        +1 forward, -1 reverse.
    length : float
        Arc length in lattice steps (rho dtheta), > 0: 1 for the paper's actions.  A turning
        primitive must end on a lattice heading: ``steering * length`` a whole number.
    """

    steering: int | float
    direction: int
    length: float = 1.0

    def __post_init__(self) -> None:
        for name in ("steering", "length"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidInput(f"Primitive.{name} must be a finite number, got {value!r}")
        if not -1 <= self.steering <= 1:
            raise InvalidInput(f"Primitive.steering must be in [-1, 1] (a fraction of full lock), "
                               f"got {self.steering:.6g}")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise InvalidInput(f"Primitive.direction must be +1 (forward) or -1 (reverse), got {self.direction!r}")
        if not self.length > 0:
            raise InvalidInput(f"Primitive.length must be > 0 lattice steps, got {self.length:.6g}")
        turn = self.steering * self.length
        if abs(turn - round(turn)) > 1e-9:
            raise InvalidInput(f"Primitive(steering {self.steering:.6g}, length {self.length:.6g} steps) turns "
                               f"{turn:.6g} lattice headings: it must end on one (steering x length whole)")

    @property
    def turn(self) -> int:
        """Heading change in lattice steps: + left, - right (reversing while steering left turns right)."""
        return round(self.steering * self.length) * self.direction


#: The motion primitives of each named motion model, in the order the search tries them.  ``dubins``
#: is the paper's car (forward only); ``reeds_shepp`` adds the same three steerings in reverse.
MOTION_MODELS: dict[str, tuple[Primitive, ...]] = {
    "dubins": tuple(Primitive(a, 1) for a in ACTIONS),
    "reeds_shepp": tuple(Primitive(a, 1) for a in ACTIONS) + tuple(Primitive(a, -1) for a in ACTIONS),
}

#: The motion model of the paper's car, in paper mode whatever the settings say.
PAPER_MOTION_MODEL = "dubins"


def _named_primitives(name) -> tuple[Primitive, ...]:
    """The primitives of a model of :data:`MOTION_MODELS`, or InvalidInput naming the choices."""
    if not isinstance(name, str) or name not in MOTION_MODELS:
        raise InvalidInput(f"motion_model must be one of {', '.join(MOTION_MODELS)}, got {truncate(repr(name), 80)}")
    return MOTION_MODELS[name]


def _penalty(value, name: str, low: float, unit: str) -> float:
    """A penalty setting as a float: a finite number >= ``low``, or InvalidInput."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= low):
        shown = f"{value:.6g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else repr(value)
        raise InvalidInput(f"{name} must be a finite number >= {low:g}{unit}, got {shown}")
    return float(value)


@dataclass(frozen=True)
class MotionModel:
    """How the car may move, for every part of the planner: built once (:meth:`from_settings`).

    The search takes its primitives and penalties (through its :class:`Lattice`), its shots and
    the optimiser its steering, the heuristic its neighbourhood, the connection checker its
    penalties, and every lower bound comes from :meth:`lower_bound`.  A new model is new data:
    other primitives (say, half the steering besides full lock), a steering family, penalties.

    Parameters
    ----------
    name : str
        What a plan reports as its motion model, e.g. ``dubins`` or ``reeds_shepp``.
    primitives : tuple of Primitive
        The search's moves, in the order it tries them (at least one).
    steering : terrain_planner.steering.Steering
        The exact connections of the analytic expansion and the optimisation, and the lower bound.
    reverse_penalty : float
        Cost factor of driving in reverse, on reverse primitives and reverse segments alike (>= 1).
    change_direction_penalty : float
        Cost of each change between forward and reverse, a cusp [m] (>= 0).
    heuristic : str
        The cost-to-goal heuristic the search is guided by (a name of
        :data:`.heuristics.HEURISTICS`): for ``dubins`` and ``reeds_shepp``, the wavefront's
        neighbourhood.

    A model whose primitives all drive forward never charges either penalty: it has no reverse
    move and no cusp.
    """

    name: str
    primitives: tuple
    steering: Steering
    reverse_penalty: float = 1.0
    change_direction_penalty: float = 0.0
    heuristic: str = "dubins"

    def __post_init__(self) -> None:
        primitives = tuple(self.primitives)
        if not primitives or not all(isinstance(p, Primitive) for p in primitives):
            raise InvalidInput(f"a motion model needs one Primitive or more, got {self.primitives!r}")
        object.__setattr__(self, "primitives", primitives)
        # The one check of the penalties, whoever built the model.
        object.__setattr__(self, "reverse_penalty", _penalty(self.reverse_penalty, "reverse_penalty", 1.0, ""))
        object.__setattr__(self, "change_direction_penalty",
                           _penalty(self.change_direction_penalty, "change_direction_penalty", 0.0, " m"))

    @classmethod
    def named(cls, name: str, vehicle: VehicleParams, heuristic: str = "dubins", reverse_penalty: float = 1.0,
              change_direction_penalty: float = 0.0) -> MotionModel:
        """A model of :data:`MOTION_MODELS` for a vehicle: its primitives, and Reeds-Shepp steering
        if they reverse, Dubins otherwise, of the vehicle's turning radius.  A reversing car's
        ``dubins`` heuristic becomes the ``reeds_shepp`` neighbourhood (the forward-only wavefront
        overestimates backing up)."""
        primitives = _named_primitives(name)
        rho = vehicle.min_turning_radius
        reverses = any(p.direction < 0 for p in primitives)
        steering = ReedsShepp(rho) if reverses else Dubins(rho)
        if reverses and heuristic == "dubins":
            heuristic = "reeds_shepp"
        return cls(name, primitives, steering, reverse_penalty, change_direction_penalty, heuristic)

    @classmethod
    def from_settings(cls, settings) -> MotionModel:
        """The model a :class:`.settings.PlannerSettings` asks for: its ``motion_model`` (the
        paper's forward-only car in paper mode), heuristic and penalties, its vehicle's radius."""
        _named_primitives(settings.motion_model)   # refused in paper mode too
        name = PAPER_MOTION_MODEL if settings.paper_mode else settings.motion_model
        return cls.named(name, settings.vehicle, settings.heuristic, settings.reverse_penalty,
                         settings.change_direction_penalty)

    @cached_property
    def reverses(self) -> bool:
        """Whether a primitive drives in reverse."""
        return any(p.direction < 0 for p in self.primitives)

    @property
    def backward_factor(self) -> float:
        """Cost factor of a wavefront's backward move: ``reverse_penalty`` when the car reverses, 1
        for a forward car (the paper's ``reeds_shepp`` neighbourhood, backing up as cheap)."""
        return self.reverse_penalty if self.reverses else 1.0

    @cached_property
    def junction(self):
        """``junction(path_a, path_b)``: what it costs where two paths meet [m], the cusp penalty
        when the direction of travel changes there; None for a car that never changes direction."""
        if not self.reverses:
            return None
        penalty = self.change_direction_penalty

        def junction(a, b) -> float:
            last, first = a.end_directions[1], b.end_directions[0]
            return penalty if last and first and last != first else 0.0
        return junction

    def lower_bound(self, start, goal) -> float:
        """Length of the shortest connection from a pose to a goal pose (x, y, theta) or point
        (x, y) [m], obstacles ignored: no path of this car costs less (terrain costs >= 1)."""
        if len(goal) == 2:
            return self.steering.length_to_point(start, goal)
        return self.steering.length(start, goal)


@dataclass(frozen=True)
class VehicleParams:
    """A car-like robot modelled as a Dubins vehicle.

    Parameters
    ----------
    velocity : float
        Constant forward speed v [m/s], > 0.
    wheelbase : float
        Distance L between front and rear axles [m], > 0.
    max_steer : float
        Maximum steering angle phi_max [rad], in (0, pi/2).
    max_steering_rate : float
        How fast the steering can turn [rad/s], > 0: it bounds how fast the
        curvature may change along a continuous-curvature path.  The TXT-1's
        3.0 rad/s is an estimate (README, "Continuous curvature"): measure yours.
    max_curvature_rate : float
        The same bound given directly as the curvature's change per metre
        sigma_max [1/m^2]; 0 (the default) derives it from
        ``max_steering_rate``.
    footprint : tuple of (float, float)
        The robot's outline, vertices (x [m], y [m]) in the robot frame (x
        forward, origin at the pose reference: the rear axle's centre).
        Empty (the default) for a point robot, as in the paper.
    robot_radius : float
        A round robot's radius [m], used when ``footprint`` is empty (as
        Nav2's ``robot_radius``); 0 for a point robot.
    """

    velocity: float = 1.0
    wheelbase: float = 0.33
    max_steer: float = math.pi / 6
    max_steering_rate: float = 3.0
    max_curvature_rate: float = 0.0
    footprint: tuple = ()
    robot_radius: float = 0.0

    def __post_init__(self) -> None:
        for name in ("velocity", "wheelbase", "max_steer", "max_steering_rate", "max_curvature_rate",
                     "robot_radius"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidInput(f"vehicle.{name} must be a finite number, got {value!r}")
        if self.velocity <= 0:
            raise InvalidInput(f"vehicle.velocity must be > 0 m/s, got {self.velocity}")
        if self.wheelbase <= 0:
            raise InvalidInput(f"vehicle.wheelbase must be > 0 m, got {self.wheelbase}")
        if not 0 < self.max_steer < math.pi / 2:
            raise InvalidInput(
                f"vehicle.max_steer must be in (0, pi/2) rad, got {self.max_steer}")
        if self.max_steering_rate <= 0:
            raise InvalidInput(f"vehicle.max_steering_rate must be > 0 rad/s, got {self.max_steering_rate}")
        if self.max_curvature_rate < 0:
            raise InvalidInput(f"vehicle.max_curvature_rate must be >= 0 1/m^2 (0 = from max_steering_rate), "
                               f"got {self.max_curvature_rate}")
        if self.robot_radius < 0:
            raise InvalidInput(f"vehicle.robot_radius must be >= 0 m, got {self.robot_radius}")
        if self.footprint and self.robot_radius > 0:
            raise InvalidInput("give the vehicle a footprint or a robot_radius, not both")
        if self.footprint:
            from .footprint import Footprint  # checks the outline, naming what is wrong

            outline = Footprint.from_points(self.footprint, "vehicle.footprint")
            object.__setattr__(self, "footprint", outline.vertices)

    @property
    def outline(self):
        """The robot's :class:`.footprint.Footprint`, or None for a point robot."""
        from .footprint import Footprint

        if self.footprint:
            return Footprint(self.footprint)
        if self.robot_radius > 0:
            return Footprint.circle(self.robot_radius)
        return None

    @property
    def min_turning_radius(self) -> float:
        """Minimum turning radius rho = L / tan(phi_max) [m]."""
        return self.wheelbase / math.tan(self.max_steer)

    @property
    def curvature_rate(self) -> float:
        """Largest change of curvature per metre sigma_max [1/m^2].

        ``max_curvature_rate`` when set, else max_steering_rate / (v L): the
        curvature is tan(phi) / L, whose rate d(kappa)/dt = phi' / (L cos^2 phi)
        is smallest at phi = 0, so this is the conservative value; per metre,
        divide by v.
        """
        if self.max_curvature_rate > 0:
            return self.max_curvature_rate
        return self.max_steering_rate / (self.velocity * self.wheelbase)


def arc_points(theta: float, action, length: float, rho: float, n: int) -> np.ndarray:
    """Points along one action, relative to its start position.

    Parameters
    ----------
    theta : float
        Heading at the start [rad].
    action : int or float
        Steering: signed curvature in units of 1 / rho (+1 full left, 0 straight, -1 full right).
    length : float
        Arc length [m]; negative drives the arc in reverse: the robot backs along it, its heading
        still the way it faces.
    rho : float
        Turning radius at full lock [m].
    n : int
        Pieces the action is cut into.

    Returns
    -------
    numpy.ndarray
        (n + 1, 3) array of (dx [m], dy [m], theta [rad]) at arc lengths
        0, length/n, ..., length.
    """
    return arc_samples(0.0, 0.0, theta, action, np.linspace(0.0, length, n + 1), rho)


@dataclass(frozen=True)
class Lattice:
    """The motion lattice of one resolution level i.

    Parameters
    ----------
    vehicle : VehicleParams
        The car.
    level : int
        Resolution level i >= 1.
    heading_offset : float
        Heading of lattice index 0 [rad]: the start heading, so that every state
        the search reaches has a heading exactly on the lattice.
    sample_spacing : float
        Largest distance between consecutive collision / terrain samples along
        an action [m].
    motion : MotionModel, optional
        The primitives the search uses and what reversing costs; the paper's
        forward-only car (``dubins``) by default.
    """

    vehicle: VehicleParams
    level: int
    heading_offset: float = 0.0
    sample_spacing: float = 0.05
    motion: MotionModel | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.level, int) or self.level < 1:
            raise InvalidInput(f"resolution level must be an integer >= 1, got {self.level!r}")
        if not self.sample_spacing > 0:
            raise InvalidInput(f"sample_spacing must be > 0 m, got {self.sample_spacing}")
        if self.motion is None:
            object.__setattr__(self, "motion", MotionModel.named(PAPER_MOTION_MODEL, self.vehicle))
        elif not isinstance(self.motion, MotionModel):
            raise InvalidInput(f"motion must be a MotionModel, got {truncate(repr(self.motion), 80)}")

    @property
    def n_headings(self) -> int:
        """Number of headings 4 i."""
        return 4 * self.level

    @property
    def dtheta(self) -> float:
        """Angular resolution 2 pi / (4 i) [rad]."""
        return 2 * math.pi / self.n_headings

    @property
    def dt(self) -> float:
        """Duration of one action, L dtheta / (v tan(phi_max)) [s]."""
        v = self.vehicle
        return v.wheelbase * self.dtheta / (v.velocity * math.tan(v.max_steer))

    @property
    def step(self) -> float:
        """Arc length of one action, v dt [m]."""
        return self.vehicle.velocity * self.dt

    @property
    def dx(self) -> float:
        """Cell size of the (x, y) grid [m]; see the module docstring."""
        return self.step

    @property
    def reach(self) -> float:
        """Arc length of the longest primitive [m]: ``step`` for the paper's."""
        return max(self.lengths)

    @property
    def samples_per_action(self) -> int:
        """Number of sample intervals along every primitive (the longest's at most ``sample_spacing`` apart)."""
        return max(2, math.ceil(self.reach / self.sample_spacing))

    def heading(self, index):
        """Heading [rad] of lattice heading index (int or array)."""
        return self.heading_offset + np.asarray(index) * self.dtheta

    @property
    def motions(self) -> tuple[Primitive, ...]:
        """The primitive table of the motion model; the search loops over it."""
        return self.motion.primitives

    @cached_property
    def lengths(self) -> tuple[float, ...]:
        """Arc length of each primitive [m]."""
        return tuple(self.step * p.length for p in self.motions)

    @cached_property
    def cost_factors(self) -> tuple[float, ...]:
        """Cost factor of each primitive: 1 forward, the model's ``reverse_penalty`` in reverse."""
        return tuple(1.0 if p.direction > 0 else self.motion.reverse_penalty for p in self.motions)

    @cached_property
    def primitives(self) -> np.ndarray:
        """Swept samples of every primitive from every heading, relative to its start.

        Returns
        -------
        numpy.ndarray
            (4i, A, n + 1, 3) array indexed [heading index, primitive, sample]
            of (dx [m], dy [m], theta [rad]); sample n is the end state.  A
            reverse primitive runs the arc backwards (negative arc length),
            the heading staying the robot's.
        """
        rho = self.vehicle.min_turning_radius
        n = self.samples_per_action
        out = np.empty((self.n_headings, len(self.motions), n + 1, 3))
        for k in range(self.n_headings):
            theta = float(self.heading(k))
            for a_index, (prim, length) in enumerate(zip(self.motions, self.lengths)):
                out[k, a_index] = arc_points(theta, prim.steering, prim.direction * length, rho, n)
        return out

    @cached_property
    def successor_heading(self) -> np.ndarray:
        """(4i, A) lattice heading index after each primitive from each heading."""
        k = np.arange(self.n_headings)[:, None]
        return (k + np.array([p.turn for p in self.motions])[None, :]) % self.n_headings
