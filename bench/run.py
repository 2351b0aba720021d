"""``make bench``: time the planner on the paper's scenarios and on large generated maps.

Each case runs once to warm up, then ``--runs`` times; the table and
bench/results/latest.{json,md} give median / fastest / slowest total planning
time (conversion included for map cases), the parts of the median run, and the
process's peak memory.  Rows run in subprocesses time the kernels' compilation
with a cold numba cache, their loading from a warm one and a fresh process's
first plan against its second; the scale table (bench/scale.py) plans map sides
of 50 to 400 m, one process each.  On a shared machine other work only ever adds
time, so the fastest run is the best estimate of what the code costs, and the
targets (``TARGETS``) are judged on it; the median shows how noisy the runs were, and
the machine's load average at the start and the end is recorded beside them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import quality  # noqa: E402
import scale  # noqa: E402
import tracking_rows  # noqa: E402
from worlds import field_100m, field_200m, maze_50m, world_from  # noqa: E402

from terrain_planner.maps import mask_cost_grid  # noqa: E402
from terrain_planner.planner import Planner  # noqa: E402
from terrain_planner.terrain import layer_terrain  # noqa: E402
from terrain_planner.settings import PlannerSettings  # noqa: E402
from terrain_planner.scenario import load_scenario  # noqa: E402
from terrain_planner.vehicle import VehicleParams  # noqa: E402

SCENARIOS = sorted((HERE.parent / "config" / "scenarios").glob("*.yaml"))


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def timed(case, runs):
    """One warm-up, then ``runs`` runs: the median run's row, with the fastest and slowest totals.

    ``total_s`` is the median total; the parts (convert, heuristic, search...) are those of the run
    whose total is the median (the upper one of an even count); ``fastest_run`` holds the fastest
    run's parts.
    """
    case()  # warm-up
    rows = sorted((case() for _ in range(runs)), key=lambda r: r["total_s"])
    totals = [r["total_s"] for r in rows]
    out = dict(rows[len(rows) // 2])
    out.update(runs=runs, total_s=statistics.median(totals), total_min_s=min(totals), total_max_s=max(totals),
               peak_rss_mb=round(peak_rss_mb(), 1),
               fastest_run={k: rows[0][k] for k in ("convert_s", "heuristic_s", "search_s", "total_s")})
    if "scipy_dijkstra_s" in out:   # the reference is timed in each run too: fastest against fastest
        out["scipy_dijkstra_min_s"] = min(r["scipy_dijkstra_s"] for r in rows)
        out["ratio_to_scipy_min"] = out["total_min_s"] / out["scipy_dijkstra_min_s"]
    return out


def _le(key, limit, unit="s", scale=1.0):
    """A target ``row[key] <= limit``; measured and limit shown in ``unit`` (value * scale)."""
    def judge(r):
        return r[key] * scale, r[key] <= limit
    return judge, f"<= {limit * scale:g} {unit}", unit


def _heuristic_target(r):
    ok = r["total_min_s"] <= 3.0 and r["ratio_to_scipy_min"] <= 1.5 and r["same_values_as_scipy"]
    return r["total_min_s"], ok


def _heuristic_ratio_target(r):
    return r["ratio_to_scipy_min"], r["ratio_to_scipy_min"] <= 0.5 and r["same_values_as_scipy"]


def _ge(key, limit, unit="", scale=1.0):
    """A target ``row[key] >= limit``; measured and limit shown in ``unit`` (value * scale)."""
    def judge(r):
        return r[key] * scale, r[key] >= limit
    return judge, f">= {limit * scale:,.0f} {unit}".rstrip(), unit


def _open_target(rows):
    dubins = rows.get(("exp1_open", "dubins"))
    dijkstra = rows.get(("exp1_open", "none"))
    if dubins is None or dijkstra is None:
        return None
    return (f"dubins {dubins['generated_states']} generated, Dijkstra {dijkstra['generated_states']}",
            dubins["generated_states"] <= 31 and dijkstra["generated_states"] > 1000)


#: (target, case name, judge): judge(row) -> (measured, met); times are the fastest run's.
TARGETS = [
    ("field_100m cold, messages to path", "field_100m", _le("total_min_s", 1.0)),
    ("field_100m warm replan", "field_100m_warm_replan", _le("total_min_s", 0.25)),
    ("1,000,000-cell OccupancyGrid to obstacle grid", "convert_occupancy_1M", _le("total_min_s", 0.05, "ms", 1000)),
    ("50 terrain polygons over the i = 4 grid", "terrain_50_polygons_i4_grid", _le("total_min_s", 0.1, "ms", 1000)),
    ("heuristic at i = 4, within 1.5 x of one scipy dijkstra, same values", "heuristic_i4_field_100m",
     (_heuristic_target, "<= 3 s and <= 1.5 x", "s")),
    ("maze_50m solved at the lowest i that can", "maze_50m", _le("total_min_s", 5.0)),
    ("peak memory, field_100m at i = 4 (one run, fresh process)", "field_100m_i4_only",
     _le("peak_rss_mb_i4", 600.0, "MB")),
    ("warehouse, map and mask messages to path", "warehouse_speed_from_msg", _le("total_min_s", 1.5)),
    # Issue 11: shots, optimisation and continuous curvature may cost at most 1.3 x the figures of
    # bfc6d29 (field_100m 0.34 s cold, 0.22 s warm; maze_50m 1.55 s), and no more memory (321 MB).
    ("no regression: field_100m cold <= 1.3 x 0.34 s", "field_100m", _le("total_min_s", 0.442)),
    ("no regression: field_100m warm replan <= 1.3 x 0.22 s", "field_100m_warm_replan", _le("total_min_s", 0.286)),
    ("no regression: maze_50m <= 1.3 x 1.55 s", "maze_50m", _le("total_min_s", 2.015)),
    ("no regression: peak memory at i = 4 <= 321 MB", "field_100m_i4_only", _le("peak_rss_mb_i4", 321.0, "MB")),
    # Issue 19.
    ("field_100m cold <= 0.10 s", "field_100m", _le("total_min_s", 0.10)),
    ("field_100m warm replan <= 0.05 s", "field_100m_warm_replan", _le("total_min_s", 0.05)),
    ("maze_50m <= 0.5 s", "maze_50m", _le("total_min_s", 0.5)),
    ("heuristic at i = 4 <= 0.5 x one scipy dijkstra, same values", "heuristic_i4_field_100m",
     (_heuristic_ratio_target, "<= 0.5 x", "x")),
    ("field_200m (16M cells), messages to path", "field_200m", _le("total_min_s", 0.5)),
    ("the search >= 1,000,000 expansions a second, field_100m", "field_100m",
     _ge("expansions_per_s", 1e6, "states/s")),
    ("a fresh process's first plan <= 1.5 x its second (field_100m, after the warm-up)",
     "kernels_first_plan_field_100m", _le("first_to_second", 1.5, "x")),
]

#: Issue 19: the scale table's 200 m map (field_200m's world, planned in its own process) [MB].
SCALE_PEAK_TARGET = (200.0, 500.0)

#: Issue 13, relative targets (label, case, base case, key, limit): case[key] <= limit x base[key].
RATIO_TARGETS = [
    ("TXT-1 footprint <= 2 x the point robot, field_100m", "field_100m_footprint", "field_100m", "total_min_s", 2.0),
    ("reeds_shepp <= 2 x dubins (both with the footprint), field_100m", "field_100m_reeds_shepp",
     "field_100m_footprint", "total_min_s", 2.0),
    ("peak memory at i = 4, footprint and reeds_shepp <= 1.5 x the point robot", "field_100m_i4_reeds_shepp",
     "field_100m_i4_only", "peak_rss_mb_i4", 1.5),
]

#: The TXT-1 outline of config/txt1.yaml [m], rear axle at the origin.
TXT1_FOOTPRINT = ((0.405, 0.18), (0.405, -0.18), (-0.075, -0.18), (-0.075, 0.18))


def judge_targets(rows) -> list[dict]:
    """Each target whose case ran: measured (on the fastest run), limit, met."""
    by_name = {r["scenario"]: r for r in rows}
    out = []
    for label, name, (judge, limit, unit) in TARGETS:
        r = by_name.get(name)
        if r is None:
            continue
        value, met = judge(r)
        entry = {"target": label, "case": name, "limit": limit, "measured": round(value, 4), "unit": unit,
                 "met": bool(met)}
        if name == "heuristic_i4_field_100m":
            entry["ratio_to_scipy_min"] = round(r["ratio_to_scipy_min"], 3)
            entry["same_values_as_scipy"] = r["same_values_as_scipy"]
        out.append(entry)
    for label, name, base, key, limit in RATIO_TARGETS:
        r, b = by_name.get(name), by_name.get(base)
        if r is None or b is None:
            continue
        ratio = r[key] / b[key]
        out.append({"target": label, "case": name, "limit": f"<= {limit:g} x", "measured": round(ratio, 3),
                    "unit": "x", "met": bool(ratio <= limit), "base": base, "value": r[key], "base_value": b[key]})
    open_result = _open_target({(r["scenario"], r["heuristic"]): r for r in rows})
    if open_result is not None:
        out.append({"target": "open scenario: <= 31 states generated for dubins, > 1000 for Dijkstra",
                    "case": "exp1_open", "limit": "<= 31 / > 1000", "measured": open_result[0], "unit": "",
                    "met": bool(open_result[1])})
    return out


def expansions_per_s(result) -> float:
    """States explored per second of search [1/s], at the levels that found a path: their search
    time is measured (a level that fails records its states but no search time)."""
    found = [lv for lv in result.levels if lv["found"]]
    return sum(lv["explored"] for lv in found) / max(sum(lv["search_time"] for lv in found), 1e-9)


def scale_targets(rows) -> list[dict]:
    """The scale table's peak-memory target (``SCALE_PEAK_TARGET``), when its size ran."""
    side, limit = SCALE_PEAK_TARGET
    targets = []
    for kind, name in (("field", "field"), ("aisle", "aisle warehouse")):
        r = next((r for r in rows if r["side_m"] == side and r.get("world", "field") == kind), None)
        if r is None:
            continue
        label = f"peak memory, the {side:g} m {name} (16M cells), one process"
        if "skipped" in r:
            targets.append({"target": label, "case": "scale", "limit": f"<= {limit:g} MB", "measured": r["skipped"],
                            "unit": "", "met": False})
        else:
            targets.append({"target": label, "case": "scale", "limit": f"<= {limit:g} MB",
                            "measured": round(r["peak_rss_mb"], 1), "unit": "MB",
                            "met": bool(r["peak_rss_mb"] <= limit)})
    return targets


