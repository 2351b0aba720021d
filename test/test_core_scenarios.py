"""Every scenario file in config/scenarios/ loads, plans and passes the validator."""

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from core_helpers import assert_valid
from terrain_planner.errors import InvalidInput, PlannerError
from terrain_planner.validation import count_cusps
from terrain_planner.planner import Planner
from terrain_planner.scenario import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "config" / "scenarios").glob("*.yaml"))


def region_named(scenario, label):
    from shapely.geometry import Polygon
    for entry in scenario.terrain:
        if entry.get("label") == label:
            return Polygon(entry["polygon"])
    raise KeyError(label)


def inside(result, polygon):
    import shapely
    return shapely.intersects_xy(polygon, result.path[:, 0], result.path[:, 1])


def test_the_table_is_not_empty():
    assert len(SCENARIOS) >= 8


#: Expectations about the route (which side, which regions), checked in both modes; the others
#: (length, level, same path as) are figures of the paper's lattice and checked in paper mode only.
ROUTE_KEYS = ("side", "avoids", "crosses")


def check_expectations(scenario, result, expect, keys):
    if "length_m" in keys:
        assert result.length == pytest.approx(expect["length_m"], abs=1e-3)
    if "resolution" in keys:
        assert result.resolution == expect["resolution"]
    if "side" in keys:
        mid_y = 0.5 * (scenario.world.bounds[1] + scenario.world.bounds[3])
        far = result.path[np.argmax(np.abs(result.path[:, 1] - mid_y)), 1]
        assert (far > mid_y) == (expect["side"] == "top")
    if "avoids" in keys:
        assert not inside(result, region_named(scenario, expect["avoids"]).buffer(-0.01)).any()
    if "crosses" in keys:
        assert inside(result, region_named(scenario, expect["crosses"])).any()
    if "reverses" in keys:
        assert (result.directions < 0).any() == bool(expect["reverses"])
        assert count_cusps(result.path) == result.cusps
    if "point_through" in keys:
        assert in_box(result.path, expect["point_through"]).any()
    if "footprint_avoids" in keys:
        assert result.footprint and not in_box(result.path, expect["footprint_avoids"]).any()
    if "aligned_in" in keys:
        *box_, heading, tolerance = expect["aligned_in"]
        inside_box = in_box(result.path, box_)
        assert inside_box.any()
        error = np.abs((result.path[inside_box, 2] - heading + np.pi) % (2 * np.pi) - np.pi)
        assert error.max() <= tolerance
    if "same_path_as" in keys:
        other = load_scenario(scenario.source.parent / f"{expect['same_path_as']}.yaml")
        ref = Planner(paper(other.settings)).plan(other.world, other.start, other.goal)
        assert result.length == pytest.approx(ref.length)


def in_box(path, box_):
    x0, y0, x1, y1 = box_
    return (path[:, 0] >= x0) & (path[:, 0] <= x1) & (path[:, 1] >= y0) & (path[:, 1] <= y1)


def paper(settings):
    return dataclasses.replace(settings, paper_mode=True)


#: Expectations about the robot's footprint and reverse gear, which paper mode (a point driving
#: forward) does not have: checked on the default plan only.
FOOTPRINT_KEYS = ("reverses", "footprint_avoids", "aligned_in")


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_plans_and_meets_its_expectations(path):
    scenario = load_scenario(path)
    expect = scenario.queries[0].expect
    result = Planner(scenario.settings).plan(scenario.world, scenario.start, scenario.goal)
    assert_valid(result, scenario.world, scenario.start, scenario.goal, scenario.settings)
    check_expectations(scenario, result, expect, set(expect) & set(ROUTE_KEYS + FOOTPRINT_KEYS))
    if "forward_only" in expect:
        # A forward-only car fails, with the footprint (motion_model dubins) and as the paper's point.
        for settings in (dataclasses.replace(scenario.settings, motion_model="dubins"), paper(scenario.settings)):
            with pytest.raises(PlannerError) as failed:
                Planner(settings).plan(scenario.world, scenario.start, scenario.goal)
            assert failed.value.status == expect["forward_only"], str(failed.value)
        return
    lattice = Planner(paper(scenario.settings)).plan(scenario.world, scenario.start, scenario.goal)
    assert_valid(lattice, scenario.world, scenario.start, scenario.goal, scenario.settings)
    check_expectations(scenario, lattice, expect, set(expect) - set(FOOTPRINT_KEYS))
    # By default (shots, optimisation): valid, on the same side of things, and no dearer than the
    # lattice's path plus the way from where it stopped, in the goal square, to the goal point.
    if result.footprint:  # the point's lattice path may take gaps the footprint cannot
        return
    worst = scenario.world.terrain.cost_at(np.array([scenario.goal[0]]), np.array([scenario.goal[1]]))[0]
    short = math.dist(lattice.path[-1, :2], scenario.goal[:2])
    assert result.cost <= lattice.cost + short * max(worst, 1.0) + 1e-6


def test_soft_area_is_crossed_and_hard_one_avoided():
    soft = load_scenario(ROOT / "config/scenarios/exp2_large_soft_area.yaml")
    hard = load_scenario(ROOT / "config/scenarios/exp2_large_area.yaml")
    r_soft = Planner(paper(soft.settings)).plan(soft.world, soft.start, soft.goal)
    r_hard = Planner(paper(hard.settings)).plan(hard.world, hard.start, hard.goal)
    assert inside(r_soft, region_named(soft, "large t=1.5")).any()
    assert not inside(r_hard, region_named(hard, "large t=3")).any()
    assert r_hard.length > r_soft.length


