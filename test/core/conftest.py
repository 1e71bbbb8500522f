"""
The core's tests: numpy only, no ROS.

Nothing here or in the tests beside it imports rclpy or a message package;
``test/test_layers.py`` checks that statically, then collects this folder and runs a
sample of it with them made unimportable.
"""

import pytest
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.robots import robot_description, ROBOTS


@pytest.fixture(scope='module')
def arms():
    """Every shipped arm, by name, built once per test module."""
    return {name: Arm(robot_description(name)) for name in ROBOTS}
