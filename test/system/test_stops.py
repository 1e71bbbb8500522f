"""
Every way out of the controller process ends with zero rates on every output.

The controller runs as its own process, as ``ros2 run`` starts it, feeding a
velocity interface (its Float64MultiArray output, which a ros2_control
``JointGroupVelocityController`` would hold for ever).  The test moves the
wrist, then ends the process by a signal or a fault in a callback, and
reads the last message on each output.
"""

import math
import os
from pathlib import Path
import select
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.nodes.conversions import hand_rates_to_msg
from wrist_singularity.nodes.entry import PROFILE_VARIABLES, STOP_SIGNALS
from wrist_singularity.tools.processes import stop_process_group

ROOT = Path(__file__).resolve().parents[2]
OUTPUT = '/wrist/commands'

FAULTY = """
import sys
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.entry import run


class FaultyController(ControllerNode):
    steps = 0

    def _on_joint_state(self, msg):
        super()._on_joint_state(msg)
        FaultyController.steps += 1
        if FaultyController.steps == 40:
            raise ZeroDivisionError('a fault in the joint-state callback')


sys.exit(run(FaultyController, sys.argv))
"""

STUCK = """
import ctypes
import sys
from rclpy.node import Node
from wrist_singularity.nodes import entry


class StuckInTeardown(Node):
    def __init__(self, **kwargs):
        super().__init__('stuck', **kwargs)
        self.create_timer(0.1, lambda: print('up', flush=True))

    def destroy_node(self):
        # blocks in C with the GIL held: the worst case of Fast DDS's deadlock in destroying a
        # publisher, which rclpy's destroy may enter with the GIL held
        ctypes.PyDLL(None).sleep(60)


# a short watchdog, so that the test's bound is five times it
entry.TEARDOWN_TIMEOUT = 1.0
sys.exit(entry.run(StuckInTeardown, sys.argv))
"""


def start_controller(code=None):
    """
    Start a controller process with a Float64MultiArray output.

    :param code: Python source to run instead of the controller executable
    :returns: the Popen
    """
    ros_args = ['--ros-args', '-p', f'output_topic:={OUTPUT}', '-p', 'policy:=scaled',
                '-p', 'command_timeout:=5.0']
    command = ([sys.executable, '-c', code, *ros_args] if code else
               [sys.executable, '-m', 'wrist_singularity.nodes.controller_node', *ros_args])
    return subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def drive_until_moving(loop, process):
    """
    Feed hand rates and joint states until the controller commands motion.

    :param loop: the test Loop
    :param process: the controller's Popen
    :returns: ``(commands, arrays, feed)``: the lists the subscriptions fill,
        and a function that publishes one state and one Twist
    """
    driver = loop.add(Node('driver', context=loop.context))
    states = driver.create_publisher(JointState, 'joint_states', 10)
    twists = driver.create_publisher(type(hand_rates_to_msg((0, 0, 0))), 'hand_rates', 10)
    commands, arrays = [], []
    driver.create_subscription(JointState, 'joint_rate_cmd', commands.append, 100)
    driver.create_subscription(Float64MultiArray, OUTPUT, arrays.append, 100)

    def feed():
        twists.publish(hand_rates_to_msg((0.0, 0.3, -0.2)))
        msg = JointState(name=list(JOINT_NAMES), position=[1.5, 0.4, 0.1, 0.0])
        msg.header.stamp = driver.get_clock().now().to_msg()
        states.publish(msg)
        loop.spin_for(1 / 30)

    def moving():
        feed()
        return bool(arrays) and np.any(np.array(arrays[-1].data) != 0.0) and process.poll() is None

    assert loop.spin_until(moving, 20.0), 'the controller never commanded motion'
    return commands, arrays, feed


def last_outputs(commands, arrays):
    """
    Return the last rates received on both outputs.

    :param commands: the joint_rate_cmd messages
    :param arrays: the Float64MultiArray messages
    :returns: ``(velocities, data)`` as lists
    """
    return list(commands[-1].velocity), list(arrays[-1].data)


SIGNALS = [signal.Signals(sig) for sig in STOP_SIGNALS]


def end_by_signal(loop, process, sig):
    """
    Send a signal and wait for the process to end, spinning so the last messages arrive.

    :param loop: the test Loop
    :param process: the Popen
    :param sig: the signal
    :returns: ``(status, stderr)``
    """
    try:
        process.send_signal(sig)
        loop.spin_until(lambda: process.poll() is not None, 10.0)
        loop.spin_for(0.3)
    finally:
        status, stderr = stop_process_group(process)
    return status, stderr


