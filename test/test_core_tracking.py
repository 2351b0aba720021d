"""The simulated car (simulation.py) and the path tracker (tracking.py), issue 21; no ROS.

Bounds used below (TXT-1: L = 0.33 m, phi_max = pi/6, rho = 0.572 m, servo r = 3 rad/s, 50 Hz):

* Dubins junction: at a jump from straight to full lock the servo needs T = phi_max / r = 0.175 s
  to reach the lock, turning less than the path meanwhile; afterwards car and path both drive
  circles of radius rho, and the car cannot turn tighter than the path, so its cross-track
  error stays within the distance |dC| between the two circles' centres, which
  :func:`junction_bound` integrates from the ramp (91 mm at 1 m/s, 183 mm at 2 m/s).
* Continuous curvature at sigma_max = r / (v L): the feed-forward asks at most the servo's rate,
  and the held steer is off the path's curvature only where a clothoid meets an arc or a
  straight, for at most a control step plus a path sample: a heading kick of at most
  eps = sigma ((v dt)^2 / 2 + h^2 / 8) (h = 0.05 m the path's spacing), whose lateral peak
  under the critically damped loop (lambda = 2 1/m) is eps / (e lambda).  A turn has four such
  corners: the bound is 4 eps / (e lambda), 3.4 mm at 1 m/s, within the issue's 1 cm target.
"""

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from terrain_planner.errors import InvalidInput
from terrain_planner.planner import Planner
from terrain_planner.scenario import load_scenario
from terrain_planner.settings import PlannerSettings
from terrain_planner.simulation import CarModel, CarState, Servo, advance
from terrain_planner.tracking import CurvatureTracker, PurePursuit, Reference, TrackingReport, drive
from terrain_planner.world import World

from core_helpers import box

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
import quality_worlds  # noqa: E402

TXT1 = CarModel.txt1()
LAMBDA = CurvatureTracker().natural_frequency / CurvatureTracker().design_speed   # [1/m]
REPORT_KEYS = {"max_cross_track_m", "rms_cross_track_m", "max_heading_error_rad", "steering_rate_saturated_s",
               "max_lateral_accel", "max_lateral_jerk", "final_position_error_m", "reached_goal", "collisions"}


def largest_steering_jump(poses, model: CarModel) -> float:
    """The largest change of steering angle atan(L kappa) between consecutive steps of a path in one
    gear [rad]:
    :func:`junction_bound` is derived for jumps of at most the lock (straight to full lock), not for
    a full-left to full-right reversal, which takes the servo twice as long."""
    ref = Reference.from_poses(poses)
    jumps = np.abs(np.diff(np.arctan(model.wheelbase * ref.step_curvature)))
    same_gear = ref.step_direction[1:] == ref.step_direction[:-1]   # at a cusp the car stands while the servo turns
    return float(jumps[same_gear].max(initial=0.0))


def junction_bound(model: CarModel, steps: int = 20000) -> float:
    """|dC| [m]: distance between the centres of the path's full-lock circle and the car's after the
    servo ramps from straight to full lock at its rate, starting at the junction (fine midpoint
    integration, independent of simulation.advance)."""
    L, r, v, lock = model.wheelbase, model.max_steering_rate, model.speed, model.max_steer
    T = lock / r
    dt = T / steps
    x = y = th = 0.0
    for k in range(steps):
        kappa = math.tan(r * (k + 0.5) * dt) / L
        ds = v * dt
        x += ds * math.cos(th + 0.5 * kappa * ds)
        y += ds * math.sin(th + 0.5 * kappa * ds)
        th += kappa * ds
    rho = model.min_turning_radius
    return math.hypot(x - rho * math.sin(th), y + rho * math.cos(th) - rho)


