"""A* over continuous Dubins states with a closed set on lattice cells (paper III-C).

States keep their exact continuous position; their headings are always on the
lattice (start heading + m dtheta).  Each cell (column, row, heading m) holds
at most one state: a state is put on the open list only if it reaches its
cell more cheaply than any state before it, and is *explored* when taken from
the open list unless a cheaper one has replaced it meanwhile.  With h = 0 or a
consistent h this is the classic closed set (no cell is explored twice); with
the paper's inexact wavefront heuristics a cell may be reopened by a cheaper
arrival, which keeps their paths close to Dijkstra's.

Priority and eq. (5).  The paper writes f(q) = t(q) g(q) + h(q) with g its
heuristic and h the length travelled.  We use the standard A* form
f = g + h with g the terrain-weighted length travelled, the integral of t
along the path (``cost_model="integral"``, the default): it ranks paths by
what they cost, and with an admissible h it is optimal on the lattice.  The
literal reading (``cost_model="paper_eq5"``) ranks by plain length + t(q) h(q),
t taken at the state being ranked; it is offered to compare with the paper's
tables, and the path's cost is still reported as the integral of t.

Analytic expansion (beyond the paper).  With a :class:`Shots` the search also
tries, from explored states, the exact shortest Dubins path to the goal (to the
goal point, or to the goal pose when its heading is required), checks it as it
checks actions and costs it with the same terrain integral; the state's cost
plus the shot's is a goal candidate, and the cheapest candidate is kept.  A
free shot is not taken at once: the lattice search goes on to its own goal
region, where it shoots once more, and the cheapest candidate, that last one
included, wins, so a lattice route round mud still beats a straight shot
through it.  When that last shot is blocked, the lattice's path ends in the
region unless a candidate costs no more than it plus the distance left.  (The paper's wavefront can overestimate, so a
candidate entered in the open list with f = g + cost could be popped before a
cheaper route's states: letting the lattice finish avoids that.)  The search
stops early only when a candidate is within ``Shots.tolerance`` of the lower
bound every path obeys (the Dubins length from the start, since no terrain
costs less than 1), and a candidate ends it when the lattice cannot reach the
goal region at all.  Shots are tried more often as the search nears the goal,
as in Nav2's Smac planner: every max(1, d_min / (ratio x step)) expansions,
d_min the least distance to the goal so far, from states at most
``max_length`` from it, never more than one shot per four expansions (a goal
walled in must not turn the search into a shot per state), and always from
the start.

Costs are kept as integers (micrometres, rounded up) so that equal-cost paths tie exactly
and the order of exploration is reproducible.  Ties in f go to the deeper
state (larger g), which makes the search run straight down an exact heuristic.
"""

from __future__ import annotations

import heapq
import math
import time
from array import array
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .cancel import cancel_reason
from .collision import Collision, EdgeCost
from .connections import ConnectionChecker
from .errors import InvalidInput, NoPathFound, PlanningCanceled, PlanningTimeout
from .heuristics import CostToGo
from .space import CellGrid, GoalRegion
from .steering import SteeringPath
from .vehicle import Lattice, MotionModel
from .world import World

if TYPE_CHECKING:
    from .footprint import FootprintChecker

#: Integer cost units per normalised metre.
COST_SCALE = 1_000_000
_INF = 1 << 62

COST_MODELS = ("integral", "paper_eq5")


