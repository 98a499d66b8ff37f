<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ltv_bringup</name>
  <version>0.1.0</version>
  <description>Launch files starting the LTV SIL graph (recorder, sensors, GNC, RCS, plant) with a scenario.</description>
  <maintainer email="ltv-sil@example.com">LTV SIL team</maintainer>
  <license>TODO: License declaration</license>

  <exec_depend>ltv_nodes</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
