"""``python -m terrain_planner.demo``: the node planning a scenario, end to end (``make demo``).

In one process, on a MultiThreadedExecutor: the planner node (parameters from
``config/txt1.yaml``, then the scenario's vehicle and planner settings), the
scenario publisher (map, terrain, start, goal over DDS) and a listener.  It
waits for the ``planner_status`` and prints it with a short path summary.
Then the ``sim_robot`` node (:mod:`.sim_robot`, the planner's vehicle from its
start pose) drives the published ``plan`` on the same executor, faster than
real time (``--real-time-factor``; one model step per tick, so the figures do
not depend on it), and the demo prints its ``tracking_report`` figures beside
the path summary.  Last it writes a picture of the plan (terrain grey,
obstacles black, explored arcs blue, path yellow squares, start pink, goal
green) to a PNG whose name it prints.  Exit status 0 when a path was found
and driven to its end, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from nav_msgs.msg import Path as PathMsg
from rclpy.executors import MultiThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from terrain_planner_msgs.msg import PlannerStatus

from .conversions import yaw_from_quaternion
from .node import PlannerNode, code_name, parameters_from_settings
from ..scenario import load_scenario
from .scenario_publisher import ScenarioPublisher
from .sim_robot import SimRobot


def config_dir() -> Path:
    """The installed ``share/terrain_planner/config``, else the repository's ``config/``."""
    try:
        from ament_index_python.packages import get_package_share_directory
        installed = Path(get_package_share_directory("terrain_planner")) / "config"
        if (installed / "txt1.yaml").is_file():
            return installed
    except Exception:  # not installed through ament: run from the source tree
        pass
    return Path(__file__).resolve().parents[3] / "config"


def _scenario_path(name: str, config: Path) -> Path:
    path = Path(name)
    if path.is_file():
        return path
    candidate = config / "scenarios" / (name if name.endswith(".yaml") else name + ".yaml")
    if candidate.is_file():
        return candidate
    raise SystemExit(f"demo: no scenario {name!r} (looked for {path} and {candidate})")


def _overrides(scenario) -> list[Parameter]:
    """Node parameters that make the node plan as the scenario file says."""
    params = parameters_from_settings(scenario.settings)
    for key, value in (scenario.raw.get("map") or {}).items():
        params.append(Parameter(key, value=float(value) if key == "inflation_radius" else value))
    mask = scenario.raw.get("terrain_mask")
    if mask:
        params.append(Parameter("terrain_mask_kind", value=str(mask.get("kind", "speed_percent"))))
    # The sim publishes robot_pose as it drives: that must not replan the demo's goal each time.
    params.append(Parameter("replan_on_start", value=False))
    return params


def _final(status: PlannerStatus) -> bool:
    # A goal that beat the start over DDS is answered "no start pose yet" and planned when the start
    # arrives; that answer is not the outcome.
    return not (status.code == PlannerStatus.INVALID_INPUT and "no start pose" in status.message)


