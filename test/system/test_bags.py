"""
rosbag2 bags of the loop.

What is written reads back message for message with an independent reader,
a report can be rebuilt from a bag alone, and replaying the recorded hand
rates into a fresh controller and plant reproduces the run.
"""

import json
import math
from pathlib import Path
import shutil
import sys
import time

from mcap.reader import make_reader
import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.geometry import arc_angle, ArcChain
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools import report
from wrist_singularity.tools.bags import message_class, read_bag, type_name, write_bag
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.recorder import LOOP_TOPICS, RecorderNode, trajectory_from_recording
from wrist_singularity.tools.replay import Player
import yaml

LIMIT = math.radians(60)
HAND_RATE = math.radians(30)
PLANT_RATE = 30.0  # Hz, the plant's default integration_rate


LOCK_STEP = [Parameter('step_timeout', value=1.0)]
"""The plant's wait for each command in simulated time: its default 0.1 s ran out under CI load
(5 busy processes on 2 cores here: 2 of 8 runs), the step went on without it, and the in-step
replay slipped a step against its recording (the redundant wrist's joints 1.4 deg apart)."""


def record_run(policy, folder, simulated_time=True):
    """
    Run the paper path under a policy, record it and write its bag.

    :param policy: policy name
    :param folder: where to put the bag
    :param simulated_time: lock-step simulated time, or the wall clock
    :returns: ``(recorded messages, bag path)``
    """
    context = Context()
    rclpy.init(context=context)
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value=policy)],
                                   'plant': LOCK_STEP},
                         simulated_time=simulated_time)
    try:
        assert loop.run_path(timeout=20.0)
        messages = list(loop.recorder.messages)
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)
    bag = folder / policy
    write_bag(bag, messages)
    return messages, bag


@pytest.fixture(scope='module')
def scaled_run(tmp_path_factory):
    """
    Record the scaled policy's run once for this module.

    :returns: ``(messages, bag path)``
    """
    return record_run('scaled', tmp_path_factory.mktemp('bags'))


@pytest.fixture(scope='module')
def redundant_run(tmp_path_factory):
    """
    Record the redundant policy's run once for this module.

    :returns: ``(messages, bag path)``
    """
    return record_run('redundant', tmp_path_factory.mktemp('bags'))


@pytest.fixture(scope='module')
def redundant_wall_clock_run(tmp_path_factory):
    """
    Record the redundant policy's run on the wall clock, for a timed replay.

    :returns: ``(messages, bag path)``
    """
    return record_run('redundant', tmp_path_factory.mktemp('bags'), simulated_time=False)


def wheel_type_hash(name):
    """
    Return the RIHS01 hash the installed message package declares for a type.

    :param name: e.g. ``geometry_msgs/msg/Twist``
    :returns: the hash string
    """
    package, _, type_ = name.split('/')
    path = Path(sys.prefix) / 'share' / package / 'msg' / f'{type_}.json'
    hashes = json.loads(path.read_text())['type_hashes']
    return next(h['hash_string'] for h in hashes if h['type_name'] == name)


def test_metadata_is_jazzy_rosbag2(scaled_run):
    messages, bag = scaled_run
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['message_count'] == len(messages)
    assert info['starting_time']['nanoseconds_since_epoch'] == messages[0].time_ns
    assert info['duration']['nanoseconds'] == messages[-1].time_ns - messages[0].time_ns
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    assert set(topics) == {'/' + name.lstrip('/') for name in LOOP_TOPICS}
    for name, msg_class in LOOP_TOPICS.items():
        entry = topics['/' + name.lstrip('/')]
        metadata = entry['topic_metadata']
        assert entry['message_count'] == sum(m.topic == name for m in messages) > 0
        assert metadata['type'] == type_name(msg_class)
        assert metadata['serialization_format'] == 'cdr'
        assert metadata['type_description_hash'] == wheel_type_hash(metadata['type'])
        qos = metadata['offered_qos_profiles'][0]
        assert (qos['reliability'], qos['durability'], qos['history'], qos['depth']) == (
            'reliable', 'volatile', 'keep_last', 10)


def test_independent_reader_reads_every_message_back(scaled_run):
    messages, bag = scaled_run
    with open(next(bag.glob('*.mcap')), 'rb') as stream:
        read = [(channel.topic, schema.name, record.log_time, record.data)
                for schema, channel, record in make_reader(stream).iter_messages()]
    assert len(read) == len(messages)
    read.sort(key=lambda item: item[2])
    for original, (topic, schema, log_time, data) in zip(messages, read):
        assert topic == '/' + original.topic.lstrip('/')
        assert schema == type_name(original.msg_type)
        assert log_time == original.time_ns
        assert deserialize_message(data, message_class(schema)) == original.message()


def test_read_bag_gives_the_recording(scaled_run):
    messages, bag = scaled_run
    back = read_bag(bag)
    assert [(m.topic, m.time_ns) for m in back] == [(m.topic, m.time_ns) for m in messages]
    assert all(a.message() == b.message() for a, b in zip(back, messages))


