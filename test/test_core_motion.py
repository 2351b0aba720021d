"""The steering interface and the motion model (terrain_planner.steering, terrain_planner.vehicle; no ROS).

* Every family's path offers the same members, and ``sample(spacing)`` one shape (poses, a
  curvature per pose, a direction per interval); ``positions`` walks the same points in closed form.
* Every family's :class:`Steering` answers the same questions with the same rules: candidates
  shortest first, lengths equal to the shortest path's, input refused the same way.
* :class:`MotionModel` is built once from the settings and decides what a string and a flag used to
  (primitives, steering family, heuristic neighbourhood, penalties), checking the penalties once.
* A new model is data: half-lock primitives (half the steering angle, besides the usual three) plan
  on a small world, and the search uses them.
"""

import dataclasses
import math

import numpy as np
import pytest

from core_helpers import assert_valid, box, world_with
from terrain_planner.errors import InvalidInput
from terrain_planner.planner import Planner
from terrain_planner.settings import PlannerSettings
from terrain_planner.steering import ContinuousCurvature, Dubins, ReedsShepp
from terrain_planner.vehicle import MOTION_MODELS, Lattice, MotionModel, Primitive, VehicleParams

TXT1 = VehicleParams()
RHO = TXT1.min_turning_radius
FAMILIES = {"dubins": Dubins(RHO), "reeds_shepp": ReedsShepp(RHO),
            "cc": ContinuousCurvature(1.0 / RHO, TXT1.curvature_rate)}
START = (1.0, 2.0, 0.3)
GOALS = [(4.0, 3.0, 1.2), (1.5, 2.2, 0.3 + math.pi), (0.2, 1.0, -2.0), (6.0, -1.0, 0.0)]


# --------------------------------------------------------------------------- the steering interface


@pytest.mark.parametrize("family", list(FAMILIES))
@pytest.mark.parametrize("goal", GOALS)
def test_every_family_samples_one_shape(family, goal):
    steering = FAMILIES[family]
    path = steering.shortest(START, goal)
    for name in ("start", "end", "word", "length", "reverse_length", "cusps", "end_directions"):
        getattr(path, name)
    samples = path.sample(0.05)
    m = len(samples.poses)
    assert samples.poses.shape == (m, 3) and samples.curvature.shape == (m,) and samples.directions.shape == (m - 1,)
    assert samples.directions.dtype.kind == "i" and set(samples.directions.tolist()) <= {-1, 1}
    assert tuple(samples.poses[0]) == tuple(START) and tuple(samples.poses[-1]) == tuple(path.end)
    assert np.all(np.abs(samples.curvature) <= 1.0 / RHO * (1 + 1e-12))
    # The reverse length, cusps and end directions the path states are those its samples drive.
    steps = np.hypot(*np.diff(samples.poses[:, :2], axis=0).T)
    assert steps[samples.directions < 0].sum() == pytest.approx(path.reverse_length, abs=1e-3 * path.length)
    assert int(np.count_nonzero(np.diff(samples.directions))) == path.cusps
    assert path.end_directions == (samples.directions[0], samples.directions[-1])
    assert path.reverse_length == 0.0 or steering.reverses


@pytest.mark.parametrize("family", ["dubins", "reeds_shepp"])
@pytest.mark.parametrize("goal", GOALS)
def test_positions_walk_the_sampled_points(family, goal):
    """The cheap first look of the connection checker sees the path that is checked: reverse
    segments included (the walk once skipped them and went on from a pose the car never reached)."""
    path = FAMILIES[family].shortest(START, goal)
    for step in (0.05, 0.4):
        assert np.allclose(path.positions(step), path.sample(step).poses[:, :2], atol=1e-9)


def test_cc_positions_are_its_samples():
    path = FAMILIES["cc"].shortest(START, GOALS[0])
    assert np.array_equal(np.array(path.positions(0.3)), path.sample(0.3).poses[:, :2])


@pytest.mark.parametrize("family", list(FAMILIES))
def test_every_steering_answers_alike(family):
    steering = FAMILIES[family]
    for goal in GOALS:
        shortest = steering.shortest(START, goal)
        candidates = steering.candidates(START, goal)
        lengths = [p.length for p in candidates]
        assert lengths == sorted(lengths) and lengths[0] == pytest.approx(shortest.length, abs=1e-9)
        assert steering.length(START, goal) == pytest.approx(shortest.length, abs=1e-9)
        for path in candidates:
            assert np.allclose(np.r_[path.end[:2], math.remainder(path.end[2] - goal[2], 2 * math.pi)],
                               np.r_[goal[:2], 0.0], atol=1e-8)
        to_point = steering.shortest_to_point(START, goal[:2])
        assert steering.candidates_to_point(START, goal[:2])[0].length == to_point.length
        assert steering.length_to_point(START, goal[:2]) == pytest.approx(to_point.length, abs=1e-12)
        assert np.allclose(to_point.end[:2], goal[:2], atol=1e-8)


