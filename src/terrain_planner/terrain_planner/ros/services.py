"""The services Nav2's behaviour trees call on a planner: ``is_path_valid`` and the costmap clear.

Both use nav2_msgs' types when nav2_msgs is installed and ``nav2_actions`` is
not ``off`` (one name serves one type), else ours, which have the same fields
(``terrain_planner_msgs/srv/IsPathValid``, ``.../ClearEntireCostmap``).

* ``is_path_valid`` checks a path against the latest map, terrain and
  footprint with the independent validator's collision rules
  (:func:`..validation.invalid_pose_indices`) and returns the poses whose
  step collides.
* The clear service (named by ``costmap_clear_service``, default
  ``global_costmap/clear_entirely_global_costmap``, which the stock BTs call)
  drops the cached world, so the next plan rebuilds it from the latest map.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ServiceTypes:
    """The two service types, and their package."""

    is_path_valid: type
    clear: type
    package: str


def service_types(nav2_actions: str) -> ServiceTypes:
    """nav2_msgs' types when installed (and ``nav2_actions`` is not ``off``), else ours."""
    if nav2_actions != "off":
        try:
            from nav2_msgs.srv import ClearEntireCostmap, IsPathValid
            return ServiceTypes(IsPathValid, ClearEntireCostmap, "nav2_msgs")
        except ImportError:
            pass
    from terrain_planner_msgs.srv import ClearEntireCostmap, IsPathValid
    return ServiceTypes(IsPathValid, ClearEntireCostmap, "terrain_planner_msgs")


class PlannerServices:
    """The node's two services (module docstring).

    Parameters
    ----------
    node : PlannerNode
        Gives ``path_validity(path_msg) -> (bool, list of int)`` and ``clear_world()``.
    types : ServiceTypes
    clear_name : str
        The clear service's name; '' = none.
    """

    def __init__(self, node, types: ServiceTypes, clear_name: str) -> None:
        self._node = node
        self.types = types
        self._services = [node.create_service(types.is_path_valid, "is_path_valid", self._is_path_valid)]
        self.names = ["is_path_valid"]
        if clear_name:
            self._services.append(node.create_service(types.clear, clear_name, self._clear))
            self.names.append(clear_name)

    def _is_path_valid(self, request, response):
        try:
            response.is_valid, indices = self._node.path_validity(request.path)
            response.invalid_pose_indices = [int(i) for i in indices]
        except Exception as exc:  # noqa: BLE001 - a service callback must answer, never raise
            self._node.get_logger().warning(f"is_path_valid: {exc}")
            response.is_valid, response.invalid_pose_indices = False, []
        return response

    def _clear(self, request, response):
        try:
            self._node.clear_world()
        except Exception as exc:  # noqa: BLE001
            self._node.get_logger().error(f"clearing the cached world failed: {exc}")
        return response

    def destroy(self) -> None:
        for service in self._services:
            self._node.destroy_service(service)
        self._services = []
