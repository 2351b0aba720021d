"""The refactor guard of issue 18: every scenario, query, route and bench world, recorded and replanned.

``python bench/golden.py record OUT_DIR`` plans every case and writes one xz-compressed JSON file per
group into OUT_DIR; ``python bench/golden.py compare GOLDEN...`` (files or directories) replans the
recorded cases and reports every difference, exit 1 on any (0 when all agree).

Groups and cases
----------------
``scenarios`` (test/data/golden/scenarios.json.xz, compared in ``make test`` by
test/test_core_golden.py):

* ``scenario/<name>/<query>/<mode>``: every query of every file in config/scenarios (``main`` is the
  top-level start and goal), in ``paper`` mode (``plan --paper``: paper_mode on) and ``default`` mode
  (the file's settings, as ``plan`` without --paper).
* ``route/<name>/<given|optimized>/<mode>``: a scenario's ``goals`` route, in the listed order and
  with ``optimize_order`` (``plan --route`` / ``--optimize-order``).
* ``reproduce/<name>/<heuristic>/<cost_model>``: ``reproduce``'s grid (the paper's scenarios, every
  heuristic and cost model it runs, paper mode), except the pair the scenario cases already hold.

``bench`` (test/data/golden/bench.json.xz, compared by ``make golden``): what bench/run.py and
bench/quality.py plan.

* ``bench/scenario/<name>/none/<mode>``: the Dijkstra rows of bench/run.py's scenario cases.
* ``bench/map/<world>/<mode>``: field_100m (polygon and grid terrain, warm replan, TXT-1
  footprint, reverse gear) and maze_50m with the bench's settings (max_resolution 6).
* ``bench/from_msg/<name>/<mode>``: the map scenarios rebuilt from their OccupancyGrid messages,
  as the node does (needs the ROS message packages; skipped and reported without them).
* ``bench/quality/<case>/<mode>``: bench/quality_worlds.py's open queries, two walls and real-map
  queries; ``default_no_cc`` is the quality rows' setting (continuous_curvature off).
* ``bench/curvature/<name>/<variant>``: quality.curvature_rows' cases: each scenario without
  continuous curvature, field_100m at the default max_resolution with and without it, and the
  sigma_max sweep (``sigma_<value>``; the TXT-1 value is the scenarios' default mode).

What is stored and compared
---------------------------
Per case: the settings planned with (``dataclasses.asdict``), then the result: status and error
class (a failure's message too, not compared), explored and generated counts over all levels, each
level's counts and outcome, cost, length, resolution, lattice length and cost, the sampled path and
the lattice path (poses; null when it is the sampled path, as without optimisation), the lattice
states and actions, directions, curvature, words, cusps, shot, continuous_curvature; a route adds
its order, leg costs and lengths, the cost matrix and every leg as a plan.  Poses and curvature
must agree to ``PATH_TOL`` (1e-9 m, rad, 1/m), costs and lengths to ``COST_RTOL`` (1e-9
relative), counts, outcomes, words and orders exactly.
Times, messages and notes are stored for a reader but never compared.

Determinism: every case plans with ``max_planning_time`` = ``TIME_BUDGET`` (an hour; no case comes
near it, so a timeout never decides a result and the optimiser never reaches its deadline) and
``anytime`` off (the refinement beyond the first path that runs while time lasts); the iteration
and grid-state budgets count states and are kept as the case sets them.  Every case builds its own
world and planner (a warm replan reuses its planner, as the bench does), so a case gives the same
result alone or after any other.

Only public names are used (Planner, PlannerSettings, plan_route, load_scenario, the bench's world
builders); when a refactor moves them, this script is updated, not the data.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import lzma
import math
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SCENARIO_DIR = ROOT / "config" / "scenarios"
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from terrain_planner.errors import PlannerError  # noqa: E402
from terrain_planner.maps import mask_cost_grid  # noqa: E402
from terrain_planner.planner import Planner  # noqa: E402
from terrain_planner.terrain import layer_terrain  # noqa: E402
from terrain_planner.settings import PlannerSettings  # noqa: E402
from terrain_planner.routes import plan_route  # noqa: E402
from terrain_planner.scenario import load_scenario  # noqa: E402
from terrain_planner.vehicle import VehicleParams  # noqa: E402

#: Version of the stored layout; compare refuses another.
FORMAT = 1
#: Planning budget of every case [s]: far above any case, so no result depends on the clock.
TIME_BUDGET = 3600.0
#: Settings every case is planned with, whatever its source says (see the module docstring).
PINNED = {"max_planning_time": TIME_BUDGET, "anytime": False}
#: Largest difference allowed in a pose coordinate [m] or heading [rad], or a curvature [1/m].
PATH_TOL = 1e-9
#: Largest relative difference allowed in a cost or length.
COST_RTOL = 1e-9
#: The groups, each recorded in its own file OUT_DIR/<group>.json.xz.
GROUPS = ("scenarios", "bench")
#: The TXT-1 outline of config/txt1.yaml [m] (bench/run.py's TXT1_FOOTPRINT).
TXT1_FOOTPRINT = ((0.405, 0.18), (0.405, -0.18), (-0.075, -0.18), (-0.075, 0.18))
#: The sigma_max values of quality.curvature_rows' sweep [1/m^2], but the TXT-1 value (the default).
SIGMA_SWEEP = (1.0, 2.0, 5.0, 20.0, 50.0)
#: reproduce's heuristics (cli.cmd_reproduce): exp1 scenarios run all four, exp2 two.
REPRODUCE_HEURISTICS = {"exp1": ("manhattan", "dubins", "reeds_shepp", "none"), "exp2": ("dubins", "none")}

#: How each stored field is compared: exact, rel (COST_RTOL), poses / abs (PATH_TOL) or info (never).
FIELDS = {
    "status": "exact", "error": "exact", "message": "info", "explored": "exact", "generated": "exact",
    "levels": "levels", "cost": "rel", "length": "rel", "lattice_length": "rel", "lattice_cost": "rel",
    "resolution": "exact", "heuristic": "exact", "motion_model": "exact", "step": "rel", "rho": "rel",
    "goal_half_width": "rel", "shot": "exact", "words": "exact", "cusps": "exact",
    "continuous_curvature": "exact", "curvature_note": "info", "footprint": "abs",
    "path": "poses", "lattice_path": "poses", "states": "poses", "actions": "exact", "directions": "exact",
    "curvature": "abs",
    # routes
    "order": "exact", "order_method": "exact", "candidate_order": "exact", "candidate_cost": "rel",
    "given_order_cost": "rel", "leg_costs": "rel", "leg_lengths": "rel", "estimate": "rel", "legs": "legs",
}
#: The compared keys of a level (PlanResult.levels); times and shot counters are not compared.
LEVEL_FIELDS = {"level": "exact", "found": "exact", "explored": "exact", "generated": "exact",
                "outcome": "exact", "cost": "rel"}


@dataclass(frozen=True)
class Case:
    """One recorded case: ``run()`` plans it from scratch and returns ``(settings, record)``."""

    name: str
    group: str
    run: Callable[[], tuple]


# ---------------------------------------------------------------------------------------------
# Records


def _floats(values) -> list:
    return np.asarray(values, dtype=float).tolist()


def _ints(values) -> list:
    return np.asarray(values).astype(int).tolist()


def settings_record(settings: PlannerSettings) -> dict:
    """The settings as plain JSON values (tuples as lists)."""
    return json.loads(json.dumps(dataclasses.asdict(settings)))


def result_record(r) -> dict:
    """The compared fields of a PlanResult (and a few for a reader)."""
    return {
        "status": "SUCCESS", "error": None, "explored": int(r.explored_states), "generated": int(r.generated_states),
        "levels": _levels(r.levels), "cost": float(r.cost), "length": float(r.length),
        "lattice_length": float(r.lattice_length), "lattice_cost": float(r.lattice_cost),
        "resolution": int(r.resolution), "heuristic": r.heuristic, "motion_model": r.motion_model,
        "step": float(r.step), "rho": float(r.rho), "goal_half_width": float(r.goal_half_width),
        "shot": bool(r.shot), "words": list(r.words), "cusps": int(r.cusps),
        "continuous_curvature": bool(r.continuous_curvature), "curvature_note": r.curvature_note,
        "footprint": None if r.footprint is None else _floats(r.footprint),
        "path": _floats(r.path), "states": _floats(r.states),
        # None: the same as path (no optimisation, as in paper mode), which halves those cases.
        "lattice_path": None if np.array_equal(r.lattice_path, r.path) else _floats(r.lattice_path),
        "actions": _ints(r.actions), "directions": _ints(r.directions), "curvature": _floats(r.curvature),
        "planning_time_s": float(r.planning_time),
    }


def error_record(exc: PlannerError) -> dict:
    """A failure: its status, class, counts and levels (the message is kept for a reader)."""
    return {"status": exc.status, "error": type(exc).__name__, "message": str(exc),
            "explored": int(exc.explored_states), "generated": int(exc.generated_states),
            "levels": _levels(getattr(exc, "levels", None) or [])}


def _levels(levels) -> list:
    out = []
    for lv in levels:
        entry = {k: lv.get(k) for k in LEVEL_FIELDS}
        entry["cost"] = None if entry["cost"] is None else float(entry["cost"])
        for k in ("explored", "generated", "level"):
            entry[k] = int(entry[k])
        entry["found"] = bool(entry["found"])
        # Shot counters and times, for a reader only.
        entry.update({k: lv[k] for k in ("shots_tried", "shots_free", "time") if k in lv})
        out.append(entry)
    return out


def route_record(route) -> dict:
    """The compared fields of a RouteResult, every leg as a plan."""
    def opt(v):
        return None if v is None else float(v)
    return {
        "status": "SUCCESS", "error": None, "order": list(map(int, route.order)), "order_method": route.order_method,
        "candidate_order": None if route.candidate_order is None else list(map(int, route.candidate_order)),
        "candidate_cost": opt(route.candidate_cost), "given_order_cost": opt(route.given_order_cost),
        "cost": float(route.cost), "length": float(route.length), "cusps": int(route.cusps),
        "leg_costs": _floats(route.leg_costs), "leg_lengths": _floats(route.leg_lengths),
        "estimate": None if route.estimate is None else _floats(route.estimate),
        "path": _floats(route.path), "directions": _ints(route.directions),
        "legs": [result_record(leg) for leg in route.legs],
        "planning_time_s": float(route.planning_time),
    }


def plan_case(settings: PlannerSettings, world, start, goal) -> tuple:
    """Plan once with a fresh planner: (settings record, record)."""
    try:
        record = result_record(Planner(settings).plan(world, start, goal))
    except PlannerError as exc:
        record = error_record(exc)
    return settings_record(settings), record


def pinned(settings: PlannerSettings, mode: str = "default", **changes) -> PlannerSettings:
    """``settings`` in a mode (``paper``: paper_mode on), with ``changes`` and the PINNED values."""
    if mode == "paper":
        changes["paper_mode"] = True
    return dataclasses.replace(settings, **changes, **PINNED)


# ---------------------------------------------------------------------------------------------
# Cases


def _scenario_paths():
    return sorted(SCENARIO_DIR.glob("*.yaml"))


def _scenario_plan(path: Path, query: str, mode: str, **changes) -> Callable[[], tuple]:
    def run():
        sc = load_scenario(path).query(query)
        return plan_case(pinned(sc.settings, mode, **changes), sc.world, sc.start, sc.goal)
    return run


def _route_plan(path: Path, optimize: bool, mode: str) -> Callable[[], tuple]:
    def run():
        sc = load_scenario(path)
        settings = pinned(sc.settings, mode)
        try:
            record = route_record(plan_route(Planner(settings), sc.world, sc.start, sc.goals, optimize_order=optimize))
        except PlannerError as exc:
            record = error_record(exc)
        return settings_record(settings), record
    return run


def scenario_cases() -> list[Case]:
    """The ``scenarios`` group (module docstring)."""
    cases = []
    for path in _scenario_paths():
        sc = load_scenario(path)
        for q in sc.queries:
            for mode in ("paper", "default"):
                cases.append(Case(f"scenario/{sc.name}/{q.name}/{mode}", "scenarios",
                                  _scenario_plan(path, q.name, mode)))
        if sc.goals:
            for optimize in (False, True):
                for mode in ("paper", "default"):
                    cases.append(Case(f"route/{sc.name}/{'optimized' if optimize else 'given'}/{mode}", "scenarios",
                                      _route_plan(path, optimize, mode)))
    for path in _scenario_paths():
        sc = load_scenario(path)
        family = sc.name.split("_")[0]
        if family not in REPRODUCE_HEURISTICS:
            continue
        for cost_model in ("integral", "paper_eq5"):
            for heuristic in REPRODUCE_HEURISTICS[family]:
                if heuristic == sc.settings.heuristic and cost_model == sc.settings.cost_model:
                    continue  # the scenario's own paper-mode case
                cases.append(Case(f"reproduce/{sc.name}/{heuristic}/{cost_model}", "scenarios",
                                  _scenario_plan(path, "main", "paper", heuristic=heuristic, cost_model=cost_model)))
    return cases


def _map_world(make):
    from worlds import world_from
    occ, geometry, terrain, start, goal = make()
    return world_from(occ, geometry, terrain), start, goal


def _map_plan(make, settings: PlannerSettings, warm: bool = False) -> Callable[[], tuple]:
    def run():
        world, start, goal = _map_world(make)
        if not warm:
            return plan_case(settings, world, start, goal)
        planner = Planner(settings)
        planner.plan(world, start, goal)  # fills the heuristic cache, as bench/run.py's warm case
        try:
            record = result_record(planner.plan(world, (start[0] + 2.0, start[1] + 1.0, 0.3), goal))
        except PlannerError as exc:
            record = error_record(exc)
        return settings_record(settings), record
    return run


def _from_msg_plan(path: Path, mode: str) -> Callable[[], tuple]:
    """bench/run.py's scenario_map_case: the map (and mask) through their OccupancyGrid messages."""
    def run():
        from terrain_planner.maps import load_map
        from terrain_planner.ros import conversions as conv
        from terrain_planner.world import World

        sc = load_scenario(path)
        spec = sc.raw.get("terrain_mask") or {}
        occupancy = conv.occupancy_from_msg(conv.occupancy_to_msg(sc.world.occupancy, "map"))
        mask = None
        if spec:
            mask_msg = conv.occupancy_to_msg(load_map(path.parent / spec["map"]).grid, "map")
            mask = mask_cost_grid(conv.occupancy_from_msg(mask_msg), spec.get("kind", "speed_percent"))
        terrain = layer_terrain(None, mask)
        w = sc.world
        world = World(None, (), occupancy, occupied_threshold=w.occupied_threshold, allow_unknown=w.allow_unknown,
                      terrain=terrain, inflation_radius=w.inflation_radius)
        return plan_case(pinned(sc.settings, mode), world, sc.start, sc.goal)
    return run