def cc_bound(model: CarModel, spacing: float = 0.05) -> float:
    """4 eps / (e lambda) [m], the module docstring's bound on a CC path's cross-track error."""
    sigma = model.max_steering_rate / (model.speed * model.wheelbase)
    eps = sigma * ((model.speed * model.dt) ** 2 / 2 + spacing ** 2 / 8)
    return 4 * eps / (math.e * LAMBDA)


def settings_for(settings: PlannerSettings, speed: float, cc: bool) -> PlannerSettings:
    """``settings`` with sigma_max = r / (v L) for ``speed`` and continuous curvature on or off."""
    veh = settings.vehicle
    veh = dataclasses.replace(veh, max_curvature_rate=veh.max_steering_rate / (speed * veh.wheelbase))
    return dataclasses.replace(settings, vehicle=veh, continuous_curvature=cc)


@pytest.fixture(scope="module")
def two_walls_plans():
    world, start, goal = quality_worlds.two_walls()
    plans = {cc: Planner(settings_for(PlannerSettings(), 1.0, cc)).plan(world, start, goal) for cc in (True, False)}
    return world, goal, plans


@pytest.fixture(scope="module")
def exp2_plans():
    sc = load_scenario(ROOT / "config" / "scenarios" / "exp2_large_area.yaml")
    plans = {cc: Planner(settings_for(sc.settings, 1.0, cc)).plan(sc.world, sc.start, sc.goal) for cc in (True, False)}
    return sc, plans


# --- the car model ------------------------------------------------------------------------------

def test_full_lock_circle_closes_after_two_pi_rho():
    rho = TXT1.min_turning_radius
    n = 400
    state = CarState(1.0, 2.0, 0.3)
    for _ in range(n):
        state = advance(state, TXT1.max_steer, 2 * math.pi * rho / n, TXT1.wheelbase)
    assert math.hypot(state.x - 1.0, state.y - 2.0) < 1e-9
    assert abs(math.remainder(state.yaw - 0.3, 2 * math.pi)) < 1e-9
    # Half-way round it is 2 rho across, to the left.
    half = CarState(0.0, 0.0, 0.0)
    half = advance(half, TXT1.max_steer, math.pi * rho, TXT1.wheelbase)
    assert half.x == pytest.approx(0.0, abs=1e-9) and half.y == pytest.approx(2 * rho, abs=1e-9)


@pytest.mark.parametrize("steer,distance", [(0.3, 0.5), (-0.5, 0.2), (0.2, -0.4), (0.0, 0.3), (1e-12, 0.3)])
def test_exact_arc_agrees_with_fine_numerical_integration(steer, distance):
    L = 0.33
    start = CarState(0.5, -0.2, 1.0)
    exact = advance(start, steer, distance, L)
    n = 20000
    x, y, th = start.x, start.y, start.yaw
    kappa = math.tan(steer) / L
    ds = distance / n
    for _ in range(n):   # RK2 midpoint in arc length
        mid = th + 0.5 * kappa * ds
        x += ds * math.cos(mid) * (1 - (kappa * ds) ** 2 / 24)
        y += ds * math.sin(mid) * (1 - (kappa * ds) ** 2 / 24)
        th += kappa * ds
    assert exact.x == pytest.approx(x, abs=1e-9)
    assert exact.y == pytest.approx(y, abs=1e-9)
    assert abs(math.remainder(exact.yaw - th, 2 * math.pi)) < 1e-9
    # Reversing the same arc comes back.
    back = advance(exact, steer, -distance, L)
    assert math.hypot(back.x - start.x, back.y - start.y) < 1e-12


def test_servo_rate_and_steering_limits_hold_at_every_step():
    rng = np.random.default_rng(7)
    model = CarModel.txt1(steering_lag=0.05, dead_time=0.04)
    servo = Servo(model)
    step = model.max_steering_rate * model.dt
    previous = servo.steer
    saturated = 0
    for command in rng.uniform(-1.5, 1.5, 2000):
        steer = servo.update(command)
        assert abs(steer - previous) <= step * (1 + 1e-12)
        assert abs(steer) <= model.max_steer
        saturated += servo.saturated
        previous = steer
    assert saturated > 100   # random commands do hit the limit, and it is reported


