"""conversions.py without a ROS graph: message checks, the error -> status mapping, markers, grids."""
import array
import math

import numpy as np
import pytest


def test_every_core_error_maps_to_its_status_code():
    from terrain_planner import errors
    from terrain_planner.ros.conversions import NoMap, status_code, status_from_error
    from terrain_planner_msgs.msg import PlannerStatus

    classes = [c for c in vars(errors).values() if isinstance(c, type) and issubclass(c, errors.PlannerError)
               and c is not errors.UnexpectedError]
    assert len(classes) >= 9
    for cls in classes + [NoMap]:
        assert hasattr(PlannerStatus, cls.status), cls
        exc = cls("boom", explored_states=5, generated_states=9)
        status = status_from_error(exc, "dubins", "map", None)
        assert status.code == getattr(PlannerStatus, cls.status) == status_code(exc)
        assert (status.explored_states, status.generated_states, status.message) == (5, 9, "boom")
    # Anything else (a bug while reading input) is INVALID_INPUT and says what it was.
    status = status_from_error(KeyError("x"), "dubins", "map", None)
    assert status.code == PlannerStatus.INVALID_INPUT and status.message.startswith("unexpected KeyError")
    # An empty one still gives a reason (a MemoryError has no message).
    status = status_from_error(errors.UnexpectedError("building the world", MemoryError()), "dubins", "map", None)
    assert status.message == "unexpected MemoryError while building the world: out of memory"


def test_occupancy_round_trip_and_layout():
    from terrain_planner.ros.conversions import occupancy_from_msg, occupancy_to_msg
    from terrain_planner.grids import GridGeometry
    from terrain_planner.world import OccupancyGrid

    data = np.arange(12, dtype=np.int8).reshape(3, 4) - 1   # -1..10
    msg = occupancy_to_msg(OccupancyGrid(data, GridGeometry(4, 3, 0.5, (-1.0, 2.0))), "map")
    assert isinstance(msg.data, array.array) and list(msg.data) == list(data.ravel())   # row-major
    back = occupancy_from_msg(msg)
    assert back.data.dtype == np.int8 and np.array_equal(back.data, data)
    assert back.geometry == GridGeometry(4, 3, 0.5, (-1.0, 2.0))
    assert not np.shares_memory(back.data, np.frombuffer(msg.data, dtype=np.int8))


@pytest.mark.parametrize("res", [0.05, 0.03, 0.1, 0.025])
def test_float32_resolution_reads_as_the_senders_decimal(res):
    # MapMetaData.resolution is float32: 0.05 arrives as 0.0500000007, which would move cell edges
    # (a pose on the edge of a cell, 100 cells out, would land in the neighbouring one).
    from terrain_planner.ros.conversions import occupancy_from_msg, occupancy_to_msg
    from terrain_planner.grids import GridGeometry
    from terrain_planner.world import OccupancyGrid

    from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
    from rclpy.serialization import deserialize_message, serialize_message

    sent = occupancy_to_msg(OccupancyGrid(np.zeros((3, 4), np.int8), GridGeometry(4, 3, res)), "map")
    received = deserialize_message(serialize_message(sent), OccupancyGridMsg)   # through the wire
    assert received.info.resolution != res
    assert occupancy_from_msg(received).geometry.resolution == res


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, math.pi - 1e-6])
def test_yaw_round_trip(yaw):
    from terrain_planner.ros.conversions import quaternion_from_yaw, yaw_from_quaternion

    assert yaw_from_quaternion(quaternion_from_yaw(yaw), "q") == pytest.approx(yaw)


def test_quaternion_checks():
    from geometry_msgs.msg import Quaternion
    from terrain_planner.ros.conversions import yaw_from_quaternion
    from terrain_planner.errors import InvalidInput

    assert yaw_from_quaternion(Quaternion(x=0.0, y=0.0, z=0.0, w=1.0005), "q") == 0.0  # within 1e-3
    for q in [Quaternion(x=0.0, y=0.0, z=0.0, w=0.0), Quaternion(x=0.0, y=0.0, z=0.0, w=1.01),
              Quaternion(x=float("nan"), y=0.0, z=0.0, w=1.0), Quaternion(x=0.0, y=0.0, z=float("inf"), w=1.0)]:
        with pytest.raises(InvalidInput, match="q"):
            yaw_from_quaternion(q, "q")


def test_pose_frames():
    from geometry_msgs.msg import Pose
    from terrain_planner.ros.conversions import pose_from_msg
    from terrain_planner.ros.transforms import NoTransforms
    from terrain_planner.errors import TransformFailed

    pose = Pose()
    pose.position.x, pose.position.y = 1.0, 2.0
    assert pose_from_msg(pose, "goal_pose") == (1.0, 2.0, 0.0)
    none = NoTransforms()
    assert none.to_map((1.0, 2.0, 0.0), "", "map", "goal_pose") == (1.0, 2.0, 0.0)      # empty = map frame
    none.check("odom", None, "goal_pose")                                                 # no map yet: later
    with pytest.raises(TransformFailed, match="no transform from 'odom' to 'map' for the goal_pose: tf2_ros"):
        none.check("odom", "map", "goal_pose")
    with pytest.raises(TransformFailed, match="the robot's pose is unknown"):
        none.robot_pose("map", "base_link", None)
    assert none.robot_pose("map", "base_link", ((3.0, 4.0, 0.5), "map")) == (3.0, 4.0, 0.5)


