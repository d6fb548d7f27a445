# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The arm_sim node's parameters (ftde_sim.arm_sim_node); the format is described in
# ftde_control/parameters/schema.py. All are read once, at start-up.
arm_sim:
  backend:
    type: string
    default_value: pybullet
    read_only: true
    description: the simulator, pybullet (any URDF) or analytic (the paper's eq. (23) plant)
    validation:
      one_of: [[pybullet, analytic]]
  mode:
    type: string
    default_value: lockstep
    read_only: true
    description: lockstep, one period per torque command, or realtime, one per wall-clock tick
    validation:
      one_of: [[lockstep, realtime]]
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
    description: joint names, in command order
    validation:
      not_empty: []
      unique: []
      element_not_empty: []
  rate_hz:
    type: double
    default_value: 1000.0
    read_only: true
    description: simulation rate, Hz; the period is 1/rate_hz
    validation:
      gt: [0.0]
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
    description: q(0), rad
    validation:
      size_of: [joints]
  gravity:
    type: double_array
    read_only: true
    description: >-
      gravitational acceleration (x, y, z) in the URDF's root frame, m/s^2; not set, (0, 0,
      -9.81) for a urdf given, none for the paper's arm (urdf not set, or analytic), which is
      horizontal: it moves in the x-y plane about z axes, so (0, -9.81, 0) hangs it vertically
      and z exerts no torque (analytic refuses x and +y components)
    validation:
      fixed_size: [3]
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
  command_timeout:
    type: double
    default_value: 0.05
    read_only: true
    description: >-
      s without a command before realtime mode applies zero torque; lockstep mode re-publishes
      the state at this period until commands come
    validation:
      gt: [0.0]
  duration:
    type: double
    read_only: true
    description: simulated seconds before the node exits; not set, run until stopped
    validation:
      gt: [0.0]
  effort_limit:
    type: double
    default_value: 10000.0
    read_only: true
    description: commands beyond this magnitude, N m, are ignored
    validation:
      gt: [0.0]
  wait_for_subscribers:
    type: int
    default_value: 0
    read_only: true
    description: >-
      publish nothing until /joint_states has this many subscribers and, if not 0, ground
      truth and /clock one each
    validation:
      gt_eq: [0]
  start_delay:
    type: double
    default_value: 0.0
    read_only: true
    description: s to wait once subscribed, so that the subscribers have matched this node too
    validation:
      gt_eq: [0.0]
