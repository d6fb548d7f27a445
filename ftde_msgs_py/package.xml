<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ftde_msgs_py</name>
  <version>0.1.0</version>
  <description>The interface contract of ftde: default topic names shared by every node.</description>
  <maintainer email="ftde@example.com">ftde developers</maintainer>
  <license>Apache-2.0</license>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
