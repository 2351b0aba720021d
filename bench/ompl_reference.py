"""Reference path lengths for the bench's quality cases (bench/quality_worlds.py), computed with OMPL.

OMPL is never a dependency of the project: run this in a scratch venv of its own, from the
repository root, with the project's source on PYTHONPATH::

    python3 -m venv /work/ompl-venv
    /work/ompl-venv/bin/pip install ompl numpy shapely scipy pyyaml pillow
    cd /work/main && PYTHONPATH=src/terrain_planner /work/ompl-venv/bin/python bench/ompl_reference.py

Options: ``--seconds 45`` (per planner run), ``--seeds 1 2``, ``--planners InformedRRTstar BITstar``,
``--only CASE ...`` (re-run some cases, keep the others' entries from the existing file).
It writes bench/references.json; the bench reads that file and needs no OMPL.

What it computes
----------------
open queries
    The exact optimum: the minimum over 720 final headings of
    ``DubinsStateSpace(rho).distance(start, (goal_x, goal_y, heading))``, refined by a golden-section
    search within one heading step of the best.
two_walls and every real-map query
    The best of several asymptotically optimal planner runs (each ``--seconds`` long, one seed each,
    one OMPL process at a time): state space ``DubinsStateSpace(rho)`` over the world's bounds,
    path-length objective, goal = the goal point within ``GOAL_TOLERANCE`` (planar distance), any
    final heading.  Each solution is then shortened by OMPL's own PathSimplifier (vertex reduction,
    partial shortcuts, perturbation, better goal states; it keeps only valid, shorter changes).
    Every raw and simplified path is interpolated densely by OMPL (``PathGeometric.interpolate``)
    and checked with the project's independent ``terrain_planner.validation.validate_path`` and
    ``World.blocked_points``; only paths that pass count.  The reference is the shortest of them:
    an upper bound on the true optimum, not the optimum itself.
dubins_check
    OMPL's pose-to-pose Dubins distance for 200 seeded random pose pairs, to cross-check the
    project's own Dubins code without OMPL.

Collision checking
------------------
States are checked with the project's ``World.blocked_points`` (a point robot; the world's own
inflation as loaded).  Motions are checked by a MotionValidator written here: OMPL calls Python
once per motion instead of once per state (a Python callback costs ~15 us, so per-state checks
starved the planners), the motion's Dubins curve is sampled every quarter map cell (at most
0.05 m) and tested with the project's ``World.blocked_polylines`` (exact for polygons; for grids,
every cell each chord touches plus the corner cells).  The Dubins curve is computed here in numpy;
``check_dubins_against_ompl`` verifies at start-up that it matches OMPL's own distance and
interpolation, and every reported path is re-checked on OMPL's own interpolation anyway.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import random
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import quality_worlds as qw  # noqa: E402

from terrain_planner.validation import validate_path  # noqa: E402

RHO = qw.TURNING_RADIUS
#: Planar distance from the goal point that counts as arrived [m] (free final heading).
GOAL_TOLERANCE = 0.05
#: Spacing of the dense interpolation that the validator checks [m].
DENSE_STEP = 0.02
#: Final headings of the open-world optimum's first pass.
HEADINGS = 720
#: Goal headings given to BIT* (it plans to a fixed set of goal states); the RRT* variants sample
#: a uniformly random heading at every goal sample instead.
BIT_GOAL_HEADINGS = 72
#: Time the PathSimplifier may spend on one solution [s].
SIMPLIFY_SECONDS = 10.0
OUT = HERE / "references.json"
TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------------------------
# Cases

def planning_cases() -> dict:
    """name -> (World, start, goal) of every case that needs a planner."""
    world, start, goal = qw.two_walls()
    out = {"two_walls": (world, start, goal)}
    for name, world, start, goal in qw.real_map_queries():
        out[name] = (world, start, goal)
    return out


def cell_size(world) -> float:
    """Finest raster cell of the world [m], or 0.2 m for a world of polygons only."""
    res = world.finest_resolution
    return res if math.isfinite(res) else 0.2


# --------------------------------------------------------------------------------------------
# Dubins curves in numpy, for the motion validator (checked against OMPL before use)

def _mod2pi(a: float) -> float:
    a = a % TWO_PI
    return 0.0 if TWO_PI - a < 1e-9 else a


def dubins_word(q0, q1, rho: float):
    """The shortest Dubins path from pose q0 to pose q1.

    Returns
    -------
    tuple
        (length [m], ((kind, amount), ...)): kind 'L', 'S' or 'R'; amount is the turn [rad] of an
        arc, the length [m] of a straight.
    """
    x0, y0, t0 = q0
    x1, y1, t1 = q1
    s0, c0, s1, c1 = math.sin(t0), math.cos(t0), math.sin(t1), math.cos(t1)
    ls, rs = (x0 - rho * s0, y0 + rho * c0), (x0 + rho * s0, y0 - rho * c0)   # turning centres
    lg, rg = (x1 - rho * s1, y1 + rho * c1), (x1 + rho * s1, y1 - rho * c1)
    words = []
    for kind, cs, cg in (("L", ls, lg), ("R", rs, rg)):                       # LSL, RSR
        vx, vy = cg[0] - cs[0], cg[1] - cs[1]
        phi, d = math.atan2(vy, vx), math.hypot(vx, vy)
        a, b = (_mod2pi(phi - t0), _mod2pi(t1 - phi)) if kind == "L" else (_mod2pi(t0 - phi), _mod2pi(phi - t1))
        words.append((rho * (a + b) + d, ((kind, a), ("S", d), (kind, b))))
    for first, cs, cg in (("L", ls, rg), ("R", rs, lg)):                      # LSR, RSL
        vx, vy = cg[0] - cs[0], cg[1] - cs[1]
        d2 = vx * vx + vy * vy - 4 * rho * rho
        if d2 < 0:
            continue
        p = math.sqrt(d2)
        if first == "L":
            phi = math.atan2(vy, vx) + math.atan2(2 * rho, p)
            a, b = _mod2pi(phi - t0), _mod2pi(phi - t1)
            words.append((rho * (a + b) + p, (("L", a), ("S", p), ("R", b))))
        else:
            phi = math.atan2(vy, vx) - math.atan2(2 * rho, p)
            a, b = _mod2pi(t0 - phi), _mod2pi(t1 - phi)
            words.append((rho * (a + b) + p, (("R", a), ("S", p), ("L", b))))
    for first, cs, cg in (("R", rs, rg), ("L", ls, lg)):                      # RLR, LRL
        vx, vy = cg[0] - cs[0], cg[1] - cs[1]
        d = math.hypot(vx, vy)
        if d >= 4 * rho or d < 1e-12:
            continue
        h = math.sqrt(4 * rho * rho - 0.25 * d * d)
        for sgn in (1.0, -1.0):
            cm = (cs[0] + 0.5 * vx - sgn * h * vy / d, cs[1] + 0.5 * vy + sgn * h * vx / d)
            u1 = ((cm[0] - cs[0]) / (2 * rho), (cm[1] - cs[1]) / (2 * rho))   # towards the first touch
            u2 = ((cm[0] - cg[0]) / (2 * rho), (cm[1] - cg[1]) / (2 * rho))   # towards the second
            if first == "R":
                p1, p2 = math.atan2(-u1[0], u1[1]), math.atan2(-u2[0], u2[1])
                a, m, b = _mod2pi(t0 - p1), _mod2pi(p2 - p1), _mod2pi(p2 - t1)
                words.append((rho * (a + m + b), (("R", a), ("L", m), ("R", b))))
            else:
                p1, p2 = math.atan2(u1[0], -u1[1]), math.atan2(u2[0], -u2[1])
                a, m, b = _mod2pi(p1 - t0), _mod2pi(p1 - p2), _mod2pi(t1 - p2)
                words.append((rho * (a + m + b), (("L", a), ("R", m), ("L", b))))
    return min(words, key=lambda w: w[0])


def dubins_points(q0, segments, rho: float, step: float) -> np.ndarray:
    """(n, 3) poses along a Dubins word from q0, at most ``step`` [m] apart, both ends included."""
    x, y, t = q0
    parts = [np.array([[x, y, t]])]
    for kind, amount in segments:
        length = amount if kind == "S" else rho * amount
        if length <= 0:
            continue
        s = np.linspace(0.0, length, max(1, math.ceil(length / step)) + 1)[1:]
        if kind == "S":
            pts = np.column_stack([x + s * math.cos(t), y + s * math.sin(t), np.full_like(s, t)])
        else:
            k = 1.0 if kind == "L" else -1.0
            th = t + k * s / rho
            pts = np.column_stack([x + k * rho * (np.sin(th) - math.sin(t)), y - k * rho * (np.cos(th) - math.cos(t)), th])
        parts.append(pts)
        x, y, t = pts[-1]
    return np.concatenate(parts)


# --------------------------------------------------------------------------------------------
# OMPL pieces (imported lazily: quality_worlds and the JSON need no OMPL)

def _ompl():
    from ompl import base as ob, geometric as og, util as ou
    ou.setLogLevel(ou.LOG_WARN)
    return ob, og, ou


def ompl_version() -> str:
    return metadata.version("ompl")


def dubins_space(bounds=None):
    ob, _, _ = _ompl()
    space = ob.DubinsStateSpace(RHO)
    xmin, ymin, xmax, ymax = bounds if bounds is not None else (-1e3, -1e3, 1e3, 1e3)
    b = ob.RealVectorBounds(2)
    b.setLow(0, xmin), b.setLow(1, ymin), b.setHigh(0, xmax), b.setHigh(1, ymax)
    space.setBounds(b)
    return space


def _set(state, q):
    state.setX(float(q[0])), state.setY(float(q[1])), state.setYaw(float(q[2]))
    return state


def check_dubins_against_ompl(space, n: int = 2000, seed: int = 11) -> float:
    """Largest disagreement [m] of :func:`dubins_word` / :func:`dubins_points` with OMPL's distance and interpolation."""
    rng = random.Random(seed)
    a, b, c = space.allocState(), space.allocState(), space.allocState()
    worst = 0.0
    for _ in range(n):
        scale = rng.choice((0.5, 2.0, 10.0))
        q0 = (rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-math.pi, math.pi))
        q1 = (rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-math.pi, math.pi))
        length, segments = dubins_word(q0, q1, RHO)
        worst = max(worst, abs(length - space.distance(_set(a, q0), _set(b, q1))))
        pts = dubins_points(q0, segments, RHO, 1e-3)
        for f in (0.13, 0.5, 0.91):
            space.interpolate(a, b, f, c)
            # dubins_points spaces each segment evenly; find the point at arc length f * length.
            arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts[:, :2], axis=0).T))])
            k = int(np.argmin(np.abs(arc - f * length)))
            worst = max(worst, math.hypot(pts[k, 0] - c.getX(), pts[k, 1] - c.getY()) - 1e-3)
    return worst


