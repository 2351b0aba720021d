"""nav2_msgs and bond have Nav2 jazzy's field sets and constants, whichever package provides them.

On the PyPI route they come from the test-only stand-ins under test/interfaces/ (scripts/setup
builds them there); on a stock Jazzy install from ros-jazzy-nav2-msgs and ros-jazzy-bond. The
expected tables below were written out from the upstream definitions (ros-navigation/navigation2,
branch jazzy at f4108e5b, nav2_msgs 1.3.13, identical in 1.3.0-1.3.13; ros/bond_core, bond 4.x),
so a stand-in that drifts from them fails here, and the same tests pass on the real packages: they
check only what both have (fields in order, constants, the type hashes rosidl installs), nothing
of the stand-in's own (its comments, its package.xml).

No node and no DDS: the generated Python types, CDR serialization through their C type support,
and the installed type descriptions.
"""
import importlib
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Field name -> rosidl Python type string, in declaration order (the order is the wire layout).
POSE = 'geometry_msgs/PoseStamped'
PLAN_RESULT = [('path', 'nav_msgs/Path'), ('planning_time', 'builtin_interfaces/Duration'),
               ('error_code', 'uint16'), ('error_msg', 'string')]

EXPECTED_FIELDS = {
    ('nav2_msgs.action', 'ComputePathToPose', 'Goal'):
        [('goal', POSE), ('start', POSE), ('planner_id', 'string'), ('use_start', 'boolean')],
    ('nav2_msgs.action', 'ComputePathToPose', 'Result'): PLAN_RESULT,
    ('nav2_msgs.action', 'ComputePathToPose', 'Feedback'): [],
    # Jazzy: a plain array of poses (nav_msgs/Goals came in kilted).
    ('nav2_msgs.action', 'ComputePathThroughPoses', 'Goal'):
        [('goals', f'sequence<{POSE}>'), ('start', POSE), ('planner_id', 'string'),
         ('use_start', 'boolean')],
    ('nav2_msgs.action', 'ComputePathThroughPoses', 'Result'): PLAN_RESULT,
    ('nav2_msgs.action', 'ComputePathThroughPoses', 'Feedback'): [],
    # Jazzy: the path alone (max_cost and the other options came in kilted).
    ('nav2_msgs.srv', 'IsPathValid', 'Request'): [('path', 'nav_msgs/Path')],
    ('nav2_msgs.srv', 'IsPathValid', 'Response'):
        [('is_valid', 'boolean'), ('invalid_pose_indices', 'sequence<int32>')],
    ('nav2_msgs.srv', 'ClearEntireCostmap', 'Request'): [('request', 'std_msgs/Empty')],
    ('nav2_msgs.srv', 'ClearEntireCostmap', 'Response'): [('response', 'std_msgs/Empty')],
    ('bond.msg', 'Status', None):
        [('header', 'std_msgs/Header'), ('id', 'string'), ('instance_id', 'string'),
         ('active', 'boolean'), ('heartbeat_timeout', 'float'), ('heartbeat_period', 'float')],
    ('bond.msg', 'Constants', None): [],
}

