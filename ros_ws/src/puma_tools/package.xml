<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>puma_tools</name>
  <version>0.1.0</version>
  <description>The puma command line: run, plan, kinematics, model, info, report, replay, evaluate (Table 7.2 campaigns) and identify.</description>
  <maintainer email="puma560-ros@example.org">puma560-ros team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>puma_analysis</exec_depend>
  <exec_depend>puma_bag</exec_depend>
  <exec_depend>puma_bringup</exec_depend>
  <exec_depend>puma_description</exec_depend>
  <exec_depend>puma_dsp</exec_depend>
  <exec_depend>puma_msgs_py</exec_depend>
  <exec_depend>puma_runtime</exec_depend>
  <exec_depend>puma_sim</exec_depend>
  <exec_depend>puma_upper</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-dask-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
