# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Topic names and their message types: the one place they are written (a test holds that).

The defaults follow what the ROS 2 ecosystem already uses, so a real arm plugs in:
``/joint_states`` is what joint_state_broadcaster and drivers publish, and
``/effort_controller/commands`` is the input of ros2_control's
``effort_controllers/JointGroupEffortController``. Every name is a remap away from another arm.

Node-relative names (``~/...``) resolve under the node's name; the ``*_RESOLVED`` constants
are where they land for the default node names, which is what recorders and analyses of
ftde's own runs look for.
"""

#: sensor_msgs/JointState feedback
JOINT_STATES = '/joint_states'
#: std_msgs/Float64MultiArray joint torques, N·m, in the controller's joint order
EFFORT_COMMANDS = '/effort_controller/commands'
#: trajectory_msgs/JointTrajectory reference, relative to the controller node
REFERENCE = '~/reference'
#: control_msgs/action/FollowJointTrajectory action of the controller, relative to the node (the
#: name joint_trajectory_controller serves it under)
FOLLOW_JOINT_TRAJECTORY = '~/follow_joint_trajectory'
#: controller state (reference, error, estimated velocity, TDE estimate), relative to the node
CONTROLLER_STATE = '~/state'
#: the simulator's ground truth (true acceleration, disturbance, applied torque), relative
GROUND_TRUTH = '~/ground_truth'
#: diagnostic_msgs/DiagnosticArray health
DIAGNOSTICS = '/diagnostics'
#: rosgraph_msgs/Clock simulated time
CLOCK = '/clock'
#: std_msgs/Float64MultiArray, labelled: the counters of ftde_sim's driver_arm, relative
DRIVER_STATS = '~/stats'

#: default node names, which the relative names above resolve under
CONTROLLER_NODE = 'controller'
ARM_SIM_NODE = 'arm_sim'


def resolve(node_name: str, name: str) -> str:
    """Resolve a node-relative topic name (``~/x``) for a node in the root namespace.

    >>> resolve('controller', '~/state')
    '/controller/state'
    """
    return f'/{node_name}/{name[2:]}' if name.startswith('~/') else name


#: ``~/state`` of the controller node
CONTROLLER_STATE_RESOLVED = resolve(CONTROLLER_NODE, CONTROLLER_STATE)
#: ``~/reference`` of the controller node
REFERENCE_RESOLVED = resolve(CONTROLLER_NODE, REFERENCE)
#: ``~/follow_joint_trajectory`` of the controller node (an action's name, not a topic's)
FOLLOW_JOINT_TRAJECTORY_RESOLVED = resolve(CONTROLLER_NODE, FOLLOW_JOINT_TRAJECTORY)
#: ``~/ground_truth`` of the arm_sim node
GROUND_TRUTH_RESOLVED = resolve(ARM_SIM_NODE, GROUND_TRUTH)
#: ``~/stats`` of the driver_arm node (its default name, the executable's)
DRIVER_STATS_RESOLVED = resolve('driver_arm', DRIVER_STATS)

#: the message type of each of ftde's topics (resolved names), as rosbag2 writes it
MESSAGE_TYPES = {
    JOINT_STATES: 'sensor_msgs/msg/JointState',
    EFFORT_COMMANDS: 'std_msgs/msg/Float64MultiArray',
    CONTROLLER_STATE_RESOLVED: 'std_msgs/msg/Float64MultiArray',
    REFERENCE_RESOLVED: 'trajectory_msgs/msg/JointTrajectory',
    GROUND_TRUTH_RESOLVED: 'std_msgs/msg/Float64MultiArray',
    CLOCK: 'rosgraph_msgs/msg/Clock',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
    DRIVER_STATS_RESOLVED: 'std_msgs/msg/Float64MultiArray',
}
#: what a recorder of ftde's runs records by default
RECORDED_BY_DEFAULT = (
    JOINT_STATES,
    EFFORT_COMMANDS,
    CONTROLLER_STATE_RESOLVED,
    GROUND_TRUTH_RESOLVED,
    CLOCK,
)
