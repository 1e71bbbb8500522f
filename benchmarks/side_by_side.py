"""
The loop's figures of two trees of the package, measured in turn in one run.

``python -m benchmarks.side_by_side --before DIR [--after DIR] [--rounds N]``

``DIR`` is a checkout of the package (``git worktree add /tmp/before <commit>``);
``--after`` defaults to this repository.  Each round measures, on each tree in
turn and each in a process of its own (so each imports its own package):

* the controller's hop against a bare relay's, EventsExecutor (p50 and p99);
* the three nodes at 1 kHz in one process for 10 s: steps and missed commands;
* 40 wrists at 30 Hz for 30 s, in one process and with a process each: plant
  steps, missed commands, CPU.

The machine is noisy and its host changes from hour to hour: figures taken in
turn, in one run, are the only ones worth comparing.
"""

import argparse
import json
from pathlib import Path
import subprocess
import sys

from benchmarks.machine_speed import work_time_us

ROOT = Path(__file__).resolve().parents[1]

BOOT = """
import json, sys
sys.path[:0] = [sys.argv[1], sys.argv[2]]
from benchmarks import measure
result = getattr(measure, sys.argv[3])(**json.loads(sys.argv[4]))
print('RESULT ' + json.dumps(result))
"""
"""Run one measurement with the package imported from the first argument's tree."""

MEASUREMENTS = (
    ('latency', {'executor_name': 'events', 'samples': 2000}),
    ('loop_rate_one_process', {'executor_name': 'events', 'rate': 1000, 'seconds': 10.0}),
    ('fleet_one_process', {'wrists': 40, 'seconds': 30.0}),
    ('fleet_processes', {'wrists': 40, 'seconds': 30.0}),
)
"""The measurements of a round, by function of :mod:`benchmarks.measure`, with their arguments."""


def measure_in(tree, name, arguments):
    """
    Run one measurement in a process that imports the package from ``tree``.

    :param tree: the package's checkout
    :param name: a function of :mod:`benchmarks.measure`
    :param arguments: its keyword arguments
    :returns: what it returned, through JSON
    :raises RuntimeError: when the process does not print a result
    """
    if name == 'fleet_processes':
        arguments = dict(arguments, tree=str(tree))
    finished = subprocess.run([sys.executable, '-c', BOOT, str(tree), str(ROOT), name,
                               json.dumps(arguments)], cwd=str(tree), capture_output=True,
                              text=True, timeout=900)
    for line in finished.stdout.splitlines():
        if line.startswith('RESULT '):
            return json.loads(line[len('RESULT '):])
    raise RuntimeError(f'{name} in {tree} printed no result: {finished.stderr[-2000:]}')


def rows(name, before, after):
    """
    Return the Markdown rows of one measurement, before and after.

    :param name: the measurement's function name
    :param before: its result on the tree before
    :param after: its result on the tree after
    :returns: list of text rows
    """
    out = []
    for label, result in (('before', before), ('after', after)):
        if name == 'latency':
            controller, relay = result['controller'], result['relay']
            out.append(f'| hop, events | {label} | controller {controller[0]:.0f} / '
                       f'{controller[1]:.0f} us, bare relay {relay[0]:.0f} / {relay[1]:.0f} us '
                       f'| {controller[0] / relay[0]:.2f} of the relay at p50 |')
        elif name == 'loop_rate_one_process':
            achieved, missed, steps, _ = result
            out.append(f'| 1 kHz, one process | {label} | {achieved:.0f} steps/s | {missed} '
                       f'missed of {steps} |')
        else:
            layout = 'one process' if name == 'fleet_one_process' else 'a process each'
            share = 1e4 * result['missed'] / max(1, result['steps'])
            out.append(f"| 40 wrists, {layout} | {label} | {result['steps']:,} steps "
                       f"({100 * result['steps'] / result['due']:.1f} % of 30 Hz), "
                       f"{result['cpu']:.2f} cores | {result['missed']} missed "
                       f'({share:.1f} in 10,000) |')
    return out


def main(args=None):
    """
    Measure both trees in turn and print the table.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--before', type=Path, required=True)
    parser.add_argument('--after', type=Path, default=ROOT)
    parser.add_argument('--rounds', type=int, default=1)
    parser.add_argument('--output', type=Path, help='also write the table to this file')
    options = parser.parse_args(args)
    lines = []

    def emit(line=''):
        print(line, flush=True)
        lines.append(line)

    for round_number in range(1, options.rounds + 1):
        emit(f'Round {round_number}: the fixed work of benchmarks/machine_speed.py took '
             f'{work_time_us():.0f} us')
        emit()
        emit('| measurement | tree | figures | goal |')
        emit('|---|---|---|---|')
        for name, arguments in MEASUREMENTS:
            before = measure_in(options.before.resolve(), name, arguments)
            after = measure_in(options.after.resolve(), name, arguments)
            for row in rows(name, before, after):
                emit(row)
        emit()
    if options.output:
        options.output.write_text('\n'.join(lines) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