def _quality_plan(make, index: int, settings: PlannerSettings) -> Callable[[], tuple]:
    def run():
        _, world, start, goal = make()[index]
        return plan_case(settings, world, start, goal)
    return run


def bench_cases() -> list[Case]:
    """The ``bench`` group (module docstring)."""
    import quality_worlds as qw
    from worlds import field_100m, maze_50m

    cases = []
    for path in _scenario_paths():
        name = path.stem
        for mode in ("paper", "default"):
            cases.append(Case(f"bench/scenario/{name}/none/{mode}", "bench",
                              _scenario_plan(path, "main", mode, heuristic="none")))
    big = PlannerSettings(max_planning_time=60.0, max_resolution=6)
    big_footprint = dataclasses.replace(big, vehicle=VehicleParams(footprint=TXT1_FOOTPRINT))
    big_reverse = dataclasses.replace(big_footprint, motion_model="reeds_shepp")
    field_grid = lambda: field_100m(as_grid=True)  # noqa: E731
    for world, make, settings, warm in (("field_100m", field_100m, big, False),
                                        ("field_100m_grid", field_grid, big, False),
                                        ("field_100m_warm_replan", field_100m, big, True),
                                        ("field_100m_footprint", field_100m, big_footprint, False),
                                        ("field_100m_reeds_shepp", field_100m, big_reverse, False),
                                        ("maze_50m", maze_50m, big, False)):
        for mode in ("paper", "default"):
            cases.append(Case(f"bench/map/{world}/{mode}", "bench", _map_plan(make, pinned(settings, mode), warm)))
    for path in _scenario_paths():
        if load_scenario(path).world.occupancy is not None:
            for mode in ("paper", "default"):
                cases.append(Case(f"bench/from_msg/{path.stem}/{mode}", "bench", _from_msg_plan(path, mode)))

    base = PlannerSettings()
    quality_sets = (("open", qw.open_queries), ("two_walls", lambda: [("two_walls", *qw.two_walls())]),
                    ("real_map", qw.real_map_queries))
    for _, make in quality_sets:
        for index, (name, *_) in enumerate(make()):
            for mode, changes in (("paper", {}), ("default", {}), ("default_no_cc", {"continuous_curvature": False})):
                cases.append(Case(f"bench/quality/{name}/{mode}", "bench",
                                  _quality_plan(make, index, pinned(base, mode, **changes))))

    for path in _scenario_paths():
        name = path.stem
        cases.append(Case(f"bench/curvature/{name}/default_no_cc", "bench",
                          _scenario_plan(path, "main", "default", continuous_curvature=False)))
        for sigma in SIGMA_SWEEP:
            def run(path=path, sigma=sigma):
                sc = load_scenario(path)
                vehicle = dataclasses.replace(sc.settings.vehicle, max_curvature_rate=sigma)
                return plan_case(pinned(sc.settings, vehicle=vehicle), sc.world, sc.start, sc.goal)
            cases.append(Case(f"bench/curvature/{name}/sigma_{sigma:g}", "bench", run))
    curvature_field = PlannerSettings(max_planning_time=60.0)
    for variant, changes in (("default", {}), ("default_no_cc", {"continuous_curvature": False})):
        cases.append(Case(f"bench/curvature/field_100m/{variant}", "bench",
                          _map_plan(field_100m, pinned(curvature_field, **changes))))
    return cases


