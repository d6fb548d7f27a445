# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The driver_arm node's parameters (ftde_sim.driver_arm_node): a simulated arm that behaves like
# a real arm's driver (joint_state_broadcaster + JointGroupEffortController); the format is
# described in ftde_control/parameters/schema.py. All are read once, at start-up.
driver_arm:
  backend:
    type: string
    default_value: pybullet
    read_only: true
    description: the simulated arm, pybullet (any URDF) or analytic (the paper's eq. (23) plant)
    validation:
      one_of: [[pybullet, analytic]]
  urdf:
    type: string
    read_only: true
    description: URDF file of the pybullet backend; not set, the shipped Table 1 arm
    validation:
      not_empty: []
  joints:
    type: string_array
    default_value: [joint1, joint2]
    read_only: true
    description: >-
      the controlled joints, in command order (the JointGroupEffortController's joints);
      JointState lists them by name, in alphabetical order
    validation:
      not_empty: []
      unique: []
      element_not_empty: []
  extra_joints:
    type: string_array
    default_value: [gripper_finger_joint]
    read_only: true
    description: >-
      joints that JointState lists too but that take no command (a gripper's), at position 0
      and velocity 0, as a driver reports joints no controller of ftde claims
    validation:
      unique: []
      element_not_empty: []
  rate_hz:
    type: double
    default_value: 500.0
    read_only: true
    description: >-
      the driver's loop rate, Hz, on the steady clock, whatever the controller's rate; each
      tick advances the arm by the wall time measured since the last one
    validation:
      gt: [0.0]
      lt_eq: [10000.0]
  thread_priority:
    type: int
    default_value: 0
    read_only: true
    description: >-
      SCHED_FIFO priority (1-99) for every thread of the node's process, as ros2_control's
      thread_priority (50 there) gives its update loop; 0, normal scheduling. Refused by the
      system (no CAP_SYS_NICE, no rtprio limit), a warning and normal scheduling
    validation:
      bounds: [0, 99]
  initial_positions:
    type: double_array
    default_value: [0.2, 0.2]
    read_only: true
    description: q(0) of the controlled joints, rad, at rest
    validation:
      size_of: [joints]
  disturbance:
    type: bool
    default_value: true
    read_only: true
    description: apply the paper's disturbance tau_d = 0.5 dq^2 + 0.2 q + 0.1
  rotor_inertia:
    type: double_array
    default_value: [0.0]
    read_only: true
    description: >-
      reflected rotor inertia per joint (gear ratio^2 x the rotor's inertia), kg m^2, one value
      for every joint or one per joint, added to the diagonal of the arm's M(q): a drive's
      inertia that the controller's model does not have; 0, none
    validation:
      per_joint: [joints]
      gt_eq: [0.0]
  viscous_friction:
    type: double_array
    default_value: [0.0]
    read_only: true
    description: >-
      viscous friction per joint, N m s/rad (a torque -b dq), one value for every joint or
      one per joint, that the controller's model does not have; 0, none
    validation:
      per_joint: [joints]
      gt_eq: [0.0]
  coulomb_friction:
    type: double_array
    default_value: [0.0]
    read_only: true
    description: >-
      Coulomb (dry) friction per joint, N m, one value for every joint or one per joint, that
      the controller's model does not have: at most this torque against the motion, and a
      joint at rest stays at rest under less (stiction, no chatter at zero velocity); 0, none
    validation:
      per_joint: [joints]
      gt_eq: [0.0]
  brake_until_command:
    type: bool
    default_value: false
    read_only: true
    description: >-
      hold the arm still (its brakes) until the first accepted command, as an arm whose drives
      hold it while no effort controller commands it; false, it moves from the start
  effort_limits:
    type: double_array
    default_value: [1000.0]
    read_only: true
    description: >-
      torque limit per joint, N m; a command beyond it on any joint is rejected whole (the last
      accepted command stays until the command timeout), as a driver refuses it
    validation:
      per_joint: [joints]
      gt: [0.0]
  command_timeout:
    type: double
    default_value: 0.05
    read_only: true
    description: >-
      s (steady clock) after the last accepted command at which the driver applies zero torque
      instead of holding it
    validation:
      gt: [0.0]
  publish_effort:
    type: bool
    default_value: false
    read_only: true
    description: >-
      fill JointState.effort with the torque applied over the last period (0 for the extra
      joints); false, effort is empty, as many drivers send it
  stats_period:
    type: double
    default_value: 1.0
    read_only: true
    description: s (steady clock) between two messages of the counters on ~/stats
    validation:
      gt: [0.0]
