"""The one report of a request (terrain_planner.result): its fields are one table, the JSON and the
status are made from it."""
import dataclasses

from terrain_planner.errors import GoalOutsideMap, UnexpectedError
from terrain_planner.result import FIELDS, Report, report_of_error


def test_the_report_has_exactly_the_table_s_fields_in_its_order():
    names = [f.name for f in dataclasses.fields(Report)]
    assert names[:2] == ["status", "message"]
    assert names[2:] == [name for name, _ in FIELDS]
    assert len({key for _, key in FIELDS}) == len(FIELDS)


def test_a_failure_reports_its_counts_and_null_path_figures_in_json():
    error = GoalOutsideMap("goal (50.000, 1.000) is outside the map", explored_states=3, generated_states=4)
    report = report_of_error(error, "dubins", planning_time=0.25, prefix="goal_pose: ")
    assert not report.found and report.status == "GOAL_OUTSIDE_MAP"
    out = report.json()
    assert out["message"] == "goal_pose: goal (50.000, 1.000) is outside the map"
    assert (out["explored_states"], out["generated_states"], out["planning_time_s"]) == (3, 4, 0.25)
    assert out["length_m"] is None and out["cost"] is None and out["travel_time_s"] is None


def test_anything_else_is_reported_as_unexpected_with_its_type_and_a_reason():
    report = report_of_error(MemoryError(), "dubins")
    assert report.status == UnexpectedError.status
    assert report.message == "unexpected MemoryError while reading the input: out of memory"
