"""The planner node in-process: round trip, terrain preference, latched map, parameters.

Each test gets its own rclpy context and executor (conftest), the PlannerNode and a peer node
(node_harness.Harness) publishing maps/poses and recording plan, explored_states and status.
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from node_harness import GOAL, START, blocked_along, grid, map_msg, path_xy, rect, terrain_msg

CONFIG = Path(__file__).resolve().parents[1] / "config"


def _plan(h, start=START, goal=GOAL):
    n = len(h.statuses)
    h.send_start(*start)
    h.send_goal(*goal)
    status = h.wait_success(n)
    return status, h.plan_for(status)


def test_round_trip_avoids_obstacles(harness):
    from terrain_planner_msgs.msg import PlannerStatus
    from visualization_msgs.msg import Marker

    h = harness
    h.start_planner()
    # A block across the straight line from start to goal, open above it.
    data = grid([(4.0, 0.0, 6.0, 2.6)])
    h.send_map(map_msg(data))
    h.send_terrain(terrain_msg())
    status, path = _plan(h)

    assert status.code == PlannerStatus.SUCCESS
    # The message says what each level tried found; its counts add up to the totals.
    levels = re.findall(r"level (\d+): (\w+), (\d+) explored, (\d+) generated", status.message)
    assert levels and levels[-1][1] == "path", status.message
    assert sum(int(lv[2]) for lv in levels) == status.explored_states
    assert sum(int(lv[3]) for lv in levels) == status.generated_states
    assert status.header.frame_id == "map" and path.header.frame_id == "map"
    assert status.resolution >= 1 and status.heuristic == "dubins"
    assert status.explored_states > 0 and status.generated_states >= status.explored_states
    assert status.path_length > 8.0 and status.path_cost >= status.path_length - 1e-6
    assert status.travel_time == pytest.approx(status.path_length / 1.0)
    assert status.planning_time > 0.0

    xy = path_xy(path)
    assert len(xy) > 10
    assert np.allclose(xy[0], START, atol=1e-6)
    assert np.abs(xy[-1, :2] - GOAL).max() <= 1e-3  # a Dubins shot ends the path on the goal point
    assert max(np.hypot(*np.diff(xy[:, :2], axis=0).T)) <= 0.051  # dense and continuous
    assert blocked_along(path, data).size == 0, "path crosses an occupied cell"
    assert xy[:, 1].max() > 2.6, "the path must go round the block"
    # Orientations are unit quaternions along the direction of travel.
    for p in path.poses:
        q = p.pose.orientation
        assert math.isclose(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0, rel_tol=1e-9)

    assert h.spin_until(lambda: h.markers, 2.0), "no explored_states"
    markers = h.markers[-1].markers
    assert markers[0].action == Marker.DELETEALL
    by_ns = {m.ns: m for m in markers[1:]}
    assert by_ns["explored"].type == Marker.LINE_LIST and len(by_ns["explored"].points) % 2 == 0
    assert by_ns["explored"].color.b > 0.9 and by_ns["explored"].points
    assert by_ns["path"].type == Marker.CUBE_LIST and by_ns["path"].points
    assert by_ns["start"].type == Marker.ARROW and by_ns["goal"].type == Marker.CUBE
    # The goal cell of the level that produced the path (dx = 0.8978 / i m).
    assert by_ns["goal"].scale.x == pytest.approx(0.8978 / status.resolution, abs=1e-3)


def test_prefers_cheap_terrain(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    h.start_planner()
    h.send_map(map_msg())
    band = rect(4.5, 0.0, 5.5, 3.0)  # costly band across the straight line, a free gap above it
    start, goal = (1.0, 1.5, 0.0), (9.0, 1.5)

    h.send_terrain(terrain_msg())
    plain, plain_path = _plan(h, start, goal)
    n = len(h.statuses)
    h.send_terrain(terrain_msg([(band, 8.0, "mud")]))   # replan_on_map_update replans the goal
    costly = h.wait_success(n)
    costly_path = h.plan_for(costly)
    assert costly.code == PlannerStatus.SUCCESS

    def in_band(path, margin=0.0):
        xy = path_xy(path)
        return ((xy[:, 0] >= 4.5 + margin) & (xy[:, 0] <= 5.5 - margin) & (xy[:, 1] <= 3.0 - margin)).any()

    assert in_band(plain_path), "without cost the path should run straight through"
    # The terrain integral samples every 4.5 cm: the optimised path may clip the band's corner by less.
    assert not in_band(costly_path, margin=0.02), "with cost the path should avoid the band"
    assert costly.path_length > plain.path_length
    # Its cost is below what the straight path would cost through the band (1 m at cost 8).
    assert costly.path_cost < plain.path_length + 7.0


def test_map_published_before_node_starts(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    data = grid([(4.0, 0.0, 6.0, 2.6)])
    h.send_map(map_msg(data))          # transient local: kept for the late planner
    h.spin_for(0.1)
    h.start_planner()
    status, path = _plan(h)
    assert status.code == PlannerStatus.SUCCESS
    assert blocked_along(path, data).size == 0


def test_initialpose_is_a_start(harness):
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from node_harness import pose_msg

    h = harness
    h.start_planner()
    h.send_map(map_msg())
    n = len(h.statuses)
    h.send_start(1.0, 1.0)
    h.send_goal(9.0, 2.0)
    h.wait_success(n)
    n = len(h.statuses)
    h.initial_pub.publish(pose_msg(2.0, 3.0, 0.0, "map", PoseWithCovarianceStamped))  # replan_on_start
    status = h.wait_success(n)
    assert np.allclose(path_xy(h.plan_for(status))[0, :2], (2.0, 3.0))


def test_terrain_mask_blocks_a_band(harness):
    """A Nav2 speed mask at 100 % (speed limit 0) is impassable; 50 % doubles the cost."""
    h = harness
    h.start_planner(terrain_mask_kind="speed_percent")
    h.send_map(map_msg())
    mask = grid()
    mask[0:60, 90:110] = 100          # x 4.5-5.5, y 0-3: no speed at all
    h.mask_pub.publish(map_msg(mask))
    status, path = _plan(h, (1.0, 1.5, 0.0), (9.0, 1.5))
    assert blocked_along(path, mask).size == 0
    assert path_xy(path)[:, 1].max() > 3.0


def test_params_file_loads_txt1(ros_context):
    from terrain_planner.ros.node import PlannerNode

    path = CONFIG / "txt1.yaml"
    node = PlannerNode(context=ros_context, cli_args=["--ros-args", "--params-file", str(path)])
    try:
        values = {p.name: p.value for p in node.get_parameters(
            ["velocity", "wheelbase", "max_steering_angle", "heuristic", "max_resolution",
             "max_planning_time", "occupied_threshold", "allow_unknown", "max_explored_markers"])}
        assert values == {"velocity": 1.0, "wheelbase": 0.33, "max_steering_angle": 0.5235987755982988,
                          "heuristic": "dubins", "max_resolution": 4, "max_planning_time": 2.0,
                          "occupied_threshold": 65, "allow_unknown": True, "max_explored_markers": 5000}
        assert node.settings.vehicle.min_turning_radius == pytest.approx(0.5716, abs=1e-4)
        # Every parameter of the node is in the file, so the file documents them all.
        import yaml
        in_file = set(yaml.safe_load(path.read_text())["/**/terrain_planner"]["ros__parameters"])
        from terrain_planner.parameters import PARAMETERS
        declared = {p.name for p in PARAMETERS}
        assert in_file == declared
    finally:
        node.destroy_node()


def test_params_file_applies_in_a_namespace(ros_context, tmp_path):
    """txt1.yaml's node key matches the node in any namespace (multi-robot setups)."""
    from terrain_planner.ros.node import PlannerNode

    # txt1's values equal the built-in defaults; change one to see that the file is applied.
    changed = tmp_path / "txt1.yaml"
    changed.write_text((CONFIG / "txt1.yaml").read_text().replace("velocity: 1.0", "velocity: 1.5"))
    node = PlannerNode(context=ros_context, namespace="/robot1",
                       cli_args=["--ros-args", "--params-file", str(changed), "-p", "max_resolution:=7"])
    try:
        assert node.get_fully_qualified_name() == "/robot1/terrain_planner"
        assert node.get_parameter("velocity").value == 1.5
        assert node.get_parameter("max_resolution").value == 7   # -p after the file wins
    finally:
        node.destroy_node()


