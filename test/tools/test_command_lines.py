"""
Every offline tool refuses a bad argument with its reason and exit status 2, before any work.

Before, each of these was a traceback (a folder made only after the runs, a seed numpy
refused, a wrist built from axes nobody checked, a bag read unguarded), or a run on a
meaningless value (a timeout or a tolerance that is no number, a pose a thousand turns out).
"""

import argparse

from geometry_msgs.msg import Twist
import pytest
from rclpy.serialization import serialize_message

from wrist_singularity.tools import (arguments, arm_random_paths, compare, parameter_docs,
                                     random_paths, replay, report, singular_starts, sweep, urdf)
from wrist_singularity.tools.bags import write_bag
from wrist_singularity.tools.recorder import RecordedMessage

UNMAKEABLE = '/proc/no/such/folder'
"""A folder no process can make: /proc takes no new entries."""


@pytest.fixture
def a_file(tmp_path):
    """Return a regular file, where a tool is told to make its output folder."""
    path = tmp_path / 'a_file'
    path.write_text('')
    return str(path)


def refusal(main, argv, capsys):
    """Run a tool's main; return its standard error, after checking it refused with 2."""
    try:
        status = main(argv)
    except SystemExit as stop:
        status = stop.code
    error = capsys.readouterr().err
    assert status == 2, error
    assert 'Traceback' not in error
    return error


BAD_ARGUMENTS = [
    (compare.main, ['--robot', 'ur5e', '--output', UNMAKEABLE],
     f'--output {UNMAKEABLE}: the folder cannot be made (No such file or directory)'),
    (compare.main, ['--robot', 'ur5e', '--reference', 'nan', '0', '0', '0', '0', '0'],
     "argument --reference: must be a finite number, got 'nan'"),
    (compare.main, ['--robot', 'ur5e', '--reference', '1e300', '0', '0', '0', '0', '0'],
     '--reference puts shoulder_pan_joint at 1e+300, beyond its limits [-6.28319, 6.28319]'),
    (compare.main, ['--robot', 'ur5e', '--reference', '0', '0', '0'],
     '--reference needs 6 angles (shoulder_pan_joint, shoulder_lift_joint, elbow_joint, '
     'wrist_1_joint, wrist_2_joint, wrist_3_joint), got 3'),
    (compare.main, ['--robot', 'ur5e', '--orientation-tolerance', 'nan'],
     "argument --orientation-tolerance: must be a finite number, got 'nan'"),
    (compare.main, ['--robot', 'ur5e', '--orientation-tolerance', '-0.01'],
     "argument --orientation-tolerance: must be at least 0, got '-0.01'"),
    (compare.main, ['--robot', 'ur5e', '--orientation-tolerance', '0.3'],
     "must be at most 0.2 rad, as the controller's orientation_tolerance, got '0.3'"),
    (compare.main, ['--output', UNMAKEABLE], f'--output {UNMAKEABLE}: the folder cannot be made'),
    (compare.main, ['--timeout', 'nan'], "argument --timeout: must be a finite number, got 'nan'"),
    (compare.main, ['--timeout', '-1'], "argument --timeout: must be above 0, got '-1'"),
    (compare.main, ['--waypoints', '0', '6', 'inf'],
     "argument --waypoints: must be a finite number, got 'inf'"),
    (arm_random_paths.main, ['--count', '0'], "argument --count: must be at least 1, got '0'"),
    (arm_random_paths.main, ['--seed', '-5'], "argument --seed: a seed is at least 0, got '-5'"),
    (arm_random_paths.main, ['--output', UNMAKEABLE], 'the folder cannot be made'),
    (arm_random_paths.main, ['--orientation-tolerance', '0.3'],
     "argument --orientation-tolerance: must be at most 0.2 rad, as the controller's "
     "orientation_tolerance, got '0.3'"),
    (arm_random_paths.main, ['--orientation-tolerance', '-0.1'],
     "argument --orientation-tolerance: must be at least 0, got '-0.1'"),
    (arm_random_paths.main, ['--max-joint-accel', '-1'],
     "argument --max-joint-accel: must be at least 0, got '-1'"),
    (arm_random_paths.main, ['--jogs', '--robots', 'kr6', 'ur5e_torch'],
     '--jogs: ur5e_torch leaves an axis free; jogs take the whole twist'),
    (arm_random_paths.main, ['--jogs', '--off-the-set', '0.2'],
     "argument --off-the-set: must be within 0.1 rad of the set either way, got '0.2'"),
    (arm_random_paths.main, ['--off-the-set', '0.001'], '--off-the-set: only with --jogs'),
    (random_paths.main, ['--seed', '-1'], "argument --seed: a seed is at least 0, got '-1'"),
    (random_paths.main, ['--seed', '1.5'], "a seed is a whole number, got '1.5'"),
    (random_paths.main, ['--output', UNMAKEABLE], 'the folder cannot be made'),
    (sweep.main, ['--output', UNMAKEABLE], 'the folder cannot be made'),
    (sweep.main, ['--thetas-deg', 'nan'], 'argument --thetas-deg: must be a finite number'),
    (sweep.main, ['--thetas-deg', '-5'], "argument --thetas-deg: must be at least 0, got '-5'"),
    (urdf.main, ['--output', f'{UNMAKEABLE}/wrist.urdf'],
     f'--output {UNMAKEABLE}/wrist.urdf: cannot be written (No such file or directory)'),
    (singular_starts.main, ['--axes', 'zyq'],
     '--axes zyq: wrist_axes needs 3 letters (a 3-axis wrist) or 4'),
    (singular_starts.main, ['--seed', '-1'], "argument --seed: a seed is at least 0, got '-1'"),
    (parameter_docs.main, ['--root', UNMAKEABLE, '--check'],
     f'--root {UNMAKEABLE}: no docs/interfaces.md there'),
    (report.main, ['no_such_bag', '--output', UNMAKEABLE], 'the folder cannot be made'),
]
"""A tool, a bad command line and the reason it must give."""

