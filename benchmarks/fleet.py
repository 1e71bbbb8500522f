r"""
The fleet benchmark: N namespaced wrists at 30 Hz on the wall clock, in two layouts and a floor.

Each wrist is the three nodes (plant, controller, command) under its own
namespace ``/w<i>``, running the paper's path and then holding still, the
loop closing at 30 Hz either way:

* ``processes``: one ``wrist_loop`` process per wrist, as ``ros2 run
  wrist_singularity wrist_loop --ros-args -r __ns:=/w<i>`` starts them;
* ``one``: all N wrists in this process, under one executor;
* ``relays``: the floor of ``one``: N wrists of relays in this process
  (:mod:`benchmarks.relays`), the same messages with none of the package's work.

Per run it reports the plant steps and their share of those due at 30 Hz,
missed commands (plant steps whose command was not computed from the state
just before), CPU (cores), resident memory, and the CPU the host took from
this virtual machine meanwhile (steal time).

Usage::

    python -m benchmarks.fleet --wrists 10 20 40 --seconds 30 --output docs/results/fleet.md
"""

import argparse
from pathlib import Path
import sys

from benchmarks.common import machine_line
from benchmarks.machine_speed import work_time_us
from benchmarks.measure import fleet_one_process, fleet_processes
from benchmarks.relays import RELAY_WRIST

LAYOUTS = ('processes', 'one', 'relays')
"""The layouts, in the order they run: the package's before its floor."""


def row(layout, wrists, figures):
    """
    Return one Markdown row of the table.

    :param layout: ``one``, ``processes`` or ``relays``
    :param wrists: how many wrists
    :param figures: a dict from :func:`~benchmarks.measure.fleet_one_process` or
        :func:`~benchmarks.measure.fleet_processes`; ``memory`` None leaves the
        memory cells empty
    :returns: text
    """
    extra, memory = figures['per_extra_wrist'], figures['memory']
    memory_cells = ' | ' if memory is None else f'{memory:.0f} | {memory / wrists:.1f}'
    due = figures['due']
    on_time = f"{100.0 * figures['steps'] / due:.1f}" if due else ''
    reporting = figures.get('reporting', wrists)
    return (f"| {layout} | {wrists} | {figures['steps']:,} | {on_time} | {figures['missed']} | "
            f"{figures['cpu']:.2f} | {figures['cpu'] / wrists:.3f} | {memory_cells} | "
            f"{'' if extra is None else f'{extra:.1f}'} | {figures['stolen']:.2f} |"
            + ('' if reporting == wrists else f' ({reporting} of {wrists} reported)'))


HEADER = ('| layout | wrists | plant steps | of 30 Hz (%) | missed commands | CPU (cores) '
          '| CPU per wrist | resident memory (MiB) | per wrist (MiB) | per extra wrist (MiB) '
          '| taken by the host (cores) |',
          '|---|---|---|---|---|---|---|---|---|---|---|')


def main(args=None):
    """
    Run the fleet benchmark and print (and optionally write) the table.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--wrists', type=int, nargs='+', default=[10, 20, 40])
    parser.add_argument('--seconds', type=float, default=30.0)
    parser.add_argument('--layouts', nargs='+', choices=LAYOUTS, default=list(LAYOUTS))
    parser.add_argument('--output', type=Path, help='also write the table to this file')
    options = parser.parse_args(args)
    if min(options.wrists) < 1 or options.seconds < 2.0:
        parser.error('--wrists must be at least 1 and --seconds at least 2')
    lines = [machine_line(work_time_us()), '', *HEADER]
    print('\n'.join(lines), flush=True)
    for layout in sorted(set(options.layouts), key=LAYOUTS.index):
        for wrists in options.wrists:
            if layout == 'processes':
                figures = fleet_processes(wrists, options.seconds)
            elif layout == 'one':
                figures = fleet_one_process(wrists, options.seconds)
            else:
                figures = fleet_one_process(wrists, options.seconds, wrist=RELAY_WRIST)
                # the process holds the pages the package's wrists left behind
                figures.update(memory=None, per_extra_wrist=None)
            lines.append(row(layout, wrists, figures))
            print(lines[-1], flush=True)
    if options.output:
        options.output.write_text('\n'.join(lines) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
