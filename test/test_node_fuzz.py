"""Random messages to the node (hypothesis, fixed seeds, bounded examples).

One planner node (in-process, on a private context and namespace) lives through every example of
the file, as on a robot: each example publishes one random malformed OccupancyGrid (map or terrain_mask), TerrainLayer or pose (goal_pose, start_pose,
initialpose) and then a valid goal.  Each malformed message is built from random fields plus at
least one defect that makes it invalid whatever the other fields are (wrong sizes, NaN and infinite
values, empty or degenerate polygons, huge dimensions, wrong frames, bad quaternions...).

Checked for every example:

* no exception escapes a callback (the executor would raise it into ``spin_once`` here);
* the malformed message gets a non-success status, naming a deliberate check (not "unexpected
  SomeError", which is how the node reports an exception it did not anticipate);
* the next valid goal plans: SUCCESS, with a plan that ends at that goal;

and after each test that every message so far got exactly one status, the worker thread is alive
and nothing is left pending.
A last test sends *valid* messages with extreme values (tiny and huge costs, far-away poses), where
any status code may be right but the same rules hold.
"""
import array
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from node_harness import GOAL, START, Harness, grid, map_msg, pose_msg, rect, terrain_msg

BLOCK = (4.0, 0.0, 6.0, 2.6)
GOALS = (GOAL, (9.0, 3.0))                 # valid goals, alternated so each is a new request
WEIRD = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e30, -1e-30]
FUZZ = dict(deadline=None, derandomize=True, database=None,
            suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                   HealthCheck.data_too_large])

any32 = st.floats(width=32)                # every float32, NaN and +-inf included
any64 = st.floats()
labels = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12)


class Fuzzer:
    """The node under test, a counter of sent messages, and the per-example checks."""

    def __init__(self, harness):
        self.h = harness
        self.sent = 0
        self.turn = 0
        h = harness
        h.start_planner(max_planning_time=0.5)    # extreme costs can make heuristics run to the budget
        h.send_map(map_msg(grid([BLOCK])))
        h.send_terrain(terrain_msg())
        assert h.spin_until(lambda: h.planner.inputs().occupancy is not None and h.planner.inputs().terrain is not None, 5.0)
        h.send_start(*START)
        h.spin_for(0.05)
        self.valid_goal()                  # from here on a goal exists, so an accepted map would replan

    def expect_status(self, publish, success_ok=False):
        """Publish one message; return the status it causes."""
        from terrain_planner_msgs.msg import PlannerStatus

        h = self.h
        n = len(h.statuses)
        publish()
        self.sent += 1
        assert h.spin_until(lambda: len(h.statuses) > n, 5.0), "no planner_status for the message"
        status = h.statuses[n]
        assert "unexpected" not in status.message, status.message
        if not success_ok:
            assert status.code != PlannerStatus.SUCCESS, status.message
        return status

    def bad(self, publish):
        status = self.expect_status(publish)
        assert status.message, "a rejection must say why"
        return status

    def valid_goal(self):
        """A valid goal plans: SUCCESS, and the plan with the same stamp ends at it."""
        from terrain_planner_msgs.msg import PlannerStatus

        goal = GOALS[self.turn % 2]
        self.turn += 1
        status = self.expect_status(lambda: self.h.send_goal(*goal), success_ok=True)
        assert status.code == PlannerStatus.SUCCESS, [(s.code, s.message) for s in self.h.statuses[-6:]]
        end = self.h.plan_for(status).poses[-1].pose.position
        assert max(abs(end.x - goal[0]), abs(end.y - goal[1])) <= 0.45 + 1e-9, (end.x, end.y, goal)

    def finish(self):
        h = self.h
        h.spin_for(0.05)                   # a late duplicate would show up here
        assert len(h.statuses) == self.sent, f"{self.sent} messages, {len(h.statuses)} statuses"
        assert h.planner.worker.thread.is_alive()
        assert h.planner.worker.pending is None


