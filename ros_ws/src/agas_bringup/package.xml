<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>agas_bringup</name>
  <version>0.1.0</version>
  <description>Launch files of the AGAS drop graph (ros2 launch agas_bringup drop.launch.yaml; here: agas launch agas_bringup drop.launch.yaml) and the default drop's parameters.</description>
  <maintainer email="maintainers@agas.invalid">AGAS maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ros2launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>agas_sim</exec_depend>
  <exec_depend>agas_guidance</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
