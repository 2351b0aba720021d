"""A request's inputs checked before any search: the poses, the start and goal in the map and
free (the robot's footprint too), gathered in a :class:`Request` (the planner's first stage)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import GoalInCollision, GoalOutsideMap, InvalidInput, StartInCollision, StartOutsideMap, fmt_tuple
from .footprint import FootprintChecker
from .world import World


@dataclass(frozen=True)
class Request:
    """A checked request (:meth:`Planner.check_inputs`).

    Attributes
    ----------
    start : tuple of float
        (x [m], y [m], theta [rad]).
    goal : tuple of float
        (x [m], y [m]) or (x, y, theta [rad]).
    spacing : float
        Largest gap between the search's samples along an action [m]: ``sample_spacing`` fitted
        to the world's finest raster cell.
    footprint : FootprintChecker or None
        The robot's swept-footprint checker, None for a point robot.
    """

    start: tuple
    goal: tuple
    spacing: float
    footprint: FootprintChecker | None



def parse_pose(values, what: str, min_len: int) -> tuple[float, ...]:
    """A pose as floats: ``min_len`` or 3 finite numbers (x [m], y [m][, theta [rad]]).

    Raises
    ------
    InvalidInput
        Not numbers, too few or too many, NaN or infinite.
    """
    try:
        pose = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be a list of numbers, got {values!r}") from None
    if not min_len <= len(pose) <= 3:
        raise InvalidInput(f"{what} must have {min_len} or 3 values, got {len(pose)}")
    if not all(math.isfinite(v) for v in pose):
        raise InvalidInput(f"{what} contains NaN or infinite values: {pose}")
    return pose


def check_endpoints(world: World, start, goal) -> None:
    """The start and goal points inside the map bounds and outside every obstacle."""
    if not world.inside_bounds(start[0], start[1]):
        raise StartOutsideMap(f"start {fmt_tuple(start[:2])} is outside the map bounds {fmt_tuple(world.bounds)}")
    if not world.inside_bounds(goal[0], goal[1]):
        raise GoalOutsideMap(f"goal {fmt_tuple(goal[:2])} is outside the map bounds {fmt_tuple(world.bounds)}")
    if world.blocked_points(start[0], start[1]):
        raise StartInCollision(f"start {fmt_tuple(start[:2])} is inside an obstacle")
    if world.blocked_points(goal[0], goal[1]):
        raise GoalInCollision(f"goal {fmt_tuple(goal[:2])} is inside an obstacle")


#: Headings at which a footprint is tried at a goal whose heading is free.
_GOAL_HEADINGS = 32


def check_footprint_endpoints(footprint, start, goal, goal_heading: bool, heading_tolerance: float = 0.0) -> None:
    """The robot's footprint at the start, and at the goal (at its heading, or at some heading when
    the heading is free), must be collision-free."""
    if footprint.blocked_poses(np.array([start]))[0]:
        raise StartInCollision(f"the robot's footprint at the start ({start[0]:.3f}, {start[1]:.3f}, "
                               f"{start[2]:.3f} rad) touches an obstacle or leaves the map")
    if goal_heading and len(goal) > 2:
        # Any heading the tolerance admits will do: the exact one, and a fan either side of it.
        headings = goal[2] + np.linspace(-heading_tolerance, heading_tolerance, 9)
        poses = np.column_stack([np.full(9, goal[0]), np.full(9, goal[1]), headings])
        if footprint.blocked_poses(poses).all():
            raise GoalInCollision(f"the robot's footprint at the goal ({goal[0]:.3f}, {goal[1]:.3f}, "
                                  f"{goal[2]:.3f} rad +- {heading_tolerance:.3f} rad) touches an obstacle or "
                                  "leaves the map")
        return
    headings = np.linspace(-math.pi, math.pi, _GOAL_HEADINGS, endpoint=False)
    poses = np.column_stack([np.full(_GOAL_HEADINGS, goal[0]), np.full(_GOAL_HEADINGS, goal[1]), headings])
    if footprint.blocked_poses(poses).all():
        raise GoalInCollision(f"the robot's footprint touches an obstacle or leaves the map at the goal "
                              f"({goal[0]:.3f}, {goal[1]:.3f}) at every heading tried ({_GOAL_HEADINGS})")