class Budget:
    """Time, expansion and cancellation limits shared by every level of a plan.

    Parameters
    ----------
    max_time : float
        Wall-clock budget [s] from construction.
    max_expansions : int
        Largest number of states explored over all levels.
    cancel : object, optional
        Anything with ``is_set()`` (a ``threading.Event``); set to cancel.
    progress : callable, optional
        ``progress(budget)`` about every ``progress_interval`` seconds while
        planning (from the planning thread): ``level``, ``expansions``,
        ``generated``, ``elapsed()`` and ``best_cost`` tell how far it is.
    progress_interval : float
        [s].
    started : float, optional
        ``time.monotonic()`` when the budget began [s], if before now (the
        request's world build counts against it); now by default.
    """

    def __init__(self, max_time: float, max_expansions: int, cancel=None, progress=None,
                 progress_interval: float = 0.1, started: float | None = None) -> None:
        self.started = time.monotonic() if started is None else float(started)
        self.deadline = self.started + max_time
        self.max_time = max_time
        self.max_expansions = max_expansions
        self.cancel = cancel
        self.expansions = 0
        self.generated = 0
        #: The resolution level being searched, and the cheapest path's cost so far (None before one).
        self.level = 0
        self.best_cost: float | None = None
        self.progress = progress
        self.progress_interval = progress_interval
        self._next_report = self.started + progress_interval

    def elapsed(self) -> float:
        """Seconds since the budget started [s]."""
        return time.monotonic() - self.started

    def check(self) -> None:
        """Raise if the plan must stop now."""
        if self.cancel is not None and self.cancel.is_set():
            raise PlanningCanceled(cancel_reason(self.cancel), explored_states=self.expansions,
                                   generated_states=self.generated)
        now = time.monotonic()
        if self.progress is not None and now >= self._next_report:
            self._next_report = now + self.progress_interval
            self.progress(self)
        if now > self.deadline:
            raise PlanningTimeout(
                f"planning time budget of {self.max_time:.3f} s ran out after exploring "
                f"{self.expansions} states; raise max_planning_time or lower max_resolution",
                explored_states=self.expansions, generated_states=self.generated)
        if self.expansions >= self.max_expansions:
            raise PlanningTimeout(
                f"expansion budget of {self.max_expansions} states ran out; raise max_iterations",
                explored_states=self.expansions, generated_states=self.generated)


@dataclass
class Shots:
    """Settings and counters of the analytic expansion for one level (see the module docstring).

    Parameters
    ----------
    goal : tuple of float
        (x [m], y [m]) for a free final heading, or (x, y, theta [rad]).
    checker : ConnectionChecker
        Collision and cost of a shot, with the level's maps and spacing.
    motion : MotionModel
        The car: its steering's exact shortest paths are shot (Reeds-Shepp for a car that
        reverses), a shot whose first direction differs from the direction the state was reached
        in costs its ``change_direction_penalty`` more (the checker counts the shot's own cusps),
        and its lower bound is the shots' target.
    ratio : float
        Shots come every max(1, d_min / (ratio x step)) expansions, d_min the
        least distance to the goal so far [m].
    max_length : float
        Shots are tried only from states at most this far from the goal [m]
        (and always from the start): far shots are long to check and rarely free.
    tolerance : float
        A candidate within this fraction of the lower bound ends the search.
    """

    goal: tuple
    checker: ConnectionChecker
    motion: MotionModel
    ratio: float = 3.5
    max_length: float = 10.0
    tolerance: float = 0.005
    #: Shots tried, and shots that were free [count].
    tried: int = 0
    free: int = 0
    #: Time spent on shots [s].
    time: float = 0.0

    def __post_init__(self) -> None:
        steering = self.motion.steering
        self._connect = steering.shortest_to_point if len(self.goal) == 2 else steering.shortest
        self._cusp = self.motion.change_direction_penalty

    def shoot(self, x: float, y: float, theta: float, arrival: int = 0):
        """The shot from one pose and its cost [normalised m] (inf when blocked).

        ``arrival`` is the direction the pose was reached in (+1 / -1, 0 at the start or for a car
        that never reverses).
        """
        started = time.perf_counter()
        path = self._connect((x, y, theta), self.goal)
        cost = self.checker.cost_of(path)[1]
        if arrival and path.word and path.end_directions[0] != arrival:
            cost += self._cusp
        self.tried += 1
        self.free += cost < math.inf
        self.time += time.perf_counter() - started
        return path, cost

    def lower_bound(self, start) -> float:
        """Length of the shortest connection from the start to the goal [m]: no path costs less."""
        return self.motion.lower_bound(start, self.goal)