def all_cases(groups=GROUPS) -> dict[str, Case]:
    """Every case of the groups, by name."""
    out = {}
    for group in groups:
        for case in {"scenarios": scenario_cases, "bench": bench_cases}[group]():
            if case.name in out:
                raise RuntimeError(f"two cases are named {case.name!r}")
            out[case.name] = case
    return out


def run_case(case: Case) -> dict:
    """``{"settings", "record"}`` of one case."""
    settings, record = case.run()
    return {"settings": settings, "record": record}


# ---------------------------------------------------------------------------------------------
# Comparison


def _rel_diff(a, b) -> str | None:
    if a is None or b is None:
        return None if a is None and b is None else f"{b!r} recorded, now {a!r}"
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return f"shape {b.shape} recorded, now {a.shape}"
    same_inf = np.isinf(a) & np.isinf(b) & (np.sign(a) == np.sign(b))
    # Relative to the recorded value, and never finer than 1e-12 absolute (a cost of 0).
    with np.errstate(invalid="ignore"):
        bad = ~same_inf & ~(np.abs(a - b) <= COST_RTOL * np.maximum(np.abs(b), 1e-3))
    if not bad.any():
        return None
    k = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = abs(a[k] - b[k]) / abs(b[k])
    change = f"{b[k]:.15g} recorded, now {a[k]:.15g} (relative {rel:.2g})"
    if not bad.ndim:
        return change
    return (f"{int(bad.sum())} of {bad.size} values differ beyond {COST_RTOL:g} relative, e.g. at "
            f"{tuple(int(i) for i in k)}: {change}")


