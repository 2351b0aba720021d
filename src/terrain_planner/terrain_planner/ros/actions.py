"""Nav2-style action servers: ``compute_path_to_pose`` and ``compute_path_through_poses``.

One adapter class, :class:`PlanActionServer`, serves both actions, for our
types (``terrain_planner_msgs/action/...``) and, when ``nav2_msgs`` is
installed, for Nav2's own, so that Nav2's behaviour-tree navigator can call
this planner in place of planner_server.  What differs between the types is
data, :class:`ActionGlue` (the type, the package, whether it is a route), and
the result's extra fields, filled only where the type has them.

How a goal runs
---------------
rclpy runs an action's execute callback on the executor thread; an
``async`` one that awaits a plan is polled by the executor without pause (it
keeps re-running pending tasks), which would take a core from the planner.
So the goal is handed to the node's worker when it is accepted, the goal
stays ACCEPTED while it plans (feedback flows meanwhile), and when the
worker finishes the request it stores the result and wakes the server's
callback group (a guard condition), which calls ``execute`` on the goal: the
execute callback then only reports the result that is ready.  The wake-up
shares the group of the server's cancel handling, so under a multi-threaded
executor a client's cancel is applied either wholly before the goal executes
(CANCELED) or is refused (the result is ready).

planner_server's goal semantics
-------------------------------
* Goals are refused while the node is not active (logged, as Nav2's simple
  action server does).
* An unknown non-empty ``planner_id`` is INVALID_PLANNER; an empty one is the
  default planner.
* The running plan finishes; one goal waits, and a newer goal replaces it
  (the older ends ABORTED, UNKNOWN, saying which goal replaced it).  Under
  ``request_policy: latest`` a newer goal also stops the running one, which
  ends ABORTED the same way.  A ``goal_pose`` topic goal never does either.
* CANCELED comes only from the client's own cancel, with error_code NONE, as
  planner_server answers it.  A goal whose result is ready cannot be canceled.
* Every goal gets exactly one result: the worker finishes every request once.
  The result's path is also published on ``plan`` with its markers, and its
  status on ``planner_status``.
"""

from __future__ import annotations

import dataclasses
import threading
from dataclasses import dataclass

from builtin_interfaces.msg import Duration
from nav_msgs.msg import Path
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from terrain_planner_msgs.msg import PlannerStatus

from . import conversions as conv
from ..errors import InvalidInput

#: Our status code -> Nav2's error-code name (the same names in both Nav2 actions): the one table.
#: Nav2 has no code for a bad request, a missing map or a goal superseded; they are UNKNOWN, with the
#: reason in ``error_msg``; a level too large for the memory budget found no valid path.  A client's
#: own cancel is NONE (planner_server's answer), set where the goal ends.
NAV2_ERROR_CODES = {
    "SUCCESS": "NONE",
    "NO_PATH": "NO_VALID_PATH",
    "START_IN_COLLISION": "START_OCCUPIED",
    "GOAL_IN_COLLISION": "GOAL_OCCUPIED",
    "START_OUTSIDE_MAP": "START_OUTSIDE_MAP",
    "GOAL_OUTSIDE_MAP": "GOAL_OUTSIDE_MAP",
    "INVALID_INPUT": "UNKNOWN",
    "TIMEOUT": "TIMEOUT",
    "NO_MAP": "UNKNOWN",
    "CANCELED": "UNKNOWN",
    "GRID_TOO_LARGE": "NO_VALID_PATH",
    "TF_ERROR": "TF_ERROR",
    "INVALID_PLANNER": "INVALID_PLANNER",
}


#: How long a finished goal's result stays available to its client [s].
RESULT_TIMEOUT = 10