def test_lag_and_dead_time_delay_a_step_command_as_stated():
    tau, dead = 0.1, 0.1
    model = CarModel.txt1(max_steering_rate=1000.0, steering_lag=tau, dead_time=dead)
    assert model.dead_steps == 5
    servo = Servo(model)
    u = 0.2
    out = [servo.update(u) for _ in range(40)]
    assert out[:5] == [0.0] * 5                               # nothing moves for the dead time
    for k in range(5, 40):                                     # then the exact first-order step
        assert out[k] == pytest.approx(u * (1 - math.exp(-(k - 4) * model.dt / tau)), rel=1e-12)
    # Without lag and dead time the rate limit alone: a ramp of r dt a step.
    servo = Servo(CarModel.txt1())
    ramp = [servo.update(0.5) for _ in range(12)]
    assert ramp[0] == pytest.approx(0.06) and ramp[7] == pytest.approx(0.48) and ramp[8] == pytest.approx(0.5)
    assert servo.settled(0.5)


@pytest.mark.parametrize("field,value", [("wheelbase", 0.0), ("max_steer", 1.6), ("max_steering_rate", -1.0),
                                         ("steering_lag", -0.1), ("dead_time", float("nan")), ("control_rate", 0),
                                         ("speed", float("inf")), ("max_lateral_accel", 0.0), ("speed_error", -1.0),
                                         ("initial_error", (0.1, 0.2)), ("wheelbase", True)])
def test_car_model_refuses_bad_fields_naming_them(field, value):
    with pytest.raises(InvalidInput, match=field.split("[")[0]):
        CarModel.txt1(**{field: value})


def test_car_model_from_vehicle_and_txt1():
    veh = PlannerSettings().vehicle
    model = CarModel.from_vehicle(veh, steering_lag=0.02)
    assert (model.wheelbase, model.max_steer, model.max_steering_rate, model.speed) == \
        (veh.wheelbase, veh.max_steer, veh.max_steering_rate, veh.velocity)
    assert model.steering_lag == 0.02 and model.min_turning_radius == pytest.approx(veh.min_turning_radius)
    assert CarModel.txt1(speed=2.0).speed == 2.0 and CarModel.txt1().control_rate == 50.0


# --- the reference ------------------------------------------------------------------------------

def test_reference_curvature_is_the_steering_curvature_forward_and_in_reverse():
    R = 1.5
    th = np.linspace(0.0, 1.0, 41)
    forward = np.column_stack([R * np.sin(th), R * (1 - np.cos(th)), th])       # left turn, forward
    ref = Reference.from_poses(forward)
    assert ref.directions == (1,) and ref.length == pytest.approx(R * 1.0)
    assert np.allclose(ref.curvature, 1 / R)
    # Backing along a left circle with the wheels turned left: the heading falls as the car goes.
    back = np.column_stack([R * np.sin(-th), R * (1 - np.cos(-th)), -th])
    ref = Reference.from_poses(back)
    assert ref.directions == (-1,)
    assert np.allclose(ref.curvature, 1 / R)
    x, y, yaw = ref.pose(0.5 * R)
    assert (x, y, yaw) == pytest.approx((R * math.sin(-0.5), R * (1 - math.cos(-0.5)), -0.5), abs=1e-9)


def test_reference_splits_at_a_cusp():
    out = np.column_stack([np.linspace(0, 1, 11), np.zeros(11), np.zeros(11)])
    back = np.column_stack([np.linspace(1, 0.5, 6), np.linspace(0, 0, 6), np.zeros(6)])
    ref = Reference.from_poses(np.vstack([out, back]))     # the cusp point given twice
    assert ref.directions == (1, -1) and ref.cusps == 1
    assert ref.segment_range(0) == pytest.approx((0.0, 1.0)) and ref.segment_range(1) == pytest.approx((1.0, 1.5))
    with pytest.raises(InvalidInput, match="shape"):
        Reference.from_poses(np.zeros((4, 2)))


