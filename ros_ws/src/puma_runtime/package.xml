<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>puma_runtime</name>
  <version>0.1.0</version>
  <description>What every node process of the PUMA 560 graph shares: rclpy helpers (start gate, executor, clean shutdown, real-time priority), DDS domain isolation, the Fast DDS profile and shared-memory clean-up.</description>
  <maintainer email="puma560-ros@example.org">puma560-ros team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>

  <exec_depend>puma_msgs_py</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
