"""The node's parameter table (terrain_planner.parameters): defaults, limits, choices, the round trip
to and from PlannerSettings, and the README's table (no ROS)."""

import dataclasses
import re
from pathlib import Path

import pytest
import yaml

from terrain_planner.errors import InvalidInput
from terrain_planner.footprint import Footprint
from terrain_planner.parameters import (PARAMETERS, MapOptions, check_values, defaults, footprint_overrides_radius, map_options_from_values,
                                        markdown_table, settings_from_values, values_from_settings)
from terrain_planner.settings import PlannerSettings
from terrain_planner.scenario import load_scenario
from terrain_planner.vehicle import VehicleParams

ROOT = Path(__file__).resolve().parents[1]
#: PlannerSettings fields that are not parameters (the vehicle is its own rows; the spacings are fixed).
NOT_PARAMETERS = {"vehicle", "sample_spacing", "path_spacing"}

LIMITED = [p for p in PARAMETERS if p.limits is not None]
CHOICES = [p for p in PARAMETERS if p.choices]


def apply(values):
    """Feed values to whatever consumes their rows: settings, map options, or (node rows) the check."""
    targets = {p.name: p.target.split(".")[0] for p in PARAMETERS}
    groups = {targets[name] for name in values}
    if groups & {"vehicle", "settings"}:
        settings_from_values(values)
    if "map" in groups:
        map_options_from_values(values)
    check_values(values)


def beyond(p, end):
    """A value just outside the row's range at ``end`` (0 = low, 1 = high)."""
    value = p.limits[end]
    if isinstance(p.default, int):
        return value - 1 if end == 0 else value + 1
    step = 1e-6 * max(1.0, abs(value))
    return value - step if end == 0 else value + step


def test_names_are_unique_and_types_are_ros_types():
    names = [p.name for p in PARAMETERS]
    assert len(names) == len(set(names))
    for p in PARAMETERS:
        assert p.type_name in ("bool", "int", "double", "string", "string_array")
        assert not (p.limits and p.choices), p.name
        assert p.description and "|" not in p.description, p.name     # would break the markdown table


@pytest.mark.parametrize("p", PARAMETERS, ids=lambda p: p.name)
def test_every_default_passes_check_values_and_its_own_limits(p):
    check_values({p.name: p.default})
    if p.limits is not None:
        low, high = p.limits
        assert low <= p.default <= high
        assert isinstance(low, type(p.default)) and isinstance(high, type(p.default)), \
            f"{p.name}: limits {p.limits!r} are not of the parameter's type {p.type_name}"
    if p.choices:
        assert p.default in p.choices


def test_all_defaults_together_are_accepted():
    values = defaults()
    check_values(values)
    settings_from_values(values)
    assert map_options_from_values(values) == MapOptions()


@pytest.mark.parametrize("end", [0, 1], ids=["low", "high"])
@pytest.mark.parametrize("p", LIMITED, ids=lambda p: p.name)
def test_both_limits_are_accepted_by_the_core(p, end):
    value = type(p.default)(p.limits[end])
    try:
        apply({p.name: value})
    except InvalidInput as exc:
        pytest.fail(f"{p.name} = {value!r} is inside the table's range {p.limits} (and its ROS descriptor's) "
                    f"but the core refuses it: {exc}")


@pytest.mark.parametrize("end", [0, 1], ids=["low", "high"])
@pytest.mark.parametrize("p", LIMITED, ids=lambda p: p.name)
def test_just_beyond_a_limit_is_refused_naming_the_parameter(p, end):
    value = beyond(p, end)
    with pytest.raises(InvalidInput, match=re.escape(p.name)):
        check_values({p.name: value})
    with pytest.raises(InvalidInput, match=re.escape(p.name)):
        apply({p.name: value})


def test_defaults_give_the_nodes_settings():
    assert settings_from_values(defaults()) == PlannerSettings(max_planning_time=2.0)


@pytest.mark.parametrize("p", CHOICES, ids=lambda p: p.name)
def test_choices_rows_accept_their_choices_and_refuse_unknown_strings(p):
    for choice in p.choices:
        apply({p.name: choice})
    for bad in ("bogus", "", p.choices[0].upper(), p.choices[0] + " "):
        with pytest.raises(InvalidInput, match=re.escape(p.name)):
            check_values({p.name: bad})
        with pytest.raises(InvalidInput, match=re.escape(p.name)):
            apply({p.name: bad})


def test_check_values_ignores_unknown_names():
    check_values({"not_a_parameter": -1})


def test_table_names_every_user_setting_and_every_vehicle_field():
    targets = {p.target for p in PARAMETERS}
    settings_fields = {f.name for f in dataclasses.fields(PlannerSettings)} - NOT_PARAMETERS
    vehicle_fields = {f.name for f in dataclasses.fields(VehicleParams)}
    map_fields = {f.name for f in dataclasses.fields(MapOptions)}
    assert {f"settings.{name}" for name in settings_fields} <= targets
    assert {f"vehicle.{name}" for name in vehicle_fields} <= targets
    assert {f"map.{name}" for name in map_fields} <= targets
    assert not {f"settings.{name}" for name in NOT_PARAMETERS} & targets


