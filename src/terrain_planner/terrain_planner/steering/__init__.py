"""Exact steering: a car's paths between poses, in three families behind one interface.

Families (one module each, every one with the same functions ``candidates``, ``shortest_path``,
``shortest_length``, ``shortest_path_to_point`` and ``shortest_length_to_point``):

:mod:`.dubins`
    Forward only, arcs of radius rho and straights (the paper's car); exact and shortest.
:mod:`.reeds_shepp`
    Forward and in reverse (Reeds & Shepp); exact and shortest.
:mod:`.cc`
    Forward, continuous curvature (clothoid turns within a curvature rate); exact, not shortest.

The interface:

* every family's path is a :class:`SteeringPath`: ``start``, ``end``, ``word``, ``length``,
  ``reverse_length``, ``cusps``, ``end_directions``, ``sample(spacing)`` (a :class:`Samples`, the
  same shape for all) and ``positions(step)``;
* every family has a :class:`Steering`, built with its parameters (:class:`Dubins` and
  :class:`ReedsShepp` with rho, :class:`ContinuousCurvature` with kappa_max and sigma_max): the
  shortest path and every candidate from a pose to a pose or to a point, and their lengths, which
  are lower bounds on any of its connections when no obstacle is in the way.

One rule for "no path": a family always returns a path, or raises
:class:`terrain_planner.errors.NoPathFound` (for finite input none does: some word always exists).
Bad input raises :class:`terrain_planner.errors.InvalidInput`, with the same checks in every family.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np

from . import cc, dubins, reeds_shepp
from ._geometry import STEERING, Samples, advance, arc_samples, check_positive, wrap_angle

__all__ = ["SteeringPath", "Steering", "Samples", "Dubins", "ReedsShepp", "ContinuousCurvature", "STEERING",
           "advance", "arc_samples", "wrap_angle", "cc", "dubins", "reeds_shepp"]


class SteeringPath(Protocol):
    """What every family's path offers (:class:`.dubins.DubinsPath`, :class:`.reeds_shepp.RSPath`,
    :class:`.cc.CCPath`)."""

    #: Start pose (x [m], y [m], theta [rad]).
    start: tuple[float, float, float]
    #: One letter per segment or turn, ``L``, ``S``, ``R`` (informative for the CC family).
    word: str

    @property
    def end(self) -> tuple[float, float, float]:
        """End pose (x [m], y [m], theta [rad]) in closed form, theta unwrapped."""

    @property
    def length(self) -> float:
        """Arc length [m], forward and reverse."""

    @property
    def reverse_length(self) -> float:
        """Arc length driven in reverse [m]."""

    @property
    def cusps(self) -> int:
        """Changes of direction between consecutive non-empty segments."""

    @property
    def end_directions(self) -> tuple[int, int]:
        """Direction of travel (+1 / -1) of the first and of the last non-empty segment; (0, 0)
        for an empty path."""

    def sample(self, spacing: float) -> Samples:
        """Poses, curvatures and directions at most ``spacing`` [m] of arc apart."""

    def positions(self, step: float) -> np.ndarray:
        """(M, 2) positions (x [m], y [m]) at most ``step`` [m] of arc apart, ends included (a
        cheap first look)."""


class Steering(Protocol):
    """A family's exact connections, with its parameters bound.

    Poses are (x [m], y [m], theta [rad]), points (x [m], y [m]); every method checks its input
    (InvalidInput) and returns a path, or raises NoPathFound (module docstring).
    """

    #: Whether its paths may drive in reverse.
    reverses: bool

    def shortest(self, start, goal) -> SteeringPath:
        """The shortest path from a pose to a pose, simplified (no zero-length segment)."""

    def candidates(self, start, goal) -> list:
        """Every candidate path from a pose to a pose, shortest first (ties in the family's order)."""

    def shortest_to_point(self, start, point) -> SteeringPath:
        """The shortest path from a pose to a point, any final heading."""

    def candidates_to_point(self, start, point) -> list:
        """The candidates from a pose to a point, shortest first."""

    def length(self, start, goal) -> float:
        """Length of :meth:`shortest` [m]: no connection of this family is shorter."""

    def length_to_point(self, start, point) -> float:
        """Length of :meth:`shortest_to_point` [m]."""


class _Family:
    """A :class:`Steering` made of a family module's five functions, its parameters bound."""

    #: The family's module: ``candidates``, ``shortest_path``, ``shortest_length``, ``shortest_path_to_point``
    #: and ``shortest_length_to_point``, each taking (start, goal or point, *parameters).
    family: ClassVar

    def _params(self) -> tuple:
        raise NotImplementedError

    def shortest(self, start, goal) -> SteeringPath:
        return self.family.shortest_path(start, goal, *self._params())

    def candidates(self, start, goal) -> list:
        return self.family.candidates(start, goal, *self._params())

    def shortest_to_point(self, start, point) -> SteeringPath:
        return self.family.shortest_path_to_point(start, point, *self._params())

    def candidates_to_point(self, start, point) -> list:
        return [self.family.shortest_path_to_point(start, point, *self._params())]

    def length(self, start, goal) -> float:
        return self.family.shortest_length(start, goal, *self._params())

    def length_to_point(self, start, point) -> float:
        return self.family.shortest_length_to_point(start, point, *self._params())


@dataclass(frozen=True)
class _OneRadius(_Family):
    """A family of arcs of one turning radius ``rho`` [m], > 0."""

    rho: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "rho", check_positive(self.rho, "rho", "m"))

    def _params(self) -> tuple:
        return (self.rho,)


class Dubins(_OneRadius):
    """Forward-only steering of turning radius ``rho`` [m], > 0 (:mod:`.dubins`)."""

    family: ClassVar = dubins
    reverses: ClassVar[bool] = False


class ReedsShepp(_OneRadius):
    """Steering forward and in reverse with turning radius ``rho`` [m], > 0 (:mod:`.reeds_shepp`)."""

    family: ClassVar = reeds_shepp
    reverses: ClassVar[bool] = True


@dataclass(frozen=True)
class ContinuousCurvature(_Family):
    """Forward steering with continuous curvature: at most ``kappa_max`` [1/m], changing by at most
    ``sigma_max`` [1/m^2] along the path (:mod:`.cc`).  Its lengths are those of its own shortest
    word (built: there is no cheaper way), not of the shortest continuous-curvature path."""

    kappa_max: float
    sigma_max: float
    family: ClassVar = cc
    reverses: ClassVar[bool] = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "kappa_max", check_positive(self.kappa_max, "kappa_max", "1/m"))
        object.__setattr__(self, "sigma_max", check_positive(self.sigma_max, "sigma_max", "1/m^2"))

    def _params(self) -> tuple:
        return (self.kappa_max, self.sigma_max)
