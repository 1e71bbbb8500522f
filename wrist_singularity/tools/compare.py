"""
The comparison run: every policy on the paper's path, one after the other.

The three nodes run in this process under one executor, by default in
simulated time (the plant owns ``/clock`` and steps in lock with the
controller, as fast as the machine allows; ``--real-time`` runs at the
wall clock's 30 Hz instead).  Between runs the
policy is switched through the controller's ``policy`` parameter, the wrist
is reset through ``plant/reset`` and the path restarted through
``command/start``, the same calls ``ros2 param set`` and ``ros2 service call``
make.  Every topic of each run is recorded into a rosbag2 bag
(``bags/<policy>``), and the table and figures are then built from those
bags by :mod:`wrist_singularity.tools.report`, so ``report`` on the same bags gives
the same output.  The Theta sweep (:mod:`wrist_singularity.tools.sweep`) follows.
Units: the table shows degrees and seconds for people; topics stay SI.
"""

import argparse
from pathlib import Path
import shutil
import sys
import time

import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter

from wrist_singularity.core.path import waypoints_from_flat
from wrist_singularity.core.policies import WRIST_POLICIES
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist, wrist_problem
from wrist_singularity.nodes.executors import EXECUTORS
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.tools import arguments
from wrist_singularity.tools.bags import write_bag
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.report import build_report
from wrist_singularity.tools.sweep import write_sweep


def run_policy(loop, policy, timeout, progress):
    """
    Run the path once under a policy and return the recorded messages.

    :param loop: an :class:`InProcessLoop` with ``autostart`` off
    :param policy: policy name
    :param timeout: wall seconds for the path
    :param progress: callable taking a line of text
    :returns: list of :class:`~wrist_singularity.tools.recorder.RecordedMessage`
    """
    result = loop.set_controller_parameters(policy=policy)[0]
    if not result.successful:
        raise ValueError(f'policy {policy}: {result.reason}')
    loop.reset_plant()
    reset_at = loop.plant.now_ns()
    loop.spin_until(lambda: loop.recorder.messages and
                    loop.recorder.messages[-1].time_ns > reset_at + 1e8, 2.0)
    loop.recorder.clear()
    loop.start_path()
    started = loop.plant.now_ns()
    next_report = [1.0]

    def finished():
        elapsed = (loop.plant.now_ns() - started) * 1e-9
        if elapsed >= next_report[0]:
            progress(f'  {policy}: t = {elapsed:4.1f} s, heading for waypoint '
                     f'{loop.command.follower.target}')
            next_report[0] += 1.0
        return not loop.command.running

    if not loop.spin_until(finished, timeout):
        progress(f'  {policy}: path not complete after {timeout} s')
    end = loop.plant.now_ns() + 1_100_000_000
    loop.spin_until(lambda: loop.plant.now_ns() > end, 5.0)
    return list(loop.recorder.messages)


def path_of(loop):
    """
    Return the command node's waypoints and hand rate.

    :param loop: the InProcessLoop
    :returns: ``(waypoints, hand_rate)``
    """
    return (waypoints_from_flat(loop.command.get_parameter('waypoints').value),
            loop.command.get_parameter('hand_rate').value)