def row(name, heuristic, result, convert_s, total_s):
    return {"scenario": name, "heuristic": heuristic, "convert_s": convert_s,
            "heuristic_s": result.heuristic_time, "search_s": result.search_time, "total_s": total_s,
            "explored_states": result.explored_states, "generated_states": result.generated_states,
            "expansions_per_s": expansions_per_s(result), "optimize_s": result.optimize_time,
            "length_m": result.length, "cost": result.cost, "resolution": result.resolution}


def scenario_case(path, heuristic):
    """A scenario file by the paper's method (paper mode): the rows that reproduce its figures;
    bench/quality.py times the default planner (shots, optimisation, continuous curvature).  The
    scenarios of a footprint or reverse gear, which the paper's point robot cannot plan, run by
    default."""
    scenario = load_scenario(path)
    beyond = scenario.settings.footprint is not None or scenario.settings.reverses
    scenario = scenario.with_settings(heuristic=heuristic, paper_mode=not beyond)

    def case():
        started = time.perf_counter()
        r = Planner(scenario.settings).plan(scenario.world, scenario.start, scenario.goal)
        return row(scenario.name, heuristic, r, 0.0, time.perf_counter() - started)
    return case


def messages_for(occ, geometry, terrain):
    """The ROS messages a robot would send for a benchmark world (map + TerrainLayer)."""
    from terrain_planner.ros import conversions as conv
    from terrain_planner.world import OccupancyGrid

    regions = [(list(r.polygon.exterior.coords)[:-1], r.cost, r.label) for r in terrain.regions]
    return (conv.occupancy_to_msg(OccupancyGrid(occ, geometry), "map"),
            conv.terrain_to_msg(regions, 1.0, terrain.cost_grid, "map"))


