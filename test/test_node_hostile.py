"""Issue 22: hostile input cannot hurt the node.  One test per finding that reaches the node; each
failed at 9df9e9f.

1. after an unexpected error (in either order with an ordinary failure) every request still gets its
   status and an empty ``plan`` (no stale path), and the unexpected one names its type and a reason;
2. a small fine speed mask in a corner does not erase a coarse terrain layer (test_core_terrain has
   the rule's property tests);
3. a mask of 1e-5 m cells is refused on arrival, the previous mask kept;
4. inflation is O(cells) and honours a cancel; an inflation larger than the map is refused;
5. a terrain cost ratio above 1e6 (1e7, 1e-44) and a map origin of 1e20 are refused on arrival,
   the previous input kept, and the next plan works;
6. a 20,000-triangle layer's first plan is cancelled within a bounded amount of worker CPU;
8. a client's cancel says so; a newer request's says which request superseded it;
9. goals lost in a burst are lost in the goal service's keep-last-10 queue (documented); paced goals
   all get a result;
10. a position of 1e308 gives a short OUTSIDE_MAP message.

As elsewhere in the node tests, "it is running" is read from the worker and CPU time is the
worker thread's own, which load on the machine does not stretch.
"""
import array

import numpy as np
import pytest

from node_harness import GOAL, START, grid, map_msg, terrain_msg, thread_cpu

WALL = (4.0, 0.0, 6.0, 2.6)
IN_WALL = (5.0, 1.0)
STUCK = 60.0


def _codes():
    from terrain_planner_msgs.msg import PlannerStatus
    return PlannerStatus


def _ready(h, **params):
    h.start_planner(**params)
    h.send_map(map_msg(grid([WALL])))
    assert h.spin_until(lambda: h.planner.map_frame() is not None, STUCK)
    h.send_start(*START)
    h.spin_for(0.05)


def _plan_after(h, status):
    return h.plan_for(status, timeout=STUCK)


def _goal_status(h, goal):
    return h.expect_one_status(lambda: h.send_goal(*goal), timeout=STUCK)


# --------------------------------------------------------------------------- finding 1


@pytest.mark.parametrize("unexpected_first", [True, False], ids=["unexpected-first", "ordinary-first"])
def test_every_request_gets_a_status_and_an_empty_plan_after_an_unexpected_error(harness, monkeypatch,
                                                                                 unexpected_first):
    import terrain_planner.ros.node as node_module
    from rclpy.parameter import Parameter
    P = _codes()
    h = harness
    _ready(h)
    ok = _goal_status(h, GOAL)
    assert ok.code == P.SUCCESS and len(_plan_after(h, ok).poses) > 0

    real_world = node_module.world_from_inputs

    def out_of_memory(*args, **kwargs):
        raise MemoryError()

    def unexpected():
        monkeypatch.setattr(node_module, "world_from_inputs", out_of_memory)
        # A map-parameter change makes the worker build a new world.
        h.planner.set_parameters([Parameter("inflation_radius", value=0.01 * (1 + len(h.statuses)))])
        status = _goal_status(h, GOAL)
        monkeypatch.setattr(node_module, "world_from_inputs", real_world)
        assert status.code == P.INVALID_INPUT
        assert "unexpected MemoryError while building the world: out of memory" in status.message
        assert _plan_after(h, status).poses == []

    def ordinary(goal, code):
        status = _goal_status(h, goal)
        assert status.code == code, status.message
        assert _plan_after(h, status).poses == [], "a stale path was left on plan"

    if unexpected_first:
        unexpected()
        ordinary(IN_WALL, P.GOAL_IN_COLLISION)
        ordinary((50.0, 1.0), P.GOAL_OUTSIDE_MAP)
    else:
        ordinary(IN_WALL, P.GOAL_IN_COLLISION)
        unexpected()
        ordinary((50.0, 1.0), P.GOAL_OUTSIDE_MAP)
    again = _goal_status(h, GOAL)
    assert again.code == P.SUCCESS and len(_plan_after(h, again).poses) > 0


# --------------------------------------------------------------------------- finding 2


def _cost_grid_layer(costs, res, origin=(0.0, 0.0)):
    msg = terrain_msg()
    msg.info.height, msg.info.width = costs.shape
    msg.info.resolution = res
    msg.info.origin.position.x, msg.info.origin.position.y = origin
    msg.info.origin.orientation.w = 1.0
    msg.costs = array.array("f", costs.astype(np.float32).ravel().tolist())
    return msg


