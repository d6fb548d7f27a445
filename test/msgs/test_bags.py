"""rosbag2 MCAP bags, read back by readers the project did not write (rosbags, mcap)."""

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock

from ftde_msgs_py.bag import BagError, BagWriter, read_messages
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time, torque_msg


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / 'run'
    with BagWriter(path) as writer:
        writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        writer.add_topic('/effort_controller/commands', 'std_msgs/msg/Float64MultiArray')
        writer.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
        for k in range(50):
            t = k * 1e-3
            stamp = seconds_to_time(t)
            writer.write('/clock', serialize_message(Clock(clock=stamp)), k * 1_000_000)
            writer.write('/joint_states', serialize_message(
                joint_state_msg(['j1', 'j2'], [t, -t], [1.0, -1.0], [0.5, 0.25], stamp)), k * 1_000_000 + 10)
            if k % 2 == 0:
                writer.write('/effort_controller/commands', serialize_message(torque_msg([float(k), 0.0])),
                             k * 1_000_000 + 20)
    return path


def test_rosbags_reads_every_message_with_the_embedded_schemas(bag):
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: t['message_count'] for t in metadata['topics_with_message_count']}
    assert counts == {'/joint_states': 50, '/effort_controller/commands': 25, '/clock': 50}
    seen = {}
    with AnyReader([bag]) as reader:
        assert reader.message_count == metadata['message_count'] == 125
        assert reader.start_time == metadata['starting_time']['nanoseconds_since_epoch']
        assert reader.duration == metadata['duration']['nanoseconds'] + 1  # rosbags counts inclusively
        for connection, _, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            seen.setdefault(connection.topic, []).append(message)
    assert {topic: len(messages) for topic, messages in seen.items()} == counts
    last = seen['/joint_states'][-1]
    assert list(last.name) == ['j1', 'j2'] and last.position[0] == pytest.approx(0.049)
    assert seen['/effort_controller/commands'][-1].data[0] == 48.0


def test_mcap_container_is_ros2_profile_with_schemas_and_metadata(bag):
    with open(bag / 'run_0.mcap', 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == 'ros2'
        schemas = {s.name: s for s in summary.schemas.values()}
        assert set(schemas) == {'sensor_msgs/msg/JointState', 'std_msgs/msg/Float64MultiArray', 'rosgraph_msgs/msg/Clock'}
        assert all(s.encoding == 'ros2msg' for s in schemas.values())
        assert all(c.message_encoding == 'cdr' and 'offered_qos_profiles' in c.metadata
                   for c in summary.channels.values())
        records = list(reader.iter_metadata())
        assert [m.name for m in records] == ['rosbag2']
        assert 'rosbag2_bagfile_information' in records[0].metadata['serialized_metadata']


def test_own_reader_in_log_time_order(bag):
    times = [log_time for _, _, log_time, _ in read_messages(bag)]
    assert times == sorted(times) and len(times) == 125


def test_existing_folder_and_unwritable_path_are_clear_errors(tmp_path, bag):
    with pytest.raises(BagError, match='already exists'):
        BagWriter(bag)
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    with pytest.raises(BagError, match='cannot create'):  # refused even for root
        BagWriter(blocker / 'bag')


def test_bad_compression_refused(tmp_path):
    with pytest.raises(BagError, match='compression'):
        BagWriter(tmp_path / 'x', compression='gzip')
    assert not (tmp_path / 'x').exists()