def world_from_messages(map_msg, terrain_msg):
    """What the node does with them: check, convert, build the World."""
    from terrain_planner.ros import conversions as conv
    from terrain_planner.world import World

    occupancy = conv.occupancy_from_msg(map_msg)
    terrain = layer_terrain(conv.terrain_from_msg(terrain_msg), None)
    return World(None, (), occupancy, terrain=terrain)


def map_case(name, make, settings, warm=False):
    """Cold: from the map and terrain messages to the path.  Warm: a new start, heuristic kept."""
    occ, geometry, terrain, start, goal = make()
    map_msg, terrain_msg = messages_for(occ, geometry, terrain)

    def case():
        started = time.perf_counter()
        world = world_from_messages(map_msg, terrain_msg)
        convert = time.perf_counter() - started
        planner = Planner(settings)
        if warm:
            planner.plan(world, start, goal)           # fills the heuristic cache
            started = time.perf_counter()
            r = planner.plan(world, (start[0] + 2.0, start[1] + 1.0, 0.3), goal)
            return row(name, settings.heuristic, r, 0.0, time.perf_counter() - started)
        r = planner.plan(world, start, goal)
        return row(name, settings.heuristic, r, convert, time.perf_counter() - started)
    return case


def scenario_map_case(path, name):
    """A scenario with a map_server map, cold from its OccupancyGrid (and mask) message."""
    from terrain_planner.ros import conversions as conv
    from terrain_planner.maps import load_map
    from terrain_planner.world import World

    scenario = load_scenario(path)
    base = scenario.world.occupancy
    map_msg = conv.occupancy_to_msg(base, "map")
    spec = scenario.raw.get("terrain_mask") or {}
    mask_msg = conv.occupancy_to_msg(load_map(path.parent / spec["map"]).grid, "map") if spec else None
    kind = spec.get("kind", "speed_percent")

    def case():
        started = time.perf_counter()
        occupancy = conv.occupancy_from_msg(map_msg)
        mask = mask_cost_grid(conv.occupancy_from_msg(mask_msg), kind) if mask_msg is not None else None
        terrain = layer_terrain(None, mask)
        w = scenario.world
        world = World(None, (), occupancy, occupied_threshold=w.occupied_threshold, allow_unknown=w.allow_unknown,
                      terrain=terrain, inflation_radius=w.inflation_radius)
        convert = time.perf_counter() - started
        r = Planner(scenario.settings).plan(world, scenario.start, scenario.goal)
        return row(name, scenario.settings.heuristic, r, convert, time.perf_counter() - started)
    return case