def test_params_file_overrides_defaults(ros_context, tmp_path):
    from terrain_planner.ros.node import PlannerNode

    path = tmp_path / "p.yaml"
    path.write_text("terrain_planner:\n  ros__parameters:\n    heuristic: chebyshev\n    velocity: 2.0\n")
    node = PlannerNode(context=ros_context, cli_args=["--ros-args", "--params-file", str(path)])
    try:
        assert node.settings.heuristic == "chebyshev" and node.settings.vehicle.velocity == 2.0
    finally:
        node.destroy_node()


def test_bad_initial_parameter_refused(ros_context):
    from rclpy.parameter import Parameter
    from terrain_planner.errors import InvalidInput
    from terrain_planner.ros.node import PlannerNode

    with pytest.raises(InvalidInput, match="heuristic"):
        PlannerNode(context=ros_context, parameter_overrides=[Parameter("heuristic", value="bogus")])


@pytest.mark.parametrize("name, value, reason", [
    ("heuristic", "bogus", "heuristic must be one of"),
    ("cost_model", "whatever", "cost_model must be one of"),
    ("terrain_mask_kind", "percent", "terrain_mask_kind must be one of"),
    ("velocity", -1.0, "out of range"),
    ("velocity", float("nan"), "out of range"),
    ("max_steering_angle", 2.0, "out of range"),
    ("max_steering_angle", 0.0, "out of range"),
    ("max_resolution", 0, "out of range"),
    ("occupied_threshold", 101, "out of range"),
    ("max_planning_time", 0.0, "out of range"),
    ("velocity", "fast", "type"),
    ("footprint", "[[0.4, 0.2], [0.4, -0.2]]", "footprint"),
    ("footprint", "[[0.4, 0.2], [0.4, -0.2], [-0.1, -0.2]", "footprint"),
    ("motion_model", "omni", "motion_model must be one of"),
    ("reverse_penalty", 0.5, "out of range"),
])
def test_invalid_parameter_change_rejected(ros_context, name, value, reason):
    from rclpy.parameter import Parameter
    from terrain_planner.ros.node import PlannerNode

    node = PlannerNode(context=ros_context)
    try:
        before = node.get_parameter(name).value
        settings = node.settings
        try:
            result = node.set_parameters([Parameter(name, value=value)])[0]
        except Exception as exc:  # rclpy raises for a type mismatch instead of returning a result
            assert reason in str(exc).lower()
        else:
            assert not result.successful
            assert reason in result.reason, result.reason
        assert node.get_parameter(name).value == before
        assert node.settings is settings
    finally:
        node.destroy_node()


