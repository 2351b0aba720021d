<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <!-- Test-only stand-in for Nav2's nav2_msgs (see ../README.md): four of its interfaces, as in
       Nav2 jazzy (nav2_msgs 1.3.13), so that the tests run on the real type names and field set
       where nav2_msgs is not installed. scripts/setup builds it only on the venv route and only
       when nav2_msgs is not importable; it is never built or installed on the /opt/ros/jazzy route. -->
  <name>nav2_msgs</name>
  <version>1.3.13</version>
  <description>Test-only stand-in for Nav2's nav2_msgs (jazzy): ComputePathToPose, ComputePathThroughPoses, IsPathValid and ClearEntireCostmap, field for field. Not Nav2's package.</description>
  <maintainer email="dev@example.com">terrain_planner developers</maintainer>
  <!-- The interface is Nav2's (ros-navigation/navigation2, Apache-2.0). -->
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>action_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
