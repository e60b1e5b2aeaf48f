<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Gust's message types for ROS 2 (docs/ros2.md). The msg/ files are generated from Gust's
     idl/ by scripts/gen-ros2-msgs: do not edit them. Gust itself never builds this package
     (it has no ROS); a ROS 2 user does, with colcon, to read a live Gust system started with
     `--wire ros2`. -->
<package format="3">
  <name>gust_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the Gust quadrotor autonomy stack, with the CDR layout Gust puts on the wire</description>
  <maintainer email="maintainers@users.noreply.gust.example">Gust maintainers</maintainer>
  <license>Same as the Gust repository (which states none yet)</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