@pytest.fixture(scope="module")
def _fuzz_node():
    """One node for the whole file (its own context and executor), as on a robot that meets
    every kind of garbage in turn."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    ctx = Context()
    rclpy.init(context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    h = Harness(ctx, executor)
    try:
        yield Fuzzer(h)
    finally:
        h.close()
        executor.shutdown()
        ctx.try_shutdown()


@pytest.fixture
def fuzzer(_fuzz_node):
    """The shared node; after each test, every message so far has had exactly one status."""
    yield _fuzz_node
    _fuzz_node.finish()


# --------------------------------------------------------------------------- strategies


def _unit_quaternion(yaw):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


@st.composite
def bad_quaternions(draw):
    """Non-unit (beyond the 1e-3 tolerance), non-finite, zero, or unit but rotated off the z axis."""
    kind = draw(st.sampled_from(["scaled", "nan", "zero", "random"]))
    if kind == "scaled":
        q = _unit_quaternion(draw(st.floats(-4, 4)))
        s = draw(st.one_of(st.floats(0.0, 0.99), st.floats(1.01, 1e6)))
        return tuple(c * s for c in q)
    if kind == "nan":
        q = list(_unit_quaternion(0.3))
        q[draw(st.integers(0, 3))] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        return tuple(q)
    if kind == "zero":
        return (0.0, 0.0, 0.0, 0.0)
    q = tuple(draw(st.lists(st.floats(-10, 10), min_size=4, max_size=4)))
    norm = math.sqrt(sum(c * c for c in q))
    if abs(norm - 1.0) <= 2e-3:            # accidentally unit: make it three times too long
        q = tuple(3 * c for c in q)
    return q


@st.composite
def rotated_quaternions(draw):
    """Unit quaternions rotating a grid's origin (yaw, roll or pitch well past 1e-6 rad)."""
    angle = draw(st.floats(1e-3, math.pi))
    axis = draw(st.sampled_from([(0, 0, 1), (1, 0, 0), (0, 1, 0), (0.6, 0, 0.8)]))
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


@st.composite
def grid_fields(draw):
    """Geometry of a grid: width, height, resolution, origin, quaternion.  At most one field is
    random garbage (any value of its type), so that the forced defect is often the only one."""
    width, height = draw(st.integers(1, 120)), draw(st.integers(1, 120))
    res = draw(st.floats(0.01, 1.0))
    origin = (draw(st.floats(-20, 20)), draw(st.floats(-20, 20)), 0.0)
    q = (0.0, 0.0, 0.0, 1.0)
    garbage = draw(st.sampled_from([None, None, "size", "res", "origin", "q"]))
    if garbage == "size":
        width, height = draw(st.integers(0, 120)), draw(st.integers(0, 120))
    elif garbage == "res":
        res = draw(any32)
    elif garbage == "origin":
        origin = tuple(draw(any64) for _ in range(3))
    elif garbage == "q":
        q = tuple(draw(st.floats(-2, 2)) for _ in range(4))
    return width, height, res, origin, q


GRID_DEFECTS = ("data_size", "resolution", "origin", "quaternion", "rotated", "zero_size", "huge",
                "cell_value")


