"""
The comparison table and figures, rebuilt from rosbag2 bags alone.

Give it the bags of one or more runs, recorded by the comparison run or by
``ros2 bag record`` on a real system (topics ``hand_rates``,
``joint_rate_cmd``, ``joint_states``, ``tip_pose``, ``/diagnostics``).
What the topics do not carry is taken as follows: the policy and the joint
rate limit from ``/diagnostics`` (else the bag's folder name and 60 deg/s),
the probe length from the tip's distance to the wrist centre, the path and
hand rate from the options (default: the paper's).  Units as in
:mod:`wrist_singularity.core.analysis`.
"""

import argparse
import csv
from dataclasses import dataclass
import math
from pathlib import Path
import sys

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.path import waypoints_from_flat
from wrist_singularity.core.simulation import desired_output
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist
from wrist_singularity.tools import arguments
from wrist_singularity.tools.bags import read_bag
from wrist_singularity.tools.recorder import trajectory_from_recording

COLUMNS = (
    ('policy', 'policy', '{}'),
    ('arrival_time', 'time to last waypoint (s)', '{:.2f}'),
    ('delay', 'delay vs nominal (s)', '{:+.2f}'),
    ('peak_joint_rate_deg', 'peak joint rate (deg/s)', '{:.3g}'),
    ('peak_joint', 'joint', '{}'),
    ('max_abs_theta_deg', 'max \\|theta\\| (deg)', '{:.1f}'),
    ('min_cos_theta', 'min cos(theta)', '{:.3g}'),
    ('final_tip_error', 'final tip error', '{:.2g}'),
    ('max_path_error', 'max path error', '{:.2g}'),
    ('limit_exceeded', 'limit exceeded', '{}'),
)
"""Summary field, column title, format."""


@dataclass
class Run:
    """
    One run read from a bag.

    :param trajectory: its Trajectory
    :param summary: its Summary
    :param max_joint_rate: the limit it was judged against (rad/s)
    :param probe_length: the probe length seen in the tip poses
    :param wrist: the wrist's geometry: the controller's axes, the tool axis the tips show
    """

    trajectory: object
    summary: object
    max_joint_rate: float
    probe_length: float
    wrist: Wrist = PAPER_WRIST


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
    text = template.format(value)
    if isinstance(value, float) and float(text) == 0.0:
        text = template.format(0.0)
    return text


def markdown_table(summaries, wrist=PAPER_WRIST):
    """
    Return summaries as a Markdown table.

    :param summaries: list of :class:`~wrist_singularity.core.analysis.Summary`
    :param wrist: the wrist's geometry, for the margin's name
    :returns: text
    """
    titles = [title.replace('cos(theta)', f'\\|{wrist.margin_name}\\|') if not wrist.paper
              else title for _, title, _ in COLUMNS]
    lines = ['| ' + ' | '.join(titles) + ' |',
             '|' + '---|' * len(COLUMNS)]
    for summary in summaries:
        row = summary.as_dict()
        lines.append('| ' + ' | '.join(format_cell(row[name], template)
                                       for name, _, template in COLUMNS) + ' |')
    return '\n'.join(lines) + '\n'


def write_csv(rows, path):
    """
    Write dict rows as CSV, full precision.

    :param rows: list of dicts with the same keys
    :param path: file to write
    """
    with open(path, 'w', newline='') as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def _diagnostic(messages, key):
    values = [pair.value for record in messages if record.topic == '/diagnostics'
              for status in record.message().status for pair in status.values
              if pair.key == key and pair.value]
    return values[-1] if values else None