# --- the tracker --------------------------------------------------------------------------------

def test_cc_path_on_two_walls_is_followed_within_the_derived_bound_without_rate_saturation(two_walls_plans):
    """CC path from the real planner, TXT-1 at 1 m/s, servo 3 rad/s: max cross-track within
    4 eps / (e lambda) (module docstring, 3.4 mm), no time at the rate limit; the Dubins path of the
    same world is followed worse (its junctions cost what :func:`junction_bound` says at most)."""
    world, goal, plans = two_walls_plans
    assert plans[True].continuous_curvature
    cc = drive(plans[True].path, TXT1, world=world, goal=goal, goal_tolerance=plans[True].goal_half_width)
    rep = cc.report
    assert rep.max_cross_track_m <= cc_bound(TXT1) < 0.01
    assert rep.steering_rate_saturated_s == 0.0
    assert rep.reached_goal and rep.collisions == 0 and rep.final_position_error_m < 0.005
    assert rep.max_lateral_accel == pytest.approx(TXT1.speed ** 2 / TXT1.min_turning_radius, rel=0.01)
    dubins = drive(plans[False].path, TXT1, world=world, goal=goal).report
    assert largest_steering_jump(plans[False].path, TXT1) <= 1.01 * TXT1.max_steer   # the bound's premise
    assert 3 * rep.max_cross_track_m < dubins.max_cross_track_m <= junction_bound(TXT1)
    assert dubins.steering_rate_saturated_s > 0
    assert set(rep.to_dict()) == REPORT_KEYS


def test_cc_path_on_exp2_large_area_within_the_derived_bound(exp2_plans):
    """exp2_large_area at 1 m/s: CC within 4 eps / (e lambda) and never at the rate limit; Dubins
    within |dC| (junction_bound), and the tracker's feed-forward reads the servo's delay ahead, so a
    lagging servo (30 ms lag, 20 ms dead time) still stays within the issue's 1 cm."""
    sc, plans = exp2_plans
    rep = drive(plans[True].path, TXT1, world=sc.world, goal=sc.goal,
                goal_tolerance=plans[True].goal_half_width).report
    assert rep.max_cross_track_m <= cc_bound(TXT1)
    assert rep.steering_rate_saturated_s == 0.0 and rep.reached_goal and rep.collisions == 0
    lagging = CarModel.txt1(steering_lag=0.03, dead_time=0.02)
    assert drive(plans[True].path, lagging).report.max_cross_track_m < 0.01
    unpreviewed = CurvatureTracker.for_model(lagging, preview=0.0)
    assert drive(plans[True].path, lagging, unpreviewed).report.max_cross_track_m > \
        drive(plans[True].path, lagging).report.max_cross_track_m
    dubins = drive(plans[False].path, TXT1, world=sc.world).report
    assert largest_steering_jump(plans[False].path, TXT1) <= 1.01 * TXT1.max_steer   # the bound's premise
    assert rep.max_cross_track_m < dubins.max_cross_track_m <= junction_bound(TXT1)


