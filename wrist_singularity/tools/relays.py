"""
A wrist of relays: the messages of the loop's step, with none of the package's work.

The floor the fleet benchmark measures the package against (``fleet --layouts
relays``): the same three nodes under a namespace, the same topics, types, queue
depths and message sizes, raw subscriptions and raw publishes, and callbacks that
only answer.  What a wrist of these costs is what rclpy, the EventsExecutor and
Fast DDS cost for one step's messages; what the package's wrist costs beyond it
is its own Python.

* the plant's timer publishes a joint state, stamped with the step's count, and a
  tip pose, both written once at the start; a step whose state was not answered
  counts as a missed command, as in the package's plant; like it, the step first
  takes an answer waiting in its subscription;
* the controller answers each state with its own bytes on ``joint_rate_cmd`` (a
  rate command carrying the state's stamp) and takes ``hand_rates`` without
  reading them;
* the command node answers each tip pose with one fixed twist.

No diagnostics, no watchdog, no parameters: those run once a second or less.
"""

import collections
import struct

from geometry_msgs.msg import PoseStamped, Twist
from rclpy.node import Node
from sensor_msgs.msg import JointState

from wrist_singularity.core import paper
from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.wrist import PAPER_WRIST
from wrist_singularity.nodes import wire
from wrist_singularity.nodes.conversions import HandRatesWriter, StateWriter

PUBLISHED_DEPTH = 10
"""Queue depth of the publishers, as the package's nodes give theirs."""

STAMP = struct.Struct('<iI')
"""A header's stamp (sec, nanosec) right after the 4-byte CDR encapsulation."""

STAMP_OFFSET = 4
"""Where the stamp starts in a serialized message with a header."""

Messages = collections.namedtuple('Messages', 'state pose twist')
Messages.__doc__ = """A wrist of relays' serialized messages (bytes), from :func:`messages`."""


def messages(frame_id='forearm'):
    """
    Return a step's messages at the start of the path, written by the package's writers.

    Written once, so that the relays send the bytes the package's nodes send (rclpy's
    serializer would add 4 bytes of padding to the joint state) and write none.

    :param frame_id: the tip pose's frame, the plant's ``frame_id``
    :returns: :class:`Messages`: the plant's joint state (its four joints, their
        positions and rates), its tip pose in ``frame_id``, and the command node's
        twist; at time 0
    """
    plant, start = StateWriter(JointMap()), wire.Time(0, 0)
    rest = [0.0] * len(paper.START)
    return Messages(plant.joint_state(start, paper.START, rest),
                    plant.pose(start, frame_id, *PAPER_WRIST.pose(paper.START, 1.0)),
                    HandRatesWriter(stamped=False).write(start, '', (0.0, 0.0, 0.0)))


class RelayPlant(Node):
    """Publish a state and a tip pose every paper period; count the steps left unanswered."""

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        state, self._pose, _ = messages()
        self._state = bytearray(state)
        self._publish_state = wire.publish_bytes(
            self.create_publisher(JointState, 'joint_states', PUBLISHED_DEPTH))
        self._publish_pose = wire.publish_bytes(
            self.create_publisher(PoseStamped, 'tip_pose', PUBLISHED_DEPTH))
        self._commands = self.create_subscription(JointState, 'joint_rate_cmd',
                                                  self._on_command, wire.NEWEST_ONLY, raw=True)
        self.steps = 0
        self.missed_commands = 0
        self._answered = None
        self._timer = self.create_timer(paper.PERIOD, self._step)

    def _step(self):
        if self._answered is False:
            wire.take_waiting(self._commands)
            if self._answered is False:
                self.missed_commands += 1
        self.steps += 1
        STAMP.pack_into(self._state, STAMP_OFFSET, self.steps, 0)
        self._answered = False
        self._publish_state(bytes(self._state))
        self._publish_pose(self._pose)

    def _on_command(self, data):
        if STAMP.unpack_from(data, STAMP_OFFSET) == (self.steps, 0):
            self._answered = True


class RelayController(Node):
    """Answer each joint state with its own bytes on ``joint_rate_cmd``."""

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        self._publish_command = wire.publish_bytes(
            self.create_publisher(JointState, 'joint_rate_cmd', PUBLISHED_DEPTH))
        self.create_subscription(JointState, 'joint_states', self._on_state, wire.NEWEST_ONLY,
                                 raw=True)
        self.create_subscription(Twist, 'hand_rates', self._on_hand_rates, wire.NEWEST_ONLY,
                                 raw=True)

    def _on_state(self, data):
        self._publish_command(data)

    def _on_hand_rates(self, data):
        pass


class RelayCommand(Node):
    """Answer each tip pose with one fixed twist on ``hand_rates``."""

    def __init__(self, **kwargs):
        super().__init__('command', **kwargs)
        self._twist = messages().twist
        self._publish_twist = wire.publish_bytes(
            self.create_publisher(Twist, 'hand_rates', PUBLISHED_DEPTH))
        self.create_subscription(PoseStamped, 'tip_pose', self._on_tip_pose, wire.NEWEST_ONLY,
                                 raw=True)

    def _on_tip_pose(self, data):
        self._publish_twist(self._twist)


RELAY_WRIST = (RelayPlant, RelayController, RelayCommand)
"""The three node classes of a wrist of relays, the plant first."""
