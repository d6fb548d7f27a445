rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 1000000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 5055
  topics_with_message_count:
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_all\n  depth: 0\n  reliability: reliable\n\
        \  durability: volatile\n  deadline: &id001\n    sec: 9223372036\n    nsec:\
        \ 854775807\n  lifespan: *id001\n  liveliness: automatic\n  liveliness_lease_duration:\
        \ *id001\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1001
  - topic_metadata:
      name: /joint_states
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_all\n  depth: 0\n  reliability: reliable\n\
        \  durability: volatile\n  deadline: &id001\n    sec: 9223372036\n    nsec:\
        \ 854775807\n  lifespan: *id001\n  liveliness: automatic\n  liveliness_lease_duration:\
        \ *id001\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1001
  - topic_metadata:
      name: /effort_controller/commands
      type: std_msgs/msg/Float64MultiArray
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_all\n  depth: 0\n  reliability: reliable\n\
        \  durability: volatile\n  deadline: &id001\n    sec: 9223372036\n    nsec:\
        \ 854775807\n  lifespan: *id001\n  liveliness: automatic\n  liveliness_lease_duration:\
        \ *id001\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1052
  - topic_metadata:
      name: /arm_sim/ground_truth
      type: std_msgs/msg/Float64MultiArray
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_all\n  depth: 0\n  reliability: reliable\n\
        \  durability: volatile\n  deadline: &id001\n    sec: 9223372036\n    nsec:\
        \ 854775807\n  lifespan: *id001\n  liveliness: automatic\n  liveliness_lease_duration:\
        \ *id001\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1000
  - topic_metadata:
      name: /controller/state
      type: std_msgs/msg/Float64MultiArray
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_all\n  depth: 0\n  reliability: reliable\n\
        \  durability: volatile\n  deadline: &id001\n    sec: 9223372036\n    nsec:\
        \ 854775807\n  lifespan: *id001\n  liveliness: automatic\n  liveliness_lease_duration:\
        \ *id001\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1001
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - paper_pybullet_1s_0.mcap
  files:
  - path: paper_pybullet_1s_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 1000000000
    message_count: 5055
  custom_data: {}
  ros_distro: jazzy
