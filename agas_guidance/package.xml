<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>agas_guidance</name>
  <version>0.1.0</version>
  <description>AGAS guidance: planned trajectory from the forecast wind, bang-bang tracking in a tolerance cone, Kalman navigation, batch Monte Carlo engine, and the guidance node.</description>
  <maintainer email="maintainers@agas.invalid">AGAS maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>agas_common</exec_depend>
  <exec_depend>agas_interfaces</exec_depend>
  <exec_depend>agas_sim</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pydantic</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <!-- pip-only: no rosdep key; pip install them (versions: requirements.lock,
         docs/ros2_setup.md) -->
    <agas_pip_depend>filterpy</agas_pip_depend>
    <agas_pip_depend>numba</agas_pip_depend>
    <!-- the Monte Carlo's Dask backend and Parquet store (imported only when used) -->
    <agas_pip_depend>dask</agas_pip_depend>
    <agas_pip_depend>distributed</agas_pip_depend>
    <agas_pip_depend>pyarrow</agas_pip_depend>
    <build_type>ament_python</build_type>
  </export>
</package>