@pytest.mark.parametrize("family", list(FAMILIES))
@pytest.mark.parametrize("bad", ["123", (0.0, "1", 0.0), (1.0, 2.0), (math.nan, 0.0, 0.0), None])
def test_every_family_refuses_the_same_poses(family, bad):
    """One pose check: a string is never a number (the CC family once read "1" as 1.0)."""
    steering = FAMILIES[family]
    for call in (lambda: steering.shortest(bad, GOALS[0]), lambda: steering.candidates(START, bad),
                 lambda: steering.shortest_to_point(bad, (1.0, 1.0))):
        with pytest.raises(InvalidInput, match="start|goal"):
            call()
    with pytest.raises(InvalidInput, match="point"):
        steering.shortest_to_point(START, "12")


@pytest.mark.parametrize("make", [lambda: Dubins(0.0), lambda: ReedsShepp("1"), lambda: Dubins(math.inf),
                                  lambda: ContinuousCurvature(1.7, -1.0), lambda: ContinuousCurvature(None, 1.0)])
def test_steering_parameters_are_checked_when_built(make):
    with pytest.raises(InvalidInput, match="rho|kappa_max|sigma_max"):
        make()


# --------------------------------------------------------------------------- the motion model


def test_the_settings_build_their_model_once():
    s = PlannerSettings()
    assert s.motion is s.motion
    model = s.motion
    assert (model.name, model.primitives, model.steering, model.heuristic) == (
        "dubins", MOTION_MODELS["dubins"], Dubins(RHO), "dubins")
    assert not model.reverses and model.backward_factor == 1.0 and model.junction is None
    rs = PlannerSettings(motion_model="reeds_shepp", reverse_penalty=3.0, change_direction_penalty=0.5).motion
    assert (rs.name, rs.primitives, rs.steering, rs.heuristic) == (
        "reeds_shepp", MOTION_MODELS["reeds_shepp"], ReedsShepp(RHO), "reeds_shepp")
    assert rs.reverses and rs.backward_factor == 3.0 and rs.change_direction_penalty == 0.5
    # Paper mode: the paper's forward car, whatever motion_model says; a chosen heuristic is kept.
    paper = PlannerSettings(motion_model="reeds_shepp", paper_mode=True, heuristic="manhattan").motion
    assert (paper.name, paper.steering, paper.heuristic) == ("dubins", Dubins(RHO), "manhattan")
    assert paper.backward_factor == 1.0
    # What the settings still say is read from the model.
    assert PlannerSettings(motion_model="reeds_shepp").reverses and not PlannerSettings().reverses
    assert PlannerSettings(motion_model="reeds_shepp").search_heuristic == "reeds_shepp"


@pytest.mark.parametrize("changes, match", [
    ({"reverse_penalty": 0.5}, "reverse_penalty"), ({"reverse_penalty": math.nan}, "reverse_penalty"),
    ({"reverse_penalty": "2"}, "reverse_penalty"), ({"change_direction_penalty": -1.0}, "change_direction_penalty"),
    ({"motion_model": "omni"}, "motion_model"), ({"motion_model": "omni", "paper_mode": True}, "motion_model"),
    ({"reverse_penalty": 0.5, "paper_mode": True}, "reverse_penalty"),
])
def test_bad_models_are_refused_by_the_one_check(changes, match):
    with pytest.raises(InvalidInput, match=match):
        PlannerSettings(**changes)
    if "motion_model" not in changes and "paper_mode" not in changes:
        with pytest.raises(InvalidInput, match=match):
            MotionModel("x", MOTION_MODELS["reeds_shepp"], ReedsShepp(RHO), **changes)


def test_the_lattice_takes_its_primitives_and_penalties_from_the_model():
    model = MotionModel.named("reeds_shepp", TXT1, reverse_penalty=2.5)
    lattice = Lattice(TXT1, 2, motion=model)
    assert lattice.motions == MOTION_MODELS["reeds_shepp"] and lattice.cost_factors == (1.0,) * 3 + (2.5,) * 3
    assert Lattice(TXT1, 2).motion == MotionModel.named("dubins", TXT1)
    with pytest.raises(InvalidInput, match="motion"):
        Lattice(TXT1, 2, motion="reeds_shepp")


def test_the_lower_bound_is_the_steerings_shortest_length():
    for name in ("dubins", "reeds_shepp"):
        model = MotionModel.named(name, TXT1)
        assert model.lower_bound(START, GOALS[1]) == model.steering.length(START, GOALS[1])
        assert model.lower_bound(START, GOALS[1][:2]) == model.steering.length_to_point(START, GOALS[1][:2])
    # Backing up 0.5 m: the reversing car's bound is the straight, the forward car's a loop.
    behind = (START[0] - 0.5 * math.cos(START[2]), START[1] - 0.5 * math.sin(START[2]), START[2])
    assert MotionModel.named("reeds_shepp", TXT1).lower_bound(START, behind) == pytest.approx(0.5)
    assert MotionModel.named("dubins", TXT1).lower_bound(START, behind) > 2 * math.pi * RHO