def load_run(bag, waypoints=paper.WAYPOINTS, hand_rate=paper.HAND_RATE):
    """
    Read one bag and summarise its run.

    :param bag: the bag folder
    :param waypoints: the path's waypoints in {F}
    :param hand_rate: the commanded hand rate (rad/s)
    :returns: a :class:`Run`
    :raises ValueError: when the bag holds no joint states with tip poses
    """
    messages = read_bag(bag)
    policy = _diagnostic(messages, 'policy') or Path(bag).name
    limit = _diagnostic(messages, 'max_joint_rate')
    max_joint_rate = float(limit) if limit else paper.MAX_JOINT_RATE
    axes = _diagnostic(messages, 'wrist_axes') or PAPER_WRIST.axes
    trajectory = trajectory_from_recording(policy, messages, Wrist(axes), from_path_start=True)
    if len(trajectory.time) == 0:
        raise ValueError(f'{bag}: no joint_states with matching tip_pose')
    probe_length = float(np.median(np.linalg.norm(trajectory.tip, axis=1)))
    # the tool axis is the hand axis the first tip lies along
    in_hand = Wrist(axes).rotation(trajectory.joints[0]).T @ trajectory.tip[0]
    tool = 'xyz'[int(np.argmax(np.abs(in_hand)))]
    wrist = Wrist(axes, tool)
    summary = summarize(trajectory, waypoints, hand_rate, probe_length, max_joint_rate,
                        wrist=wrist)
    return Run(trajectory, summary, max_joint_rate, probe_length, wrist)


def build_report(bags, output, waypoints=paper.WAYPOINTS, hand_rate=paper.HAND_RATE):
    """
    Write the table (Markdown, CSV) and the figures for a set of bags.

    :param bags: bag folders, one run each, in table order
    :param output: folder to write into
    :param waypoints: the path's waypoints in {F}
    :param hand_rate: the commanded hand rate (rad/s)
    :returns: ``(runs, Markdown table text)``
    """
    from wrist_singularity.tools import figures

    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    runs = [load_run(bag, waypoints, hand_rate) for bag in bags]
    wrist = runs[0].wrist
    table = markdown_table([run.summary for run in runs], wrist)
    (output / 'comparison.md').write_text(table)
    write_csv([run.summary.as_dict() for run in runs], output / 'comparison.csv')
    probe_length = runs[0].probe_length
    desired = desired_output(PathFollower(waypoints, hand_rate), probe_length,
                             start=runs[0].trajectory.joints[0], wrist=wrist)
    figures.desired_output_figure(desired, waypoints, probe_length,
                                  output / 'fig06_desired_output.png')
    for run in runs:
        figures.run_figure(run.trajectory, run.max_joint_rate,
                           output / f'rates_{run.summary.policy}.png')
    figures.tip_figure([run.trajectory for run in runs], waypoints, probe_length,
                       output / 'tip_paths.png')
    return runs, table


def parse_waypoints(values):
    """
    Return waypoints from a flat list of numbers.

    :param values: x0 y0 z0 x1 ...
    :returns: list of 3-tuples
    :raises argparse.ArgumentTypeError: for a count that is not a multiple of 3
    """
    try:
        return waypoints_from_flat(values)
    except ValueError:
        raise argparse.ArgumentTypeError('--waypoints needs 3 numbers per waypoint') from None


def main(args=None):
    """
    Rebuild the table and figures from bags.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('bags', nargs='+', type=Path, help='rosbag2 bag folders')
    parser.add_argument('--output', type=Path, default=Path('report'),
                        help='folder for the table and figures (default: ./report)')
    parser.add_argument('--waypoints', type=arguments.finite, nargs='+',
                        help='path in {F}: x0 y0 z0 x1 ... (default: the paper path)')
    parser.add_argument('--hand-rate-deg', type=arguments.positive,
                        default=math.degrees(paper.HAND_RATE),
                        help='commanded hand rate in deg/s (default: 30)')
    options = parser.parse_args(args)
    arguments.output_folder(parser, options.output)
    from rosbags.rosbag2 import ReaderError
    try:
        waypoints = (parse_waypoints(options.waypoints) if options.waypoints
                     else paper.WAYPOINTS)
        _, table = build_report(options.bags, options.output, waypoints,
                                math.radians(options.hand_rate_deg))
    except (argparse.ArgumentTypeError, ValueError, OSError, ReaderError) as error:
        print(f'report: {error}', file=sys.stderr)
        return 2
    print(table)
    print(f'written to {options.output}/')
    return 0


if __name__ == '__main__':
    sys.exit(main())
