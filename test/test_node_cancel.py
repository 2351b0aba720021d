"""Latest wins: a new goal cancels a long plan, pending requests are replaced (never queued), and
the node keeps answering its parameter services while it plans."""
import time

import pytest

from node_harness import START, Harness, grid, map_msg

# A walled-in goal: every level searches the whole reachable lattice before giving up, which takes
# tens of seconds at max_resolution 16, so the plan is still running when the next goals arrive.
RING = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
TRAPPED = (8.5, 2.0)
REACHABLE = (6.0, 3.5)
LONG = dict(max_resolution=16, max_planning_time=60.0)


def _running(h):
    return lambda: h.planner._cancel is not None


def _start_long_plan(h):
    """Start the planner, give it the ring map and START, send the trapped goal; wait until it plans.

    Returns the number of statuses before that goal.
    """
    h.start_planner(**LONG)
    h.send_map(map_msg(grid(RING)))
    h.send_start(*START)
    h.spin_for(0.05)
    n = len(h.statuses)
    h.send_goal(*TRAPPED)
    assert h.spin_until(_running(h), 2.0), "the long plan did not start"
    return n


def test_new_goal_cancels_long_plan_latest_wins(harness):
    from rcl_interfaces.srv import GetParameters
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    n = _start_long_plan(h)                     # A: long
    h.spin_for(0.3)
    assert len(h.statuses) == n, "plan A finished too early for this test"

    # The executor thread is free while A plans: a parameter service call is answered at once.
    client = h.peer.create_client(GetParameters, h.service("get_parameters"))
    assert client.wait_for_service(timeout_sec=2.0)
    asked = time.monotonic()
    future = client.call_async(GetParameters.Request(names=["max_resolution"]))
    assert h.spin_until(future.done, 2.0)
    assert future.result().values[0].integer_value == 16
    assert time.monotonic() - asked < 1.0

    # B and C (also long) then D (quick), back to back: latest wins.
    sent = time.monotonic()
    h.send_goal(*TRAPPED)                       # B
    h.send_goal(8.4, 2.1)                       # C
    h.send_goal(*REACHABLE)                     # D
    ok = lambda: any(s.code == PlannerStatus.SUCCESS for s in h.statuses[n:])  # noqa: E731
    assert h.spin_until(ok, 5.0), [(s.code, s.message) for s in h.statuses[n:]]
    assert time.monotonic() - sent < 3.0, "the new goal waited behind the old plan"
    h.spin_for(0.3)                             # nothing else may follow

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
    assert h.planner._pending is None


def test_new_start_cancels_long_plan(harness):
    from terrain_planner_msgs.msg import PlannerStatus

    h = harness
    n = _start_long_plan(h)
    h.spin_for(0.1)
    h.send_start(8.5, 1.8, 1.5707963267948966)   # inside the ring: now the goal is reachable
    ok = lambda: any(s.code == PlannerStatus.SUCCESS for s in h.statuses[n:])  # noqa: E731
    assert h.spin_until(ok, 5.0), [(s.code, s.message) for s in h.statuses[n:]]
    assert [s.code for s in h.statuses[n:]] == [PlannerStatus.CANCELED, PlannerStatus.SUCCESS]


def test_destroy_node_stops_a_running_plan(ros_context, ros_executor):
    h = Harness(ros_context, ros_executor)
    _start_long_plan(h)
    worker = h.planner._worker
    started = time.monotonic()
    h.close()
    assert not worker.is_alive()
    assert time.monotonic() - started < 2.0