def main(args=None):
    """
    Run the comparison and write the table.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status: 0 every run reached its last waypoint (raw aside), 1 one did
        not, 2 the arguments or the nodes' parameters were refused (with the reason)
    """
    argv = sys.argv[1:] if args is None else list(args)
    if any(argument.split('=')[0] in ('--urdf', '--robot') for argument in argv):
        # a whole arm: its own scenarios (wrist_singularity.tools.arm_compare)
        from wrist_singularity.tools import arm_compare
        return arm_compare.main(argv)
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                     epilog='With --urdf FILE or --robot NAME: the arm '
                                            'comparison (compare --robot ur5e --help)')
    parser.add_argument('--policies', nargs='+', default=list(WRIST_POLICIES),
                        choices=list(WRIST_POLICIES), help='policies to run, in order')
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for the table (default: ./output)')
    parser.add_argument('--timeout', type=arguments.positive, default=30.0,
                        help='wall seconds allowed per run (default: 30)')
    parser.add_argument('--no-sweep', dest='sweep', action='store_false',
                        help='skip the Theta sweep')
    parser.add_argument('--waypoints', type=arguments.finite, nargs='+',
                        help='another tip path in {F}: x0 y0 z0 x1 ... (default: the paper)')
    parser.add_argument('--max-joint-accel', type=float, default=0.0,
                        help="the controller's max_joint_accel in rad/s^2 (default: none)")
    parser.add_argument('--hand-accel', type=float, default=0.0,
                        help="the command node's hand_accel in rad/s^2 (default: none)")
    parser.add_argument('--joint-position-limits', type=float, nargs=8,
                        metavar=('PSI_LO', 'PSI_HI', 'THETA_LO', 'THETA_HI', 'PHI_LO', 'PHI_HI',
                                 'ALPHA_LO', 'ALPHA_HI'),
                        help='stops in rad, for the plant and the controller (default: none)')
    parser.add_argument('--corner-blend', type=float, default=0.0,
                        help="the command node's corner_blend in rad (default: none)")
    parser.add_argument('--wrist-axes', default=PAPER_WRIST.axes,
                        help='joint axes first to last, for the plant and the controller '
                             '(default: zyxz, the paper)')
    parser.add_argument('--tool-axis', default='x', help='the hand axis of the tool (default: x)')
    parser.add_argument('--initial-positions', type=float, nargs=4,
                        metavar=('Q1', 'Q2', 'Q3', 'Q4'),
                        help="the plant's start in rad (default: the paper's)")
    parser.add_argument('--real-time', action='store_true',
                        help='run on the wall clock instead of simulated time')
    parser.add_argument('--executor', choices=EXECUTORS, default='events',
                        help='rclpy executor (default: events, driven by spin_once)')
    options = parser.parse_args(argv)
    if options.waypoints and len(options.waypoints) % 3:
        parser.error('--waypoints needs 3 numbers per waypoint')
    problem = wrist_problem(options.wrist_axes, options.tool_axis)
    if problem:
        parser.error(problem)
    wrist = Wrist(options.wrist_axes, options.tool_axis)
    for policy in list(options.policies):
        reason = WRIST_POLICIES[policy].unsupported(wrist)
        if reason:
            print(f'skipping {policy}: {reason}', flush=True)
            options.policies.remove(policy)
    bag_folder = arguments.output_folder(parser, options.output) / 'bags'

    context = Context()
    rclpy.init(context=context, args=[])
    overrides = {'controller': [Parameter('max_joint_accel', value=options.max_joint_accel)],
                 'command': [Parameter('hand_accel', value=options.hand_accel),
                             Parameter('corner_blend', value=options.corner_blend)]}
    geometry = [Parameter('wrist_axes', value=options.wrist_axes)]
    overrides['controller'] += geometry
    overrides['plant'] = geometry + [Parameter('tool_axis', value=options.tool_axis)]
    if options.initial_positions:
        overrides['plant'].append(Parameter('initial_positions',
                                            value=list(options.initial_positions)))
    if options.joint_position_limits:
        stops = Parameter('joint_position_limits', value=options.joint_position_limits)
        overrides['controller'].append(stops)
        overrides['plant'].append(stops)
    if options.waypoints:
        overrides['command'].append(Parameter('waypoints',
                                              value=[float(x) for x in options.waypoints]))
    try:
        loop = InProcessLoop(context, overrides, autostart=False,
                             simulated_time=not options.real_time, executor=options.executor)
    except ParameterError as error:
        rclpy.try_shutdown(context=context)
        print(f'compare: {error}', file=sys.stderr)
        return 2
    bags = []
    covered = wall = 0.0
    try:
        for policy in options.policies:
            print(f'running policy {policy} ...', flush=True)
            begin = time.monotonic()
            messages = run_policy(loop, policy, options.timeout,
                                  lambda line: print(line, flush=True))
            wall += time.monotonic() - begin
            covered += (messages[-1].time_ns - messages[0].time_ns) * 1e-9
            bag = bag_folder / policy
            if bag.exists():
                shutil.rmtree(bag)
            bag.parent.mkdir(parents=True, exist_ok=True)
            counts = write_bag(bag, messages)
            bags.append(bag)
            print(f'  {policy}: done in {time.monotonic() - begin:.1f} s wall, bag {bag} '
                  f'({sum(counts.values())} messages)', flush=True)
        waypoints, hand_rate = path_of(loop)
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)
    runs, table = build_report(bags, options.output, waypoints, hand_rate)
    print()
    print(table)
    if options.sweep:
        print('Theta sweep (ROS-free simulation of the same core) ...', flush=True)
        _, sweep_text = write_sweep(options.output)
        print(sweep_text)
    print(f'{covered:.1f} s of {"simulated" if not options.real_time else "wall"} time in '
          f'{wall:.1f} s wall (real-time factor {covered / wall:.1f})')
    print(f'written to {options.output}/: comparison.md, comparison.csv, figures, bags/')
    complete = all(run.summary.arrival_time is not None for run in runs
                   if run.summary.policy != 'raw')
    return 0 if complete else 1


if __name__ == '__main__':
    sys.exit(main())