def part_row(name, seconds, **extra):
    out = {"scenario": name, "heuristic": "-", "convert_s": 0.0, "heuristic_s": 0.0, "search_s": 0.0,
           "total_s": seconds, "explored_states": 0, "generated_states": 0, "expansions_per_s": 0.0,
           "length_m": 0.0, "cost": 0.0, "resolution": 0}
    out.update(extra)
    return out


def convert_case():
    """A 1,000,000-cell OccupancyGrid message to the planner's obstacle grid."""
    occ, geometry, terrain, _, _ = field_100m()
    map_msg, _ = messages_for(occ, geometry, terrain)

    def case():
        from terrain_planner.ros import conversions as conv
        from terrain_planner.world import World

        started = time.perf_counter()
        World(None, (), conv.occupancy_from_msg(map_msg))
        return part_row("convert_occupancy_1M", time.perf_counter() - started)
    return case


def terrain_case():
    """50 terrain polygons evaluated on every cell of the i = 4 heuristic grid of field_100m."""
    import numpy as np
    from shapely.geometry import Polygon

    from terrain_planner.space import CellGrid
    from terrain_planner.terrain import TerrainModel, TerrainRegion
    from terrain_planner.vehicle import Lattice, VehicleParams
    from terrain_planner.world import World

    rng = np.random.default_rng(50)
    regions = []
    for k in range(50):
        cx, cy = rng.uniform(5, 95, 2)
        angles = np.sort(rng.uniform(0, 2 * np.pi, 9))
        radii = rng.uniform(2, 6) * rng.uniform(0.6, 1.0, 9)
        poly = Polygon(np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)]))
        regions.append(TerrainRegion(poly, float(rng.uniform(1.5, 5.0)), f"patch {k}"))
    grid = CellGrid.for_world(World((0, 0, 100, 100)), Lattice(VehicleParams(), 4))
    xs, ys = grid.centres()

    def case():
        started = time.perf_counter()
        TerrainModel(regions).cost_on_grid(xs, ys)
        return part_row("terrain_50_polygons_i4_grid", time.perf_counter() - started,
                        cells=int(grid.nx * grid.ny))
    return case


