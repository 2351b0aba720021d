"""ament_python packaging of terrain_planner.

Besides the Python package, installs the repository's top-level config/ directory
(parameters, RViz config, scenarios, maps) under share/terrain_planner/config/,
keeping its subdirectories. config/ may be missing or empty.
"""
import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'terrain_planner'

# realpath: colcon's --symlink-install runs setup.py from a build dir of symlinks.
here = os.path.dirname(os.path.realpath(__file__))
config_root = os.path.normpath(os.path.join(here, '..', '..', 'config'))


def config_data_files():
    """One (install_dir, [files]) entry per directory under config/.

    Sources are relative to this package directory (colcon rejects absolute ones).
    """
    by_dir = {}
    for path in sorted(glob(os.path.join(config_root, '**', '*'), recursive=True)):
        if not os.path.isfile(path):
            continue
        sub = os.path.relpath(os.path.dirname(path), config_root)
        dest = os.path.normpath(os.path.join('share', package_name, 'config', sub))
        by_dir.setdefault(dest, []).append(os.path.relpath(path, here))
    return sorted(by_dir.items())


setup(
    name=package_name,
    version='0.1.0',
    # Every subpackage (steering, kernels, ros): a plain `colcon build` installs only what is listed.
    packages=find_packages(include=[package_name, package_name + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ] + config_data_files(),
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='terrain_planner developers',
    maintainer_email='dev@example.com',
    description='Terrain-aware multi-resolution lattice planner for car-like robots.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'planner_node = terrain_planner.ros.node:main',
            'scenario_publisher = terrain_planner.ros.scenario_publisher:main',
            'sim_robot = terrain_planner.ros.sim_robot:main',
        ],
    },
)
