"""Exact Dubins kinematics and the per-level lattice."""

import math

import numpy as np
import pytest

from terrain_planner.errors import InvalidInput
from terrain_planner.vehicle import ACTIONS, Lattice, MotionModel, VehicleParams, arc_points

TXT1 = VehicleParams(1.0, 0.33, math.pi / 6)


def test_txt1_radius_and_step():
    assert TXT1.min_turning_radius == pytest.approx(0.5716, abs=1e-4)
    lattice = Lattice(TXT1, 1)
    assert lattice.dtheta == pytest.approx(math.pi / 2)
    assert lattice.dt == pytest.approx(0.8978, abs=1e-4)
    assert lattice.step == pytest.approx(0.8978, abs=1e-4)
    assert lattice.dx == pytest.approx(lattice.step)
    for level in (2, 3, 4):
        assert Lattice(TXT1, level).dx == pytest.approx(lattice.dx / level)


@pytest.mark.parametrize("action", ACTIONS)
def test_quarter_turns_are_exact(action):
    rho = TXT1.min_turning_radius
    x, y, theta = arc_points(0.0, action, rho * math.pi / 2, rho, 7)[-1]
    if action == 0:
        assert (x, y) == pytest.approx((rho * math.pi / 2, 0.0))
    else:
        assert (x, y, theta) == pytest.approx((rho, action * rho, action * math.pi / 2))


@pytest.mark.parametrize("action", (-1, 1))
@pytest.mark.parametrize("theta", (0.0, 0.7, -2.5))
def test_arcs_keep_the_minimum_radius(action, theta):
    rho = TXT1.min_turning_radius
    pts = arc_points(theta, action, 1.3, rho, 50)
    centre = np.array([-action * rho * math.sin(theta), action * rho * math.cos(theta)])
    assert np.hypot(*(pts[:, :2] - centre).T) == pytest.approx(np.full(51, rho))
    # Heading is the tangent: it changes at exactly 1 / rho per metre.
    assert np.diff(pts[:, 2]) == pytest.approx(np.full(50, action * 1.3 / 50 / rho))


@pytest.mark.parametrize("level", (1, 2, 3, 4))
def test_primitives_land_on_lattice_headings(level):
    offset = 0.3
    lattice = Lattice(TXT1, level, heading_offset=offset)
    prims = lattice.primitives
    for k in range(lattice.n_headings):
        for a_index, action in enumerate(ACTIONS):
            end_heading = prims[k, a_index, -1, 2]
            assert end_heading == pytest.approx(offset + (k + action) * lattice.dtheta)
            assert lattice.successor_heading[k, a_index] == (k + action) % lattice.n_headings
            # Arc length of every action is one step: check along the samples.
            seg = np.diff(prims[k, a_index, :, :2], axis=0)
            assert np.hypot(*seg.T).sum() == pytest.approx(lattice.step, rel=1e-3)


@pytest.mark.parametrize("kwargs", [dict(velocity=0.0), dict(wheelbase=-1.0), dict(max_steer=0.0),
                                    dict(max_steer=math.pi / 2), dict(velocity=float("nan"))])
def test_bad_vehicles_are_rejected(kwargs):
    with pytest.raises(InvalidInput):
        VehicleParams(**kwargs)


def test_curvature_rate_comes_from_the_steering_rate_or_is_given():
    assert VehicleParams().curvature_rate == pytest.approx(3.0 / (1.0 * 0.33))
    assert VehicleParams(velocity=2.0, max_steering_rate=1.0).curvature_rate == pytest.approx(1.0 / 0.66)
    assert VehicleParams(max_curvature_rate=4.0).curvature_rate == 4.0
    for bad in (dict(max_steering_rate=0.0), dict(max_steering_rate=math.nan), dict(max_curvature_rate=-1.0)):
        with pytest.raises(InvalidInput, match="max_"):
            VehicleParams(**bad)


@pytest.mark.parametrize("level", (1, 2, 4))
def test_reeds_shepp_primitives_back_along_the_same_arcs(level):
    """Each reverse primitive ends where driving its forward twin from the end pose would come back
    to the start: it is the same arc, driven backwards, with the heading the robot's throughout."""
    fwd = Lattice(TXT1, level, heading_offset=0.2)
    rs = Lattice(TXT1, level, heading_offset=0.2, motion=MotionModel.named("reeds_shepp", TXT1, reverse_penalty=2.0))
    assert [p.direction for p in rs.motions] == [1, 1, 1, -1, -1, -1]
    assert rs.cost_factors == (1.0, 1.0, 1.0, 2.0, 2.0, 2.0)
    np.testing.assert_array_equal(rs.primitives[:, :3], fwd.primitives)
    K = rs.n_headings
    for k in range(K):
        for a_index, prim in enumerate(rs.motions[3:], start=3):
            dx, dy, theta = rs.primitives[k, a_index, -1]
            # Back along the arc: the robot faces the way it came, travel opposes the heading.
            seg = np.diff(rs.primitives[k, a_index, :, :2], axis=0)
            heading = rs.primitives[k, a_index, :-1, 2]
            assert (seg[:, 0] * np.cos(heading) + seg[:, 1] * np.sin(heading) < 0).all()
            assert rs.successor_heading[k, a_index] == (k - prim.steering) % K
            assert theta == pytest.approx(float(rs.heading(k - prim.steering)))
            # Driving forward from the end with the same steering returns to the start.
            back = arc_points(theta, prim.steering, rs.step, rs.vehicle.min_turning_radius, 4)[-1]
            assert back[:2] + (dx, dy) == pytest.approx((0.0, 0.0), abs=1e-12)


def test_bad_motion_models_and_penalties_are_refused():
    with pytest.raises(InvalidInput, match="motion_model"):
        MotionModel.named("omni", TXT1)
    with pytest.raises(InvalidInput, match="reverse_penalty"):
        MotionModel.named("reeds_shepp", TXT1, reverse_penalty=0.5)


def test_footprint_or_radius_not_both():
    with pytest.raises(InvalidInput, match="not both"):
        VehicleParams(footprint=((0.4, 0.2), (0.4, -0.2), (-0.1, -0.2), (-0.1, 0.2)), robot_radius=0.3)
    with pytest.raises(InvalidInput, match="footprint"):
        VehicleParams(footprint=((0.0, 0.0), (1.0, 0.0)))
    assert VehicleParams().outline is None
    assert VehicleParams(robot_radius=0.3).outline.circumradius >= 0.3
    # A YAML list of lists becomes hashable vertices, so settings stay frozen and comparable.
    v = VehicleParams(footprint=[[0.4, 0.2], [0.4, -0.2], [-0.1, -0.2], [-0.1, 0.2]])
    assert hash(v) == hash(VehicleParams(footprint=((0.4, 0.2), (0.4, -0.2), (-0.1, -0.2), (-0.1, 0.2))))
