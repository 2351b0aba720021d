"""Every vehicle and planner parameter of a plan, validated once (:class:`PlannerSettings`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

from .errors import InvalidInput
from .heuristics import HEURISTICS
from .search import COST_MODELS
from .vehicle import Lattice, MotionModel, VehicleParams

@dataclass(frozen=True)
class PlannerSettings:
    """Every vehicle and planner parameter, validated once.

    Parameters
    ----------
    vehicle : VehicleParams
        The car (TXT-1 by default).
    heuristic : str
        ``manhattan``, ``dubins`` (default), ``reeds_shepp``, ``chebyshev`` or
        ``none`` (Dijkstra).
    max_resolution : int
        Highest level i tried (>= 1).
    max_planning_time : float
        Budget for one plan, heuristics included [s], > 0.
    max_iterations : int
        Budget of explored states over all levels (>= 1).
    max_grid_states : int
        Largest (x, y, theta) grid one level may use [states]; the wavefront
        and the search keep about 50 bytes per state, so the default of 30
        million bounds a level near 1.5 GB.  A finer level is not tried.
    goal_tolerance : float
        Half-width of the square goal region [m]; 0 means dx / 2 of each level
        (the paper's goal region of one cell).
    goal_heading : bool
        Whether the goal's heading must be met.
    goal_heading_tolerance : float
        Allowed heading error when ``goal_heading`` [rad].
    anytime : bool
        Keep refining to finer levels while time lasts, return the cheapest.
    cost_model : str
        ``integral`` (default) or ``paper_eq5``; see :mod:`.search`.
    sample_spacing : float
        Largest gap between collision and terrain samples along an action [m];
        shrunk to fit the finest raster cell.
    path_spacing : float
        Largest gap between points of the dense output path [m].
    analytic_expansion : bool
        Try exact Dubins shots to the goal during the search (beyond the
        paper; with ``cost_model`` integral only, see :mod:`.search`).
    optimize_path : bool
        Replace the lattice path by cheaper exact Dubins connections after
        the search (beyond the paper; see :mod:`.optimize`).
    continuous_curvature : bool
        Publish a continuous-curvature path: clothoid turns within the
        curvature rate of ``vehicle`` (beyond the paper, its future work; see
        :mod:`.steering.cc`).  Where no collision-free one exists, the Dubins
        path is kept and ``PlanResult.curvature_note`` says why.
    refine_grid_states : int
        Once a level finds a path, the next finer level is searched too, and
        the cheaper path kept, when its (x, y, theta) grid has at most this
        many states [states] and the path is not already within 0.5 % of the
        lower bound (beyond the paper: on small maps the first level's quarter
        turns make loops that no optimisation undoes); 0 turns it off.
    motion_model : str
        ``dubins`` (forward only, the paper's car) or ``reeds_shepp`` (reverse
        gear too): the primitives of the search, and the exact connections of
        the analytic expansion and the optimisation.
    reverse_penalty : float
        Factor on the cost of driving in reverse (>= 1; Smac's default 2).
    change_direction_penalty : float
        Cost of each change between forward and reverse, a cusp [m] (>= 0).
    paper_mode : bool
        The paper's method unchanged: every addition beyond it is off,
        whatever the switches above say (the robot a point, forward only).
    """

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    heuristic: str = "dubins"
    max_resolution: int = 4
    max_planning_time: float = 5.0
    max_iterations: int = 2_000_000
    max_grid_states: int = 30_000_000
    goal_tolerance: float = 0.0
    goal_heading: bool = False
    goal_heading_tolerance: float = math.pi / 4
    anytime: bool = False
    cost_model: str = "integral"
    sample_spacing: float = 0.05
    path_spacing: float = 0.05
    analytic_expansion: bool = True
    optimize_path: bool = True
    continuous_curvature: bool = True
    refine_grid_states: int = 50_000
    motion_model: str = "dubins"
    reverse_penalty: float = 2.0
    change_direction_penalty: float = 1.0
    paper_mode: bool = False

    def __post_init__(self) -> None:
        if self.heuristic not in HEURISTICS:
            raise InvalidInput(f"heuristic must be one of {', '.join(HEURISTICS)}, got {self.heuristic!r}")
        if self.cost_model not in COST_MODELS:
            raise InvalidInput(f"cost_model must be one of {', '.join(COST_MODELS)}, got {self.cost_model!r}")
        if not isinstance(self.max_resolution, int) or not 1 <= self.max_resolution <= 64:
            raise InvalidInput(f"max_resolution must be an integer in 1..64, got {self.max_resolution!r}")
        if not isinstance(self.max_iterations, int) or self.max_iterations < 1:
            raise InvalidInput(f"max_iterations must be an integer >= 1, got {self.max_iterations!r}")
        if not isinstance(self.max_grid_states, int) or self.max_grid_states < 1:
            raise InvalidInput(f"max_grid_states must be an integer >= 1, got {self.max_grid_states!r}")
        if not isinstance(self.refine_grid_states, int) or self.refine_grid_states < 0:
            raise InvalidInput(f"refine_grid_states must be an integer >= 0, got {self.refine_grid_states!r}")
        checks = {
            "max_planning_time": (self.max_planning_time, 0.0, False),
            "goal_tolerance": (self.goal_tolerance, 0.0, True),
            "goal_heading_tolerance": (self.goal_heading_tolerance, 0.0, True),
            "sample_spacing": (self.sample_spacing, 0.0, False),
            "path_spacing": (self.path_spacing, 0.0, False),
        }
        for name, (value, low, inclusive) in checks.items():
            if not isinstance(value, (int, float)) or not math.isfinite(value) or \
                    value < low or (value == low and not inclusive):
                sign = ">=" if inclusive else ">"
                raise InvalidInput(f"{name} must be a finite number {sign} {low}, got {value!r}")
        self.motion  # the motion model, built here once: it checks motion_model and the penalties
        if self.goal_heading_tolerance > math.pi:
            raise InvalidInput(f"goal_heading_tolerance must be <= pi rad, got {self.goal_heading_tolerance}")

    @property
    def uses_shots(self) -> bool:
        """Whether the search tries analytic shots (on, not paper mode, integral cost model)."""
        return self.analytic_expansion and not self.paper_mode and self.cost_model == "integral"

    @property
    def optimizes(self) -> bool:
        """Whether the path is optimised after the search (on and not paper mode)."""
        return self.optimize_path and not self.paper_mode

    @cached_property
    def motion(self) -> MotionModel:
        """The motion model these settings describe (:meth:`.vehicle.MotionModel.from_settings`)."""
        return MotionModel.from_settings(self)

    @property
    def reverses(self) -> bool:
        """Whether the car may reverse (``reeds_shepp`` and not paper mode)."""
        return self.motion.reverses

    @property
    def footprint(self):
        """The robot's outline (:class:`.footprint.Footprint`), or None for a point robot (always in
        paper mode)."""
        return None if self.paper_mode else self.vehicle.outline

    @property
    def search_heuristic(self) -> str:
        """The heuristic built: ``heuristic``, except that a reversing car's ``dubins`` becomes the
        paper's ``reeds_shepp`` neighbourhood (the forward-only wavefront overestimates backing up)."""
        return self.motion.heuristic

    @property
    def smooths(self) -> bool:
        """Whether the path is made continuous in curvature (on and not paper mode)."""
        return self.continuous_curvature and not self.paper_mode

    def goal_half_width(self, level: int = 1) -> float:
        """Half-width of the square goal region at a resolution level [m]: ``goal_tolerance``, or
        half a lattice cell (dx / 2) when it is 0."""
        if self.goal_tolerance > 0:
            return self.goal_tolerance
        return Lattice(self.vehicle, level).dx / 2