def main(argv=None) -> int:
    """Run the demo; see the module docstring."""
    parser = argparse.ArgumentParser(prog="python -m terrain_planner.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="exp2_large_area",
                        help="scenario name under config/scenarios or a YAML path (default: %(default)s)")
    parser.add_argument("--out", help="PNG to write (default: out/demo_<scenario>.png)")
    parser.add_argument("--timeout", type=float, default=60.0, help="longest wait for the plan [s]")
    parser.add_argument("--real-time-factor", type=float, default=10.0,
                        help="how much faster than real time the sim drives the plan (default: %(default)s)")
    parser.add_argument("--namespace", default="",
                        help="ROS namespace of the demo's nodes and topics (default: the root, as RViz expects)")
    opts = parser.parse_args(argv)

    config = config_dir()
    scenario_path = _scenario_path(opts.scenario, config)
    scenario = load_scenario(scenario_path)
    out = Path(opts.out) if opts.out else Path("out") / f"demo_{scenario.name}.png"

    rclpy.init(args=[sys.argv[0]])
    nodes = []
    executor = MultiThreadedExecutor()
    try:
        ns = {"namespace": opts.namespace} if opts.namespace else {}
        planner = PlannerNode(cli_args=["--ros-args", "--params-file", str(config / "txt1.yaml")],
                              parameter_overrides=_overrides(scenario), **ns)
        nodes.append(planner)
        listener = rclpy.create_node("terrain_planner_demo", **ns)
        nodes.append(listener)
        statuses, plans = [], []
        listener.create_subscription(PlannerStatus, "planner_status", statuses.append, 10)
        listener.create_subscription(PathMsg, "plan", plans.append, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        publisher = ScenarioPublisher(str(scenario_path), **ns)
        nodes.append(publisher)
        for node in nodes:
            executor.add_node(node)

        print(f"demo: scenario {scenario.name} ({scenario_path})")
        deadline = time.monotonic() + opts.timeout
        while time.monotonic() < deadline and not any(_final(s) for s in statuses):
            executor.spin_once(timeout_sec=0.1)
        status = next((s for s in statuses if _final(s)), None)
        if status is None:
            print(f"demo: no planner_status within {opts.timeout} s", file=sys.stderr)
            return 1
        if status.code == PlannerStatus.SUCCESS:
            # The path is published just before the status; give it a moment over DDS.
            wait = time.monotonic() + 2.0
            while time.monotonic() < wait and not any(p.poses for p in plans):
                executor.spin_once(timeout_sec=0.05)
        code = _report(status, plans, planner)
        if code == 0:
            code = _drive(executor, nodes, planner, ns, opts.real_time_factor)
        if planner.last_plan is not None and status.code == PlannerStatus.SUCCESS:
            _picture(status, planner, scenario, out)
        return code
    finally:
        executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()


def _report(status: PlannerStatus, plans, planner: PlannerNode) -> int:
    print(f"planner_status: {code_name(status.code)}" + (f": {status.message}" if status.message else ""))
    print(f"  heuristic {status.heuristic}, resolution {status.resolution}, planning time "
          f"{status.planning_time:.3f} s, explored {status.explored_states} states "
          f"(generated {status.generated_states})")
    if status.code != PlannerStatus.SUCCESS:
        return 1
    print(f"  path length {status.path_length:.3f} m, travel time {status.travel_time:.3f} s, "
          f"cost {status.path_cost:.3f} (the search's own path: {status.lattice_length:.3f} m, cost "
          f"{status.lattice_cost:.3f}; optimised in {status.optimize_time:.3f} s)")
    path = next((p for p in reversed(plans) if p.poses), None)
    if path is not None:
        def pose(p):
            q = p.pose
            return f"({q.position.x:.3f}, {q.position.y:.3f}, {yaw_from_quaternion(q.orientation, 'pose'):.3f})"
        print(f"  plan: {len(path.poses)} poses in frame {path.header.frame_id!r}, "
              f"first {pose(path.poses[0])}, last {pose(path.poses[-1])}")
    record = planner.last_plan
    if record is None:
        return 1
    result = record.result
    print(f"  exact pieces: {' '.join(result.words)}; "
          + (f"continuous curvature, |dkappa/ds| <= {result.max_curvature_rate:.2f} 1/m^2" if
             result.continuous_curvature else f"curvature jumps ({result.curvature_note or 'as asked'})"))
    states = result.path
    picks = np.unique(np.linspace(0, len(states) - 1, min(len(states), 8)).round().astype(int))
    print("  along the path (x, y, heading): " + ", ".join(
        f"({states[i, 0]:.2f}, {states[i, 1]:.2f}, {states[i, 2]:.2f})" for i in picks))
    return 0


def _drive(executor, nodes: list, planner: PlannerNode, ns: dict, real_time_factor: float) -> int:
    """Drive the published plan with ``sim_robot`` (the planner's vehicle, from the plan's start) on
    ``executor``; print its tracking figures.  0 when the car reached the goal, 1 when it did not or
    did not finish in time."""
    record = planner.last_plan
    vehicle = planner.settings.vehicle
    x, y, yaw = (float(v) for v in record.result.path[0])
    sim = SimRobot(parameter_overrides=[
        Parameter("x", value=x), Parameter("y", value=y), Parameter("yaw", value=yaw),
        Parameter("speed", value=float(vehicle.velocity)), Parameter("wheelbase", value=float(vehicle.wheelbase)),
        Parameter("max_steering_angle", value=float(vehicle.max_steer)),
        Parameter("max_steering_rate", value=float(vehicle.max_steering_rate)),
        Parameter("real_time_factor", value=float(real_time_factor)),
        Parameter("goal_tolerance", value=float(record.goal_half_width)),
        # The planner logs every robot_pose it is sent: once a simulated second keeps the demo readable.
        Parameter("pose_rate", value=1.0)], **ns)
    nodes.append(sim)
    reports = []
    listener = nodes[1]
    listener.create_subscription(String, "tracking_report", lambda m: reports.append(json.loads(m.data)), QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    executor.add_node(sim)
    model = sim.follower.model
    length = float(record.result.length)
    # Simulated time is 3 x length / speed at most (tracking.drive's limit) plus the servo's settling.
    wall = (3 * length / model.speed + 5.0) / real_time_factor + 10.0
    deadline = time.monotonic() + wall
    while time.monotonic() < deadline and not reports:
        executor.spin_once(timeout_sec=0.05)
    if not reports:
        print(f"demo: sim_robot did not finish the plan within {wall:.0f} s", file=sys.stderr)
        return 1
    r = reports[-1]
    print(f"  driven by sim_robot (L {model.wheelbase} m, servo {model.max_steering_rate} rad/s, "
          f"{model.speed} m/s, {model.control_rate:g} Hz): {r['path_length_m']:.3f} m in {r['drive_time_s']:.2f} s "
          f"simulated; cross-track max {1000 * r['max_cross_track_m']:.1f} mm, rms "
          f"{1000 * r['rms_cross_track_m']:.1f} mm; heading max {math.degrees(r['max_heading_error_rad']):.2f} deg; "
          f"{r['steering_rate_saturated_s']:.2f} s at the servo's rate limit; lateral accel max "
          f"{r['max_lateral_accel']:.2f} m/s^2, jerk max {r['max_lateral_jerk']:.2f} m/s^3; stopped "
          f"{1000 * r['final_position_error_m']:.1f} mm from the end, "
          + ("goal reached" if r["reached_goal"] else "goal NOT reached"))
    return 0 if r["reached_goal"] else 1


def _picture(status: PlannerStatus, planner: PlannerNode, scenario, out: Path) -> None:
    record = planner.last_plan
    out.parent.mkdir(parents=True, exist_ok=True)
    from ..plotting import plot_plan
    title = (f"{scenario.name}: {status.path_length:.2f} m, {status.explored_states} explored, "
             f"resolution {status.resolution} (planner node)")
    written = plot_plan(out, record.world, record.request.start, record.request.goal, record.result,
                        goal_half_width=record.goal_half_width, title=title)
    print(f"picture: {written}")


if __name__ == "__main__":
    sys.exit(main())
