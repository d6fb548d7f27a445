# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""rosbag2 MCAP bags, read back by readers the project did not write (rosbags, mcap)."""

import os
import threading
import time

import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock

from ftde_msgs_py.bag import (
    BagArgumentError,
    BagError,
    BagFormatError,
    BagIOError,
    BagWriter,
    read_messages,
    recover,
    topic_types,
)
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time, torque_msg
from ftde_msgs_py.topics import CLOCK, EFFORT_COMMANDS, JOINT_STATES


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / 'run'
    with BagWriter(path) as writer:
        writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
        writer.add_topic(EFFORT_COMMANDS, 'std_msgs/msg/Float64MultiArray')
        writer.add_topic(CLOCK, 'rosgraph_msgs/msg/Clock')
        for k in range(50):
            t = k * 1e-3
            stamp = seconds_to_time(t)
            writer.write(CLOCK, serialize_message(Clock(clock=stamp)), k * 1_000_000)
            writer.write(
                JOINT_STATES,
                serialize_message(
                    joint_state_msg(['j1', 'j2'], [t, -t], [1.0, -1.0], [0.5, 0.25], stamp)
                ),
                k * 1_000_000 + 10,
            )
            if k % 2 == 0:
                writer.write(
                    EFFORT_COMMANDS,
                    serialize_message(torque_msg([float(k), 0.0])),
                    k * 1_000_000 + 20,
                )
    return path


def test_rosbags_reads_every_message_with_the_embedded_schemas(bag):
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {
        t['topic_metadata']['name']: t['message_count']
        for t in metadata['topics_with_message_count']
    }
    assert counts == {JOINT_STATES: 50, EFFORT_COMMANDS: 25, CLOCK: 50}
    seen = {}
    with AnyReader([bag]) as reader:
        assert reader.message_count == metadata['message_count'] == 125
        assert reader.start_time == metadata['starting_time']['nanoseconds_since_epoch']
        assert (
            reader.duration == metadata['duration']['nanoseconds'] + 1
        )  # rosbags counts inclusively
        for connection, _, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            seen.setdefault(connection.topic, []).append(message)
    assert {topic: len(messages) for topic, messages in seen.items()} == counts
    last = seen[JOINT_STATES][-1]
    assert list(last.name) == ['j1', 'j2'] and last.position[0] == pytest.approx(0.049)
    assert seen[EFFORT_COMMANDS][-1].data[0] == 48.0