def _abs_diff(a, b, poses: bool = False) -> str | None:
    if a is None or b is None:
        return None if a is None and b is None else f"{b!r} recorded, now {a!r}"
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return f"shape {b.shape} recorded, now {a.shape}"
    delta = np.abs(a - b)
    if poses and a.ndim == 2 and a.shape[1] >= 3:
        # A heading is the same heading a turn apart.
        delta[:, 2] = np.abs((a[:, 2] - b[:, 2] + math.pi) % (2 * math.pi) - math.pi)
    if a.size and not (delta <= PATH_TOL).all():
        k = np.unravel_index(int(np.argmax(np.where(np.isnan(delta), np.inf, delta))), delta.shape)
        return (f"{int((~(delta <= PATH_TOL)).sum())} of {delta.size} values differ beyond {PATH_TOL:g}, largest "
                f"{delta[k]:.3g} at {tuple(int(i) for i in k)} ({b[k]:.15g} recorded, now {a[k]:.15g})")
    return None


def _compare_fields(new: dict, old: dict, spec: dict, where: str) -> list[str]:
    out = []
    for key, kind in spec.items():
        if kind == "info" or (key not in old and key not in new):
            continue
        if key not in new:
            out.append(f"{where}{key}: recorded but not produced now")
            continue
        if key not in old:
            out.append(f"{where}{key}: produced now but not recorded")
            continue
        a, b = new[key], old[key]
        if kind == "exact":
            problem = None if a == b else f"{b!r} recorded, now {a!r}"
        elif kind == "rel":
            problem = _rel_diff(a, b)
        elif kind in ("abs", "poses"):
            problem = _abs_diff(a, b, poses=kind == "poses")
        elif kind in ("levels", "legs"):
            if len(a) != len(b):
                out.append(f"{where}{key}: {len(b)} recorded, now {len(a)}")
            inner = LEVEL_FIELDS if kind == "levels" else FIELDS
            for n, (x, y) in enumerate(zip(a, b)):
                out += _compare_fields(x, y, inner, f"{where}{key}[{n}].")
            continue
        else:
            raise ValueError(f"unknown comparison kind {kind!r} of field {key!r}")
        if problem:
            out.append(f"{where}{key}: {problem}")
    return out