class _Classes:
    """OMPL subclasses, made on first use so that importing this module needs no OMPL."""

    _made = None

    @classmethod
    def get(cls):
        if cls._made is None:
            ob, _, _ = _ompl()

            class PointGoal(ob.GoalSampleableRegion):
                """The goal point within ``tolerance`` [m] (planar distance), any heading.

                ``headings`` 0: every sample gets a random heading; n > 0: n fixed headings in turn
                (BIT* plans to the set of goal states it is given).
                """

                def __init__(self, si, x, y, tolerance, headings, seed):
                    super().__init__(si)
                    self.x, self.y, self.headings = float(x), float(y), int(headings)
                    self.setThreshold(tolerance)
                    self.rng = random.Random(seed)
                    self.count = 0

                def distanceGoal(self, state):
                    return math.hypot(state.getX() - self.x, state.getY() - self.y)

                def sampleGoal(self, state):
                    if self.headings:
                        yaw = -math.pi + TWO_PI * (self.count % self.headings) / self.headings
                    else:
                        yaw = self.rng.uniform(-math.pi, math.pi)
                    self.count += 1
                    state.setX(self.x), state.setY(self.y), state.setYaw(yaw)

                def maxSampleCount(self):
                    return self.headings or 1

            class WorldMotionValidator(ob.MotionValidator):
                """A Dubins motion is valid when its densely sampled curve misses every obstacle."""

                def __init__(self, si, world, step):
                    super().__init__(si)
                    self.world, self.step = world, float(step)
                    self.calls = 0

                def checkMotion(self, s1, s2, *last_valid):
                    self.calls += 1
                    q0 = (s1.getX(), s1.getY(), s1.getYaw())
                    _, segments = dubins_word(q0, (s2.getX(), s2.getY(), s2.getYaw()), RHO)
                    pts = dubins_points(q0, segments, RHO, self.step)
                    return not bool(self.world.blocked_polylines(pts[None, :, :2])[0])

            cls._made = (PointGoal, WorldMotionValidator)
        return cls._made