FILE_OUTPUTS = [
    (compare.main, ['--robot', 'ur5e']),
    (compare.main, []),
    (arm_random_paths.main, []),
    (random_paths.main, []),
    (sweep.main, []),
    (report.main, ['no_such_bag']),
]
"""A tool and its command line, given a file as its output folder."""


@pytest.mark.parametrize('main, argv, reason', BAD_ARGUMENTS)
def test_a_bad_argument_is_refused_with_its_reason(main, argv, reason, capsys, reliability):
    assert reason in refusal(main, argv, capsys)
    reliability('an offline tool (compare, arm_random_paths, random_paths, sweep, urdf, '
                'singular_starts, parameter_docs, report) given a number that is not finite or '
                'out of range, a negative seed, a count of 0, a pose beyond the limits, wrist '
                'axes that are none, an output folder that cannot be made',
                len(BAD_ARGUMENTS), 'exit status 2 before any run, the option and the reason '
                'in one line, no traceback', 'nothing: no run was started')


@pytest.mark.parametrize('main, argv', FILE_OUTPUTS)
def test_an_output_that_is_a_file_is_refused_before_the_runs(main, argv, a_file, capsys,
                                                             reliability):
    error = refusal(main, [*argv, '--output', a_file], capsys)
    assert f'--output {a_file}: that is a file, not a folder' in error
    with open(a_file) as kept:
        assert kept.read() == ''
    reliability('an offline tool told to write into a regular file as its output folder',
                len(FILE_OUTPUTS), 'exit status 2 before any run, the reason in one line',
                'nothing: the file untouched')


def a_bag(folder):
    """Write a bag with two hand-rate commands on the loop's hand_rates."""
    data = serialize_message(Twist())
    write_bag(folder, [RecordedMessage('hand_rates', Twist, stamp, data)
                       for stamp in (1_000_000_000, 1_033_000_000)])
    return str(folder)


def test_replay_refuses_a_folder_that_is_no_bag(tmp_path, capsys, reliability):
    (tmp_path / 'metadata.yaml').write_text('rosbag2_bagfile_information: {')
    assert 'replay: the bag is refused: Could not load YAML' in refusal(
        replay.main, [str(tmp_path)], capsys)
    reliability('replay given a folder that is no bag, a missing bag, a topic or a sync '
                'topic the bag does not have', 4, 'exit status 2 before a node starts, the '
                "reason in one line (with the bag's loop topics)", 'nothing: nothing published')


def test_replay_refuses_a_missing_bag(tmp_path, capsys, reliability):
    missing = tmp_path / 'missing'
    assert f"replay: the bag is refused: File '{missing}' does not exist" in refusal(
        replay.main, [str(missing)], capsys)
    reliability('replay given a folder that is no bag, a missing bag, a topic or a sync '
                'topic the bag does not have', 4, 'exit status 2 before a node starts, the '
                "reason in one line (with the bag's loop topics)", 'nothing: nothing published')


@pytest.mark.parametrize('options, missing', [
    (['--topics', 'hand_rate'], 'hand_rate'),
    (['--sync', 'joint_state'], 'joint_state'),
])
def test_replay_refuses_a_topic_the_bag_does_not_have_and_names_those_it_has(
        tmp_path, capsys, options, missing, reliability):
    # before: 'played 0 messages' for a topic, a StopIteration traceback for a sync topic
    bag = a_bag(tmp_path / 'bag')
    assert (f'replay: the bag has no messages on {missing} (its loop topics: hand_rates)'
            in refusal(replay.main, [bag, *options], capsys))
    reliability('replay given a folder that is no bag, a missing bag, a topic or a sync '
                'topic the bag does not have', 4, 'exit status 2 before a node starts, the '
                "reason in one line (with the bag's loop topics)", 'nothing: nothing published')


def test_the_number_types_take_what_they_say_and_refuse_the_rest():
    assert arguments.finite('-2.5') == -2.5
    assert arguments.positive('1e-9') == 1e-9
    assert arguments.non_negative('0') == 0.0
    assert arguments.seed('0') == 0
    assert arguments.count('1') == 1
    refused = [(arguments.finite, 'inf'), (arguments.finite, 'x'), (arguments.positive, '0'),
               (arguments.non_negative, '-1e-300'), (arguments.seed, '-1'),
               (arguments.seed, 'nan'), (arguments.count, '0'), (arguments.count, '2.0')]
    for check, text in refused:
        with pytest.raises(argparse.ArgumentTypeError):
            check(text)