def test_parameter_change_applies_to_next_plan(harness):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    h = harness
    h.start_planner()
    h.send_map(map_msg())
    # Through the parameter service, as `ros2 param set` would.
    client = h.peer.create_client(SetParameters, h.service("set_parameters"))
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(SetParameters.Request(parameters=[
        Parameter("heuristic", value="manhattan").to_parameter_msg(),
    ]))
    assert h.spin_until(future.done, 5.0)
    assert future.result().results[0].successful
    bad = client.call_async(SetParameters.Request(parameters=[
        Parameter("heuristic", value="astar").to_parameter_msg()]))
    assert h.spin_until(bad.done, 5.0)
    assert not bad.result().results[0].successful and "heuristic" in bad.result().results[0].reason
    status, _ = _plan(h)
    assert status.heuristic == "manhattan"


def test_explored_markers_capped(harness):
    from visualization_msgs.msg import Marker

    h = harness
    h.start_planner(max_explored_markers=5, heuristic="none", paper_mode=True)  # a search that explores
    h.send_map(map_msg())
    _plan(h)
    assert h.spin_until(lambda: h.markers, 2.0)
    lines = next(m for m in h.markers[-1].markers if m.type == Marker.LINE_LIST)
    assert len(lines.points) == 5 * 4 * 2   # 5 arcs x 4 segments x 2 ends