@st.composite
def bad_grids(draw, primary, with_frame=False):
    """A nav_msgs/OccupancyGrid with random fields, the defect ``primary`` and maybe another."""
    from nav_msgs.msg import OccupancyGrid

    width, height, res, origin, q = draw(grid_fields())
    defects = {primary} | set(draw(st.lists(st.sampled_from(GRID_DEFECTS + (("frame",) if with_frame else ())),
                                            max_size=1)))
    if "zero_size" in defects:
        if draw(st.booleans()):
            width = 0
        else:
            height = 0
    if "huge" in defects:                  # more than max_map_cells (50 million)
        width = draw(st.integers(7072, 2 ** 32 - 1))
        height = draw(st.integers(max(1, 50_000_001 // width + 1), 2 ** 32 - 1))
    if "resolution" in defects:
        res = draw(st.sampled_from([0.0, -0.0, -0.05, -1e30, math.nan, math.inf, -math.inf]))
    origin = list(origin)
    if "origin" in defects:
        origin[draw(st.integers(0, 2))] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    if "quaternion" in defects:
        q = draw(bad_quaternions())
    if "rotated" in defects:
        q = draw(rotated_quaternions())
    cells = width * height
    if cells > 20_000:                     # huge or big: send a little data only
        n = draw(st.integers(0, 100))
    elif "data_size" in defects:
        n = max(0, cells + draw(st.sampled_from([-1, 1, -cells, 7, 1000])))
        if n == cells:
            n += 1
    else:
        n = cells
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    data = rng.integers(-1, 101, size=n).astype(np.int8)
    if "cell_value" in defects and n:
        data[rng.integers(n)] = draw(st.one_of(st.integers(-128, -2), st.integers(101, 127)))
    msg = OccupancyGrid()
    msg.header.frame_id = draw(st.sampled_from(["odom", "base_link", "world"])) if "frame" in defects else "map"
    msg.info.width, msg.info.height = width, height
    msg.info.resolution = res
    msg.info.origin.position.x, msg.info.origin.position.y, msg.info.origin.position.z = origin
    o = msg.info.origin.orientation
    o.x, o.y, o.z, o.w = q
    msg.data = array.array("b", data.tobytes())
    return msg


@st.composite
def points(draw, n_min=0, n_max=6):
    return [(draw(st.one_of(st.floats(-5, 15), any32)), draw(st.one_of(st.floats(-5, 15), any32)))
            for _ in range(draw(st.integers(n_min, n_max)))]


def _good_region(draw):
    x0, y0 = draw(st.floats(0, 8)), draw(st.floats(0, 3))
    return rect(x0, y0, x0 + draw(st.floats(0.2, 2)), y0 + draw(st.floats(0.2, 1))), draw(st.floats(0.5, 10)), \
        draw(labels)


TERRAIN_DEFECTS = ("default_cost", "region_cost", "few_points", "bad_vertex", "collinear", "bowtie",
                   "grid_size", "grid_value", "grid_geometry", "frame")


@st.composite
def bad_terrain(draw, primary):
    """A TerrainLayer with random regions and cost grid, the defect ``primary`` and maybe another."""
    regions = [_good_region(draw) for _ in range(draw(st.integers(0, 3)))]
    default_cost = draw(st.floats(0.5, 5))
    width, height, res, origin, q = draw(st.integers(1, 10)), draw(st.integers(1, 10)), \
        draw(st.floats(0.1, 2.0)), (draw(st.floats(-2, 2)), draw(st.floats(-2, 2)), 0.0), (0.0, 0.0, 0.0, 1.0)
    costs = list(draw(st.lists(st.floats(0.5, 20, width=32), min_size=width * height, max_size=width * height))) \
        if draw(st.booleans()) else []
    defects = {primary} | set(draw(st.lists(st.sampled_from(TERRAIN_DEFECTS), max_size=1)))
    if "default_cost" in defects:
        default_cost = draw(st.sampled_from([0.0, -1.0, math.nan, math.inf, -math.inf]))
    bad_regions = []
    if "region_cost" in defects:
        bad_regions.append((rect(1, 1, 2, 2), draw(st.sampled_from([0.0, -2.0, math.nan, math.inf])), "cost"))
    if "few_points" in defects:
        bad_regions.append((draw(points(0, 2)), 2.0, "few"))
    if "bad_vertex" in defects:
        pts = draw(points(3, 6))
        pts[draw(st.integers(0, len(pts) - 1))] = (draw(st.sampled_from([math.nan, math.inf, -math.inf])), 1.0)
        bad_regions.append((pts, 2.0, "vertex"))
    if "collinear" in defects:
        # Small integers: exactly collinear in float32 too (rounding could give a sliver of area).
        x, y, dx, dy = draw(st.integers(0, 5)), draw(st.integers(0, 3)), draw(st.integers(0, 2)), draw(st.integers(-1, 1))
        k = draw(st.integers(3, 6))
        bad_regions.append(([(x + i * dx, y + i * dy) for i in range(k)], 2.0, "line"))
    if "bowtie" in defects:
        x, y, s = draw(st.floats(0, 5)), draw(st.floats(0, 2)), draw(st.floats(0.1, 2))
        bad_regions.append(([(x, y), (x + s, y + s), (x + s, y), (x, y + s * draw(st.floats(0.2, 1.5)))],
                            2.0, "bowtie"))
    if "grid_size" in defects:
        costs = [1.0] * max(1, width * height + draw(st.sampled_from([-1, 1, 5])))
        if len(costs) == width * height:
            costs.append(1.0)
    if "grid_value" in defects:
        costs = costs or [1.0] * (width * height)
        costs[draw(st.integers(0, len(costs) - 1))] = draw(st.sampled_from([0.0, -1.0, math.nan, math.inf]))
    if "grid_geometry" in defects:
        costs = costs or [1.0] * (width * height)
        which = draw(st.sampled_from(["res", "origin", "rotated", "quaternion", "zero"]))
        if which == "res":
            res = draw(st.sampled_from([0.0, -1.0, math.nan, math.inf]))
        elif which == "origin":
            origin = (math.nan, 0.0, 0.0)
        elif which == "rotated":
            q = draw(rotated_quaternions())
        elif which == "quaternion":
            q = draw(bad_quaternions())
        else:
            width = 0
    # The defective regions go anywhere among the good ones.
    for r in bad_regions:
        regions.insert(draw(st.integers(0, len(regions))), r)
    msg = terrain_msg(regions, default_cost=1.0,
                      frame=draw(st.sampled_from(["odom", "base_link"])) if "frame" in defects else "map")
    msg.default_cost = default_cost
    msg.info.width, msg.info.height, msg.info.resolution = width, height, res
    msg.info.origin.position.x, msg.info.origin.position.y, msg.info.origin.position.z = origin
    o = msg.info.origin.orientation
    o.x, o.y, o.z, o.w = q
    msg.costs = array.array("f", costs)
    return msg


POSE_DEFECTS = ("position", "quaternion", "frame")


@st.composite
def bad_poses(draw, primary):
    """(topic, message): a pose with random fields, the defect ``primary`` and maybe others."""
    from geometry_msgs.msg import PoseWithCovarianceStamped

    topic = draw(st.sampled_from(["goal_pose", "start_pose", "initialpose"]))
    x, y, z = draw(st.floats(-1e6, 1e6)), draw(st.floats(-1e6, 1e6)), draw(st.floats(-10, 10))
    q = _unit_quaternion(draw(st.floats(-7, 7)))
    frame = draw(st.sampled_from(["map", ""]))
    defects = {primary} | set(draw(st.lists(st.sampled_from(POSE_DEFECTS), max_size=2)))
    if "position" in defects:
        coords = [x, y, z]
        coords[draw(st.integers(0, 2))] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        x, y, z = coords
    if "quaternion" in defects:
        q = draw(bad_quaternions())
    if "frame" in defects:
        frame = draw(st.sampled_from(["odom", "base_link", "Map", " map", "map/"]))
    msg = pose_msg(0.0, 0.0, 0.0, frame, PoseWithCovarianceStamped if topic == "initialpose" else None)
    pose = msg.pose.pose if topic == "initialpose" else msg.pose
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    o = pose.orientation
    o.x, o.y, o.z, o.w = q
    if topic == "initialpose":
        msg.pose.covariance = [draw(st.sampled_from(WEIRD + [0.25]))] * 36
    return topic, msg


# --------------------------------------------------------------------------- tests


# Each defect leads a few examples of its own (hypothesis alone would mostly draw the first few).


@pytest.mark.parametrize("defect", GRID_DEFECTS)
@seed(61)
@settings(max_examples=3, **FUZZ)
@given(data=st.data())
def test_random_malformed_maps(fuzzer, defect, data):
    msg = data.draw(bad_grids(defect))
    fuzzer.bad(lambda: fuzzer.h.map_pub.publish(msg))
    fuzzer.valid_goal()


@pytest.mark.parametrize("defect", GRID_DEFECTS + ("frame",))
@seed(62)
@settings(max_examples=2, **FUZZ)
@given(data=st.data())
def test_random_malformed_terrain_masks(fuzzer, defect, data):
    msg = data.draw(bad_grids(defect, with_frame=True))
    fuzzer.bad(lambda: fuzzer.h.mask_pub.publish(msg))
    fuzzer.valid_goal()


@pytest.mark.parametrize("defect", TERRAIN_DEFECTS)
@seed(63)
@settings(max_examples=3, **FUZZ)
@given(data=st.data())
def test_random_malformed_terrain_layers(fuzzer, defect, data):
    msg = data.draw(bad_terrain(defect))
    fuzzer.bad(lambda: fuzzer.h.terrain_pub.publish(msg))
    fuzzer.valid_goal()


@pytest.mark.parametrize("defect", POSE_DEFECTS)
@seed(64)
@settings(max_examples=6, **FUZZ)
@given(data=st.data())
def test_random_malformed_poses(fuzzer, defect, data):
    topic, msg = data.draw(bad_poses(defect))
    pub = {"goal_pose": fuzzer.h.goal_pub, "start_pose": fuzzer.h.start_pub,
           "initialpose": fuzzer.h.initial_pub}[topic]
    fuzzer.bad(lambda: pub.publish(msg))
    fuzzer.valid_goal()


@st.composite
def extreme_terrain(draw):
    """A *valid* TerrainLayer with extreme but allowed costs (float32 subnormals to 3e38)."""
    extreme = st.sampled_from([1e-45, 1e-30, 1e-6, 1.0, 1e6, 1e30, 3.4e38])
    regions = [(_good_region(draw)[0], draw(extreme), draw(labels)) for _ in range(draw(st.integers(0, 3)))]
    msg = terrain_msg(regions)
    msg.default_cost = draw(extreme)
    return msg


@seed(65)
@settings(max_examples=6, **FUZZ)
@given(msg=extreme_terrain(), far=st.tuples(st.floats(-1e300, 1e300), st.floats(-1e300, 1e300)))
def test_valid_but_extreme_inputs(fuzzer, msg, far):
    """Valid messages at the edges of their ranges: any status may be right, but exactly one, no
    unexpected exception, and the node recovers.  The terrain is reset to plain ground after each."""
    fuzzer.expect_status(lambda: fuzzer.h.terrain_pub.publish(msg), success_ok=True)
    fuzzer.expect_status(lambda: fuzzer.h.send_goal(*far), success_ok=True)
    fuzzer.expect_status(lambda: fuzzer.h.terrain_pub.publish(terrain_msg()), success_ok=True)
    fuzzer.valid_goal()
