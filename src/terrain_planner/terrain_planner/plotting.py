"""Figures drawn like the paper's: terrain grey (darker = costlier), obstacles
black, explored arcs blue, the path as yellow squares, the start as a pink
triangle pointing along its heading, the goal region as a green rectangle.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch, Rectangle  # noqa: E402


def plot_plan(path, world, start, goal, result=None, goal_half_width=None, title=None,
              max_arcs: int = 20000) -> str:
    """Draw a world and, if given, a plan into a PNG file.

    Parameters
    ----------
    path : str or pathlib.Path
        Output PNG.
    world : World
    start : sequence of float
        (x [m], y [m], theta [rad]).
    goal : sequence of float
        (x [m], y [m], ...).
    result : PlanResult, optional
    goal_half_width : float, optional
        Goal region half-width [m]; defaults to the result's (without a result,
        to the default settings' at level 1).
    title : str, optional
    max_arcs : int
        Most explored arcs drawn (an even subsample beyond).

    Returns
    -------
    str
        The file written.
    """
    xmin, ymin, xmax, ymax = world.bounds
    width = 8.0
    height = max(2.5, width * (ymax - ymin) / (xmax - xmin))
    profile = result is not None and result.curvature is not None and len(result.path) > 1
    if profile:  # the curvature profile kappa(s) under the map: where a Dubins path jumps, a CC path ramps
        fig, (ax, kax) = plt.subplots(2, 1, figsize=(width, height + 2.0),
                                      gridspec_kw={"height_ratios": [height, 2.0]})
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(result.path[:, :2], axis=0).T))])
        if result.continuous_curvature:
            kax.plot(s, result.curvature, color="crimson", lw=1.0)
        else:  # piecewise constant: each point carries the curvature of what follows it
            kax.step(s, result.curvature, where="post", color="crimson", lw=1.0)
        kax.axhline(1 / result.rho, color="grey", lw=0.6, ls=":")
        kax.axhline(-1 / result.rho, color="grey", lw=0.6, ls=":")
        kind = "continuous" if result.continuous_curvature else "jumps at arc/straight junctions"
        kax.set_title(f"curvature along the path ({kind})", fontsize=8)
        kax.set_xlabel("s [m]")
        kax.set_ylabel("kappa [1/m]")
        kax.set_xlim(0, s[-1])
    else:
        fig, ax = plt.subplots(figsize=(width, height))
    _draw_world(ax, world)
    if result is not None:
        arcs = result.explored_arcs()
        if len(arcs) > max_arcs:
            arcs = arcs[np.linspace(0, len(arcs) - 1, max_arcs).astype(int)]
        ax.add_collection(LineCollection(arcs, colors="tab:blue", linewidths=0.5, alpha=0.7, zorder=3))
        lattice = result.lattice_path
        if lattice is not None and not np.array_equal(lattice, result.path):
            ax.plot(lattice[:, 0], lattice[:, 1], color="goldenrod", lw=1.0, ls="--", zorder=4,
                    label=f"lattice {result.lattice_length:.2f} m")
            ax.plot(result.path[:, 0], result.path[:, 1], color="crimson", lw=1.6, zorder=4,
                    label=f"optimised {result.length:.2f} m")
            ax.legend(loc="upper right", fontsize=7)
        else:
            ax.plot(result.path[:, 0], result.path[:, 1], color="goldenrod", lw=1.0, zorder=4)
        ax.scatter(result.states[:, 0], result.states[:, 1], marker="s", s=22, c="yellow",
                   edgecolors="black", linewidths=0.4, zorder=5)
        _draw_reverse(ax, result)
    if goal_half_width is not None:
        half = goal_half_width
    else:
        from .settings import PlannerSettings
        half = result.goal_half_width if result is not None else PlannerSettings().goal_half_width()
    ax.add_patch(Rectangle((goal[0] - half, goal[1] - half), 2 * half, 2 * half, fill=False,
                           edgecolor="green", lw=2, zorder=6))
    x, y, theta = start[:3]
    size = 0.25 * max(1.0, (xmax - xmin) / 12)
    tri = np.array([[x + size * math.cos(theta), y + size * math.sin(theta)],
                    [x + 0.6 * size * math.cos(theta + 2.5), y + 0.6 * size * math.sin(theta + 2.5)],
                    [x + 0.6 * size * math.cos(theta - 2.5), y + 0.6 * size * math.sin(theta - 2.5)]])
    ax.add_patch(PolygonPatch(tri, closed=True, color="hotpink", zorder=7))
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def _draw_reverse(ax, result) -> None:
    """Reverse segments in blue over the path, cusps as dots, and the footprint at a few poses."""
    if result.directions is not None and (result.directions < 0).any():
        back = result.directions[:-1] < 0
        segments = np.stack([result.path[:-1, :2], result.path[1:, :2]], axis=1)[back]
        ax.add_collection(LineCollection(segments, colors="navy", linewidths=2.4, zorder=5,
                                         label=f"reverse {result.reverse_length:.2f} m"))
        cusps = np.flatnonzero(np.diff(result.directions[:-1]) != 0) + 1
        ax.scatter(result.path[cusps, 0], result.path[cusps, 1], s=26, c="white", edgecolors="navy", zorder=6,
                   label=f"{len(cusps)} cusps")
        ax.legend(loc="upper right", fontsize=7)
    if result.footprint:
        outline = np.asarray(result.footprint + (result.footprint[0],))
        for x, y, theta in result.path[np.linspace(0, len(result.path) - 1, 12).astype(int)]:
            c, s = math.cos(theta), math.sin(theta)
            ax.plot(x + c * outline[:, 0] - s * outline[:, 1], y + s * outline[:, 0] + c * outline[:, 1],
                    color="darkorange", lw=0.7, zorder=5)


def _draw_world(ax, world) -> None:
    xmin, ymin, xmax, ymax = world.bounds
    terrain = world.terrain
    # Terrain: sample the cost on a raster for display only (planning tests it exactly).
    n = 400
    xs = np.linspace(xmin, xmax, n)
    ys = np.linspace(ymin, ymax, max(2, int(n * (ymax - ymin) / (xmax - xmin))))
    if not terrain.is_uniform:
        cost = terrain.cost_on_grid(xs, ys)
        finite = np.isfinite(cost)
        top = max(float(cost[finite].max()) if finite.any() else 1.0, 1.0 + 1e-9)
        shade = np.where(finite, 1.0 - 0.7 * (cost - 1.0) / (top - 1.0), 0.0)
        ax.imshow(shade, origin="lower", extent=(xmin, xmax, ymin, ymax), cmap="gray", vmin=0, vmax=1,
                  interpolation="nearest", zorder=0)
    if world.occupancy is not None:
        gx, gy = np.meshgrid(xs, ys)
        blocked = world.blocked_points(gx, gy)
        ax.imshow(np.ma.masked_where(~blocked, blocked), origin="lower", extent=(xmin, xmax, ymin, ymax),
                  cmap="binary", vmin=0, vmax=1, interpolation="nearest", zorder=1)
    for polygon in world.obstacles:
        ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, color="black", zorder=2))
