"""ftde_sim: simulated arms for ftde. ``plants`` is pure Python; the node is thin ROS glue."""
