"""
The core's tests: numpy only, no ROS.

Nothing here or in the tests beside it imports rclpy or a message package;
``test/test_layers.py`` runs this folder with them made unimportable.
"""
