"""``make soak``: the planner under load and over long runs.

Four parts, each with pass/fail checks; a summary goes to stdout and to
``soak/results/latest.json``, and the exit status is 1 if any check failed.

plans
    1,000 plans in a row in this process on random worlds (fixed seed): obstacle
    and terrain polygons, occupancy grids with occupied and unknown cells, cost
    grids with impassable cells, inflation, goal headings, every heuristic,
    anytime, both cost models, time budgets from 5 ms to 0.5 s.  Every path is
    checked with the independent validator; every failure must be a planner
    error (no other exception); a plan may stop at most 50 ms past its time
    budget, in the planning thread's CPU time (``time.thread_time``: it grows
    only with work done, so an unchecked loop past the deadline shows and time
    spent descheduled on a busy machine does not; the wall-clock overrun is
    reported beside it); resident memory may grow by less than 10 % over the
    second half of the plans (a leak grows on; the heap's warm-up plateau,
    reached by plan 300 to 1,000, does not), and its growth after plan 100 is
    reported.
    This part runs in a child process with ``PYTHONMALLOC=malloc`` and RSS is
    sampled after glibc's ``malloc_trim``: Python's small-object allocator
    keeps a 256 kB arena while any object in it lives, so with it RSS creeps up
    to a plateau (about +10 % here) although live memory does not grow
    (``--allocator pymalloc`` measures that instead).

spam
    The ``planner_node`` executable as its own process on a 200 x 200 m map on
    which one plan takes about two seconds, and 100 goals a second for
    10 s.  Checks: the node answers ``get_parameters`` within 1 s throughout;
    every goal the node received gets exactly one ``planner_status`` and the
    statuses keep up with the goals (no queue builds up); the last goal is
    planned (SUCCESS, and the plan ends at it and passes the validator); the
    node does not leak: its idle RSS after the spam (whose last goal is the
    warm-up's goal, so the node holds the same world and heuristic) is within
    10 % of its idle RSS after the warm-up plan, each the median of five
    samples 0.2 s apart once the node has been idle for 0.5 s; and the mean of
    the last third of the RSS samples taken during the spam (one at each goal)
    is within 10 % of the first third's (single samples swing by one plan's
    arrays).
    The node runs with ``PYTHONMALLOC=malloc`` and ``MALLOC_MMAP_THRESHOLD_=131072``
    (``--node-allocator malloc``): every block of 128 kB or more (a plan's
    arrays) is then mmapped and handed back to the OS when freed, so RSS follows
    live memory.  With glibc's defaults (``--node-allocator default``) freed
    arrays may stay in the heap (after the first large free glibc raises its
    mmap threshold, so later arrays of that size come from the heap and are
    kept when freed), and idle RSS depends on which plans ran before: at
    bfc6d29 it ended 40 MB (+30 %) above the warm-up figure, nearly all of it
    within the first second of the spam, then flat, where the fixed threshold
    gave +1.5 %.  That is cached heap, not a leak, but it can hide a leak of
    its size.

action
    The same ``planner_node`` process set-up (its own node, allocator and
    checks of a clean exit and a log without traceback), and an rclpy action
    client sending 500 ``compute_path_to_pose`` goals at 50 a second
    (``use_start`` true) on a 40 x 40 m map of the spam map's kind, each goal
    from a start 3 to 10 m away, so one plan takes some tens of ms (about
    30 ms) and most goals arrive while another plans (planner_server's
    semantics: the running plan finishes, one goal waits, a newer one
    replaces it, ABORTED); every goal's result is requested.  Checks: every goal is accepted; every goal gets
    exactly one result (results counted per goal id, none missing after a
    drain of up to 30 s and a quiet second), reaches exactly one terminal
    state on the action's status topic, and gets one ``planner_status`` (each
    result's status among them once); every result is ABORTED or SUCCEEDED
    (none CANCELED: only a client's cancel is), some are ABORTED; the last goal SUCCEEDED with a path that ends at it and
    passes the validator; and the node's idle RSS after the spam (whose last
    goal is the warm-up's) is within 10 % of its idle RSS after the warm-up,
    measured as in the spam part.  That RSS grows with the goals: at 4e69af1
    by 8 to 13 kB a goal (+5 to 6 % for 500 goals, +7 % for 1,000 in a 20 s
    run), so a longer spam would fail the check.  rclpy's action server keeps
    every finished goal and its result for ``result_timeout`` (900 s; the node
    sets none), which may account for it; that is not yet confirmed.

hostile
    Issue 22's hostile inputs replayed one at a time against one ``planner_node``
    process (budget ``max_planning_time`` 2 s) on a 16 x 10 m map at 0.05 m with
    a wall block and a 0.5 m terrain cost grid whose mud band (cost 10) the good
    path goes round: maps with bad lengths, NaN / infinite / 1e20 origins,
    rotated or non-unit origins, 30000^2 and 2^32-1 declared sizes, resolution 0
    or NaN, cell values of 101; terrain layers with region, grid and default
    costs of 1e7, 1e-44, NaN and 0, bad polygons, a 30000^2 declared grid,
    20,000 triangles; a 1 x 1 m mask at 0.05 m in a corner of the 0.5 m terrain
    grid (the mud must stay: the path's cost at least 95 % of the warm-up's), a
    10 x 10 mask of 1e-5 m cells with one impassable cell on a 10 x 4 m map;
    NaN, infinite, 1e308, non-unit and other-frame poses on goal_pose,
    start_pose, initialpose and compute_path_to_pose, goals inside the wall and
    outside the map; parameters the node must refuse; inflation_radius 4 and 8 m
    on a 30 x 30 m map at 0.05 m (refused, or a bounded outcome), then failing
    goals with it and after it is set back.  Then seeded random mutations
    (``--hostile-count``, ``--hostile-seconds``, ``--hostile-seed``) of those
    messages and of the good ones: flipped cell and cost values, scaled or
    extreme origins and resolutions, changed sizes, truncated or extended
    arrays, extreme positions and quaternions, other frames.  After each case
    every input it changed is sent again as it was, and a good goal follows.
    Checks: every topic message and action goal gets exactly one
    ``planner_status`` (an action goal one result, its status among them), a
    parameter set none; inputs to refuse get one INVALID_INPUT (TF_ERROR for a frame) refusal (the
    node's "<topic> rejected" prefix; parameters: refused by the service);
    failing goals fail and every good goal plans SUCCESS (so a refused input
    kept the previous one); every planned request's ``plan`` (same stamp) is
    empty on failure and ends at the goal on SUCCESS; no stale path (after each
    step the latched plan is the last planned request's, and a goal with no
    status leaves no old path); status messages under 1,000 characters, no
    number of more than 20 significant digits, a reason, never "unexpected";
    no request CANCELED; each step answered within the budget + 1 s of the
    node's CPU time (send to status: on a busy machine wall time says
    little); ``get_parameters`` answered within 1 s during every step; node
    RSS (sampled every 10 ms) within its idle figure after the warm-up + 300
    MB, and above + 1.5 GB the soak kills the node (the machine is shared) and
    the part ends there; at the end, with the good inputs back, the warm-up
    goal plans SUCCESS with a valid path; a clean exit without a traceback.

Run ``python soak/run.py --help`` for options (shorter runs while developing).
"""

from __future__ import annotations

import argparse
import array
import ctypes
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

from terrain_planner import kernels
from terrain_planner.errors import PlannerError
from terrain_planner.grids import GridGeometry
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.terrain import CostGrid, TerrainModel, TerrainRegion
from terrain_planner.validation import validate_path
from terrain_planner.world import OccupancyGrid, World

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "soak" / "results"
HEURISTICS = ("manhattan", "dubins", "reeds_shepp", "chebyshev", "none")
OVERRUN_LIMIT = 0.05          # [s] past the time budget
RSS_GROWTH_LIMIT = 0.10       # relative
#: [s] for a planner_node to come up: with no kernel cache yet it compiles them first (~30 s idle).
NODE_STARTUP_S = 180.0
RESPONSE_LIMIT = 1.0          # [s] for a get_parameters answer during the spam
NODE_ALLOCATOR_ENV = {        # --node-allocator malloc: RSS follows live memory (see the docstring)
    "malloc": {"PYTHONMALLOC": "malloc", "MALLOC_MMAP_THRESHOLD_": "131072"},
    "default": {},
}
IDLE_SETTLE = 0.5             # [s] idle before the RSS samples
IDLE_SAMPLES, IDLE_GAP = 5, 0.2
PARTS = ("plans", "spam", "action", "hostile")


def trim_heap() -> None:
    """Hand freed heap pages back to the OS (glibc ``malloc_trim``), so that RSS samples measure live
    memory rather than how much the allocator keeps cached; a leak still shows.  No-op elsewhere."""
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def rss_kb(pid: int | str = "self") -> int:
    """Resident set size of a process [kB], from /proc/<pid>/status."""
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError(f"no VmRSS in /proc/{pid}/status")


def node_idle_rss(pid: int, spin_until) -> tuple[float, list[int]]:
    """(median, samples) of a node's RSS [kB] once it has been idle for IDLE_SETTLE s, IDLE_SAMPLES
    samples IDLE_GAP s apart; ``spin_until(pred, timeout)`` keeps the caller's executor spinning
    meanwhile, so a late status still lands."""
    spin_until(lambda: False, IDLE_SETTLE)
    samples = []
    for i in range(IDLE_SAMPLES):
        if i:
            spin_until(lambda: False, IDLE_GAP)
        samples.append(rss_kb(pid))
    return float(np.median(samples)), samples


def _rect(x0, y0, x1, y1) -> Polygon:
    return Polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


# --------------------------------------------------------------------------- part 1: plans


def random_case(rng: np.random.Generator) -> dict:
    """One random world, start, goal and settings (12 x 10 m)."""
    W, H = 12.0, 10.0
    start = (float(rng.uniform(0.5, 4)), float(rng.uniform(0.5, 9.5)), float(rng.uniform(-np.pi, np.pi)))
    goal = (float(rng.uniform(8, 11.5)), float(rng.uniform(0.5, 9.5)), float(rng.uniform(-np.pi, np.pi)))
    clear = [shapely.Point(p[:2]).buffer(0.4) for p in (start, goal)]

    def rects(n, lo, hi):
        out = []
        for _ in range(n):
            x, y = rng.uniform(0, W), rng.uniform(0, H)
            w, h = rng.uniform(lo, hi, 2)
            out.append((x, y, min(x + w, W), min(y + h, H)))
        return out

    obstacles = [p for p in (_rect(*r) for r in rects(rng.integers(0, 6), 0.2, 2.5))
                 if not any(p.intersects(c) for c in clear)]
    regions = [TerrainRegion(_rect(*r), float(rng.uniform(1.1, 6.0)), "r") for r in rects(rng.integers(0, 5), 0.5, 4)]
    occupancy = cost_grid = None
    kind = rng.choice(["polygons", "occupancy", "costgrid", "both"])
    if kind in ("occupancy", "both"):
        res = float(rng.choice([0.05, 0.1, 0.2]))
        g = GridGeometry(int(round(W / res)), int(round(H / res)), res)
        data = np.zeros((g.height, g.width), dtype=np.int8)
        for value in (100, -1, 80, 30):
            for x0, y0, x1, y1 in rects(rng.integers(0, 4), 0.1, 1.5):
                data[int(y0 / res):int(np.ceil(y1 / res)), int(x0 / res):int(np.ceil(x1 / res))] = value
        for x, y, _ in (start, goal):
            r = int(np.ceil(0.4 / res))
            c, w = int(x / res), int(y / res)
            data[max(0, w - r):w + r + 1, max(0, c - r):c + r + 1] = 0
        occupancy = OccupancyGrid(data, g)
    if kind in ("costgrid", "both"):
        g = GridGeometry(12, 10, 1.0)
        costs = rng.choice([1.0] * 6 + [1.5, 3.0, np.inf], size=(10, 12))
        for x, y, _ in (start, goal):
            costs[int(y), int(x)] = 1.0
        cost_grid = CostGrid(costs, g)
    allow_unknown = bool(rng.random() < 0.6)
    inflation = float(rng.choice([0.0, 0.0, 0.1, 0.25]))
    world = World((0, 0, W, H), obstacles, occupancy, allow_unknown=allow_unknown,
                  terrain=TerrainModel(regions, cost_grid, float(rng.choice([1.0, 2.0]))),
                  inflation_radius=inflation)
    budget = float(rng.choice([0.005, 0.02, 0.08, 0.5, 0.5, 0.5]))
    settings = PlannerSettings(
        heuristic=str(rng.choice(HEURISTICS)), max_resolution=int(rng.integers(1, 5)),
        max_planning_time=budget, goal_heading=bool(rng.random() < 0.2),
        goal_tolerance=float(rng.choice([0.0, 0.0, 0.3])), anytime=bool(rng.random() < 0.15),
        cost_model=str(rng.choice(["integral", "integral", "integral", "paper_eq5"])))
    return dict(world=world, start=start, goal=goal, settings=settings, allow_unknown=allow_unknown,
                kind=str(kind))


