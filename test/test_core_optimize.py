"""PathOptimizer (terrain_planner.optimize): shortcuts and refinement of a lattice chain (no ROS).

The optimiser is given the search's chain of pieces and promises (module docstring of optimize.py):
the chain it returns never costs more, every piece of it is free and costs what it says, it starts
where the given chain starts and ends where it ends (the heading too, unless the end's is free),
and it stops at its deadline or its cancel, keeping what it has.  Each promise is checked here on
chains the paper's search finds on small hand-made worlds, with a fresh checker and the independent
validator, not the optimiser's own bookkeeping.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from core_helpers import box, region, world_with
from terrain_planner import optimize
from terrain_planner.connections import ConnectionChecker
from terrain_planner.optimize import PathOptimizer, Piece
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.steering import Dubins as dubins_steering
from terrain_planner.steering import ReedsShepp as reeds_shepp_steering
from terrain_planner.steering.dubins import DubinsPath
from terrain_planner.steering.reeds_shepp import RSPath
from terrain_planner.validation import validate_path
from terrain_planner.vehicle import MotionModel, VehicleParams

SPACING = 0.05     # the checker's sample spacing [m]
START, GOAL = (1.0, 5.0, 0.0), (10.5, 5.5, 0.0)
WORLDS = {
    "open": lambda: world_with(),
    "obstacles": lambda: world_with(obstacles=[box(4, 3.5, 5, 7), box(7, 2, 7.5, 5.2), box(7, 6.5, 7.5, 10)]),
    "terrain": lambda: world_with(obstacles=[box(5, 0, 5.5, 4)],
                                  regions=[region(3.0, 3, 4, 8, 6, "mud"), region(1.5, 6, 6, 11, 9, "grass")]),
}
#: Least share of the chain's cost the optimiser must save on each world, so that the promises are
#: checked on a changed chain, not on the chain given.  Measured (free end / end heading): open 3.1 /
#: 2.0 %, obstacles 11.8 / 5.1 %, terrain 8.6 / 3.3 %.
IMPROVES = {"open": 0.01, "obstacles": 0.03, "terrain": 0.02}


def letter(action):
    return {-1: "R", 0: "S", 1: "L"}[int(action)]


def lattice_chain(world, goal_heading=False):
    """The paper's search path from START to GOAL as exact pieces (one Dubins arc or straight per
    action), each costed by a checker of the level, with the level's action length and radius."""
    s = PlannerSettings(paper_mode=True, goal_heading=goal_heading, goal_heading_tolerance=0.5)
    result = Planner(s).plan(world, START, GOAL)
    checker = ConnectionChecker(world, result.step, SPACING)
    pieces = []
    for state, action in zip(result.states[:-1], result.actions):
        path = DubinsPath(tuple(float(v) for v in state), letter(action), (result.step,), result.rho)
        poses, cost = checker.cost_of(path)
        assert cost < math.inf
        pieces.append(Piece(path, poses, cost))
    return pieces, checker, result


def total(pieces, junction=None):
    joints = 0.0 if junction is None else sum(junction(a.path, b.path) for a, b in zip(pieces[:-1], pieces[1:]))
    return sum(p.cost for p in pieces) + joints


def same_pose(a, b, tol=1e-9):
    return math.dist(a[:2], b[:2]) <= tol and abs(math.remainder(a[2] - b[2], 2 * math.pi)) <= tol


def check_chain(out, given, world, reach, rho, free_end):
    """The optimiser's promises, checked independently of it."""
    assert total(out) <= total(given) + 1e-9, (total(out), total(given))
    assert same_pose(out[0].path.start, given[0].path.start)
    end, wanted = out[-1].path.end, given[-1].path.end
    if free_end:
        assert math.dist(end[:2], wanted[:2]) <= 1e-9
    else:
        assert same_pose(end, wanted)
    fresh = ConnectionChecker(world, reach, SPACING)       # no state shared with the optimiser's checker
    for a, b in zip(out[:-1], out[1:]):
        assert same_pose(a.path.end, b.path.start, 1e-6), (a.path, b.path)
    for piece in out:
        assert fresh.cost_of(piece.path)[1] == pytest.approx(piece.cost, rel=1e-9, abs=1e-12), piece.path
    path = np.concatenate([out[0].path.sample(SPACING).poses[:1]] + [p.path.sample(SPACING).poses[1:] for p in out])
    problems = validate_path(path, START, end[:2], 1e-6, rho, world, max_gap=SPACING + 1e-6)
    assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)


@pytest.mark.parametrize("free_end", [True, False], ids=["free-end", "end-heading"])
@pytest.mark.parametrize("name", list(WORLDS))
def test_the_optimised_chain_is_cheaper_free_and_keeps_its_ends(name, free_end):
    world = WORLDS[name]()
    given, checker, result = lattice_chain(world, goal_heading=not free_end)
    before = [Piece(p.path, p.poses, p.cost) for p in given]
    optimizer = PathOptimizer(checker, dubins_steering(result.rho), free_end, deadline=math.inf)
    out = optimizer.run(given)
    assert [(p.path, p.cost) for p in given] == [(p.path, p.cost) for p in before]   # the input is not changed
    check_chain(out, given, world, result.step, result.rho, free_end)
    # It did improve the chain (else the checks above would only have tested "nothing changed").
    assert total(out) <= total(given) * (1 - IMPROVES[name]), (total(out), total(given))
    assert optimizer.kept > 0 and len(out) < len(given)