def test_values_from_settings_of_the_nodes_defaults_are_the_table_defaults():
    values = values_from_settings(PlannerSettings(max_planning_time=2.0))
    table = defaults()
    core_rows = {p.name for p in PARAMETERS if p.target.split(".")[0] in ("vehicle", "settings")}
    assert set(values) == core_rows
    for name, value in values.items():
        assert value == table[name] and type(value) is type(table[name]), name


def test_values_from_settings_round_trips_a_scenario():
    scenario = load_scenario(ROOT / "config" / "scenarios" / "parallel_parking.yaml")
    settings = scenario.settings
    assert settings.vehicle.footprint and settings.motion_model == "reeds_shepp"      # what must survive
    values = values_from_settings(settings)
    check_values(values)
    assert values["motion_model"] == "reeds_shepp"
    back = settings_from_values(values)
    assert back == settings
    assert back.vehicle.footprint == settings.vehicle.footprint and back.motion_model == "reeds_shepp"

    # The footprint string is Nav2's format: "[[x, y], [x, y], ...]", a YAML/JSON list of pairs.
    text = values["footprint"]
    assert isinstance(text, str)
    assert re.fullmatch(r"\[\[[^\[\]]+\](, \[[^\[\]]+\])+\]", text), text
    points = yaml.safe_load(text)
    assert all(len(pt) == 2 for pt in points)
    assert tuple(tuple(pt) for pt in points) == tuple(tuple(v) for v in settings.vehicle.footprint)
    assert Footprint.parse(text).vertices == settings.vehicle.footprint


def test_values_from_settings_round_trips_a_precise_footprint():
    outline = ((0.4051234567, 0.1812345678), (0.4051234567, -0.1812345678), (-0.0751234567, -0.1812345678),
               (-0.0751234567, 0.1812345678))
    settings = PlannerSettings(vehicle=VehicleParams(footprint=outline))
    back = settings_from_values(values_from_settings(settings))
    assert back.vehicle.footprint == settings.vehicle.footprint, \
        f"footprint {settings.vehicle.footprint} came back as {back.vehicle.footprint}"


def test_point_robot_footprint_is_empty_list_string():
    assert values_from_settings(PlannerSettings())["footprint"] == "[]"
    assert settings_from_values({"footprint": "[]"}).vehicle.footprint == ()


def test_bad_footprint_is_refused_naming_it():
    with pytest.raises(InvalidInput, match="footprint"):
        settings_from_values({"footprint": "[[0, 0], [1, 0]]"})
    with pytest.raises(InvalidInput, match="footprint"):
        settings_from_values({"footprint": "[[0, 0], [1, 0]]", "robot_radius": 0.3})


def test_with_footprint_and_robot_radius_the_footprint_wins_as_in_nav2():
    values = {"footprint": "[[0.4, 0.2], [0.4, -0.2], [-0.1, -0.2], [-0.1, 0.2]]", "robot_radius": 0.3}
    assert footprint_overrides_radius(values)
    vehicle = settings_from_values(values).vehicle
    assert vehicle.robot_radius == 0.0 and len(vehicle.footprint) == 4
    assert not footprint_overrides_radius({"robot_radius": 0.3})
    assert not footprint_overrides_radius({"footprint": "[[0.4, 0.2], [0.4, -0.2], [-0.1, 0.0]]"})


def test_planner_ids_must_be_a_non_empty_list_of_names():
    check_values({"planner_ids": ["GridBased", "Terrain"]})
    for bad in ([], [""], "GridBased", [1]):
        with pytest.raises(InvalidInput, match="planner_ids must be a non-empty list"):
            check_values({"planner_ids": bad})


def test_markdown_table_has_one_row_per_parameter():
    lines = markdown_table().splitlines()
    assert lines[0] == "| name | type | default | meaning |" and lines[1] == "|---|---|---|---|"
    rows = lines[2:]
    assert len(rows) == len(PARAMETERS)
    for row, p in zip(rows, PARAMETERS):
        assert row.startswith(f"| `{p.name}` | {p.type_name} | ") and row.endswith(" |")
        assert row.count(" | ") == 3, row


def test_readme_parameters_table_is_markdown_table():
    """README's table (the lines from "| `velocity`" under "## Parameters" to the first blank line)
    is the generated one."""
    lines = (ROOT / "README.md").read_text().splitlines()
    assert "## Parameters" in lines
    after = lines[lines.index("## Parameters") + 1:]
    section = after[:next((i for i, line in enumerate(after) if line.startswith("## ")), len(after))]
    starts = [i for i, line in enumerate(section) if line.startswith("| `velocity`")]
    assert starts, "no table row for velocity under ## Parameters"
    first = starts[0]
    block = []
    for line in section[first:]:
        if not line.strip():
            break
        block.append(line)
    expected = markdown_table().splitlines()[2:]
    assert block == expected