# --------------------------------------------------------------------------------------------
# Open world: the exact optimum

def free_heading_optimum(space, start, goal) -> tuple[float, float]:
    """min over final headings of OMPL's Dubins distance start -> (goal, heading): (length [m], heading [rad])."""
    a, b = space.allocState(), space.allocState()
    _set(a, start)

    def f(h):
        return space.distance(a, _set(b, (goal[0], goal[1], h)))

    hs = -math.pi + TWO_PI * np.arange(HEADINGS) / HEADINGS
    values = [f(h) for h in hs]
    k = int(np.argmin(values))
    best_h, best = float(hs[k]), float(values[k])
    lo, hi = best_h - TWO_PI / HEADINGS, best_h + TWO_PI / HEADINGS
    g = (math.sqrt(5) - 1) / 2
    c, d = hi - g * (hi - lo), lo + g * (hi - lo)
    fc, fd = f(c), f(d)
    for _ in range(80):
        if fc < fd:
            hi, d, fd = d, c, fc
            c = hi - g * (hi - lo)
            fc = f(c)
        else:
            lo, c, fc = c, d, fd
            d = lo + g * (hi - lo)
            fd = f(d)
    for h, v in ((c, fc), (d, fd)):
        if v < best:
            best, best_h = float(v), float(h)
    return best, (best_h + math.pi) % TWO_PI - math.pi


