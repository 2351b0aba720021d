"""``make bench``: time the planner on the paper's scenarios and on large generated maps.

Each case runs once to warm up, then ``--runs`` times; the table and
bench/results/latest.{json,md} give min / median / max total planning time
(conversion included for map cases), its parts, and the process's peak memory.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from worlds import field_100m, maze_50m, world_from  # noqa: E402

from terrain_planner.planner import Planner, PlannerSettings  # noqa: E402
from terrain_planner.scenario import load_scenario  # noqa: E402

SCENARIOS = sorted((HERE.parent / "config" / "scenarios").glob("*.yaml"))


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def timed(case, runs):
    case()  # warm-up
    rows = [case() for _ in range(runs)]
    totals = [r["total_s"] for r in rows]
    out = dict(rows[len(rows) // 2])
    out.update(runs=runs, total_s=statistics.median(totals), total_min_s=min(totals), total_max_s=max(totals),
               peak_rss_mb=round(peak_rss_mb(), 1))
    return out


def row(name, heuristic, result, convert_s, total_s):
    return {"scenario": name, "heuristic": heuristic, "convert_s": convert_s,
            "heuristic_s": result.heuristic_time, "search_s": result.search_time, "total_s": total_s,
            "explored_states": result.explored_states, "generated_states": result.generated_states,
            "expansions_per_s": result.explored_states / max(result.search_time, 1e-9),
            "length_m": result.length, "cost": result.cost, "resolution": result.resolution}


def scenario_case(path, heuristic):
    scenario = load_scenario(path).with_settings(heuristic=heuristic)

    def case():
        started = time.perf_counter()
        r = Planner(scenario.settings).plan(scenario.world, scenario.start, scenario.goal)
        return row(scenario.name, heuristic, r, 0.0, time.perf_counter() - started)
    return case


def map_case(name, make, settings, warm=False):
    occ, geometry, terrain, start, goal = make()

    def case():
        started = time.perf_counter()
        world = world_from(occ, geometry, terrain)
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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    big = PlannerSettings(max_planning_time=60.0, max_resolution=6)
    cases = [(p.stem, h, scenario_case(p, h)) for p in SCENARIOS for h in ("dubins", "none")]
    cases += [("field_100m", "dubins", map_case("field_100m", field_100m, big)),
              ("field_100m_grid", "dubins", map_case("field_100m_grid", lambda: field_100m(as_grid=True), big)),
              ("field_100m_warm_replan", "dubins", map_case("field_100m_warm_replan", field_100m, big, warm=True)),
              ("maze_50m", "dubins", map_case("maze_50m", maze_50m, big))]
    rows = []
    for name, heuristic, case in cases:
        rows.append(timed(case, args.runs))
        r = rows[-1]
        print(f"{name:24s} {heuristic:8s} total {r['total_s']*1000:8.1f} ms (min {r['total_min_s']*1000:.1f}, "
              f"max {r['total_max_s']*1000:.1f}) convert {r['convert_s']*1000:6.1f} heur {r['heuristic_s']*1000:7.1f} "
              f"search {r['search_s']*1000:8.1f} explored {r['explored_states']:6d} i={r['resolution']} "
              f"len {r['length_m']:7.2f} rss {r['peak_rss_mb']:.0f} MB", flush=True)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=HERE).stdout.strip()
    except OSError:
        commit = ""
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor()) if Path("/proc/cpuinfo").exists() else ""
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    meta = {"commit": commit, "cpu": cpu, "python": platform.python_version(), "runs": args.runs}
    (out / "latest.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=1))
    keys = ["scenario", "heuristic", "total_s", "total_min_s", "total_max_s", "convert_s", "heuristic_s", "search_s",
            "explored_states", "expansions_per_s", "length_m", "cost", "resolution", "peak_rss_mb"]
    lines = [f"commit {commit}, CPU {cpu}", "", "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        lines.append("| " + " | ".join(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + " |")
    (out / "latest.md").write_text("\n".join(lines) + "\n")
    print(f"\nwrote {out / 'latest.json'} and {out / 'latest.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
