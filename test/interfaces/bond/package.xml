<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <!-- Test-only stand-in for bond_core's bond messages (see ../README.md), as in ROS 2 Jazzy's
       bond 4.1.x, so that the node's bond with Nav2's lifecycle_manager can be tested where the
       bond package is not installed. scripts/setup builds it only on the venv route and only when
       bond is not importable; it is never built or installed on the /opt/ros/jazzy route. -->
  <name>bond</name>
  <version>4.1.2</version>
  <description>Test-only stand-in for bond_core's bond messages (Status, Constants), field for field. Not bond_core's package.</description>
  <maintainer email="dev@example.com">terrain_planner developers</maintainer>
  <!-- The interface is bond_core's (ros/bond_core, BSD-3-Clause). -->
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>
  <depend>builtin_interfaces</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
