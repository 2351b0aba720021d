"""``python -m terrain_planner track`` (issue 21 item 3): plan, drive with the simulated car, report.

Run in-process (``cli.main`` with argv) on exp2_large_area, the TXT-1 at 1 m/s with its 3 rad/s
servo.  The continuous-curvature path must be followed within the tracker's derived bound,
4 eps / (e lambda) with eps = sigma ((v dt)^2 / 2 + h^2 / 8) (test_core_tracking's module
docstring: 3.4 mm here), without time at the servo's rate limit; the Dubins path of the same
scenario (``--no-continuous-curvature``) jumps in curvature where arcs meet straights, so the
servo saturates and the error is several times larger.  No ROS.
"""
import contextlib
import io
import json
import math
from pathlib import Path

import pytest

from terrain_planner import cli
from terrain_planner.tracking import CurvatureTracker

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "config" / "scenarios" / "exp2_large_area.yaml"
FIGURES = {"max_cross_track_m": float, "rms_cross_track_m": float, "max_heading_error_rad": float,
           "steering_rate_saturated_s": float, "max_lateral_accel": float, "max_lateral_jerk": float,
           "final_position_error_m": float, "reached_goal": bool, "collisions": int}
CAR = {"wheelbase", "max_steer", "max_steering_rate", "steering_lag", "dead_time", "control_rate", "speed",
       "max_lateral_accel", "speed_error", "initial_error"}


def track(*argv):
    """Exit code, stdout and stderr of ``track ARGV...`` (argparse's exits included)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(["track", *map(str, argv)])
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def track_json(*argv):
    code, out, err = track(*argv, "--json")
    assert "Traceback" not in out + err, err
    return code, json.loads(out)


def cc_bound(speed=1.0, rate=3.0, wheelbase=0.33, control_rate=50.0, spacing=0.05) -> float:
    """4 eps / (e lambda) [m]: the curvature tracker's bound on a CC path's cross-track error."""
    tracker = CurvatureTracker()
    lam = tracker.natural_frequency / tracker.design_speed
    sigma = rate / (speed * wheelbase)
    eps = sigma * ((speed / control_rate) ** 2 / 2 + spacing ** 2 / 8)
    return 4 * eps / (math.e * lam)


@pytest.fixture(scope="module")
def runs():
    """exp2_large_area's JSON with and without continuous curvature."""
    return {cc: track_json(SCENARIO, *([] if cc else ["--no-continuous-curvature"])) for cc in (True, False)}


def test_json_keys_and_types(runs):
    code, reply = runs[True]
    assert code == 0
    assert set(reply) == {"scenario", "plan", "tracking", "car", "tracker", "speed_note"}
    assert reply["scenario"] == "exp2_large_area" and reply["speed_note"] is None
    tracking = reply["tracking"]
    for key, kind in FIGURES.items():
        assert type(tracking[key]) is kind, (key, tracking[key])
    assert tracking["samples"] > 100 and tracking["drive_time_s"] > 0 and tracking["cusps"] == 0
    plan = reply["plan"]   # plan --json's object, warm-up included
    assert plan["found"] and plan["continuous_curvature"] and plan["scenario"] == "exp2_large_area"
    assert len(plan["path"]) > 10 and "kernels_warm_up_s" in plan and "states" in plan
    car = reply["car"]
    assert set(car) == CAR
    assert (car["wheelbase"], car["max_steering_rate"], car["speed"], car["control_rate"]) == (0.33, 3.0, 1.0, 50.0)
    assert car["max_lateral_accel"] is None and car["initial_error"] == [0.0, 0.0, 0.0]
    assert reply["tracker"]["name"] == "curvature" and reply["tracker"]["wheelbase"] == 0.33


def test_cc_path_is_followed_within_the_trackers_bound(runs):
    tracking = runs[True][1]["tracking"]
    bound = cc_bound()
    assert bound < 0.01                                  # the 1 cm target
    assert 0 < tracking["max_cross_track_m"] <= bound
    assert tracking["rms_cross_track_m"] <= tracking["max_cross_track_m"]
    assert tracking["steering_rate_saturated_s"] == 0.0
    assert tracking["reached_goal"] and tracking["collisions"] == 0
    assert tracking["final_position_error_m"] < 0.005
    # Full lock at 1 m/s: v^2 / rho = 1.75 m/s^2, never more.
    assert tracking["max_lateral_accel"] == pytest.approx(1.0 / (0.33 / math.tan(math.pi / 6)), rel=0.01)


def test_dubins_path_is_followed_worse_than_cc(runs):
    code, reply = runs[False]
    cc = runs[True][1]["tracking"]
    dubins = reply["tracking"]
    assert code == 0 and not reply["plan"]["continuous_curvature"]
    assert dubins["max_cross_track_m"] > 3 * cc["max_cross_track_m"]
    assert dubins["rms_cross_track_m"] > cc["rms_cross_track_m"]
    assert dubins["steering_rate_saturated_s"] > 0.0


def test_human_summary_prints_the_plan_and_the_nine_figures():
    code, out, err = track(SCENARIO, "--steering-lag", "0.02")
    assert code == 0 and err == ""
    assert out.startswith("exp2_large_area: path found")
    for needle in ("compiled kernels ready in", "tracked by the curvature tracker at 1 m/s",
                   "lag 0.02 s", "cross-track error: max", "rms", "heading error: max",
                   "rate limit for", "lateral acceleration max", "lateral jerk max", "goal reached",
                   "from the path's end", "collisions"):
        assert needle in out, (needle, out)


