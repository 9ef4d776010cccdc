<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>puma_bag</name>
  <version>0.1.0</version>
  <description>MCAP recordings in rosbag2's layout (profile ros2, ros2msg schemas, CDR): writer, background writer, reader, replay planning; no rclpy.</description>
  <maintainer email="puma560-ros@example.org">puma560-ros team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>puma_msgs_py</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-zstandard</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-lz4</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
