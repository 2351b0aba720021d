"""Benchmark worlds generated from a fixed seed (no binary maps in the repository)."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from terrain_planner.grids import GridGeometry
from terrain_planner.terrain import CostGrid, TerrainModel, TerrainRegion
from terrain_planner.world import OccupancyGrid, World


def field_100m(seed: int = 2026, as_grid: bool = False):
    """100 x 100 m at 0.1 m: scattered obstacles, a long wall with one gap, ~30 terrain polygons.

    Returns
    -------
    tuple
        (occupancy values (1000, 1000) int8, GridGeometry, TerrainModel, start, goal)
    """
    rng = np.random.default_rng(seed)
    res, n = 0.1, 1000
    geometry = GridGeometry(n, n, res, (0.0, 0.0))
    occ = np.zeros((n, n), dtype=np.int8)
    for _ in range(40):
        cx, cy = rng.integers(50, 950, 2)
        w, h = rng.integers(5, 30, 2)
        occ[cy:cy + h, cx:cx + w] = 100
    occ[0:620, 500:510] = 100        # the wall at x = 50 m, open from y = 62 m ...
    occ[680:1000, 500:510] = 100     # ... to 68 m
    occ[0:60, 0:60] = 0              # keep start and goal corners clear
    occ[940:1000, 940:1000] = 0
    regions = []
    for k in range(30):
        cx, cy = rng.uniform(5, 95, 2)
        r = rng.uniform(2, 6)
        angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
        radii = r * rng.uniform(0.6, 1.0, 7)
        poly = Polygon(np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)]))
        regions.append(TerrainRegion(poly, float(rng.uniform(1.5, 5.0)), f"patch {k}"))
    if as_grid:
        xs = (np.arange(n) + 0.5) * res
        costs = TerrainModel(regions).cost_on_grid(xs, xs)
        terrain = TerrainModel([], CostGrid(costs.astype(np.float32), geometry))
    else:
        terrain = TerrainModel(regions)
    return occ, geometry, terrain, (3.0, 3.0, 0.0), (97.0, 97.0)


def aisle_warehouse(side: float = 200.0, res: float = 0.05):
    """A ``side`` x ``side`` m warehouse at ``res`` m: racks 1.2 m deep in rows 4 m apart (2.8 m
    aisles), 40 m long with 4 m cross aisles between them, a 6 m clear border; no terrain.  The
    start in one corner, the goal in the opposite one.

    Returns
    -------
    tuple
        (occupancy values (n, n) int8, GridGeometry, TerrainModel, start, goal), n = side / res.
    """
    n = int(round(side / res))
    cells = lambda metres: int(round(metres / res))  # noqa: E731
    geometry = GridGeometry(n, n, res, (0.0, 0.0))
    occ = np.zeros((n, n), dtype=np.int8)
    border, depth, pitch, length, cross = 6.0, 1.2, 4.0, 40.0, 4.0
    y = border
    while y + depth < side - border:
        x = border
        while x + length <= side - border:
            occ[cells(y):cells(y + depth), cells(x):cells(x + length)] = 100
            x += length + cross
        y += pitch
    return occ, geometry, TerrainModel(), (2.0, 2.0, 0.0), (side - 2.0, side - 2.0)


def terrain_field(side: float, res: float = 0.05, seed: int = 2019):
    """A ``side`` x ``side`` m field at ``res`` m: scattered obstacles and terrain polygons, at the
    density of ``field_100m`` whatever the size, and two walls across it with one gap each (near the
    top in the first, near the bottom in the second), so the path winds.  Built with numpy slices
    (a quarter of a second for 64M cells).

    Parameters
    ----------
    side : float
        Length of the square's side [m].
    res : float
        Cell size [m].
    seed : int

    Returns
    -------
    tuple
        (occupancy values (n, n) int8, GridGeometry, TerrainModel, start, goal), n = side / res.
    """
    rng = np.random.default_rng(seed)
    n = int(round(side / res))
    cells = lambda metres: int(round(metres / res))  # noqa: E731
    geometry = GridGeometry(n, n, res, (0.0, 0.0))
    occ = np.zeros((n, n), dtype=np.int8)
    area = (side / 100.0) ** 2                   # in field_100m's: 40 obstacles, 30 patches each
    for _ in range(int(40 * area)):
        x, y = rng.uniform(2.5, side - 2.5, 2)
        w, h = rng.uniform(0.5, 3.0, 2)
        occ[cells(y):cells(y + h), cells(x):cells(x + w)] = 100
    thick, gap = cells(0.5), cells(6.0)
    for fraction, gap_at in ((1 / 3, 0.85), (2 / 3, 0.15)):
        x, y = cells(side * fraction), cells(side * gap_at)
        occ[:, x:x + thick] = 100
        occ[y - gap // 2:y + gap // 2, x:x + thick] = 0
    corner = cells(6.0)                          # start and goal corners clear
    occ[:corner, :corner] = 0
    occ[-corner:, -corner:] = 0
    regions = []
    for k in range(int(30 * area)):
        cx, cy = rng.uniform(5, side - 5, 2)
        r = rng.uniform(2, 6)
        angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
        radii = r * rng.uniform(0.6, 1.0, 7)
        poly = Polygon(np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)]))
        regions.append(TerrainRegion(poly, float(rng.uniform(1.5, 5.0)), f"patch {k}"))
    return occ, geometry, TerrainModel(regions), (3.0, 3.0, 0.0), (side - 3.0, side - 3.0)


def field_200m():
    """200 x 200 m at 0.05 m (16M cells): :func:`terrain_field`, the world of issue 19's 16M-cell row."""
    return terrain_field(200.0)


def maze_50m(seed: int = 7, corridor: float = 1.3, wall: float = 0.3):
    """50 x 50 m at 0.05 m: a grid maze of ``corridor`` wide passages between ``wall`` thick walls [m]."""
    rng = np.random.default_rng(seed)
    res, n = 0.05, 1000
    cell = corridor + wall
    cells = int(50 // cell)
    occ = np.full((n, n), 100, dtype=np.int8)

    def carve(x0, y0, x1, y1):
        occ[int(y0 / res):int(np.ceil(y1 / res)), int(x0 / res):int(np.ceil(x1 / res))] = 0

    seen = np.zeros((cells, cells), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    while stack:                                  # depth-first maze
        cx, cy = stack[-1]
        x0, y0 = cx * cell + wall, cy * cell + wall
        carve(x0, y0, x0 + cell - wall, y0 + cell - wall)
        options = [(cx + dx, cy + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= cx + dx < cells and 0 <= cy + dy < cells and not seen[cy + dy, cx + dx]]
        if not options:
            stack.pop()
            continue
        nx, ny = options[rng.integers(len(options))]
        seen[ny, nx] = True
        ax0, ay0 = min(cx, nx) * cell + wall, min(cy, ny) * cell + wall
        carve(ax0, ay0, max(cx, nx) * cell + cell, max(cy, ny) * cell + cell)
        stack.append((nx, ny))
    geometry = GridGeometry(n, n, res, (0.0, 0.0))
    half = cell / 2 + wall / 2
    # The robot stands 22.5 degrees off the corridors' axis: the i = 1 lattice (headings 22.5 + k 90
    # degrees) cannot follow a corridor, so the planner has to refine.
    start = (half, half, math.pi / 8)
    return occ, geometry, TerrainModel(), start, ((cells - 1) * cell + half, (cells - 1) * cell + half)


def world_from(occ, geometry, terrain) -> World:
    return World(None, occupancy=OccupancyGrid(occ, geometry), terrain=terrain)
