"""Multiresolution planning: settings, the planner and its result (paper III-C).

Level i = 1, 2, ... rebuilds the lattice and the heuristic at a finer angular
and spatial resolution until a level finds a path.  With ``anytime`` the
planner keeps refining while the time budget lasts and returns the cheapest
path found.  Heuristics depend only on the world, the goal and the level, so a
:class:`Planner` keeps them for the next request with the same world and goal
(a replan from a new start reuses them).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .errors import (GoalInCollision, GoalOutsideMap, GridTooLarge, InvalidInput, NoPathFound, PlannerError,
                     StartInCollision, StartOutsideMap, fmt_tuple)
from .heuristics import HEURISTICS, CellGrid, GoalRegion, Heuristic, build_heuristic
from .connections import ConnectionChecker
from .footprint import FootprintChecker
from .optimize import PathOptimizer, Piece
from .search import COST_MODELS, Budget, Shots, astar
from .steering import ContinuousCurvature, wrap_angle
from .steering.dubins import DubinsPath
from .steering.reeds_shepp import RSPath
from .vehicle import Lattice, MotionModel, VehicleParams, arc_points
from .world import World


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


class Planner:
    """Plans paths for one set of settings and keeps heuristics between plans.

    Parameters
    ----------
    settings : PlannerSettings
    motion : MotionModel, optional
        How the car moves; the settings' model (:attr:`PlannerSettings.motion`) by default.  Another
        model (other primitives, say) plans with the settings' budgets, goal and paths alike.
    """

    def __init__(self, settings: PlannerSettings | None = None, motion: MotionModel | None = None) -> None:
        self.settings = settings or PlannerSettings()
        #: The motion model every level plans with.
        self.motion = self.settings.motion if motion is None else motion
        if not isinstance(self.motion, MotionModel):
            raise InvalidInput(f"motion must be a MotionModel, got {type(self.motion).__name__}")
        # Heuristics per level, for one world and goal: a new start replans without rebuilding them.
        self._cache_world: World | None = None
        self._cache_key = None
        self._cache: dict[int, Heuristic] = {}

    def _refine_next(self, world: World, level: int, start, goal, best) -> bool:
        """Whether to search one more level once ``level`` has found a path (``refine_grid_states``):
        not when the path is already within the shots' tolerance of the lower bound."""
        s = self.settings
        if s.paper_mode or level >= s.max_resolution:
            return False
        if CellGrid.for_world(world, Lattice(s.vehicle, level + 1)).size > s.refine_grid_states:
            return False
        bound = self.motion.lower_bound(start, goal if s.goal_heading else goal[:2])
        return best[0].cost > bound * (1 + Shots.tolerance)

    def lattice(self, level: int, heading_offset: float = 0.0, sample_spacing: float | None = None) -> Lattice:
        """The motion lattice of a level, with this planner's motion model."""
        s = self.settings
        return Lattice(s.vehicle, level, heading_offset, s.sample_spacing if sample_spacing is None else sample_spacing,
                       self.motion)

    def goal_region(self, goal, lattice: Lattice) -> GoalRegion:
        """The goal region of one level for a goal (x, y[, theta])."""
        s = self.settings
        half = s.goal_half_width(lattice.level)
        heading = float(goal[2]) if s.goal_heading and len(goal) > 2 else None
        if s.goal_heading and heading is None:
            raise InvalidInput("goal_heading is set but the goal has no heading")
        return GoalRegion(float(goal[0]), float(goal[1]), half, heading, s.goal_heading_tolerance)

    def plan(self, world: World, start, goal, cancel=None, progress=None, started: float | None = None) -> PlanResult:
        """Plan from a start state to a goal position.

        Parameters
        ----------
        world : World
        start : sequence of float
            (x [m], y [m], theta [rad]).
        goal : sequence of float
            (x [m], y [m]) or (x, y, theta [rad]); the heading is used only
            when ``settings.goal_heading``.
        cancel : object, optional
            Anything with ``is_set()``; set it from another thread to cancel.
        progress : callable, optional
            ``progress(budget)`` about every 0.1 s while planning, from this
            thread (:class:`.search.Budget`: ``level``, ``expansions``,
            ``elapsed()``, ``best_cost``).
        started : float, optional
            ``time.monotonic()`` when the request's time budget began [s]
            (e.g. before its world was built); now by default.

        Raises
        ------
        InvalidInput, StartOutsideMap, GoalOutsideMap, StartInCollision,
        GoalInCollision, NoPathFound, PlanningTimeout, PlanningCanceled
        """
        s = self.settings
        start = _pose(start, "start", 3)
        goal = _pose(goal, "goal", 2)
        budget = Budget(s.max_planning_time, s.max_iterations, cancel, progress, started=started)
        _check_endpoints(world, start, goal)
        spacing = min(s.sample_spacing, 0.9 * world.finest_resolution)
        footprint = self._footprint_checker(world, spacing)
        if footprint is not None:
            _check_footprint_endpoints(footprint, start, goal, s.goal_heading, s.goal_heading_tolerance)
        key = (goal[:2], goal[2:] if s.goal_heading else (), s.goal_tolerance,
               s.goal_heading_tolerance, self.motion.heuristic, self.motion.backward_factor, s.vehicle,
               s.sample_spacing)
        if world is not self._cache_world or key != self._cache_key:
            self._cache_world, self._cache_key, self._cache = world, key, {}
        levels: list[dict] = []
        best = None
        total_heur = total_search = 0.0
        last_error: PlannerError | None = None
        first_found = 0
        for level in range(1, s.max_resolution + 1):
            lattice = self.lattice(level, start[2], spacing)
            budget.level = level
            region = self.goal_region(goal, lattice)
            stats = {"level": level, "found": False, "explored": 0, "generated": 0, "heuristic_time": 0.0,
                     "search_time": 0.0, "time": 0.0, "cost": None, "outcome": "NO_PATH"}
            before = (budget.expansions, budget.generated, time.perf_counter())
            levels.append(stats)
            try:
                states = CellGrid.for_world(world, lattice).size
                if states > s.max_grid_states:
                    # A memory budget: refining further would need more than the robot should give.
                    raise GridTooLarge(
                        f"resolution {level} needs a grid of {states} states, more than max_grid_states "
                        f"({s.max_grid_states}); lower max_resolution, or raise max_grid_states if memory "
                        "allows (about 50 bytes a state)")
                heuristic = self._cache.get(level)
                if heuristic is None:
                    heuristic = build_heuristic(self.motion.heuristic, world, lattice, region, budget.check)
                    self._cache[level] = heuristic
                    stats["heuristic_time"] = heuristic.build_time
                    total_heur += heuristic.build_time
                shots = None
                if s.uses_shots:
                    target = (goal[0], goal[1], goal[2]) if region.heading is not None else (goal[0], goal[1])
                    shots = Shots(target, self._checker(world, lattice, footprint), self.motion)
                sweeps = None if footprint is None else self._sweeps(world, footprint, lattice)
                outcome = astar(world, lattice, region, heuristic, start, budget, s.cost_model, shots,
                                footprint, sweeps)
            except PlannerError as exc:
                _close_level(stats, before, budget)
                stats["outcome"] = exc.status
                if isinstance(exc, NoPathFound):
                    last_error = exc
                    continue
                if best is None:
                    exc.explored_states, exc.generated_states = budget.expansions, budget.generated
                    exc.levels = levels
                    raise
                break  # anytime or refining: the budget ended a finer level; keep the best so far
            _close_level(stats, before, budget)
            total_search += outcome.search_time
            stats.update(found=True, search_time=outcome.search_time, cost=outcome.cost, outcome="path")
            first_found = first_found or level
            if shots is not None:
                stats.update(shots_tried=shots.tried, shots_free=shots.free, shots_time=shots.time)
            if best is None or outcome.cost < best[0].cost - 1e-9:
                best = (outcome, lattice)
                budget.best_cost = outcome.cost
            if not s.anytime and not (level == first_found and self._refine_next(world, level, start, goal, best)):
                break
        if best is None:
            error = NoPathFound(
                f"no path up to resolution {s.max_resolution}: {last_error}; the goal may be "
                f"unreachable for a car with turning radius {s.vehicle.min_turning_radius:.3f} m",
                explored_states=budget.expansions, generated_states=budget.generated)
            error.levels = levels
            raise error
        outcome, lattice = best
        motion = self.motion
        rho = s.vehicle.min_turning_radius
        states = outcome.states.copy()
        states[:, 2] = wrap_angle(states[:, 2])
        n_steps = len(outcome.actions)
        pieces = lattice_pieces(outcome, lattice)
        # Sampled where the search checked its actions (_checker's spacing), in paper mode too.
        published_spacing = _checker_spacing(lattice, s.path_spacing)
        lattice_path, _ = _sample_chain([p.path for p in pieces], published_spacing, states[:1])
        lattice_length = sum(p.path.length for p in pieces)
        final, cost, optimize_time, lattice_cost = pieces, outcome.cost, 0.0, outcome.cost
        ends_with_shot = outcome.shot is not None
        continuous, cc_note = False, ""
        if s.optimizes or s.smooths:
            started = time.perf_counter()
            checker = self._checker(world, lattice, footprint)
            # The search has checked and costed every piece already (by the same rule, rounded up);
            # a cusp where two pieces meet is counted once the chain is final.
            cusp_at = np.r_[False, _junction_cusps(pieces)]
            chain = [Piece(p.path, None, float(c) - (motion.change_direction_penalty if cusp else 0.0))
                     for p, c, cusp in zip(pieces, outcome.piece_costs, cusp_at)]
            final = chain
            if s.optimizes:
                optimizer = PathOptimizer(checker, motion.steering, not s.goal_heading, budget.deadline, cancel,
                                          motion.junction)
                final = optimizer.run(chain)
            if s.smooths and any(p.path.reverse_length > 0 for p in final):
                cc_note = ("continuous curvature is built for forward driving only: the path reverses, so "
                           "its Reeds-Shepp arcs are published")
            elif s.smooths:
                smoothing = ContinuousCurvature(1.0 / rho, s.vehicle.curvature_rate)
                smoother = PathOptimizer(checker, smoothing, not s.goal_heading, budget.deadline, cancel)
                # A clothoid turn runs kappa_max / sigma_max [m] on each clothoid: two turns' worth
                # is what a connection may add beyond the 3 % slack.
                clothoid = 1.0 / (rho * s.vehicle.curvature_rate)
                smooth, cc_note = smoother.rebuild(final, allowance=4 * clothoid)
                if smooth is not None:
                    final, continuous = smooth, True
            cost = sum(p.cost for p in final) + motion.change_direction_penalty * int(_junction_cusps(final).sum())
            optimize_time = time.perf_counter() - started
            if cancel is not None and cancel.is_set():  # a cancel that came while optimising still cancels
                budget.check()
        # At the checker's spacing: the polyline published is the polyline checked.
        path, curvature, directions = _sample_chain([p.path for p in final], published_spacing, states[:1],
                                                    with_directions=True)
        if final is pieces:
            path = lattice_path
        length = sum(p.path.length for p in final)
        return PlanResult(
            states=states, actions=outcome.actions,
            times=np.arange(n_steps + 1) * lattice.dt,
            path=path, length=length, cost=cost, travel_time=length / s.vehicle.velocity,
            resolution=lattice.level, heuristic=motion.heuristic,
            explored_states=budget.expansions, generated_states=budget.generated,
            levels=levels, tree=outcome.tree, heuristic_time=total_heur,
            search_time=total_search, planning_time=budget.elapsed(), step=lattice.step, rho=rho,
            goal_half_width=s.goal_half_width(lattice.level), lattice_path=lattice_path,
            lattice_length=lattice_length, lattice_cost=lattice_cost, optimize_time=optimize_time,
            shot=ends_with_shot, words=[p.path.word for p in final], curvature=curvature,
            continuous_curvature=continuous, max_curvature_rate=s.vehicle.curvature_rate,
            curvature_note=cc_note, directions=np.r_[directions, directions[-1:]] if len(directions) else
            np.ones(len(path), dtype=np.int64), cusps=int(np.count_nonzero(np.diff(directions))),
            motion_model=motion.name,
            footprint=None if footprint is None else s.footprint.vertices)

    def _footprint_checker(self, world: World, spacing: float):
        """The swept-footprint checker for a world (kept with it), or None for a point robot."""
        s = self.settings
        outline = s.footprint
        if outline is None:
            return None
        sigma = s.vehicle.curvature_rate if s.smooths else 0.0
        # Connections are sampled at most at the published spacing, the primitives finer.
        key = ("footprint_checker", outline, s.vehicle.min_turning_radius, max(spacing, s.path_spacing), sigma)
        if key not in world.derived:
            world.derived[key] = FootprintChecker(world, outline, 1.0 / s.vehicle.min_turning_radius,
                                                  max(spacing, s.path_spacing), sigma)
        return world.derived[key]

    @staticmethod
    def _sweeps(world: World, footprint, lattice: Lattice):
        """The swept footprint of every primitive of a lattice, kept with the world."""
        key = ("primitive_sweeps", id(footprint), lattice)
        if key not in world.derived:
            world.derived[key] = footprint.primitive_sweeps(lattice.primitives)
        return world.derived[key]

    def _checker(self, world: World, lattice: Lattice, footprint) -> ConnectionChecker:
        """The connection checker of a level: its reach and its samples' spacing as the search's, the
        footprint, the motion model's penalties.

        The published path is sampled at the same spacing, so its polyline is the one that was checked
        (between samples an arc bulges up to (ds^2 / 8) / rho past its chord, 0.4 mm here: a polyline
        sampled elsewhere could touch what the checked one missed).
        """
        return ConnectionChecker(world, lattice.reach, _checker_spacing(lattice, self.settings.path_spacing),
                                 footprint, self.motion)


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


