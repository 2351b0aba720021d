"""What a finished request reports, built in one place.

A plan (:class:`PlanResult`, with its levels told by :func:`describe_levels`), a route (``routes.RouteResult``) or an error
becomes one :class:`Report`; the CLI's JSON, the node's ``PlannerStatus`` and
the action results are all made from it, so a new output field is one row of
:data:`FIELDS` (plus its ``.msg`` field).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import PlannerError, UnexpectedError
from .vehicle import arc_points

#: Every reported figure: (Report attribute = PlannerStatus field, JSON key of ``plan --json``).
#: The JSON keys carry the units; a failure reports the path figures as null there.
FIELDS = (
    ("explored_states", "explored_states"),
    ("generated_states", "generated_states"),
    ("resolution", "resolution"),
    ("planning_time", "planning_time_s"),
    ("path_length", "length_m"),
    ("path_cost", "cost"),
    ("travel_time", "travel_time_s"),
    ("heuristic", "heuristic"),
    ("lattice_length", "lattice_length_m"),
    ("lattice_cost", "lattice_cost"),
    ("optimize_time", "optimize_time_s"),
    ("cusps", "cusps"),
    ("reverse_length", "reverse_length_m"),
)

#: The figures that exist only with a path (null in a failure's JSON).
_PATH_FIGURES = ("path_length", "path_cost", "travel_time")


@dataclass(frozen=True)
class Report:
    """The outcome and statistics of one request.

    Attributes
    ----------
    status : str
        A ``PlannerStatus`` constant's name (``SUCCESS``, ``NO_PATH``...).
    message : str
        Why it failed, or what each level found.
    explored_states, generated_states : int
        Over every level (and every leg of a route) [count].
    resolution : int
        Level i of the path (a route's finest leg); 0 without a path.
    planning_time : float
        [s].
    path_length : float
        [m]; 0 without a path.
    path_cost : float
        Terrain cost integral plus penalties [normalised m].
    travel_time : float
        length / v [s].
    heuristic : str
        The heuristic built.
    lattice_length : float
        The search's path before optimisation [m].
    lattice_cost : float
        Its cost [normalised m].
    optimize_time : float
        [s].
    cusps : int
        Changes between forward and reverse [count].
    reverse_length : float
        Length driven in reverse [m].
    """

    status: str
    message: str = ""
    explored_states: int = 0
    generated_states: int = 0
    resolution: int = 0
    planning_time: float = 0.0
    path_length: float = 0.0
    path_cost: float = 0.0
    travel_time: float = 0.0
    heuristic: str = ""
    lattice_length: float = 0.0
    lattice_cost: float = 0.0
    optimize_time: float = 0.0
    cusps: int = 0
    reverse_length: float = 0.0

    @property
    def found(self) -> bool:
        """Whether the request produced a path."""
        return self.status == "SUCCESS"

    def figures(self) -> dict:
        """Every figure of :data:`FIELDS` by its Report (= PlannerStatus) name."""
        return {name: getattr(self, name) for name, _ in FIELDS}

    def json(self) -> dict:
        """The JSON fields every ``plan --json`` object starts with (units in the keys)."""
        out = {"found": self.found, "status": self.status, "message": self.message}
        for name, key in FIELDS:
            out[key] = None if not self.found and name in _PATH_FIGURES else getattr(self, name)
        return out


def report_of_plan(result, message: str = "") -> Report:
    """The Report of a found path (:class:`PlanResult`)."""
    return Report("SUCCESS", message, int(result.explored_states), int(result.generated_states),
                  int(result.resolution), float(result.planning_time), float(result.length), float(result.cost),
                  float(result.travel_time), str(result.heuristic), float(result.lattice_length),
                  float(result.lattice_cost), float(result.optimize_time), int(result.cusps),
                  float(result.reverse_length))


def report_of_route(route, velocity: float, heuristic: str) -> Report:
    """The Report of a route (``routes.RouteResult``): its length and cost, the legs' counts summed; the
    message gives the order and each leg's cost."""
    legs = route.legs
    costs = ", ".join(f"{c:.3f}" for c in route.leg_costs)
    given = "" if route.given_order_cost is None else f", given order {route.given_order_cost:.3f}"
    message = (f"route through {len(legs)} goals in order {list(route.order)} ({route.order_method}{given}); "
               f"leg costs {costs}")
    return Report("SUCCESS", message, sum(int(leg.explored_states) for leg in legs),
                  sum(int(leg.generated_states) for leg in legs), max(int(leg.resolution) for leg in legs),
                  float(route.planning_time), float(route.length), float(route.cost), float(route.length / velocity),
                  heuristic, float(sum(leg.lattice_length for leg in legs)),
                  float(sum(leg.lattice_cost for leg in legs)), float(sum(leg.optimize_time for leg in legs)),
                  int(route.cusps), float(route.reverse_length))


def report_of_error(error: BaseException, heuristic: str, planning_time: float = 0.0, prefix: str = "") -> Report:
    """The Report of a failure: the one place an exception becomes a status name and a message.

    Parameters
    ----------
    error : BaseException
        A core ``PlannerError`` (anything else is wrapped as an unexpected one).
    heuristic : str
        The heuristic of the settings in use.
    planning_time : float
        Time spent before the failure [s].
    prefix : str
        Put before the message, e.g. ``"map rejected: "``.
    """
    if not isinstance(error, PlannerError):
        error = UnexpectedError("reading the input", error)
    text = str(error)
    if error.levels:
        text += f" ({describe_levels(error.levels)})"
    return Report(error.status, prefix + text, int(error.explored_states), int(error.generated_states), 0,
                  float(planning_time), heuristic=str(heuristic))


@dataclass
class PlanResult:
    """A found path and how it was found.

    Attributes
    ----------
    states : numpy.ndarray
        (N, 3) lattice states (x [m], y [m], theta [rad]).
    actions : numpy.ndarray
        (N - 1,) action from each state: -1 right, 0 straight, +1 left.
    times : numpy.ndarray
        (N,) time at which each state is reached [s].
    path : numpy.ndarray
        (M, 3) the same path sampled along its arcs, at most ``path_spacing``
        apart (x [m], y [m], theta [rad]).
    length : float
        Path length [m].
    cost : float
        Integral of the normalised terrain cost along the path [m].
    travel_time : float
        length / v [s].
    resolution : int
        Level i that produced the path.
    heuristic : str
    explored_states, generated_states : int
        Over every level tried.
    levels : list of dict
        Every level tried, in order, found or not: ``level``, ``found``,
        ``explored``, ``generated`` (states at that level), ``heuristic_time``
        [s] (0 when cached), ``search_time`` [s], ``time`` [s] (the level's
        wall time), ``cost`` (None without a path) and ``outcome`` (``path``,
        ``NO_PATH`` or the status that stopped it).
    tree : numpy.ndarray
        (G, 5) parent state and primitive of every generated state, for drawing
        the explored arcs (level that produced the path): the parent's x [m],
        y [m], theta [rad], the primitive's steering and its signed length in
        lattice steps (+1 / -1 forward / reverse for the paper's actions).
    heuristic_time, search_time, planning_time : float
        [s], over all levels.
    step : float
        Arc length of one action at ``resolution`` [m].
    rho : float
        Minimum turning radius [m].
    goal_half_width : float
        Half-width of the goal square the path was accepted in [m].
    lattice_path : numpy.ndarray
        (K, 3) the search's path (lattice actions, then the analytic shot if
        any), sampled as ``path`` is; the same as ``path`` without
        optimisation.
    lattice_length, lattice_cost : float
        Length [m] and terrain cost [normalised m] of ``lattice_path``.
    optimize_time : float
        Time spent optimising the path [s].
    shot : bool
        Whether the path ends with an analytic shot, on the goal point (and
        heading) itself, rather than somewhere in the goal square.
    words : list of str
        The steering word of each exact piece of ``path`` (``L``, ``S``,
        ``R`` letters), in order.
    curvature : numpy.ndarray
        (M,) signed curvature at each point of ``path`` [1/m] (left > 0).
    continuous_curvature : bool
        Whether ``path`` is continuous in curvature (clothoid turns).
    max_curvature_rate : float
        The curvature rate sigma_max it was built for [1/m^2].
    curvature_note : str
        Why the path is not continuous in curvature although that was asked
        (no collision-free clothoid connection, or reverse segments), else
        empty.
    directions : numpy.ndarray
        (M,) direction of travel from each point of ``path``: +1 forward, -1
        reverse (the last point repeats the one before it).
    cusps : int
        Changes of direction along ``path``.
    motion_model : str
        ``dubins`` or ``reeds_shepp``, as planned.
    footprint : tuple or None
        The outline checked along the path (vertices [m], robot frame), or
        None for a point robot.
    """

    states: np.ndarray
    actions: np.ndarray
    times: np.ndarray
    path: np.ndarray
    length: float
    cost: float
    travel_time: float
    resolution: int
    heuristic: str
    explored_states: int
    generated_states: int
    levels: list
    tree: np.ndarray = field(repr=False)
    heuristic_time: float = 0.0
    search_time: float = 0.0
    planning_time: float = 0.0
    step: float = 0.0
    rho: float = 0.0
    goal_half_width: float = 0.0
    lattice_path: np.ndarray | None = field(default=None, repr=False)
    lattice_length: float = 0.0
    lattice_cost: float = 0.0
    optimize_time: float = 0.0
    shot: bool = False
    words: list = field(default_factory=list, repr=False)
    curvature: np.ndarray | None = field(default=None, repr=False)
    continuous_curvature: bool = False
    max_curvature_rate: float = 0.0
    curvature_note: str = ""
    directions: np.ndarray | None = field(default=None, repr=False)
    cusps: int = 0
    motion_model: str = "dubins"
    footprint: tuple | None = None

    @property
    def reverse_length(self) -> float:
        """Length of ``path`` driven in reverse [m] (along its polyline)."""
        return reverse_length(self.path, self.directions)

    def explored_arcs(self, samples: int = 6) -> np.ndarray:
        """Every generated primitive as a polyline, (G, samples + 1, 2) [m]."""
        out = np.empty((len(self.tree), samples + 1, 2))
        for n, (x, y, theta, steering, steps) in enumerate(self.tree):
            out[n] = arc_points(theta, steering, steps * self.step, self.rho, samples)[:, :2] + (x, y)
        return out


def reverse_length(path: np.ndarray, directions: np.ndarray | None) -> float:
    """Length of a sampled path driven in reverse [m], along its polyline.

    Parameters
    ----------
    path : numpy.ndarray
        (M, 2+) points (x [m], y [m], ...).
    directions : numpy.ndarray or None
        (M,) direction of travel from each point (+1 / -1); None for forward only.
    """
    if directions is None or len(path) < 2:
        return 0.0
    steps = np.hypot(*np.diff(np.asarray(path)[:, :2], axis=0).T)
    return float(steps[np.asarray(directions)[:-1] < 0].sum())


def describe_levels(levels: list) -> str:
    """One line on what each level found, e.g. ``level 1: NO_PATH, 268 explored, 301 generated, 0.012 s``."""
    return "; ".join(f"level {lv['level']}: {lv['outcome']}, {lv['explored']} explored, "
                     f"{lv['generated']} generated, {lv['time']:.3f} s" for lv in levels)