# Every constant of the type, with its value: nothing more, nothing less.
EXPECTED_CONSTANTS = {   # types not listed have none
    ('nav2_msgs.action', 'ComputePathToPose', 'Result'): {
        'NONE': 0, 'UNKNOWN': 200, 'INVALID_PLANNER': 201, 'TF_ERROR': 202,
        'START_OUTSIDE_MAP': 203, 'GOAL_OUTSIDE_MAP': 204, 'START_OCCUPIED': 205,
        'GOAL_OCCUPIED': 206, 'TIMEOUT': 207, 'NO_VALID_PATH': 208},
    ('nav2_msgs.action', 'ComputePathThroughPoses', 'Result'): {
        'NONE': 0, 'UNKNOWN': 300, 'INVALID_PLANNER': 301, 'TF_ERROR': 302,
        'START_OUTSIDE_MAP': 303, 'GOAL_OUTSIDE_MAP': 304, 'START_OCCUPIED': 305,
        'GOAL_OCCUPIED': 306, 'TIMEOUT': 307, 'NO_VALID_PATH': 308, 'NO_VIAPOINTS_GIVEN': 309},
    ('bond.msg', 'Constants', None): {
        'DEAD_PUBLISH_PERIOD': 0.05, 'DEFAULT_CONNECT_TIMEOUT': 10.0,
        'DEFAULT_HEARTBEAT_TIMEOUT': 4.0, 'DEFAULT_DISCONNECT_TIMEOUT': 2.0,
        'DEFAULT_HEARTBEAT_PERIOD': 1.0,
        'DISABLE_HEARTBEAT_TIMEOUT_PARAM': '/bond_disable_heartbeat_timeout'},
}

# rosidl's RIHS01 hashes of the upstream definitions (they cover every field's name and type, and
# those of the types referenced, but neither comments nor constants). Computed by generating the
# upstream files with Jazzy's rosidl; the stand-ins give the same.
EXPECTED_TYPE_HASHES = {
    ('nav2_msgs', 'action', 'ComputePathToPose'):
        'RIHS01_b11d50c914791956069419b8f4ad441e3c66fcfbd9461f8e87110b77dc6febe9',
    ('nav2_msgs', 'action', 'ComputePathThroughPoses'):
        'RIHS01_bb3cde2342f7eadfe65ed4dff5253edc37e44ae14a3fcee77272d7fef552440c',
    ('nav2_msgs', 'srv', 'IsPathValid'):
        'RIHS01_0949cf401a29b88bd6e2a8cd8c1df0ccd9374ca4e51557266eaab2b0a9db5778',
    ('nav2_msgs', 'srv', 'ClearEntireCostmap'):
        'RIHS01_553f54f9cadab44553fdf5627433fcb6701f71c1fc2eb55a7b4a004fdeeab952',
    ('bond', 'msg', 'Status'):
        'RIHS01_87eaccffa254ffffadc0b61600452e8251740f06c25659a2dbda4927fdb1f70a',
    ('bond', 'msg', 'Constants'):
        'RIHS01_347874ac7a49af69eb313fc911d72cd59152a5a157b6577cafad31ad43a8d63e',
}


def _route():
    path = ROOT / 'build' / '.terrain_planner_route'
    return path.read_text().strip() if path.exists() else ''


def _import(module_name):
    """The module; skipped where neither the real package nor a stand-in is installed, which
    scripts/setup allows only on the /opt/ros/jazzy route (on the venv route it builds one)."""
    try:
        return importlib.import_module(module_name)
    except ImportError as exc:
        if _route() == 'venv':
            pytest.fail(f'{module_name} is not importable on the venv route, where '
                        f'scripts/setup builds its stand-in from test/interfaces: {exc}')
        pytest.skip(f'{module_name} is not installed (apt: ros-jazzy-nav2-msgs, ros-jazzy-bond)')


def _type(module_name, name, part):
    cls = getattr(_import(module_name), name)
    return getattr(cls, part) if part else cls


def _constants(cls):
    # rosidl_generator_py keeps a type's constants in its metaclass, name-mangled; the class
    # exposes each as an attribute but has no public list of them.
    meta = type(cls)
    return dict(getattr(meta, f'_{meta.__name__}__constants'))


def _label(key):
    return '.'.join(k for k in key if k)


@pytest.mark.parametrize('key', EXPECTED_FIELDS, ids=_label)
def test_fields_are_jazzys_in_order(key):
    cls = _type(*key)
    assert list(cls.get_fields_and_field_types().items()) == EXPECTED_FIELDS[key]


