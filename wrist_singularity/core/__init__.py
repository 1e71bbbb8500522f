"""The ROS-free core: numpy only, never rclpy (``test/test_layers.py`` checks)."""
