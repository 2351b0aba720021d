"""The scale table of ``make bench`` (issue 19): how time and memory grow with the map.

One fresh process per map size (:func:`worlds.terrain_field`, sides 50, 100, 200 and 400 m at
0.05 m: 1M to 64M cells), so that one size's memory does not count in another's peak.  Each process
compiles or loads the kernels, then builds the world and plans it ``runs`` times (a new World and
Planner each time, so every run is cold) and reports the fastest run's stages from its PlanResult
(heuristic, search, optimisation, the rest), the states explored and its peak resident memory from
the end of the warm-up to the end of the first plan (Linux's VmHWM, reset after the warm-up: numba's
compiler can take more than a map).  A
size that runs out of its planning budget (``TIME_LIMIT``) or its memory (``MEMORY_LIMIT_MB``) is
recorded as skipped, with the reason.

``python bench/scale.py`` runs the table alone and writes bench/results/scale.png; ``bench/run.py``
runs it with ``--only scale`` and by default.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: Map sides [m] and cell size [m] of the table.
SIDES = (50.0, 100.0, 200.0, 400.0)
RESOLUTION = 0.05
#: A size whose plan needs more than this is skipped [s] (the planner's own budget: PlanningTimeout).
TIME_LIMIT = 60.0
#: A size whose process grows beyond this is stopped and skipped [MB] (or 60 % of the memory
#: available when the run starts, if less: other work shares the machine).
MEMORY_LIMIT_MB = 6000.0


def _status_mb(field: str) -> float | None:
    """A memory line of /proc/self/status [MB] (VmRSS: now, VmHWM: the peak), None off Linux."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return None


def _reset_peak() -> bool:
    """Start VmHWM again from the current resident size (Linux >= 4.0), so that the warm-up's peak
    (numba's compiler, when the cache is cold) does not count as the map's; False if it cannot."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def _peak_mb() -> float:
    """Peak resident memory [MB]: since the last reset when there was one, else of the process."""
    peak = _status_mb("VmHWM")
    return peak if peak is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def child(side: float, runs: int, kind: str = "field") -> dict:
    """In the fresh process: warm up, then ``runs`` cold plans of the ``side`` m world (``field``:
    :func:`worlds.terrain_field`; ``aisle``: :func:`worlds.aisle_warehouse`); the fastest."""
    sys.path.insert(0, str(HERE))
    from worlds import aisle_warehouse, terrain_field, world_from

    make = {"field": terrain_field, "aisle": aisle_warehouse}[kind]

    from terrain_planner import kernels
    from terrain_planner.errors import PlannerError
    from terrain_planner.planner import Planner
    from terrain_planner.settings import PlannerSettings

    warm_up = kernels.warm_up()
    warm_up_peak = _peak_mb()
    reset = _reset_peak()
    out = {"world": kind, "side_m": side, "resolution_m": RESOLUTION, "warm_up_s": warm_up, "warm_up_peak_mb": warm_up_peak,
           "base_rss_mb": _status_mb("VmRSS") or warm_up_peak, "peak_includes_warm_up": not reset, "runs": runs}
    settings = PlannerSettings(max_planning_time=TIME_LIMIT, max_resolution=6)
    best, peak = None, None
    try:
        for _ in range(runs):
            started = time.perf_counter()
            occ, geometry, terrain, start, goal = make(side, RESOLUTION)
            world = world_from(occ, geometry, terrain)
            world_s = time.perf_counter() - started
            r = Planner(settings).plan(world, start, goal)
            # The first plan's peak: later runs' freed memory stays with the process and adds up.
            peak = _peak_mb() if peak is None else peak
            if best is None or r.planning_time < best[0].planning_time:
                best = (r, world_s)
            del occ, world, terrain, r
    except MemoryError as exc:
        return {**out, "cells": int(round(side / RESOLUTION)) ** 2, "peak_rss_mb": _peak_mb(),
                "skipped": f"out of memory: {exc}"}
    except PlannerError as exc:
        return {**out, "cells": int(round(side / RESOLUTION)) ** 2, "peak_rss_mb": _peak_mb(),
                "skipped": f"{exc.status}: {exc}"}
    r, world_s = best
    found = [lv for lv in r.levels if lv["found"]]
    search = sum(lv["search_time"] for lv in found)
    other = r.planning_time - r.heuristic_time - r.search_time - r.optimize_time
    return {**out, "cells": int(geometry.width * geometry.height), "world_s": world_s,
            "planning_s": r.planning_time, "heuristic_s": r.heuristic_time, "search_s": r.search_time,
            "optimize_s": r.optimize_time, "other_s": other, "explored_states": r.explored_states,
            "generated_states": r.generated_states, "resolution": r.resolution, "length_m": r.length, "cost": r.cost,
            "expansions_per_s": sum(lv["explored"] for lv in found) / max(search, 1e-9), "peak_rss_mb": peak,
            "peak_rss_all_runs_mb": _peak_mb()}


def _rss_mb(pid: int) -> float:
    """Resident memory of a live process [MB] (0 when it has just ended)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return 0.0


