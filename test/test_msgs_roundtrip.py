"""The built terrain_planner_msgs survive a real publish/subscribe through rclpy and DDS.

Uses the installed package (`make setup` builds it); nothing is generated here.
float32 fields get values exactly representable in float32, so comparisons are exact.
"""
import pytest


@pytest.fixture
def roundtrip(ros_context, ros_executor, spin_until):
    """``roundtrip(msg)`` publishes msg on a fresh topic and returns what a subscription got."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    node = rclpy.create_node('msgs_roundtrip', context=ros_context)
    ros_executor.add_node(node)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

    def send(sent, timeout=10.0):
        msg_type = type(sent)
        topic = 'roundtrip_' + msg_type.__name__
        received = []
        sub = node.create_subscription(msg_type, topic, received.append, qos)
        pub = node.create_publisher(msg_type, topic, qos)
        # Re-publish (every 0.1 s) until discovery has matched the subscription and one arrives.
        timer = node.create_timer(0.1, lambda: pub.publish(sent))
        try:
            pub.publish(sent)
            assert spin_until(ros_executor, lambda: received, timeout=timeout), \
                f'no {msg_type.__name__} came back within {timeout} s'
        finally:
            node.destroy_timer(timer)
            node.destroy_publisher(pub)
            node.destroy_subscription(sub)
        assert type(received[0]) is msg_type
        return received[0]

    try:
        yield send
    finally:
        ros_executor.remove_node(node)
        node.destroy_node()


def _region(label, cost, corners):
    from geometry_msgs.msg import Point32, Polygon
    from terrain_planner_msgs.msg import TerrainRegion

    return TerrainRegion(
        label=label, cost=cost,
        polygon=Polygon(points=[Point32(x=x, y=y, z=0.0) for x, y in corners]))


def test_terrain_region(roundtrip):
    sent = _region('sand', 2.5, [(0.0, 0.0), (1.5, 0.0), (1.5, 1.25)])
    got = roundtrip(sent)
    assert got == sent
    assert got.label == 'sand' and got.cost == 2.5
    assert [(p.x, p.y) for p in got.polygon.points] == [(0.0, 0.0), (1.5, 0.0), (1.5, 1.25)]


def test_terrain_layer(roundtrip):
    from geometry_msgs.msg import Point, Pose, Quaternion
    from nav_msgs.msg import MapMetaData
    from std_msgs.msg import Header
    from terrain_planner_msgs.msg import TerrainLayer

    sent = TerrainLayer(
        header=Header(frame_id='map'),
        default_cost=1.0,
        regions=[
            _region('gravel', 1.5, [(0.0, 0.0), (4.0, 0.0), (4.0, 2.5), (0.0, 2.5)]),
            _region('mud', 3.25, [(1.0, 1.0), (2.0, 1.0), (1.5, 2.0)]),
        ],
        info=MapMetaData(
            resolution=0.5, width=3, height=2,
            origin=Pose(position=Point(x=-1.0, y=-2.0, z=0.0),
                        orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))),
        costs=[1.0, 2.0, 4.0, 1.25, 8.0, 0.5],
    )
    got = roundtrip(sent)
    assert got == sent
    assert got.header.frame_id == 'map' and got.default_cost == 1.0
    assert [(r.label, r.cost, len(r.polygon.points)) for r in got.regions] == \
        [('gravel', 1.5, 4), ('mud', 3.25, 3)]
    assert (got.info.resolution, got.info.width, got.info.height) == (0.5, 3, 2)
    assert got.info.origin.position.x == -1.0 and got.info.origin.position.y == -2.0
    assert list(got.costs) == [1.0, 2.0, 4.0, 1.25, 8.0, 0.5]


def test_terrain_layer_without_grid(roundtrip):
    from terrain_planner_msgs.msg import TerrainLayer

    got = roundtrip(TerrainLayer(default_cost=2.0))
    assert got.default_cost == 2.0 and list(got.regions) == [] and len(got.costs) == 0


def test_planner_status(roundtrip):
    from std_msgs.msg import Header
    from terrain_planner_msgs.msg import PlannerStatus

    constants = dict(SUCCESS=0, NO_PATH=1, START_IN_COLLISION=2, GOAL_IN_COLLISION=3,
                     START_OUTSIDE_MAP=4, GOAL_OUTSIDE_MAP=5, INVALID_INPUT=6, TIMEOUT=7,
                     NO_MAP=8, CANCELED=9, GRID_TOO_LARGE=10, TF_ERROR=11, INVALID_PLANNER=12)
    assert {name: getattr(PlannerStatus, name) for name in constants} == constants

    sent = PlannerStatus(
        header=Header(frame_id='map'),
        code=PlannerStatus.GOAL_IN_COLLISION,
        message='goal (10.0, 5.0) lies in an obstacle',
        explored_states=524, generated_states=1572, resolution=2,
        planning_time=0.125, path_length=8.978, path_cost=13.467,
        travel_time=8.08, heuristic='dubins',
    )
    sent.header.stamp.sec, sent.header.stamp.nanosec = 1234, 567
    got = roundtrip(sent)
    assert got == sent
    assert got.code == PlannerStatus.GOAL_IN_COLLISION
    assert (got.explored_states, got.generated_states, got.resolution) == (524, 1572, 2)
    assert (got.planning_time, got.path_length, got.path_cost, got.travel_time) == \
        (0.125, 8.978, 13.467, 8.08)
    assert got.message == 'goal (10.0, 5.0) lies in an obstacle' and got.heuristic == 'dubins'
    assert (got.header.stamp.sec, got.header.stamp.nanosec) == (1234, 567)


def test_every_reported_figure_is_a_planner_status_field():
    from terrain_planner.result import FIELDS
    from terrain_planner_msgs.msg import PlannerStatus
    status_fields = set(PlannerStatus.get_fields_and_field_types())
    assert {name for name, _ in FIELDS} <= status_fields
