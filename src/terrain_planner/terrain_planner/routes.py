"""Multi-goal routes: visit several goals in one drivable path, optionally in the cheapest order.

:func:`plan_route` plans one leg per goal with :meth:`.planner.Planner.plan`.  Leg k starts exactly
where leg k - 1's path ended, with that end pose's heading (its ``path[-1]``), so the legs chain into
one path whose heading is continuous at every joint.  The route is open: the robot does not return
to the start.

Numbering: goals are indexed 0, 1, ... as given (``RouteResult.order`` holds these indices); legs are
counted from 1 in messages ("leg 2 of 4 (goal 3 -> goal 0): ...").

Visiting order (``optimize_order``)
-----------------------------------
1. A cheap cost matrix E, (n + 1) x n [normalised m]: row 0 is the start, row i + 1 is goal i,
   column j is goal j.  Entry E[r, j] is

       max(h_j(from_r), L(from_r, goal j))

   where h_j is the level-1 wavefront heuristic towards goal j (the heuristic and lattice the planner
   builds at level 1 for that goal; its goal region too) read at the from-position: at the start's
   heading for row 0, at goal i's heading for row i + 1 when ``settings.goal_heading`` (the robot
   arrives there near that heading), and minimised over all heading layers otherwise (the arrival
   heading is not known before the leg is planned).  L is a lower bound on the length of any path
   from the from-pose to goal j's point: from the start, the exact distance to the point of the
   planner's motion model (:meth:`.vehicle.MotionModel.lower_bound`: Dubins, or Reeds-Shepp when
   the car may reverse); from a goal, whose arrival heading is not known exactly (even with
   ``goal_heading`` it is only within the tolerance), the straight-line distance, which is the
   Dubins distance minimised over headings.  Terrain costs are normalised to >= 1 per metre
   and reversing only costs more, so L also bounds the cost of a leg that ends on the goal point;
   a leg that stops elsewhere in the goal square may be up to its half-diagonal shorter.  The
   wavefront is the planner's estimate, not a bound: it can overestimate the driven cost.
   E[i + 1, i] (goal to itself) is 0 and never used; +inf means the wavefront never reached the
   from-position (for the ordering such an entry costs more than any order with fewer of them).
2. The order minimising the summed matrix cost of the open route from the start: exact for up to
   :data:`EXACT_GOALS` goals (Held-Karp dynamic programming over subsets); beyond that, nearest
   neighbour from the start, then improved by 2-opt (reverse a stretch) and or-opt (move a stretch
   of 1 to 3 goals elsewhere, in its direction) until neither improves; the given order is improved
   the same way and the cheaper of the two local optima kept.  On a tie the given order wins.
3. Verification: the chosen order and the given order are both planned leg by leg (once when they
   are the same), and the one with the lower planned cost is returned, so an optimised route is
   never costlier than the given one.  Legs with the same start pose and goal are planned once.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput, PlannerError, PlanningCanceled
from .heuristics import build_heuristic
from .planner import Planner
from .result import reverse_length
from .search import Budget
from .world import World

#: Most goals a route may have; the matrix needs one wavefront per goal.
MAX_GOALS = 50
#: Most goals ordered exactly (Held-Karp: 2^n n^2 steps, 16 k at 8); beyond, the local search.
EXACT_GOALS = 8
#: ``RouteResult.order_method`` of the order found beyond :data:`EXACT_GOALS`.
HEURISTIC_METHOD = "nearest_neighbour+2opt+oropt"


@dataclass(frozen=True, eq=False)
class RouteResult:
    """A route through several goals and how its order was chosen.

    Attributes
    ----------
    order : tuple of int
        Goal indices in the order visited.
    given_order_cost : float or None
        Planned cost of the given order [normalised m] (with
        ``optimize_order`` also when it lost); None when it could not be
        planned but the proposed order could.
    candidate_order : tuple of int or None
        The order the optimiser proposed from the matrix (None without
        ``optimize_order``); ``order`` is it, or the given order when that
        was no costlier when planned.
    candidate_cost : float or None
        Planned cost of ``candidate_order`` [normalised m], None without
        ``optimize_order``.
    legs : list of PlanResult
        One per goal, in ``order``.
    leg_costs : tuple of float
        Each leg's cost [normalised m].
    leg_lengths : tuple of float
        Each leg's length [m].
    path : numpy.ndarray
        (M, 3) the legs' paths joined, each joint point once (x [m], y [m],
        theta [rad]).
    directions : numpy.ndarray
        (M,) direction of travel from each point: +1 forward, -1 reverse (the
        last repeats the one before it).
    cost : float
        Sum of ``leg_costs`` [normalised m].  A gear change at a joint (the
        robot stops at each goal) is not charged.
    length : float
        Sum of the legs' lengths [m].
    cusps : int
        Changes of direction along ``path``, joints included.
    planning_time : float
        Wall time of the whole call: matrix, ordering and every leg planned [s].
    order_method : str
        How ``order`` was found: ``exact`` or :data:`HEURISTIC_METHOD` when it
        is the proposed order (which may be the given one); ``given`` without
        ``optimize_order``, or when the given order planned no costlier than
        a different proposal.
    estimate : numpy.ndarray or None
        The (n + 1, n) cost matrix the order was chosen on [normalised m]
        (module docstring), None without ``optimize_order``.
    goals : tuple of tuple
        The goals as validated, in the given order.
    """

    order: tuple
    given_order_cost: float | None
    candidate_order: tuple | None
    candidate_cost: float | None
    legs: list
    leg_costs: tuple
    leg_lengths: tuple
    path: np.ndarray
    directions: np.ndarray
    cost: float
    length: float
    cusps: int
    planning_time: float
    order_method: str
    estimate: np.ndarray | None
    goals: tuple

    @property
    def reverse_length(self) -> float:
        """Length of ``path`` driven in reverse [m]."""
        return reverse_length(self.path, self.directions)


def plan_route(planner: Planner, world: World, start, goals, optimize_order: bool = False,
               cancel=None, progress=None) -> RouteResult:
    """Plan a path from a start through every goal.

    Parameters
    ----------
    planner : Planner
        Plans every leg, each with its own ``max_planning_time`` [s] (the
        route as a whole may take up to twice the legs' budgets with
        ``optimize_order``, plus the matrix).
    world : World
    start : sequence of float
        (x [m], y [m], theta [rad]).
    goals : sequence of sequence of float
        Each (x [m], y [m]) or (x, y, theta [rad]); the heading is used only
        with ``settings.goal_heading`` (then every goal needs one).
    optimize_order : bool
        Choose the visiting order (module docstring); otherwise the goals are
        visited as given.
    cancel : object, optional
        Anything with ``is_set()``; passed to every plan and wavefront.
    progress : callable, optional
        ``progress(leg, budget)`` while a leg is planned (the planner's
        ``progress``, see :meth:`.planner.Planner.plan`), ``leg`` counting
        from 0 in the order being planned (with ``optimize_order`` the
        proposed order, then the given one).

    Returns
    -------
    RouteResult

    Raises
    ------
    InvalidInput
        No goals, more than :data:`MAX_GOALS`, a goal that is not 2 or 3
        finite numbers (or has no heading with ``goal_heading``), a bad start.
    PlannerError
        The error of the first leg that failed, of the same type and
        ``status``, its message naming the leg; with ``optimize_order``, only
        when both the chosen and the given order fail (the chosen order's
        error then).  A cancel always ends the call.
    """
    started = time.perf_counter()
    s = planner.settings
    start = _checked_start(start)
    goals = _checked_goals(goals, s.goal_heading)
    given = tuple(range(len(goals)))
    legs_cache: dict = {}
    if not optimize_order:
        legs = _plan_order(planner, world, start, goals, given, cancel, legs_cache, progress)
        return _result(legs, given, sum(leg.cost for leg in legs), None, None, "given", None, goals, started)

    estimate = cost_matrix(planner, world, start, goals, cancel)
    if len(goals) <= EXACT_GOALS:
        candidate, method = exact_order(estimate), "exact"
    else:
        candidate, method = heuristic_order(estimate), HEURISTIC_METHOD
    # Planned costs decide; the matrix only proposes.
    if candidate == given:
        legs = _plan_order(planner, world, start, goals, given, cancel, legs_cache, progress)
        cost = sum(leg.cost for leg in legs)
        return _result(legs, given, cost, candidate, cost, method, estimate, goals, started)
    tried = {}
    for order in (candidate, given):
        try:
            tried[order] = _plan_order(planner, world, start, goals, order, cancel, legs_cache, progress)
        except PlanningCanceled:
            raise
        except PlannerError as exc:
            tried[order] = exc
    if all(isinstance(v, PlannerError) for v in tried.values()):
        raise tried[candidate]
    costs = {o: None if isinstance(v, PlannerError) else sum(leg.cost for leg in v) for o, v in tried.items()}
    # The given order wins ties: no reason to reorder for nothing.
    if costs[candidate] is not None and (costs[given] is None or costs[candidate] < costs[given]):
        order = candidate
    else:
        order, method = given, "given"
    return _result(tried[order], order, costs[given], candidate, costs[candidate], method, estimate, goals, started)


def cost_matrix(planner: Planner, world: World, start, goals, cancel=None) -> np.ndarray:
    """The route's cheap cost estimate: wavefront values, never below an exact lower bound.

    Parameters
    ----------
    planner : Planner
        Its motion model and settings give the heuristic, the level-1 lattice,
        the goal regions (as :meth:`.planner.Planner.plan` builds them) and the
        lower bound.
    world : World
    start : sequence of float
        (x [m], y [m], theta [rad]).
    goals : sequence of sequence of float
        As :func:`plan_route` takes them.
    cancel : object, optional
        Anything with ``is_set()``.

    Returns
    -------
    numpy.ndarray
        (n + 1, n) E[r, j] [normalised m]: from the start (r = 0) or goal
        r - 1 to goal j; see the module docstring for exactly what an entry
        is.  The diagonal E[j + 1, j] is 0.

    Raises
    ------
    InvalidInput
        Bad start or goals.
    PlanningTimeout, PlanningCanceled
        A wavefront ran out of the planner's time budget (each has one), or a
        cancel; the message names the goal.
    """
    s = planner.settings
    start = _checked_start(start)
    goals = _checked_goals(goals, s.goal_heading)
    n = len(goals)
    motion = planner.motion
    # The planner's level-1 lattice; the wavefront does not depend on its heading offset.
    spacing = min(s.sample_spacing, 0.9 * world.finest_resolution)
    lattice = planner.lattice(1, start[2], spacing)
    # Where each leg may start: the start's pose (heading known exactly), or a goal's position with
    # the heading it is reached near (goal_heading) or None (unknown until the leg is planned).
    froms = [start] + [(g[0], g[1], g[2] if s.goal_heading else None) for g in goals]
    estimate = np.zeros((n + 1, n))
    for j, goal in enumerate(goals):
        budget = Budget(s.max_planning_time, s.max_iterations, cancel)
        try:
            h = build_heuristic(motion.heuristic, world, lattice, planner.goal_region(goal, lattice), budget.check)
        except PlannerError as exc:
            raise type(exc)(f"cost matrix, wavefront of goal {j}: {exc}", explored_states=exc.explored_states,
                            generated_states=exc.generated_states) from exc
        for r, (x, y, theta) in enumerate(froms):
            if r == j + 1:
                continue
            if theta is None:
                ix, iy = h.grid.cell_of(x, y)
                wave = float(h.values[int(iy), int(ix)].min())
            else:
                wave = float(h.at(x, y, theta))
            if r == 0:
                bound = motion.lower_bound(start, goal[:2])
            else:
                # A goal is reached only within goal_heading_tolerance of its heading: the
                # straight line is the bound that holds for every arrival heading.
                bound = math.hypot(goal[0] - x, goal[1] - y)
            estimate[r, j] = max(wave, bound)
    return estimate


def route_cost(estimate: np.ndarray, order) -> float:
    """Summed matrix cost of visiting goals in ``order`` from the start (open route) [normalised m]."""
    order = list(order)
    if not order:
        return 0.0
    rows = np.array([0] + [g + 1 for g in order[:-1]])
    return float(np.asarray(estimate, dtype=float)[rows, order].sum())


def exact_order(estimate: np.ndarray) -> tuple:
    """The order of least matrix cost (Held-Karp dynamic programming over subsets of goals).

    Parameters
    ----------
    estimate : numpy.ndarray
        (n + 1, n) cost matrix (:func:`cost_matrix`), n <= :data:`EXACT_GOALS`.

    Returns
    -------
    tuple of int
        Goal indices; the given order 0..n-1 when it is as cheap as the best.

    Raises
    ------
    InvalidInput
        A matrix of the wrong shape or more than :data:`EXACT_GOALS` goals.
    """
    c = _ranked(estimate)
    n = c.shape[1]
    if n > EXACT_GOALS:
        raise InvalidInput(f"exact ordering takes at most {EXACT_GOALS} goals, got {n}")
    full = (1 << n) - 1
    # best[mask][j]: cheapest way from the start through the goals of mask, ending at goal j.
    best = np.full((full + 1, n), math.inf)
    parent = np.full((full + 1, n), -1, dtype=np.int64)
    for j in range(n):
        best[1 << j, j] = c[0, j]
    for mask in range(1, full + 1):
        for j in range(n):
            here = best[mask, j]
            if not mask >> j & 1 or here == math.inf:
                continue
            for k in range(n):
                if mask >> k & 1:
                    continue
                value = here + c[j + 1, k]
                nxt = mask | 1 << k
                if value < best[nxt, k]:
                    best[nxt, k], parent[nxt, k] = value, j
    j, mask, order = int(np.argmin(best[full])), full, []
    while j >= 0:
        order.append(j)
        j, mask = int(parent[mask, j]), mask & ~(1 << j)
    order = tuple(reversed(order))
    given = tuple(range(n))
    return given if _cost(c, given) <= _cost(c, order) * (1 + 1e-12) else order


def nearest_neighbour_order(estimate: np.ndarray) -> tuple:
    """Greedy order: from the start, always to the cheapest goal not yet visited (matrix cost)."""
    c = _ranked(estimate)
    left, order, row = set(range(c.shape[1])), [], 0
    while left:
        nxt = min(left, key=lambda k: (c[row, k], k))
        order.append(nxt)
        left.remove(nxt)
        row = nxt + 1
    return tuple(order)


def heuristic_order(estimate: np.ndarray) -> tuple:
    """A good order for many goals: nearest neighbour and the given order, each improved by 2-opt and
    or-opt on the matrix until neither improves; the cheaper kept (the given one on a tie).

    Parameters
    ----------
    estimate : numpy.ndarray
        (n + 1, n) cost matrix (:func:`cost_matrix`).

    Returns
    -------
    tuple of int
        A permutation of 0..n-1, never costlier on the matrix than
        :func:`nearest_neighbour_order`.
    """
    c = _ranked(estimate)
    given = _local_search(c, list(range(c.shape[1])))
    greedy = _local_search(c, list(nearest_neighbour_order(estimate)))
    return greedy if _cost(c, greedy) < _cost(c, given) else given


def _local_search(c: np.ndarray, order: list) -> tuple:
    """2-opt and or-opt (stretches of 1 to 3 moved, kept in their direction), first improvement,
    until a full pass improves nothing."""
    n = len(order)
    current = _cost(c, order)
    improved = True
    while improved:
        improved = False
        for i, k in itertools.combinations(range(n), 2):   # 2-opt: reverse order[i..k]
            trial = order[:i] + order[i:k + 1][::-1] + order[k + 1:]
            value = _cost(c, trial)
            if value < current - 1e-9 * max(1.0, abs(current)):
                order, current, improved = trial, value, True
        for length in (1, 2, 3):                            # or-opt: move order[i:i+length]
            for i in range(n - length + 1):
                stretch, rest = order[i:i + length], order[:i] + order[i + length:]
                for at in range(len(rest) + 1):
                    if at == i:
                        continue
                    trial = rest[:at] + stretch + rest[at:]
                    value = _cost(c, trial)
                    if value < current - 1e-9 * max(1.0, abs(current)):
                        order, current, improved = trial, value, True
                        break
    return tuple(order)


def _cost(c: np.ndarray, order) -> float:
    """Matrix cost of an order on a ranked (finite) matrix."""
    order = list(order)
    rows = np.array([0] + [g + 1 for g in order[:-1]], dtype=np.int64)
    return float(c[rows, order].sum())


def _ranked(estimate) -> np.ndarray:
    """The matrix with +inf replaced by a cost above any order's finite total, so that orders are
    ranked first by how many unreachable legs they have, then by cost."""
    c = np.array(estimate, dtype=float)
    if c.ndim != 2 or c.shape[0] != c.shape[1] + 1 or c.shape[1] < 1:
        raise InvalidInput(f"the cost matrix must be (n + 1) x n with n >= 1, got shape {c.shape}")
    if np.isnan(c).any() or (c < 0).any():
        raise InvalidInput("the cost matrix must hold numbers >= 0 or +inf")
    finite = c[np.isfinite(c)]
    big = (c.shape[1] + 1) * (float(finite.max()) if finite.size else 0.0) + 1.0
    c[~np.isfinite(c)] = big
    return c


def _plan_order(planner: Planner, world: World, start, goals, order, cancel, cache: dict, progress=None) -> list:
    """Plan the legs of one order, each from the previous path's last pose; a failed leg's error is
    raised again, same type and status, naming the leg."""
    legs, pose, where = [], tuple(start), "start"
    for number, g in enumerate(order, 1):
        key = (pose, g)
        if key not in cache:
            try:
                report = None if progress is None else (lambda budget, leg=number - 1: progress(leg, budget))
                cache[key] = planner.plan(world, pose, goals[g], cancel, report)
            except PlannerError as exc:
                raise _leg_error(exc, number, len(order), where, g) from exc
        leg = cache[key]
        legs.append(leg)
        # The next leg starts on this path's end pose exactly, heading included.
        pose, where = tuple(float(v) for v in leg.path[-1]), f"goal {g}"
    return legs


def _leg_error(exc: PlannerError, number: int, count: int, where: str, goal: int) -> PlannerError:
    """The same error (type, status, counts, levels) with the leg in its message."""
    out = type(exc)(f"leg {number} of {count} ({where} -> goal {goal}): {exc}",
                    explored_states=exc.explored_states, generated_states=exc.generated_states)
    out.levels = exc.levels
    out.leg, out.goal_index = number, goal
    return out


def _result(legs, order, given_cost, candidate, candidate_cost, method, estimate, goals, started) -> RouteResult:
    """Join the legs into one route."""
    path = np.concatenate([legs[0].path] + [leg.path[1:] for leg in legs[1:]])
    # Direction from each point: every leg's but its repeated last entry, then the last leg's in full.
    directions = np.concatenate([leg.directions[:-1] for leg in legs[:-1]] + [legs[-1].directions])
    moving = directions[:-1]
    cusps = int(np.count_nonzero(moving[1:] != moving[:-1]))
    leg_costs = tuple(float(leg.cost) for leg in legs)
    leg_lengths = tuple(float(leg.length) for leg in legs)
    return RouteResult(
        order=tuple(order), given_order_cost=given_cost, candidate_order=candidate, candidate_cost=candidate_cost,
        legs=list(legs), leg_costs=leg_costs, leg_lengths=leg_lengths, path=path, directions=directions,
        cost=sum(leg_costs), length=sum(leg_lengths), cusps=cusps, planning_time=time.perf_counter() - started,
        order_method=method, estimate=estimate, goals=goals)


def _checked_start(start) -> tuple:
    """The start as three finite floats, or InvalidInput."""
    return _numbers(start, "start", (3,))


def _checked_goals(goals, goal_heading: bool) -> tuple:
    """The goals as tuples of 2 or 3 finite floats, or InvalidInput naming the bad one."""
    if goals is None or isinstance(goals, (str, bytes)):
        raise InvalidInput(f"goals must be a list of (x, y) or (x, y, theta), got {goals!r}")
    try:
        goals = list(goals)
    except TypeError:
        raise InvalidInput(f"goals must be a list of (x, y) or (x, y, theta), got {goals!r}") from None
    if not goals:
        raise InvalidInput("a route needs at least one goal, got none")
    if len(goals) > MAX_GOALS:
        raise InvalidInput(f"a route takes at most {MAX_GOALS} goals (one wavefront each), got {len(goals)}")
    out = tuple(_numbers(g, f"goal {n}", (2, 3)) for n, g in enumerate(goals))
    if goal_heading:
        missing = [n for n, g in enumerate(out) if len(g) < 3]
        if missing:
            raise InvalidInput(f"goal_heading is set but goal {missing[0]} has no heading: {out[missing[0]]}")
    return out


def _numbers(values, what: str, lengths) -> tuple:
    """A tuple of finite floats of an allowed length, or InvalidInput naming ``what``."""
    expected = " or ".join(map(str, lengths))
    try:
        items = list(values)
    except TypeError:
        raise InvalidInput(f"{what} must be {expected} numbers, got {values!r}") from None
    if len(items) not in lengths:
        raise InvalidInput(f"{what} must be {expected} numbers, got {len(items)}: {values!r}")
    if not all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
               for v in items):
        raise InvalidInput(f"{what} must contain numbers, got {values!r}")
    out = tuple(float(v) for v in items)
    if not all(math.isfinite(v) for v in out):
        raise InvalidInput(f"{what} contains NaN or infinite values: {values!r}")
    return out
