recorder:
  ros__parameters:
    output: ''                  # empty: bags/ftde_<local time>
    topics: [/joint_states, /effort_controller/commands, /controller/state, /arm_sim/ground_truth, /clock]
    compression: zstd           # zstd | lz4 | none