def assert_stopped_by(sig, commands, arrays, status, stderr, speaker='controller'):
    """
    Assert that a process ended by a signal left zero on both outputs and said why.

    :param sig: the signal
    :param commands: the joint_rate_cmd messages
    :param arrays: the Float64MultiArray messages
    :param status: the exit status
    :param stderr: what it logged
    :param speaker: the logger the stop is said under: the node's name, or the process's
    """
    velocities, data = last_outputs(commands, arrays)
    assert velocities == [0.0] * 4 and data == [0.0] * 4
    assert status == 0, stderr
    # before: said under the class's name, [ControllerNode], not the node's
    assert f'[{speaker}]: stopping the robot on {sig.name}' in stderr
    # before: Fast DDS's heartbeat every 3 s, after which alone a reader of another process
    # acknowledges, left every stop waiting out its 0.5 s, unacknowledged, on each output
    assert 'not acknowledged' not in stderr, stderr
    assert 'Traceback' not in stderr


@pytest.mark.parametrize('sig', SIGNALS, ids=[sig.name for sig in SIGNALS])
def test_a_signal_mid_motion_ends_with_zero_on_every_output(loop, reliability, sig):
    process = start_controller()
    try:
        commands, arrays, feed = drive_until_moving(loop, process)
    except BaseException:
        stop_process_group(process)
        raise
    moving = max(abs(v) for v in arrays[-1].data)
    status, stderr = end_by_signal(loop, process, sig)
    # before: SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2 and SIGABRT left the last command on
    # ([0.021, 0.199, 0.006, 0] rad/s measured), with no log line
    assert_stopped_by(sig, commands, arrays, status, stderr)
    reliability(f'controller stopped with {sig.name} mid-motion', 1,
                f'zero rates on joint_rate_cmd and on the Float64MultiArray output before it '
                f'left (it was moving at {math.degrees(moving):.0f} deg/s), a log line naming '
                'the signal; exit status 0', 'nothing')