def heuristic_case():
    """The i = 4 dubins wavefront on field_100m against one scipy dijkstra call on its graph."""
    import numpy as np
    from reference import scipy_heuristic

    from terrain_planner.heuristics import build_heuristic, cell_costs, move_edges, neighbourhood_moves
    from terrain_planner.space import CellGrid
    from terrain_planner.vehicle import Lattice

    occ, geometry, terrain, start, goal = field_100m()
    world = world_from(occ, geometry, terrain)
    lattice = Lattice(PlannerSettings().vehicle, 4)
    region = Planner(PlannerSettings()).goal_region(goal, lattice)

    def case():
        world.clear_caches()  # as on a new map
        started = time.perf_counter()
        h = build_heuristic("dubins", world, lattice, region)
        total = time.perf_counter() - started
        world.clear_caches()
        t0 = time.perf_counter()
        grid = CellGrid.for_world(world, lattice)
        cell_costs(world, grid)
        t1 = time.perf_counter()
        move_edges(world, grid, neighbourhood_moves("dubins", grid, lattice))
        t2 = time.perf_counter()
        ref = scipy_heuristic(world, lattice, region)
        finite = np.isfinite(ref["values"])
        same = bool(np.array_equal(finite, np.isfinite(h.values))
                    and np.allclose(h.values[finite], ref["values"][finite], rtol=1e-9))
        return part_row("heuristic_i4_field_100m", total, heuristic_s=total, states=int(h.values.size),
                        cell_costs_s=t1 - t0, move_edges_s=t2 - t1, wavefront_s=total - (t2 - t0),
                        scipy_graph_s=ref["build_s"], scipy_dijkstra_s=ref["dijkstra_s"],
                        scipy_edges=ref["edges"], ratio_to_scipy=total / ref["dijkstra_s"],
                        same_values_as_scipy=same)
    return case


def peak_memory_i4(name="field_100m_i4_only", footprint=False, motion_model="dubins") -> dict:
    """field_100m planned at i = 4 only, in a fresh process: its peak resident memory [MB]; with the
    TXT-1 footprint and a motion model when asked."""
    code = (
        "import resource, sys, time; sys.path.insert(0, %r)\n"
        "from worlds import field_100m, world_from\n"
        "from terrain_planner.planner import Planner\n"
        "from terrain_planner.search import Budget\n"
        "from terrain_planner.settings import PlannerSettings\n"
        "from terrain_planner.vehicle import VehicleParams\n"
        "occ, g, terrain, start, goal = field_100m()\n"
        "world = world_from(occ, g, terrain)\n"
        "s = PlannerSettings(vehicle=VehicleParams(footprint=%r), motion_model=%r, analytic_expansion=False)\n"
        "planner = Planner(s)\n"
        "request = planner.check_inputs(world, start, goal); t = time.perf_counter()\n"
        "o = planner.search_level(world, request, 4, Budget(600, 10**8)).outcome\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, o.explored, o.cost,"
        " time.perf_counter() - t)\n") % (str(HERE), TXT1_FOOTPRINT if footprint else (), motion_model)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(done.stderr)
    rss, explored, cost, seconds = done.stdout.split()
    return part_row(name, float(seconds), explored_states=int(explored), cost=float(cost),
                    resolution=4, peak_rss_mb_i4=float(rss))


#: A fresh process: import the kernels, compile (cold cache) or load (warm) them; seconds of each.
KERNELS_CHILD = (
    "import json, time\n"
    "started = time.perf_counter()\n"
    "from terrain_planner import kernels\n"
    "imported = time.perf_counter() - started\n"
    "print(json.dumps({'import_s': imported, 'warm_up_s': kernels.warm_up()}))\n")