def open_references(n: int = 20, seed: int = qw.OPEN_SEED) -> dict:
    space = dubins_space()
    out = {}
    for name, _world, start, goal in qw.open_queries(n, seed):
        t0 = time.perf_counter()
        length, heading = free_heading_optimum(space, start, goal)
        out[name] = {
            "group": "open",
            "reference_length_m": round(length, 9),
            "final_heading_rad": round(heading, 9),
            "method": {"kind": "exact optimum",
                       "how": f"min over {HEADINGS} final headings of DubinsStateSpace(rho).distance, "
                              "golden-section refined within one heading step of the best",
                       "seconds": round(time.perf_counter() - t0, 3)},
            "query": {"start": list(start), "goal": list(goal), "world": f"open {qw.OPEN_SIZE:g} x {qw.OPEN_SIZE:g} m",
                      "open_queries": {"n": n, "seed": seed}},
        }
    return out


def dubins_pairs(n: int = 200, seed: int = 7) -> list:
    """OMPL's Dubins distance for ``n`` seeded random pose pairs (positions within 1, 3 or 10 m).

    Returns
    -------
    list of dict
        ``{start: [x, y, theta], goal: [x, y, theta], length_m}`` (m, rad).
    """
    space = dubins_space()
    rng = np.random.default_rng(seed)
    a, b = space.allocState(), space.allocState()
    pairs = []
    for k in range(n):
        scale = (1.0, 3.0, 10.0)[k % 3]
        q0 = [round(float(v), 6) for v in (*rng.uniform(-scale, scale, 2), rng.uniform(-math.pi, math.pi))]
        q1 = [round(float(v), 6) for v in (*rng.uniform(-scale, scale, 2), rng.uniform(-math.pi, math.pi))]
        pairs.append({"start": q0, "goal": q1, "length_m": round(space.distance(_set(a, q0), _set(b, q1)), 12)})
    return pairs