#: The action's services keep rclpy's default QoS (reliable, volatile, the last 10 requests), as
#: Nav2's servers do.  A client that sends more than 10 goals before the server's executor takes them
#: loses the rest in the server's request reader (100 goals back to back: 10 arrived).  A deeper
#: server queue is no fix: it moved the loss to clients' default response readers (the soak's 500
#: goals at 50/s: 410 of 500 acceptances arrived with depth 1,000, 478 with 100, all 500 with 10).
#: Send goals as Nav2's behaviour tree does, each once the last is accepted, or a few ms apart.


@dataclass(frozen=True)
class ActionGlue:
    """What differs between one action type and another.

    Attributes
    ----------
    action_type : type
        The generated action class.
    name : str
        The action's name, as served.
    route : bool
        ComputePathThroughPoses (``goals``) rather than ComputePathToPose.
    package : str
        ``terrain_planner_msgs`` or ``nav2_msgs``.
    extended : bool
        Our types: the result has ``status`` (and a route's ``order``, ``leg_costs``), the feedback
        has the search's progress.  Nav2's feedback is empty.
    """

    action_type: type
    name: str
    route: bool
    package: str
    extended: bool = False

    def error_code(self, status_code: int) -> int:
        """The type's error code for one of our PlannerStatus codes."""
        name = NAV2_ERROR_CODES.get(conv.STATUS_NAMES.get(status_code, ""), "UNKNOWN")
        return int(getattr(self.action_type.Result, name))


def nav2_glue() -> list[ActionGlue]:
    """Nav2's two actions, or [] when nav2_msgs is not installed."""
    try:
        from nav2_msgs.action import ComputePathThroughPoses, ComputePathToPose
    except ImportError:
        return []
    return [ActionGlue(ComputePathToPose, "compute_path_to_pose", False, "nav2_msgs"),
            ActionGlue(ComputePathThroughPoses, "compute_path_through_poses", True, "nav2_msgs")]


def our_glue() -> list[ActionGlue]:
    """Our two actions."""
    from terrain_planner_msgs.action import ComputePathThroughPoses, ComputePathToPose

    return [ActionGlue(ComputePathToPose, "compute_path_to_pose", False, "terrain_planner_msgs", True),
            ActionGlue(ComputePathThroughPoses, "compute_path_through_poses", True, "terrain_planner_msgs", True)]


def serve_actions(node, nav2_actions: str) -> list:
    """The node's action servers: Nav2's types under the standard names when ``nav2_actions`` is
    ``on`` (nav2_msgs required) or ``auto`` (when installed), else ours under those names.

    Two servers of different types cannot share one name, so with Nav2's types ours move to
    ``terrain_planner/compute_path_to_pose`` and ``terrain_planner/compute_path_through_poses``
    (relative names, under the node's namespace).

    Raises
    ------
    InvalidInput
        ``nav2_actions: on`` without nav2_msgs.
    """
    nav2 = nav2_glue() if nav2_actions in ("auto", "on") else []
    if nav2_actions == "on" and not nav2:
        raise InvalidInput("nav2_actions is 'on' but nav2_msgs cannot be imported; install Nav2 "
                           "(ros-jazzy-nav2-msgs) or set nav2_actions to auto or off")
    ours = our_glue()
    if nav2:
        ours = [dataclasses.replace(g, name="terrain_planner/" + g.name) for g in ours]
    return [PlanActionServer(node, glue) for glue in nav2 + ours]