def _available_mb() -> float:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return float("inf")


def run_watched(command: list, seconds: float, memory_mb: float) -> tuple[int | None, str, str, str]:
    """Run ``command``; stop it past ``seconds`` of wall time or ``memory_mb`` of resident memory.

    Returns
    -------
    tuple
        (exit code or None when stopped, stdout, stderr, why it was stopped or '').
    """
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(command, stdout=out, stderr=err, text=True)
        started, reason = time.monotonic(), ""
        while proc.poll() is None:
            rss = _rss_mb(proc.pid)
            if rss > memory_mb:
                reason = f"needed more than {memory_mb:.0f} MB of memory (stopped at {rss:.0f} MB)"
            elif time.monotonic() - started > seconds:
                reason = f"did not finish in {seconds:.0f} s (wall clock, warm-up and map building included)"
            if reason:
                proc.kill()
                proc.wait()
                break
            time.sleep(0.05)
        out.seek(0)
        err.seek(0)
        return (None if reason else proc.returncode), out.read(), err.read(), reason


#: Issue 19's memory case besides the field: the 200 m aisle warehouse (16M cells).
AISLE_SIDES = (200.0,)


def scale_rows(runs: int = 1, sides=SIDES, aisle_sides=AISLE_SIDES) -> list[dict]:
    """One row per map side (the terrain field, then the aisle warehouse), each from its own
    process; a size that does not fit is a row with ``skipped`` (the reason)."""
    from terrain_planner import kernels

    kernels.warm_up()   # a stale cache is compiled and saved once here, not in every child
    rows = []
    for kind, side in [("field", side) for side in sides] + [("aisle", side) for side in aisle_sides]:
        memory = min(MEMORY_LIMIT_MB, 0.6 * _available_mb())
        wall = 300.0 + runs * (TIME_LIMIT + 30.0)   # a cold compile, map building, then each run's budget
        code, stdout, stderr, reason = run_watched(
            [sys.executable, str(Path(__file__).resolve()), "--child", str(side), "--runs", str(runs),
             "--world", kind], wall, memory)
        cells = int(round(side / RESOLUTION)) ** 2
        if reason:
            r = {"world": kind, "side_m": side, "cells": cells, "skipped": reason}
        elif code != 0:
            last = (stderr.strip().splitlines() or ["no output"])[-1]
            r = {"world": kind, "side_m": side, "cells": cells,
                 "skipped": f"the process failed (exit {code}): {last[:300]}"}
        else:
            r = json.loads(stdout.strip().splitlines()[-1])
        rows.append(r)
        print(describe(r), flush=True)
    return rows


