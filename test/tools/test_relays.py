"""A wrist of relays sends the package's messages and counts its misses as the plant does."""

import math

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.tools import relays


def test_the_relays_send_messages_of_the_size_the_plant_sends(loop):
    from wrist_singularity.nodes.plant_node import PlantNode

    plant = loop.add(PlantNode(context=loop.context))
    sent = []
    plant._publish_state = plant._publish_pose = sent.append
    plant.publish_state()
    state, pose = sent
    ours = relays.messages()
    assert (len(ours.state), len(ours.pose)) == (len(state), len(pose))
    # the same layout up to the stamp's place: only the stamp and the values differ
    assert ours.state[relays.STAMP_OFFSET + relays.STAMP.size:] == state[
        relays.STAMP_OFFSET + relays.STAMP.size:]
    assert len(ours.twist) == 4 + 6 * 8  # the encapsulation and six doubles


def test_a_relay_plant_alone_misses_every_step_after_its_first(loop):
    plant = loop.add(relays.RelayPlant(context=loop.context))
    loop.spin_until(lambda: plant.steps >= 6, 5.0)
    assert plant.steps >= 6
    assert plant.missed_commands == plant.steps - 1


def test_a_rate_command_answers_only_the_state_it_carries_the_stamp_of(loop):
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    plant = loop.add(relays.RelayPlant(context=loop.context))
    states = []
    plant._publish_state = states.append
    plant._step()
    plant._step()
    first, second = (deserialize_message(state, JointState) for state in states)
    assert (first.header.stamp.sec, second.header.stamp.sec) == (1, 2)
    assert list(second.name) == list(JOINT_NAMES)
    assert all(math.isclose(a, b) for a, b in zip(second.position, paper.START))
    plant._on_command(states[0])
    plant._step()
    assert plant.missed_commands == 2
    plant._on_command(states[-1])
    plant._step()
    assert plant.missed_commands == 2


def test_a_wrist_of_relays_answers_the_plant_in_the_fleets_one_process(loop):
    from wrist_singularity.tools import fleet

    figures = fleet.one_process(2, 2.0, warm_up=0.5, wrist=relays.RELAY_WRIST)
    assert 100 <= figures['steps'] <= 140
    # answered, but for a step the host stalls past its period on a slow machine
    assert figures['missed'] <= 0.05 * figures['steps']


def test_a_relay_plant_takes_an_answer_waiting_behind_its_step_as_the_plant_does(loop):
    import time

    plant = loop.add(relays.RelayPlant(context=loop.context))
    plant.destroy_timer(plant._timer)
    controller = loop.add(relays.RelayController(context=loop.context))
    assert loop.spin_until(lambda: plant._commands.get_publisher_count() == 1, 5.0)
    states = []
    plant._publish_state = states.append
    plant._step()
    controller._on_state(states[-1])  # its answer, with nothing spinning
    time.sleep(1.0)  # nothing spins: the answer waits in the plant's subscription
    plant._step()
    assert plant.missed_commands == 0
    plant._step()
    assert plant.missed_commands == 1