@dataclass
class SearchOutcome:
    """What one A* run at one level found.

    Attributes
    ----------
    states : numpy.ndarray
        (N, 3) lattice states (x [m], y [m], theta [rad]) from start to goal.
    actions : numpy.ndarray
        (N - 1,) steering of the primitive taken from each state (-1 right,
        0 straight, +1 left; fractions for gentler primitives).
    cost : float
        Integral of the normalised terrain cost along the path [m].
    explored : int
        States taken from the open list at this level.
    generated : int
        States put on the open list at this level, the start included.
    tree : numpy.ndarray
        (G, 5) every generated state's parent (x [m], y [m], theta [rad]) and
        the steering and signed length in lattice steps (+ forward, - reverse;
        +-1 for the paper's actions) of the primitive leading to it; the start
        is not included.
    search_time : float
        [s].
    shot : SteeringPath or None
        The analytic shot from the last state to the goal, when the path
        ends with one (its cost is in ``cost``).
    piece_costs : numpy.ndarray
        The terrain cost of each action, then of the shot if any
        [normalised m], the reverse penalty and the cusps inside a shot
        included; a cusp where two pieces meet is not (it is the junction's,
        as :class:`.optimize.PathOptimizer` counts it), so they add up to
        ``cost`` less ``change_direction_penalty`` per such cusp.
    directions : numpy.ndarray
        (N - 1,) direction of each primitive taken: +1 forward, -1 reverse.
    primitives : numpy.ndarray
        (N - 1,) index of each primitive taken in the lattice's table (``lattice.motions``).
    """

    states: np.ndarray
    actions: np.ndarray
    cost: float
    explored: int
    generated: int
    tree: np.ndarray = field(repr=False)
    search_time: float = 0.0
    shot: SteeringPath | None = None
    piece_costs: np.ndarray | None = field(default=None, repr=False)
    directions: np.ndarray | None = field(default=None, repr=False)
    primitives: np.ndarray | None = field(default=None, repr=False)