def describe(r: dict) -> str:
    """One printed line of the table."""
    head = f"scale {r.get('world', 'field'):5s} {r['side_m']:5.0f} m ({r['cells'] / 1e6:5.1f}M cells)"
    if "skipped" in r:
        return f"{head}: skipped: {r['skipped']}"
    return (f"{head}: planning {r['planning_s']:6.3f} s (heuristic {r['heuristic_s']:.3f}, search {r['search_s']:.3f}, "
            f"optimise {r['optimize_s']:.3f}, other {r['other_s']:.3f}), explored {r['explored_states']}, "
            f"{r['expansions_per_s']:,.0f} expansions/s, i={r['resolution']}, peak {r['peak_rss_mb']:.0f} MB "
            f"(after the warm-up {r['base_rss_mb']:.0f} MB), world {r['world_s']:.2f} s")


def markdown(rows: list[dict]) -> list[str]:
    """The table for latest.md."""
    lines = ["| world | side m | cells | explored | expansions/s | planning s | heuristic s | search s | optimise s | "
             "other s | i | peak MB | after warm-up MB |", "|" + "---|" * 13]
    for r in rows:
        if "skipped" in r:
            lines.append(f"| {r.get('world', 'field')} | {r['side_m']:.0f} | {r['cells']:,} | skipped: {r['skipped']} |"
                         + " |" * 9)
            continue
        lines.append(f"| {r.get('world', 'field')} | {r['side_m']:.0f} | {r['cells']:,} | {r['explored_states']:,} | "
                     f"{r['expansions_per_s']:,.0f} | "
                     f"{r['planning_s']:.3f} | {r['heuristic_s']:.3f} | {r['search_s']:.3f} | {r['optimize_s']:.3f} | "
                     f"{r['other_s']:.3f} | {r['resolution']} | {r['peak_rss_mb']:.0f} | {r['base_rss_mb']:.0f} |")
    return lines


def plot(rows: list[dict], path: Path) -> None:
    """Log-log: time per stage and peak memory against the number of cells."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [r for r in rows if "skipped" not in r and r.get("world", "field") == "field"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    if done:
        cells = [r["cells"] for r in done]
        for key, label in (("planning_s", "planning (all)"), ("heuristic_s", "heuristic"), ("search_s", "search"),
                           ("optimize_s", "optimisation"), ("other_s", "the rest")):
            left.loglog(cells, [max(r[key], 1e-4) for r in done], "o-", label=label)
        first = done[0]
        left.loglog(cells, [first["planning_s"] * c / first["cells"] for c in cells], "k:",
                    label="proportional to cells")
        right.loglog(cells, [r["peak_rss_mb"] for r in done], "o-", label="peak")
        right.loglog(cells, [r["base_rss_mb"] for r in done], "s--", label="after the warm-up, before the map")
    skipped = [f"{r['side_m']:.0f} m skipped: {r['skipped'][:60]}" for r in rows if "skipped" in r]
    left.set(xlabel="map cells (0.05 m)", ylabel="time [s]", title="Planning time per stage (fastest run)")
    right.set(xlabel="map cells (0.05 m)", ylabel="resident memory [MB]", title="Peak memory, one process per size")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        if done:
            ax.legend(fontsize=8)
    if skipped:
        fig.text(0.01, 0.01, "; ".join(skipped), fontsize=7)
    fig.tight_layout(rect=(0, 0.04 if skipped else 0, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=1, help="cold plans per size; the fastest is reported")
    parser.add_argument("--child", type=float, metavar="SIDE", help=argparse.SUPPRESS)
    parser.add_argument("--world", choices=("field", "aisle"), default="field", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(child(args.child, args.runs, args.world)))
        return 0
    rows = scale_rows(args.runs)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "scale.json").write_text(json.dumps(rows, indent=1))
    plot(rows, out / "scale.png")
    print("\n".join(markdown(rows)))
    print(f"\nwrote {out / 'scale.json'} and {out / 'scale.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