@pytest.mark.parametrize('sig', SIGNALS, ids=[sig.name for sig in SIGNALS])
def test_a_signal_to_the_one_process_loop_mid_path_ends_with_zero(loop, reliability, sig):
    process = subprocess.Popen(
        [sys.executable, '-m', 'wrist_singularity.nodes.wrist_loop', '--ros-args',
         '-p', f'output_topic:={OUTPUT}'], cwd=ROOT, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    listener = loop.add(Node('listener', context=loop.context))
    commands, arrays = [], []
    listener.create_subscription(JointState, 'joint_rate_cmd', commands.append, 100)
    listener.create_subscription(Float64MultiArray, OUTPUT, arrays.append, 100)
    moving = loop.spin_until(lambda: len(arrays) > 10 and any(arrays[-1].data), 30.0)
    status, stderr = end_by_signal(loop, process, sig)
    assert moving, f'the loop never moved: {stderr[-2000:]}'
    assert_stopped_by(sig, commands, arrays, status, stderr, 'wrist_loop')
    reliability(f'wrist_loop stopped with {sig.name} mid-path', 1,
                'zero rates on joint_rate_cmd and on the Float64MultiArray output, a log line '
                'naming the signal; exit status 0', 'nothing')


FROZEN_READER = """
import sys
import rclpy
from std_msgs.msg import Float64MultiArray

said = []


def received(msg):
    if not said:
        print('received', flush=True)
        said.append(msg)


rclpy.init()
node = rclpy.create_node('frozen_drive')
node.create_subscription(Float64MultiArray, sys.argv[1], received, 10)
rclpy.spin(node)
"""


def test_a_stop_a_frozen_reader_does_not_acknowledge_is_said(loop, reliability):
    # a reader with Fast DDS's own 20 s lease, so that it stays matched once frozen
    environment = {name: value for name, value in os.environ.items()
                   if name not in PROFILE_VARIABLES}
    reader = subprocess.Popen([sys.executable, '-c', FROZEN_READER, OUTPUT], cwd=ROOT,
                              env=environment, stdout=subprocess.PIPE, text=True,
                              start_new_session=True)
    process = start_controller()
    try:
        commands, arrays, feed = drive_until_moving(loop, process)

        def drive_received():
            feed()
            return bool(select.select([reader.stdout], [], [], 0.0)[0])

        # a message received: the controller's writer has matched the drive, not only the graph
        assert loop.spin_until(drive_received, 20.0), 'the drive never received a command'
        os.killpg(reader.pid, signal.SIGSTOP)
        status, stderr = end_by_signal(loop, process, signal.SIGTERM)
    finally:
        stop_process_group(process)
        stop_process_group(reader, signal.SIGKILL)
    velocities, data = last_outputs(commands, arrays)
    assert velocities == [0.0] * 4 and data == [0.0] * 4
    assert status == 0, stderr
    # only the frozen drive's output: the test's own readers acknowledged both
    assert f'zero rates on {OUTPUT} not acknowledged within 0.5 s' in stderr, stderr
    reliability('a drive frozen (SIGSTOP) when the controller is stopped', 1,
                'the zero rates sent on every output, a warning naming the output whose reader '
                'did not acknowledge them within 0.5 s; exit status 0', 'nothing')


def test_a_fault_in_a_callback_ends_with_zero_and_a_reason(loop, reliability):
    process = start_controller(FAULTY)
    try:
        commands, arrays, feed = drive_until_moving(loop, process)
        assert loop.spin_until(lambda: (feed(), process.poll() is not None)[1], 20.0)
        loop.spin_for(0.3)
    finally:
        status, stderr = stop_process_group(process)
    velocities, data = last_outputs(commands, arrays)
    assert velocities == [0.0] * 4 and data == [0.0] * 4
    assert status == 1
    assert 'ZeroDivisionError: a fault in the joint-state callback' in stderr
    assert 'Traceback' not in stderr
    reliability("an exception in the controller's joint-state callback mid-motion", 1,
                'zero rates on both outputs, the reason in one log line, exit status 1',
                'nothing')


def test_a_teardown_that_hangs_in_the_middleware_still_ends_the_process(reliability):
    # five times the teardown watchdog (1 s here), and before ros2 launch's SIGKILL 10 s after
    # its SIGINT
    bound = 5.0
    process = subprocess.Popen([sys.executable, '-c', STUCK], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        ready, _, _ = select.select([process.stdout], [], [], 20.0)
        assert ready and process.stdout.readline() == 'up\n', 'the node never came up'
        process.send_signal(signal.SIGTERM)
        start = time.monotonic()
        try:
            process.wait(timeout=bound + 10.0)
        except subprocess.TimeoutExpired:
            pass
        took = time.monotonic() - start
    finally:
        status, stderr = stop_process_group(process)
    # before: the process waited out the whole 60 s sleep
    assert took < bound, f'still running {took:.1f} s after SIGTERM'
    assert status == 1
    # faulthandler's dump names the call that hung
    assert 'Timeout (' in stderr and 'destroy_node' in stderr
    reliability('a node process whose teardown hangs in the middleware after the stop', 1,
                f'ended {took:.1f} s after SIGTERM, exit status 1, the stack of every thread on '
                'the log', 'nothing: the stop ran before the teardown')


START_ERRORS = {
    'params file missing': (['--params-file', '/nonexistent/wrist.yaml'],
                            'Error opening YAML file'),
    'params file not YAML': (['--params-file', '{bad}'], "Couldn't parse params file"),
    'output on an input topic': (['-p', 'output_topic:=joint_states'],
                                 "output_topic 'joint_states' is the controller's own"),
    'output on its own output': (['-p', 'output_topic:=/joint_rate_cmd'],
                                 "is the controller's own /joint_rate_cmd"),
    'a value of the wrong type': (['-p', 'use_sim_time:=notabool'],
                                  "'use_sim_time' to 'notabool' of type 'STRING'"),
}


@pytest.mark.parametrize('case', sorted(START_ERRORS))
def test_a_start_up_error_exits_2_with_its_reason_and_no_traceback(tmp_path, reliability,
                                                                   case):
    arguments, reason = START_ERRORS[case]
    bad = tmp_path / 'bad.yaml'
    bad.write_text('controller:\n  ros__parameters: [\n')
    arguments = [str(bad) if argument == '{bad}' else argument for argument in arguments]
    result = subprocess.run(
        [sys.executable, '-m', 'wrist_singularity.nodes.controller_node', '--ros-args',
         *arguments], cwd=ROOT, capture_output=True, text=True, timeout=60)
    # before: a traceback and status 1 for all but the last ('invalid allocator' for the topics)
    assert result.returncode == 2, result.stderr
    assert reason in result.stderr
    assert 'Traceback' not in result.stderr and 'invalid allocator' not in result.stderr
    reliability(f'controller started with {case}', 1,
                'exit status 2, the reason in one line, no traceback', 'nothing')