@pytest.mark.parametrize("data,needle", [
    ({"goal": [1, 1]}, "start"),
    ({"start": [1, 1, 0], "goal": [2, 2]}, "bounds"),
    ({"start": [1, 1, 0], "goal": [2, 2], "bounds": [0, 0, 5, 5], "terrain": [{"cost": 2, "polygon": [[0, 0], [1, 1]]}]},
     "at least 3"),
    ({"start": [1, 1, 0], "goal": [2, 2], "bounds": [0, 0, 5, 5], "planner": {"heuristc": "dubins"}}, "unknown key"),
    ({"start": [1, "x", 0], "goal": [2, 2], "bounds": [0, 0, 5, 5]}, "numbers"),
    ({"start": [1, 1, 0], "goal": [2, 2], "bounds": [0, 0, 5, 5], "colour": "red"}, "unknown scenario keys"),
    ({"start": [1, 1, 0], "goal": [2, 2], "bounds": [0, 0, 5, 5], "expect": {"lenght_m": 3.0}},
     "unknown expect keys lenght_m"),
    ({"start": [1, 1, 0], "goal": [2, 2], "bounds": [0, 0, 5, 5],
      "queries": [{"name": "q", "start": [1, 1, 0], "goal": [3, 3], "expect": {"avoid": "mud"}}]},
     "query 'q': unknown expect keys avoid"),
])
def test_bad_scenarios_name_the_problem(data, needle):
    with pytest.raises(InvalidInput, match=needle):
        scenario_from_dict(data)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "terrain_planner", *args], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


def test_cli_json_open_case_paper():
    """plan --paper pins the paper's open case: ten straight actions, 8.98 m, 31 generated states."""
    done = run_cli("plan", "config/scenarios/exp1_open.yaml", "--json", "--paper")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["found"] and out["status"] == "SUCCESS" and out["paper_mode"] is True
    assert out["length_m"] == pytest.approx(8.978, abs=1e-3)
    assert out["generated_states"] == 31 and out["explored_states"] == 11
    for key in ("travel_time_s", "cost", "explored_states", "generated_states", "resolution", "heuristic",
                "heuristic_time_s", "search_time_s", "planning_time_s", "path", "states",
                "lattice_length_m", "lattice_cost", "optimize_time_s"):
        assert key in out
    assert out["lattice_length_m"] == out["length_m"] and out["optimize_time_s"] == 0.0 and not out["shot"]
    path = np.array(out["path"])
    assert np.hypot(*np.diff(path[:, :2], axis=0).T).max() <= 0.1
    assert len(out["states"]) == 11 and out["states"][0]["action"] == 0


def test_cli_json_by_default_shoots_to_the_goal_point():
    done = run_cli("plan", "config/scenarios/exp2_large_area.yaml", "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["paper_mode"] is False and out["analytic_expansion"] and out["optimize_path"]
    assert out["shot"] and out["path"][-1][:2] == pytest.approx([9.0, 0.5], abs=1e-4)
    assert out["length_m"] <= out["lattice_length_m"] + 1e-9 and out["cost"] <= out["lattice_cost"] + 1e-9
    assert out["optimize_time_s"] > 0
    assert out["continuous_curvature"] is True and out["curvature_note"] == ""
    assert out["max_curvature_rate"] == pytest.approx(3.0 / 0.33)
    kappa = np.array(out["curvature"])
    assert len(kappa) == len(out["path"]) and np.abs(kappa).max() <= 1 / 0.5716 + 1e-3
    assert np.abs(np.diff(kappa)).max() <= out["max_curvature_rate"] * 0.05 + 1e-4
    plain = json.loads(run_cli("plan", "config/scenarios/exp2_large_area.yaml", "--json", "--no-optimize",
                               "--no-continuous-curvature").stdout)
    assert plain["optimize_path"] is False and plain["length_m"] == plain["lattice_length_m"]
    assert plain["continuous_curvature"] is False
    jumps = np.abs(np.diff(plain["curvature"])).max()
    assert jumps >= 0.999 / 0.5716   # Dubins: full lock at once, from straight (or from the other lock)
    slow = json.loads(run_cli("plan", "config/scenarios/exp2_large_area.yaml", "--json",
                              "--max-steering-rate", "1.0").stdout)
    assert slow["max_curvature_rate"] == pytest.approx(1.0 / 0.33) and slow["length_m"] > out["length_m"]


def test_cli_failure_is_json_and_non_zero(tmp_path):
    blocked = tmp_path / "blocked.yaml"
    blocked.write_text("start: [1, 1, 0]\ngoal: [4, 1]\nbounds: [0, 0, 5, 2]\n"
                       "obstacles: [[[2.5, 0], [3, 0], [3, 2], [2.5, 2]]]\nplanner: {max_resolution: 2}\n")
    done = run_cli("plan", str(blocked), "--json", "--heuristic", "none")
    assert done.returncode == 1
    out = json.loads(done.stdout)
    assert out["found"] is False and out["status"] == "NO_PATH" and out["message"]


def test_cli_plot_writes_a_png(tmp_path):
    png = tmp_path / "exp2.png"
    done = run_cli("plan", "config/scenarios/exp2_large_area.yaml", "--plot", str(png))
    assert done.returncode == 0, done.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_plans_a_named_query_and_refuses_an_unknown_one():
    done = run_cli("plan", "config/scenarios/depot_speed.yaml", "--query", "across_the_staging_area", "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    query = next(q for q in load_scenario(ROOT / "config/scenarios/depot_speed.yaml").queries
                 if q.name == "across_the_staging_area")
    assert out["states"][0]["x"] == pytest.approx(query.start[0])
    assert out["states"][0]["y"] == pytest.approx(query.start[1])
    bad = run_cli("plan", "config/scenarios/depot_speed.yaml", "--query", "nosuch")
    assert bad.returncode == 2 and "no query 'nosuch'" in bad.stderr
