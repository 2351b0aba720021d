"""The planning core must import nothing from ROS."""

import pkgutil
import subprocess
import sys
import textwrap
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "terrain_planner" / "terrain_planner"
#: Every module of the package is core except the ros/ subpackage (structural: a new module is core
#: unless it is put there), subpackages' modules included (e.g. ``steering.dubins``).
SUBPACKAGES = sorted(m.name for m in pkgutil.iter_modules([str(PACKAGE)]) if m.ispkg and m.name != "ros")
CORE = sorted([m.name for m in pkgutil.iter_modules([str(PACKAGE)]) if not m.ispkg and m.name != "__main__"]
              + SUBPACKAGES + [f"{p}.{m.name}" for p in SUBPACKAGES for m in pkgutil.iter_modules([str(PACKAGE / p)])])


def test_the_core_list_is_found_not_written():
    assert {"footprint", "steering.reeds_shepp", "search", "planner", "steering.dubins", "steering.cc", "worker",
            "parameters"} <= set(CORE)
    ros_side = {m.name for m in pkgutil.iter_modules([str(PACKAGE / "ros")])}
    assert {"node", "conversions", "scenario_publisher", "demo"} <= ros_side
    assert not ros_side & set(CORE)


def test_core_modules_import_no_ros():
    code = textwrap.dedent(f"""
        import importlib, sys
        class Block:
            def find_spec(self, name, path=None, target=None):
                root = name.split('.')[0]
                if root in ('rclpy', 'rosidl_runtime_py', 'rcl_interfaces', 'std_msgs', 'nav_msgs',
                            'geometry_msgs', 'visualization_msgs', 'terrain_planner_msgs', 'ament_index_python'):
                    raise ImportError('ROS module imported by the core: ' + name)
        sys.meta_path.insert(0, Block())
        for mod in {CORE!r}:
            importlib.import_module('terrain_planner.' + mod)
        print('ok')
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("ok")