def lattice_pieces(outcome, lattice: Lattice) -> list[Piece]:
    """The search's path as exact pieces: one single-segment path per primitive, of the primitive's
    own radius (rho over its steering) and length, Dubins forward and Reeds-Shepp in reverse, then
    the shot."""
    rho = lattice.vehicle.min_turning_radius
    pieces = []
    for (x, y, t), a in zip(outcome.states[:-1], outcome.primitives):
        prim, length = lattice.motions[a], lattice.lengths[a]
        letter = "L" if prim.steering > 0 else "R" if prim.steering < 0 else "S"
        radius = rho / abs(prim.steering) if prim.steering else rho
        start = (float(x), float(y), float(t))
        pieces.append(Piece(DubinsPath(start, letter, (length,), radius) if prim.direction > 0 else
                            RSPath(start, letter, (-length,), radius), None, 0.0))
    if outcome.shot is not None and outcome.shot.word:
        pieces.append(Piece(outcome.shot, None, 0.0))
    return pieces


def _junction_cusps(pieces) -> np.ndarray:
    """(len - 1,) whether the direction changes where piece k meets piece k + 1."""
    ends = [p.path.end_directions for p in pieces]
    flags, last = [], 0
    for first, final in ends:
        if first:
            flags.append(bool(last) and first != last)
            last = final
        else:
            flags.append(False)
    return np.array(flags[1:], dtype=bool)