def run_plans(n: int, seed: int, log) -> dict:
    """Part 1: n plans in a row on random worlds, each path validated."""
    rng = np.random.default_rng(seed)
    outcomes: dict[str, int] = {}
    failures: list[dict] = []
    worst = {"overrun_s": -math.inf}              # wall clock, reported
    worst_cpu = {"overrun_s": -math.inf}          # planning thread's CPU time, judged
    wall_over_limit = 0
    # As the node does when it starts: the compiled kernels are loaded (or compiled) before the
    # first plan, whose CPU time would otherwise include it (0.5 s: the whole budget many times).
    kernels.warm_up()
    trim_heap()
    rss = [(0, rss_kb())]            # after malloc_trim (see trim_heap)
    rss_raw = list(rss)              # before it
    planner = None
    started = time.monotonic()
    for i in range(n):
        case = random_case(rng)
        s = case["settings"]
        # Reuse a planner while the settings stay (heuristic cache), as the node does.
        if planner is None or planner.settings != s or rng.random() < 0.5:
            planner = Planner(s)
        t0, c0 = time.monotonic(), time.thread_time()
        try:
            result = planner.plan(case["world"], case["start"], case["goal"])
            error = None
        except PlannerError as exc:
            result, error = None, exc
        except Exception as exc:  # a bug: anything but a PlannerError
            result, error = None, exc
            frame = traceback.extract_tb(exc.__traceback__)[-1]
            failures.append({"case": i, "what": "unexpected exception",
                             "detail": f"{type(exc).__name__}: {exc} (at {Path(frame.filename).name}:{frame.lineno} "
                                       f"in {frame.name}; {case['settings']})",
                             "traceback": "".join(traceback.format_exception(exc))[-1500:]})
        elapsed, cpu = time.monotonic() - t0, time.thread_time() - c0
        overrun, overrun_cpu = elapsed - s.max_planning_time, cpu - s.max_planning_time
        outcome = type(error).__name__ if error else "path"
        if overrun > worst["overrun_s"]:
            worst = {"overrun_s": overrun, "case": i, "budget_s": s.max_planning_time, "elapsed_s": elapsed,
                     "cpu_s": cpu, "outcome": outcome}
        if overrun_cpu > worst_cpu["overrun_s"]:
            worst_cpu = {"overrun_s": overrun_cpu, "case": i, "budget_s": s.max_planning_time, "elapsed_s": elapsed,
                         "cpu_s": cpu, "outcome": outcome}
        wall_over_limit += overrun > OVERRUN_LIMIT
        if overrun_cpu > OVERRUN_LIMIT:
            failures.append({"case": i, "what": "time budget overrun",
                             "detail": f"{cpu:.3f} s of CPU ({elapsed:.3f} s wall) for a {s.max_planning_time} s "
                                       "budget"})
        name = "path" if result is not None else type(error).__name__
        outcomes[name] = outcomes.get(name, 0) + 1
        if result is not None:
            half = s.goal_tolerance if s.goal_tolerance > 0 else result.step / 2
            problems = validate_path(
                result.path, case["start"], case["goal"], half, s.vehicle.min_turning_radius, case["world"],
                allow_unknown=case["allow_unknown"],
                goal_heading=case["goal"][2] if s.goal_heading else None,
                goal_heading_tolerance=s.goal_heading_tolerance)
            if problems:
                failures.append({"case": i, "what": "invalid path",
                                 "detail": "; ".join(f"{v.kind}@{v.index}: {v.detail}" for v in problems[:5])})
        if i + 1 == min(100, n) or (i + 1) % 50 == 0 or i == n - 1:
            rss_raw.append((i + 1, rss_kb()))
            trim_heap()
            rss.append((i + 1, rss_kb()))
        if (i + 1) % 100 == 0:
            log(f"  plans: {i + 1}/{n}, {len(failures)} failures, {time.monotonic() - started:.0f} s, "
                f"RSS {rss[-1][1] / 1024:.1f} MB")
    after_100 = next(kb for k, kb in rss if k == min(100, n))
    end = rss[-1][1]
    growth = (end - after_100) / after_100
    # A leak grows without end; the allocator's heap settles to a plateau (with clothoid paths, by
    # plan 300 to 1,000: 65 -> 72-76 MB, while tracemalloc's live Python memory stays under 1 MB).
    # So the second half is judged: from plan n/2 to the end, where a leak of 14 kB a plan still
    # shows as 10 %; the growth after plan 100 is reported beside it.
    half = min((k for k, _ in rss if k >= n // 2), default=rss[-1][0])
    at_half = next(kb for k, kb in rss if k == half)
    second_half = (end - at_half) / at_half
    checks = {"no invalid path or unexpected exception": not any(f["what"] != "time budget overrun"
                                                                 for f in failures),
              f"overrun <= {OVERRUN_LIMIT * 1000:.0f} ms (planning thread CPU time)":
                  worst_cpu["overrun_s"] <= OVERRUN_LIMIT,
              f"RSS growth over the second half (plan {half} to {n}) < {RSS_GROWTH_LIMIT:.0%}":
                  second_half < RSS_GROWTH_LIMIT}
    return {"cases": n, "seed": seed, "outcomes": outcomes, "failures": failures, "failures_count": len(failures),
            "worst_overrun": worst, "worst_overrun_cpu": worst_cpu,
            "wall_overruns_over_limit": wall_over_limit, "rss_start_kb": rss[0][1],
            "rss_after_100_kb": after_100, "rss_end_kb": end, "rss_growth_after_100": growth,
            "rss_half_plan": half, "rss_half_kb": at_half, "rss_growth_second_half": second_half,
            "rss_samples_kb": rss, "rss_untrimmed_samples_kb": rss_raw,
            "rss_untrimmed_growth_after_100": (rss_raw[-1][1] - next(kb for k, kb in rss_raw if k == min(100, n)))
            / next(kb for k, kb in rss_raw if k == min(100, n)),
            "seconds": time.monotonic() - started, "checks": checks}


# --------------------------------------------------------------------------- part 2: goal spam


def spam_map(seed: int = 5, size: float = 200.0, res: float = 0.1, blocks: int = 1100):
    """(occupancy (n, n) int8, GridGeometry): scattered blocks and a wall with one gap [m]."""
    rng = np.random.default_rng(seed)
    n = int(round(size / res))
    occ = np.zeros((n, n), dtype=np.int8)
    for _ in range(blocks):
        cx, cy = rng.integers(0, n, 2)
        w, h = rng.integers(5, 40, 2)
        occ[cy:cy + h, cx:cx + w] = 100
    m = n // 2
    occ[0:int(n * 0.8), m:m + 5] = 100
    occ[int(n * 0.85):, m:m + 5] = 100
    occ[0:50, 0:50] = 0
    occ[-50:, -50:] = 0
    return occ, GridGeometry(n, n, res)


def free_goals(occ, geometry, count, rng, margin=0.6):
    """``count`` (x, y) [m] whose square of half-width ``margin`` is free."""
    r = int(np.ceil(margin / geometry.resolution))
    size = geometry.width * geometry.resolution
    out = []
    while len(out) < count:
        x, y = rng.uniform(3.0, size - 3.0, 2)
        c, w = int(x / geometry.resolution), int(y / geometry.resolution)
        if not occ[w - r:w + r + 1, c - r:c + r + 1].any():
            out.append((float(x), float(y)))
    return out


def _planner_exe() -> str:
    from ament_index_python.packages import get_package_prefix

    path = Path(get_package_prefix("terrain_planner")) / "lib" / "terrain_planner" / "planner_node"
    if not os.access(path, os.X_OK):
        raise SystemExit(f"soak: {path} is not installed; run `make setup`")
    return str(path)


def _our_action() -> str:
    """Where the node serves our ComputePathToPose (whose result carries the PlannerStatus the soak
    pairs with planner_status): under ``terrain_planner/`` when nav2_msgs takes the standard name."""
    try:
        import nav2_msgs.action  # noqa: F401
    except ImportError:
        return "compute_path_to_pose"
    return "terrain_planner/compute_path_to_pose"


OUR_ACTION = _our_action()


def _launch_node(ns: str, node_log: Path, node_allocator: str,
                 overrides: tuple = ("max_planning_time:=60.0",)) -> subprocess.Popen:
    """The planner_node executable in its own process under namespace ``ns``, logging to ``node_log``,
    with config/txt1.yaml and the ``name:=value`` parameter ``overrides``."""
    node_log.parent.mkdir(parents=True, exist_ok=True)
    node_env = {k: v for k, v in os.environ.items() if k not in ("PYTHONMALLOC", "MALLOC_MMAP_THRESHOLD_")}
    node_env.update(NODE_ALLOCATOR_ENV[node_allocator], RCUTILS_LOGGING_BUFFERED_STREAM="0")
    params = [arg for o in overrides for arg in ("-p", o)]
    with open(node_log, "w") as f:
        return subprocess.Popen(
            [_planner_exe(), "--ros-args", "--params-file", str(ROOT / "config" / "txt1.yaml"), *params,
             "-r", f"__ns:={ns}"],
            stdout=f, stderr=subprocess.STDOUT, env=node_env)


def _client_node(ns: str, name: str):
    """A private rclpy context, a SingleThreadedExecutor and a node ``name`` under ``ns`` on it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    ctx = Context()
    rclpy.init(context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    node = rclpy.create_node(name, context=ctx, namespace=ns)
    executor.add_node(node)
    return ctx, executor, node


def _close_client(ctx, executor, node) -> None:
    """Undo :func:`_client_node`."""
    executor.remove_node(node)
    node.destroy_node()
    executor.shutdown()
    ctx.try_shutdown()


def _stop_node(proc: subprocess.Popen, node_log: Path, out: dict, checks: dict) -> None:
    """SIGINT the node and check that it exits cleanly and logged no traceback."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        out["node_exit_code"] = proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        out["node_exit_code"] = proc.wait()
    checks["node exits cleanly on SIGINT"] = out["node_exit_code"] == 0
    log_text = node_log.read_text() if node_log.exists() else ""
    checks["no traceback in the node log"] = "Traceback" not in log_text


def _check_plan(plan, start, goal, occ, geometry) -> tuple[bool, bool, list[str]]:
    """(ends at the goal, passes the validator, the first violations) of a nav_msgs/Path on the map."""
    end = plan.poses[-1].pose.position
    end_ok = max(abs(end.x - goal[0]), abs(end.y - goal[1])) <= 0.45
    xy = np.array([(p.pose.position.x, p.pose.position.y, 2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w))
                   for p in plan.poses])
    violations = validate_path(xy, start, goal, 0.45, 0.5716, World(None, (), OccupancyGrid(occ, geometry)))
    return end_ok, not violations, [f"{v.kind}@{v.index}" for v in violations[:5]]


def run_spam(seconds: float, rate: float, log, log_dir: Path, node_allocator: str = "malloc") -> dict:
    """Part 2: goal spam against the planner_node process."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg, Path as PathMsg
    from rcl_interfaces.srv import GetParameters
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from terrain_planner.ros.conversions import occupancy_to_msg, pose_stamped
    from terrain_planner_msgs.msg import PlannerStatus

    occ, geometry = spam_map()
    size = geometry.width * geometry.resolution
    start = (2.0, 2.0, 0.0)
    final_goal = (size - 3.0, size - 3.0)
    rng = np.random.default_rng(11)
    n_goals = int(round(seconds * rate))
    goals = free_goals(occ, geometry, n_goals - 1, rng) + [final_goal]
    ns = f"/soak_{os.getpid()}"
    node_log = log_dir / "planner_node.log"
    # Topic-driven use, latest wins: a newer goal_pose cancels the running plan.
    proc = _launch_node(ns, node_log, node_allocator, ("max_planning_time:=60.0", "request_policy:=latest"))
    ctx, executor, node = _client_node(ns, "soak_client")
    statuses: list[tuple[float, PlannerStatus]] = []
    plans: list = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    map_pub = node.create_publisher(OccupancyGridMsg, "map", latched)
    start_pub = node.create_publisher(PoseStamped, "start_pose", 10)
    goal_pub = node.create_publisher(PoseStamped, "goal_pose", 10)
    node.create_subscription(PlannerStatus, "planner_status", lambda m: statuses.append((time.monotonic(), m)), 1000)
    node.create_subscription(PathMsg, "plan", plans.append, latched)
    params = node.create_client(GetParameters, f"{ns}/terrain_planner/get_parameters")

    def spin_until(pred, timeout):
        deadline = time.monotonic() + timeout
        while not pred() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        return pred()

    checks: dict[str, bool] = {}
    out: dict = {"map": f"{geometry.width} x {geometry.height} cells of {geometry.resolution} m "
                        f"({size:.0f} x {size:.0f} m)", "goals_sent": n_goals, "rate_hz": rate,
                 "seconds": seconds, "node_log": str(node_log), "node_allocator": node_allocator,
                 "node_allocator_env": NODE_ALLOCATOR_ENV[node_allocator]}
    try:
        if not spin_until(lambda: params.service_is_ready() and goal_pub.get_subscription_count() > 0
                          and start_pub.get_subscription_count() > 0, NODE_STARTUP_S):
            raise RuntimeError(f"planner_node did not come up within {NODE_STARTUP_S:.0f} s")
        map_pub.publish(occupancy_to_msg(OccupancyGrid(occ, geometry), "map"))
        time.sleep(0.2)
        start_pub.publish(pose_stamped(*start, "map"))
        spin_until(lambda: False, 0.5)
        # Warm-up: one full plan to the final goal, timed (it must take a second or more to matter).
        t0 = time.monotonic()
        goal_pub.publish(pose_stamped(*final_goal, 0.0, "map"))
        ok = spin_until(lambda: statuses, 120.0)
        if not ok or statuses[0][1].code != PlannerStatus.SUCCESS:
            raise RuntimeError(f"warm-up plan failed: {[(s.code, s.message) for _, s in statuses]}")
        out["single_plan_s"] = statuses[0][1].planning_time
        out["single_plan_wall_s"] = time.monotonic() - t0
        checks["one plan takes >= 1 s on this map"] = out["single_plan_s"] >= 1.0
        # Idle after the warm-up: the node holds this map's world and the final goal's heuristic,
        # as it will after the spam, whose last goal is the same.
        rss_idle_before, rss_idle_before_samples = node_idle_rss(proc.pid, spin_until)
        rss_start = rss_kb(proc.pid)
        n_before = len(statuses)
        goals_before = node_log.read_text().count("goal_pose: goal (")   # the warm-up's
        rss_samples, latencies, backlog = [], [], []
        rss_every_goal = []     # one sample a goal, for the trend: single samples swing by one plan's arrays
        pending_param = None
        t_start = time.monotonic()
        for k, goal in enumerate(goals):
            target = t_start + k / rate
            while True:
                now = time.monotonic()
                if now >= target:
                    break
                executor.spin_once(timeout_sec=min(0.005, target - now))
            goal_pub.publish(pose_stamped(goal[0], goal[1], 0.0, "map"))
            rss_every_goal.append(rss_kb(proc.pid))
            if k % int(rate / 2) == 0:               # twice a second
                rss_samples.append((round(time.monotonic() - t_start, 2), rss_every_goal[-1]))
                backlog.append(k + 1 - (len(statuses) - n_before))
                if pending_param is not None:        # the previous question is still unanswered
                    latencies.append(time.monotonic() - pending_param[1])
                pending_param = (params.call_async(GetParameters.Request(names=["heuristic"])), time.monotonic())
            if pending_param is not None and pending_param[0].done():
                latencies.append(time.monotonic() - pending_param[1])
                pending_param = None
        spam_end = time.monotonic()
        if pending_param is not None:
            spin_until(lambda: pending_param[0].done(), RESPONSE_LIMIT * 5)
            latencies.append(time.monotonic() - pending_param[1])
        rss_end = rss_kb(proc.pid)
        # The last goal: its SUCCESS, then a quiet second so that a late extra status would show.
        done = spin_until(lambda: any(s.code == PlannerStatus.SUCCESS for _, s in statuses[n_before:]), 120.0)
        spin_until(lambda: False, 1.0)
        # Idle again, after the same final-goal plan as the warm-up.
        rss_idle_after, rss_idle_after_samples = node_idle_rss(proc.pid, spin_until)
        final_wait = (statuses[-1][0] - spam_end) if statuses else math.nan
        received = node_log.read_text().count("goal_pose: goal (") - goals_before
        spam_statuses = [s for _, s in statuses[n_before:]]
        codes: dict[str, int] = {}
        for s in spam_statuses:
            name = next(n for n in ("SUCCESS", "NO_PATH", "START_IN_COLLISION", "GOAL_IN_COLLISION",
                                    "START_OUTSIDE_MAP", "GOAL_OUTSIDE_MAP", "INVALID_INPUT", "TIMEOUT",
                                    "NO_MAP", "CANCELED") if getattr(PlannerStatus, n) == s.code)
            codes[name] = codes.get(name, 0) + 1
        last = spam_statuses[-1] if spam_statuses else None
        end_ok = validated = False
        if last is not None and last.code == PlannerStatus.SUCCESS:
            plan = next((p for p in reversed(plans) if p.header.stamp == last.header.stamp), None)
            if plan is not None and plan.poses:
                end_ok, validated, out["final_plan_violations"] = _check_plan(plan, start, final_goal, occ,
                                                                              geometry)
        # RSS swings by a plan's arrays while the spam runs (the node frees them: see the docstring);
        # compare the means of the first and last thirds of the samples, one taken at each goal.
        third = max(1, len(rss_every_goal) // 3)
        trend = float(np.mean(rss_every_goal[-third:]) / np.mean(rss_every_goal[:third])) - 1
        out.update({
            "goals_received_by_node": received, "statuses": len(spam_statuses), "status_codes": codes,
            "last_status": {"code": last.code, "message": last.message, "planning_time_s": last.planning_time,
                            "path_length_m": last.path_length} if last else None,
            "final_plan_after_spam_s": final_wait,
            "param_latency_max_s": max(latencies) if latencies else None,
            "param_latency_mean_s": float(np.mean(latencies)) if latencies else None,
            "param_requests": len(latencies), "backlog_max": max(backlog) if backlog else None,
            "rss_idle_before_kb": rss_idle_before, "rss_idle_before_samples_kb": rss_idle_before_samples,
            "rss_start_kb": rss_start, "rss_end_kb": rss_end, "rss_peak_kb": max(rss_every_goal),
            "rss_idle_after_kb": rss_idle_after, "rss_idle_after_samples_kb": rss_idle_after_samples,
            "rss_growth": (rss_idle_after - rss_idle_before) / rss_idle_before,
            "rss_growth_per_goal_kb": (rss_idle_after - rss_idle_before) / n_goals,
            "rss_trend": trend, "rss_trend_samples": len(rss_every_goal), "rss_samples_kb": rss_samples,
            "rss_spam_thirds_mean_kb": [float(np.mean(rss_every_goal[:third])),
                                        float(np.mean(rss_every_goal[third:-third] or rss_every_goal)),
                                        float(np.mean(rss_every_goal[-third:]))],
            "spam_wall_s": spam_end - t_start})
        checks["node answers get_parameters within 1 s"] = bool(latencies) and max(latencies) <= RESPONSE_LIMIT \
            and len(latencies) >= int(seconds * 2) - 1
        checks["every received goal gets exactly one status"] = received == n_goals and len(spam_statuses) == received
        checks["statuses keep up (backlog <= 2 s of goals)"] = bool(backlog) and max(backlog) <= 2 * rate
        checks["the last goal is planned (SUCCESS)"] = bool(done) and last is not None \
            and last.code == PlannerStatus.SUCCESS
        checks["every earlier goal is CANCELED"] = codes.get("CANCELED", 0) == len(spam_statuses) - 1
        checks["the plan ends at the last goal and is valid"] = end_ok and validated
        checks[f"node RSS idle after the spam within {RSS_GROWTH_LIMIT:.0%} of idle after the warm-up plan"] = \
            out["rss_growth"] < RSS_GROWTH_LIMIT
        checks[f"node RSS during the spam: last third within {RSS_GROWTH_LIMIT:.0%} of the first"] = \
            trend < RSS_GROWTH_LIMIT
    except Exception as exc:
        checks["spam ran to the end"] = False
        out["error"] = "".join(traceback.format_exception(exc))[-1500:]
    finally:
        _close_client(ctx, executor, node)
        _stop_node(proc, node_log, out, checks)
    out["checks"] = checks
    return out


# --------------------------------------------------------------------------- part 3: goal spam on the action


ACTION_MAP = {"size": 40.0, "blocks": 44}   # spam_map's scatter and wall at the 200 m map's density of blocks
ACTION_LEG = (3.0, 10.0)                    # [m] start to goal: one plan takes some tens of ms on that map
ACTION_DRAIN = 30.0                         # [s] after the spam for the last results


def action_pairs(occ, geometry, count, rng, leg=ACTION_LEG, margin=0.6) -> list[tuple]:
    """``count`` ((x, y, yaw) start, (x, y) goal) [m, rad] pairs, both free, ``leg`` apart."""
    r = int(np.ceil(margin / geometry.resolution))
    size = geometry.width * geometry.resolution
    out = []
    while len(out) < count:
        (gx, gy), = free_goals(occ, geometry, 1, rng, margin)
        a, d = rng.uniform(-np.pi, np.pi), rng.uniform(*leg)
        sx, sy = gx + d * np.cos(a), gy + d * np.sin(a)
        if not (3.0 < sx < size - 3.0 and 3.0 < sy < size - 3.0):
            continue
        c, w = int(sx / geometry.resolution), int(sy / geometry.resolution)
        if occ[w - r:w + r + 1, c - r:c + r + 1].any():
            continue
        out.append(((float(sx), float(sy), float(rng.uniform(-np.pi, np.pi))), (gx, gy)))
    return out


def run_action(seconds: float, rate: float, log, log_dir: Path, node_allocator: str = "malloc") -> dict:
    """Part 3: goal spam on the ``compute_path_to_pose`` action of the planner_node process."""
    from action_msgs.msg import GoalStatus, GoalStatusArray
    from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
    from rclpy.action import ActionClient
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_action_status_default
    from terrain_planner.ros.conversions import occupancy_to_msg, pose_stamped
    from terrain_planner_msgs.action import ComputePathToPose
    from terrain_planner_msgs.msg import PlannerStatus

    status_names = {getattr(GoalStatus, n): n[len("STATUS_"):] for n in dir(GoalStatus) if n.startswith("STATUS_")}
    terminal = {GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_CANCELED, GoalStatus.STATUS_ABORTED}
    started = time.monotonic()
    occ, geometry = spam_map(size=ACTION_MAP["size"], blocks=ACTION_MAP["blocks"])
    size = geometry.width * geometry.resolution
    final = ((2.0, 2.0, 0.0), (size - 3.0, size - 3.0))     # the warm-up's request, and the spam's last
    n_goals = int(round(seconds * rate))
    pairs = action_pairs(occ, geometry, n_goals - 1, np.random.default_rng(17)) + [final]
    ns = f"/soak_action_{os.getpid()}"
    node_log = log_dir / "planner_node_action.log"
    proc = _launch_node(ns, node_log, node_allocator)
    ctx, executor, node = _client_node(ns, "soak_action_client")
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    map_pub = node.create_publisher(OccupancyGridMsg, "map", latched)
    # The burst's responses (acceptances, results) come back faster than this process reads them
    # while the node's compiled planning thread takes a core of its own: rclpy's default client
    # queue of 10 lost 4-9 of 500 acceptances, which the node had all received and answered (its
    # log holds 500 requests). A client that sends without waiting needs a queue for the burst.
    burst = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    client = ActionClient(node, ComputePathToPose, OUR_ACTION, goal_service_qos_profile=burst,
                          result_service_qos_profile=burst)
    statuses: list[PlannerStatus] = []
    node.create_subscription(PlannerStatus, "planner_status", statuses.append, 1000)
    # Every goal's terminal states as the server announces them on the action's status topic: one each.
    seen: dict[bytes, int] = {}
    ended: dict[bytes, list[int]] = {}

    def on_goal_statuses(msg) -> None:
        for g in msg.status_list:
            key = bytes(g.goal_info.goal_id.uuid)
            if seen.get(key) != g.status:
                seen[key] = g.status
                if g.status in terminal:
                    ended.setdefault(key, []).append(g.status)

    node.create_subscription(GoalStatusArray, f"{OUR_ACTION}/_action/status", on_goal_statuses,
                             qos_profile_action_status_default)

    def spin_until(pred, timeout):
        deadline = time.monotonic() + timeout
        while not pred() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        return pred()

    def goal_msg(pair):
        (sx, sy, syaw), (gx, gy) = pair
        return ComputePathToPose.Goal(goal=pose_stamped(gx, gy, 0.0, "map"), start=pose_stamped(sx, sy, syaw, "map"),
                                      use_start=True)

    def requests_in_log() -> int:
        return node_log.read_text().count("(compute_path_to_pose): start")

    checks: dict[str, bool] = {}
    out: dict = {"map": f"{geometry.width} x {geometry.height} cells of {geometry.resolution} m "
                        f"({size:.0f} x {size:.0f} m)", "goals_sent": n_goals, "rate_hz": rate, "seconds": seconds,
                 "leg_m": list(ACTION_LEG), "node_log": str(node_log), "node_allocator": node_allocator}
    try:
        if not spin_until(lambda: client.server_is_ready() and map_pub.get_subscription_count() > 0, NODE_STARTUP_S):
            raise RuntimeError(f"planner_node's compute_path_to_pose did not come up within {NODE_STARTUP_S:.0f} s")
        map_pub.publish(occupancy_to_msg(OccupancyGrid(occ, geometry), "map"))
        # Warm-up: the spam's last request, once (again while the map is still on its way).
        for _ in range(20):
            sent = client.send_goal_async(goal_msg(final))
            if not spin_until(sent.done, 30.0) or not sent.result().accepted:
                raise RuntimeError("the warm-up goal was not accepted")
            got = sent.result().get_result_async()
            if not spin_until(got.done, 60.0):
                raise RuntimeError("no result for the warm-up goal within 60 s")
            if got.result().result.status.code != PlannerStatus.NO_MAP:
                break
            spin_until(lambda: False, 0.2)
        warm = got.result()
        if warm.status != GoalStatus.STATUS_SUCCEEDED:
            raise RuntimeError(f"warm-up goal ended {status_names.get(warm.status)}: {warm.result.error_msg}")
        out["single_plan_s"] = warm.result.status.planning_time
        rss_idle_before, rss_idle_before_samples = node_idle_rss(proc.pid, spin_until)
        requests_before, n_before = requests_in_log(), len(statuses)
        seen.clear()
        ended.clear()
        # The spam: one goal every 1/rate s; each accepted goal's result requested at once.
        accepted, rejected, results = {}, [], {}          # goal id -> k; k; goal id -> [(GoalStatus, code)]
        ids: list[bytes | None] = [None] * n_goals
        last_result = []

        def on_result(key, k, future):
            r = future.result()
            results.setdefault(key, []).append((r.status, r.result.status.code, r.result.status.header.stamp))
            if k == n_goals - 1:
                last_result.append(r)

        def on_response(k, future):
            handle = future.result()
            if not handle.accepted:
                rejected.append(k)
                return
            key = bytes(handle.goal_id.uuid)
            ids[k] = key
            accepted[key] = k
            handle.get_result_async().add_done_callback(lambda f, key=key, k=k: on_result(key, k, f))

        responses = []
        rss_every_goal = []
        t_start = time.monotonic()
        for k, pair in enumerate(pairs):
            target = t_start + k / rate
            while True:
                now = time.monotonic()
                if now >= target:
                    break
                executor.spin_once(timeout_sec=min(0.005, target - now))
            future = client.send_goal_async(goal_msg(pair))
            future.add_done_callback(lambda f, k=k: on_response(k, f))
            responses.append(future)
            rss_every_goal.append(rss_kb(proc.pid))
        spam_end = time.monotonic()
        rss_end = rss_kb(proc.pid)
        # Drain: every goal answered, every accepted goal's result in; then a quiet second for late extras.
        drained = spin_until(lambda: all(f.done() for f in responses) and len(results) == len(accepted)
                             and len(statuses) - n_before >= n_goals, ACTION_DRAIN)
        drain_s = time.monotonic() - spam_end
        spin_until(lambda: False, 1.0)
        rss_idle_after, rss_idle_after_samples = node_idle_rss(proc.pid, spin_until)
        spam_statuses = statuses[n_before:]
        by_status: dict[str, int] = {}
        for key in accepted:
            for st, _, _ in results.get(key, []):
                by_status[status_names.get(st, str(st))] = by_status.get(status_names.get(st, str(st)), 0) + 1
        duplicates = sum(len(v) - 1 for v in results.values() if len(v) > 1)
        missing = sum(1 for key in accepted if key not in results)
        topic_duplicates = sum(len(v) - 1 for v in ended.values() if len(v) > 1)
        topic_missing = sum(1 for key in accepted if key not in ended)
        # Each result's PlannerStatus is one that the node published on planner_status, and only once.
        stamps: dict[tuple, int] = {}
        for s in spam_statuses:
            key = (s.header.stamp.sec, s.header.stamp.nanosec)
            stamps[key] = stamps.get(key, 0) + 1
        unmatched = sum(1 for v in results.values() for _, _, st in v if stamps.get((st.sec, st.nanosec)) != 1)
        last = last_result[0] if last_result else None
        end_ok = validated = False
        if last is not None and last.status == GoalStatus.STATUS_SUCCEEDED and last.result.path.poses:
            end_ok, validated, out["final_plan_violations"] = _check_plan(last.result.path, final[0], final[1], occ,
                                                                          geometry)
        third = max(1, len(rss_every_goal) // 3)
        trend = float(np.mean(rss_every_goal[-third:]) / np.mean(rss_every_goal[:third])) - 1
        codes: dict[str, int] = {}
        for v in results.values():
            for _, code, _ in v:
                name = next((n for n in dir(PlannerStatus) if n.isupper() and getattr(PlannerStatus, n) == code),
                            str(code))
                codes[name] = codes.get(name, 0) + 1
        out.update({
            "accepted": len(accepted), "rejected": len(rejected), "answered": sum(f.done() for f in responses),
            "results": sum(len(v) for v in results.values()), "results_by_status": by_status,
            "planner_status_codes": codes, "duplicates": duplicates, "missing": missing,
            "status_topic_duplicates": topic_duplicates, "status_topic_missing": topic_missing,
            "planner_statuses": len(spam_statuses), "results_unmatched_to_planner_status": unmatched,
            "requests_in_node_log": requests_in_log() - requests_before,
            "last_status": status_names.get(last.status) if last else None,
            "last_error_msg": last.result.error_msg if last else None,
            "last_planning_time_s": last.result.status.planning_time if last else None,
            "last_path_length_m": last.result.status.path_length if last else None,
            "drain_s": drain_s, "spam_wall_s": spam_end - t_start,
            "rss_idle_before_kb": rss_idle_before, "rss_idle_before_samples_kb": rss_idle_before_samples,
            "rss_idle_after_kb": rss_idle_after, "rss_idle_after_samples_kb": rss_idle_after_samples,
            "rss_growth": (rss_idle_after - rss_idle_before) / rss_idle_before,
            "rss_growth_per_goal_kb": (rss_idle_after - rss_idle_before) / n_goals,
            "rss_start_kb": rss_every_goal[0], "rss_end_kb": rss_end, "rss_peak_kb": max(rss_every_goal),
            "rss_trend": trend})
        checks["every goal is accepted"] = len(accepted) == n_goals and not rejected
        checks["every goal gets exactly one result (none missing after the drain, no duplicate)"] = \
            drained and missing == 0 and duplicates == 0 and len(results) == n_goals
        checks["every goal reaches exactly one terminal state on the action's status topic"] = \
            topic_missing == 0 and topic_duplicates == 0
        checks["one planner_status a goal, each result's status among them once"] = \
            len(spam_statuses) == n_goals and unmatched == 0 and out["requests_in_node_log"] == n_goals
        checks["every result is ABORTED or SUCCEEDED (none CANCELED)"] = set(by_status) <= {"ABORTED", "SUCCEEDED"}
        checks["some waiting goals are replaced by newer ones (ABORTED)"] = by_status.get("ABORTED", 0) > 0
        checks["the last goal SUCCEEDED with a path that ends at it and is valid"] = \
            last is not None and last.status == GoalStatus.STATUS_SUCCEEDED and end_ok and validated
        checks[f"node RSS idle after the spam within {RSS_GROWTH_LIMIT:.0%} of idle after the warm-up plan"] = \
            out["rss_growth"] < RSS_GROWTH_LIMIT
    except Exception as exc:
        checks["action spam ran to the end"] = False
        out["error"] = "".join(traceback.format_exception(exc))[-1500:]
    finally:
        client.destroy()
        _close_client(ctx, executor, node)
        _stop_node(proc, node_log, out, checks)
    out["checks"] = checks
    out["part_seconds"] = time.monotonic() - started
    return out


# --------------------------------------------------------------------------- part 4: hostile inputs


HOSTILE_SIZE = (16.0, 10.0)              # [m] the baseline map, at HOSTILE_RES
HOSTILE_RES = 0.05                       # [m/cell]
HOSTILE_START = (1.5, 2.0, 0.0)          # [m, m, rad]
HOSTILE_GOAL = (14.5, 2.0)               # [m] beyond the mud band: the cheap way goes round it
HOSTILE_WALL = (12.0, 6.0, 13.0, 9.5)    # [m] an occupied block of the baseline map (goals inside it)
HOSTILE_MUD = (7.0, 0.0, 9.0, 7.0)       # [m] terrain grid cells of cost HOSTILE_MUD_COST; open above y = 7 m
HOSTILE_MUD_COST = 10.0
HOSTILE_TERRAIN_RES = 0.5                # [m/cell] the terrain layer's cost grid
HOSTILE_BUDGET = 2.0                     # [s] the node's max_planning_time in this part
HOSTILE_MARGIN = 1.0                     # [s] of node CPU a step may take past the budget (reading a large
                                         # message on arrival, e.g. 0.5 s for 20,000 triangles, is outside it)
HOSTILE_RSS_LIMIT = 300 * 1024           # [kB] node RSS above its idle figure after the warm-up (judged)
HOSTILE_RSS_GUARD = 1536 * 1024          # [kB] above the idle figure the soak kills the node (a shared machine)
HOSTILE_STEP_TIMEOUT = 40.0              # [s] wall time a step waits for its answers
HOSTILE_QUIET = 0.2                      # [s] after a step's answers, for a late extra one
HOSTILE_TRIANGLES = 20_000               # regions of the many-triangles terrain layer
STATUS_MESSAGE_LIMIT = 1000              # [characters] of a planner_status message
STATUS_DIGITS_LIMIT = 20                 # significant digits of one number in a status message
GOAL_REACHED = 0.46                      # [m] a path's end from its goal (level 1's half cell: 0.449 m)
MUD_KEPT = 0.95                          # a path with the corner mask costs >= this share of the cost without it
#: Inputs a step may leave changed, in the order they are restored: the mask before the map, so that
#: a fine mask sent with a small map is gone before the large map comes back.
LAYERS = ("terrain_mask", "terrain", "map", "start")
_NUMBER = re.compile(r"\d[\d.]*")


@dataclass
class HostileStep:
    """One message (or parameter set) sent to the node, and what it must get.

    ``kind``: map | terrain | terrain_mask | start_pose | initialpose | goal_pose | action | param
    (``msg`` is then a (name, value) pair).  ``expect``: refuse (one INVALID_INPUT or TF_ERROR refusal; a
    parameter: refused by the service), failure (one status, not SUCCESS), success (SUCCESS, path to
    ``target``), accepted (one status that is not a refusal; a parameter: accepted), bounded (a
    refusal or any answer within the limits), any.  ``target``: the (x, y) [m] a goal aims at.
    ``mud``: the path's cost is compared with the warm-up's (the terrain kept under a mask).
    """

    label: str
    kind: str
    msg: object
    expect: str = "any"
    target: tuple | None = None
    mud: bool = False


def _grid_msg(data: np.ndarray, res: float, origin=(0.0, 0.0)):
    from terrain_planner.ros.conversions import occupancy_to_msg

    h, w = data.shape
    return occupancy_to_msg(OccupancyGrid(data.astype(np.int8), GridGeometry(w, h, res, origin)), "map")


def _blocks(size, res, blocks) -> np.ndarray:
    data = np.zeros((int(round(size[1] / res)), int(round(size[0] / res))), dtype=np.int8)
    for x0, y0, x1, y1 in blocks:
        data[int(round(y0 / res)):int(round(y1 / res)), int(round(x0 / res)):int(round(x1 / res))] = 100
    return data


def hostile_baseline() -> dict:
    """The good inputs every hostile step is measured against, and restored to: the map (its
    occupancy and geometry for the validator), the terrain layer (mud band in a 0.5 m cost grid),
    a neutral mask and the start.

    The neutral mask is one 0.5 m cell of value 0 (cost 1) in the far corner, where the terrain
    costs 1 too: sending it replaces any other mask, and it covers no other terrain cell (a mask
    over the whole grid would lift every cell below cost 1 to 1 under the highest-cost rule)."""
    from terrain_planner.ros.conversions import pose_stamped, terrain_to_msg

    occ = _blocks(HOSTILE_SIZE, HOSTILE_RES, [HOSTILE_WALL])
    geometry = GridGeometry(occ.shape[1], occ.shape[0], HOSTILE_RES)
    r = HOSTILE_TERRAIN_RES
    costs = np.ones((int(HOSTILE_SIZE[1] / r), int(HOSTILE_SIZE[0] / r)))
    x0, y0, x1, y1 = HOSTILE_MUD
    costs[int(y0 / r):int(y1 / r), int(x0 / r):int(x1 / r)] = HOSTILE_MUD_COST
    terrain_geometry = GridGeometry(costs.shape[1], costs.shape[0], r)
    return {"occ": occ, "geometry": geometry,
            "map": _grid_msg(occ, HOSTILE_RES),
            "terrain": terrain_to_msg([], 1.0, CostGrid(costs, terrain_geometry), "map"),
            "terrain_mask": _grid_msg(np.zeros((1, 1), dtype=np.int8), r, (HOSTILE_SIZE[0] - r, HOSTILE_SIZE[1] - r)),
            "start": pose_stamped(*HOSTILE_START, "map")}


def _pose(x, y, yaw=0.0, q=None, frame="map", cls=None):
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from terrain_planner.ros.conversions import pose_stamped

    ps = pose_stamped(x, y, yaw, frame)
    pose = ps.pose
    if q is not None:
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = q
    if cls is PoseWithCovarianceStamped:
        msg = PoseWithCovarianceStamped()
        msg.header = ps.header
        msg.pose.pose = pose
        return msg
    return ps


def _action_goal(goal, start=HOSTILE_START, goal_q=None):
    from terrain_planner_msgs.action import ComputePathToPose

    return ComputePathToPose.Goal(goal=_pose(goal[0], goal[1], q=goal_q), start=_pose(*start), use_start=True)


def hostile_cases(base: dict) -> list[tuple[str, list[HostileStep]]]:
    """Issue 22's hostile inputs, each a named list of steps (after each the runner restores what
    was accepted and sends a good goal)."""
    import copy

    from geometry_msgs.msg import PoseWithCovarianceStamped
    from terrain_planner.ros.conversions import terrain_to_msg

    nan, inf = math.nan, math.inf
    S = HostileStep
    cases: list[tuple[str, list[HostileStep]]] = []

    def edited(name, fn):
        msg = copy.deepcopy(base[name] if isinstance(name, str) else name)
        fn(msg)
        return msg

    def origin_q(q):
        def fn(m):
            o = m.info.origin.orientation
            o.x, o.y, o.z, o.w = q
        return fn

    def setattrs(path, value):
        def fn(m):
            obj = m
            *parents, last = path.split(".")
            for p in parents:
                obj = getattr(obj, p)
            setattr(obj, last, value)
        return fn

    def short_data(m):
        m.data = m.data[:-1]

    def long_data(m):
        m.data = m.data + array.array("b", [0] * 10)

    def cell_101(m):
        m.data[5] = 101

    # Maps: bad lengths, NaN origins, rotations, huge declared sizes, origin 1e20.
    for label, fn in (("data one value short", short_data), ("data 10 values too many", long_data),
                      ("origin x NaN", setattrs("info.origin.position.x", nan)),
                      ("origin y inf", setattrs("info.origin.position.y", inf)),
                      ("origin rotated 0.3 rad", origin_q((0.0, 0.0, math.sin(0.15), math.cos(0.15)))),
                      ("origin quaternion not unit (norm 2)", origin_q((0.0, 0.0, 0.0, 2.0))),
                      ("declares 30000 x 30000 cells", lambda m: (setattrs("info.width", 30000)(m),
                                                                  setattrs("info.height", 30000)(m))),
                      ("declares 2^32-1 x 1 cells", lambda m: (setattrs("info.width", 2 ** 32 - 1)(m),
                                                               setattrs("info.height", 1)(m))),
                      ("resolution 0", setattrs("info.resolution", 0.0)),
                      ("resolution NaN", setattrs("info.resolution", nan)),
                      ("origin x 1e20", setattrs("info.origin.position.x", 1e20)),
                      ("origin -1e20, -1e20", lambda m: (setattrs("info.origin.position.x", -1e20)(m),
                                                         setattrs("info.origin.position.y", -1e20)(m))),
                      ("a cell of value 101", cell_101)):
        cases.append((f"map: {label}", [S(f"map: {label}", "map", edited("map", fn), "refuse")]))

    # Terrain layers: costs 1e7, 1e-44 and NaN (regions, grid cells, default), a bad polygon, a huge
    # declared grid, many triangles.
    def with_region(cost, points=((3.0, 7.5), (5.0, 7.5), (5.0, 9.5), (3.0, 9.5))):
        def fn(m):
            m.regions = terrain_to_msg([(list(points), cost, "hostile")]).regions
        return fn

    def grid_cell(value):
        def fn(m):
            m.costs[3] = value
        return fn

    for label, fn in (("a region of cost 1e7", with_region(1e7)), ("a region of cost 1e-44", with_region(1e-44)),
                      ("a region of cost NaN", with_region(nan)), ("a region of cost 0", with_region(0.0)),
                      ("a grid cell of cost 1e7", grid_cell(1e7)), ("a grid cell of cost 1e-44", grid_cell(1e-44)),
                      ("a grid cell of cost NaN", grid_cell(nan)),
                      ("default_cost 1e7", setattrs("default_cost", 1e7)),
                      ("a self-intersecting region", with_region(2.0, ((3, 7), (5, 9), (5, 7), (3, 9)))),
                      ("a region of 2 points", with_region(2.0, ((3, 7), (5, 9)))),
                      ("a cost grid declaring 30000 x 30000 cells",
                       lambda m: (setattrs("info.width", 30000)(m), setattrs("info.height", 30000)(m))),
                      ("cost grid origin NaN", setattrs("info.origin.position.x", nan))):
        cases.append((f"terrain: {label}", [S(f"terrain: {label}", "terrain", edited("terrain", fn), "refuse")]))
    rng = np.random.default_rng(22)
    corners = rng.uniform((0.5, 0.5), (HOSTILE_SIZE[0] - 0.5, HOSTILE_SIZE[1] - 0.5), (HOSTILE_TRIANGLES, 2))
    triangles = [([(x, y), (x + 0.15, y), (x, y + 0.15)], 1.5, "") for x, y in corners]
    many = copy.deepcopy(base["terrain"])
    many.regions = terrain_to_msg(triangles).regions
    cases.append((f"terrain: {HOSTILE_TRIANGLES} triangles",
                  [S(f"terrain: {HOSTILE_TRIANGLES} triangles", "terrain", many, "bounded"),
                   S("goal_pose: good, over the triangles", "goal_pose", _pose(*HOSTILE_GOAL), "bounded",
                     HOSTILE_GOAL)]))

    # Masks: a small fine mask in a corner of the coarse terrain grid (the mud must stay); a tiny
    # mask of 1e-5 m cells with one impassable cell on a 10 x 4 m map; bad geometry.
    corner = _grid_msg(np.full((20, 20), 50, dtype=np.int8), 0.05, (15.0, 9.0))   # speed limit 50 %: cost 2
    cases.append(("terrain_mask: 1 x 1 m at 0.05 m in a corner of the 0.5 m terrain grid",
                  [S("terrain_mask: corner 1 x 1 m at 0.05 m", "terrain_mask", corner, "accepted"),
                   S("goal_pose: beyond the mud (its cost kept?)", "goal_pose", _pose(*HOSTILE_GOAL), "success",
                     HOSTILE_GOAL, mud=True)]))
    tiny = np.zeros((10, 10), dtype=np.int8)
    tiny[4, 4] = 100
    cases.append(("terrain_mask: 10 x 10 cells of 1e-5 m, one impassable, on a 10 x 4 m map",
                  [S("map: 10 x 4 m", "map", _grid_msg(np.zeros((80, 200), dtype=np.int8), 0.05), "accepted"),
                   S("goal_pose: (8.5, 2) on the 10 x 4 m map", "goal_pose", _pose(8.5, 2.0), "success", (8.5, 2.0)),
                   S("terrain_mask: 10 x 10 cells of 1e-5 m", "terrain_mask", _grid_msg(tiny, 1e-5, (5.0, 2.0)),
                     "bounded")]))
    for label, fn in (("origin NaN", setattrs("info.origin.position.x", nan)), ("data one value short", short_data),
                      ("a cell of value 101", cell_101)):
        cases.append((f"terrain_mask: {label}",
                      [S(f"terrain_mask: {label}", "terrain_mask", edited(corner, fn), "refuse")]))

    # Poses: NaN, 1e308, non-unit quaternions, another frame; goals inside the wall and outside the map.
    wall = ((HOSTILE_WALL[0] + HOSTILE_WALL[2]) / 2, (HOSTILE_WALL[1] + HOSTILE_WALL[3]) / 2)
    for label, msg, expect in (("x NaN", _pose(nan, 5.0), "refuse"), ("y inf", _pose(5.0, inf), "refuse"),
                               ("x 1e308", _pose(1e308, 5.0), "failure"),
                               ("x -1e308, y 1e308", _pose(-1e308, 1e308), "failure"),
                               ("quaternion of norm 2", _pose(5.0, 5.0, q=(0.0, 0.0, 0.0, 2.0)), "refuse"),
                               ("quaternion 0", _pose(5.0, 5.0, q=(0.0, 0.0, 0.0, 0.0)), "refuse"),
                               ("quaternion NaN", _pose(5.0, 5.0, q=(nan, 0.0, 0.0, 1.0)), "refuse"),
                               ("frame odom", _pose(5.0, 5.0, frame="odom"), "refuse"),
                               ("inside the wall", _pose(*wall), "failure"),
                               ("outside the map (100, 100)", _pose(100.0, 100.0), "failure"),
                               ("outside the map (-3, 5)", _pose(-3.0, 5.0), "failure")):
        target = (msg.pose.position.x, msg.pose.position.y)
        cases.append((f"goal_pose: {label}", [S(f"goal_pose: {label}", "goal_pose", msg, expect, target)]))
    for label, msg, expect in (("x NaN", _pose(nan, 2.0), "refuse"), ("x 1e308", _pose(1e308, 2.0), "failure"),
                               ("quaternion of norm 0.5", _pose(1.5, 2.0, q=(0.0, 0.0, 0.0, 0.5)), "refuse"),
                               ("inside the wall", _pose(*wall), "failure"),
                               ("outside the map (-5, -5)", _pose(-5.0, -5.0), "failure")):
        cases.append((f"start_pose: {label}", [S(f"start_pose: {label}", "start_pose", msg, expect)]))
    cases.append(("initialpose: y NaN", [S("initialpose: y NaN", "initialpose",
                                           _pose(1.5, nan, cls=PoseWithCovarianceStamped), "refuse")]))

    # Action goals of the same kinds.
    for label, msg, expect, target in (
            ("good", _action_goal(HOSTILE_GOAL), "success", HOSTILE_GOAL),
            ("goal x NaN", _action_goal((nan, 5.0)), "refuse", None),
            ("goal inside the wall", _action_goal(wall), "failure", wall),
            ("goal outside the map (40, 5)", _action_goal((40.0, 5.0)), "failure", (40.0, 5.0)),
            ("start x 1e308", _action_goal(HOSTILE_GOAL, (1e308, 2.0, 0.0)), "failure", HOSTILE_GOAL),
            ("goal quaternion of norm 3", _action_goal(HOSTILE_GOAL, goal_q=(0.0, 0.0, 0.0, 3.0)), "refuse", None)):
        cases.append((f"compute_path_to_pose: {label}",
                      [S(f"compute_path_to_pose: {label}", "action", msg, expect, target)]))

    # Parameters the node must refuse (the service says so; no status).
    for name, value in (("heuristic", "bogus"), ("max_resolution", 1000), ("occupied_threshold", 0),
                        ("inflation_radius", -1.0), ("max_planning_time", -1.0), ("motion_model", "")):
        cases.append((f"param: {name} = {value!r}", [S(f"param: {name} = {value!r}", "param", (name, value),
                                                      "refuse")]))

    # Large inflations on a 30 x 30 m map at 0.05 m (a refusal or a bounded outcome), then goals that
    # fail (inside a wall, outside the map) with it and after it is set back.
    big = _blocks((30.0, 30.0), 0.05, [(20.0, 10.0, 21.0, 20.0)])
    for radius in (4.0, 8.0):
        cases.append((f"inflation_radius {radius} on a 30 x 30 m map at 0.05 m", [
            S("map: 30 x 30 m at 0.05 m", "map", _grid_msg(big, 0.05), "accepted"),
            S(f"param: inflation_radius = {radius}", "param", ("inflation_radius", radius), "bounded"),
            S("goal_pose: (25, 25) on the 30 x 30 m map", "goal_pose", _pose(25.0, 25.0), "bounded", (25.0, 25.0)),
            S("goal_pose: inside the 30 x 30 m map's wall", "goal_pose", _pose(20.5, 15.0), "failure", (20.5, 15.0)),
            S("goal_pose: outside the 30 x 30 m map", "goal_pose", _pose(35.0, 5.0), "failure", (35.0, 5.0)),
            S("param: inflation_radius = 0.0", "param", ("inflation_radius", 0.0), "accepted"),
            S("goal_pose: inside the wall again", "goal_pose", _pose(20.5, 15.0), "failure", (20.5, 15.0)),
            S("goal_pose: outside again", "goal_pose", _pose(35.0, 5.0), "failure", (35.0, 5.0))]))
    return cases


# Values a mutation writes: each is either refused by a check or an extreme the node must survive.
_MUT_FLOATS = (math.nan, math.inf, -math.inf, 0.0, -1.0, 1e-44, 1e-6, 1e6, 1e7, 1e20, 3.0e38, 1e308)
_MUT_SCALES = (1e-3, 0.1, 0.5, 2.0, 10.0, 1e3)
_MUT_CELLS = (-128, -2, -1, 0, 50, 99, 100, 101, 127)
_MUT_SIZES = (0, 1, 2, 30000, 2 ** 32 - 1)


def _set_float(obj, field: str, value: float) -> bool:
    """Set a float field; a value the field's type refuses (a float32 beyond its range) is skipped."""
    try:
        setattr(obj, field, float(value))
        return True
    except (AssertionError, ValueError, TypeError, OverflowError):
        return False