def test_another_speed_plans_with_its_curvature_rate_and_says_so():
    code, reply = track_json(SCENARIO, "--speed", 2)
    assert code == 0
    sigma = 3.0 / (2.0 * 0.33)
    assert reply["plan"]["max_curvature_rate"] == pytest.approx(sigma)
    assert reply["car"]["speed"] == 2.0
    assert "2 m/s" in reply["speed_note"] and f"{sigma:.3f}" in reply["speed_note"]
    assert reply["tracking"]["max_cross_track_m"] <= cc_bound(speed=2.0)
    # Given directly, --max-curvature-rate is kept.
    code, reply = track_json(SCENARIO, "--speed", 2, "--max-curvature-rate", 5)
    assert reply["plan"]["max_curvature_rate"] == pytest.approx(5.0) and "as given" in reply["speed_note"]


def test_car_that_does_not_reach_the_goal_exits_1():
    # A servo half a second late with a 0.3 s lag: the car runs wide and is stopped off the goal.
    code, reply = track_json(SCENARIO, "--dead-time", 0.5, "--steering-lag", 0.3)
    assert code == 1 and reply["plan"]["found"]
    assert not reply["tracking"]["reached_goal"] and reply["tracking"]["final_position_error_m"] > 0.1
    assert reply["car"]["dead_time"] == 0.5


def test_planning_failure_exits_1_without_tracking(tmp_path):
    walled = tmp_path / "walled.yaml"
    walled.write_text("start: [1, 2, 0]\ngoal: [8, 2]\nbounds: [0, 0, 10, 4]\n"
                      "obstacles:\n- [[4.8, 0], [5.2, 0], [5.2, 4], [4.8, 4]]\n")
    code, reply = track_json(walled, "--max-resolution", 2)
    assert code == 1 and reply["tracking"] is None and not reply["plan"]["found"]
    code, out, err = track(walled, "--max-resolution", 2)
    assert code == 1 and "NO_PATH" in out and "tracked" not in out


@pytest.mark.parametrize("option,values", [
    ("--speed", ["-1"]), ("--speed", ["0"]), ("--control-rate", ["0"]), ("--steering-rate", ["nan"]),
    ("--steering-lag", ["-0.1"]), ("--dead-time", ["soon"]), ("--max-lateral-accel", ["0"]),
    ("--speed-error", ["-1"]), ("--initial-error", ["0", "0"]), ("--tracker", ["stanley"])])
def test_bad_car_options_are_refused_with_exit_2_naming_the_option(option, values):
    code, out, err = track(SCENARIO, option, *values)
    assert code == 2 and out == "" and "Traceback" not in err
    assert f"argument {option}" in err.splitlines()[-1], err


@pytest.mark.parametrize("flag", ["--route", "--optimize-order"])
def test_a_route_is_refused_with_exit_2(flag):
    code, out, err = track(ROOT / "config" / "scenarios" / "route_depot.yaml", flag)
    assert code == 2 and "--route" in err and "track drives one plan" in err and err.count("\n") == 1
    code, reply = track_json(ROOT / "config" / "scenarios" / "route_depot.yaml", flag)
    assert code == 2 and reply["status"] == "INVALID_INPUT" and "--route" in reply["message"]


def test_plan_options_are_shared(tmp_path):
    # The scenario file's own refusal and plan's overrides go through track unchanged.
    code, out, err = track(tmp_path / "missing.yaml")
    assert code == 2 and "missing.yaml" in err
    code, reply = track_json(SCENARIO, "--paper")
    assert reply["plan"]["paper_mode"] and not reply["plan"]["continuous_curvature"]


def test_plot_writes_a_png(tmp_path):
    from PIL import Image

    out_png = tmp_path / "track.png"
    code, out, err = track(SCENARIO, "--plot", out_png)
    assert code == 0 and f"picture: {out_png}" in out
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(out_png) as image:   # the map and the two profiles under it: taller than plan's
        width, height = image.size
    plan_png = tmp_path / "plan.png"
    assert cli.main(["plan", str(SCENARIO), "--plot", str(plan_png)]) == 0
    with Image.open(plan_png) as image:
        assert image.size[0] == width and height > image.size[1]


def test_a_drive_that_collides_exits_1_even_at_the_goal():
    """Pure pursuit cuts exp2's corners through the obstacles: it reaches the goal, but a car that hit
    something did not drive the plan."""
    code, reply = track_json(SCENARIO, "--tracker", "pure_pursuit")
    assert reply["tracking"]["reached_goal"] and reply["tracking"]["collisions"] > 0
    assert code == 1


def test_a_start_already_in_the_goal_is_a_standing_drive(tmp_path):
    """plan answers SUCCESS with a one-pose path: track has nothing to drive and says so (exit 0)."""
    import yaml

    data = yaml.safe_load(SCENARIO.read_text())
    data["goal"] = list(data["start"][:2])
    one = tmp_path / "standing.yaml"
    one.write_text(yaml.safe_dump(data))
    code, reply = track_json(one)
    assert code == 0, reply
    assert reply["plan"]["found"] and reply["tracking"]["reached_goal"] and reply["tracking"]["samples"] == 0
