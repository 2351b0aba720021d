"""``python -m terrain_planner.demo``: the node planning a scenario, end to end (``make demo``).

In one process, on a MultiThreadedExecutor: the planner node (parameters from
``config/txt1.yaml``, then the scenario's vehicle and planner settings), the
scenario publisher (map, terrain, start, goal over DDS) and a listener.  It
waits for the ``planner_status``, prints it with a short path summary and
writes a picture of the plan (terrain grey, obstacles black, explored arcs
blue, path yellow squares, start pink, goal green) to a PNG whose name it
prints.  Exit status 0 when a path was found, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from nav_msgs.msg import Path as PathMsg
from rclpy.executors import MultiThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from terrain_planner_msgs.msg import PlannerStatus

from .conversions import yaw_from_quaternion
from .node import PlannerNode, code_name, parameters_from_settings
from ..scenario import load_scenario
from .scenario_publisher import ScenarioPublisher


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
        return _report(status, plans, planner, scenario, out)
    finally:
        executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()


def _report(status: PlannerStatus, plans, planner: PlannerNode, scenario, out: Path) -> int:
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
    out.parent.mkdir(parents=True, exist_ok=True)
    from ..plotting import plot_plan
    title = (f"{scenario.name}: {status.path_length:.2f} m, {status.explored_states} explored, "
             f"resolution {status.resolution} (planner node)")
    written = plot_plan(out, record.world, record.request.start, record.request.goal, record.result,
                        goal_half_width=record.goal_half_width, title=title)
    print(f"picture: {written}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
