"""Path quality in ``make bench``: final and lattice lengths against independent references.

Cases (bench/quality_worlds.py) and their references (bench/references.json, made once with OMPL
by bench/ompl_reference.py; OMPL is never needed here):

* ``open``: seeded queries in an empty 30 x 30 m world.  The optimum is computed here, apart from
  the planner, with the project's Dubins module minimised over 720 final headings and refined by
  golden section; the module itself is cross-checked against OMPL's DubinsStateSpace distances
  stored in references.json.
* ``two_walls``: 40 x 40 m, two 1 m walls; reference the best RRT* path found.
* ``real maps``: every depot and warehouse query without its speed mask (length only); reference
  the best RRT* / BIT* path found.
* ``demo``: make demo's scenario, exp2_large_area, as the scenario sets the planner up (so with
  continuous curvature); the other cases measure the Dubins-optimised path, which issue 11's
  targets are about (:func:`curvature_rows` compares the two).

Times are CPU time of the planning call (the planner is single-threaded), fastest of the runs.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import quality_worlds as qw  # noqa: E402

from terrain_planner.steering.dubins import shortest_length  # noqa: E402
from terrain_planner.planner import Planner  # noqa: E402
from terrain_planner.settings import PlannerSettings  # noqa: E402
from terrain_planner.scenario import load_scenario  # noqa: E402

REFERENCES = HERE / "references.json"


def free_heading_optimum(start, point, rho: float, headings: int = 720) -> float:
    """Shortest Dubins length from a pose to a point, any final heading [m], by search over headings."""
    grid = np.linspace(-math.pi, math.pi, headings, endpoint=False)
    lengths = [shortest_length(start, (point[0], point[1], h), rho) for h in grid]
    k = int(np.argmin(lengths))
    lo, hi = grid[k] - 2 * math.pi / headings, grid[k] + 2 * math.pi / headings
    f = lambda h: shortest_length(start, (point[0], point[1], h), rho)  # noqa: E731
    phi = (math.sqrt(5) - 1) / 2
    for _ in range(60):
        a, b = hi - phi * (hi - lo), lo + phi * (hi - lo)
        if f(a) < f(b):
            hi = b
        else:
            lo = a
    return min(lengths[k], f(0.5 * (lo + hi)))


def dubins_cross_check(references: dict) -> float:
    """Largest difference between our pose-to-pose Dubins length and OMPL's [m]."""
    pairs = references.get("dubins_check") or []
    return max((abs(shortest_length(p["start"], p["goal"], qw.TURNING_RADIUS) - p["length_m"]) for p in pairs),
               default=math.nan)


def has_loop(path: np.ndarray) -> bool:
    """Whether the path crosses itself or turns a full circle anywhere."""
    turning = np.abs(np.diff(np.unwrap(path[:, 2])))
    window = max(1, int(round(2 * math.pi * qw.TURNING_RADIUS / 0.05)))
    cumulative = np.concatenate([[0.0], np.cumsum(turning)])
    full_turn = (cumulative[window:] - cumulative[:-window]).max(initial=0.0) >= 2 * math.pi - 1e-6
    return full_turn or not shapely.LineString(path[:, :2]).is_simple


def _plan(settings, world, start, goal, runs: int):
    best = math.inf
    for _ in range(runs):
        t = time.process_time()
        result = Planner(settings).plan(world, start, goal)
        best = min(best, time.process_time() - t)
    return result, best


