"""The package's Fast DDS profiles: a user's own left alone, and the times the docs give."""

import xml.etree.ElementTree as ElementTree

from wrist_singularity.nodes.entry import PACKAGE_PROFILES, PROFILE_VARIABLES, use_package_profiles
from wrist_singularity.nodes.publishers import STOP_ACK_TIMEOUT

NAMESPACE = {'fastdds': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


def test_the_package_profiles_are_used_only_when_the_user_names_none():
    environment = {}
    assert use_package_profiles(environment)
    assert all(environment[name] == str(PACKAGE_PROFILES) for name in PROFILE_VARIABLES)
    for name in PROFILE_VARIABLES:
        own = {name: '/home/user/my_profiles.xml'}
        assert not use_package_profiles(own)
        assert own == {name: '/home/user/my_profiles.xml'}


def seconds(element):
    """Return a Fast DDS duration element's seconds."""
    return (int(element.find('fastdds:sec', NAMESPACE).text)
            + 1e-9 * int(element.find('fastdds:nanosec', NAMESPACE).text))


def test_the_profiles_give_a_one_second_lease_and_a_heartbeat_every_tenth_of_a_second():
    root = ElementTree.parse(PACKAGE_PROFILES).getroot()
    participant = root.find('fastdds:participant', NAMESPACE)
    writer = root.find('fastdds:data_writer', NAMESPACE)
    assert participant.get('is_default_profile') == writer.get('is_default_profile') == 'true'
    discovery = participant.find('fastdds:rtps/fastdds:builtin/fastdds:discovery_config',
                                 NAMESPACE)
    assert seconds(discovery.find('fastdds:leaseDuration', NAMESPACE)) == 1.0
    assert seconds(discovery.find('fastdds:leaseAnnouncement', NAMESPACE)) == 0.2
    # below the stop's 0.5 s wait for its zero rates to be acknowledged, which a reader of
    # another process does only after a heartbeat (Fast DDS's default: every 3 s)
    heartbeat = seconds(writer.find('fastdds:times/fastdds:heartbeatPeriod', NAMESPACE))
    assert heartbeat == 0.1 and heartbeat < STOP_ACK_TIMEOUT / 2