def _checker_spacing(lattice: Lattice, path_spacing: float) -> float:
    """The search's sample spacing on its actions [m] (or ``path_spacing`` if finer)."""
    # Slightly above reach / n, so an action sampled at it gets exactly the search's n pieces.
    return min(lattice.reach / lattice.samples_per_action * (1 + 1e-9), path_spacing)


def _sample_chain(paths, spacing: float, first: np.ndarray, with_directions: bool = False):
    """Poses along a chain of exact paths, at most ``spacing`` apart [m] (headings wrapped), and the
    curvature at each pose [1/m]; where a path's curvature jumps (a Dubins path's junctions, or
    where two paths meet) a pose takes the curvature of what follows it.  With ``with_directions``,
    also the direction of travel (+1 / -1) of each interval between poses."""
    poses, kappas, dirs, end = [np.asarray(first, dtype=float)[:1]], [], [], 0.0
    for path in paths:
        samples = path.sample(spacing)
        if len(samples.poses) > 1:  # an empty path keeps the curvature of what came before
            end = samples.curvature[-1]
        dirs.append(samples.directions)
        poses.append(samples.poses[1:])
        kappas.append(samples.curvature[:-1])
    out = np.concatenate(poses)
    out[:, 2] = wrap_angle(out[:, 2])
    curvature = np.concatenate(kappas + [np.array([end])])
    if with_directions:
        return out, curvature, np.concatenate(dirs) if dirs else np.zeros(0, dtype=np.int64)
    return out, curvature


