"""
Controlled passage of a robot wrist through its singularity.

Three wings, imported in one direction only, tools -> nodes -> core:

* :mod:`wrist_singularity.core`: kinematics, policies, path and wrist model,
  plain functions and small classes on numpy; never imports rclpy;
* :mod:`wrist_singularity.nodes`: the thin ROS nodes, which convert messages
  and call the core;
* :mod:`wrist_singularity.tools`: offline work, from comparison runs and
  reports to bags and benchmarks.
"""
