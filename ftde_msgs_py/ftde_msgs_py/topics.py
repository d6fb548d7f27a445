# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Default topic names (every one is a parameter or a remap in the nodes).

They follow what the ROS 2 ecosystem already uses, so a real arm plugs in:
``/joint_states`` is what joint_state_broadcaster and drivers publish, and
``/effort_controller/commands`` is the input of ros2_control's
``effort_controllers/JointGroupEffortController``.
"""

#: sensor_msgs/JointState feedback
JOINT_STATES = '/joint_states'
#: std_msgs/Float64MultiArray joint torques, N·m, in the controller's joint order
EFFORT_COMMANDS = '/effort_controller/commands'
#: trajectory_msgs/JointTrajectory reference, relative to the controller node
REFERENCE = '~/reference'
#: controller state (reference, error, estimated velocity, TDE estimate), relative to the node
CONTROLLER_STATE = '~/state'
#: diagnostic_msgs/DiagnosticArray health
DIAGNOSTICS = '/diagnostics'
#: rosgraph_msgs/Clock simulated time
CLOCK = '/clock'
