"""Multiresolution planning: the pipeline in named stages (paper III-C).

Level i = 1, 2, ... rebuilds the lattice and the heuristic at a finer angular
and spatial resolution until a level finds a path.  With ``anytime`` the
planner keeps refining while the time budget lasts and returns the cheapest
path found.  Heuristics depend only on the world, the goal and the level, so a
:class:`Planner` keeps them for the next request with the same world and goal
(a replan from a new start reuses them).

:meth:`Planner.plan` runs the stages in order, each a public method the bench
may call alone: :meth:`~Planner.check_inputs` (poses, map bounds, obstacles,
the footprint), :meth:`~Planner.search_level` (one level's grid, heuristic,
shots and A*), :meth:`~Planner.search_levels` (the level loop and its
statistics), :meth:`~Planner.post_process` (optimisation and clothoid
smoothing) and :meth:`~Planner.assemble` (the :class:`.result.PlanResult`).
One cost convention holds throughout: a piece costs its own terrain integral
(its reverse penalty and the cusps inside it included), and a cusp where two
pieces meet is the junction's, counted once on the chain
(:attr:`.search.SearchOutcome.piece_costs`, :class:`.optimize.PathOptimizer`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .connections import ConnectionChecker
from .errors import GridTooLarge, InvalidInput, NoPathFound, PlannerError
from .footprint import FootprintChecker
from .heuristics import CostToGo, build_heuristic
from .optimize import PathOptimizer, Piece, junction_cusps, lattice_pieces, sample_chain
from .request import Request, check_endpoints, check_footprint_endpoints, parse_pose
from .result import PlanResult
from .search import Budget, SearchOutcome, Shots, astar
from .settings import PlannerSettings
from .space import CellGrid, GoalRegion
from .steering import ContinuousCurvature, wrap_angle
from .vehicle import Lattice, MotionModel
from .world import World

__all__ = ["Planner", "LevelSearch", "Processed"]


@dataclass
class LevelSearch:
    """What :meth:`Planner.search_level` found at one level.

    Attributes
    ----------
    lattice : Lattice
    outcome : SearchOutcome
    shots : Shots or None
        The analytic expansion's counters, None without shots.
    heuristic_time : float
        Time spent building the heuristic [s]; 0 when it came from the cache.
    """

    lattice: Lattice
    outcome: SearchOutcome
    shots: Shots | None
    heuristic_time: float


@dataclass
class Processed:
    """The path after :meth:`Planner.post_process`.

    Attributes
    ----------
    pieces : list of Piece
        The exact pieces published, in order.
    cost : float
        Their cost, the cusps where they meet included [normalised m].
    optimize_time : float
        [s].
    continuous : bool
        Whether the pieces are continuous in curvature.
    note : str
        Why they are not, although that was asked (:attr:`.result.PlanResult.curvature_note`).
    """

    pieces: list
    cost: float
    optimize_time: float = 0.0
    continuous: bool = False
    note: str = ""


class Planner:
    """Plans paths for one set of settings and keeps heuristics between plans.

    Parameters
    ----------
    settings : PlannerSettings
    motion : MotionModel, optional
        How the car moves; the settings' model (:attr:`PlannerSettings.motion`) by default.  Another
        model (other primitives, say) plans with the settings' budgets, goal and paths alike.
    heuristics : callable, optional
        ``heuristics(world, lattice, region, check) -> CostToGo``: builds a level's heuristic
        (``check`` the budget's, to call in long loops); the motion model's wavefront
        (:func:`.heuristics.build_heuristic`) by default.
    """

    def __init__(self, settings: PlannerSettings | None = None, motion: MotionModel | None = None,
                 heuristics: Callable[..., CostToGo] | None = None) -> None:
        self.settings = settings or PlannerSettings()
        #: The motion model every level plans with.
        self.motion = self.settings.motion if motion is None else motion
        if not isinstance(self.motion, MotionModel):
            raise InvalidInput(f"motion must be a MotionModel, got {type(self.motion).__name__}")
        self._build_heuristic = heuristics or self.wavefront
        # Heuristics per level, for one world and goal: a new start replans without rebuilding them.
        self._cache_world: World | None = None
        self._cache_key = None
        self._cache: dict[int, CostToGo] = {}

    def wavefront(self, world: World, lattice: Lattice, region: GoalRegion, check=None) -> CostToGo:
        """The default heuristic of a level: the motion model's wavefront (or chebyshev, none)."""
        return build_heuristic(self.motion.heuristic, world, lattice, region, check)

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
        """Plan from a start state to a goal position: the stages in order.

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
        budget = Budget(s.max_planning_time, s.max_iterations, cancel, progress, started=started)
        request = self.check_inputs(world, start, goal)
        best, levels = self.search_levels(world, request, budget)
        processed = self.post_process(world, request, best, budget)
        return self.assemble(request, best, processed, levels, budget)

    def check_inputs(self, world: World, start, goal) -> Request:
        """Stage 1: the poses, and the start and goal inside the map and free of obstacles (the
        footprint's too); forgets the cached heuristics when the world or goal changed.

        Raises
        ------
        InvalidInput, StartOutsideMap, GoalOutsideMap, StartInCollision, GoalInCollision
        """
        s = self.settings
        start = parse_pose(start, "start", 3)
        goal = parse_pose(goal, "goal", 2)
        check_endpoints(world, start, goal)
        spacing = min(s.sample_spacing, 0.9 * world.finest_resolution)
        footprint = self.footprint_checker(world, spacing)
        if footprint is not None:
            check_footprint_endpoints(footprint, start, goal, s.goal_heading, s.goal_heading_tolerance)
        key = (goal[:2], goal[2:] if s.goal_heading else (), s.goal_tolerance,
               s.goal_heading_tolerance, self.motion.heuristic, self.motion.backward_factor, s.vehicle,
               s.sample_spacing)
        if world is not self._cache_world or key != self._cache_key:
            self._cache_world, self._cache_key, self._cache = world, key, {}
        return Request(start, goal, spacing, footprint)

    def search_level(self, world: World, request: Request, level: int, budget: Budget,
                     stats: dict | None = None) -> LevelSearch:
        """Stage 2, one level: its lattice and goal region, the grid's size against
        ``max_grid_states``, the heuristic (cached per world and goal), the shots, then A*.

        ``stats``, when given, gets the heuristic's build time (``heuristic_time`` [s]) as soon as it
        is known, so a level the search then fails keeps it.

        Raises
        ------
        GridTooLarge, NoPathFound, PlanningTimeout, PlanningCanceled
        """
        s = self.settings
        start, goal, footprint = request.start, request.goal, request.footprint
        lattice = self.lattice(level, start[2], request.spacing)
        region = self.goal_region(goal, lattice)
        states = CellGrid.for_world(world, lattice).size
        if states > s.max_grid_states:
            # A memory budget: refining further would need more than the robot should give.
            raise GridTooLarge(
                f"resolution {level} needs a grid of {states} states, more than max_grid_states "
                f"({s.max_grid_states}); lower max_resolution, or raise max_grid_states if memory "
                "allows (about 50 bytes a state)")
        heuristic, heuristic_time = self._cache.get(level), 0.0
        if heuristic is None:
            heuristic = self._build_heuristic(world, lattice, region, budget.check)
            self._cache[level] = heuristic
            heuristic_time = heuristic.build_time
            if stats is not None:
                stats["heuristic_time"] = heuristic_time
        shots = None
        if s.uses_shots:
            target = (goal[0], goal[1], goal[2]) if region.heading is not None else (goal[0], goal[1])
            shots = Shots(target, self.connection_checker(world, lattice, footprint, budget.check), self.motion)
        sweeps = None if footprint is None else self.sweeps(world, footprint, lattice)
        outcome = astar(world, lattice, region, heuristic, start, budget, s.cost_model, shots, footprint, sweeps)
        return LevelSearch(lattice, outcome, shots, heuristic_time)

    def search_levels(self, world: World, request: Request, budget: Budget) -> tuple[LevelSearch, list]:
        """Stage 2: the levels in order until one finds a path (and the next when refining, all
        while time lasts with ``anytime``); the cheapest level's search and every level's
        statistics (:attr:`.result.PlanResult.levels`).

        Raises
        ------
        NoPathFound
            No level found a path.
        GridTooLarge, PlanningTimeout, PlanningCanceled
            Before any level found one (the error's ``levels`` tell what each did).
        """
        s = self.settings
        levels: list[dict] = []
        best: LevelSearch | None = None
        last_error: PlannerError | None = None
        first_found = 0
        for level in range(1, s.max_resolution + 1):
            budget.level = level
            stats = {"level": level, "found": False, "explored": 0, "generated": 0, "heuristic_time": 0.0,
                     "search_time": 0.0, "time": 0.0, "cost": None, "outcome": "NO_PATH"}
            before = (budget.expansions, budget.generated, time.perf_counter())
            levels.append(stats)
            try:
                found = self.search_level(world, request, level, budget, stats)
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
            outcome = found.outcome
            stats.update(found=True, search_time=outcome.search_time, cost=outcome.cost, outcome="path")
            first_found = first_found or level
            if found.shots is not None:
                stats.update(shots_tried=found.shots.tried, shots_free=found.shots.free, shots_time=found.shots.time)
            if best is None or outcome.cost < best.outcome.cost - 1e-9:
                best = found
                budget.best_cost = outcome.cost
            if not s.anytime and not (level == first_found and self._refine_next(world, request, level, best)):
                break
        if best is None:
            error = NoPathFound(
                f"no path up to resolution {s.max_resolution}: {last_error}; the goal may be "
                f"unreachable for a car with turning radius {s.vehicle.min_turning_radius:.3f} m",
                explored_states=budget.expansions, generated_states=budget.generated)
            error.levels = levels
            raise error
        return best, levels

    def _refine_next(self, world: World, request: Request, level: int, best: LevelSearch) -> bool:
        """Whether to search one more level once ``level`` has found a path (``refine_grid_states``):
        not when the path is already within the shots' tolerance of the lower bound."""
        s = self.settings
        if s.paper_mode or level >= s.max_resolution:
            return False
        if CellGrid.for_world(world, Lattice(s.vehicle, level + 1)).size > s.refine_grid_states:
            return False
        goal = request.goal
        bound = self.motion.lower_bound(request.start, goal if s.goal_heading else goal[:2])
        return best.outcome.cost > bound * (1 + Shots.tolerance)

    def post_process(self, world: World, request: Request, best: LevelSearch, budget: Budget) -> Processed:
        """Stage 3: the search's path as exact pieces, optimised (``optimize_path``) and made
        continuous in curvature (``continuous_curvature``) within the budget.

        Raises
        ------
        PlanningCanceled
            A cancel that came while optimising.
        """
        s, motion = self.settings, self.motion
        pieces = lattice_pieces(best.outcome, best.lattice)
        if not (s.optimizes or s.smooths):
            return Processed(pieces, best.outcome.cost)
        started = time.perf_counter()
        checker = self.connection_checker(world, best.lattice, request.footprint, budget.check)
        # The search has checked and costed every piece already, by the same rule and convention.
        chain = [Piece(p.path, None, float(c)) for p, c in zip(pieces, best.outcome.piece_costs)]
        out = Processed(chain, 0.0)
        cancel = budget.cancel
        if s.optimizes:
            optimizer = PathOptimizer(checker, motion.steering, not s.goal_heading, budget.deadline, cancel,
                                      motion.junction)
            out.pieces = optimizer.run(chain)
        if s.smooths and any(p.path.reverse_length > 0 for p in out.pieces):
            out.note = ("continuous curvature is built for forward driving only: the path reverses, so "
                        "its Reeds-Shepp arcs are published")
        elif s.smooths:
            rho = s.vehicle.min_turning_radius
            smoothing = ContinuousCurvature(1.0 / rho, s.vehicle.curvature_rate)
            smoother = PathOptimizer(checker, smoothing, not s.goal_heading, budget.deadline, cancel)
            # A clothoid turn runs kappa_max / sigma_max [m] on each clothoid: two turns' worth
            # is what a connection may add beyond the 3 % slack.
            clothoid = 1.0 / (rho * s.vehicle.curvature_rate)
            smooth, out.note = smoother.rebuild(out.pieces, allowance=4 * clothoid)
            if smooth is not None:
                out.pieces, out.continuous = smooth, True
        out.cost = sum(p.cost for p in out.pieces) + \
            motion.change_direction_penalty * int(junction_cusps(out.pieces).sum())
        out.optimize_time = time.perf_counter() - started
        if cancel is not None and cancel.is_set():  # a cancel that came while optimising still cancels
            budget.check()
        return out

    def assemble(self, request: Request, best: LevelSearch, processed: Processed, levels: list,
                 budget: Budget) -> PlanResult:
        """Stage 4: the :class:`.result.PlanResult`, its paths sampled where the search checked its
        actions (the connection checker's spacing, in paper mode too: the polyline published is
        the polyline checked)."""
        s, motion = self.settings, self.motion
        outcome, lattice = best.outcome, best.lattice
        rho = s.vehicle.min_turning_radius
        states = outcome.states.copy()
        states[:, 2] = wrap_angle(states[:, 2])
        spacing = _checker_spacing(lattice, s.path_spacing)
        lattice_chain = [p.path for p in lattice_pieces(outcome, lattice)]
        lattice_path, _ = sample_chain(lattice_chain, spacing, states[:1])
        final = processed.pieces
        path, curvature, directions = sample_chain([p.path for p in final], spacing, states[:1],
                                                    with_directions=True)
        if not (s.optimizes or s.smooths):
            path = lattice_path
        length = sum(p.path.length for p in final)
        search_times = [lv["search_time"] for lv in levels]
        return PlanResult(
            states=states, actions=outcome.actions,
            times=np.arange(len(outcome.actions) + 1) * lattice.dt,
            path=path, length=length, cost=processed.cost, travel_time=length / s.vehicle.velocity,
            resolution=lattice.level, heuristic=motion.heuristic,
            explored_states=budget.expansions, generated_states=budget.generated,
            levels=levels, tree=outcome.tree, heuristic_time=sum(lv["heuristic_time"] for lv in levels),
            search_time=sum(search_times), planning_time=budget.elapsed(), step=lattice.step, rho=rho,
            goal_half_width=s.goal_half_width(lattice.level), lattice_path=lattice_path,
            lattice_length=sum(p.length for p in lattice_chain), lattice_cost=outcome.cost,
            optimize_time=processed.optimize_time,
            shot=outcome.shot is not None, words=[p.path.word for p in final], curvature=curvature,
            continuous_curvature=processed.continuous, max_curvature_rate=s.vehicle.curvature_rate,
            curvature_note=processed.note, directions=np.r_[directions, directions[-1:]] if len(directions) else
            np.ones(len(path), dtype=np.int64), cusps=int(np.count_nonzero(np.diff(directions))),
            motion_model=motion.name,
            footprint=None if request.footprint is None else s.footprint.vertices)

    def footprint_checker(self, world: World, spacing: float) -> FootprintChecker | None:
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
    def sweeps(world: World, footprint: FootprintChecker, lattice: Lattice):
        """The swept footprint of every primitive of a lattice, kept with the world."""
        key = ("primitive_sweeps", id(footprint), lattice)
        if key not in world.derived:
            world.derived[key] = footprint.primitive_sweeps(lattice.primitives)
        return world.derived[key]

    def connection_checker(self, world: World, lattice: Lattice, footprint, check=None) -> ConnectionChecker:
        """The connection checker of a level: its reach and its samples' spacing as the search's, the
        footprint, the motion model's penalties; ``check`` a budget's check for building the
        flat-cost map.

        The published path is sampled at the same spacing, so its polyline is the one that was checked
        (between samples an arc bulges up to (ds^2 / 8) / rho past its chord, 0.4 mm here: a polyline
        sampled elsewhere could touch what the checked one missed).
        """
        return ConnectionChecker(world, lattice.reach, _checker_spacing(lattice, self.settings.path_spacing),
                                 footprint, self.motion, check)


def _checker_spacing(lattice: Lattice, path_spacing: float) -> float:
    """The search's sample spacing on its actions [m] (or ``path_spacing`` if finer)."""
    # Slightly above reach / n, so an action sampled at it gets exactly the search's n pieces.
    return min(lattice.reach / lattice.samples_per_action * (1 + 1e-9), path_spacing)


def _close_level(stats: dict, before: tuple, budget: Budget) -> None:
    """Fill a level's counts and wall time from the budget's counters since ``before``."""
    explored, generated, started = before
    stats.update(explored=budget.expansions - explored, generated=budget.generated - generated,
                 time=time.perf_counter() - started)
