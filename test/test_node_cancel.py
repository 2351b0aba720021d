"""Latest wins: a new goal cancels a long plan, pending requests are replaced (never queued), and
the node keeps answering its parameter services while it plans.

No wall-clock bound decides anything here (a loaded machine stretches wall time at will): the
plan's progress and the cost of a cancellation are measured in the worker thread's own CPU time
(``thread_cpu``), "still running" is read from the node's state, and "nothing else follows" is
``Harness.flush`` (a marker whose status comes after every earlier one). The wall-clock timeouts
only stop a stuck test.
"""
from node_harness import START, Harness, grid, map_msg, thread_cpu

# A walled-in goal: every level searches the whole reachable lattice before giving up, which takes
# tens of seconds at max_resolution 16, so the plan is still running when the next goals arrive.
RING = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
TRAPPED = (8.5, 2.0)
REACHABLE = (6.0, 3.5)
# These tests are about latest-wins (request_policy latest); test_node_nav2 covers the default queue.
LONG = dict(max_resolution=16, max_planning_time=60.0, request_policy="latest")
# Worker CPU time [s] from the request that cancels the long plan to the new plan's SUCCESS: the
# long plan stops at its next budget check and the new one takes milliseconds here (about 0.1 s in
# all, measured). Without cancellation the worker would first finish the long plan: tens of seconds.
CANCEL_CPU_LIMIT = 1.0
STUCK = 60.0                    # [s] wall-clock timeout for a stuck test only


def _running(h):
    return lambda: h.planner.worker.running_cancel is not None


def _start_long_plan(h):
    """Start the planner, give it the ring map and START, send the trapped goal; wait until it plans.

    Returns the number of statuses before that goal.
    """
    h.start_planner(**LONG)
    h.send_map(map_msg(grid(RING)))
    h.send_start(*START)
    # The goal must come after map and start, or it would wait for them (NO_MAP / INVALID_INPUT).
    assert h.spin_until(lambda: h.planner.inputs().occupancy is not None and h.planner.latest_start() is not None, STUCK)
    n = len(h.statuses)
    h.send_goal(*TRAPPED)
    assert h.spin_until(_running(h), STUCK), "the long plan did not start"
    return n


def _let_it_search(h, n, cpu_seconds):
    """Spin until the running plan has used ``cpu_seconds`` of worker CPU; it must still be running."""
    worker, cancel = h.planner.worker.thread, h.planner.worker.running_cancel
    start = thread_cpu(worker)
    h.spin_until(lambda: thread_cpu(worker) - start >= cpu_seconds or len(h.statuses) > n, STUCK)
    assert thread_cpu(worker) - start >= cpu_seconds, "the worker is not planning"
    assert len(h.statuses) == n and h.planner.worker.running_cancel is cancel and not cancel.is_set(), \
        "the long plan finished too early for this test"
    return worker, cancel


def _success(h, since):
    from terrain_planner_msgs.msg import PlannerStatus

    return lambda: any(s.code == PlannerStatus.SUCCESS for s in h.statuses[since:])


def test_new_goal_cancels_long_plan_latest_wins(harness):
    from rcl_interfaces.srv import GetParameters
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    n = _start_long_plan(h)                     # A: long
    worker, cancel_a = _let_it_search(h, n, 0.2)

    # The executor thread is free while A plans: a parameter service call is answered, and A is
    # still running when the answer is in (no status yet, its cancel event untouched).
    client = h.peer.create_client(GetParameters, h.service("get_parameters"))
    assert client.wait_for_service(timeout_sec=STUCK)
    future = client.call_async(GetParameters.Request(names=["max_resolution"]))
    assert h.spin_until(future.done, STUCK)
    assert future.result().values[0].integer_value == 16
    assert len(h.statuses) == n and h.planner.worker.running_cancel is cancel_a and not cancel_a.is_set(), \
        "get_parameters was answered only after plan A ended"

    # B and C (also long) then D (quick), back to back: latest wins.
    cpu = thread_cpu(worker)
    h.send_goal(*TRAPPED)                       # B
    h.send_goal(8.4, 2.1)                       # C
    h.send_goal(*REACHABLE)                     # D
    assert h.spin_until(_success(h, n), STUCK), [(s.code, s.message) for s in h.statuses[n:]]
    used = thread_cpu(worker) - cpu
    assert used < CANCEL_CPU_LIMIT, f"the new goal waited behind the old plan ({used:.2f} s of worker CPU)"
    assert cancel_a.is_set()
    h.flush()                                   # nothing else may follow

    codes = [s.code for s in h.statuses[n:]]
    assert len(codes) == 4, [(s.code, s.message) for s in h.statuses[n:]]   # one status per request
    assert codes[-1] == PlannerStatus.SUCCESS
    assert sorted(codes[:-1]) == [PlannerStatus.CANCELED] * 3
    canceled = [s for s in h.statuses[n:] if s.code == PlannerStatus.CANCELED]
    assert max(s.explored_states for s in canceled) > 0     # A was really searching
    assert all(s.message for s in canceled)
    # The path is D's.
    end = h.plan_for(h.statuses[-1]).poses[-1].pose.position
    assert abs(end.x - REACHABLE[0]) < 0.5 and abs(end.y - REACHABLE[1]) < 0.5
    assert h.planner.worker.pending is None


def test_new_start_cancels_long_plan(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    n = _start_long_plan(h)
    worker, cancel = _let_it_search(h, n, 0.1)
    cpu = thread_cpu(worker)
    h.send_start(8.5, 1.8, 1.5707963267948966)   # inside the ring: now the goal is reachable
    assert h.spin_until(_success(h, n), STUCK), [(s.code, s.message) for s in h.statuses[n:]]
    used = thread_cpu(worker) - cpu
    assert used < CANCEL_CPU_LIMIT, f"the new start waited behind the old plan ({used:.2f} s of worker CPU)"
    assert cancel.is_set()
    h.flush()                                   # nothing else may follow
    assert [s.code for s in h.statuses[n:]] == [PlannerStatus.CANCELED, PlannerStatus.SUCCESS]


def test_destroy_node_stops_a_running_plan(ros_context, ros_executor):
    h = Harness(ros_context, ros_executor)
    n = _start_long_plan(h)
    worker, cancel = _let_it_search(h, n, 0.05)
    h.close()
    assert cancel.is_set(), "destroy_node did not cancel the running plan"
    # destroy_node joins the worker for at most 5 s; the plan alone would run for tens of seconds.
    assert not worker.is_alive(), "the worker outlived destroy_node"