def astar(world: World, lattice: Lattice, goal: GoalRegion, heuristic: CostToGo,
          start: tuple[float, float, float], budget: Budget,
          cost_model: str = "integral", shots: Shots | None = None,
          footprint: FootprintChecker | None = None, sweeps=None) -> SearchOutcome:
    """Search one resolution level.

    Parameters
    ----------
    world : World
    lattice : Lattice
        Its ``heading_offset`` must equal the start heading; its motion model gives the
        primitives, their cost factors and the cost of a change of direction (a cusp).
    goal : GoalRegion
    heuristic : CostToGo
        Built for this level: a grid of the level's cells (:meth:`.heuristics.CostToGo.as_grid`)
        is indexed directly, anything else asked once per cell and heading layer.
    start : tuple of float
        (x [m], y [m], theta [rad]), assumed collision-free.
    budget : Budget
    cost_model : str
        ``"integral"`` or ``"paper_eq5"`` (module docstring).
    shots : Shots, optional
        Analytic expansion to the goal; ``integral`` cost model only.
    footprint : FootprintChecker, optional
        The robot's swept footprint is checked along every primitive; a
        point robot (the paper's) without it.
    sweeps : object, optional
        ``footprint.primitive_sweeps(lattice.primitives)``, when the caller
        keeps it between plans.

    Raises
    ------
    NoPathFound
        The open list emptied without reaching the goal.
    PlanningTimeout, PlanningCanceled
        From the budget.
    """
    # A hot loop, hence one long function (about 240 lines, over the 120 of the rest of the core):
    # the loop below runs once per explored state and reads every table as a local variable of
    # this frame, which Python looks up several times faster than attributes or a helper's
    # arguments; the tables are built right above it for the same reason.
    if cost_model not in COST_MODELS:
        raise InvalidInput(f"unknown cost_model {cost_model!r}; choose one of {', '.join(COST_MODELS)}")
    if shots is not None and cost_model != "integral":
        raise InvalidInput("the analytic expansion ranks shots by their terrain cost: it needs cost_model integral")
    started = time.perf_counter()
    grid = CellGrid.for_world(world, lattice)
    flat_cell = grid.flat_cell_function()
    K = lattice.n_headings
    step = lattice.step
    # Arc length of each primitive, and the longest: what a state's clear maps must cover.
    lengths = lattice.lengths
    reach = lattice.reach
    motions = lattice.motions
    A = len(motions)
    factors = lattice.cost_factors
    directions = [p.direction for p in motions]
    # With reverse gear a cell keeps one state per direction of arrival, so that a cusp's penalty
    # cannot let a state that must still turn round block one that need not.
    D = 2 if any(d < 0 for d in directions) else 1
    slots = [0 if d > 0 else 1 for d in directions] if D == 2 else [0] * A
    # Indexed by a state's action, the start's -1 reading the trailing 0 (no slot, no direction); a
    # forward-only car never pays for a cusp, so its directions read 0 too.
    slot_of = slots + [0]
    dir_of = (directions if D == 2 else [0] * A) + [0]
    cusp_int = math.ceil(lattice.motion.change_direction_penalty * COST_SCALE)
    collision = Collision(world, footprint)
    free_primitives = collision.primitives(lattice, sweeps)
    # The loop below runs per expanded state: it reads plain Python lists, typed arrays and
    # memoryviews, which index an order of magnitude faster than numpy scalars.
    ends = lattice.primitives[:, :, -1, :2].tolist()  # [heading][primitive] -> [dx, dy]
    next_m = lattice.successor_heading.tolist()
    KD = K * D
    # Index in ``best`` of each successor, less its cell's: heading, then direction slot.
    next_key = [[mk * D + slots[a] for a, mk in enumerate(row)] for row in next_m]
    # Heuristic layer of every lattice heading (the heuristic grid is absolute).
    layer_of = grid.heading_layer(lattice.heading(np.arange(K))).tolist()
    h_of = _heuristic_table(heuristic, grid)
    budget.check()  # the tables above scale with the grid; the maps below may be built now
    terrain = world.terrain
    literal = cost_model == "paper_eq5"
    prune = D == 2 and not literal
    # Edge costs round up, so a path's integer cost is never below its length.
    length_int = [math.ceil(length * COST_SCALE) for length in lengths]

    def edge_costs(t: float) -> tuple:
        """Integer cost of each primitive over terrain of one cost t (None where impassable)."""
        return tuple(math.ceil(length * t * f * COST_SCALE) if t < math.inf else None
                     for length, f in zip(lengths, factors))
    default_edges = edge_costs(terrain.default_cost)
    # States with no obstacle, or one terrain cost, within one action's reach (and the footprint's
    # beyond it) skip the exact tests.
    clear = collision.clear_map(reach)
    edge_cost = EdgeCost(world, reach, budget.check)
    primitive_costs = edge_cost.primitives(lattice)
    flat = edge_cost.flat
    clear_flags = clear.flags
    flat_costs = None if flat is None else flat.costs
    if flat is not None and (flat.origin, flat.cell, flat.nx, flat.ny) != (clear.origin, clear.cell, clear.nx, clear.ny):
        raise AssertionError("the clearance and flat-cost maps must share their cells")
    default_cost = terrain.default_cost
    budget.check()

    # Every generated state, by id: position [m], heading index, parent id, action, integer cost.
    # Typed arrays hold a million states in 48 MB, a third of what tuples or lists take.
    # The action is the primitive's index in the lattice's table (-1 for the start).
    xs, ys = array("d", [start[0]]), array("d", [start[1]])
    ms, parents, acts, costs = array("q", [0]), array("q", [-1]), array("q", [-1]), array("q", [0])
    # Best rank (integer cost, or length for paper_eq5) that reached each cell (and direction).
    best_array = np.full(grid.size * D, _INF, dtype=np.int64)
    best = memoryview(best_array)
    cell0 = flat_cell(start[0], start[1])
    h0 = h_of[cell0 * K + layer_of[0]]
    t0 = float(terrain.cost_at(np.array([start[0]]), np.array([start[1]]))[0]) if literal else 1.0
    f0 = h0 if not literal else _scaled(t0, h0)
    # (f, -rank, id): rank is the integer cost (or length) used for ordering.
    open_list = [(f0, 0, 0)]
    best[cell0 * K * D] = 0
    budget.generated += 1  # the start
    explored = 0
    hw = goal.half_width
    gx, gy = goal.x, goal.y
    any_heading = goal.heading is None
    all_free = (True,) * A
    push, pop = heapq.heappush, heapq.heappop
    table = (xs, ys, ms, parents, acts, costs)
    # The best goal candidate from a shot so far: (total integer cost, state id, shot).
    candidate = None
    if shots is not None:
        accept = math.floor(shots.lower_bound(start) * (1 + shots.tolerance) * COST_SCALE)
        d_min = math.inf
        since_shot = 0
        shot_every = 1
    while open_list:
        f, neg_rank, sid = pop(open_list)
        x, y, m = xs[sid], ys[sid], ms[sid]
        cell_here = flat_cell(x, y)
        a_here = acts[sid]
        dir_here = dir_of[a_here]
        if -neg_rank > best[(cell_here * K + m) * D + slot_of[a_here]]:
            continue  # a cheaper state reached this cell after this one was queued
        budget.check()
        explored += 1
        budget.expansions += 1
        if abs(x - gx) <= hw and abs(y - gy) <= hw and (
                any_heading or goal.contains(x, y, float(lattice.heading(m)))):
            if shots is None:
                return _outcome(sid, table, lattice, explored, time.perf_counter() - started)
            # In the goal region: one last shot to the goal point itself, then the best candidate.
            path, shot_cost = shots.shoot(x, y, float(lattice.heading(m)), dir_here)
            if shot_cost < math.inf:
                # The lattice's own path completed to the goal point: a candidate like the others,
                # all of which end there, so the cheapest wins.
                total = costs[sid] + math.ceil(shot_cost * COST_SCALE)
                if candidate is None or total < candidate[0]:
                    candidate = (total, sid, path)
            elif candidate is None or candidate[0] > costs[sid] + math.hypot(x - gx, y - gy) * COST_SCALE:
                # No shot from here: ending in the region saves at least the distance to the goal
                # point, so a candidate dearer than that loses to the lattice's own path.
                return _outcome(sid, table, lattice, explored, time.perf_counter() - started)
            return _outcome(candidate[1], table, lattice, explored, time.perf_counter() - started,
                            candidate[2], candidate[0])
        if shots is not None:
            # Distance, not h, paces the shots: it bounds a shot's length whatever the heuristic
            # (h is 0 everywhere for Dijkstra, and the wavefront's can be infinite).
            d_here = math.hypot(x - gx, y - gy)
            if d_here < d_min:
                d_min = d_here
            since_shot += 1
            if (since_shot >= shot_every and d_here <= shots.max_length and shots.tried * 4 <= explored) \
                    or sid == 0:
                since_shot = 0
                shot_every = max(1, int(d_min / (shots.ratio * step)))
                path, shot_cost = shots.shoot(x, y, float(lattice.heading(m)), dir_here)
                if shot_cost < math.inf:
                    total = costs[sid] + math.ceil(shot_cost * COST_SCALE)
                    if candidate is None or total < candidate[0]:
                        if total <= accept:  # within tolerance of the lower bound: nothing can beat it by more
                            return _outcome(sid, table, lattice, explored, time.perf_counter() - started,
                                            path, total)
                        candidate = (total, sid, path)
        cell_i = clear.index(x, y)  # the same cell in the clearance and the flat-cost map
        if cell_i >= 0 and clear_flags[cell_i]:
            free = all_free
        else:
            free = free_primitives(m, x, y)
            if not any(free):
                continue
        t_flat = default_cost if flat is None else flat_costs[cell_i] if cell_i >= 0 else math.nan
        if t_flat == default_cost:
            edges = default_edges
        elif t_flat == t_flat:  # not NaN: one cost all around
            edges = edge_costs(t_flat)
        else:
            edges = [math.ceil(v * f * COST_SCALE) if math.isfinite(v) else None
                     for v, f in zip(primitive_costs(m, x, y), factors)]
        g_here = costs[sid]
        rank_here = -neg_rank
        ends_m, next_here, key_here = ends[m], next_m[m], next_key[m]
        for a in range(A):
            if not free[a] or edges[a] is None:
                continue
            ex = ends_m[a][0] + x
            ey = ends_m[a][1] + y
            mk = next_here[a]
            cell = flat_cell(ex, ey)
            g = g_here + edges[a]
            if dir_here and dir_of[a] != dir_here:
                g += cusp_int
            rank = rank_here + length_int[a] if literal else g
            key = cell * KD + key_here[a]
            if rank >= best[key]:
                continue
            # Reached the other way round for at least a cusp less: that state can go on either way
            # for no more than this one, so this one can never do better.
            if prune and best[key ^ 1] + cusp_int <= rank:
                continue
            best[key] = rank
            h_next = h_of[cell * K + layer_of[mk]]
            if literal:
                t_here = terrain.default_cost if flat is None else flat.cost(ex, ey)
                if t_here != t_here:
                    t_here = float(terrain.cost_at(np.array([ex]), np.array([ey]))[0])
                f_next = rank + _scaled(t_here, h_next)
            else:
                f_next = g + h_next
            xs.append(ex)
            ys.append(ey)
            ms.append(mk)
            parents.append(sid)
            acts.append(a)
            costs.append(g)
            budget.generated += 1
            # Where the wavefront never arrived (h = inf) the state is still searched, after
            # every state it did reach and cheapest first, not deepest first.
            push(open_list, (f_next if f_next < _INF else _INF + rank, -rank, len(xs) - 1))
    if candidate is not None:  # the lattice cannot reach the goal region, but a shot did
        return _outcome(candidate[1], table, lattice, explored, time.perf_counter() - started,
                        candidate[2], candidate[0])
    raise NoPathFound(
        f"no path at resolution {lattice.level} after exploring {explored} states "
        f"(every reachable cell was searched)",
        explored_states=budget.expansions, generated_states=budget.generated)


