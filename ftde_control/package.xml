<?xml version="1.0"?>
<!-- SPDX-FileCopyrightText: 2026 ftde developers -->
<!-- SPDX-License-Identifier: Apache-2.0 -->
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ftde_control</name>
  <version>0.1.0</version>
  <description>Robust finite-time H-infinity tracking control with time-delay estimation and a high-gain
    observer (Zhang and Zhang 2020), the FIDC and TDC baselines, the controller and recorder nodes,
    analysis and the ftde CLI.</description>
  <maintainer email="ftde@example.com">ftde developers</maintainer>
  <license>Apache-2.0</license>

  <!-- what the package imports; test/test_dependencies.py holds this list to the code -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ftde_msgs_py</exec_depend>
  <!-- optional: ~/follow_joint_trajectory is served where it is installed (the .venv builds
       it, third_party/control_msgs) -->
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- pinocchio: the rigid-body model of a URDF arm (PyPI: pin) -->
  <exec_depend>pinocchio</exec_depend>

  <test_depend>builtin_interfaces</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- ruff: the linter test/test_lint.py runs (PyPI: ruff) -->
  <test_depend>python3-ruff</test_depend>
  <test_depend>python3-rosbags</test_depend>
  <test_depend>python3-mcap</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