def kernel_rows(only: str | None, runs: int = 1) -> list[dict]:
    """``kernels_compile_cold``: a process with an empty ``NUMBA_CACHE_DIR`` compiles every kernel
    (:func:`terrain_planner.kernels.warm_up`); ``kernels_load_warm``: a second process loads them from
    that directory; ``kernels_first_plan_field_100m``: a fresh process warms up as the node does at
    start, then plans field_100m from its messages twice, a new World and Planner each time (the
    first against the second: what the JIT and first-use costs leave for the first goal), in
    ``runs`` processes, the fastest first plan against the fastest second."""
    rows = []
    wanted = lambda name: not only or only in name  # noqa: E731
    with tempfile.TemporaryDirectory(prefix="bench_numba_cache_") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for name in ("kernels_compile_cold", "kernels_load_warm"):
            if not wanted(name) and not (name == "kernels_compile_cold" and wanted("kernels_load_warm")):
                continue
            started = time.perf_counter()
            done = subprocess.run([sys.executable, "-c", KERNELS_CHILD], capture_output=True, text=True,
                                  timeout=900, env=env)
            if done.returncode != 0:
                raise RuntimeError(f"{name}: {done.stderr[-2000:]}")
            got = json.loads(done.stdout.strip().splitlines()[-1])
            files = sum(1 for _ in Path(cache).rglob("*.nbc"))
            if wanted(name):   # the warm row needs the cold one first; it is shown only when asked for
                rows.append(part_row(name, got["warm_up_s"], import_s=got["import_s"],
                                     process_s=time.perf_counter() - started, cache_files=files))
    if wanted("kernels_first_plan_field_100m"):
        processes = []
        for _ in range(runs):   # fastest first against fastest second: load only ever adds time
            done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", "first_plan"],
                                  capture_output=True, text=True, timeout=900)
            if done.returncode != 0:
                raise RuntimeError(f"kernels_first_plan_field_100m: {done.stderr[-2000:]}")
            processes.append(json.loads(done.stdout.strip().splitlines()[-1]))
        first = min((p["runs"][0] for p in processes), key=lambda r: r["total_s"])
        second = min((p["runs"][1] for p in processes), key=lambda r: r["total_s"])
        rows.append({**first, "scenario": "kernels_first_plan_field_100m", "processes": runs,
                     "warm_up_s": min(p["warm_up_s"] for p in processes), "first_s": first["total_s"],
                     "second_s": second["total_s"], "first_to_second": first["total_s"] / second["total_s"],
                     "ratios": [p["runs"][0]["total_s"] / p["runs"][1]["total_s"] for p in processes],
                     "second_run": second})
    for r in rows:
        r.update(runs=1, total_min_s=r["total_s"], total_max_s=r["total_s"], peak_rss_mb=0.0)
        extra = (f"first {r['first_s']:.3f} s, second {r['second_s']:.3f} s: {r['first_to_second']:.2f} x "
                 f"(fastest of {r['processes']} processes; each: "
                 f"{', '.join(f'{v:.2f}' for v in r['ratios'])}; warm-up {r['warm_up_s']:.2f} s before them)"
                 if "first_s" in r else
                 f"{r['total_s']:.2f} s (import {r['import_s']:.2f} s, whole process {r['process_s']:.2f} s, "
                 f"{r['cache_files']} cached files)")
        print(f"{r['scenario']}: {extra}", flush=True)
    return rows