def _heuristic_table(heuristic: CostToGo, grid: CellGrid):
    """The heuristic in integer cost units, indexed by cell * n_headings + heading layer: a
    memoryview of a grid heuristic's values (what the inner loop indexes fastest), else a lookup
    that asks the heuristic."""
    table = heuristic.as_grid()
    if table is not None and table[0] == grid:
        values = table[1]
        return memoryview(np.where(np.isfinite(values), np.rint(values * COST_SCALE), _INF).astype(np.int64).ravel())
    return _AskedByCell(heuristic, grid)


class _AskedByCell:
    """A heuristic that is not a grid of the level's cells, read as the search reads one: asked
    once per (cell, heading layer), at the cell's centre and the layer's heading, then kept."""

    def __init__(self, heuristic: CostToGo, grid: CellGrid) -> None:
        self._value, self._grid, self._known = heuristic.value, grid, {}

    def __getitem__(self, index: int) -> int:
        known = self._known.get(index)
        if known is None:
            grid = self._grid
            cell, layer = divmod(index, grid.n_headings)
            row, col = divmod(cell, grid.nx)
            h = self._value(grid.origin[0] + (col + 0.5) * grid.dx, grid.origin[1] + (row + 0.5) * grid.dx,
                            layer * 2 * math.pi / grid.n_headings)
            known = self._known[index] = int(round(h * COST_SCALE)) if h < math.inf else _INF
        return known