def quality_rows(runs: int = 3) -> tuple[list, list]:
    """The quality rows and the targets judged on them (lists of dicts)."""
    references = json.loads(REFERENCES.read_text()) if REFERENCES.exists() else {}
    cases = references.get("cases", {})
    # Issue 11's targets are for the Dubins-optimised path; curvature_rows measures clothoids.
    s = PlannerSettings(continuous_curvature=False)
    rows, targets = [], []

    gaps, lattice_gaps, times = [], [], []
    for name, world, start, goal in qw.open_queries():
        result, seconds = _plan(s, world, start, goal, runs)
        optimum = free_heading_optimum(start, goal, s.vehicle.min_turning_radius)
        ompl = cases.get(name, {}).get("reference_length_m")
        gaps.append(result.length / optimum - 1)
        lattice_gaps.append(result.lattice_length / optimum - 1)
        times.append(seconds)
        rows.append({"case": name, "length_m": result.length, "lattice_length_m": result.lattice_length,
                     "reference_m": optimum, "ompl_reference_m": ompl, "gap": gaps[-1], "cpu_s": seconds})
    check = dubins_cross_check(references)
    print(f"open world, {len(gaps)} queries: median {100 * statistics.median(gaps):.2f} %, worst "
          f"{100 * max(gaps):.2f} % above the optimum (lattice path alone: median "
          f"{100 * statistics.median(lattice_gaps):.2f} %, worst {100 * max(lattice_gaps):.2f} %); CPU median "
          f"{1000 * statistics.median(times):.1f} ms; Dubins module vs OMPL: max {check:.2g} m", flush=True)
    targets += [
        {"target": "open world: median length above the optimum", "limit": "<= 0.5 %",
         "measured": round(100 * statistics.median(gaps), 3), "unit": "%", "met": statistics.median(gaps) <= 0.005},
        {"target": "open world: worst length above the optimum", "limit": "<= 2 %",
         "measured": round(100 * max(gaps), 3), "unit": "%", "met": max(gaps) <= 0.02},
        {"target": "Dubins module against OMPL's DubinsStateSpace", "limit": "<= 1e-9 m",
         "measured": float(f"{check:.3g}"), "unit": "m", "met": check <= 1e-9}]

    world, start, goal = qw.two_walls()
    result, seconds = _plan(s, world, start, goal, runs)
    ref = cases.get("two_walls", {}).get("reference_length_m")
    rows.append({"case": "two_walls", "length_m": result.length, "lattice_length_m": result.lattice_length,
                 "reference_m": ref, "gap": result.length / ref - 1 if ref else None, "cpu_s": seconds})
    print(f"two_walls: {result.length:.2f} m (lattice {result.lattice_length:.2f} m, RRT* reference {ref} m) "
          f"in {seconds:.3f} s CPU, optimising {result.optimize_time:.3f} s", flush=True)
    targets += [{"target": "two walls: length", "limit": "<= 90.0 m", "measured": round(result.length, 2),
                 "unit": "m", "met": result.length <= 90.0},
                {"target": "two walls: planning time", "limit": "<= 0.3 s", "measured": round(seconds, 3),
                 "unit": "s", "met": seconds <= 0.3}]

    worst_gap, worst_time = -math.inf, 0.0
    for name, world, start, goal in qw.real_map_queries():
        result, seconds = _plan(s, world, start, goal, runs)
        ref = cases.get(name, {}).get("reference_length_m")
        gap = result.length / ref - 1 if ref else None
        rows.append({"case": name, "length_m": result.length, "lattice_length_m": result.lattice_length,
                     "reference_m": ref, "gap": gap, "cpu_s": seconds})
        print(f"{name:40s} {result.length:7.2f} m (lattice {result.lattice_length:7.2f} m, reference "
              f"{ref if ref else '-'} m{f', {100 * gap:+.2f} %' if gap is not None else ''}) in {seconds:.3f} s",
              flush=True)
        if gap is not None:
            worst_gap = max(worst_gap, gap)
        worst_time = max(worst_time, seconds)
    measured = worst_gap > -math.inf
    targets += [{"target": "real maps: worst length above the RRT* reference", "limit": "<= 3 %",
                 "measured": round(100 * worst_gap, 2) if measured else None,
                 "unit": "%" if measured else "(no references.json)", "met": measured and worst_gap <= 0.03},
                {"target": "real maps: slowest plan", "limit": "<= 1 s", "measured": round(worst_time, 3),
                 "unit": "s", "met": worst_time <= 1.0}]

    demo = load_scenario(HERE.parent / "config" / "scenarios" / "exp2_large_area.yaml")
    result, seconds = _plan(demo.settings, demo.world, demo.start, demo.goal, runs)
    loop = has_loop(result.path)
    rows.append({"case": "demo exp2_large_area", "length_m": result.length, "lattice_length_m": result.lattice_length,
                 "reference_m": None, "gap": None, "cpu_s": seconds, "loop": loop})
    print(f"demo (exp2_large_area): {result.length:.2f} m (lattice {result.lattice_length:.2f} m), "
          f"{'a loop' if loop else 'no loop'}", flush=True)
    targets.append({"target": "demo: length, no loop", "limit": "<= 10.0 m and no loop",
                    "measured": round(result.length, 2), "unit": "m" + (" (loop)" if loop else ""),
                    "met": result.length <= 10.0 and not loop})
    return rows, targets


if __name__ == "__main__":
    for t in quality_rows(int(sys.argv[1]) if len(sys.argv) > 1 else 1)[1]:
        print(f"  [{'met' if t['met'] else 'MISSED'}] {t['target']}: {t['measured']} {t['unit']} ({t['limit']})")


