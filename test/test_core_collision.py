"""collision.py: the one collision rule and the one edge cost that the search's primitives and the
connection checker share (no ROS).

* ``Collision.blocked_pieces`` is the world's polyline test for a point robot and the swept footprint's
  for a robot with an outline, piece for piece; ``Collision.primitives`` answers for every primitive
  of a lattice what the same tests answer for its samples.
* ``EdgeCost`` costs a polyline as the sum of each piece's length x the terrain cost at its chord's
  midpoint (looked up here with ``cost_at``), and a primitive as its length x the mean of those costs;
  the search's cost of a primitive and the connection checker's cost of the same arc agree.
"""

import math

import numpy as np
import pytest

from core_helpers import box, region, world_with
from terrain_planner.collision import Collision, EdgeCost
from terrain_planner.connections import ConnectionChecker
from terrain_planner.footprint import Footprint, FootprintChecker
from terrain_planner.steering.dubins import DubinsPath
from terrain_planner.vehicle import Lattice, VehicleParams

TXT1 = ((0.405, 0.18), (0.405, -0.18), (-0.075, -0.18), (-0.075, 0.18))


def small_world():
    return world_with(bounds=(0, 0, 8, 6), obstacles=[box(3.0, 2.0, 3.4, 4.0)],
                      regions=[region(3.0, 4.0, 0.0, 6.0, 2.5), region(1.7, 0.0, 4.2, 2.0, 6.0)])


def random_pieces(rng, n, length=0.05):
    starts = np.column_stack([rng.uniform(0.2, 7.8, n), rng.uniform(0.2, 5.8, n), rng.uniform(-np.pi, np.pi, n)])
    turn = rng.uniform(-0.05, 0.05, n)
    ends = starts + np.column_stack([length * np.cos(starts[:, 2]), length * np.sin(starts[:, 2]), turn])
    return starts, ends


@pytest.mark.parametrize("with_footprint", [False, True])
def test_blocked_pieces_is_the_worlds_or_the_footprints_test(with_footprint):
    world = small_world()
    footprint = FootprintChecker(world, Footprint(TXT1), 1.0, 0.05) if with_footprint else None
    collision = Collision(world, footprint)
    starts, ends = random_pieces(np.random.default_rng(4), 400)
    got = collision.blocked_pieces(starts, ends)
    if with_footprint:
        expected = footprint.blocked_paths(np.stack([starts, ends], axis=1))
    else:
        expected = world.blocked_polylines(np.stack([starts[:, :2], ends[:, :2]], axis=1))
    assert got.dtype == bool and got.shape == (400,)
    assert np.array_equal(got, expected) and 0 < got.sum() < 400
    assert collision.margin == (footprint.margin if with_footprint else 0.0)


@pytest.mark.parametrize("with_footprint", [False, True])
def test_primitives_answer_what_their_samples_answer(with_footprint):
    world = small_world()
    lattice = Lattice(VehicleParams(), 1, 0.0, 0.05)
    footprint = FootprintChecker(world, Footprint(TXT1), 1.0 / lattice.vehicle.min_turning_radius, 0.05) \
        if with_footprint else None
    free = Collision(world, footprint).primitives(lattice)
    rng = np.random.default_rng(5)
    blocked_seen = 0
    for _ in range(60):
        x, y, m = rng.uniform(1.5, 6.5), rng.uniform(1.0, 5.0), int(rng.integers(lattice.n_headings))
        answer = free(m, x, y)
        assert isinstance(answer, list) and len(answer) == len(lattice.motions)
        poses = lattice.primitives[m] + (x, y, 0.0)  # (A, n + 1, 3)
        if with_footprint:
            expected = [not footprint.blocked_paths(np.stack([p[:-1], p[1:]], axis=1)).any() for p in poses]
        else:
            expected = (~world.blocked_polylines(poses[..., :2])).tolist()
        assert answer == expected
        blocked_seen += answer.count(False)
    assert blocked_seen > 0


def test_edge_cost_is_length_times_the_cost_at_each_chords_midpoint():
    world = small_world()
    cost = EdgeCost(world, 0.5)
    xy = np.column_stack([np.linspace(0.5, 7.5, 141), 1.0 + 0.5 * np.sin(np.linspace(0, 6, 141))])
    lengths = np.hypot(*np.diff(xy, axis=0).T)
    mid = 0.5 * (xy[:-1] + xy[1:])
    expected = float((lengths * world.terrain.cost_at(mid[:, 0], mid[:, 1])).sum())
    assert cost.of_pieces(xy, lengths) == pytest.approx(expected, rel=1e-12)
    assert expected > lengths.sum() * 1.05  # the path crosses the dear regions
    uniform = EdgeCost(world_with(bounds=(0, 0, 8, 6), default_cost=1.0), 0.5)
    assert uniform.flat is None and uniform.of_pieces(xy, lengths) == pytest.approx(lengths.sum())


def test_the_search_and_the_connection_checker_cost_a_primitive_alike():
    world = small_world()
    lattice = Lattice(VehicleParams(), 1, 0.0, 0.05)
    costs = EdgeCost(world, lattice.reach).primitives(lattice)
    spacing = lattice.reach / lattice.samples_per_action * (1 + 1e-9)  # the planner's checker spacing
    checker = ConnectionChecker(world, lattice.reach, spacing)
    rho = lattice.vehicle.min_turning_radius
    rng = np.random.default_rng(6)
    compared = 0
    for _ in range(40):
        x, y, m = rng.uniform(0.5, 2.8), rng.uniform(0.5, 5.5), int(rng.integers(lattice.n_headings))
        theta = float(lattice.heading(m))
        for a, (prim, length) in enumerate(zip(lattice.motions, lattice.lengths)):
            letter = "L" if prim.steering > 0 else "R" if prim.steering < 0 else "S"
            path = DubinsPath((x, y, theta), letter, (length,), rho)
            by_checker = checker.cost(path.sample(spacing).poses, path.length)
            by_search = costs(m, x, y)[a]
            if math.isfinite(by_checker):
                assert by_search == pytest.approx(by_checker, rel=1e-9)
                compared += 1
    assert compared > 60