def _junction_flags(directions: np.ndarray, shot) -> np.ndarray:
    """Whether a cusp precedes each piece of a path: its primitives (directions +1 / -1), then the
    shot if any; as the search charges them (never the first piece, nor an empty shot)."""
    flags = np.r_[np.zeros(min(1, len(directions)), dtype=bool), directions[1:] != directions[:-1]]
    if shot is not None:
        flags = np.r_[flags, bool(shot.word) and len(directions) > 0 and shot.end_directions[0] != directions[-1]]
    return flags


def _scaled(t: float, h: int) -> int:
    return _INF if h >= _INF or not t < math.inf else int(round(t * h))


def _outcome(goal_id, table, lattice, explored, search_time, shot=None, total=None) -> SearchOutcome:
    xs, ys, ms, parents, acts, costs = (np.frombuffer(a, dtype=np.float64 if a.typecode == "d" else np.int64)
                                        for a in table)
    chain = []
    sid = goal_id
    while sid >= 0:
        chain.append(sid)
        sid = int(parents[sid])
    chain = np.array(chain[::-1], dtype=np.int64)
    path = np.column_stack([xs[chain], ys[chain], lattice.heading(ms[chain])])
    # Whole steerings stay integers (the paper's -1, 0, +1); fractions of full lock make them floats.
    steering = np.array([p.steering for p in lattice.motions])
    direction = np.array([p.direction for p in lattice.motions], dtype=np.int64)
    signed_steps = np.array([p.direction * p.length for p in lattice.motions], dtype=float)
    primitives = acts[chain[1:]]
    par = parents[1:]
    # Filled a column at a time: a million states make each temporary column 8 MB.
    tree = np.empty((len(par), 5))
    tree[:, 0] = xs[par]
    tree[:, 1] = ys[par]
    tree[:, 2] = lattice.heading(ms[par])
    tree[:, 3] = steering[acts[1:]]
    tree[:, 4] = signed_steps[acts[1:]]
    cost = int(costs[goal_id] if total is None else total) / COST_SCALE
    steps = np.diff(costs[chain]) / COST_SCALE
    if shot is not None:
        steps = np.append(steps, (int(total) - int(costs[goal_id])) / COST_SCALE)
    # The search counts a cusp on the state after it; a piece's own cost leaves it to the junction
    # (the convention of the post-processing), and ``cost`` keeps it.
    steps -= lattice.motion.change_direction_penalty * _junction_flags(direction[primitives], shot)
    return SearchOutcome(path, steering[primitives], cost, explored, len(xs), tree, search_time, shot, steps,
                         direction[primitives], primitives)
