<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>puma_bringup</name>
  <version>0.1.0</version>
  <description>Brings the PUMA 560 graph up: the graph description, the launcher and monitor behind puma run, fault injection, the offline loop, the recorder and player nodes, the launch file.</description>
  <maintainer email="puma560-ros@example.org">puma560-ros team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>puma_analysis</exec_depend>
  <exec_depend>puma_bag</exec_depend>
  <exec_depend>puma_description</exec_depend>
  <exec_depend>puma_dsp</exec_depend>
  <exec_depend>puma_msgs_py</exec_depend>
  <exec_depend>puma_runtime</exec_depend>
  <exec_depend>puma_sim</exec_depend>
  <exec_depend>puma_upper</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
