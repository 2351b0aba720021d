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

The loop runs compiled (:mod:`.kernels.astar`): it pops, tests and expands states on its own
and returns to :class:`_KernelSearch` for what only Python decides exactly (a footprint's sweep,
obstacle polygons, a point within 1e-8 m of a terrain region's edge, shots, the goal's heading,
the budget's check every 2,048 states or fewer when the terrain is costly to test), then resumes
where it stopped.

Costs are kept as integers (micrometres, rounded up) so that equal-cost paths tie exactly
and the order of exploration is reproducible.  Ties in f go to the deeper
state (larger g), which makes the search run straight down an exact heuristic.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .cancel import cancel_reason
from .collision import Collision, EdgeCost
from .connections import ConnectionChecker
from .errors import InvalidInput, NoPathFound, PlanningCanceled, PlanningTimeout
from .heuristics import CostToGo
from . import kernels
from .kernels import astar as ka
from .kernels.geometry import pack_rasters, pack_terrain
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
        request's world build counts against it); now by default, after
        :func:`.kernels.warm_up` (the first budget of a process waits for it).
    """

    def __init__(self, max_time: float, max_expansions: int, cancel=None, progress=None,
                 progress_interval: float = 0.1, started: float | None = None) -> None:
        # A plan's clock starts once the compiled kernels are ready (once per process): no budget
        # pays for compiling or loading them.
        kernels.warm_up()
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
        self.check_clock()
        if self.expansions >= self.max_expansions:
            raise PlanningTimeout(
                f"expansion budget of {self.max_expansions} states ran out; raise max_iterations",
                explored_states=self.expansions, generated_states=self.generated)

    def check_clock(self) -> None:
        """Raise if the plan was cancelled or its time ran out (not its expansions): for work on a
        state already counted, which the expansion limit, checked before counting, let through."""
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
    if cost_model not in COST_MODELS:
        raise InvalidInput(f"unknown cost_model {cost_model!r}; choose one of {', '.join(COST_MODELS)}")
    if shots is not None and cost_model != "integral":
        raise InvalidInput("the analytic expansion ranks shots by their terrain cost: it needs cost_model integral")
    started = time.perf_counter()
    search = _KernelSearch(world, lattice, goal, heuristic, start, budget, cost_model == "paper_eq5", shots,
                           footprint, sweeps)
    return search.run(started)


class _KernelSearch:
    """One level's search: the tables of the compiled loop (:mod:`.kernels.astar`) and the Python
    answers to its events (exact tests, shots, the goal, the budget)."""

    def __init__(self, world, lattice, goal, heuristic, start, budget, literal, shots, footprint, sweeps) -> None:
        self.lattice, self.goal, self.budget, self.shots, self.literal = lattice, goal, budget, shots, literal
        self.terrain = world.terrain
        grid = CellGrid.for_world(world, lattice)
        K = lattice.n_headings
        motions = lattice.motions
        A = len(motions)
        directions = [p.direction for p in motions]
        # With reverse gear a cell keeps one state per direction of arrival, so that a cusp's penalty
        # cannot let a state that must still turn round block one that need not.
        D = 2 if any(d < 0 for d in directions) else 1
        slots = [0 if d > 0 else 1 for d in directions] if D == 2 else [0] * A
        # Indexed by a state's action + 1, the start's -1 reading the leading 0 (no slot, no
        # direction); a forward-only car never pays for a cusp, so its directions read 0 too.
        self.slot_of = np.array([0] + slots, dtype=np.int64)
        self.dir_of = np.array([0] + (directions if D == 2 else [0] * A), dtype=np.int64)
        cusp_int = math.ceil(lattice.motion.change_direction_penalty * COST_SCALE)
        collision = Collision(world, footprint)
        self.free_primitives = collision.primitives(lattice, sweeps)
        self.ends = np.ascontiguousarray(lattice.primitives[:, :, -1, :2])
        self.rel = np.ascontiguousarray(lattice.primitives[:, :, :, :2])
        self.next_m = np.ascontiguousarray(lattice.successor_heading, dtype=np.int64)
        # Index in ``best`` of each successor, less its cell's: heading, then direction slot.
        self.next_key = self.next_m * D + np.array(slots, dtype=np.int64)[None, :]
        # Heuristic layer of every lattice heading (the heuristic grid is absolute).
        self.layer_of = grid.heading_layer(lattice.heading(np.arange(K))).astype(np.int64)
        self.h_of, self.ask = _heuristic_table(heuristic, grid)
        budget.check()  # the tables above scale with the grid; the maps below may be built now
        terrain = world.terrain
        self.factors = np.array(lattice.cost_factors, dtype=np.float64)
        self.lengths = np.array(lattice.lengths, dtype=np.float64)
        # Edge costs round up, so a path's integer cost is never below its length.
        self.length_int = np.array([math.ceil(length * COST_SCALE) for length in lattice.lengths], dtype=np.int64)
        self.default_edges = np.array([math.ceil(length * terrain.default_cost * f * COST_SCALE)
                                       for length, f in zip(lattice.lengths, lattice.cost_factors)], dtype=np.int64)
        # States with no obstacle, or one terrain cost, within one action's reach (and the footprint's
        # beyond it) skip the exact tests.
        clear = collision.clear_map(lattice.reach)
        edge_cost = EdgeCost(world, lattice.reach, budget.check)
        self.primitive_costs = edge_cost.primitives(lattice)
        flat = self.flat = edge_cost.flat
        if flat is not None and (flat.origin, flat.cell, flat.nx, flat.ny) != (clear.origin, clear.cell, clear.nx, clear.ny):
            raise AssertionError("the clearance and flat-cost maps must share their cells")
        self.clear_flags = np.frombuffer(clear.flags, dtype=np.uint8)
        self.flat_costs = np.zeros(0) if flat is None else np.frombuffer(flat.costs, dtype=np.float64)
        budget.check()
        rasters = pack_rasters(world)
        self.rasters = (rasters.bounds, rasters.padded, rasters.geometry)
        packed = pack_terrain(terrain)
        self.packed_terrain = packed.arrays()
        n_samples = self.rel.shape[2]
        ip = np.zeros(ka.N_INT, dtype=np.int64)
        ip[[ka.I_NX, ka.I_NY, ka.I_K, ka.I_D, ka.I_A]] = grid.nx, grid.ny, K, D, A
        ip[ka.I_LITERAL] = literal
        ip[ka.I_PRUNE] = D == 2 and not literal
        ip[ka.I_SHOTS] = shots is not None
        ip[ka.I_CUSP] = cusp_int
        ip[[ka.I_CLEAR_NX, ka.I_CLEAR_NY]] = clear.nx, clear.ny
        ip[ka.I_FLAT] = flat is not None
        # The kernel tests collisions of a point robot against rasters itself; a footprint's sweep
        # and obstacle polygons are asked of Python (shapely), as is a point near a region's edge.
        ip[ka.I_COLLIDE] = footprint is None and world.obstacle_union is None
        ip[ka.I_COST] = packed.compilable
        ip[ka.I_NSAMPLES] = n_samples
        fp = np.zeros(ka.N_FLOAT)
        fp[[ka.F_X0, ka.F_Y0, ka.F_DX]] = grid.origin[0], grid.origin[1], grid.dx
        fp[[ka.F_GX, ka.F_GY, ka.F_HW]] = goal.x, goal.y, goal.half_width
        fp[[ka.F_CLEAR_X0, ka.F_CLEAR_Y0, ka.F_CLEAR_CELL]] = clear.origin[0], clear.origin[1], clear.cell
        fp[ka.F_DEFAULT] = terrain.default_cost
        fp[ka.F_STEP] = lattice.step
        fp[ka.F_D_MIN] = math.inf
        ctx = np.zeros(ka.CTX_SIZE, dtype=np.int64)
        ctx[ka.SHOT_EVERY] = 1
        ctx[ka.CHECK_EVERY] = ka.CHECK_EVERY_STATES
        self.expansions0, self.generated0 = budget.expansions, budget.generated
        ctx[ka.EXPANSION_LIMIT] = budget.max_expansions - budget.expansions
        if shots is not None:
            fp[[ka.F_SHOT_RATIO, ka.F_SHOT_MAX]] = shots.ratio, shots.max_length
            self.accept = math.floor(shots.lower_bound(start) * (1 + shots.tolerance) * COST_SCALE)
        self.ip, self.fp, self.ctx = ip, fp, ctx
        # Every generated state, by id: position [m], heading index, parent id, action (the
        # primitive's index in the lattice's table, -1 for the start), integer cost.
        capacity = 4096
        self.xs, self.ys = np.empty(capacity), np.empty(capacity)
        self.ms, self.parents, self.acts, self.costs = (np.empty(capacity, dtype=np.int64) for _ in range(4))
        self.hf, self.hr, self.hid = (np.empty(capacity, dtype=np.int64) for _ in range(3))
        # Best rank (integer cost, or length for paper_eq5) that reached each cell (and direction).
        self.best = np.full(grid.size * D, _INF, dtype=np.int64)
        self.free = np.zeros(A, dtype=np.uint8)
        self.edges = np.zeros(A, dtype=np.int64)
        self.t_end = np.zeros(A)
        self.h_ask = np.zeros(A, dtype=np.int64)
        self.px, self.py, self.mid = np.zeros(n_samples), np.zeros(n_samples), np.zeros(max(1, n_samples - 1))
        self._seed(grid, start)

    def _seed(self, grid, start) -> None:
        """The start: state 0, the first entry of the open list."""
        K, D = self.ip[ka.I_K], self.ip[ka.I_D]
        self.xs[0], self.ys[0] = start[0], start[1]
        self.ms[0], self.parents[0], self.acts[0], self.costs[0] = 0, -1, -1, 0
        cell0 = grid.flat_cell_function()(start[0], start[1])
        h0 = self._h(cell0 * K + int(self.layer_of[0]))
        t0 = float(self.terrain.cost_at(np.array([start[0]]), np.array([start[1]]))[0]) if self.literal else 1.0
        f0 = h0 if not self.literal else _scaled(t0, h0)
        self.hf[0], self.hr[0], self.hid[0] = f0, 0, 0
        self.best[cell0 * K * D] = 0
        self.ctx[ka.N_STATES], self.ctx[ka.HEAP_N], self.ctx[ka.GENERATED] = 1, 1, 1
        self.budget.generated += 1  # the start

    def _h(self, index: int) -> int:
        if self.h_of[index] == ka.UNKNOWN:
            self.h_of[index] = self.ask(int(index))
        return int(self.h_of[index])

    def _sync(self) -> None:
        """The budget's counts from the kernel's."""
        self.budget.expansions = self.expansions0 + int(self.ctx[ka.EXPLORED])
        self.budget.generated = self.generated0 + int(self.ctx[ka.GENERATED])

    def run(self, started: float) -> SearchOutcome:
        """Run the kernel, answering its events, to the level's outcome."""
        ctx, budget, shots = self.ctx, self.budget, self.shots
        self.candidate = None  # the best goal candidate from a shot: (total integer cost, state id, shot)
        self.started = started
        while True:
            event = ka.run(ctx, self.ip, self.fp, self.xs, self.ys, self.ms, self.parents, self.acts, self.costs,
                           self.hf, self.hr, self.hid, self.best, self.h_of, self.clear_flags, self.flat_costs,
                           self.ends, self.rel, self.next_m, self.next_key, self.layer_of, self.slot_of,
                           self.dir_of, self.length_int, self.lengths, self.factors, self.default_edges, self.free,
                           self.edges, self.t_end, self.h_ask, self.px, self.py, self.mid, *self.rasters,
                           *self.packed_terrain)
            self._sync()
            if event == ka.EMPTY:
                if self.candidate is not None:  # the lattice cannot reach the goal region, but a shot did
                    return self._outcome(self.candidate[1], self.candidate[2], self.candidate[0])
                raise NoPathFound(
                    f"no path at resolution {self.lattice.level} after exploring {int(ctx[ka.EXPLORED])} states "
                    f"(every reachable cell was searched)",
                    explored_states=budget.expansions, generated_states=budget.generated)
            if event == ka.GROW:
                self._grow()
                continue
            # The kernel asks for the expansion limit (CHECK) before it counts a state, as the
            # limit always was; the other events come for a state already counted.
            if event == ka.CHECK:
                budget.check()
            else:
                budget.check_clock()
            sid = int(ctx[ka.CUR])
            if event == ka.GOAL:
                done = self._at_goal(sid)
                if done is not None:
                    return done
            elif event == ka.SHOT:
                done = self._shoot(sid)
                if done is not None:
                    return done
            elif event == ka.EXACT:
                self._answer(sid)

    def _state(self, sid: int):
        """(x [m], y [m], heading [rad], direction of arrival) of a state."""
        return (float(self.xs[sid]), float(self.ys[sid]), float(self.lattice.heading(int(self.ms[sid]))),
                int(self.dir_of[self.acts[sid] + 1]))

    def _at_goal(self, sid: int) -> SearchOutcome | None:
        """The outcome when the state is in the goal region (its heading too), else None."""
        x, y, theta, arrival = self._state(sid)
        goal, shots, candidate = self.goal, self.shots, self.candidate
        if goal.heading is not None and not goal.contains(x, y, theta):
            return None
        if shots is None:
            return self._outcome(sid)
        # In the goal region: one last shot to the goal point itself, then the best candidate.
        path, shot_cost = shots.shoot(x, y, theta, arrival)
        cost_here = int(self.costs[sid])
        if shot_cost < math.inf:
            # The lattice's own path completed to the goal point: a candidate like the others,
            # all of which end there, so the cheapest wins.
            total = cost_here + math.ceil(shot_cost * COST_SCALE)
            if candidate is None or total < candidate[0]:
                candidate = (total, sid, path)
        elif candidate is None or candidate[0] > cost_here + math.hypot(x - goal.x, y - goal.y) * COST_SCALE:
            # No shot from here: ending in the region saves at least the distance to the goal
            # point, so a candidate dearer than that loses to the lattice's own path.
            return self._outcome(sid)
        return self._outcome(candidate[1], candidate[2], candidate[0])

    def _shoot(self, sid: int) -> SearchOutcome | None:
        """Shoot from a state: the outcome when the shot is within tolerance of the lower bound."""
        x, y, theta, arrival = self._state(sid)
        path, shot_cost = self.shots.shoot(x, y, theta, arrival)
        self.ctx[ka.TRIED] = self.shots.tried
        if shot_cost < math.inf:
            total = int(self.costs[sid]) + math.ceil(shot_cost * COST_SCALE)
            if self.candidate is None or total < self.candidate[0]:
                if total <= self.accept:  # within tolerance of the lower bound: nothing can beat it by more
                    return self._outcome(sid, path, total)
                self.candidate = (total, sid, path)
        return None

    def _answer(self, sid: int) -> None:
        """The exact tests the kernel asked for (``ctx[NEED_*]``), by the Python rules."""
        ctx = self.ctx
        x, y, m = float(self.xs[sid]), float(self.ys[sid]), int(self.ms[sid])
        if ctx[ka.NEED_FREE]:
            self.free[:] = self.free_primitives(m, x, y)
        if ctx[ka.NEED_EDGES]:
            self.edges[:] = [math.ceil(v * f * COST_SCALE) if math.isfinite(v) else -1
                             for v, f in zip(self.primitive_costs(m, x, y), self.lattice.cost_factors)]
        for i in range(int(ctx[ka.NEED_H])):
            self._h(int(self.h_ask[i]))
        if ctx[ka.NEED_T]:
            for a in np.flatnonzero(np.isnan(self.t_end)):
                ex = float(self.ends[m, a, 0]) + x
                ey = float(self.ends[m, a, 1]) + y
                self.t_end[a] = float(self.terrain.cost_at(np.array([ex]), np.array([ey]))[0])
        # Answered: a later event of the same state (its successors' needs) must not redo these.
        ctx[ka.NEED_FREE] = ctx[ka.NEED_EDGES] = ctx[ka.NEED_H] = ctx[ka.NEED_T] = 0

    def _grow(self) -> None:
        """Twice the room for states and open-list entries."""
        n, heap_n = int(self.ctx[ka.N_STATES]), int(self.ctx[ka.HEAP_N])
        for name in ("xs", "ys", "ms", "parents", "acts", "costs"):
            old = getattr(self, name)
            if n + len(self.free) > len(old):
                new = np.empty(2 * len(old), dtype=old.dtype)
                new[:n] = old[:n]
                setattr(self, name, new)
        for name in ("hf", "hr", "hid"):
            old = getattr(self, name)
            if heap_n + len(self.free) > len(old):
                new = np.empty(2 * len(old), dtype=old.dtype)
                new[:heap_n] = old[:heap_n]
                setattr(self, name, new)

    def _outcome(self, goal_id: int, shot=None, total=None) -> SearchOutcome:
        n = int(self.ctx[ka.N_STATES])
        table = (self.xs[:n], self.ys[:n], self.ms[:n], self.parents[:n], self.acts[:n], self.costs[:n])
        return _outcome(goal_id, table, self.lattice, int(self.ctx[ka.EXPLORED]), time.perf_counter() - self.started,
                        shot, total)


def _heuristic_table(heuristic: CostToGo, grid: CellGrid):
    """The heuristic in integer cost units, indexed by cell * n_headings + heading layer, and how to
    ask for a value the table does not hold yet (None for a grid heuristic, whose table is whole;
    a heuristic that is not a grid of the level's cells is asked once per (cell, layer), at the
    cell's centre and the layer's heading, then kept)."""
    table = heuristic.as_grid()
    if table is not None and table[0] == grid:
        values = table[1]
        return np.where(np.isfinite(values), np.rint(values * COST_SCALE), _INF).astype(np.int64).ravel(), None
    value = heuristic.value

    def ask(index: int) -> int:
        cell, layer = divmod(index, grid.n_headings)
        row, col = divmod(cell, grid.nx)
        h = value(grid.origin[0] + (col + 0.5) * grid.dx, grid.origin[1] + (row + 0.5) * grid.dx,
                  layer * 2 * math.pi / grid.n_headings)
        return int(round(h * COST_SCALE)) if h < math.inf else _INF
    return np.full(grid.size, ka.UNKNOWN, dtype=np.int64), ask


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
    xs, ys, ms, parents, acts, costs = table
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