DUBINS_CHECK_ABOUT = {"turning_radius_m": RHO, "seed": 7, "n": 200,
                      "how": "OMPL DubinsStateSpace(rho).distance(start, goal), pose to pose "
                             "(x [m], y [m], theta [rad]); positions within 1, 3 or 10 m of the origin in turn"}


# --------------------------------------------------------------------------------------------
# One planner run (in a process of its own: OMPL's seed must be set before its first random number)

def states_of(path) -> np.ndarray:
    return np.array([(s.getX(), s.getY(), s.getYaw()) for s in path.getStates()])


def check_path(path, og, world, start, goal) -> dict:
    """Interpolate ``path`` densely with OMPL and check it with the project's validator."""
    dense = og.PathGeometric(path)
    dense.interpolate(max(dense.getStateCount(), math.ceil(path.length() / DENSE_STEP) + 1))
    pts = states_of(dense)
    violations = validate_path(pts, start, goal, GOAL_TOLERANCE, RHO, world,
                               occupied_threshold=world.occupied_threshold, allow_unknown=world.allow_unknown)
    blocked = int(np.count_nonzero(world.blocked_points(pts[:, 0], pts[:, 1])))
    chords = float(np.hypot(*np.diff(pts[:, :2], axis=0).T).sum())
    return {"valid": not violations and blocked == 0, "violations": [f"{v.kind} at {v.index}: {v.detail}" for v in violations[:5]],
            "n_violations": len(violations), "blocked_points": blocked, "dense_points": len(pts),
            "chord_length_m": round(chords, 6)}


def simplify(path, og, si, goal, objective, seconds: float, is_valid):
    """Shorten a copy of ``path`` with OMPL's PathSimplifier until three rounds bring nothing or time is up.

    Each round first adds states along the curve (one per metre; the curve itself is unchanged), so
    that perturbation and shortcuts have vertices to move.  Every step works on a trial copy, kept
    only when it is shorter and ``is_valid`` (the project's validator on OMPL's dense interpolation):
    partialShortcutPath, in particular, checks some shortcuts in the reverse direction, which is a
    different curve in the asymmetric Dubins space, and can return a path through an obstacle.
    """
    simple = og.PathGeometric(path)
    simplifier = og.PathSimplifier(si, goal, objective)
    steps = [lambda p, s=s: simplifier.perturbPath(p, s) for s in (1.0, 0.3, 0.1, 0.03)]
    steps += [simplifier.partialShortcutPath, simplifier.reduceVertices, lambda p: simplifier.findBetterGoal(p, 0.5)]
    t_end = time.perf_counter() + seconds
    idle = 0
    while time.perf_counter() < t_end and idle < 3:
        before = simple.length()
        simple.interpolate(max(simple.getStateCount(), math.ceil(simple.length())))
        for step in steps:
            trial = og.PathGeometric(simple)
            step(trial)
            if trial.length() < simple.length() - 1e-9 and is_valid(trial):
                simple = trial
        idle = idle + 1 if simple.length() > before - 1e-4 else 0
    trial = og.PathGeometric(simple)
    if simplifier.reduceVertices(trial) and trial.length() <= simple.length() and is_valid(trial):
        simple = trial
    return simple