def _close_level(stats: dict, before: tuple, budget: Budget) -> None:
    """Fill a level's counts and wall time from the budget's counters since ``before``."""
    explored, generated, started = before
    stats.update(explored=budget.expansions - explored, generated=budget.generated - generated,
                 time=time.perf_counter() - started)


def describe_levels(levels: list) -> str:
    """One line on what each level found, e.g. ``level 1: NO_PATH, 268 explored, 301 generated, 0.012 s``."""
    return "; ".join(f"level {lv['level']}: {lv['outcome']}, {lv['explored']} explored, "
                     f"{lv['generated']} generated, {lv['time']:.3f} s" for lv in levels)


def _pose(values, what: str, min_len: int) -> tuple[float, ...]:
    try:
        pose = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be a list of numbers, got {values!r}") from None
    if not min_len <= len(pose) <= 3:
        raise InvalidInput(f"{what} must have {min_len} or 3 values, got {len(pose)}")
    if not all(math.isfinite(v) for v in pose):
        raise InvalidInput(f"{what} contains NaN or infinite values: {pose}")
    return pose


def _check_endpoints(world: World, start, goal) -> None:
    if not world.inside_bounds(start[0], start[1]):
        raise StartOutsideMap(f"start {fmt_tuple(start[:2])} is outside the map bounds {fmt_tuple(world.bounds)}")
    if not world.inside_bounds(goal[0], goal[1]):
        raise GoalOutsideMap(f"goal {fmt_tuple(goal[:2])} is outside the map bounds {fmt_tuple(world.bounds)}")
    if world.blocked_points(start[0], start[1]):
        raise StartInCollision(f"start {fmt_tuple(start[:2])} is inside an obstacle")
    if world.blocked_points(goal[0], goal[1]):
        raise GoalInCollision(f"goal {fmt_tuple(goal[:2])} is inside an obstacle")


