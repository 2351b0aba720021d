"""Typed planning errors.

The core raises these; the edges (the ROS node, the command line) turn them
into a status in one place each.  ``status`` names the matching constant of
``terrain_planner_msgs/PlannerStatus``.
"""

from __future__ import annotations

import math

#: Longest message a planning error carries [characters]; a longer one is cut (a hostile input must
#: not make a status message, or a log line, of megabytes).
MAX_MESSAGE_LENGTH = 2000


def fmt(value, decimals: int = 3) -> str:
    """A number for a message, at a sane width whatever its size.

    ``decimals`` places for ordinary magnitudes (below 1e6), six significant
    digits in exponent form beyond, so a position of 1e308 prints as
    ``1e+308``, not as 309 digits.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        return truncate(repr(value), 40)
    if math.isfinite(v) and abs(v) < 1e6:
        return f"{v:.{decimals}f}"
    return f"{v:.6g}"


def fmt_tuple(values, decimals: int = 3) -> str:
    """``(a, b, c)`` of :func:`fmt` numbers."""
    return "(" + ", ".join(fmt(v, decimals) for v in values) + ")"


def truncate(text: str, limit: int = MAX_MESSAGE_LENGTH) -> str:
    """``text`` cut to ``limit`` characters, saying how much was cut."""
    text = str(text)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text) - limit} more characters)"


class PlannerError(Exception):
    """Base class of every error the planning core raises on purpose."""

    status = "NO_PATH"

    def __init__(self, message: str, *, explored_states: int = 0,
                 generated_states: int = 0) -> None:
        super().__init__(truncate(message))
        #: States taken from the open list before the error, over all levels.
        self.explored_states = explored_states
        #: States pushed onto the open list before the error, over all levels.
        self.generated_states = generated_states
        #: Per-level statistics of the levels tried before the error (see ``PlanResult.levels``).
        self.levels: list[dict] = []
        #: Time the request had spent when it failed [s] (set by whoever timed it).
        self.planning_time = 0.0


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


class UnexpectedError(PlannerError):
    """An exception nobody raised on purpose (a bug, or memory running out), wrapped so that its status
    names its type, the stage it came from and a reason, never an empty message.

    Reported as INVALID_INPUT: every such failure seen so far came from an input too large or too odd
    for the planner; the traceback goes to the log.
    """

    status = "INVALID_INPUT"

    def __init__(self, stage: str, error: BaseException, trace: str = "") -> None:
        reason = str(error) or ("out of memory" if isinstance(error, MemoryError) else "no message")
        super().__init__(f"unexpected {type(error).__name__} while {stage}: {reason}")
        #: The exception wrapped.
        self.error = error
        #: Its formatted traceback, for the log ('' when not taken).
        self.trace = trace


class PlanningCanceled(PlannerError):
    """Another thread set the cancel flag."""

    status = "CANCELED"


class TransformFailed(PlannerError):
    """A pose's frame could not be transformed into the map's, or the robot's pose could not be looked up.

    The core does no TF itself; the node's transform source raises this, naming both frames.
    """

    status = "TF_ERROR"


class UnknownPlanner(PlannerError):
    """A request named a planner this server does not offer (Nav2's ``planner_id``)."""

    status = "INVALID_PLANNER"
