# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# A TEMPLATE for ros2_control's controller_manager, the arm's side of ftde's controller
# (docs/real_arm.md). Not read by any ftde node: give it to your ros2_control bringup (the
# controller_manager's params file) and replace every PLACEHOLDER.
#
# Parameter names checked against ros2_controllers' sources (the generate_parameter_library
# files forward_command_controller/src/forward_command_controller_parameters.yaml and
# joint_state_broadcaster/src/joint_state_broadcaster_parameters.yaml, and
# effort_controllers/src/joint_group_effort_controller.cpp). JointGroupEffortController sets
# interface_name to effort itself; the line is there so that the same block also works as
# forward_command_controller/ForwardCommandController, which newer releases recommend instead.
#
# effort_controller subscribes to /effort_controller/commands (std_msgs/Float64MultiArray,
# one value per joint, in `joints` order) - ftde's default command topic, so no remap is needed
# with this name. It has NO command timeout (ros2_controllers issue #95): while active it holds
# the last command it got; it writes zero to every joint only on deactivate. So the hardware
# interface should zero the torque when commands stop (ftde's controller cannot, if it dies).
#
# joint_state_broadcaster publishes /joint_states (sensor_msgs/JointState) with every state
# interface of every joint (position, velocity, effort if the hardware exports them), stamped
# with the controller_manager's read time, at update_rate.
controller_manager:
  ros__parameters:
    update_rate: 1000  # Hz: ftde's controller runs at rate_hz: 1000.0 (the paper's gains)

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    effort_controller:
      type: effort_controllers/JointGroupEffortController

joint_state_broadcaster:
  ros__parameters:
    use_local_topics: false  # publish /joint_states, not /joint_state_broadcaster/joint_states

effort_controller:
  ros__parameters:
    joints:  # PLACEHOLDER: the arm's joints, in the same order as ftde's `joints`
      - PLACEHOLDER_joint1
      - PLACEHOLDER_joint2
    interface_name: effort