def _expanded(record: dict) -> dict:
    """A record with a lattice path stored as None (the same as the path) written out, legs too."""
    out = dict(record)
    if "lattice_path" in out and out["lattice_path"] is None:
        out["lattice_path"] = out.get("path")
    if "legs" in out:
        out["legs"] = [_expanded(leg) for leg in out["legs"]]
    return out


def compare_case(new: dict, old: dict) -> tuple[list[str], list[str]]:
    """(differences, notes) between a replanned case and its recording.

    Differences are the result's (FIELDS); notes are settings that changed their default or
    disappeared, which do not fail a comparison by themselves (a result they change does).
    """
    diffs = _compare_fields(_expanded(new["record"]), _expanded(old["record"]), FIELDS, "")
    notes = []
    for key, value in old["settings"].items():
        if key not in new["settings"]:
            notes.append(f"setting {key} ({value!r} recorded) no longer exists")
        elif new["settings"][key] != value:
            notes.append(f"setting {key}: {value!r} recorded, now {new['settings'][key]!r}")
    return diffs, notes


# ---------------------------------------------------------------------------------------------
# Files and command line


def load(path: str | Path) -> dict:
    """A recording (one group's file)."""
    with lzma.open(path, "rt", encoding="utf-8") as handle:
        data = json.load(handle)
    if data.get("format") != FORMAT:
        raise ValueError(f"{path}: format {data.get('format')!r}, this script reads {FORMAT}")
    return data


