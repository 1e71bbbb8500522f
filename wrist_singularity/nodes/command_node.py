"""
The command node: hand rates that carry the probe tip along the waypoints.

Topics (relative):

* subscribes ``tip_pose`` (geometry_msgs/PoseStamped): the measured tip and
  hand orientation in the forearm frame;
* publishes ``hand_rates`` (geometry_msgs/Twist): ``angular`` = ``(p, q, r)``
  in the hand frame (rad/s), ``linear`` zero; with ``hand_rates_type``
  ``twist_stamped``, a TwistStamped in ``hand_frame`` stamped with the tip
  pose it was computed from.

One command is computed per tip pose received, at most ``publish_rate``
times per second by the poses' stamps, by
:class:`wrist_singularity.core.path.PathFollower` from the measured pose, so a
slowed hand arrives late instead of leaving the path.  The path starts by
itself (``autostart``) once a tip pose has arrived and a controller listens
on ``hand_rates``, continuing from the nearest point of the path when the tip
is on it (so a restarted command node carries on); it ends with a zero Twist
at the last waypoint.  Service ``~/start`` (std_srvs/Trigger) runs the whole
path again, from the first waypoint, from where the tip is.

Once a second it publishes on ``/diagnostics`` what the path costs: the
largest angle of the tip from the path in that second (the path error, rad;
WARN above ``max_path_error``), the time since the start against the
nominal time (path length over ``hand_rate``), and the waypoint it heads for;
``run_path_error`` keeps the largest path error since the start.
``waypoints`` is a flat list ``x0, y0, z0, x1, ...`` in {F}; a change takes
effect at the next start, a change of ``hand_rate`` at once.
"""

import math
import sys

from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from std_srvs.srv import Trigger

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core import paper
from wrist_singularity.core.arm_motion import motion_from, MOTIONS
from wrist_singularity.core.geometry import normalize
from wrist_singularity.core.monitor import LEVEL_OK, PathMonitor, Report
from wrist_singularity.core.pacing import Pacer
from wrist_singularity.core.path import DEFAULT_TOLERANCE, PathFollower, waypoints_from_flat
from wrist_singularity.core.timing import RateWatch, step_length
from wrist_singularity.nodes.conversions import (HAND_RATES_MESSAGES, hand_rates_to_msg,
                                                 MessageError, pose_from_msg, seconds, stamp_ns,
                                                 stamped_hand_rates_to_msg, twist_to_msg)
from wrist_singularity.nodes.diagnostics import Diagnostics
from wrist_singularity.nodes.entry import run, Throttled
from wrist_singularity.nodes.parameters import (declare, destroyed_on_failure, finite_array,
                                                fix_after_start, hand_rates_specs, MAX_LOOP_RATE,
                                                MIN_LOOP_RATE, non_empty, one_of, positive,
                                                Spec, type_clash_refused)
from wrist_singularity.nodes.publishers import NEWEST_ONLY, warn_unacknowledged

LONGEST_STEP = 1.0
"""Longest step (s) the follower predicts over, however far apart the tip poses come."""


def a_direction(value):
    """
    Check a 3-vector that gives a direction: 3 finite numbers, not all 0.

    :param value: the parameter's value
    :returns: the reason, or None
    """
    return finite_array(length=3)(value) or (
        None if any(value) else 'needs a length above 0, to give a direction')


def directions(value):
    """
    Check waypoints as directions: 3 finite numbers each, each with a direction.

    :param value: the flat waypoints parameter
    :returns: the reason, or None
    """
    reason = finite_array(multiple_of=3, minimum=3)(value)
    if reason:
        return reason
    for index, point in enumerate(waypoints_from_flat(value)):
        try:
            normalize(point)
        except ValueError:
            return f'has waypoint {index} {list(point)}, which has no direction'
    return None