def plan_once(case: str, planner_name: str, seed: int, seconds: float) -> dict:
    ob, og, ou = _ompl()
    ou.RNG.setSeed(seed)
    world, start, goal = planning_cases()[case]
    PointGoal, WorldMotionValidator = _Classes.get()
    space = dubins_space(world.bounds)
    mismatch = check_dubins_against_ompl(space, n=300)
    if mismatch > 1e-6:
        raise RuntimeError(f"the numpy Dubins curve differs from OMPL's by {mismatch} m")
    setup = og.SimpleSetup(space)
    si = setup.getSpaceInformation()
    setup.setStateValidityChecker(lambda s: not bool(world.blocked_points(s.getX(), s.getY())))
    cell = cell_size(world)
    si.setStateValidityCheckingResolution(0.5 * cell / space.getMaximumExtent())
    validator = WorldMotionValidator(si, world, min(0.25 * cell, 0.05))
    si.setMotionValidator(validator)
    setup.setStartState(_set(space.allocState(), start))
    goal_region = PointGoal(si, goal[0], goal[1], GOAL_TOLERANCE,
                            BIT_GOAL_HEADINGS if planner_name.startswith("BIT") else 0, seed)
    setup.setGoal(goal_region)
    objective = ob.PathLengthOptimizationObjective(si)
    setup.setOptimizationObjective(objective)
    planner = getattr(og, planner_name)(si)
    setup.setPlanner(planner)
    t0 = time.perf_counter()
    status = setup.solve(seconds)
    plan_s = time.perf_counter() - t0
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    out = {"case": case, "planner": planner_name, "seed": seed, "seconds": seconds, "plan_s": round(plan_s, 3),
           "status": str(status), "exact": bool(setup.haveExactSolutionPath()), "vertices": data.numVertices(),
           "motion_checks": validator.calls}
    if not setup.haveExactSolutionPath():
        return out
    raw = og.PathGeometric(setup.getSolutionPath())
    out["raw"] = {"length_m": raw.length(), **check_path(raw, og, world, start, goal)}
    t1 = time.perf_counter()
    simple = simplify(raw, og, si, goal_region, objective, SIMPLIFY_SECONDS,
                      lambda p: check_path(p, og, world, start, goal)["valid"])
    out["simplify_s"] = round(time.perf_counter() - t1, 3)
    out["simplified"] = {"length_m": simple.length(), **check_path(simple, og, world, start, goal)}
    out["raw"]["states"] = states_of(raw).round(6).tolist()
    out["simplified"]["states"] = states_of(simple).round(6).tolist()
    return out


# --------------------------------------------------------------------------------------------
# Driver