def test_a_small_fine_mask_keeps_the_coarse_terrain_layer(harness):
    P = _codes()
    h = harness
    h.start_planner()
    h.send_map(map_msg(grid()))                    # free 10 x 4 m
    costs = np.ones((8, 20))
    costs[:, 9:11] = 10.0                          # mud across the way, x 4.5..5.5, but a gap at the top
    costs[7, 9:11] = 1.0
    h.send_terrain(_cost_grid_layer(costs, 0.5))
    assert h.spin_until(lambda: h.planner.inputs().terrain is not None, STUCK)
    h.send_start(*START)
    h.spin_for(0.05)
    before = _goal_status(h, GOAL)
    assert before.code == P.SUCCESS
    # A 1 x 1 m speed mask at 0.05 m in a corner, all 'no limit' (0): it covers nothing of the mud.
    mask = map_msg(np.zeros((20, 20), dtype=np.int8), origin=(0.0, 3.0))
    after = h.expect_one_status(lambda: h.mask_pub.publish(mask), timeout=STUCK)
    assert after.code == P.SUCCESS, after.message
    assert after.path_cost == pytest.approx(before.path_cost, rel=1e-6), \
        "the mask erased the terrain layer outside its own extent"


# --------------------------------------------------------------------------- finding 3


def test_a_mask_of_micrometre_cells_is_refused_and_the_previous_kept(harness):
    P = _codes()
    h = harness
    _ready(h)
    data = np.zeros((10, 10), dtype=np.int8)
    data[5, 5] = 100
    status = h.expect_one_status(lambda: h.mask_pub.publish(map_msg(data, res=1e-5, origin=(2.0, 2.0))))
    assert status.code == P.INVALID_INPUT
    assert "terrain_mask rejected" in status.message and "resolution" in status.message
    ok = _goal_status(h, GOAL)
    assert ok.code == P.SUCCESS


# --------------------------------------------------------------------------- finding 4


def test_an_inflation_larger_than_the_map_is_refused_and_the_previous_kept(harness):
    from rclpy.parameter import Parameter
    h = harness
    h.start_planner()
    h.send_map(map_msg(np.zeros((40, 60), dtype=np.int8)))          # 3 x 2 m
    assert h.spin_until(lambda: h.planner.map_frame() is not None, STUCK)
    result = h.planner.set_parameters([Parameter("inflation_radius", value=5.0)])[0]
    assert not result.successful and "longest side" in result.reason
    assert h.planner.get_parameter("inflation_radius").value == 0.0
    # And the parameter's range: at most 10 m whatever the map.
    result = h.planner.set_parameters([Parameter("inflation_radius", value=20.0)])[0]
    assert not result.successful


def test_a_large_inflation_builds_in_bounded_worker_cpu(harness):
    """4 m on a 30 x 30 m map at 0.05 m took 10.7 s of dilation at 9df9e9f."""
    P = _codes()
    h = harness
    h.start_planner(inflation_radius=4.0, max_planning_time=30.0)
    data = np.zeros((600, 600), dtype=np.int8)
    data[300, 100:500] = 100
    h.send_map(map_msg(data))
    assert h.spin_until(lambda: h.planner.map_frame() is not None, STUCK)
    h.send_start(1.0, 1.0, 0.0)
    h.spin_for(0.05)
    cpu = thread_cpu(h.planner.worker.thread)
    status = _goal_status(h, (28.0, 1.0))
    assert status.code == P.SUCCESS, status.message
    assert thread_cpu(h.planner.worker.thread) - cpu < 5.0


def test_a_map_smaller_than_the_inflation_is_refused_and_the_previous_kept(harness):
    """Found in review: the inflation was checked against the map held when the parameter was set only."""
    P = _codes()
    h = harness
    _ready(h, inflation_radius=0.2)
    small = np.zeros((3, 3), dtype=np.int8)          # 0.15 x 0.15 m
    status = h.expect_one_status(lambda: h.send_map(map_msg(small)))
    assert status.code == P.INVALID_INPUT and "longest side" in status.message
    assert status.message.startswith("map rejected (keeping the previous map)")
    assert h.planner.inputs().occupancy.data.shape == grid().shape
    assert _goal_status(h, GOAL).code == P.SUCCESS


# --------------------------------------------------------------------------- finding 5


@pytest.mark.parametrize("cost", [1e7, 1e-44], ids=["dear", "cheap"])
def test_a_terrain_cost_ratio_beyond_the_limit_is_refused_and_the_previous_kept(harness, cost):
    P = _codes()
    h = harness
    _ready(h)
    patch = [((2.0, 2.5), (3.0, 2.5), (3.0, 3.5), (2.0, 3.5))]
    h.send_terrain(terrain_msg([(patch[0], 3.0, "good")]))
    assert h.spin_until(lambda: h.planner.inputs().terrain is not None, STUCK)
    status = h.expect_one_status(lambda: h.send_terrain(terrain_msg([(patch[0], cost, "bad")])))
    assert status.code == P.INVALID_INPUT
    assert "terrain rejected (keeping the previous terrain)" in status.message and "ratio" in status.message
    assert h.planner.inputs().terrain.regions[0].label == "good"
    assert _goal_status(h, GOAL).code == P.SUCCESS


