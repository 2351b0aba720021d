"""Typed planning errors.

The core raises these; the edges (the ROS node, the command line) turn them
into a status in one place each.  ``status`` names the matching constant of
``terrain_planner_msgs/PlannerStatus``.
"""

from __future__ import annotations


class PlannerError(Exception):
    """Base class of every error the planning core raises on purpose."""

    status = "NO_PATH"

    def __init__(self, message: str, *, explored_states: int = 0,
                 generated_states: int = 0) -> None:
        super().__init__(message)
        #: States taken from the open list before the error, over all levels.
        self.explored_states = explored_states
        #: States pushed onto the open list before the error, over all levels.
        self.generated_states = generated_states
        #: Per-level statistics of the levels tried before the error (see ``PlanResult.levels``).
        self.levels: list[dict] = []


class InvalidInput(PlannerError, ValueError):
    """An input is malformed: NaN, wrong sizes, bad polygons, bad parameters."""

    status = "INVALID_INPUT"


class StartOutsideMap(PlannerError):
    """The start position lies outside the world's bounds."""

    status = "START_OUTSIDE_MAP"


class GoalOutsideMap(PlannerError):
    """The goal position lies outside the world's bounds."""

    status = "GOAL_OUTSIDE_MAP"


class StartInCollision(PlannerError):
    """The start position is inside an obstacle or impassable terrain."""

    status = "START_IN_COLLISION"


class GoalInCollision(PlannerError):
    """The goal position (the centre of the goal region) is inside an obstacle or impassable terrain."""

    status = "GOAL_IN_COLLISION"


class NoPathFound(PlannerError):
    """Every resolution level up to the maximum was searched without a path."""

    status = "NO_PATH"


class PlanningTimeout(PlannerError):
    """The time or expansion budget ran out before a path was found."""

    status = "TIMEOUT"


class GridTooLarge(PlannerError):
    """The next resolution level's (x, y, theta) grid would exceed ``max_grid_states``: a memory limit."""

    status = "GRID_TOO_LARGE"


class PlanningCanceled(PlannerError):
    """Another thread set the cancel flag."""

    status = "CANCELED"
