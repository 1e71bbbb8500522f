"""
The comparison run: every policy on the paper's path, one after the other.

The three nodes run in this process under one executor.  Between runs the
policy is switched through the controller's ``policy`` parameter, the wrist
is reset through ``plant/reset`` and the path restarted through
``command/start``, the same calls ``ros2 param set`` and ``ros2 service call``
make.  Each run's numbers come from the messages recorded on the loop's
topics.  Output: the table, printed and written as Markdown and CSV.
Units: the table shows degrees and seconds for people; topics stay SI.
"""

import argparse
import csv
from pathlib import Path
import sys
import time

import rclpy
from rclpy.context import Context

from wrist_singularity.analysis import summarize
from wrist_singularity.in_process import InProcessLoop
from wrist_singularity.policies import POLICIES
from wrist_singularity.recorder import trajectory_from_recording

COLUMNS = (
    ('policy', 'policy', '{}'),
    ('arrival_time', 'time to last waypoint (s)', '{:.2f}'),
    ('delay', 'delay vs 6 s (s)', '{:+.2f}'),
    ('peak_joint_rate_deg', 'peak joint rate (deg/s)', '{:.3g}'),
    ('peak_joint', 'joint', '{}'),
    ('max_abs_theta_deg', 'max \\|theta\\| (deg)', '{:.1f}'),
    ('min_cos_theta', 'min cos(theta)', '{:.3g}'),
    ('final_tip_error', 'final tip error', '{:.2g}'),
    ('max_path_error', 'max path error', '{:.2g}'),
    ('limit_exceeded', 'limit exceeded', '{}'),
)
"""Summary field, column title, format."""


def format_cell(value, template):
    """
    Return one table cell.

    :param value: the value, or None
    :param template: format string
    :returns: text
    """
    if value is None:
        return 'n/a'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if isinstance(value, float):
        value = round(value, 9) + 0.0
    return template.format(value)


def markdown_table(summaries):
    """
    Return the summaries as a Markdown table.

    :param summaries: list of :class:`~wrist_singularity.analysis.Summary`
    :returns: text
    """
    lines = ['| ' + ' | '.join(title for _, title, _ in COLUMNS) + ' |',
             '|' + '---|' * len(COLUMNS)]
    for summary in summaries:
        row = summary.as_dict()
        lines.append('| ' + ' | '.join(format_cell(row[name], template)
                                       for name, _, template in COLUMNS) + ' |')
    return '\n'.join(lines) + '\n'


def write_csv(summaries, path):
    """
    Write the summaries as CSV, full precision, SI field names.

    :param summaries: list of Summary
    :param path: file to write
    """
    with open(path, 'w', newline='') as stream:
        writer = csv.DictWriter(stream, fieldnames=[name for name, _, _ in COLUMNS])
        writer.writeheader()
        for summary in summaries:
            writer.writerow({name: summary.as_dict()[name] for name, _, _ in COLUMNS})


def run_policy(loop, policy, timeout, progress):
    """
    Run the path once under a policy and return its summary and messages.

    :param loop: an :class:`InProcessLoop` with ``autostart`` off
    :param policy: policy name
    :param timeout: wall seconds for the path
    :param progress: callable taking a line of text
    :returns: ``(summary, recorded messages)``
    """
    result = loop.set_controller_parameters(policy=policy)[0]
    if not result.successful:
        raise ValueError(f'policy {policy}: {result.reason}')
    loop.reset_plant()
    first_stamp = loop.plant.get_clock().now().nanoseconds
    loop.spin_until(lambda: loop.recorder.messages and
                    loop.recorder.messages[-1].time_ns > first_stamp + 1e8, 2.0)
    loop.recorder.clear()
    loop.start_path()
    started = loop.plant.get_clock().now().nanoseconds
    next_report = [1.0]

    def report():
        elapsed = (loop.plant.get_clock().now().nanoseconds - started) * 1e-9
        if elapsed >= next_report[0]:
            progress(f'  {policy}: t = {elapsed:4.1f} s, target waypoint '
                     f'{loop.command.follower.target}')
            next_report[0] += 1.0
        return not loop.command.running

    if not loop.spin_until(report, timeout):
        progress(f'  {policy}: path not complete after {timeout} s')
    loop.spin_until(lambda: False, 0.2)
    messages = list(loop.recorder.messages)
    trajectory = trajectory_from_recording(policy, messages)
    summary = summarize(
        trajectory,
        [loop.command.get_parameter('waypoints').value[i:i + 3] for i in
         range(0, len(loop.command.get_parameter('waypoints').value), 3)],
        loop.command.get_parameter('hand_rate').value,
        loop.plant.get_parameter('probe_length').value,
        loop.controller.get_parameter('max_joint_rate').value)
    return summary, messages


def main(args=None):
    """
    Run the comparison and write the table.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--policies', nargs='+', default=list(POLICIES),
                        choices=list(POLICIES), help='policies to run, in order')
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for the table (default: ./output)')
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='wall seconds allowed per run (default: 30)')
    options = parser.parse_args(args)
    options.output.mkdir(parents=True, exist_ok=True)

    context = Context()
    rclpy.init(context=context, args=[])
    loop = InProcessLoop(context, autostart=False)
    summaries = []
    try:
        for policy in options.policies:
            print(f'running policy {policy} ...', flush=True)
            begin = time.monotonic()
            summary, _ = run_policy(loop, policy, options.timeout,
                                    lambda line: print(line, flush=True))
            summaries.append(summary)
            print(f'  {policy}: done in {time.monotonic() - begin:.1f} s wall', flush=True)
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)
    table = markdown_table(summaries)
    (options.output / 'comparison.md').write_text(table)
    write_csv(summaries, options.output / 'comparison.csv')
    print()
    print(table)
    print(f'written: {options.output / "comparison.md"}, {options.output / "comparison.csv"}')
    return 0 if all(s.arrival_time is not None or s.policy == 'raw' for s in summaries) else 1


if __name__ == '__main__':
    sys.exit(main())