def _mutate_info(info, rng, what: str) -> str:
    op = rng.choice(["origin", "resolution", "size", "orientation"])
    if op == "origin":
        axis = str(rng.choice(["x", "y"]))
        p = info.origin.position
        if rng.random() < 0.5:
            value = getattr(p, axis) * float(rng.choice(_MUT_SCALES)) + float(rng.uniform(-20, 20))
        else:
            value = float(rng.choice(_MUT_FLOATS)) * float(rng.choice([1, -1]))
        setattr(p, axis, value)
        return f"{what}.origin.{axis}={value:.3g}"
    if op == "resolution":
        value = info.resolution * float(rng.choice(_MUT_SCALES)) if rng.random() < 0.7 else \
            float(rng.choice(_MUT_FLOATS))
        return f"{what}.resolution={value:.3g}" if _set_float(info, "resolution", value) else ""
    if op == "size":
        field = str(rng.choice(["width", "height"]))
        value = int(rng.choice([getattr(info, field) + int(rng.choice([-1, 1])), getattr(info, field) * 2,
                                int(rng.choice(_MUT_SIZES))]))
        value = min(max(value, 0), 2 ** 32 - 1)
        setattr(info, field, value)
        return f"{what}.{field}={value}"
    q = rng.normal(size=4) * float(rng.choice([1.0, 1.0, 0.5, 3.0, 0.0]))
    if rng.random() < 0.4:   # unit, rotated about z only
        yaw = float(rng.uniform(-np.pi, np.pi))
        q = np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])
    o = info.origin.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in q)
    return f"{what}.orientation=({', '.join(f'{v:.2g}' for v in q)})"


