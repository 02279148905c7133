<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rotorcm</name>
  <version>0.1.0</version>
  <description>Condition monitoring of rotor-bearing systems: rotor simulator node, fault analyzer node, MCAP record/replay, Foxglove live view and launch files.</description>
  <maintainer email="maintainers@rotorcm.dev">rotorcm maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Built by colcon's ament_python build type (setup.py shim + setup.cfg beside this
       file); the interfaces are the sibling package msgs_schema (rotorcm_msgs). Python
       dependencies that are not ROS packages (numba, mcap, rosbags, foxglove-sdk, ...)
       come from requirements.txt (pip), see README "Use with ROS tools". -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rotorcm_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