PARAMETERS = (
    Spec('waypoints', [float(c) for point in paper.WAYPOINTS for c in point],
         'Tip path in the forearm frame, flat: x0, y0, z0, x1, y1, z1, ...',
         check=directions, constraints='3 finite numbers per waypoint, each with a direction'),
    Spec('hand_rate', paper.HAND_RATE, 'Angular speed of the hand along the path (rad/s).',
         check=positive, lower=0.0, upper=100.0, unit='rad/s'),
    Spec('publish_rate', 30.0, 'Highest rate of hand-rate commands (Hz); one per tip pose.',
         lower=MIN_LOOP_RATE, upper=MAX_LOOP_RATE, unit='Hz'),
    Spec('waypoint_tolerance', DEFAULT_TOLERANCE,
         'Angle from a waypoint, seen from the wrist centre, that counts as reached (rad).',
         check=positive, lower=0.0, upper=math.pi, unit='rad'),
    Spec('hand_accel', 0.0,
         'Angular acceleration of the hand when starting and stopping at waypoints '
         "(rad/s^2); 0: full speed at once. Keep it about 5 times below the controller's "
         'max_joint_accel.', lower=0.0, upper=1000.0, unit='rad/s^2'),
    Spec('corner_blend', 0.0,
         'Angle from an intermediate waypoint (rad) at which the tip turns for the next one, '
         'cutting the corner; 0: through every waypoint. Trades path error for time at a '
         'corner on the singularity.', lower=0.0, upper=math.pi, unit='rad'),
    Spec('autostart', True, 'Start the path once a tip pose and a controller are there.'),
    Spec('max_path_error', 0.05,
         'Angle of the tip from the path (rad) above which /diagnostics warns.',
         check=positive, lower=0.0, upper=math.pi, unit='rad'),
    *hand_rates_specs('sends'),
    Spec('arm_motion', '',
         "An arm's motion instead of the wrist's waypoints, in the base link's frame, from "
         "the tip's pose at the start: line (the tip along line_offset, the orientation held) "
         "or tool_rotation (the tool turns about its point); '': the waypoints. A change takes "
         'effect at the next start.', check=one_of(('',) + MOTIONS),
         constraints="one of: '', " + ', '.join(MOTIONS)),
    Spec('line_offset', [0.1, 0.0, 0.0], "Arm line: where it ends, from the tip's start (m).",
         check=a_direction, constraints='3 finite numbers, not all 0', unit='m'),
    Spec('line_speed', 0.1, 'Arm line: the tip speed (m/s).', check=positive, lower=0.0,
         upper=10.0, unit='m/s'),
    Spec('rotation_axis', [0.0, 0.0, 1.0], "Arm tool rotation: its axis, in the base link's "
         'frame.', check=a_direction, constraints='3 finite numbers, not all 0'),
    Spec('rotation_angle', 0.4, 'Arm tool rotation: how far the tool turns (rad).',
         check=positive, lower=0.0, upper=4.0 * math.pi, unit='rad'),
    Spec('rotation_rate', 0.2, 'Arm tool rotation: its angular speed (rad/s).', check=positive,
         lower=0.0, upper=100.0, unit='rad/s'),
    Spec('arm_frame', 'base_link', "frame_id of a TwistStamped sent for an arm's motion: "
         'the base link. Fixed at start.', check=non_empty, read_only=True),
)