def test_mcap_container_is_ros2_profile_with_schemas_and_metadata(bag):
    with open(bag / 'run_0.mcap', 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == 'ros2'
        schemas = {s.name: s for s in summary.schemas.values()}
        assert set(schemas) == {
            'sensor_msgs/msg/JointState',
            'std_msgs/msg/Float64MultiArray',
            'rosgraph_msgs/msg/Clock',
        }
        assert all(s.encoding == 'ros2msg' for s in schemas.values())
        assert all(
            c.message_encoding == 'cdr' and 'offered_qos_profiles' in c.metadata
            for c in summary.channels.values()
        )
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


def test_a_name_too_long_for_the_file_system_is_a_clear_error(tmp_path):
    # 300 bytes: beyond NAME_MAX (255) of ext4, xfs, btrfs, tmpfs; Path.exists() raised
    # OSError ENAMETOOLONG itself, not a BagError
    with pytest.raises(BagIOError, match='cannot create bag .*: File name too long'):
        BagWriter(tmp_path / ('x' * 300))


def test_bad_compression_refused(tmp_path):
    with pytest.raises(BagArgumentError, match='compression'):
        BagWriter(tmp_path / 'x', compression='gzip')
    assert not (tmp_path / 'x').exists()


def test_one_root_with_arguments_apart_from_io_failures(tmp_path):
    assert issubclass(BagArgumentError, BagError) and issubclass(BagArgumentError, ValueError)
    assert issubclass(BagIOError, BagError) and issubclass(BagIOError, OSError)
    assert issubclass(BagFormatError, BagError)
    for bad in (BagArgumentError, BagFormatError):  # not mistaken for an I/O failure
        assert not issubclass(bad, OSError)
    assert not issubclass(BagIOError, ValueError)
    with pytest.raises(BagArgumentError, match='chunk_size'):
        BagWriter(tmp_path / 'y', chunk_size=10)
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    with pytest.raises(BagIOError, match='cannot create'):
        BagWriter(blocker / 'bag')
    with pytest.raises(BagIOError, match='no bag at'):
        list(read_messages(tmp_path / 'missing'))


def test_writing_an_undeclared_topic_is_an_argument_error(tmp_path):
    with BagWriter(tmp_path / 'z') as writer:
        writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
        with pytest.raises(BagArgumentError, match="'/jointstates'.*add_topic"):
            writer.write('/jointstates', b'', 0)
        writer.write(JOINT_STATES, serialize_message(joint_state_msg(['j1'], [0.0])), 0)
    assert len(list(read_messages(tmp_path / 'z'))) == 1  # the bag is still fine


def test_a_file_that_is_not_mcap_is_a_format_error_naming_it(tmp_path):
    text = tmp_path / 'notes.txt'
    text.write_text('this is not a bag\n')
    with pytest.raises(BagFormatError, match=f'{text}.* not an MCAP file'):
        list(read_messages(text))
    with pytest.raises(BagFormatError, match=f'{text}.* not an MCAP file'):
        recover(text)
    assert not (tmp_path / 'notes.txt_recovered').exists()  # nothing written for it


def _write_run(path, count, **options):
    with BagWriter(path, **options) as writer:
        writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
        for k in range(count):
            writer.write(
                JOINT_STATES,
                serialize_message(
                    joint_state_msg(['j1'], [k * 1e-3], [0.0], [0.0], seconds_to_time(k * 1e-3))
                ),
                k * 1_000_000,
            )


@pytest.mark.parametrize(
    'options', [dict(max_file_bytes=8_000, chunk_size=4096), dict(max_file_duration_s=0.25)]
)
def test_split_bags_keep_every_message_across_files(tmp_path, options):
    path = tmp_path / 'split'
    _write_run(path, 1000, **options)
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert len(info['relative_file_paths']) >= 3
    assert [f['path'] for f in info['files']] == info['relative_file_paths']
    assert sum(f['message_count'] for f in info['files']) == info['message_count'] == 1000
    with AnyReader([path]) as reader:
        times = [t for _, t, _ in reader.messages()]
    assert times == [k * 1_000_000 for k in range(1000)]


@pytest.mark.parametrize('compression', ['zstd', 'lz4', 'none'])
def test_every_compression_reads_back(tmp_path, compression):
    _write_run(tmp_path / compression, 100, compression=compression)
    assert len(list(read_messages(tmp_path / compression))) == 100


def test_truncated_bag_is_recovered_up_to_the_last_complete_chunk(tmp_path):
    path = tmp_path / 'crash'
    _write_run(path, 2000, chunk_size=4096)
    data_file = path / 'crash_0.mcap'
    data = data_file.read_bytes()
    data_file.write_bytes(data[: len(data) // 2])  # what a SIGKILL or power cut leaves
    (path / 'metadata.yaml').unlink()
    with pytest.raises(BagFormatError, match='recover'):
        list(read_messages(path))
    clean, count = recover(path)
    assert 500 < count < 2000
    with AnyReader([clean]) as reader:
        positions = [
            reader.deserialize(raw, c.msgtype).position[0] for c, _, raw in reader.messages()
        ]
    assert positions == pytest.approx(
        [k * 1e-3 for k in range(count)]
    )  # a prefix, in order, none invented


class _FullDisk:
    """A stream that fails like a full disk after ``limit`` bytes."""

    def __init__(self, inner, limit):
        self.inner, self.limit, self.bytes_written = inner, limit, 0

    def write(self, data):
        if self.bytes_written + len(data) > self.limit:
            raise OSError(28, 'No space left on device')
        self.bytes_written += len(data)
        return self.inner.write(data)

    def tell(self):
        return self.inner.tell()

    def flush(self):
        self.inner.flush()

    def close(self):
        self.inner.close()

    @property
    def slowest_sync_s(self):
        return self.inner.slowest_sync_s


def test_full_disk_is_a_clear_error_and_keeps_what_was_written(tmp_path, monkeypatch):
    import ftde_msgs_py.bag.writer as bag_module  # where BagWriter looks _DurableFile up

    real = bag_module._DurableFile
    monkeypatch.setattr(bag_module, '_DurableFile', lambda path: _FullDisk(real(path), 30_000))
    writer = BagWriter(tmp_path / 'full', chunk_size=4096)
    writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
    with pytest.raises(BagIOError, match='No space left'):
        for k in range(10_000):
            writer.write(
                JOINT_STATES,
                serialize_message(joint_state_msg(['j1'], [float(k)], [0.0], [0.0])),
                k,
            )
    with pytest.raises(BagError, match='No space left'):
        writer.close()  # the failure is reported again, not swallowed
    assert (tmp_path / 'full' / 'metadata.yaml').is_file()
    monkeypatch.undo()  # the disk has room again
    _, count = recover(tmp_path / 'full')
    assert count > 100  # the chunks that made it to disk


def test_topic_types_come_from_the_summary_without_reading_the_messages(bag, monkeypatch):
    import ftde_msgs_py.bag.reader  # where topic_types looks read_messages up

    def no_reading(*_args, **_kwargs):
        raise AssertionError('read the messages')

    monkeypatch.setattr(ftde_msgs_py.bag.reader, 'read_messages', no_reading)
    assert topic_types(bag) == {
        JOINT_STATES: 'sensor_msgs/msg/JointState',
        EFFORT_COMMANDS: 'std_msgs/msg/Float64MultiArray',
        CLOCK: 'rosgraph_msgs/msg/Clock',
    }
    assert topic_types(bag / 'run_0.mcap') == topic_types(bag)  # a single file too


def test_topic_types_leave_out_topics_without_messages_and_span_split_files(tmp_path):
    path = tmp_path / 'split'
    with BagWriter(path, max_file_duration_s=0.01) as writer:
        writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
        writer.add_topic(EFFORT_COMMANDS, 'std_msgs/msg/Float64MultiArray')  # never written
        writer.add_topic(CLOCK, 'rosgraph_msgs/msg/Clock')
        writer.write(JOINT_STATES, serialize_message(joint_state_msg(['j'], [0.0])), 0)
        writer.write(CLOCK, serialize_message(Clock()), 50_000_000)  # in the second file
    assert len(list(path.glob('*.mcap'))) == 2
    assert topic_types(path) == {
        JOINT_STATES: 'sensor_msgs/msg/JointState',
        CLOCK: 'rosgraph_msgs/msg/Clock',
    }


def test_topic_types_of_a_file_without_statistics_are_read_through(tmp_path):
    from mcap.writer import Writer

    file = tmp_path / 'plain.mcap'
    with open(file, 'wb') as stream:
        writer = Writer(stream, use_statistics=False)
        writer.start('ros2', 'test')
        schema = writer.register_schema('rosgraph_msgs/msg/Clock', 'ros2msg', b'')
        channel = writer.register_channel(CLOCK, 'cdr', schema)
        writer.add_message(channel, 1, serialize_message(Clock()), 1)
        writer.finish()
    assert topic_types(file) == {CLOCK: 'rosgraph_msgs/msg/Clock'}


def test_topic_types_of_a_truncated_bag_say_to_recover_it(tmp_path):
    path = tmp_path / 'crash'
    _write_run(path, 2000, chunk_size=4096)
    data = (path / 'crash_0.mcap').read_bytes()
    (path / 'crash_0.mcap').write_bytes(data[: len(data) // 2])
    with pytest.raises(BagFormatError, match='recover'):
        topic_types(path)


def _what_a_crash_leaves(path, into):
    """Copy the bag's file as it is on disk now (the writer still open) and recover the copy."""
    into.mkdir()
    (into / 'copy_0.mcap').write_bytes((path / f'{path.name}_0.mcap').read_bytes())
    return recover(into, into.with_name(into.name + '_recovered'))[1]


@pytest.mark.parametrize('max_chunk_duration_s, on_disk', [(0.05, 2), (0.0, 0)])
def test_a_chunk_open_longer_than_its_duration_is_written_on_the_next_write(
    tmp_path, max_chunk_duration_s, on_disk
):
    writer = BagWriter(tmp_path / 'open', max_chunk_duration_s=max_chunk_duration_s)
    writer.add_topic(CLOCK, 'rosgraph_msgs/msg/Clock')
    writer.write(CLOCK, serialize_message(Clock()), 1)
    assert _what_a_crash_leaves(tmp_path / 'open', tmp_path / 'early') == 0  # 1 MB chunks
    time.sleep(0.1)
    writer.write(CLOCK, serialize_message(Clock()), 2)  # closes the chunk (if timed), with it
    assert _what_a_crash_leaves(tmp_path / 'open', tmp_path / 'late') == on_disk
    writer.close()
    assert len(list(read_messages(tmp_path / 'open'))) == 2


def test_a_quiet_topic_does_not_keep_its_chunk_open_when_the_owner_asks(tmp_path):
    writer = BagWriter(tmp_path / 'quiet', max_chunk_duration_s=0.05)
    writer.add_topic(CLOCK, 'rosgraph_msgs/msg/Clock')
    assert not writer.close_chunk_if_due()  # nothing to write
    writer.write(CLOCK, serialize_message(Clock()), 1)
    assert not writer.close_chunk_if_due()  # not yet due
    time.sleep(0.1)
    assert writer.close_chunk_if_due()  # e.g. from the recorder's timer: no write needed
    assert _what_a_crash_leaves(tmp_path / 'quiet', tmp_path / 'copy') == 1
    writer.close()
    assert len(list(read_messages(tmp_path / 'quiet'))) == 1


def test_a_negative_chunk_duration_is_refused(tmp_path):
    with pytest.raises(BagArgumentError, match='limits >= 0'):
        BagWriter(tmp_path / 'x', max_chunk_duration_s=-1.0)


def _joint_states(writer, count):
    for k in range(count):
        message = joint_state_msg(['j1'], [float(k)], [0.0], [0.0])
        writer.write(JOINT_STATES, serialize_message(message), k)


def test_a_slow_fsync_does_not_hold_the_writer_up(tmp_path, monkeypatch):
    import ftde_msgs_py.bag.writer as bag_module

    real_fsync, gate, syncing = bag_module.os.fsync, threading.Event(), threading.Event()

    def slow_disk(fd):
        if '/slow/' in os.readlink(f'/proc/self/fd/{fd}'):  # not the recovered copy's
            syncing.set()
            assert gate.wait(30.0), 'the test never let the disk finish'
        real_fsync(fd)

    monkeypatch.setattr(bag_module.os, 'fsync', slow_disk)
    writer = BagWriter(tmp_path / 'slow', chunk_size=4096)
    writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
    _joint_states(writer, 200)  # a chunk is full: its fsync begins, and does not end
    assert syncing.wait(10.0)
    _joint_states(writer, 2000)  # many more chunks, written while that fsync still waits
    assert not gate.is_set()
    assert _what_a_crash_leaves(tmp_path / 'slow', tmp_path / 'crashed') > 1000  # in the file
    gate.set()
    writer.close()  # waits for the fsyncs, and fsyncs once more
    assert len(list(read_messages(tmp_path / 'slow'))) == 2200
    assert writer.slowest_sync_s > 0.0


def test_an_fsync_that_fails_is_an_error_of_the_next_write(tmp_path, monkeypatch):
    import ftde_msgs_py.bag.writer as bag_module

    def failing_disk(fd):
        raise OSError(5, 'Input/output error')

    monkeypatch.setattr(bag_module.os, 'fsync', failing_disk)
    writer = BagWriter(tmp_path / 'eio', chunk_size=4096)
    writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
    with pytest.raises(BagIOError, match='Input/output error'):
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:  # until the fsync thread has failed
            _joint_states(writer, 50)
    with pytest.raises(BagError, match='Input/output error'):
        writer.close()
