<?xml version="1.0"?>
<!-- SPDX-FileCopyrightText: 2026 ftde developers -->
<!-- SPDX-License-Identifier: Apache-2.0 -->
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ftde_sim</name>
  <version>0.1.0</version>
  <description>Simulated arms for ftde: the analytic two-link arm of eq. (23) with Table 1 parameters, a
    PyBullet URDF arm, and the arm_sim node.</description>
  <maintainer email="ftde@example.com">ftde developers</maintainer>
  <license>Apache-2.0</license>

  <!-- what the package imports; test/test_dependencies.py holds this list to the code -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ftde_msgs_py</exec_depend>
  <exec_depend>ftde_control</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pybullet</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- launch, launch_ros: for launch/demo.launch.py only -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- ruff: the linter test/test_lint.py runs (PyPI: ruff) -->
  <test_depend>python3-ruff</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-matplotlib</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