#: Headings at which a footprint is tried at a goal whose heading is free.
_GOAL_HEADINGS = 32


def _check_footprint_endpoints(footprint, start, goal, goal_heading: bool, heading_tolerance: float = 0.0) -> None:
    """The robot's footprint at the start, and at the goal (at its heading, or at some heading when
    the heading is free), must be collision-free."""
    if footprint.blocked_poses(np.array([start]))[0]:
        raise StartInCollision(f"the robot's footprint at the start ({start[0]:.3f}, {start[1]:.3f}, "
                               f"{start[2]:.3f} rad) touches an obstacle or leaves the map")
    if goal_heading and len(goal) > 2:
        # Any heading the tolerance admits will do: the exact one, and a fan either side of it.
        headings = goal[2] + np.linspace(-heading_tolerance, heading_tolerance, 9)
        poses = np.column_stack([np.full(9, goal[0]), np.full(9, goal[1]), headings])
        if footprint.blocked_poses(poses).all():
            raise GoalInCollision(f"the robot's footprint at the goal ({goal[0]:.3f}, {goal[1]:.3f}, "
                                  f"{goal[2]:.3f} rad +- {heading_tolerance:.3f} rad) touches an obstacle or "
                                  "leaves the map")
        return
    headings = np.linspace(-math.pi, math.pi, _GOAL_HEADINGS, endpoint=False)
    poses = np.column_stack([np.full(_GOAL_HEADINGS, goal[0]), np.full(_GOAL_HEADINGS, goal[1]), headings])
    if footprint.blocked_poses(poses).all():
        raise GoalInCollision(f"the robot's footprint touches an obstacle or leaves the map at the goal "
                              f"({goal[0]:.3f}, {goal[1]:.3f}) at every heading tried ({_GOAL_HEADINGS})")