# --------------------------------------------------------------------------- a new model, by data


def half_lock(vehicle: VehicleParams) -> MotionModel:
    """The paper's three actions and two more at half the steering angle: curvature
    tan(phi_max / 2) / L, as a fraction of full lock, driven just long enough to turn one lattice
    heading (about 2.15 actions for the TXT-1)."""
    fraction = math.tan(vehicle.max_steer / 2) / math.tan(vehicle.max_steer)
    gentle = (Primitive(-fraction, 1, 1 / fraction), Primitive(fraction, 1, 1 / fraction))
    return MotionModel("half_lock", MOTION_MODELS["dubins"] + gentle, Dubins(vehicle.min_turning_radius))


def test_half_lock_primitives_end_on_the_lattice():
    model = half_lock(TXT1)
    fraction = model.primitives[-1].steering
    assert 0.4 < fraction < 0.5 and [p.turn for p in model.primitives] == [-1, 0, 1, -1, 1]
    lattice = Lattice(TXT1, 2, heading_offset=0.3, motion=model)
    assert lattice.lengths[3] == pytest.approx(lattice.step / fraction) and lattice.reach == lattice.lengths[3]
    for k in range(lattice.n_headings):
        for a, prim in enumerate(model.primitives):
            dx, dy, theta = lattice.primitives[k, a, -1]
            assert theta == pytest.approx(float(lattice.heading(k + prim.turn)), abs=1e-12)
            # The arc of radius rho / fraction, in closed form.
            radius = RHO / abs(prim.steering) if prim.steering else math.inf
            if prim.steering:
                assert math.hypot(dx, dy) == pytest.approx(2 * radius * math.sin(lattice.dtheta / 2), rel=1e-12)
    # A primitive that would end between two lattice headings is refused.
    with pytest.raises(InvalidInput, match="lattice heading"):
        Primitive(0.5, 1, 1.0)
    with pytest.raises(InvalidInput, match="steering"):
        Primitive(1.5, 1, 1.0)


def test_a_half_lock_model_plans_and_uses_its_gentle_turns():
    """Planned with the paper's settings (no shots, no optimisation: the path is the lattice's own)
    on a small world with a wall; every plan is valid, and the search takes half-lock turns."""
    world = world_with(bounds=(0, 0, 12, 10), obstacles=[box(5.0, 0.0, 5.6, 5.5)])
    settings = PlannerSettings(paper_mode=True, max_resolution=3)
    model = half_lock(settings.vehicle)
    fraction = model.primitives[-1].steering
    used = 0
    for goal in [(9.0, 2.0), (10.0, 8.0), (3.0, 8.5), (9.5, 5.0)]:
        start = (1.0, 1.5, 0.0)
        result = Planner(settings, model).plan(world, start, goal)
        assert result.motion_model == "half_lock" and result.heuristic == "dubins"
        assert_valid(result, world, start, goal, settings)
        steering = np.abs(result.actions)
        assert np.all(np.isclose(steering, 0.0) | np.isclose(steering, 1.0) | np.isclose(steering, fraction))
        gentle = np.isclose(steering, fraction)
        if gentle.any():
            used += 1
            # The published path drives those turns at their own curvature, fraction / rho.
            assert np.isclose(np.abs(result.curvature), fraction / RHO).any()
        # Each state is one primitive from the last: a half-lock turn covers its longer arc.
        gaps = np.hypot(*np.diff(result.states[:, :2], axis=0).T)
        assert np.all(gaps[gentle] > 1.9 * result.step) and np.all(gaps[~gentle] <= result.step + 1e-9)
    # Measured: 3 of 4 (3 of 12, 1 of 13 and 1 of 11 primitives half-lock; the third goal needs none).
    assert used >= 2, f"half-lock turns in {used} of 4 plans"


def test_a_reversing_model_from_data_plans_too():
    """The same primitives as reeds_shepp, put together by hand: the plan is the named model's."""
    world = world_with(bounds=(0, 0, 8, 6), obstacles=[box(4.0, 0.0, 8.0, 2.2), box(4.0, 3.8, 8.0, 6.0)])
    settings = PlannerSettings(motion_model="reeds_shepp", continuous_curvature=False)
    by_hand = MotionModel("reeds_shepp", tuple(Primitive(a, d) for d in (1, -1) for a in (-1, 0, 1)),
                          ReedsShepp(RHO), settings.reverse_penalty, settings.change_direction_penalty,
                          "reeds_shepp")
    assert by_hand == settings.motion
    start, goal = (6.5, 3.0, 0.0), (1.0, 3.0, 0.0)
    named = Planner(settings).plan(world, start, goal)
    again = Planner(dataclasses.replace(settings), by_hand).plan(world, start, goal)
    assert np.array_equal(named.path, again.path) and named.cost == again.cost
    assert named.reverse_length > 0
