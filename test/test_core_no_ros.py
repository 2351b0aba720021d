"""The planning core must import nothing from ROS."""

import subprocess
import sys
import textwrap

CORE = ["cc_paths", "cli", "connections", "dubins", "errors", "grids", "heuristics", "maps", "optimize", "planner",
        "plotting", "scenario", "search", "terrain", "validation", "vehicle", "world"]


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
