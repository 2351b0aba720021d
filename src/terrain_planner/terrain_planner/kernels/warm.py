"""Tiny plans that reach every compiled kernel with the argument types real plans give it.

A kernel is compiled (or loaded from the cache) for each set of argument types it is called
with; these worlds give the ones the planner uses: a map raster and obstacle polygons, polygon
terrain and float32 and float64 cost grids, a point robot and a footprint that reverses, the
integral and the paper's cost model.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from shapely.geometry import box

from ..grids import GridGeometry
from ..planner import Planner
from ..settings import PlannerSettings
from ..terrain import CostGrid, TerrainModel, TerrainRegion
from ..vehicle import VehicleParams
from ..world import OccupancyGrid, World

#: The TXT-1's outline [m] (rear axle at the origin), for the footprint plan.
_FOOTPRINT = ((-0.1, -0.15), (0.45, -0.15), (0.45, 0.15), (-0.1, 0.15))


def plan_tiny_worlds() -> None:
    """Plan on a 6 x 6 m world in each way the kernels are called (about 0.2 s once compiled)."""
    geometry = GridGeometry(60, 60, 0.1, (0.0, 0.0))
    occupancy = np.zeros((60, 60), dtype=np.int8)
    occupancy[20:40, 28:32] = 100
    grid32 = CostGrid(np.full((30, 30), 2.0, dtype=np.float32), GridGeometry(30, 30, 0.1, (3.0, 0.0)))
    grid64 = CostGrid(np.full((30, 30), 1.5), GridGeometry(30, 30, 0.1, (0.0, 3.0)))
    terrain = TerrainModel([TerrainRegion(box(1.0, 1.0, 2.5, 2.5), 3.0, "mud")], [grid32, grid64])
    worlds = [World(None, occupancy=OccupancyGrid(occupancy, geometry), terrain=terrain),
              World((0.0, 0.0, 6.0, 6.0), [box(2.8, 2.0, 3.2, 4.0)], terrain=terrain)]
    # No time limit: a slow computer's cold compile may take minutes, inside these plans' budgets.
    base = PlannerSettings(max_planning_time=1e9, max_resolution=2)
    settings = [base, dataclasses.replace(base, paper_mode=True), dataclasses.replace(base, cost_model="paper_eq5"),
                dataclasses.replace(base, motion_model="reeds_shepp", vehicle=VehicleParams(footprint=_FOOTPRINT))]
    # Each kernel's argument types come from the world and the settings together: a map and
    # polygons, the point robot and the footprint, the integral and the paper's cost.
    for world, s in ((worlds[0], settings[0]), (worlds[0], settings[2]), (worlds[1], settings[1]),
                     (worlds[1], settings[3])):
        Planner(s).plan(world, (0.8, 0.8, 0.0), (5.2, 5.2))