def test_goal_heading_used_only_when_asked(harness):
    h = harness
    h.start_planner(use_goal_heading=True, goal_heading_tolerance=0.2)
    h.send_map(map_msg())
    status, path = _plan(h, (1.0, 1.0, 0.0), (7.0, 2.0, math.pi / 2))
    yaw = path_xy(path)[-1, 2]
    assert abs((yaw - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi) <= 0.2 + 1e-6


def test_a_path_too_tight_for_clothoids_says_so_in_its_status(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    # The dead end of a corridor y in [1.0, 2.15) m, closed at x = 5.6 m, for a car whose U-turn is
    # 1.147 m wide and 0.5735 m deep: a Dubins semicircle fits, clothoids do not.
    wheelbase = 0.5735 * math.tan(math.pi / 6)
    h.start_planner(wheelbase=wheelbase)
    h.send_map(map_msg(grid([(0.0, 0.0, 10.0, 1.0), (0.0, 2.15, 10.0, 4.0), (5.6, 0.0, 10.0, 4.0)])))
    h.send_terrain(terrain_msg())
    status, path = _plan(h, (5.0, 1.0015, 0.0), (2.0, 1.0015 + 1.147))
    assert status.code == PlannerStatus.SUCCESS
    assert "too tight a place for the clothoids" in status.message, status.message
    assert path.poses


TXT1_FOOTPRINT = "[[0.405, 0.18], [0.405, -0.18], [-0.075, -0.18], [-0.075, 0.18]]"


def test_reverse_gear_backs_out_of_a_dead_end_with_nav2_orientations(harness):
    """In a 1.0 m dead-end aisle a forward-only truck is stuck; with motion_model reeds_shepp it
    backs out. The Path follows Nav2's convention: each pose faces the way the robot faces, so on
    a reverse segment it points against the direction of travel."""
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    walls = [(3.0, 1.3, 7.2, 1.5), (3.0, 2.5, 7.2, 2.7), (7.0, 1.5, 7.2, 2.5)]
    h.start_planner(footprint=TXT1_FOOTPRINT, motion_model="dubins")
    h.send_map(map_msg(grid(walls, width=160, height=80)))
    h.send_terrain(terrain_msg())
    h.send_start(6.0, 2.0, 0.0)
    status = h.expect_one_status(lambda: h.send_goal(1.0, 1.0))
    assert status.code == PlannerStatus.NO_PATH, status.message
    from rclpy.parameter import Parameter
    h.planner.set_parameters([Parameter("motion_model", value="reeds_shepp")])
    status, path = _plan(h, (6.0, 2.0, 0.0), (1.0, 1.0))
    assert status.cusps == 0 and status.reverse_length > 3.0, status.message
    xy = path_xy(path)
    step = np.diff(xy[:, :2], axis=0)
    along = step[:, 0] * np.cos(xy[:-1, 2]) + step[:, 1] * np.sin(xy[:-1, 2])
    assert (along[:10] < 0).all()      # backing out of the aisle: travel against the heading
    assert blocked_along(path, grid(walls, width=160, height=80)).size == 0


def test_a_footprint_too_wide_for_the_start_is_named(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    h.start_planner(footprint="[[0.4, 0.6], [0.4, -0.6], [-0.1, -0.6], [-0.1, 0.6]]")
    h.send_map(map_msg(grid([(0.0, 0.0, 10.0, 0.5)])))
    h.send_terrain(terrain_msg())
    h.send_start(2.0, 1.0, 0.0)
    status = h.expect_one_status(lambda: h.send_goal(8.0, 2.0))
    assert status.code == PlannerStatus.START_IN_COLLISION and "footprint" in status.message, status.message