def _commit() -> str:
    try:
        done = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=ROOT)
        # Tracked files only: this script itself may be new in a checkout being recorded.
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "src", "bench",
                                "config"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    except OSError:
        return ""
    return done.stdout.strip() + (" (uncommitted changes)" if dirty else "")


def cmd_record(args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import terrain_planner
    for group in args.groups:
        cases = all_cases((group,))
        if args.only:
            cases = {k: v for k, v in cases.items() if args.only in k}
        recorded, started = {}, time.perf_counter()
        for name, case in cases.items():
            t = time.perf_counter()
            try:
                recorded[name] = run_case(case)
            except ImportError as exc:   # bench/from_msg without the ROS message packages
                print(f"  skipped {name}: {exc}", flush=True)
                continue
            r = recorded[name]["record"]
            print(f"  {name:60s} {r['status']:18s} {time.perf_counter() - t:7.2f} s", flush=True)
        data = {"format": FORMAT, "group": group, "commit": _commit(), "package": terrain_planner.__file__,
                "pinned": PINNED, "tolerances": {"path_m": PATH_TOL, "cost_relative": COST_RTOL},
                "note": "settings are each case's own; every case is planned with max_planning_time "
                        f"{TIME_BUDGET:g} s and anytime off (see bench/golden.py)",
                "seconds": round(time.perf_counter() - started, 1), "cases": recorded}
        target = out / f"{group}.json.xz"
        # xz: half the size of gzip on these digits; no timestamp, so equal data give equal bytes.
        with lzma.open(target, "wt", encoding="utf-8", preset=9 | lzma.PRESET_EXTREME) as handle:
            json.dump(data, handle, sort_keys=True)
        print(f"wrote {target}: {len(recorded)} cases in {data['seconds']} s", flush=True)
    return 0


def _golden_files(paths) -> list[Path]:
    out = []
    for p in map(Path, paths):
        out += sorted(p.glob("*.json.xz")) if p.is_dir() else [p]
    return out


def cmd_compare(args) -> int:
    failed, total, skipped = [], 0, []
    for path in _golden_files(args.golden):
        data = load(path)
        cases = all_cases((data["group"],))
        names = [n for n in data["cases"] if not args.only or args.only in n]
        print(f"{path}: {len(names)} cases recorded at {data['commit']}", flush=True)
        for name in names:
            total += 1
            if name not in cases:
                failed.append(name)
                print(f"  DIFFERS {name}: recorded, but no such case now (scenario, query or world gone?)")
                continue
            t = time.perf_counter()
            try:
                new = run_case(cases[name])
            except ImportError as exc:
                skipped.append(name)
                print(f"  skipped {name}: {exc}")
                continue
            diffs, notes = compare_case(new, data["cases"][name])
            seconds = time.perf_counter() - t
            if diffs:
                failed.append(name)
                print(f"  DIFFERS {name} ({seconds:.2f} s):")
                for d in diffs:
                    print(f"      {d}")
            elif args.verbose:
                print(f"  same    {name} ({seconds:.2f} s)")
            for n in notes:
                print(f"      note: {n}")
            sys.stdout.flush()
        new_cases = sorted(set(cases) - set(data["cases"]))
        if new_cases and not args.only:
            print(f"  {len(new_cases)} cases not in the recording (not compared): {', '.join(new_cases)}")
    print(f"{total - len(failed) - len(skipped)} of {total} cases the same, {len(failed)} differ"
          f"{f', {len(skipped)} skipped' if skipped else ''}")
    return 1 if failed or total == 0 else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="plan every case and write OUT/<group>.json.xz")
    rec.add_argument("out", metavar="OUT", help="output directory")
    rec.add_argument("--groups", nargs="+", choices=GROUPS, default=list(GROUPS))
    rec.add_argument("--only", metavar="TEXT", help="only the cases whose name contains TEXT")
    rec.set_defaults(func=cmd_record)
    cmp_ = sub.add_parser("compare", help="replan the recorded cases; exit 1 on any difference")
    cmp_.add_argument("golden", nargs="+", metavar="GOLDEN", help="recording files, or directories of them")
    cmp_.add_argument("--only", metavar="TEXT", help="only the cases whose name contains TEXT")
    cmp_.add_argument("-v", "--verbose", action="store_true", help="list the cases that agree too")
    cmp_.set_defaults(func=cmd_compare)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
