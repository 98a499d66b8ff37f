<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ltv_gnc</name>
  <version>0.1.0</version>
  <description>LTV SIL built-in guidance, navigation and control node.</description>
  <maintainer email="ltv-sil@example.com">LTV SIL team</maintainer>
  <license>TODO: License declaration</license>

  <!-- The ROS nodes of this package also import ltv_nodes.runtime (package `ltv`), and `ltv`
       imports this package (ltv_assembly.build).  package.xml cannot declare that cycle (colcon
       refuses circular dependencies), so only `ltv` -> this package is declared; build
       the whole workspace, or select the packages up to ltv_bringup (see ros_ws/README.md). -->
  <exec_depend>ltv_msgs_py</exec_depend>
  <exec_depend>ltv_plant</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
