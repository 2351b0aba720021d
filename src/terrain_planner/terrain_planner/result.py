"""What a finished request reports, built in one place.

A plan (``planner.PlanResult``), a route (``routes.RouteResult``) or an error
becomes one :class:`Report`; the CLI's JSON, the node's ``PlannerStatus`` and
the action results are all made from it, so a new output field is one row of
:data:`FIELDS` (plus its ``.msg`` field).
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import PlannerError, UnexpectedError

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
    """The Report of a found path (``planner.PlanResult``)."""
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
    from .planner import describe_levels  # planner imports this module's users; read it late

    if not isinstance(error, PlannerError):
        error = UnexpectedError("reading the input", error)
    text = str(error)
    if error.levels:
        text += f" ({describe_levels(error.levels)})"
    return Report(error.status, prefix + text, int(error.explored_states), int(error.generated_states), 0,
                  float(planning_time), heuristic=str(heuristic))
