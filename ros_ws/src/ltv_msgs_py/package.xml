<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ltv_msgs_py</name>
  <version>0.1.0</version>
  <description>LTV SIL interface contract: topic names, array layouts, ranges, rates, QoS, CDR codec and ROS message conversion (standard ROS 2 message types).</description>
  <maintainer email="ltv-sil@example.com">LTV SIL team</maintainer>
  <license>TODO: License declaration</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