def _mutate_array(values, rng, palette, what: str, typecode: str) -> tuple[object, str]:
    """Flip some values or truncate / extend the array; returns (new array, what was done)."""
    n = len(values)
    op = rng.choice(["flip", "flip", "truncate", "extend"]) if n else "extend"
    if op == "flip":
        k = int(rng.integers(1, min(n, 50) + 1))
        idx = rng.choice(n, size=k, replace=False)
        value = rng.choice(palette)
        out = array.array(typecode, values)
        for i in idx:
            out[int(i)] = value if typecode == "f" else int(value)
        return out, f"{k} {what} values={value:.3g}"
    if op == "truncate":
        keep = int(rng.integers(0, n))
        return array.array(typecode, values[:keep]), f"{what} truncated to {keep}/{n}"
    extra = int(rng.integers(1, 100))
    return array.array(typecode, list(values) + [values[0] if n else 0] * extra), f"{what} +{extra} values"


def _mutate_pose(pose, rng, what: str) -> str:
    op = rng.choice(["position", "position", "orientation"])
    if op == "position":
        axis = str(rng.choice(["x", "y"]))
        value = float(rng.choice(_MUT_FLOATS)) * float(rng.choice([1, -1])) if rng.random() < 0.6 else \
            float(rng.uniform(-5.0, 25.0))
        setattr(pose.position, axis, value)
        return f"{what}.{axis}={value:.3g}"
    q = rng.normal(size=4) * float(rng.choice([1.0, 0.5, 2.0, 0.0, 1e-3]))
    if rng.random() < 0.2:
        q[int(rng.integers(0, 4))] = float(rng.choice([math.nan, math.inf]))
    o = pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in q)
    return f"{what}.orientation=({', '.join(f'{v:.2g}' for v in q)})"


