"""
The parameter tables of ``docs/interfaces.md`` and the shipped params file, from the nodes.

Every parameter's name, default, range, unit and meaning is written once, in
the node's ``PARAMETERS`` (:class:`~wrist_singularity.nodes.parameters.Spec`),
which is also what ``ros2 param describe`` shows.  This tool writes the
tables between the markers ``<!-- parameters: NODE -->`` and ``<!-- parameters
end -->`` of ``docs/interfaces.md``, and ``config/wrist_singularity.yaml``
with every parameter at its default; ``test/test_docs.py`` regenerates both
and compares.

Usage::

    python -m wrist_singularity.tools.parameter_docs [--check]
"""

import argparse
import math
from pathlib import Path
import re
import sys
import textwrap

from wrist_singularity.nodes import (command_node, controller_node, markers_node, plant_node,
                                     tip_pose_node)

NODES = (('command', command_node), ('controller', controller_node), ('plant', plant_node),
         ('tip_pose', tip_pose_node), ('markers', markers_node))
"""Each node's name and module, in the order of the docs and the params file."""

ANGULAR = {'rad': 'deg', 'rad/s': 'deg/s', 'rad/s^2': 'deg/s^2'}
"""Units whose defaults the docs also give in degrees."""

PARAMS_FILE_HEADER = """\
# Every parameter of the nodes, at its default: the paper's wrist and test path.
# Written by `python -m wrist_singularity.tools.parameter_docs` from the nodes' own
# declarations; docs/interfaces.md says the same, in tables.
# SI units (rad, rad/s, rad/s^2, s, Hz). Use:
#   ros2 run wrist_singularity controller_node --ros-args --params-file <this file>
# The keys are wildcards (/**/controller), so the file applies under any namespace
# (-r __ns:=/left); a bare "controller:" key would not.
"""

BEGIN, END = '<!-- parameters: {} -->', '<!-- parameters end -->'
"""The markers around a node's table in ``docs/interfaces.md``."""


def number_text(value):
    """
    Return a number as the docs write it: up to 6 significant digits.

    :param value: an int or a float
    :returns: text
    """
    if isinstance(value, bool) or not isinstance(value, float):
        return str(value).lower() if isinstance(value, bool) else str(value)
    if abs(value) == math.pi:
        return '-π' if value < 0 else 'π'
    return f'{value:.6g}'


def default_text(spec):
    """
    Return a parameter's default for a table cell, in degrees too for an angular one.

    :param spec: a :class:`~wrist_singularity.nodes.parameters.Spec`
    :returns: Markdown
    """
    value = spec.default
    if isinstance(value, str):
        return f'`{value}`' if value else "`''` (off)"
    if isinstance(value, list):
        if value and all(item == value[0] for item in value) and len(value) > 2:
            text = f'[{number_text(value[0])}] × {len(value)}'
        else:
            text = '[' + ', '.join(number_text(item) for item in value) + ']'
        return text
    text = number_text(value)
    if spec.unit in ANGULAR and isinstance(value, float) and value:
        text += f' ({math.degrees(value):.4g} {ANGULAR[spec.unit]})'
    return text


def range_text(spec):
    """
    Return what values a parameter takes, for a table cell.

    :param spec: a :class:`~wrist_singularity.nodes.parameters.Spec`
    :returns: Markdown
    """
    if spec.lower is not None:
        return f'{number_text(spec.lower)} to {number_text(spec.upper)}'
    return spec.constraints or ''


def table(specs):
    """
    Return the Markdown table of a node's parameters.

    :param specs: the node's ``PARAMETERS``
    :returns: text
    """
    rows = ['| name | default | unit | values | meaning |', '|---|---|---|---|---|']
    for spec in specs:
        meaning = spec.description.replace('|', '\\|')
        rows.append(f'| `{spec.name}` | {default_text(spec)} | {spec.unit} | '
                    f"{range_text(spec).replace('|', '/')} | {meaning} |")
    return '\n'.join(rows)


def yaml_value(value):
    """
    Return a parameter value as YAML that ROS reads back with the same type and value.

    :param value: a bool, int, float, str or list of them
    :returns: text
    """
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    return '[' + ', '.join(yaml_value(item) for item in value) + ']'


def params_file():
    """
    Return the shipped params file: every parameter of every node, at its default.

    :returns: YAML text
    """
    lines = [PARAMS_FILE_HEADER.rstrip()]
    for name, module in NODES:
        lines += [f'/**/{name}:', '  ros__parameters:']
        for spec in module.PARAMETERS:
            lines += ['    # ' + line for line in textwrap.wrap(spec.description, 90)]
            lines.append(f'    {spec.name}: {yaml_value(spec.default)}')
    return '\n'.join(lines) + '\n'


def interfaces_page(text):
    """
    Return the interfaces page with each node's parameter table written anew.

    :param text: ``docs/interfaces.md`` as it is
    :returns: the page with the tables between the markers replaced
    :raises ValueError: when a node's markers are missing
    """
    for name, module in NODES:
        begin = BEGIN.format(name)
        pattern = re.compile(re.escape(begin) + r'\n.*?' + re.escape(END), re.DOTALL)
        if not pattern.search(text):
            raise ValueError(f'docs/interfaces.md has no {begin} ... {END}')
        text = pattern.sub(lambda match: f'{begin}\n{table(module.PARAMETERS)}\n{END}', text)
    return text


def generated(root):
    """
    Return each generated file's path and the text it should have.

    :param root: the repository's root
    :returns: dict of path to text
    """
    interfaces = root / 'docs' / 'interfaces.md'
    return {interfaces: interfaces_page(interfaces.read_text()),
            root / 'config' / 'wrist_singularity.yaml': params_file()}


def main(args=None):
    """
    Write the parameter tables and the params file, or check that they are current.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status: 1 with ``--check`` when a file is out of date
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--root', type=Path, default=Path('.'),
                        help='the repository (default: this folder)')
    parser.add_argument('--check', action='store_true',
                        help='only say which file is out of date, and exit 1 if one is')
    options = parser.parse_args(args)
    if not (options.root / 'docs' / 'interfaces.md').is_file():
        parser.error(f'--root {options.root}: no docs/interfaces.md there (the repository '
                     "is the folder with the package's docs/)")
    stale = []
    for path, text in generated(options.root).items():
        if path.read_text() != text:
            stale.append(path)
            if not options.check:
                path.write_text(text)
    for path in stale:
        print(f"{'out of date' if options.check else 'written'}: {path}")
    return 1 if options.check and stale else 0


if __name__ == '__main__':
    sys.exit(main())
