"""Path optimisation after the search: exact connections that only ever lower the cost.

The lattice path is a chain of pieces (its actions, and the analytic shot at
the end if there is one), each an exact steering path between two poses.  Two
passes then replace pieces by exact steering connections (Dubins by default):

1. **Shortcuts.**  From each pose, connect to a later pose of the chain,
   trying the farthest first and halving the gap, then every gap up to 8,
   and replace the pieces in between when the connection is free and costs
   no more than they do (equal cost still merges pieces).  The first round
   uses gaps up to 8 only, so the path's own route is optimised before a
   far connection (through a slow zone, say) may replace it.
2. **Refinement.**  Turn each intermediate pose, or shift it across or
   along the path, re-connecting its two neighbours, when that lowers the cost; one
   sweep per scale, the scale halving from a sixteenth of a turn and half an
   action down to about 5 cm.

Every connection is checked and costed by the same
:class:`.connections.ConnectionChecker` as the search's shots, and a change is
kept only when the terrain-weighted cost falls, so the result never costs more
than the lattice path (costed by the same rule), its curvature never exceeds
the steering function's, and it starts and ends where the lattice path does
(the end's heading is free when the goal's is).  It stops when no move helps,
or when the plan's deadline comes, keeping what it has.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
import numpy as np

from .connections import ConnectionChecker
from .steering import Steering, SteeringPath, wrap_angle
from .steering.dubins import DubinsPath
from .steering.reeds_shepp import RSPath
from .vehicle import Lattice


@dataclass
class Piece:
    """One exact connection of the path.

    Attributes
    ----------
    path : SteeringPath
        A steering path (e.g. a :class:`.steering.dubins.DubinsPath`).
    poses : numpy.ndarray
        (M, 3) its samples at the checker's spacing (x [m], y [m], theta [rad]).
    cost : float
        Its terrain cost [normalised m].
    """

    path: SteeringPath
    poses: np.ndarray
    cost: float


def lattice_pieces(outcome, lattice: Lattice) -> list[Piece]:
    """The search's path as exact pieces: one single-segment path per primitive, of the primitive's
    own radius (rho over its steering) and length, Dubins forward and Reeds-Shepp in reverse, then
    the shot."""
    rho = lattice.vehicle.min_turning_radius
    pieces = []
    for (x, y, t), a in zip(outcome.states[:-1], outcome.primitives):
        prim, length = lattice.motions[a], lattice.lengths[a]
        letter = "L" if prim.steering > 0 else "R" if prim.steering < 0 else "S"
        radius = rho / abs(prim.steering) if prim.steering else rho
        start = (float(x), float(y), float(t))
        pieces.append(Piece(DubinsPath(start, letter, (length,), radius) if prim.direction > 0 else
                            RSPath(start, letter, (-length,), radius), None, 0.0))
    if outcome.shot is not None and outcome.shot.word:
        pieces.append(Piece(outcome.shot, None, 0.0))
    return pieces


def junction_cusps(pieces) -> np.ndarray:
    """(len - 1,) whether the direction changes where piece k meets piece k + 1."""
    ends = [p.path.end_directions for p in pieces]
    flags, last = [], 0
    for first, final in ends:
        if first:
            flags.append(bool(last) and first != last)
            last = final
        else:
            flags.append(False)
    return np.array(flags[1:], dtype=bool)


def sample_chain(paths, spacing: float, first: np.ndarray, with_directions: bool = False):
    """Poses along a chain of exact paths, at most ``spacing`` apart [m] (headings wrapped), and the
    curvature at each pose [1/m]; where a path's curvature jumps (a Dubins path's junctions, or
    where two paths meet) a pose takes the curvature of what follows it.  With ``with_directions``,
    also the direction of travel (+1 / -1) of each interval between poses."""
    poses, kappas, dirs, end = [np.asarray(first, dtype=float)[:1]], [], [], 0.0
    for path in paths:
        samples = path.sample(spacing)
        if len(samples.poses) > 1:  # an empty path keeps the curvature of what came before
            end = samples.curvature[-1]
        dirs.append(samples.directions)
        poses.append(samples.poses[1:])
        kappas.append(samples.curvature[:-1])
    out = np.concatenate(poses)
    out[:, 2] = wrap_angle(out[:, 2])
    curvature = np.concatenate(kappas + [np.array([end])])
    if with_directions:
        return out, curvature, np.concatenate(dirs) if dirs else np.zeros(0, dtype=np.int64)
    return out, curvature


class PathOptimizer:
    """Shortens a chain of pieces while it gets cheaper (module docstring).

    Parameters
    ----------
    checker : ConnectionChecker
    steering : Steering
        The exact connections it may use (:mod:`.steering`): every candidate is tried, shortest
        first, since the shortest one is often the one that collides.
    free_end_heading : bool
        Whether the path's last pose may end with any heading.
    deadline : float
        ``time.monotonic()`` after which it stops [s].
    cancel : object, optional
        Anything with ``is_set()``; it stops when set.
    junction : callable, optional
        ``junction(path_a, path_b)``: what it costs where two pieces meet
        [normalised m] (a reversing car's gear change); pieces' own costs
        hold everything else.  Every replacement is charged for the joints it
        changes, so the chain never gets dearer.
    """

    def __init__(self, checker: ConnectionChecker, steering: Steering, free_end_heading: bool,
                 deadline: float, cancel=None, junction=None) -> None:
        self.checker = checker
        self.junction = junction
        self.steering = steering
        self.free_end = free_end_heading
        self.deadline = deadline
        self.cancel = cancel
        #: Connections tried, and kept [count].
        self.tried = 0
        self.kept = 0

    def piece(self, path: SteeringPath) -> Piece | None:
        """A checked piece for a steering path, or None when it collides (or the deadline has passed:
        nothing is checked after it)."""
        if self.out_of_time() or self.checker.surely_blocked(path):
            return None
        poses, cost = self.checker.cost_of(path)
        return Piece(path, poses, cost) if cost < math.inf else None

    def out_of_time(self) -> bool:
        """Whether the deadline has passed or the plan was cancelled."""
        return time.monotonic() > self.deadline or (self.cancel is not None and self.cancel.is_set())

    def run(self, pieces: list[Piece], rounds: int = 2) -> list[Piece]:
        """The optimised chain (a new list); ``pieces`` is not changed.

        Parameters
        ----------
        pieces : list of Piece
        rounds : int
            Most rounds of shortcuts then refinement; it stops sooner when a
            round gains less than 0.1 %.
        """
        pieces = list(pieces)
        for round_ in range(rounds):
            if self.out_of_time():
                break
            before = sum(p.cost for p in pieces)
            # The first round keeps to the path's own route (short gaps only), so a cheaper far
            # connection through a slow zone cannot pre-empt the route round it being optimised.
            count = len(pieces)
            pieces = self._shortcuts(pieces, local=round_ == 0)
            if round_ > 0 and len(pieces) == count:
                break  # no new shortcut: the refinement has already been through every pose
            pieces = self._refine(pieces)
            if round_ > 0 and sum(p.cost for p in pieces) > before * (1 - 1e-3):
                break
        return pieces

    def rebuild(self, pieces: list[Piece], slack: float = 0.03,
                allowance: float = 0.0) -> tuple[list[Piece] | None, str]:
        """The same route made of this optimiser's connections (another steering function).

        The targets are the pieces' ends or, when no rebuild through them exists, poses along the
        chain about half an action apart.  From the first pose, connect to the farthest target that a free connection reaches
        for at most ``1 + slack`` times the cost of the chain in between (farthest first, halving
        the gap, then every gap up to 8), and go on from there; when none does, for at most that
        plus ``allowance`` [normalised m].  The chain's end (with its heading, unless free) is kept.

        Returns
        -------
        tuple
            (the new chain, "") or (None, why not: the pose no connection could leave).
        """
        if not pieces:  # the start was in the goal region already: nothing to rebuild
            return [], ""
        if self.out_of_time():
            return None, "the time budget ended before the path could be made continuous in curvature"
        # The pieces' ends first (few targets, quick); poses every half action if that fails.
        out, why = self._rebuild_through(*self._targets(pieces, None), slack, allowance)
        if out is None:
            out, why = self._rebuild_through(*self._targets(pieces, max(self.checker.reach / 2, 0.05)), slack,
                                             allowance)
        return out, why

    @staticmethod
    def _targets(pieces: list[Piece], spacing: float | None) -> tuple[list, list]:
        """Poses along the chain (its pieces' ends, or about ``spacing`` [m] apart) and the chain's
        cost up to each [normalised m]."""
        poses, cumulative = [tuple(pieces[0].path.start)], [0.0]
        for piece in pieces:
            if spacing is None:
                poses.append(tuple(piece.path.end))
                cumulative.append(cumulative[-1] + piece.cost)
                continue
            samples = piece.path.sample(spacing).poses
            steps = len(samples) - 1
            for k in range(1, steps + 1):
                poses.append(tuple(float(v) for v in samples[k]))
                cumulative.append(cumulative[-1] + piece.cost / steps)
        return poses, cumulative

    def _rebuild_through(self, poses: list, cumulative: list, slack: float,
                         allowance: float) -> tuple[list[Piece] | None, str]:
        out, starts, i, n = [], [], 0, len(poses) - 1
        # A target no connection can leave (say, where the path turns at full lock against a wall,
        # which a clothoid leaving at zero curvature cannot follow) is struck off, and the pose
        # before it tries another.
        dead, backtracks = set(), 0
        while i < n:
            # Within the cost slack first; failing that, within the slack plus ``allowance`` (what
            # clothoids may add to a turn, however short the run they replace), farthest first.
            gaps = [i + g for g in _gaps(n - i, 1)]
            tries = [(j, (cumulative[j] - cumulative[i]) * (1 + slack)) for j in gaps]
            if allowance > 0:
                tries += [(j, (cumulative[j] - cumulative[i]) * (1 + slack) + allowance) for j in gaps]
            for j, limit in tries:
                if j in dead:
                    continue
                piece = self._first_free(self._connect(poses[i], poses[j], j == n), limit)
                if piece is not None:
                    out.append(piece)
                    starts.append(i)
                    i = j
                    break
            else:
                if self.out_of_time():
                    return None, "the time budget ended while the path was being rebuilt"
                if not out or backtracks >= 20:
                    x, y, theta = poses[i]
                    return None, (f"no collision-free connection leaves the pose ({x:.3f}, {y:.3f}, "
                                  f"{theta:.3f}) of the path for any later one (too tight a place for the "
                                  "clothoids)")
                dead.add(i)
                backtracks += 1
                out.pop()
                i = starts.pop()
            if self.out_of_time():
                return None, "the time budget ended while the path was being rebuilt"
        return out, ""

    def _first_free(self, candidates, limit: float = math.inf) -> Piece | None:
        """The first candidate that is free and costs at most ``limit`` [normalised m]."""
        for path in candidates:
            if path.length > limit:  # shortest first: none after it can do
                return None
            self.tried += 1
            piece = self.piece(path)
            if piece is not None and piece.cost <= limit:
                return piece
        return None

    def _shortest(self, start, end, last: bool) -> float:
        """Length of the shortest connection [m]: no candidate is shorter."""
        if last and self.free_end:
            return self.steering.length_to_point(start, end[:2])
        return self.steering.length(start, end)

    def _connect(self, start, end, last: bool) -> list:
        """The candidate connections, shortest first (to the end's point when the last heading is free)."""
        if last and self.free_end:
            return self.steering.candidates_to_point(start, end[:2])
        return self.steering.candidates(start, end)

    def _try(self, start, end, last: bool, budget: float, candidates=None, slack: float = -1e-9,
             extra=None) -> Piece | None:
        """The first free connection that costs less than ``budget + slack`` [normalised m], or None;
        ``extra(piece)`` adds what it costs where it meets its neighbours (a gear change)."""
        for path in candidates if candidates is not None else self._connect(start, end, last):
            # No terrain costs less than 1 (normalised): a connection no shorter than the budget cannot win.
            if path.length >= budget + slack:
                return None
            self.tried += 1
            piece = self.piece(path)
            if piece is not None and piece.cost + (extra(piece) if extra else 0.0) < budget + slack:
                return piece
        return None

    def _join(self, a: Piece | None, b: Piece | None) -> float:
        """What it costs where piece ``a`` meets piece ``b`` [normalised m] (0 at the chain's ends)."""
        if self.junction is None or a is None or b is None:
            return 0.0
        return self.junction(a.path, b.path)

    def _joins(self, pieces: list[Piece], i: int, j: int) -> float:
        """Joint costs from before piece i to after piece j - 1 (the joints a replacement of
        pieces[i:j] changes) [normalised m]."""
        if self.junction is None:
            return 0.0
        chain = [pieces[i - 1] if i > 0 else None] + pieces[i:j] + [pieces[j] if j < len(pieces) else None]
        return sum(self._join(a, b) for a, b in zip(chain[:-1], chain[1:]))

    def _shortcuts(self, pieces: list[Piece], local: bool = False) -> list[Piece]:
        i = 0
        while i < len(pieces) - 1 and not self.out_of_time():
            n = len(pieces)
            costs = np.cumsum([0.0] + [p.cost for p in pieces])
            for gap in _gaps(n - i, 2, local):
                j = i + gap
                candidates = self._connect(pieces[i].path.start, pieces[j - 1].path.end, j == n)
                # A far connection gets its shortest word only: the others mostly collide where it
                # does (a maze would pay six checks a try); short ones get every word.
                candidates = candidates[:1] if gap > 8 else candidates
                # A connection that costs the same is kept too: fewer pieces leave the refinement room
                # (a straight run of lattice actions becomes one piece whose end can then move).
                before = pieces[i - 1] if i > 0 else None
                after = pieces[j] if j < n else None
                piece = self._try(None, None, j == n, costs[j] - costs[i] + self._joins(pieces, i, j), candidates,
                                  slack=1e-9, extra=self.junction and (
                                      lambda p: self._join(before, p) + self._join(p, after)))
                if piece is not None:
                    pieces[i:j] = [piece]
                    self.kept += 1
                    break
            i += 1
        return pieces

    def _refine(self, pieces: list[Piece]) -> list[Piece]:
        if len(pieces) < 2:
            return pieces
        # One sweep per scale: turns from a sixteenth of a circle, shifts across and along the path from
        # half an action, both halving down to about 5 cm (most moves are refused on their length alone).
        turn = math.pi / 8
        shift = max(self.checker.reach / 2, 0.04)
        while shift > 0.05 and not self.out_of_time():
            for k in range(1, len(pieces)):
                if self.out_of_time():
                    break
                x, y, theta = pieces[k].path.start
                c, s = math.cos(theta), math.sin(theta)
                variants = ((x, y, theta + turn), (x, y, theta - turn),
                            (x - s * shift, y + c * shift, theta), (x + s * shift, y - c * shift, theta),
                            (x + c * shift, y + s * shift, theta), (x - c * shift, y - s * shift, theta))
                budget = pieces[k - 1].cost + pieces[k].cost + self._joins(pieces, k - 1, k + 1)
                last = k == len(pieces) - 1
                prev = pieces[k - 2] if k >= 2 else None
                nxt = pieces[k + 1] if not last else None
                before_start, after_end = pieces[k - 1].path.start, pieces[k].path.end
                for pose in variants:
                    # Lengths first: most moves are refused without building or sampling anything.
                    if self._shortest(before_start, pose, False) + self._shortest(pose, after_end, last) \
                            >= budget - 1e-9:
                        continue
                    into = self._connect(before_start, pose, False)
                    out = self._connect(pose, after_end, last)
                    if not into or not out or into[0].length + out[0].length >= budget - 1e-9:
                        continue
                    before = self._try(None, None, False, budget - out[0].length, into,
                                       extra=self.junction and (lambda p: self._join(prev, p)))
                    if before is None:
                        continue
                    spent = before.cost + self._join(prev, before)
                    after = self._try(None, None, last, budget - spent, out, extra=self.junction and (
                        lambda p: self._join(before, p) + self._join(p, nxt)))
                    if after is None:
                        continue
                    pieces[k - 1], pieces[k] = before, after
                    self.kept += 1
                    break
            turn /= 2
            shift /= 2
        return pieces


def _gaps(span: int, shortest: int, local: bool = False) -> list[int]:
    """Gaps to try from a pose with ``span`` pieces after it: the farthest first, halving down to 8
    (unless ``local``), then every gap from 8 down to ``shortest``, where most detours are undone."""
    gaps, gap = set(range(shortest, min(span, 8) + 1)), span
    while gap > 8 and not local:
        gaps.add(gap)
        gap //= 2
    return sorted(gaps, reverse=True)