def test_terrain_layer_conversion():
    from terrain_planner.ros.conversions import terrain_from_msg, terrain_to_msg
    from terrain_planner.terrain import layer_terrain as terrain_model
    from terrain_planner.grids import GridGeometry
    from terrain_planner.terrain import CostGrid

    grid = CostGrid(np.array([[1.0, 2.0], [3.0, 4.0]]), GridGeometry(2, 2, 1.0, (0.0, 0.0)))
    msg = terrain_to_msg([([(0, 0), (1, 0), (1, 1)], 5.0, "rock")], 1.5, grid, "map")
    layer = terrain_from_msg(msg)
    assert layer.default_cost == 1.5 and layer.frame_id == "map"
    assert [(r.label, r.cost) for r in layer.regions] == [("rock", 5.0)]
    assert np.array_equal(layer.cost_grid.costs, grid.costs)
    model = terrain_model(layer, None)
    assert model.cost_grids == (layer.cost_grid,) and model.default_cost == 1.5 / model.min_cost
    assert terrain_model(None, None).is_uniform


def test_a_layer_grid_and_a_mask_are_two_grids_of_one_model_the_higher_cost_wins():
    from terrain_planner.terrain import TerrainLayerData, layer_terrain as terrain_model
    from terrain_planner.grids import GridGeometry
    from terrain_planner.terrain import CostGrid

    coarse = CostGrid(np.array([[1.0, 5.0]]), GridGeometry(2, 1, 2.0, (0.0, 0.0)))     # x 0-2: 1, 2-4: 5; y 0-2
    fine = CostGrid(np.full((2, 8), 2.0), GridGeometry(8, 2, 0.5, (0.0, 0.0)))           # x 0-4, y 0-1
    model = terrain_model(TerrainLayerData((), coarse, 1.0, "map"), fine)
    xs, ys = np.array([1.0, 3.0, 1.0, 3.0, 5.0]), np.array([0.5, 0.5, 1.5, 1.5, 0.5])
    # Where both cover: the higher; where only the coarse one does (y 1-2): its cost, not dropped.
    assert model.cost_at(xs, ys).tolist() == [2.0, 5.0, 1.0, 5.0, 1.0]


def test_mask_kinds():
    from terrain_planner.maps import mask_cost_grid
    from terrain_planner.errors import InvalidInput
    from terrain_planner.grids import GridGeometry
    from terrain_planner.world import OccupancyGrid

    mask = OccupancyGrid(np.array([[0, 50, 100, -1]], dtype=np.int8), GridGeometry(4, 1, 1.0))
    assert list(mask_cost_grid(mask, "speed_percent").costs[0]) == [1.0, 2.0, math.inf, 1.0]
    assert list(mask_cost_grid(mask, "cost").costs[0]) == [1.0, 6.0, math.inf, 1.0]
    with pytest.raises(InvalidInput, match="terrain mask kind must be one of"):
        mask_cost_grid(mask, "speed")


def _result():
    from terrain_planner.grids import GridGeometry
    from terrain_planner.planner import Planner
    from terrain_planner.settings import PlannerSettings
    from terrain_planner.world import OccupancyGrid, World

    world = World(None, (), OccupancyGrid(np.zeros((40, 100), np.int8), GridGeometry(100, 40, 0.1)))
    # The paper's search: by default a Dubins shot from the start would end it at once.
    return Planner(PlannerSettings(heuristic="none", paper_mode=True)).plan(world, (1.0, 1.0, 0.0), (8.0, 3.0))


def test_markers_layout_and_cap():
    from terrain_planner.ros.conversions import markers_to_msg, path_to_msg
    from visualization_msgs.msg import Marker

    result = _result()
    assert len(result.tree) > 50
    msg = markers_to_msg(result, (1.0, 1.0, 0.0), (8.0, 3.0), 0.45, "map", None, max_arcs=50, samples=3)
    kinds = [(m.ns, m.type, m.action) for m in msg.markers]
    assert kinds[0][2] == Marker.DELETEALL
    assert kinds[1:] == [("explored", Marker.LINE_LIST, Marker.ADD), ("path", Marker.CUBE_LIST, Marker.ADD),
                         ("start", Marker.ARROW, Marker.ADD), ("goal", Marker.CUBE, Marker.ADD)]
    assert len(msg.markers[1].points) == 50 * 3 * 2
    assert len(msg.markers[2].points) == len(result.states)
    assert msg.markers[4].scale.x == pytest.approx(0.9)
    assert all(m.header.frame_id == "map" for m in msg.markers)
    # A failed plan: only the clearing marker and the endpoints.
    empty = markers_to_msg(None, (1.0, 1.0, 0.0), (8.0, 3.0), 0.45, "map", None, max_arcs=50)
    assert [m.ns for m in empty.markers] == ["", "start", "goal"]
    path = path_to_msg(result, "map", None)
    assert len(path.poses) == len(result.path)
    assert path_to_msg(None, "map", None).poses == []