def test_a_map_origin_of_1e20_is_refused_and_the_previous_kept(harness):
    P = _codes()
    h = harness
    _ready(h)
    status = h.expect_one_status(lambda: h.send_map(map_msg(grid([WALL]), origin=(1e20, 0.0))))
    assert status.code == P.INVALID_INPUT
    assert status.message.startswith("map rejected (keeping the previous map)") and "1e+20" in status.message
    assert len(status.message) < 300
    assert _goal_status(h, GOAL).code == P.SUCCESS


def test_a_mask_kind_that_would_break_the_cost_ratio_is_refused(harness):
    """Found in review: re-reading the mask another way skipped the ratio check with the layer."""
    from rclpy.parameter import Parameter
    P = _codes()
    h = harness
    _ready(h, terrain_mask_kind="cost")
    patch = ((2.0, 2.5), (3.0, 2.5), (3.0, 3.5), (2.0, 3.5))
    h.send_terrain(terrain_msg([(patch, 5e-5, "cheap")]))           # with the cost mask: ratio 2.2e5
    assert h.spin_until(lambda: h.planner.inputs().terrain is not None, STUCK)
    data = np.zeros((20, 20), dtype=np.int8)
    data[5, 5] = 99                    # cost: 1 + 99 / 10 = 10.9; speed_percent: 100 / 1 = 100, ratio 2e6
    h.mask_pub.publish(map_msg(data, origin=(6.0, 3.0)))
    assert h.spin_until(lambda: h.planner.inputs().mask is not None, STUCK)
    result = h.planner.set_parameters([Parameter("terrain_mask_kind", value="speed_percent")])[0]
    assert not result.successful and "ratio" in result.reason
    assert _goal_status(h, GOAL).code == P.SUCCESS


def test_a_terrain_layer_too_large_is_refused_by_its_size_before_it_is_read(harness):
    """Found in review: rclpy deserialised any layer (4 s per million vertices) before the limits."""
    P = _codes()
    h = harness
    _ready(h, max_map_cells=20_000)
    msg = terrain_msg()
    msg.info.width, msg.info.height, msg.info.resolution = 2000, 1100, 0.05
    msg.info.origin.orientation.w = 1.0
    msg.costs = array.array("f", bytes(4 * 2000 * 1100))          # 8.8 MB of zeros
    status = h.expect_one_status(lambda: h.send_terrain(msg))
    assert status.code == P.INVALID_INPUT and "bytes is larger than" in status.message
    assert _goal_status(h, GOAL).code == P.SUCCESS


# --------------------------------------------------------------------------- finding 6


