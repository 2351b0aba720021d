"""Figures drawn like the paper's: terrain grey (darker = costlier), obstacles
black, explored arcs blue, the path as yellow squares, the start as a pink
triangle pointing along its heading, the goal region as a green rectangle.
:func:`plot_track` draws a simulated drive over the plan, with its cross-track error and steering.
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
    _draw_ends(ax, world, start, goal, half, title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def plot_track(path, world, start, goal, result, drive, goal_half_width=None, title=None) -> str:
    """Draw a plan and the simulated car's drive along it into a PNG file.

    Top: the map with the planned path and the driven one (the rear axle's track).  Below it,
    along the path's arc length s: the cross-track error, and the steering angle the tracker
    commanded, the one the servo held and the one the path asks for, atan(L kappa).

    Parameters
    ----------
    path : str or pathlib.Path
        Output PNG.
    world : World
    start : sequence of float
        (x [m], y [m], theta [rad]).
    goal : sequence of float
        (x [m], y [m], ...).
    result : PlanResult
        The plan driven.
    drive : tracking.Drive
        The drive (:func:`.tracking.drive`).
    goal_half_width : float, optional
        Goal region half-width [m]; the result's by default.
    title : str, optional

    Returns
    -------
    str
        The file written.
    """
    xmin, ymin, xmax, ymax = world.bounds
    width = 8.0
    height = max(2.5, width * (ymax - ymin) / (xmax - xmin))
    fig, (ax, eax, sax) = plt.subplots(3, 1, figsize=(width, height + 4.0),
                                       gridspec_kw={"height_ratios": [height, 2.0, 2.0]})
    _draw_world(ax, world)
    report = drive.report
    ax.plot(result.path[:, 0], result.path[:, 1], color="goldenrod", lw=2.4, zorder=4,
            label=f"planned {result.length:.2f} m")
    ax.plot(drive.x, drive.y, color="crimson", lw=0.9, zorder=5,
            label=f"driven, max {report.max_cross_track_m * 1000:.1f} mm off")
    if result.footprint:
        _draw_footprint(ax, result.footprint, drive.poses[np.linspace(0, len(drive.x) - 1, 12).astype(int)])
    ax.legend(loc="upper right", fontsize=7)
    _draw_ends(ax, world, start, goal, result.goal_half_width if goal_half_width is None else goal_half_width,
               title)
    s = drive.progress
    eax.plot(s, drive.cross_track * 1000, color="crimson", lw=1.0)
    eax.axhline(0.0, color="grey", lw=0.6, ls=":")
    eax.set_ylabel("cross-track [mm]")
    eax.set_title(f"cross-track error (+ left): max {report.max_cross_track_m * 1000:.1f} mm, "
                  f"rms {report.rms_cross_track_m * 1000:.1f} mm", fontsize=8)
    sax.plot(s, drive.planned_steer, color="goldenrod", lw=2.0, label="planned atan(L kappa)")
    sax.plot(s, drive.steer_command, color="tab:blue", lw=0.8, label="commanded")
    sax.plot(s, drive.steer, color="crimson", lw=0.9, ls="--", label="servo")
    if drive.saturated.any():
        sax.scatter(s[drive.saturated], drive.steer[drive.saturated], s=6, c="black", zorder=5,
                    label=f"at the rate limit {report.steering_rate_saturated_s:.2f} s")
    lock = drive.model.max_steer
    sax.axhline(lock, color="grey", lw=0.6, ls=":")
    sax.axhline(-lock, color="grey", lw=0.6, ls=":")
    sax.set_ylabel("steer [rad]")
    sax.set_xlabel("s along the path [m]")
    sax.set_title("steering", fontsize=8)
    sax.legend(loc="upper right", fontsize=6, ncol=2)
    for axis in (eax, sax):
        axis.set_xlim(0, max(float(s[-1]), 1e-3))
        for cusp in np.flatnonzero(np.diff(drive.direction)) + 1:
            axis.axvline(s[cusp], color="navy", lw=0.6, ls="--")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def _draw_ends(ax, world, start, goal, half, title) -> None:
    """The goal square of half-width ``half`` [m], the start's triangle, the map's limits and labels."""
    xmin, ymin, xmax, ymax = world.bounds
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
        _draw_footprint(ax, result.footprint, result.path[np.linspace(0, len(result.path) - 1, 12).astype(int)])


def _draw_footprint(ax, footprint, poses) -> None:
    """The outline (vertices [m], robot frame) at each of ``poses`` (x [m], y [m], theta [rad])."""
    outline = np.asarray(tuple(footprint) + (tuple(footprint)[0],), dtype=float)
    for x, y, theta in poses:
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
