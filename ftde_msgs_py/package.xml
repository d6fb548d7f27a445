<?xml version="1.0"?>
<!-- SPDX-FileCopyrightText: 2026 ftde developers -->
<!-- SPDX-License-Identifier: Apache-2.0 -->
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ftde_msgs_py</name>
  <version>0.1.0</version>
  <description>The interface contract of ftde: topic names, QoS, message conversions by joint name,
    message-definition text and rosbag2-compatible MCAP bag I/O.</description>
  <maintainer email="ftde@example.com">ftde developers</maintainer>
  <license>Apache-2.0</license>

  <!-- what the package imports; test/test_dependencies.py holds this list to the code -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <!-- python3-mcap, python3-rosbags: the PyPI packages mcap and rosbags (no rosdep key yet) -->

  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- ruff: the linter test/test_lint.py runs (PyPI: ruff) -->
  <test_depend>python3-ruff</test_depend>
  <test_depend>python3-rosbags</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