class CommandNode(Node):
    """
    Publish hand rates that follow the tip path from the measured pose.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('command', **kwargs)
        with destroyed_on_failure(self):
            self._throttled = Throttled(self)
            self._values = declare(self, PARAMETERS)
            self._pacer = Pacer(self._values['publish_rate'])
            self.follower = self._new_follower()
            self._start_pending = self._values['autostart']
            self.running = False
            self._last_pose = None
            self._last_step_ns = None
            self.motion = None
            """The arm motion running or last run (``arm_motion``), or None."""
            self._arm_errors, self._arm_elapsed, self._arm_started_ns = [0.0, 0.0], 0.0, None
            self._pose_rate = RateWatch(self._values['publish_rate'])
            self.add_post_set_parameters_callback(self._apply_parameters)

            self.monitor = PathMonitor()
            message_type = HAND_RATES_MESSAGES[self._values['hand_rates_type']]
            self._stamped = message_type is TwistStamped
            self._message = message_type()
            with type_clash_refused(self, 'hand_rates_type', 'hand_rates', message_type):
                # counted when the middleware says it changed, not on every pose
                self._publisher = self.create_publisher(
                    message_type, 'hand_rates', 10,
                    event_callbacks=PublisherEventCallbacks(matched=self._count_listeners))
            self._count_listeners()
            self.create_subscription(PoseStamped, 'tip_pose', self._on_tip_pose, NEWEST_ONLY)
            self.create_service(Trigger, '~/start', self._on_start)
            self._diagnostics = Diagnostics(self, 'path', self.diagnostic_report,
                                            lambda: self.get_clock().now().nanoseconds)
            fix_after_start(self, ('use_sim_time',))
            motion = (f"an arm's {self._values['arm_motion']}" if self._values['arm_motion']
                      else f'{len(self.follower.directions)} waypoints at '
                           f"{math.degrees(self._values['hand_rate']):.3g} deg/s")
            self.get_logger().info(
                f"{motion}, {'starting by itself' if self._values['autostart'] else 'on ~/start'}")

    def _new_follower(self):
        return PathFollower(waypoints_from_flat(self._values['waypoints']),
                            self._values['hand_rate'], self._values['waypoint_tolerance'],
                            self._values['hand_accel'], self._values['corner_blend'])

    def _apply_parameters(self, parameters):
        for parameter in parameters:
            self._values[parameter.name] = parameter.value
            if parameter.name == 'publish_rate':
                self._pacer.set_rate(parameter.value)
                self._pose_rate = RateWatch(parameter.value)
            elif parameter.name == 'hand_rate':
                self.follower.hand_rate = parameter.value
            elif parameter.name == 'waypoint_tolerance':
                self.follower.tolerance = parameter.value
            elif parameter.name == 'hand_accel':
                self.follower.hand_accel = parameter.value
            elif parameter.name == 'corner_blend':
                self.follower.corner_blend = parameter.value

    def start(self, resume=False):
        """
        Run the path from its first waypoint, from wherever the tip is.

        :param resume: continue from the nearest point of the path instead
        :returns: ``(success, message)``
        """
        if self._last_pose is None:
            return False, 'no tip pose received yet on tip_pose'
        if self._publisher.get_subscription_count() == 0:
            return False, 'nothing listens on hand_rates: start the controller first'
        if self._values['arm_motion']:
            return self._start_arm_motion()
        self.follower = self._new_follower()
        if resume:
            self.follower.resume(self._last_pose[0])
        self.running = True
        self._start_pending = False
        self._last_step_ns = None
        self.monitor.start(self._last_pose[0], self.follower.directions[self.follower.target:],
                           self.follower.hand_rate)
        tip = ', '.join(f'{c:.3g}' for c in self._last_pose[0])
        message = (f'following {len(self.follower.directions)} waypoints from tip ({tip}), '
                   f'heading for waypoint {self.follower.target}')
        self.get_logger().info(message)
        return True, message

    def _start_arm_motion(self):
        tip, orientation = self._last_pose
        values = self._values
        try:
            self.motion = motion_from(values['arm_motion'], tip, ep.to_matrix(orientation),
                                      values['line_offset'], values['line_speed'],
                                      values['rotation_axis'], values['rotation_angle'],
                                      values['rotation_rate'])
        except ValueError as error:
            self._start_pending = False
            return False, f'arm motion refused: {error}'
        self.running = True
        self._start_pending = False
        self._arm_errors = [0.0, 0.0]
        self._arm_started_ns = None
        message = (f"{values['arm_motion']} from tip ({', '.join(f'{c:.3g}' for c in tip)}), "
                   f'{self.motion.duration:.3g} s at the commanded speed')
        self.get_logger().info(message)
        return True, message

    def stop_motion(self):
        """Stop the path, command the hand still, and warn if that is not acknowledged."""
        self.running = False
        self._start_pending = False
        self._send(self.get_clock().now().to_msg(),
                   (0.0,) * (6 if self._values['arm_motion'] else 3))
        warn_unacknowledged(self.get_logger(), 'zero hand rates', [self._publisher])

    def _count_listeners(self, status=None):
        self._listeners = self._publisher.get_subscription_count()

    def _send(self, stamp, hand_rates):
        if self._stamped:
            frame = self._values['arm_frame' if len(hand_rates) == 6 else 'hand_frame']
            stamped_hand_rates_to_msg(stamp, frame, hand_rates, self._message)
        elif len(hand_rates) == 6:
            twist_to_msg(hand_rates, self._message)
        else:
            hand_rates_to_msg(hand_rates, self._message)
        self._publisher.publish(self._message)

    def _on_start(self, request, response):
        response.success, response.message = self.start()
        return response

    def _refuse_pose(self, error):
        self._throttled.warning('bad pose', f'ignoring tip_pose: {error}')

    def _on_tip_pose(self, msg):
        try:
            self._last_pose = pose_from_msg(msg)
        except MessageError as error:
            self._refuse_pose(error)
            return
        if self._start_pending and self._listeners > 0:
            self.start(resume=True)
        if not self.running or not self._pacer.due(seconds(msg.header.stamp)):
            return
        if self._listeners == 0:
            self.running = False
            self.get_logger().warning('nothing listens on hand_rates any more: path stopped; '
                                      'call ~/start to run it again')
            return
        tip, orientation = self._last_pose
        if self.motion is not None and self._values['arm_motion']:
            self._step_arm_motion(msg, tip, orientation)
            return
        now_ns = stamp_ns(msg.header.stamp)
        dt = step_length(now_ns, self._last_step_ns, self._pacer.period, LONGEST_STEP)
        if self._last_step_ns is not None and now_ns > self._last_step_ns:
            warning = self._pose_rate.interval((now_ns - self._last_step_ns) * 1e-9)
            if warning:
                self._throttled.warning('pose rate', f'tip_pose: {warning}')
        self._last_step_ns = now_ns
        self.monitor.measure(tip, now_ns)
        command = self.follower.command(tip, ep.to_rows(orientation), dt)
        self._send(msg.header.stamp, command.hand_rates)
        if command.done:
            self.running = False
            self.get_logger().info(f'path complete at t = {seconds(msg.header.stamp):.3f} s')

    def _step_arm_motion(self, msg, tip, orientation):
        now_ns = stamp_ns(msg.header.stamp)
        if self._arm_started_ns is None:
            self._arm_started_ns = now_ns
        command = self.motion.command(tip, ep.to_matrix(orientation))
        self._arm_errors = [max(self._arm_errors[0], command.position_error),
                            max(self._arm_errors[1], command.orientation_error)]
        self._arm_elapsed = (now_ns - self._arm_started_ns) * 1e-9
        self._send(msg.header.stamp, (0.0,) * 6 if command.done else command.twist)
        if command.done:
            self.running = False
            self.get_logger().info(
                f'{self._values["arm_motion"]} complete after {self._arm_elapsed:.3f} s '
                f'({self.motion.duration:.3f} s commanded); worst tip error '
                f'{1e3 * self._arm_errors[0]:.3g} mm, tool '
                f'{math.degrees(self._arm_errors[1]):.3g} deg')

    @property
    def run_path_error(self):
        """
        Return the largest angle of the tip from the path since the start.

        :returns: rad
        """
        return self.monitor.run_path_error

    def diagnostic_report(self):
        """
        Return the path's report since the last one.

        :returns: a :class:`~wrist_singularity.core.monitor.Report`
        """
        if self.motion is not None and self._values['arm_motion']:
            state = (f"{self._values['arm_motion']} running" if self.running
                     else f"{self._values['arm_motion']} complete")
            return Report(LEVEL_OK, state, {
                'position_error': self._arm_errors[0], 'orientation_error': self._arm_errors[1],
                'elapsed': self._arm_elapsed, 'nominal_duration': self.motion.duration,
                'running': self.running})
        if self.running:
            state = f'heading for waypoint {self.follower.target}'
        else:
            state = 'path complete' if self.follower.done else 'idle'
        return self.monitor.report(state, self.follower.target, self.running,
                                   self._values['max_path_error'])

    def _publish_diagnostics(self):
        self._diagnostics.publish()


def main(args=None):
    """
    Run the command node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(CommandNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
