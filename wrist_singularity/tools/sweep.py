"""
The Theta sweep: the redundant policy on the paper's path for many Theta.

Theta (``redundancy_rate``, eq. 7) is not printed in the paper.  For each
value this runs the ROS-free simulation of the loop (the same core classes
as the nodes; tests show it agrees with the ROS run) and reports max
``|theta|``, the peak commanded joint rate, the delay and whether time
scaling had to engage.  Theta in deg/s in the table, rad/s in the CSV's
``redundancy_rate`` column.
"""

import argparse
import math
from pathlib import Path
import sys

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.policies import PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.tools import arguments
from wrist_singularity.tools.report import write_csv

DEFAULT_THETAS_DEG = tuple(float(x) for x in np.arange(0.0, 60.01, 2.5))
"""Theta values tried by default (deg/s)."""


def sweep(thetas_deg=DEFAULT_THETAS_DEG, max_joint_rate=paper.MAX_JOINT_RATE):
    """
    Return one row per Theta value.

    :param thetas_deg: Theta values (deg/s)
    :param max_joint_rate: actuator limit (rad/s)
    :returns: list of dicts
    """
    rows = []
    for theta_deg in thetas_deg:
        settings = PolicySettings(max_joint_rate=max_joint_rate,
                                  redundancy_rate=math.radians(theta_deg))
        trajectory = simulate('redundant', settings=settings)
        summary = summarize(trajectory, paper.WAYPOINTS, paper.HAND_RATE, paper.PROBE_LENGTH,
                            max_joint_rate)
        rows.append({
            'redundancy_rate_deg': theta_deg,
            'redundancy_rate': math.radians(theta_deg),
            'max_abs_theta_deg': summary.max_abs_theta_deg,
            'peak_joint_rate_deg': summary.peak_joint_rate_deg,
            'min_scale': float(np.min(trajectory.scale)),
            'delay': summary.delay,
        })
    return rows


def safe_range(rows, max_joint_rate=paper.MAX_JOINT_RATE, margin_deg=60.0):
    """
    Return the Theta values that keep ``|theta|`` under a margin with no slow-down.

    :param rows: rows from :func:`sweep`
    :param max_joint_rate: actuator limit (rad/s)
    :param margin_deg: largest acceptable ``|theta|`` (deg)
    :returns: list of Theta values (deg/s)
    """
    return [row['redundancy_rate_deg'] for row in rows
            if row['max_abs_theta_deg'] <= margin_deg and row['min_scale'] == 1.0
            and row['peak_joint_rate_deg'] <= math.degrees(max_joint_rate)]


def markdown(rows):
    """
    Return the sweep as a Markdown table.

    :param rows: rows from :func:`sweep`
    :returns: text
    """
    lines = ['| Theta (deg/s) | max \\|theta\\| (deg) | peak joint rate (deg/s) | '
             'min scale | delay (s) |', '|---|---|---|---|---|']
    for row in rows:
        delay = 'n/a' if row['delay'] is None else f"{row['delay'] + 0.0:+.2f}"
        lines.append(f"| {row['redundancy_rate_deg']:.1f} | {row['max_abs_theta_deg']:.1f} | "
                     f"{row['peak_joint_rate_deg']:.1f} | {row['min_scale']:.3g} | {delay} |")
    return '\n'.join(lines) + '\n'


def write_sweep(output, thetas_deg=DEFAULT_THETAS_DEG):
    """
    Run the sweep and write its table, CSV and figure.

    :param output: folder to write into
    :param thetas_deg: Theta values (deg/s)
    :returns: ``(rows, Markdown text)``
    """
    from wrist_singularity.tools import figures

    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    rows = sweep(thetas_deg)
    text = markdown(rows) + '\nn/a: not at the last waypoint within 12 s of simulated time.\n'
    safe = safe_range(rows)
    if safe:
        text += (f'\nmax |theta| <= 60 deg with no slow-down for Theta in '
                 f'[{min(safe):.1f}, {max(safe):.1f}] deg/s\n')
    (output / 'theta_sweep.md').write_text(text)
    write_csv(rows, output / 'theta_sweep.csv')
    figures.sweep_figure(rows, paper.MAX_JOINT_RATE, output / 'theta_sweep.png')
    return rows, text


def main(args=None):
    """
    Run the Theta sweep and write its outputs.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for theta_sweep.{md,csv,png} (default: ./output)')
    parser.add_argument('--thetas-deg', type=arguments.non_negative, nargs='+',
                        default=DEFAULT_THETAS_DEG,
                        help='Theta values in deg/s (default: 0 to 60 by 2.5)')
    options = parser.parse_args(args)
    arguments.output_folder(parser, options.output)
    _, text = write_sweep(options.output, options.thetas_deg)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