def test_report_from_the_bag_alone_matches_the_live_run(scaled_run, tmp_path):
    messages, bag = scaled_run
    live = summarize(trajectory_from_recording('scaled', messages), paper.WAYPOINTS,
                     HAND_RATE, 6.0, LIMIT)
    assert report.main([str(bag), '--output', str(tmp_path)]) == 0
    rows = (tmp_path / 'comparison.csv').read_text().splitlines()
    header, values = rows[0].split(','), rows[1].split(',')
    row = dict(zip(header, values))
    assert row['policy'] == 'scaled'
    assert float(row['delay']) == pytest.approx(live.delay)
    assert float(row['peak_joint_rate_deg']) == pytest.approx(live.peak_joint_rate_deg)
    assert float(row['max_path_error']) == pytest.approx(live.max_path_error, rel=1e-6)
    for name in ('fig06_desired_output.png', 'rates_scaled.png', 'tip_paths.png'):
        assert (tmp_path / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_report_refuses_a_folder_that_is_no_bag(tmp_path, capsys):
    assert report.main([str(tmp_path), '--output', str(tmp_path / 'out')]) == 2
    assert 'report:' in capsys.readouterr().err


def replay(messages, policy, sync_topic):
    """
    Play recorded hand rates into a fresh controller and plant.

    :param messages: the original run's messages
    :param policy: the controller's policy
    :param sync_topic: None for timed replay on the wall clock, or the topic to
        step with (the plant then runs in simulated time)
    :returns: the replayed run's trajectory
    """
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    simulated = sync_topic is not None
    sim = [Parameter('use_sim_time', value=simulated)]
    nodes = [PlantNode(context=context,
                       parameter_overrides=[Parameter('simulated_time', value=simulated)]
                       + (LOCK_STEP if simulated else [])),
             ControllerNode(context=context,
                            parameter_overrides=sim + [Parameter('policy', value=policy)]),
             RecorderNode(context=context, parameter_overrides=sim),
             Player(messages, ['hand_rates'], sync_topic, context=context)]
    plant, _, recorder, player = nodes
    try:
        for node in nodes:
            executor.add_node(node)
        deadline = time.monotonic() + 0.5
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        recorder.clear()
        player.start()
        deadline = time.monotonic() + 30
        while not player.finished and time.monotonic() < deadline:
            wait = player.play_due()
            executor.spin_once(timeout_sec=min(wait or 0.0, 0.005))
        deadline = time.monotonic() + 0.5
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        assert player.finished
        return trajectory_from_recording(policy, recorder.messages)
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def joint_difference(original, replayed):
    """
    Return the largest joint-angle difference after aligning the motion starts.

    :param original: Trajectory
    :param replayed: Trajectory
    :returns: ``(degrees, final tip distance)``
    """
    def start(trajectory):
        return next(k for k, tip in enumerate(trajectory.tip)
                    if arc_angle(tip, trajectory.tip[0]) > 1e-9) - 1
    a, b = start(original), start(replayed)
    steps = min(len(original.time) - a, len(replayed.time) - b)
    difference = original.joints[a:a + steps] - replayed.joints[b:b + steps]
    wrapped = np.abs((difference + np.pi) % (2 * np.pi) - np.pi)
    return (math.degrees(float(np.max(wrapped))),
            float(np.linalg.norm(original.tip[-1] - replayed.tip[-1])))


@pytest.mark.parametrize('run', ['scaled_run', 'redundant_run'])
def test_replay_in_step_with_joint_states_reproduces_the_run(run, request):
    messages, bag = request.getfixturevalue(run)
    policy = bag.name
    original = trajectory_from_recording(policy, messages)
    replayed = replay(read_bag(bag), policy, 'joint_states')
    degrees, tip = joint_difference(original, replayed)
    assert degrees < 0.5
    assert tip < 0.01


def tip_off_path(original, replayed):
    """
    Return how far the replayed tip strays from the original tip's path, phase aside.

    :param original: Trajectory
    :param replayed: Trajectory
    :returns: ``(largest angle from the original's chain of tip samples, angle
        between the final tips)`` (rad)
    """
    chain = ArcChain(original.tip)
    return (max(chain.distance(tip) for tip in replayed.tip),
            arc_angle(original.tip[-1], replayed.tip[-1]))


def test_timed_replay_keeps_the_redundant_runs_tip_path(redundant_wall_clock_run):
    messages, bag = redundant_wall_clock_run
    original = trajectory_from_recording('redundant', messages)
    replayed = replay(read_bag(bag), 'redundant', None)
    off_path, final = tip_off_path(original, replayed)
    # On the wall clock a hand rate can land one plant step early or late against the
    # recording (a slip): the tip then turns a waypoint's corner one step of hand motion
    # (1 deg) away, and ends a step short or long.  The joints are not compared: the
    # redundant wrist's joints follow from its history, not from the tip, and one slip
    # moved them 1.4 deg here and 4 deg under CI load.  The synchronised replay has no slip.
    one_slip = HAND_RATE / PLANT_RATE
    assert off_path < 1.5 * one_slip
    assert final < 2.5 * one_slip


def test_bag_folder_is_not_overwritten(scaled_run, tmp_path):
    messages, bag = scaled_run
    target = tmp_path / 'copy'
    shutil.copytree(bag, target)
    with pytest.raises(Exception):
        write_bag(target, messages)