def run_worker(case: str, planner: str, seed: int, seconds: float) -> dict:
    """One planner run in a child process (at most one OMPL process at a time)."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", case, planner, str(seed), str(seconds)]
    t0 = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=seconds + SIMPLIFY_SECONDS + 180)
    except subprocess.TimeoutExpired:
        return {"case": case, "planner": planner, "seed": seed, "error": "timed out", "wall_s": round(time.perf_counter() - t0, 1)}
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
    if done.returncode != 0 or not lines:
        return {"case": case, "planner": planner, "seed": seed, "error": f"exit {done.returncode}: {done.stderr[-800:]}",
                "wall_s": round(time.perf_counter() - t0, 1)}
    result = json.loads(lines[-1])
    result["wall_s"] = round(time.perf_counter() - t0, 1)
    return result


def summarise(case: str, runs: list, start, goal, planners, seeds, seconds) -> dict:
    lower, _ = free_heading_optimum(dubins_space(), start, goal)
    candidates = []
    for r in runs:
        for kind in ("raw", "simplified"):
            if kind in r and r[kind]["valid"]:
                candidates.append((r[kind]["length_m"], kind, r))
    entry = {"group": "real_map" if "/" in case else "walls",
             "query": {"start": list(start), "goal": list(goal), "goal_tolerance_m": GOAL_TOLERANCE,
                       "final_heading": "free"},
             "runs": [{k: v for k, v in r.items() if k not in ("raw", "simplified")}
                      | {kind: {k: v for k, v in r[kind].items() if k != "states"}
                         for kind in ("raw", "simplified") if kind in r} for r in runs]}
    entry["free_space_optimum_m"] = round(lower, 6)
    entry["free_space_optimum_how"] = (
        "free-heading Dubins optimum to the exact goal point without obstacles (as for the open queries): a lower "
        f"bound for paths ending at the goal point; one ending within the {GOAL_TOLERANCE} m tolerance can be "
        "shorter by about that much")
    entry["best_raw_length_m"] = min((c[0] for c in candidates if c[1] == "raw"), default=None)
    if not candidates:
        entry["reference_length_m"] = None
        entry["method"] = {"kind": "none", "note": "no run found a valid exact solution"}
        return entry
    length, kind, run = min(candidates, key=lambda c: c[0])
    entry["reference_length_m"] = round(length, 6)
    entry["method"] = {"kind": "best valid planner path (an upper bound on the optimum)",
                       "planner": run["planner"], "seed": run["seed"], "path": kind,
                       "planners_tried": list(planners), "seeds_tried": list(seeds), "seconds_per_run": seconds,
                       "simplifier": "OMPL PathSimplifier: reduceVertices, partialShortcutPath, perturbPath, findBetterGoal"
                                     if kind == "simplified" else None}
    entry["path_states"] = run[kind]["states"]
    return entry


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=45.0)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--planners", nargs="+", default=["InformedRRTstar", "BITstar"])
    parser.add_argument("--only", nargs="*", help="cases to (re-)run; the others are kept from the existing file")
    parser.add_argument("--worker", nargs=4, metavar=("CASE", "PLANNER", "SEED", "SECONDS"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)

    if args.worker:
        case, planner, seed, seconds = args.worker
        print(json.dumps(plan_once(case, planner, int(seed), float(seconds))), flush=True)
        sys.stdout.flush()
        os._exit(0)   # skip nanobind's leak report at interpreter exit

    old = json.loads(OUT.read_text()) if OUT.exists() and args.only else {}
    cases = dict(old.get("cases", {}))
    t_all = time.perf_counter()
    if not args.only or any(name.startswith("open") for name in args.only):
        cases.update(open_references())
        print(f"open queries: {len([c for c in cases.values() if c.get('group') == 'open'])} exact optima", flush=True)
    for case, (_world, start, goal) in planning_cases().items():
        if args.only and case not in args.only:
            continue
        runs = []
        for planner in args.planners:
            for seed in args.seeds:
                r = run_worker(case, planner, seed, args.seconds)
                runs.append(r)
                lengths = {k: (round(r[k]["length_m"], 3), r[k]["valid"]) for k in ("raw", "simplified") if k in r}
                print(f"{case:40s} {planner:16s} seed {seed}: {lengths or r.get('error') or r.get('status')} "
                      f"({r.get('wall_s')} s)", flush=True)
        cases[case] = summarise(case, runs, start, goal, args.planners, args.seeds, args.seconds)
        print(f"{case:40s} reference {cases[case]['reference_length_m']}", flush=True)

    out = {
        "about": "Reference path lengths [m] for the bench's quality cases (bench/quality_worlds.py), made by "
                 "bench/ompl_reference.py with OMPL in a scratch venv. Planner references are the shortest valid "
                 "path found (upper bounds on the optimum); open-world ones are exact free-heading Dubins optima.",
        "generated": {"date": datetime.date.today().isoformat(), "ompl_version": ompl_version(),
                      "python": platform.python_version(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                      "command": "PYTHONPATH=src/terrain_planner /work/ompl-venv/bin/python bench/ompl_reference.py "
                                 + " ".join(argv if argv is not None else sys.argv[1:]),
                      "wall_s": round(time.perf_counter() - t_all, 1)},
        "vehicle": {"turning_radius_m": RHO, "wheelbase_m": 0.33, "max_steer_rad": math.pi / 6},
        "goal": {"kind": "point, free final heading", "tolerance_m": GOAL_TOLERANCE},
        "collision": "point robot; states by World.blocked_points, motions by World.blocked_polylines on the Dubins "
                     "curve sampled every min(cell / 4, 0.05 m); every reported path re-checked by "
                     "terrain_planner.validation.validate_path on OMPL's interpolation every <= "
                     f"{DENSE_STEP} m",
        "cases": dict(sorted(cases.items())),
        "dubins_check": dubins_pairs(),
        "dubins_check_about": DUBINS_CHECK_ABOUT,
    }
    if args.only and "generated" in old:   # the cases kept from the old file were made by its run
        out["generated"] = old["generated"] | {"updated": out["generated"]}
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {OUT}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