def mutate(step: HostileStep, rng: np.random.Generator) -> HostileStep:
    """A copy of ``step`` with 1 to 3 random edits (flipped values, scaled origins and resolutions,
    truncated or extended arrays, extreme poses and quaternions, another frame); expect ``any``."""
    import copy

    msg = copy.deepcopy(step.msg)
    done = []
    for _ in range(int(rng.integers(1, 4))):
        r = rng.random()
        if step.kind in ("map", "terrain_mask"):
            if r < 0.5:
                done.append(_mutate_info(msg.info, rng, "info"))
            else:
                msg.data, text = _mutate_array(msg.data, rng, _MUT_CELLS, "cell", "b")
                done.append(text)
        elif step.kind == "terrain":
            if r < 0.3:
                done.append(_mutate_info(msg.info, rng, "info"))
            elif r < 0.55:
                msg.costs, text = _mutate_array(msg.costs, rng, _MUT_FLOATS, "cost", "f")
                done.append(text)
            elif r < 0.7:
                value = float(rng.choice(_MUT_FLOATS))
                if _set_float(msg, "default_cost", value):
                    done.append(f"default_cost={value:.3g}")
            elif msg.regions:
                region = msg.regions[int(rng.integers(0, len(msg.regions)))]
                if rng.random() < 0.5:
                    value = float(rng.choice(_MUT_FLOATS))
                    if _set_float(region, "cost", value):
                        done.append(f"region cost={value:.3g}")
                else:
                    scale = float(rng.choice(_MUT_SCALES + (1e20, math.nan)))
                    for p in region.polygon.points:
                        _set_float(p, "x", p.x * scale)
                    done.append(f"region x*{scale:.3g}")
            else:
                from terrain_planner.ros.conversions import terrain_to_msg

                x, y = rng.uniform(0, 14, 2)
                cost = float(rng.choice(_MUT_FLOATS + (2.0, 5.0)))
                try:
                    msg.regions = terrain_to_msg([([(x, y), (x + 2, y), (x + 2, y + 2)], cost, "m")]).regions
                    done.append(f"a region of cost {cost:.3g}")
                except (AssertionError, ValueError, OverflowError):
                    pass
        elif step.kind in ("start_pose", "goal_pose", "initialpose"):
            pose = msg.pose.pose if step.kind == "initialpose" else msg.pose
            if r < 0.85:
                done.append(_mutate_pose(pose, rng, "pose"))
            else:
                msg.header.frame_id = str(rng.choice(["odom", "", "map ", "MAP", "base_link"]))
                done.append(f"frame {msg.header.frame_id!r}")
        elif step.kind == "action":
            if r < 0.45:
                done.append(_mutate_pose(msg.goal.pose, rng, "goal"))
            elif r < 0.9:
                done.append(_mutate_pose(msg.start.pose, rng, "start"))
            else:
                msg.goal.header.frame_id = str(rng.choice(["odom", "", "base_link"]))
                done.append(f"goal frame {msg.goal.header.frame_id!r}")
    target = step.target
    if step.kind == "goal_pose":
        target = (msg.pose.position.x, msg.pose.position.y)
    elif step.kind == "action":
        target = (msg.goal.pose.position.x, msg.goal.pose.position.y)
    label = f"{step.label} | " + ", ".join(d for d in done if d)
    return HostileStep(label, step.kind, msg, "any", target)