@pytest.mark.parametrize('key', EXPECTED_FIELDS, ids=_label)
def test_constants_are_jazzys(key):
    # Types missing from EXPECTED_CONSTANTS declare none in Jazzy.
    cls = _type(*key)
    expected = EXPECTED_CONSTANTS.get(key, {})
    assert _constants(cls) == expected
    for name, value in expected.items():
        assert getattr(cls, name) == value, name


@pytest.mark.parametrize('key', EXPECTED_TYPE_HASHES, ids=_label)
def test_type_hash_is_jazzys(key):
    from ament_index_python.packages import get_package_share_directory

    package, kind, name = key
    _import(f'{package}.{kind}')
    path = Path(get_package_share_directory(package)) / kind / f'{name}.json'
    hashes = {h['type_name']: h['hash_string'] for h in json.loads(path.read_text())['type_hashes']}
    assert hashes[f'{package}/{kind}/{name}'] == EXPECTED_TYPE_HASHES[key]


def _roundtrip(msg):
    from rclpy.serialization import deserialize_message, serialize_message

    back = deserialize_message(serialize_message(msg), type(msg))
    assert back == msg
    return back


def test_plan_results_carry_every_error_code_through_cdr():
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as NavPath

    for name, top in (('ComputePathToPose', 208), ('ComputePathThroughPoses', 309)):
        result_type = _type('nav2_msgs.action', name, 'Result')
        path = NavPath(poses=[PoseStamped(), PoseStamped()])
        path.header.frame_id = 'map'
        back = _roundtrip(result_type(path=path, planning_time=Duration(sec=1, nanosec=5),
                                      error_code=top, error_msg='no valid path'))
        assert (back.error_code, back.error_msg, len(back.path.poses)) == (top, 'no valid path', 2)
        assert back.planning_time == Duration(sec=1, nanosec=5)


def test_goals_and_services_go_through_cdr():
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as NavPath

    goal = _type('nav2_msgs.action', 'ComputePathThroughPoses', 'Goal')(
        goals=[PoseStamped(), PoseStamped(), PoseStamped()], planner_id='GridBased', use_start=True)
    assert len(_roundtrip(goal).goals) == 3
    _roundtrip(_type('nav2_msgs.action', 'ComputePathToPose', 'Goal')(planner_id='GridBased'))
    _roundtrip(_type('nav2_msgs.srv', 'IsPathValid', 'Request')(path=NavPath(poses=[PoseStamped()])))
    response = _roundtrip(_type('nav2_msgs.srv', 'IsPathValid', 'Response')(
        is_valid=False, invalid_pose_indices=[0, 7]))
    assert list(response.invalid_pose_indices) == [0, 7]
    _roundtrip(_type('nav2_msgs.srv', 'ClearEntireCostmap', 'Request')())
    _roundtrip(_type('nav2_msgs.srv', 'ClearEntireCostmap', 'Response')())


def test_bond_status_goes_through_cdr():
    status_type = _type('bond.msg', 'Status', None)
    sent = status_type(id='terrain_planner', instance_id='a1b2', active=True,
                       heartbeat_timeout=4.0, heartbeat_period=0.25)
    back = _roundtrip(sent)
    assert (back.id, back.instance_id, back.active) == ('terrain_planner', 'a1b2', True)
    assert (back.heartbeat_timeout, back.heartbeat_period) == (4.0, 0.25)


def test_action_and_service_types_are_complete():
    # What rclpy's ActionServer and Service need of a type besides its messages.
    for name in ('ComputePathToPose', 'ComputePathThroughPoses'):
        action = _type('nav2_msgs.action', name, None)
        for part in ('Goal', 'Result', 'Feedback', 'Impl'):
            assert hasattr(action, part), f'{name}.{part}'
        assert hasattr(action.Impl, 'SendGoalService') and hasattr(action.Impl, 'GetResultService')
    for name in ('IsPathValid', 'ClearEntireCostmap'):
        service = _type('nav2_msgs.srv', name, None)
        assert hasattr(service, 'Request') and hasattr(service, 'Response'), name