@pytest.mark.parametrize("speed", [1.0, 2.0])
def test_error_after_a_dubins_junction_is_within_its_derived_bound(speed):
    """Straight, then a full-lock quarter turn, then straight: the cross-track error after the jump
    of curvature stays within |dC| (junction_bound: 91 mm at 1 m/s), is not small (the jump is
    real), and has decayed 2 m down the final straight."""
    model = CarModel.txt1(speed=speed)
    rho = model.min_turning_radius
    h = 0.05
    a = np.column_stack([np.arange(0, 2 + h / 2, h), np.zeros(41), np.zeros(41)])
    th = np.linspace(0, math.pi / 2, 37)[1:]
    arc = np.column_stack([2 + rho * np.sin(th), rho * (1 - np.cos(th)), th])
    up = np.arange(h, 3 + h / 2, h)
    b = np.column_stack([np.full(len(up), 2 + rho), rho + up, np.full(len(up), math.pi / 2)])
    poses = np.vstack([a, arc, b])
    d = drive(poses, model)
    bound = junction_bound(model)
    assert 0.1 * bound < d.report.max_cross_track_m <= bound
    late = d.progress > d.reference.length - 1.0
    assert np.abs(d.cross_track[late]).max() < 0.05 * bound
    assert d.report.reached_goal


def test_reeds_shepp_path_with_a_cusp_reaches_its_goal():
    """The dead-end aisle (motion_model reeds_shepp), goal heading pi: the car backs out, stops on the
    cusp, turns its wheels standing, and drives forward to the goal, without touching a wall."""
    sc = load_scenario(ROOT / "config" / "scenarios" / "dead_end_aisle.yaml")
    goal = (2.0, 2.0, math.pi)
    settings = dataclasses.replace(sc.settings, goal_heading=True, goal_heading_tolerance=0.2)
    result = Planner(settings).plan(sc.world, sc.start, goal)
    assert result.cusps == 1
    d = drive(result.path, CarModel.from_vehicle(settings.vehicle), world=sc.world, footprint=result.footprint,
              goal=goal, goal_tolerance=result.goal_half_width, heading_tolerance=0.2)
    assert set(d.direction) == {1, -1}
    assert d.report.reached_goal and d.report.collisions == 0
    assert largest_steering_jump(result.path, TXT1) <= 1.01 * TXT1.max_steer   # the bound's premise
    assert d.report.max_cross_track_m <= junction_bound(TXT1)
    # It stood on the cusp: the first sample in the new gear stands, level with the cusp point (its
    # distance from it no more than the cross-track error and 2 mm along).
    first = int(np.flatnonzero(np.diff(d.direction))[0]) + 1
    assert d.speed[first] == 0.0
    b = d.reference.segments[0][1]
    gap = math.hypot(d.x[first] - d.reference.x[b], d.y[first] - d.reference.y[b])
    assert gap <= math.hypot(d.cross_track[first], 2e-3)
    assert d.progress.max() == pytest.approx(d.reference.length, abs=1e-3)


def test_an_initial_pose_error_decays():
    """10 cm to the left and 0.1 rad off on a 6 m straight: the critically damped loop (lambda 2 1/m)
    brings it down like (1 + lambda s) exp(-lambda s), under 1 mm after 5 m, without overshooting
    by more than a tenth of it."""
    poses = np.column_stack([np.linspace(0, 6, 121), np.zeros(121), np.zeros(121)])
    d = drive(poses, CarModel.txt1(initial_error=(0.0, 0.1, 0.1)))
    assert d.cross_track[0] == pytest.approx(0.1) and d.heading_error[0] == pytest.approx(0.1)
    assert np.abs(d.cross_track[d.progress > 5.0]).max() < 0.001
    assert d.cross_track.min() > -0.01
    assert d.report.reached_goal


def test_speed_error_and_lateral_accel_limit():
    """A 20 % fast car still follows a straight; with a lateral-acceleration limit the car slows on an
    arc to sqrt(a / |kappa|)."""
    rho = TXT1.min_turning_radius
    th = np.linspace(0, math.pi, 61)
    arc = np.column_stack([rho * np.sin(th), rho * (1 - np.cos(th)), th])
    d = drive(arc, CarModel.txt1(max_lateral_accel=1.0))
    moving = d.speed[1:-2]
    assert moving.max() == pytest.approx(math.sqrt(1.0 * rho), rel=1e-6)
    assert d.report.max_lateral_accel <= 1.0 + 1e-6
    fast = drive(arc, CarModel.txt1(speed_error=0.2))
    assert fast.speed.max() == pytest.approx(1.2) and fast.report.reached_goal