def hostile_probes(occ: np.ndarray, rng: np.random.Generator, margin: float = 1.0):
    """Endless good goals (x, y) [m] on the baseline map, each ``margin`` from walls and edges."""
    r = int(np.ceil(margin / HOSTILE_RES))
    while True:
        x = float(rng.uniform(margin + 0.5, HOSTILE_SIZE[0] - margin - 0.5))
        y = float(rng.uniform(margin + 0.5, HOSTILE_SIZE[1] - margin - 0.5))
        c, w = int(x / HOSTILE_RES), int(y / HOSTILE_RES)
        if not occ[max(0, w - r):w + r + 1, max(0, c - r):c + r + 1].any():
            yield (x, y)


def _cpu_s(pid: int) -> float:
    """User + system CPU time of a process [s], from /proc/<pid>/stat."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _is_refusal(status) -> bool:
    """A status that refuses an input rather than reports a plan: the node's '<topic> rejected'
    prefix (its _reject), or NO_MAP."""
    from terrain_planner_msgs.msg import PlannerStatus

    return status.code == PlannerStatus.NO_MAP or re.match(r"^\S+ (goal )?rejected\b", status.message) is not None


def _message_problems(text: str) -> list[str]:
    """What is wrong with a status message: too long, a number of too many digits, an empty reason."""
    problems = []
    if len(text) >= STATUS_MESSAGE_LIMIT:
        problems.append(f"{len(text)} characters")
    # Significant digits: a float's repr has at most 17 (plus leading zeros down to 1e-4); 1e308 printed
    # in full has 309.
    longest = max((sum(c.isdigit() for c in m.replace(".", "").lstrip("0")) for m in _NUMBER.findall(text)),
                  default=0)
    if longest > STATUS_DIGITS_LIMIT:
        problems.append(f"a number of {longest} digits")
    if not text.strip() or text.rstrip().endswith(":"):
        problems.append("no reason")
    return problems


def run_hostile(seconds: float, count: int, seed: int, log, log_dir: Path, node_allocator: str = "malloc") -> dict:
    """Part 4: issue 22's hostile inputs and seeded random mutations of them, replayed one at a time
    against one planner_node process, interleaved with good goals."""
    from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg, Path as PathMsg
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
    from rcl_interfaces.srv import GetParameters, SetParameters
    from rclpy.action import ActionClient
    from rclpy.parameter import Parameter, parameter_value_to_python
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from terrain_planner_msgs.action import ComputePathToPose
    from terrain_planner_msgs.msg import PlannerStatus, TerrainLayer

    started = time.monotonic()
    base = hostile_baseline()
    occ, geometry = base["occ"], base["geometry"]
    names = {getattr(PlannerStatus, n): n for n in dir(PlannerStatus)
             if n.isupper() and isinstance(getattr(PlannerStatus, n), int)}
    ns = f"/soak_hostile_{os.getpid()}"
    node_log = log_dir / "planner_node_hostile.log"
    proc = _launch_node(ns, node_log, node_allocator, (f"max_planning_time:={HOSTILE_BUDGET}",))
    ctx, executor, node = _client_node(ns, "soak_hostile_client")
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pubs = {"map": node.create_publisher(OccupancyGridMsg, "map", latched),
            "terrain": node.create_publisher(TerrainLayer, "terrain", latched),
            "terrain_mask": node.create_publisher(OccupancyGridMsg, "terrain_mask", latched),
            "start_pose": node.create_publisher(PoseStamped, "start_pose", 10),
            "initialpose": node.create_publisher(PoseWithCovarianceStamped, "initialpose", 10),
            "goal_pose": node.create_publisher(PoseStamped, "goal_pose", 10)}
    statuses: list = []
    plans: list = []
    node.create_subscription(PlannerStatus, "planner_status", statuses.append, 1000)
    node.create_subscription(PathMsg, "plan", plans.append,
                             QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    get_params = node.create_client(GetParameters, f"{ns}/terrain_planner/get_parameters")
    set_params = node.create_client(SetParameters, f"{ns}/terrain_planner/set_parameters")
    action = ActionClient(node, ComputePathToPose, OUR_ACTION)
    rss_peak = {"kb": 0, "step": ""}
    guard = {"limit_kb": None, "killed": None}
    current = {"label": "setup"}

    def sample_rss() -> None:
        if proc.poll() is not None:
            return
        try:
            kb = rss_kb(proc.pid)
        except (OSError, RuntimeError):
            return
        if kb > rss_peak["kb"]:
            rss_peak.update(kb=kb, step=current["label"])
        if guard["limit_kb"] is not None and kb > guard["limit_kb"] and guard["killed"] is None:
            guard["killed"] = f"{kb / 1024:.0f} MB at step {current['label']!r}"
            proc.kill()

    def spin_until(pred, timeout):
        deadline = time.monotonic() + timeout
        while not pred() and time.monotonic() < deadline and proc.poll() is None:
            executor.spin_once(timeout_sec=0.01)
            sample_rss()
        return pred()

    def log_text() -> str:
        return node_log.read_text() if node_log.exists() else ""

    checks: dict[str, bool] = {}
    failures: dict[str, list[str]] = {}
    failure_counts: dict[str, int] = {}
    NAMES = {   # check key -> the name it is reported under
        "count": "every request gets exactly one planner_status (every action goal one result)",
        "refuse": "refused inputs get one INVALID_INPUT (TF_ERROR for a frame) refusal each (parameters: refused "
                  "by the service)",
        "expect": "goals inside walls / outside the map fail, good goals after hostile ones plan SUCCESS "
                  "(a refused input keeps the previous one)",
        "plan": "every failed request publishes an empty plan, every SUCCESS its path to the goal",
        "stale": "no stale path: after every step the latched plan is the last planned request's",
        "message": f"status messages: < {STATUS_MESSAGE_LIMIT} characters, no number over {STATUS_DIGITS_LIMIT} "
                   "digits, a reason",
        "unexpected": "no status reports an unexpected exception",
        "time": f"every step answered within the budget + {HOSTILE_MARGIN:.0f} s of node CPU, from sending it to "
                f"its status (budget {HOSTILE_BUDGET} s)",
        "params": f"the node answers get_parameters within {RESPONSE_LIMIT:.0f} s during every step",
        "mud": f"a small fine mask in a corner keeps the coarse terrain grid (path cost >= {MUD_KEPT:.0%} of "
               "the cost without the mask)",
        "canceled": "no request is CANCELED (one at a time)",
    }

    def fail(key: str, detail: str) -> None:
        failure_counts[key] = failure_counts.get(key, 0) + 1
        if len(failures.setdefault(key, [])) < 12:
            failures[key].append(detail[:400])

    out: dict = {"map": f"{geometry.width} x {geometry.height} cells of {HOSTILE_RES} m "
                        f"({HOSTILE_SIZE[0]:.0f} x {HOSTILE_SIZE[1]:.0f} m)", "budget_s": HOSTILE_BUDGET,
                 "seed": seed, "mutations_asked": count, "mutation_seconds": seconds, "node_log": str(node_log),
                 "node_allocator": node_allocator}
    state = {"goal": None, "last_outcome": None}   # the stored topic goal (x, y); the last planned request
    records: list[dict] = []
    worst = {"cpu": (0.0, ""), "wall": (0.0, ""), "planning_time": (0.0, ""), "param": (0.0, "")}
    codes: dict[str, int] = {}
    ref_cost = [math.nan]
    param_baseline: dict = {}

    def answers_expected(step: HostileStep) -> int | None:
        if step.kind in ("goal_pose", "action"):
            return 1
        if step.kind == "param":
            return 0
        return 1 if state["goal"] is not None else None   # an accepted update replans the stored goal

    def run_step(step: HostileStep) -> dict:
        current["label"] = step.label
        n_status, n_plans = len(statuses), len(plans)
        rec = {"label": step.label, "kind": step.kind, "expect": step.expect}
        probe_sent, probe_answered = time.monotonic(), []
        probe = get_params.call_async(GetParameters.Request(names=["inflation_radius"]))
        probe.add_done_callback(lambda f: probe_answered.append(time.monotonic()))
        result_future, handle_future = [None], None
        expected = answers_expected(step)
        cpu0, t0 = _cpu_s(proc.pid), time.monotonic()
        if step.kind == "param":
            name, value = step.msg
            future = set_params.call_async(SetParameters.Request(
                parameters=[Parameter(name, value=value).to_parameter_msg()]))
            spin_until(future.done, HOSTILE_STEP_TIMEOUT)
            res = future.result().results[0] if future.done() else None
            rec["param_ok"] = None if res is None else bool(res.successful)
            rec["param_reason"] = "" if res is None else res.reason[:200]
            done = future.done
        elif step.kind == "action":
            handle_future = action.send_goal_async(step.msg)

            def done():
                if not handle_future.done():
                    return False
                handle = handle_future.result()
                if not handle.accepted:
                    return len(statuses) - n_status >= 1
                if result_future[0] is None:
                    result_future[0] = handle.get_result_async()
                return result_future[0].done() and len(statuses) - n_status >= 1
        else:
            pubs[step.kind].publish(step.msg)

            def done():
                return len(statuses) - n_status >= (expected or 1)
        # Without a stored goal an accepted update is not replanned (no status): wait for a refusal only.
        answered = spin_until(done, HOSTILE_STEP_TIMEOUT if expected is not None else 1.0)
        rec["wall_s"] = time.monotonic() - t0
        rec["cpu_s"] = _cpu_s(proc.pid) - cpu0 if proc.poll() is None else math.nan
        rec["answered"] = answered or expected is None
        spin_until(lambda: False, HOSTILE_QUIET)
        spin_until(probe.done, RESPONSE_LIMIT - (time.monotonic() - probe_sent))
        rec["param_latency_s"] = probe_answered[0] - probe_sent if probe_answered else math.inf
        rec["statuses"] = statuses[n_status:]
        rec["plans"] = plans[n_plans:]
        rec["expected"] = expected
        if step.kind == "action" and result_future[0] is not None and result_future[0].done():
            rec["result"] = result_future[0].result()
        elif step.kind == "action" and handle_future is not None and handle_future.done():
            rec["accepted"] = handle_future.result().accepted
        judge(step, rec)
        records.append({k: v for k, v in rec.items() if k not in ("statuses", "plans", "result")}
                       | {"codes": [names.get(s.code, s.code) for s in rec["statuses"]],
                          "messages": [s.message[:160] for s in rec["statuses"]]})
        return rec

    def near(plan, target) -> bool:
        if not plan.poses or target is None:
            return False
        end = plan.poses[-1].pose.position
        return max(abs(end.x - target[0]), abs(end.y - target[1])) <= GOAL_REACHED

    def judge(step: HostileStep, rec: dict) -> None:
        got = rec["statuses"]
        label = step.label
        for s in got:
            codes[names.get(s.code, str(s.code))] = codes.get(names.get(s.code, str(s.code)), 0) + 1
            problems = _message_problems(s.message)
            if problems:
                fail("message", f"{label}: {', '.join(problems)}: {s.message[:200]!r}")
            if "unexpected" in s.message.lower():
                fail("unexpected", f"{label}: {names.get(s.code)} {s.message[:200]!r}")
            if s.code == PlannerStatus.CANCELED:
                fail("canceled", f"{label}: {s.message[:200]!r}")
            worst["planning_time"] = max(worst["planning_time"], (s.planning_time, label))
        # One answer per request.
        expected = rec["expected"]
        if expected is not None and len(got) != expected:
            fail("count", f"{label}: {len(got)} planner_status, expected {expected}"
                          + ("" if rec["answered"] else f" (none within {HOSTILE_STEP_TIMEOUT:.0f} s)"))
        elif expected is None and len(got) > 1:
            fail("count", f"{label}: {len(got)} planner_status, expected at most 1")
        if step.kind == "action":
            result = rec.get("result")
            if result is None:
                fail("count", f"{label}: no action result" + ("" if rec.get("accepted", True) else " (goal rejected)"))
            elif not any(s.header.stamp == result.result.status.header.stamp for s in got):
                fail("count", f"{label}: the result's status is not among the planner_status received")
        # Time and get_parameters.
        if rec["cpu_s"] > HOSTILE_BUDGET + HOSTILE_MARGIN or not rec["answered"]:
            fail("time", f"{label}: {rec['cpu_s']:.2f} s of node CPU, {rec['wall_s']:.2f} s wall, status "
                         f"planning_time {max((s.planning_time for s in got), default=math.nan):.2f} s"
                         + ("" if rec["answered"] else " (not answered)"))
        worst["cpu"] = max(worst["cpu"], (rec["cpu_s"], label))
        worst["wall"] = max(worst["wall"], (rec["wall_s"], label))
        worst["param"] = max(worst["param"], (rec["param_latency_s"], label))
        if rec["param_latency_s"] > RESPONSE_LIMIT:
            fail("params", f"{label}: get_parameters answered after {rec['param_latency_s']:.2f} s")
        # Classify: refusals, planned requests (each with its plan on the same stamp).
        refusals = [s for s in got if _is_refusal(s)]
        planned = [s for s in got if not _is_refusal(s) and s.code != PlannerStatus.CANCELED]
        target = step.target if step.kind in ("goal_pose", "action") else state["goal"]
        for s in planned:
            plan = next((p for p in reversed(plans) if p.header.stamp == s.header.stamp), None)
            name = names.get(s.code, str(s.code))
            if plan is None:
                fail("plan", f"{label}: {name} but no plan with its stamp ({s.message[:120]!r})")
            elif s.code == PlannerStatus.SUCCESS and not near(plan, target):
                end = plan.poses[-1].pose.position if plan.poses else None
                fail("plan", f"{label}: SUCCESS but its plan ({len(plan.poses)} poses) does not end at {target}"
                             + (f" (ends at ({end.x:.2f}, {end.y:.2f}))" if end else ""))
            elif s.code != PlannerStatus.SUCCESS and plan.poses:
                fail("plan", f"{label}: {name} but its plan has {len(plan.poses)} poses")
            state["last_outcome"] = (s, target, label)
        if step.kind == "goal_pose" and not refusals:
            state["goal"] = step.target
        if step.kind == "action" and planned:
            state["goal"] = None   # an action goal replaces the stored topic goal
        # No stale path.
        last_plan = plans[-1] if plans else None
        if state["last_outcome"] is not None:
            s, _, where = state["last_outcome"]
            if last_plan is None or last_plan.header.stamp != s.header.stamp:
                fail("stale", f"after {label}: the latched plan ({len(last_plan.poses) if last_plan else 0} poses) "
                              f"is not the one of the last planned request ({where}: {names.get(s.code)})")
        if step.kind in ("goal_pose", "action") and not got and not rec["plans"] and last_plan is not None \
                and last_plan.poses:
            fail("stale", f"after {label}: no status and no new plan; the latched plan still holds "
                          f"{len(last_plan.poses)} poses of an earlier request")
        # What the step expects.
        one = got[0] if len(got) == 1 else None
        if step.kind == "param":
            ok = rec.get("param_ok")
            if step.expect == "refuse" and ok is not False:
                fail("refuse", f"{label}: the parameter was accepted")
            elif step.expect == "accepted" and ok is not True:
                fail("expect", f"{label}: the parameter was refused: {rec.get('param_reason', '')!r}")
        elif step.expect == "refuse":
            # A pose in a frame without a transform is refused as TF_ERROR (Nav2's code for it).
            if one is None or one.code not in (PlannerStatus.INVALID_INPUT, PlannerStatus.TF_ERROR) \
                    or not _is_refusal(one):
                fail("refuse", f"{label}: " + (f"{names.get(one.code)} {one.message[:200]!r}" if one
                                               else f"{len(got)} statuses"))
        elif step.expect == "failure":
            if one is not None and one.code in (PlannerStatus.SUCCESS, PlannerStatus.CANCELED):
                fail("expect", f"{label}: {names.get(one.code)}, expected a failure")
        elif step.expect == "accepted":
            if one is not None and _is_refusal(one):
                fail("expect", f"{label}: refused: {one.message[:200]!r}")
        elif step.expect == "success":
            if one is not None and one.code != PlannerStatus.SUCCESS:
                fail("expect", f"{label}: {names.get(one.code)} {one.message[:200]!r}")
            if step.mud and one is not None and one.code == PlannerStatus.SUCCESS:
                rec["path_cost"] = one.path_cost
                if not one.path_cost >= MUD_KEPT * ref_cost[0]:
                    fail("mud", f"{label}: path cost {one.path_cost:.3f} against {ref_cost[0]:.3f} without the "
                                "mask (the mud is gone)")

    def restore(touched: set) -> None:
        """Send the baseline of every input a step may have changed (parameters first)."""
        for name in sorted(t[1] for t in touched if isinstance(t, tuple)):
            run_step(HostileStep(f"restore {name}", "param", (name, param_baseline[name]), "accepted"))
        for layer in LAYERS:
            if layer in touched:
                kind = "start_pose" if layer == "start" else layer
                run_step(HostileStep(f"restore {layer}", kind, base[layer], "accepted"))

    probes = hostile_probes(occ, np.random.default_rng(seed + 1))
    counts = {"cases": 0, "mutations": 0, "steps": 0}

    def play(steps: list[HostileStep]) -> None:
        touched: set = set()
        for step in steps:
            rec = run_step(step)
            counts["steps"] += 1
            if step.kind == "param":
                if rec.get("param_ok"):
                    touched.add(("param", step.msg[0]))
                continue
            layer = "start" if step.kind in ("start_pose", "initialpose") else step.kind
            if layer in LAYERS and not (rec["statuses"] and all(_is_refusal(s) for s in rec["statuses"])):
                touched.add(layer)
            if proc.poll() is not None:
                return
        restore(touched)
        g = next(probes)
        run_step(HostileStep(f"good goal ({g[0]:.2f}, {g[1]:.2f})", "goal_pose", _pose(g[0], g[1]), "success", g))

    try:
        if not spin_until(lambda: get_params.service_is_ready() and set_params.service_is_ready()
                          and action.server_is_ready() and pubs["goal_pose"].get_subscription_count() > 0
                          and pubs["terrain_mask"].get_subscription_count() > 0, NODE_STARTUP_S):
            raise RuntimeError(f"planner_node did not come up within {NODE_STARTUP_S:.0f} s")
        cases = hostile_cases(base)
        # The values the parameter steps change, to set them back.
        asked = sorted({s.msg[0] for _, steps in cases for s in steps if s.kind == "param"})
        future = get_params.call_async(GetParameters.Request(names=asked))
        if not spin_until(future.done, 10.0):
            raise RuntimeError("get_parameters did not answer within 10 s")
        param_baseline.update({n: parameter_value_to_python(v) for n, v in zip(asked, future.result().values)})
        for name in ("map", "terrain", "terrain_mask"):
            pubs[name].publish(base[name])
        pubs["start_pose"].publish(base["start"])
        if not spin_until(lambda: all(k in log_text() for k in ("map: ", "terrain: ", "terrain_mask: ",
                                                                 "start_pose: start")), 30.0):
            raise RuntimeError(f"the baseline inputs were not all taken within 30 s:\n{log_text()[-1500:]}")
        # Warm-up: the goal beyond the mud, round it; its cost is the reference of the mask case.
        warm = run_step(HostileStep("warm-up goal beyond the mud", "goal_pose", _pose(*HOSTILE_GOAL), "success",
                                    HOSTILE_GOAL))
        if len(warm["statuses"]) != 1 or warm["statuses"][0].code != PlannerStatus.SUCCESS:
            raise RuntimeError(f"warm-up plan failed: {[(s.code, s.message) for s in warm['statuses']]}")
        ref_cost[0] = warm["statuses"][0].path_cost
        out["warmup"] = {"path_cost": ref_cost[0], "path_length_m": warm["statuses"][0].path_length,
                         "planning_time_s": warm["statuses"][0].planning_time, "cpu_s": warm["cpu_s"]}
        # A path straight through the mud would cost 20 more than its length; round it, a little more.
        checks["the warm-up path goes round the mud (the terrain grid is in use)"] = \
            ref_cost[0] < warm["statuses"][0].path_length + 1.0
        out["rss_idle_kb"], out["rss_idle_samples_kb"] = node_idle_rss(proc.pid, spin_until)
        guard["limit_kb"] = out["rss_idle_kb"] + HOSTILE_RSS_GUARD
        rss_peak.update(kb=0, step="")
        log(f"  hostile: {len(cases)} cases, then up to {count} mutations (seed {seed}) or {seconds:.0f} s")
        for name, steps in cases:
            play(steps)
            counts["cases"] += 1
            if proc.poll() is not None:
                raise RuntimeError(f"planner_node exited ({proc.returncode}) during {name!r}")
        out["cases_seconds"] = time.monotonic() - started
        log(f"  hostile: {counts['cases']} cases in {out['cases_seconds']:.0f} s, "
            f"{sum(failure_counts.values())} failures so far; RSS peak {rss_peak['kb'] / 1024:.0f} MB")
        # Random mutations of the cases' messages and the baseline's (seeded: the same every run).
        rng = np.random.default_rng(seed)
        pool = [s for _, steps in cases for s in steps if s.kind != "param" and "triangles" not in s.label
                and "30 x 30" not in s.label]
        pool += [HostileStep("baseline map", "map", base["map"]), HostileStep("baseline terrain", "terrain",
                                                                                 base["terrain"]),
                 HostileStep("baseline terrain_mask", "terrain_mask", base["terrain_mask"]),
                 HostileStep("good start", "start_pose", base["start"]),
                 HostileStep("good goal", "goal_pose", _pose(*HOSTILE_GOAL), target=HOSTILE_GOAL),
                 HostileStep("good action goal", "action", _action_goal(HOSTILE_GOAL), target=HOSTILE_GOAL)]
        t_mut = time.monotonic()
        while counts["mutations"] < count and time.monotonic() - t_mut < seconds:
            # Half from the good messages (one or more defects in an otherwise good input), half from
            # the cases' hostile ones.
            origin = pool[-6:] if rng.random() < 0.5 else pool[:-6]
            step = mutate(origin[int(rng.integers(0, len(origin)))], rng)
            counts["mutations"] += 1
            play([HostileStep(f"mutation {counts['mutations']}: {step.label}", step.kind, step.msg, "any",
                              step.target)])
            if proc.poll() is not None:
                raise RuntimeError(f"planner_node exited ({proc.returncode}) during mutation {counts['mutations']}")
        out["mutations_seconds"] = time.monotonic() - t_mut
        # At the end: everything back to the baseline, and the good goal plans as in the warm-up.
        restore({"map", "terrain", "terrain_mask", "start", ("param", "inflation_radius")})
        final = run_step(HostileStep("final goal beyond the mud", "goal_pose", _pose(*HOSTILE_GOAL), "success",
                                     HOSTILE_GOAL, mud=True))
        s = final["statuses"][-1] if final["statuses"] else None
        plan = next((p for p in reversed(plans) if s is not None and p.header.stamp == s.header.stamp), None)
        end_ok = validated = False
        if s is not None and s.code == PlannerStatus.SUCCESS and plan is not None and plan.poses:
            end_ok, validated, out["final_plan_violations"] = _check_plan(plan, HOSTILE_START, HOSTILE_GOAL, occ,
                                                                          geometry)
        out["final"] = {"code": names.get(s.code) if s else None, "message": s.message[:300] if s else None,
                        "path_cost": s.path_cost if s else None, "path_length_m": s.path_length if s else None}
        checks["at the end a good goal plans SUCCESS with a valid path to it"] = end_ok and validated
        checks["hostile part ran to the end"] = True
    except Exception as exc:
        checks["hostile part ran to the end"] = False
        out["error"] = "".join(traceback.format_exception(exc))[-1500:]
    finally:
        current["label"] = "shutdown"
        out["rss_peak_kb"], out["rss_peak_step"] = rss_peak["kb"], rss_peak["step"]
        out["guard_killed"] = guard["killed"]
        action.destroy()
        _close_client(ctx, executor, node)
        _stop_node(proc, node_log, out, checks)
    for key, name in NAMES.items():   # judged only if steps ran
        checks[name] = bool(records) and failure_counts.get(key, 0) == 0
    idle_kb = out.get("rss_idle_kb")
    checks[f"node RSS within its idle figure after the warm-up + {HOSTILE_RSS_LIMIT // 1024} MB"] = \
        idle_kb is not None and out["rss_peak_kb"] <= idle_kb + HOSTILE_RSS_LIMIT and guard["killed"] is None
    checks["the node survives every step (one process throughout)"] = guard["killed"] is None and \
        checks.get("hostile part ran to the end", False)
    out.update({"cases": counts["cases"], "mutations": counts["mutations"], "steps": len(records),
                "status_codes": codes, "failures": failures, "failure_counts": failure_counts,
                "check_keys": NAMES,
                "worst_cpu_s": list(worst["cpu"]), "worst_wall_s": list(worst["wall"]),
                "worst_planning_time_s": list(worst["planning_time"]), "worst_param_latency_s": list(worst["param"]),
                "part_seconds": time.monotonic() - started, "checks": checks, "steps_detail": records})
    return out


# --------------------------------------------------------------------------- main


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--plans", type=int, default=1000, help="plans in part 1 (default 1000)")
    parser.add_argument("--seed", type=int, default=2026, help="seed of the random worlds")
    parser.add_argument("--spam-seconds", type=float, default=10.0, help="length of the goal spam [s]")
    parser.add_argument("--rate", type=float, default=100.0, help="goals per second")
    parser.add_argument("--action-seconds", type=float, default=10.0, help="length of the action goal spam [s]")
    parser.add_argument("--action-rate", type=float, default=50.0, help="action goals per second")
    parser.add_argument("--hostile-count", type=int, default=50,
                        help="random mutations after the hostile cases (default 50)")
    parser.add_argument("--hostile-seconds", type=float, default=90.0,
                        help="at most this long for the mutations [s] (default 90)")
    parser.add_argument("--hostile-seed", type=int, default=22, help="seed of the mutations (default 22)")
    parser.add_argument("--only", choices=PARTS, help="run one part only")
    parser.add_argument("--out", type=Path, default=RESULTS / "latest.json", help="summary JSON")
    parser.add_argument("--allocator", choices=("malloc", "pymalloc"), default="malloc",
                        help="Python allocator of the plans part (default malloc, see the module docstring)")
    parser.add_argument("--node-allocator", choices=tuple(NODE_ALLOCATOR_ENV), default="malloc",
                        help="allocator settings of the spam part's planner_node (default malloc: "
                             "PYTHONMALLOC=malloc MALLOC_MMAP_THRESHOLD_=131072; see the module docstring)")
    # Set by the parent for the child that runs the plans part: no banner, no summary (the parent prints them).
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)

    def log(text):
        print(text, flush=True)

    summary = {"meta": {"python": sys.version.split()[0], "cpus": os.cpu_count(),
                        "ros_domain_id": os.environ.get("ROS_DOMAIN_ID"),
                        "commit": _commit()}}
    started = time.monotonic()
    if args.only in (None, "plans"):
        if not args.child:
            log(f"soak plans: {args.plans} random worlds, seed {args.seed}")
        want = "malloc" if args.allocator == "malloc" else ""
        if os.environ.get("PYTHONMALLOC", "") == want:
            summary["plans"] = run_plans(args.plans, args.seed, log)
            summary["plans"]["allocator"] = args.allocator
        else:  # a child process with the chosen allocator runs this part
            child_out = args.out.parent / "plans_child.json"
            child_out.unlink(missing_ok=True)
            env = {k: v for k, v in os.environ.items() if k != "PYTHONMALLOC"}
            if want:
                env["PYTHONMALLOC"] = want
            child = subprocess.run([sys.executable, __file__, "--child", "--only", "plans", "--plans", str(args.plans),
                                    "--seed", str(args.seed), "--allocator", args.allocator, "--out", str(child_out)],
                                   env=env, check=False)
            if child_out.exists():
                summary["plans"] = json.loads(child_out.read_text())["plans"]
            else:
                summary["plans"] = {"error": f"the plans child exited {child.returncode} without a summary",
                                    "checks": {"plans ran to the end": False}}
    if args.only in (None, "spam"):
        log(f"soak spam: {args.rate:.0f} goals/s for {args.spam_seconds:.0f} s at planner_node "
            f"(node allocator: {args.node_allocator})")
        summary["spam"] = run_spam(args.spam_seconds, args.rate, log, args.out.parent, args.node_allocator)
    if args.only in (None, "action"):
        log(f"soak action: {args.action_rate:.0f} goals/s for {args.action_seconds:.0f} s on planner_node's "
            f"compute_path_to_pose (node allocator: {args.node_allocator})")
        summary["action"] = run_action(args.action_seconds, args.action_rate, log, args.out.parent,
                                       args.node_allocator)
    if args.only in (None, "hostile"):
        log(f"soak hostile: issue 22's inputs and up to {args.hostile_count} seeded mutations "
            f"(seed {args.hostile_seed}, at most {args.hostile_seconds:.0f} s) against planner_node "
            f"(node allocator: {args.node_allocator})")
        summary["hostile"] = run_hostile(args.hostile_seconds, args.hostile_count, args.hostile_seed, log,
                                         args.out.parent, args.node_allocator)
    summary["seconds"] = time.monotonic() - started
    failed = [f"{part}: {name}" for part in PARTS if part in summary
              for name, ok in summary[part]["checks"].items() if not ok]
    summary["failed_checks"] = failed
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=1, default=float))
    if not args.child:
        print_summary(summary, args.out)
    return 1 if failed else 0


def _commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=5).stdout.strip()
    except Exception:
        return ""


def print_summary(summary: dict, out: Path) -> None:
    print("\n=== soak summary ===")
    if "plans" in summary and "error" in summary["plans"]:
        print(f"plans: ERROR {summary['plans']['error']}")
    elif "plans" in summary:
        p = summary["plans"]
        w = p["worst_overrun"]
        print(f"plans: {p['cases']} cases, {p['failures_count']} failures, outcomes {p['outcomes']}, "
              f"{p['seconds']:.0f} s")
        wc = p.get("worst_overrun_cpu", {})
        print(f"  worst overrun past the budget in CPU time (judged): {wc.get('overrun_s', math.nan) * 1000:.1f} ms "
              f"(case {wc.get('case')}, budget {wc.get('budget_s')} s, {wc.get('outcome')}); in wall-clock time: "
              f"{w['overrun_s'] * 1000:.1f} ms (case {w.get('case')}, budget {w.get('budget_s')} s, "
              f"{w.get('cpu_s', math.nan) * 1000:.0f} ms of CPU), {p.get('wall_overruns_over_limit')} plans over "
              f"{OVERRUN_LIMIT * 1000:.0f} ms wall")
        print(f"  RSS after plan 100: {p['rss_after_100_kb'] / 1024:.1f} MB, at the end: "
              f"{p['rss_end_kb'] / 1024:.1f} MB ({p['rss_growth_after_100']:+.1%}; before malloc_trim "
              f"{p['rss_untrimmed_growth_after_100']:+.1%}); at the start {p['rss_start_kb'] / 1024:.1f} MB; "
              f"from plan {p['rss_half_plan']} ({p['rss_half_kb'] / 1024:.1f} MB) to the end "
              f"{p['rss_growth_second_half']:+.1%} (judged)")
        for f in p["failures"][:10]:
            print(f"  FAIL case {f['case']}: {f['what']}: {f['detail'][:300]}")
    if "spam" in summary:
        s = summary["spam"]
        if "error" in s:
            print(f"spam: ERROR {s['error']}")
        if "statuses" in s:
            print(f"spam: {s['goals_sent']} goals at {s['rate_hz']:.0f}/s on {s['map']} "
                  f"(one plan {s['single_plan_s']:.2f} s); node received {s['goals_received_by_node']}, "
                  f"sent {s['statuses']} statuses {s['status_codes']}")
            last = s["last_status"] or {}
            print(f"  last goal: code {last.get('code')} after {s['final_plan_after_spam_s']:.2f} s past the spam "
                  f"(planning {last.get('planning_time_s', 0):.2f} s, {last.get('path_length_m', 0):.1f} m)")
            print(f"  get_parameters: {s['param_requests']} answers, max {s['param_latency_max_s'] * 1000:.0f} ms, "
                  f"mean {s['param_latency_mean_s'] * 1000:.0f} ms; status backlog max {s['backlog_max']}")
            print(f"  node RSS ({s['node_allocator']} allocator), idle medians of {IDLE_SAMPLES}: "
                  f"{s['rss_idle_before_kb'] / 1024:.1f} MB after the warm-up plan, "
                  f"{s['rss_idle_after_kb'] / 1024:.1f} MB after the spam ({s['rss_growth']:+.1%}, "
                  f"{s['rss_growth_per_goal_kb']:+.2f} kB a goal); during the spam: "
                  f"{s['rss_start_kb'] / 1024:.1f} MB at its start, {s['rss_end_kb'] / 1024:.1f} MB at its end, "
                  f"peak {s['rss_peak_kb'] / 1024:.1f} MB, last third vs first third {s['rss_trend']:+.1%}")
    if "action" in summary:
        a = summary["action"]
        if "error" in a:
            print(f"action: ERROR {a['error']}")
        if "results" in a:
            print(f"action: {a['goals_sent']} goals at {a['rate_hz']:.0f}/s on {a['map']} (legs {a['leg_m'][0]:.0f} to "
                  f"{a['leg_m'][1]:.0f} m, warm-up plan {a['single_plan_s'] * 1000:.0f} ms): {a['accepted']} accepted, "
                  f"{a['results']} results {a['results_by_status']}, duplicates {a['duplicates']}, missing "
                  f"{a['missing']} (status topic: {a['status_topic_duplicates']}, {a['status_topic_missing']}); "
                  f"last {a['last_status']} ({a['last_path_length_m'] or 0:.1f} m) {a['drain_s']:.2f} s past the spam; "
                  f"{a['planner_statuses']} planner_status; {a['part_seconds']:.0f} s")
            print(f"  node RSS ({a['node_allocator']} allocator), idle medians of {IDLE_SAMPLES}: "
                  f"{a['rss_idle_before_kb'] / 1024:.1f} MB after the warm-up plan, "
                  f"{a['rss_idle_after_kb'] / 1024:.1f} MB after the spam ({a['rss_growth']:+.1%}, "
                  f"{a['rss_growth_per_goal_kb']:+.2f} kB a goal); during the spam: peak "
                  f"{a['rss_peak_kb'] / 1024:.1f} MB, last third vs first third {a['rss_trend']:+.1%}")
    if "hostile" in summary:
        h = summary["hostile"]
        if "error" in h:
            print(f"hostile: ERROR {h['error']}")
        if "steps" in h:
            print(f"hostile: {h['cases']} cases and {h['mutations']} mutations (seed {h['seed']}) in {h['steps']} steps "
                  f"on {h['map']}, budget {h['budget_s']} s; statuses {h['status_codes']}; {h['part_seconds']:.0f} s")
            warm = h.get("warmup", {})
            print(f"  warm-up round the mud: cost {warm.get('path_cost', math.nan):.3f}, "
                  f"{warm.get('path_length_m', math.nan):.2f} m; final: {h.get('final', {}).get('code')} "
                  f"(cost {(h.get('final', {}).get('path_cost') or math.nan):.3f})")
            print(f"  worst step: {h['worst_cpu_s'][0]:.2f} s of node CPU ({h['worst_cpu_s'][1]}), "
                  f"{h['worst_wall_s'][0]:.2f} s wall ({h['worst_wall_s'][1]}); status planning_time max "
                  f"{h['worst_planning_time_s'][0]:.2f} s; get_parameters max {h['worst_param_latency_s'][0]:.3f} s "
                  f"({h['worst_param_latency_s'][1]})")
            print(f"  node RSS: idle after the warm-up {h.get('rss_idle_kb', math.nan) / 1024:.1f} MB, peak "
                  f"{h['rss_peak_kb'] / 1024:.1f} MB ({h['rss_peak_step']})"
                  + (f"; killed by the soak's guard: {h['guard_killed']}" if h.get("guard_killed") else ""))
            for key, details in h["failures"].items():
                print(f"  FAIL {key} x{h['failure_counts'][key]}:")
                for d in details[:6]:
                    print(f"    {d[:240]}")
    for part in PARTS:
        for name, ok in summary.get(part, {}).get("checks", {}).items():
            print(f"  [{'ok' if ok else 'FAIL'}] {part}: {name}")
    print(f"{'FAILED' if summary['failed_checks'] else 'PASSED'} in {summary['seconds']:.0f} s; summary in "
          f"{out.relative_to(ROOT) if out.is_relative_to(ROOT) else out}")


if __name__ == "__main__":
    sys.exit(main())
