"""
A wrist of relays: the messages of the loop's step, with none of the package's work.

The floor the fleet benchmark measures the package against (``fleet --layouts
relays``): the same three nodes under a namespace, the same topics, types, queue
depths and messages, and callbacks that only answer.  What a wrist of these costs
is what rclpy, the executor and Fast DDS cost for one step's messages; what the
package's wrist costs beyond it is its own Python.

* the plant's timer publishes a joint state, stamped with the step's count, and a
  tip pose; a step whose last state was not answered counts as a missed command,
  as in the package's plant;
* the controller answers each state with a rate command carrying its stamp;
* the command node answers each tip pose with one fixed twist.

No diagnostics, no watchdog, no parameters: those run once a second or less.
"""

from geometry_msgs.msg import PoseStamped, Twist
from rclpy.node import Node
from sensor_msgs.msg import JointState

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.wrist import PAPER_WRIST
from wrist_singularity.nodes.conversions import pose_msg, time_msg
from wrist_singularity.nodes.publishers import NEWEST_ONLY

PUBLISHED_DEPTH = 10
"""Queue depth of the publishers, as the package's nodes give theirs."""


class RelayPlant(Node):
    """Publish a state and a tip pose every paper period; count the steps left unanswered."""

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        self._state = JointState(name=list(JOINT_NAMES), position=list(paper.START),
                                 velocity=[0.0] * len(JOINT_NAMES))
        self._pose = pose_msg(time_msg(0), 'forearm', *PAPER_WRIST.pose(paper.START, 1.0))
        self._state_publisher = self.create_publisher(JointState, 'joint_states',
                                                      PUBLISHED_DEPTH)
        self._pose_publisher = self.create_publisher(PoseStamped, 'tip_pose', PUBLISHED_DEPTH)
        self.create_subscription(JointState, 'joint_rate_cmd', self._on_command, NEWEST_ONLY)
        self.steps = 0
        self.missed_commands = 0
        self._answered = None
        self._timer = self.create_timer(paper.PERIOD, self._step)

    def _step(self):
        if self._answered is False:
            self.missed_commands += 1
        self.steps += 1
        self._state.header.stamp.sec = self.steps
        self._answered = False
        self._state_publisher.publish(self._state)
        self._pose_publisher.publish(self._pose)

    def _on_command(self, msg):
        if msg.header.stamp.sec == self.steps and msg.header.stamp.nanosec == 0:
            self._answered = True


class RelayController(Node):
    """Answer each joint state with a rate command on ``joint_rate_cmd`` carrying its stamp."""

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        self._command = JointState(name=list(JOINT_NAMES), velocity=[0.0] * len(JOINT_NAMES))
        self._publisher = self.create_publisher(JointState, 'joint_rate_cmd', PUBLISHED_DEPTH)
        self.create_subscription(JointState, 'joint_states', self._on_state, NEWEST_ONLY)
        self.create_subscription(Twist, 'hand_rates', self._on_hand_rates, NEWEST_ONLY)

    def _on_state(self, msg):
        self._command.header.stamp = msg.header.stamp
        self._publisher.publish(self._command)

    def _on_hand_rates(self, msg):
        pass


class RelayCommand(Node):
    """Answer each tip pose with one fixed twist on ``hand_rates``."""

    def __init__(self, **kwargs):
        super().__init__('command', **kwargs)
        self._twist = Twist()
        self._publisher = self.create_publisher(Twist, 'hand_rates', PUBLISHED_DEPTH)
        self.create_subscription(PoseStamped, 'tip_pose', self._on_tip_pose, NEWEST_ONLY)

    def _on_tip_pose(self, msg):
        self._publisher.publish(self._twist)


RELAY_WRIST = (RelayPlant, RelayController, RelayCommand)
"""The three node classes of a wrist of relays, the plant first."""
