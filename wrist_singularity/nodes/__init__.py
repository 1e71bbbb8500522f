"""The ROS nodes: message conversions and parameters around calls into the core."""
