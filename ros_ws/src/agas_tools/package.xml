<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>agas_tools</name>
  <version>0.1.0</version>
  <description>The agas command-line tool (run, drop, montecarlo, bag, sas), the drop launcher, and the rosbag2 recorder and player nodes.</description>
  <maintainer email="maintainers@agas.invalid">AGAS maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>agas_common</exec_depend>
  <exec_depend>agas_interfaces</exec_depend>
  <exec_depend>agas_sim</exec_depend>
  <exec_depend>agas_guidance</exec_depend>
  <exec_depend>sas_optimizer</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-lz4</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <!-- pip-only: no rosdep key; pip install them (versions: requirements.lock,
         docs/ros2_setup.md) -->
    <agas_pip_depend>rosbags</agas_pip_depend>
    <agas_pip_depend>backports.zstd</agas_pip_depend>
    <agas_pip_depend>tqdm</agas_pip_depend>
    <agas_pip_depend>foxglove-sdk</agas_pip_depend>
    <build_type>ament_python</build_type>
  </export>
</package>