def _triangles(n, size=40.0, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        c = rng.random(2) * (size - 1.0)
        tri = c + rng.random((3, 2)) * 0.4
        out.append(([tuple(p) for p in tri], 2.0, ""))
    return out


def test_a_first_plan_over_many_triangles_is_cancelled_within_bounded_cpu(harness):
    """10.3 s of flat-map building ignored a cancel at 9df9e9f."""
    P = _codes()
    h = harness
    h.start_planner(max_planning_time=60.0)
    h.send_map(map_msg(np.zeros((800, 800), dtype=np.int8)))   # 40 x 40 m
    h.send_terrain(terrain_msg(_triangles(20_000)))
    assert h.spin_until(lambda: h.planner.inputs().terrain is not None and h.planner.map_frame() is not None, STUCK)
    h.send_start(0.5, 0.5, 0.0)
    h.spin_for(0.05)
    n = len(h.statuses)
    worker = h.planner.worker
    cpu0 = thread_cpu(worker.thread)
    h.send_goal(39.0, 39.0)
    # Cancel once the plan has worked 0.3 s of CPU (at 9df9e9f: inside the flat-cost map, ~9 s).
    busy = lambda: worker.running is not None and thread_cpu(worker.thread) - cpu0 >= 0.3  # noqa: E731
    assert h.spin_until(lambda: busy() or len(h.statuses) > n, STUCK)
    if len(h.statuses) > n:
        return  # planned within 0.3 s of CPU: nothing left to cancel
    at_cancel = thread_cpu(worker.thread)
    if not worker.cancel(worker.running.seq, "cancelled by the test"):
        return  # the plan finished between the check and the cancel: nothing left to cancel
    assert h.spin_until(lambda: len(h.statuses) > n, STUCK)
    assert thread_cpu(worker.thread) - at_cancel < 0.5
    assert h.statuses[n].code == P.CANCELED and "cancelled by the test" in h.statuses[n].message


# --------------------------------------------------------------------------- finding 8


def test_a_newer_request_says_which_request_superseded_the_running_one(harness):
    P = _codes()
    h = harness
    ring = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
    h.start_planner(max_resolution=16, max_planning_time=60.0, request_policy="latest")
    h.send_map(map_msg(grid(ring)))
    assert h.spin_until(lambda: h.planner.map_frame() is not None, STUCK)
    h.send_start(*START)
    h.spin_for(0.05)
    n = len(h.statuses)
    h.send_goal(8.5, 2.0)                     # walled in: searches for a long time
    assert h.spin_until(lambda: h.planner.worker.running_cancel is not None, STUCK)
    h.send_goal(6.0, 3.5)
    assert h.spin_until(lambda: len(h.statuses) >= n + 2, STUCK)
    canceled = next(s for s in h.statuses[n:] if s.code == P.CANCELED)
    assert "superseded by newer request" in canceled.message and "goal_pose" in canceled.message
    assert "canceled by a newer request" not in canceled.message


def test_a_client_cancel_says_it_came_from_the_client(harness):
    from terrain_planner_msgs.action import ComputePathToPose
    from rclpy.action import ActionClient
    from terrain_planner.ros.conversions import pose_stamped
    h = harness
    ring = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
    h.start_planner(max_resolution=16, max_planning_time=60.0)
    h.send_map(map_msg(grid(ring)))
    assert h.spin_until(lambda: h.planner.map_frame() is not None, STUCK)
    client = ActionClient(h.peer, ComputePathToPose, h.our_action("compute_path_to_pose"))
    assert client.wait_for_server(timeout_sec=STUCK)
    goal = ComputePathToPose.Goal(goal=pose_stamped(8.5, 2.0, 0.0, "map"),
                                  start=pose_stamped(*START, "map"), use_start=True)
    sent = client.send_goal_async(goal)
    assert h.spin_until(sent.done, STUCK)
    handle = sent.result()
    assert h.spin_until(lambda: h.planner.worker.running_cancel is not None, STUCK)
    cancel = handle.cancel_goal_async()
    assert h.spin_until(cancel.done, STUCK)
    result = handle.get_result_async()
    assert h.spin_until(result.done, STUCK)
    message = result.result().result.status.message
    assert "canceled by its client" in message and "newer request" not in message


# --------------------------------------------------------------------------- finding 9


def test_goals_lost_in_a_burst_are_lost_in_the_goal_services_queue_and_paced_goals_all_arrive(harness):
    """Finding 9, found out: the goal service keeps the last 10 requests (rclpy's default, as Nav2's),
    so 100 goals sent back to back lose all but about 10 in the server's reader, while 100 goals each
    sent once the last was accepted (as Nav2's behaviour tree sends them) all get a result.  The
    limit is documented in actions.py and README; a deeper server queue moved the loss to clients."""
    from rclpy.action import ActionClient
    from rclpy.qos import qos_profile_services_default
    from terrain_planner.ros.conversions import pose_stamped
    from terrain_planner_msgs.action import ComputePathToPose
    P = _codes()
    h = harness
    _ready(h)
    assert qos_profile_services_default.depth == 10
    client = ActionClient(h.peer, ComputePathToPose, h.our_action("compute_path_to_pose"))
    assert client.wait_for_server(timeout_sec=STUCK)

    def goal(k):
        return ComputePathToPose.Goal(goal=pose_stamped(6.5 + 0.03 * k, 1.0, 0.0, "map"),
                                      start=pose_stamped(*START, "map"), use_start=True)
    results = []
    for k in range(100):
        sent = client.send_goal_async(goal(k))
        assert h.spin_until(sent.done, STUCK), f"goal {k} got no response"
        # The result service keeps 10 requests too: ask as each goal is accepted, not all at the end.
        results.append(sent.result().get_result_async())
    assert h.spin_until(lambda: all(r.done() for r in results), STUCK), \
        f"{sum(r.done() for r in results)} of 100 goals got a result"
    codes = [r.result().result.status.code for r in results]
    assert set(codes) <= {P.SUCCESS, P.CANCELED} and codes[-1] == P.SUCCESS


# --------------------------------------------------------------------------- finding 10


def test_a_position_of_1e308_gives_a_short_outside_map_message(harness):
    P = _codes()
    h = harness
    _ready(h)
    status = _goal_status(h, (1e308, 1.0))
    assert status.code == P.GOAL_OUTSIDE_MAP
    assert "1e+308" in status.message and len(status.message) < 200, status.message
