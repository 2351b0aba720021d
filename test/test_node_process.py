"""The installed executables as separate processes: planner_node starts from config/txt1.yaml and
stops cleanly on Ctrl-C; scenario_publisher feeds it over DDS and a plan comes back; the RViz
config names the node's topics."""
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"


def _exe(name):
    from ament_index_python.packages import get_package_prefix

    path = Path(get_package_prefix("terrain_planner")) / "lib" / "terrain_planner" / name
    assert os.access(path, os.X_OK), f"{path} is not installed; run make setup"
    return str(path)


def _start(name, *args, log):
    return subprocess.Popen([_exe(name), *args], stdout=log, stderr=subprocess.STDOUT,
                            env=dict(os.environ, RCUTILS_LOGGING_BUFFERED_STREAM="0"))


def _namespace():
    # Own namespace: other processes on this ROS domain (another test run, a demo) stay out.
    return f"/process_test_{os.getpid()}_{time.monotonic_ns()}"


#: How long a node may take to say it is ready [s]: with no kernel cache yet it compiles them first
#: (~30 s on an idle 2-core machine, more when it is loaded).
STARTUP_TIMEOUT = 180.0


def _wait_for_text(path, text, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if text in path.read_text():
            return True
        time.sleep(0.05)
    return False


def _stop(proc, timeout=10.0):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        pytest.fail("process did not stop on SIGINT")


def test_planner_node_starts_from_params_file_and_stops_on_sigint(tmp_path):
    log_path = tmp_path / "node.log"
    with open(log_path, "w") as log:
        proc = _start("planner_node", "--ros-args", "--params-file", str(CONFIG / "txt1.yaml"),
                      "-r", f"__ns:={_namespace()}", log=log)
        try:
            assert _wait_for_text(log_path, "active:", STARTUP_TIMEOUT), log_path.read_text()
        finally:
            rc = _stop(proc)
    text = log_path.read_text()
    assert rc == 0, text
    assert "Traceback" not in text
    assert "rho 0.572 m" in text and "heuristic dubins" in text


def test_planner_node_refuses_bad_parameters(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("terrain_planner:\n  ros__parameters:\n    heuristic: bogus\n")
    done = subprocess.run([_exe("planner_node"), "--ros-args", "--params-file", str(bad)],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 1
    assert "cannot start" in done.stderr and "heuristic must be one of" in done.stderr
    assert "Traceback" not in done.stderr


def test_scenario_publisher_feeds_planner_node_across_processes(ros_context, ros_executor, tmp_path):
    import rclpy
    from nav_msgs.msg import Path as PathMsg
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from terrain_planner_msgs.msg import PlannerStatus

    ns = _namespace()
    node = rclpy.create_node("process_test_listener", context=ros_context, namespace=ns)
    ros_executor.add_node(node)
    statuses, plans = [], []
    node.create_subscription(PlannerStatus, "planner_status", statuses.append, 10)
    node.create_subscription(PathMsg, "plan", plans.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    scenario = CONFIG / "scenarios" / "exp2_large_area.yaml"
    planner_log, publisher_log = tmp_path / "planner.log", tmp_path / "publisher.log"
    with open(planner_log, "w") as plog, open(publisher_log, "w") as slog:
        planner = _start("planner_node", "--ros-args", "--params-file", str(CONFIG / "txt1.yaml"),
                         "-r", f"__ns:={ns}", log=plog)
        publisher = None
        try:
            assert _wait_for_text(planner_log, "active:", STARTUP_TIMEOUT), planner_log.read_text()
            # planner_status is volatile: start the scenario only once this listener is matched with
            # the planner's publishers, or a quick plan's status can go out before discovery ends.
            matched = lambda: all(node.count_publishers(f"{ns}/{t}") > 0 for t in ("planner_status", "plan"))  # noqa: E731
            deadline = time.monotonic() + 20.0
            while not matched() and time.monotonic() < deadline:
                ros_executor.spin_once(timeout_sec=0.05)
            assert matched(), "the planner's publishers were not discovered"
            deadline = time.monotonic() + 0.5  # the graph lists a writer a moment before it matches us
            while time.monotonic() < deadline:
                ros_executor.spin_once(timeout_sec=0.05)
            publisher = _start("scenario_publisher", str(scenario), "--ros-args", "-r", f"__ns:={ns}", log=slog)
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline and not (
                    any(s.code == PlannerStatus.SUCCESS for s in statuses) and plans and plans[-1].poses):
                ros_executor.spin_once(timeout_sec=0.05)
        finally:
            codes = [_stop(p) for p in (publisher, planner) if p is not None]
            ros_executor.remove_node(node)
            node.destroy_node()
    logs = planner_log.read_text() + publisher_log.read_text()
    assert any(s.code == PlannerStatus.SUCCESS for s in statuses), logs
    assert plans and plans[-1].poses, logs
    end = plans[-1].poses[-1].pose.position
    assert abs(end.x - 9.0) <= 0.5 and abs(end.y - 0.5) <= 0.5
    # The published path (which went through an obstacle once) against the scenario's own polygons.
    from node_harness import path_xy
    from terrain_planner.scenario import load_scenario
    from terrain_planner.validation import validate_path
    from terrain_planner.vehicle import VehicleParams

    sc = load_scenario(scenario)
    rho = VehicleParams().min_turning_radius
    violations = validate_path(path_xy(plans[-1]), sc.start, sc.goal, 0.5, rho, sc.world)
    assert violations == [], violations
    assert codes == [0, 0], logs
    assert "Traceback" not in logs


def test_scenario_publisher_refuses_missing_file(tmp_path):
    done = subprocess.run([_exe("scenario_publisher"), str(tmp_path / "none.yaml")],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "cannot read scenario" in done.stderr


def test_rviz_config_shows_the_node_topics():
    import yaml

    rviz = yaml.safe_load((CONFIG / "terrain_planner.rviz").read_text())
    manager = rviz["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "map"
    topics = {d["Class"]: d["Topic"]["Value"] for d in manager["Displays"] if "Topic" in d and d.get("Enabled")}
    assert topics["rviz_default_plugins/Map"] == "/map"
    assert topics["rviz_default_plugins/Path"] == "/plan"
    assert topics["rviz_default_plugins/MarkerArray"] == "/explored_states"
    tools = {t["Class"]: t.get("Topic", {}).get("Value") for t in manager["Tools"]}
    assert tools["rviz_default_plugins/SetGoal"] == "/goal_pose"
    assert tools["rviz_default_plugins/SetInitialPose"] == "/initialpose"