def test_pure_pursuit_behind_the_same_interface(exp2_plans):
    """Nav2's pure-pursuit core reaches the goal too, but cuts the corners (no feed-forward, a 0.9 m
    look-ahead against a 0.57 m turning radius): many times the curvature tracker's error."""
    sc, plans = exp2_plans
    pp = drive(plans[True].path, TXT1, PurePursuit.for_model(TXT1), goal=sc.goal,
               goal_tolerance=plans[True].goal_half_width).report
    assert pp.reached_goal
    assert pp.max_cross_track_m > 10 * drive(plans[True].path, TXT1).report.max_cross_track_m
    assert PurePursuit().lookahead(1.0) == 0.9 and PurePursuit().lookahead(0.1) == 0.3


def test_collisions_are_counted_with_the_world():
    world = World((0.0, 0.0, 10.0, 4.0), [box(4.0, 1.5, 5.0, 2.5)])
    poses = np.column_stack([np.linspace(1, 8, 141), np.full(141, 2.0), np.zeros(141)])
    rep = drive(poses, TXT1, world=world).report
    assert rep.collisions > 0
    assert drive(poses, TXT1).report.collisions == 0
    clear = np.column_stack([np.linspace(1, 8, 141), np.full(141, 0.5), np.zeros(141)])
    assert drive(clear, TXT1, world=world, footprint=((0.4, 0.2), (0.4, -0.2), (-0.1, -0.2), (-0.1, 0.2))) \
        .report.collisions == 0


def test_drive_arrays_and_report():
    poses = np.column_stack([np.linspace(0, 2, 41), np.zeros(41), np.zeros(41)])
    d = drive(poses, TXT1, goal=(2.0, 0.0, 0.0))
    n = len(d.t)
    for name in ("x", "y", "yaw", "steer", "steer_command", "planned_curvature", "cross_track", "heading_error",
                 "speed"):
        assert len(getattr(d, name)) == n
    assert np.allclose(np.diff(d.t), TXT1.dt)
    assert d.report.reached_goal and d.report.final_position_error_m < 1e-3
    assert isinstance(d.report, TrackingReport) and set(d.report.to_dict()) == REPORT_KEYS
    assert not drive(poses, TXT1, goal=(3.0, 0.0), goal_tolerance=0.1).report.reached_goal
    with pytest.raises(InvalidInput, match="goal_tolerance"):
        drive(poses, TXT1, goal_tolerance=0.0)
    with pytest.raises(InvalidInput, match="model"):
        drive(poses, "txt1")


def test_dead_time_rounds_half_a_step_up():
    """At 50 Hz: 0.01 s is half a step (1), 0.03 s one and a half (2), 0.05 s two and a half (3)."""
    assert [CarModel.txt1(dead_time=t).dead_steps for t in (0.0, 0.01, 0.03, 0.05, 0.07)] == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("overrides", [dict(speed_error=-0.7), dict(max_lateral_accel=0.1)],
                         ids=["slow_by_70_percent", "lateral_accel_0.1"])
def test_a_slowed_car_still_has_time_to_reach_the_goal(overrides):
    """The drive's time limit counts the slowest speed the car drives, not the commanded one."""
    model = CarModel.txt1(**overrides)
    rho = model.min_turning_radius
    th = np.linspace(0.0, math.pi, 60)
    poses = np.column_stack([rho * np.sin(th), rho * (1 - np.cos(th)), th])
    d = drive(poses, model)
    assert d.report.reached_goal and d.report.final_position_error_m < 0.01


def test_a_command_beyond_the_lock_is_the_lock_not_the_rate_limit():
    servo = Servo(TXT1, steer=TXT1.max_steer)
    servo.update(2 * TXT1.max_steer)
    assert servo.steer == TXT1.max_steer and not servo.saturated
