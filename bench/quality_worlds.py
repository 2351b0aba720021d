"""The bench's path-quality cases: worlds, starts and goal points whose best path length is known.

Plain project Python (numpy, shapely, the planner's own World and scenario loader): the bench
imports it, and so does bench/ompl_reference.py, which computes the reference lengths of these
cases with OMPL once and writes them to bench/references.json.  Every goal here is a point with a
free final heading.  Lengths in m, angles in rad.

Cases
-----
two_walls
    40 x 40 m, two 1 m thick walls to slalom round; polygons only, no inflation.
open_queries
    Seeded random start poses and goal points in an empty 30 x 30 m world, at least
    ``OPEN_MARGIN`` from its edges: the optimum is the free-heading Dubins distance.
real_map_queries
    The depot and warehouse scenarios with their speed masks removed (length only), every query.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml
from shapely.geometry import box

from terrain_planner.scenario import scenario_from_dict
from terrain_planner.vehicle import VehicleParams
from terrain_planner.world import World

ROOT = Path(__file__).resolve().parent.parent
SCENARIO_DIR = ROOT / "config" / "scenarios"

#: The TXT-1's minimum turning radius rho = L / tan(phi_max) = 0.33 / tan(pi/6) [m].
TURNING_RADIUS = VehicleParams(velocity=1.0, wheelbase=0.33, max_steer=math.pi / 6).min_turning_radius

#: Size of the open world [m] and the distance every open query keeps from its edges [m].
OPEN_SIZE = 30.0
OPEN_MARGIN = 3.0
OPEN_SEED = 2026

#: Scenario files of the real-map cases, relative to config/scenarios.
REAL_MAP_FILES = ("depot_speed.yaml", "warehouse_speed.yaml")


def two_walls():
    """40 x 40 m with two 1 m walls, (12, 0)-(13, 30) and (26, 10)-(27, 40).

    Returns
    -------
    tuple
        (World, start (x, y, theta), goal point (x, y)); free final heading.
    """
    world = World((0.0, 0.0, 40.0, 40.0), [box(12.0, 0.0, 13.0, 30.0), box(26.0, 10.0, 27.0, 40.0)])
    return world, (2.0, 2.0, 0.0), (38.0, 38.0)


def open_queries(n: int = 20, seed: int = OPEN_SEED):
    """``n`` seeded random queries in an empty ``OPEN_SIZE`` square world.

    Start positions and goal points are uniform in the square shrunk by ``OPEN_MARGIN`` on every
    side, start headings uniform in [-pi, pi).  The same seed always gives the same queries.

    Returns
    -------
    list of tuple
        (name, World, start (x, y, theta), goal point (x, y)); one World shared by all.
    """
    world = World((0.0, 0.0, OPEN_SIZE, OPEN_SIZE))
    rng = np.random.default_rng(seed)
    lo, hi = OPEN_MARGIN, OPEN_SIZE - OPEN_MARGIN
    out = []
    for k in range(n):
        sx, sy, gx, gy = (round(float(v), 4) for v in rng.uniform(lo, hi, 4))
        theta = round(float(rng.uniform(-math.pi, math.pi)), 6)
        out.append((f"open_{k:02d}", world, (sx, sy, theta), (gx, gy)))
    return out


def load_without_mask(path) -> "Scenario":  # noqa: F821 (terrain_planner.scenario.Scenario)
    """A scenario file loaded with its ``terrain_mask`` (and any terrain polygons) removed.

    Occupancy, map options (threshold, unknown cells, inflation), bounds and obstacles are the
    file's own, so the world's free space is the scenario's; only the speed costs are gone.
    """
    path = Path(path)
    data = yaml.safe_load(path.read_text())
    for key in ("terrain_mask", "terrain", "default_cost"):
        data.pop(key, None)
    return scenario_from_dict(data, path.parent, path)


def real_map_queries(files=REAL_MAP_FILES):
    """Every query of the depot and warehouse scenarios, on their maps without the speed mask.

    Returns
    -------
    list of tuple
        (name ``scenario/query``, World, start (x, y, theta), goal point (x, y)); one World per file.
    """
    out = []
    for name in files:
        scenario = load_without_mask(SCENARIO_DIR / name)
        for q in scenario.queries:
            out.append((f"{scenario.name}/{q.name}", scenario.world, tuple(q.start), tuple(q.goal[:2])))
    return out