def first_plan_child() -> dict:
    """In the fresh process of ``kernels_first_plan_field_100m``: the warm-up, then two cold plans."""
    from terrain_planner import kernels

    warm_up = kernels.warm_up()
    case = map_case("field_100m", field_100m, PlannerSettings(max_planning_time=60.0, max_resolution=6))
    return {"warm_up_s": warm_up, "runs": [case(), case()]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--only", metavar="TEXT",
                        help="run only the cases whose name contains TEXT (the results files then hold only those)")
    parser.add_argument("--child", choices=("first_plan",), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child == "first_plan":
        print(json.dumps(first_plan_child()))
        return 0
    load_start = os.getloadavg()
    print(f"load average at the start: {load_start[0]:.2f} {load_start[1]:.2f} {load_start[2]:.2f} "
          f"(1, 5, 15 min) on {os.cpu_count()} CPUs", flush=True)
    big = PlannerSettings(max_planning_time=60.0, max_resolution=6)
    big_footprint = dataclasses.replace(big, vehicle=VehicleParams(footprint=TXT1_FOOTPRINT))
    big_reverse = dataclasses.replace(big_footprint, motion_model="reeds_shepp")
    cases = [(p.stem, h, scenario_case(p, h)) for p in SCENARIOS for h in ("dubins", "none")]
    cases += [("field_100m", "dubins", map_case("field_100m", field_100m, big)),
              ("field_100m_grid", "dubins", map_case("field_100m_grid", lambda: field_100m(as_grid=True), big)),
              ("field_100m_warm_replan", "dubins", map_case("field_100m_warm_replan", field_100m, big, warm=True)),
              ("field_100m_footprint", "dubins", map_case("field_100m_footprint", field_100m, big_footprint)),
              ("field_100m_reeds_shepp", "dubins", map_case("field_100m_reeds_shepp", field_100m, big_reverse)),
              ("maze_50m", "dubins", map_case("maze_50m", maze_50m, big)),
              ("field_200m", "dubins", map_case("field_200m", field_200m, big))]
    cases += [(p.stem + "_from_msg", "dubins", scenario_map_case(p, p.stem + "_from_msg")) for p in SCENARIOS
              if load_scenario(p).world.occupancy is not None]
    cases += [("convert_occupancy_1M", "-", convert_case()), ("terrain_50_polygons", "-", terrain_case()),
              ("heuristic_i4", "-", heuristic_case())]
    rows = []
    if args.only:
        cases = [c for c in cases if args.only in c[0]]
    else:
        for name, footprint, motion_model in (("field_100m_i4_only", False, "dubins"),
                                              ("field_100m_i4_reeds_shepp", True, "reeds_shepp")):
            rows.append(peak_memory_i4(name, footprint, motion_model))
            r = rows[-1]
            print(f"{name} (footprint: {footprint}, {motion_model}): peak RSS {r['peak_rss_mb_i4']:.0f} MB, "
                  f"{r['total_s']:.2f} s, explored {r['explored_states']}", flush=True)
            r.update(runs=1, total_min_s=r["total_s"], total_max_s=r["total_s"], peak_rss_mb=0.0)
    rows += kernel_rows(args.only, args.runs)
    for name, heuristic, case in cases:
        rows.append(timed(case, args.runs))
        r = rows[-1]
        print(f"{name:24s} {heuristic:8s} total: median {r['total_s']*1000:8.1f} ms, fastest "
              f"{r['total_min_s']*1000:8.1f} (slowest {r['total_max_s']*1000:.1f}) convert {r['convert_s']*1000:6.1f} heur {r['heuristic_s']*1000:7.1f} "
              f"search {r['search_s']*1000:8.1f} explored {r['explored_states']:6d} i={r['resolution']} "
              f"len {r['length_m']:7.2f} rss {r['peak_rss_mb']:.0f} MB", flush=True)
        if "ratio_to_scipy" in r:
            print(f"    heuristic i=4: {r['states']} states, cell costs {r['cell_costs_s']:.3f} s, blocked moves "
                  f"{r['move_edges_s']:.3f} s, wavefront {r['wavefront_s']:.3f} s; scipy dijkstra "
                  f"{r['scipy_dijkstra_s']:.3f} s (+ {r['scipy_graph_s']:.3f} s to build its {r['scipy_edges']} "
                  f"edges); ratio {r['ratio_to_scipy']:.2f} (fastest to fastest {r['ratio_to_scipy_min']:.2f}); "
                  f"same values: {r['same_values_as_scipy']}", flush=True)
    extra = {}
    extra_targets = []
    if not args.only or "quality" in args.only:
        print("\npath quality (CPU time, fastest run):", flush=True)
        extra["quality"], found = quality.quality_rows(args.runs)
        extra_targets += found
    if not args.only or "curvature" in args.only:
        print("\ncontinuous curvature against the Dubins-optimised path:", flush=True)
        extra["curvature"], found, extra["sigma_sweep"] = quality.curvature_rows(args.runs)
        extra_targets += found
    if not args.only or "tracking" in args.only:
        print("\ntracking: the simulated TXT-1 drives each plan, CC and Dubins, at 1, 2 and 3 m/s:", flush=True)
        extra["tracking"], found, extra["tracking_sweep"] = tracking_rows.tracking_rows(quality._curvature_cases())
        extra_targets += found
    if not args.only or "scale" in args.only:
        print(f"\nscale: map sides {', '.join(f'{v:g}' for v in scale.SIDES)} m at {scale.RESOLUTION} m, "
              "one process each:", flush=True)
        extra["scale"] = scale.scale_rows(args.runs)
        scale.plot(extra["scale"], HERE / "results" / "scale.png")
        extra_targets += scale_targets(extra["scale"])
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=HERE).stdout.strip()
    except OSError:
        commit = ""
    try:   # what was measured may not be the commit: uncommitted changes to the code it runs
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src", "bench", "config"], capture_output=True,
                               text=True, cwd=HERE.parent).stdout.splitlines()
    except OSError:
        dirty = []
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor()) if Path("/proc/cpuinfo").exists() else ""
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    load_end = os.getloadavg()
    meta = {"commit": commit, "uncommitted_changes": dirty, "cpu": cpu, "python": platform.python_version(), "runs": args.runs,
            "cpus": os.cpu_count(), "loadavg_start": [round(v, 2) for v in load_start],
            "loadavg_end": [round(v, 2) for v in load_end],
            "columns": {"total_s": "median of the runs", "total_min_s": "fastest run (targets are judged on it)",
                        "total_max_s": "slowest run"}}
    targets = judge_targets(rows) + extra_targets
    (out / "latest.json").write_text(json.dumps({"meta": meta, "rows": rows, "targets": targets, **extra},
                                                indent=1, default=float))
    keys = ["scenario", "heuristic", "total_s", "total_min_s", "total_max_s", "convert_s", "heuristic_s", "search_s",
            "explored_states", "expansions_per_s", "length_m", "cost", "resolution", "peak_rss_mb"]
    load = lambda v: " ".join(f"{x:.2f}" for x in v)  # noqa: E731
    changes = f" plus uncommitted changes to {len(dirty)} files in src/, bench/, config/" if dirty else ""
    lines = [f"commit {commit}{changes}, CPU {cpu} ({os.cpu_count()} CPUs), {args.runs} runs a case after a warm-up",
             f"load average (1, 5, 15 min): {load(load_start)} at the start, {load(load_end)} at the end",
             "total_s: median run; total_min_s: fastest run (other work on the machine only adds time, so "
             "targets are judged on the fastest)", "",
             "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        lines.append("| " + " | ".join(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + " |")
    if "quality" in extra:
        lines += ["", "Path quality (default planner; CPU time of the fastest run):", "",
                  "| case | length m | lattice length m | reference m | above reference | CPU s |", "|---|---|---|---|---|---|"]
        lines += [f"| {q['case']} | {q['length_m']:.2f} | {q['lattice_length_m']:.2f} | "
                  f"{'' if q['reference_m'] is None else format(q['reference_m'], '.2f')} | "
                  f"{'' if q['gap'] is None else format(100 * q['gap'], '+.2f') + ' %'} | {q['cpu_s']:.3f} |"
                  for q in extra["quality"]]
    if "scale" in extra:
        lines += ["", f"Scale: the terrain field at {scale.RESOLUTION} m, one process per size (fastest of {args.runs} "
                  "cold plans; peak resident memory of that process; bench/results/scale.png):", ""]
        lines += scale.markdown(extra["scale"])
    if "curvature" in extra:
        lines += ["", "Continuous curvature (TXT-1 sigma_max) against the Dubins-optimised path:", "",
                  "| case | Dubins m | CC m | longer by | time ratio | CC | max dkappa 1/m per sample |",
                  "|---|---|---|---|---|---|---|"]
        lines += [f"| {c['case']} | {c['dubins_length_m']:.2f} | {c['cc_length_m']:.2f} | "
                  f"{100 * (c['ratio'] - 1):+.2f} % | {c['time_ratio']:.2f} | {'yes' if c['continuous'] else 'no'} | "
                  f"{c['max_kappa_jump']:.3f} |" for c in extra["curvature"]]
        lines += ["", "| sigma_max 1/m^2 | CC length above Dubins, median | worst | scenarios with a CC path |",
                  "|---|---|---|---|"]
        lines += [f"| {w['sigma_max']:.2f} | {w['median_pct']:+.2f} % | {w['worst_pct']:+.2f} % | "
                  f"{w['cc_cases']}/{w['cases']} |" for w in extra["sigma_sweep"]]
    if "tracking" in extra:
        lines += ["", "Tracking: the simulated TXT-1 (servo 3 rad/s, 50 Hz, CurvatureTracker) drives each plan at 1 m/s:",
                  ""]
        lines += tracking_rows.markdown(extra["tracking"], extra["tracking_sweep"])
    if targets:
        lines += ["", "Targets, judged on the fastest run:", "", "| target | limit | measured | met |", "|---|---|---|---|"]
        lines += [f"| {t['target']} | {t['limit']} | {t['measured']}{' ' + t['unit'] if t['unit'] else ''} | {'yes' if t['met'] else '**missed**'} |"
                  for t in targets]
    (out / "latest.md").write_text("\n".join(lines) + "\n")
    if targets:
        print("\ntargets (judged on the fastest run):")
        for t in targets:
            print(f"  [{'met' if t['met'] else 'MISSED'}] {t['target']}: {t['measured']}{' ' + t['unit'] if t['unit'] else ''} ({t['limit']})")
    print(f"load average at the end: {load(load_end)}")
    print(f"\nwrote {out / 'latest.json'} and {out / 'latest.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