def test_a_past_deadline_returns_the_chain_unchanged_and_checks_nothing():
    world = WORLDS["obstacles"]()
    given, checker, result = lattice_chain(world)
    checked = checker.checked
    optimizer = PathOptimizer(checker, dubins_steering(result.rho), True, deadline=float("-inf"))
    out = optimizer.run(given)
    assert [p.path for p in out] == [p.path for p in given]
    assert checker.checked == checked and optimizer.tried == 0
    assert optimizer.piece(given[0].path) is None          # nothing is checked after the deadline
    chain, why = optimizer.rebuild(given)
    assert chain is None and "time budget" in why
    assert optimizer.rebuild([]) == ([], "")                # nothing to rebuild: no time needed


class StopAfter:
    """Becomes true after ``n`` questions; remembers how many connections the checker had checked
    by then.  As a cancel its ``is_set`` is asked; as a clock its ``monotonic`` is read."""

    def __init__(self, n, checker):
        self.n, self.asked, self.checker, self.checked_then = n, 0, checker, None

    def _tick(self):
        self.asked += 1
        if self.asked == self.n:
            self.checked_then = self.checker.checked
        return self.asked >= self.n

    def is_set(self):
        return self._tick()

    def monotonic(self):
        return 1.0 if self._tick() else 0.0              # the deadline is 0.5 below


@pytest.mark.parametrize("stop", ["cancel", "deadline"])
def test_a_cancel_or_deadline_mid_run_stops_it_and_keeps_what_it_has(stop, monkeypatch):
    world = WORLDS["terrain"]()
    given, checker, result = lattice_chain(world)
    whole = PathOptimizer(ConnectionChecker(world, result.step, SPACING), dubins_steering(result.rho), True,
                          deadline=math.inf)
    best = total(whole.run(given))
    signal = StopAfter(40, checker)
    if stop == "cancel":
        optimizer = PathOptimizer(checker, dubins_steering(result.rho), True, deadline=math.inf, cancel=signal)
    else:
        # The optimiser's clock reads 0 until the signal's 40th reading, 1 from then on.
        monkeypatch.setattr(optimize, "time", SimpleNamespace(monotonic=signal.monotonic))
        optimizer = PathOptimizer(checker, dubins_steering(result.rho), True, deadline=0.5)
    out = optimizer.run(given)
    assert signal.checked_then is not None, "the optimiser never looked at its cancel or clock 40 times"
    assert checker.checked == signal.checked_then        # not one connection checked after the signal
    check_chain(out, given, world, result.step, result.rho, True)
    assert total(out) > best + 1e-6                      # it stopped before it was done
    assert total(out) < total(given)                     # and kept what it had gained by then


@pytest.mark.parametrize("name", ["obstacles", "terrain"])
def test_every_change_it_keeps_lowers_the_cost(name):
    """Not only the end result: stopped after its n-th look at the cancel, for every n, the chain it
    has never costs more than the one it had at n - 1 (each candidate is checked after a look, so
    every kept change shows up at some n)."""
    world = WORLDS[name]()
    given, checker, result = lattice_chain(world)
    counter = StopAfter(math.inf, checker)
    PathOptimizer(checker, dubins_steering(result.rho), True, math.inf, cancel=counter).run(given)
    previous, drops = total(given), 0
    for n in range(1, counter.asked + 1):
        stopped = PathOptimizer(checker, dubins_steering(result.rho), True, math.inf,
                                cancel=StopAfter(n, checker)).run(given)
        now = total(stopped)
        assert now <= previous + 1e-9, (n, now, previous)
        drops += now < previous - 1e-9
        previous = now
    assert drops >= 5, drops                             # measured: obstacles 10, terrain 8 kept changes


def test_gear_changes_are_charged_so_the_chain_never_gets_dearer():
    """With reverse gear: pieces costed with the reverse penalty, a junction cost at each cusp; the
    chain's total (pieces and junctions) never rises, and a needless cusp is taken out."""
    world = world_with(obstacles=[box(6, 0, 7, 3)])
    rho, step = 1.0, 0.5
    penalties = MotionModel.named("reeds_shepp", VehicleParams(), reverse_penalty=2.0, change_direction_penalty=1.0)
    checker = ConnectionChecker(world, step, SPACING, motion=penalties)

    def junction(a, b):
        signs = [[1 if v > 0 else -1 for v in p.lengths if v != 0] for p in (a, b)]
        return 1.0 if signs[0] and signs[1] and signs[0][-1] != signs[1][0] else 0.0

    # Forward 3 m, back 1 m, forward 4 m along y = 5: two needless cusps.
    pieces, pose = [], (1.0, 5.0, 0.0)
    for length in [step] * 6 + [-step] * 2 + [step] * 8:
        path = RSPath(pose, "S", (length,), rho)
        pieces.append(Piece(path, None, checker.cost_of(path)[1]))
        pose = path.end
    assert total(pieces, junction) == pytest.approx(3 + 2 * 1 + 4 + 2 * 1.0)
    optimizer = PathOptimizer(checker, reeds_shepp_steering(rho), False, math.inf, junction=junction)
    out = optimizer.run(pieces)
    assert total(out, junction) <= total(pieces, junction) + 1e-9
    assert same_pose(out[0].path.start, pieces[0].path.start) and same_pose(out[-1].path.end, pieces[-1].path.end)
    assert total(out, junction) == pytest.approx(6.0, abs=1e-6)     # straight ahead: 6 m, no cusp
    fresh = ConnectionChecker(world, step, SPACING, motion=penalties)
    for piece in out:
        assert fresh.cost_of(piece.path)[1] == pytest.approx(piece.cost, rel=1e-9)