class PlanActionServer:
    """One action server over the node's requests (module docstring).

    Parameters
    ----------
    node : PlannerNode
        Gives ``plan_request``, ``cancel_request``, ``latest_start``.
    glue : ActionGlue
    """

    def __init__(self, node, glue: ActionGlue) -> None:
        self.node = node
        self.glue = glue
        self.name = glue.name
        self._lock = threading.Lock()
        self._seq: dict[bytes, int] = {}       # goal id -> request number
        self._results: dict[bytes, tuple] = {}  # goal id -> (Result, status code)
        self._ready: list = []                   # goal handles whose result is stored, to execute
        group = node.default_callback_group
        # A finished goal's result is kept RESULT_TIMEOUT s for its client to fetch (rclpy's default,
        # 15 min, kept ~10 kB a goal: under a goal spam the node grew without bound).
        self._server = ActionServer(node, glue.action_type, glue.name, execute_callback=self._execute,
                                    goal_callback=self._goal,
                                    handle_accepted_callback=self._accepted, cancel_callback=self._cancel,
                                    result_timeout=RESULT_TIMEOUT, callback_group=group)
        # Results are handed to the server's own callback group: under a multi-threaded executor a
        # group-less task could run while rclpy is still applying a cancel this server accepted
        # (check-then-EXECUTE against CANCEL_GOAL: a goal ABORTED after its cancel was accepted, or
        # left CANCELING with no result).
        self._ready_signal = node.create_guard_condition(self._execute_ready, callback_group=group)

    def destroy(self) -> None:
        self._server.destroy()
        self.node.destroy_guard_condition(self._ready_signal)

    # ----------------------------------------------------------------- executor thread

    def _goal(self, request) -> GoalResponse:
        """Accept goals only while the node is active."""
        if self.node.is_active:
            return GoalResponse.ACCEPT
        self.node.get_logger().warning(f"{self.name}: goal rejected: the planner is not active (lifecycle state "
                                       f"{self.node.lifecycle_state()})")
        return GoalResponse.REJECT

    def _accepted(self, goal_handle) -> None:
        """A goal was accepted: hand it to the worker (it is executed once its plan is done)."""
        key = bytes(goal_handle.goal_id.uuid)
        goal = goal_handle.request
        try:
            self.node.check_planner_id(str(getattr(goal, "planner_id", "")))
            start, goals = self._poses(goal)
        except Exception as exc:  # a bad pose, no start, no goals: answered at once
            status = self.node.reject(exc, self.name, prefix=f"{self.name} goal rejected: ")
            code = getattr(self.glue.action_type.Result, "NO_VIAPOINTS_GIVEN", None) \
                if isinstance(exc, _NoGoals) else None
            self._done(goal_handle, status, Path(header=status.header), None, code)
            return

        def progress(budget, leg):
            self._feedback(goal_handle, budget, leg)

        # The trigger names the kind of request (whichever name this server has).
        trigger = "compute_path_through_poses" if self.glue.route else "compute_path_to_pose"
        seq = self.node.plan_request(trigger, start, goals, bool(getattr(goal, "optimize_order", False)),
                                     progress, lambda outcome: self._done(goal_handle, outcome.status, outcome.path,
                                                                          outcome.route))
        if seq is not None:
            with self._lock:
                if key not in self._results:   # not answered already
                    self._seq[key] = seq

    def _cancel(self, goal_handle) -> CancelResponse:
        """A client asked to cancel: the request stops at its next budget check (refused once the
        goal's result is ready: it is being reported)."""
        key = bytes(goal_handle.goal_id.uuid)
        with self._lock:
            if key in self._results:
                return CancelResponse.REJECT
            seq = self._seq.get(key)
        # The worker refuses once the plan has returned (its answer is decided): so do we.
        if seq is None or not self.node.cancel_request(seq):
            return CancelResponse.REJECT
        return CancelResponse.ACCEPT

    def _execute_ready(self) -> None:
        """Execute the goals whose result is stored (the server's callback group: after any cancel
        being handled is applied)."""
        with self._lock:
            ready, self._ready = self._ready, []
        for goal_handle in ready:
            goal_handle.execute()

    def _execute(self, goal_handle):
        """Report the result that is ready, ending the goal in the state it earned."""
        key = bytes(goal_handle.goal_id.uuid)
        with self._lock:
            result, code = self._results.pop(key)
            self._seq.pop(key, None)
        try:
            if goal_handle.is_cancel_requested:
                result.error_code = 0   # NONE: planner_server's answer to a client's cancel
                goal_handle.canceled()
            elif code == PlannerStatus.SUCCESS:
                goal_handle.succeed()
            else:   # a failure, or superseded / deactivated (CANCELED is for the client's cancel only)
                goal_handle.abort()
        except Exception as exc:  # an unexpected state: rclpy aborts a goal left active, with this result
            self.node.get_logger().error(f"{self.name}: ending a goal failed: {exc}")
        return result

    # ----------------------------------------------------------------- any thread

    def _poses(self, goal) -> tuple:
        """The request's start and goals, each ((x, y, yaw), frame), checked; the start None for
        ``use_start`` false (the robot's pose, looked up when planning starts)."""
        map_frame = self.node.map_frame()
        start = None
        if goal.use_start:
            start = (conv.pose_from_msg(goal.start.pose, "start"), goal.start.header.frame_id)
            self.node.transforms.check(start[1], map_frame, "start")
        if self.glue.route:
            stamped = list(goal.goals)   # Jazzy's PoseStamped[] (Nav2 after Jazzy wraps them in nav_msgs/Goals)
        else:
            stamped = [goal.goal]
        if self.glue.route and not stamped:
            raise _NoGoals("the goal has no poses in goals")
        goals = []
        for n, p in enumerate(stamped):
            what = f"goals[{n}]" if self.glue.route else "goal"
            goals.append((conv.pose_from_msg(p.pose, what), p.header.frame_id))
            self.node.transforms.check(p.header.frame_id, map_frame, what)
        return start, goals

    def _feedback(self, goal_handle, budget, leg: int) -> None:
        """Progress of the running plan (worker thread); Nav2's feedback is empty."""
        if not self.glue.extended:
            return
        feedback = self.glue.action_type.Feedback(
            level=budget.level, explored_states=min(budget.expansions, 2 ** 32 - 1), elapsed=budget.elapsed(),
            best_cost=-1.0 if budget.best_cost is None else budget.best_cost)
        if self.glue.route:
            feedback.leg = leg
        try:
            goal_handle.publish_feedback(feedback)
        except Exception:  # noqa: BLE001 - a goal torn down meanwhile: progress is best effort
            pass

    def _done(self, goal_handle, status: PlannerStatus, path: Path, route, error_code: int | None = None) -> None:
        """The request ended (worker thread, or this one when answered at once): store the result and
        let the goal execute, which reports it."""
        result = self.glue.action_type.Result()
        try:
            result.path = path
            result.planning_time = _duration(status.planning_time)
            result.error_code = self.glue.error_code(status.code) if error_code is None else int(error_code)
            result.error_msg = "" if status.code == PlannerStatus.SUCCESS else status.message
            if self.glue.extended:
                result.status = status
                if route is not None:
                    result.order = [int(i) for i in route.order]
                    result.leg_costs = [float(c) for c in route.leg_costs]
        finally:  # whatever happened above, the goal gets its (possibly partial) result
            with self._lock:
                self._results[bytes(goal_handle.goal_id.uuid)] = (result, status.code)
                self._ready.append(goal_handle)
            # Executed in the server's callback group, never from here: from the worker thread, or
            # from inside this server's cancel callback, the goal's check-then-EXECUTE could meet
            # CANCEL_GOAL.
            if self.node.executor is not None:
                try:
                    self._ready_signal.trigger()
                except Exception as exc:  # noqa: BLE001 - the node is being destroyed: no client to answer
                    self.node.get_logger().warning(f"{self.name}: a result could not be reported: {exc}")
            else:   # not spun (yet): nothing else can be handling this server's goals
                self._execute_ready()


class _NoGoals(InvalidInput):
    """A through-poses goal without poses (Nav2's NO_VIAPOINTS_GIVEN)."""


def _duration(seconds: float) -> Duration:
    seconds = max(0.0, float(seconds))
    whole = int(seconds)
    return Duration(sec=whole, nanosec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)