def estimated_curvature(path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed curvature of every three consecutive points (circumcircle) [1/m], and the arc length
    between consecutive estimates [m]: recomputed from the published poses alone."""
    xy = path[:, :2]
    step = np.diff(xy, axis=0)
    a = np.hypot(*step[:-1].T)
    b = np.hypot(*step[1:].T)
    c = np.hypot(*(xy[2:] - xy[:-2]).T)
    cross = step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.where(np.abs(cross) > 1e-12, 2 * cross / (a * b * c), 0.0)
    return kappa, b[:-1]


def _curvature_cases():
    """(name, world, start, goal, settings) of the paper, map and field scenarios."""
    from worlds import field_100m, world_from
    cases = []
    for path in sorted((HERE.parent / "config" / "scenarios").glob("*.yaml")):
        sc = load_scenario(path)
        cases.append((sc.name, sc.world, sc.start, sc.goal, sc.settings))
    occ, g, terrain, start, goal = field_100m()
    cases.append(("field_100m", world_from(occ, g, terrain), start, goal, PlannerSettings(max_planning_time=60.0)))
    return cases


def curvature_rows(runs: int = 3) -> tuple[list, list, list]:
    """Continuous-curvature paths against the Dubins-optimised ones: rows, targets, sigma sweep."""
    import dataclasses
    rows, worst_len, worst_time, worst_jump, fallbacks = [], 0.0, 0.0, 0.0, []
    cases = _curvature_cases()
    for name, world, start, goal, settings in cases:
        dubins, t_dubins = _plan(dataclasses.replace(settings, continuous_curvature=False), world, start, goal, runs)
        cc, t_cc = _plan(settings, world, start, goal, runs)
        sigma = settings.vehicle.curvature_rate
        kappa, ds = estimated_curvature(cc.path)
        jump = float(np.abs(np.diff(kappa)).max(initial=0.0))
        excess = float((np.abs(np.diff(kappa)) - sigma * ds).max(initial=0.0))
        rows.append({"case": name, "dubins_length_m": dubins.length, "cc_length_m": cc.length,
                     "ratio": cc.length / dubins.length, "dubins_cpu_s": t_dubins, "cc_cpu_s": t_cc,
                     "time_ratio": t_cc / t_dubins, "continuous": cc.continuous_curvature, "note": cc.curvature_note,
                     "max_kappa_jump": jump, "max_excess_over_sigma_ds": excess})
        print(f"{name:24s} Dubins {dubins.length:8.2f} m, CC {cc.length:8.2f} m ({100 * (cc.length / dubins.length - 1):+.2f} %),"
              f" time x{t_cc / t_dubins:.2f}, max |dkappa| {jump:.3f} 1/m per sample (sigma ds {sigma * ds.max(initial=0):.3f})"
              f"{'' if cc.continuous_curvature else ' NOT CC: ' + cc.curvature_note}", flush=True)
        if cc.continuous_curvature:
            worst_len = max(worst_len, cc.length / dubins.length - 1)
            worst_time = max(worst_time, t_cc / t_dubins)
            worst_jump = max(worst_jump, excess)
        else:
            fallbacks.append(name)
    targets = [
        {"target": "continuous curvature: longest CC path above the Dubins-optimised one", "limit": "<= 3 %",
         "measured": round(100 * worst_len, 2), "unit": "%", "met": worst_len <= 0.03},
        {"target": "continuous curvature: planning time against the same plan without it", "limit": "<= 1.3 x",
         "measured": round(worst_time, 2), "unit": "x", "met": worst_time <= 1.3},
        {"target": "continuous curvature: |dkappa| between samples beyond sigma_max x ds", "limit": "<= 0.087 1/m "
         "(the validator's tolerance 0.05 / rho)", "measured": round(worst_jump, 4), "unit": "1/m",
         "met": worst_jump <= 0.05 / PlannerSettings().vehicle.min_turning_radius},
        {"target": "continuous curvature: scenarios left Dubins (no collision-free CC path)", "limit": "reported",
         "measured": len(fallbacks), "unit": ", ".join(fallbacks), "met": True}]
    sweep = []
    for sigma in (1.0, 2.0, 5.0, PlannerSettings().vehicle.curvature_rate, 20.0, 50.0):
        ratios = []
        for name, world, start, goal, settings in cases:
            if name == "field_100m":
                continue
            vehicle = dataclasses.replace(settings.vehicle, max_curvature_rate=sigma)
            d, _ = _plan(dataclasses.replace(settings, continuous_curvature=False), world, start, goal, 1)
            c, _ = _plan(dataclasses.replace(settings, vehicle=vehicle), world, start, goal, 1)
            if c.continuous_curvature:
                ratios.append(c.length / d.length - 1)
        sweep.append({"sigma_max": sigma, "median_pct": 100 * statistics.median(ratios),
                      "worst_pct": 100 * max(ratios), "cc_cases": len(ratios), "cases": len(cases) - 1})
        print(f"sigma_max {sigma:6.2f} 1/m^2: CC length median {sweep[-1]['median_pct']:+.2f} %, worst "
              f"{sweep[-1]['worst_pct']:+.2f} % over {len(ratios)}/{len(cases) - 1} scenarios", flush=True)
    return rows, targets, sweep
