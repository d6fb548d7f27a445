# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The recorder as a process: records what is published, closes the bag on SIGTERM and SIGINT.

Also: a SIGKILL loses at most the last second, remapped topics keep their remapped names,
messages DDS reports lost are reported, a publisher started after "recorder ready" loses
nothing once matched.
"""

import ast
import re
import signal
import subprocess
import sys
import time
from typing import Optional

import pytest
import rclpy.executors
import rclpy.node
import yaml
from mcap.reader import make_reader
from rclpy.context import Context
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState

from ftde_control.nodes.recorder import NO_PUBLISHER_WARNING_S
from ftde_control.processes import find_executable
from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.qos import RECORDER_QOS, STATE_QOS
from ftde_msgs_py.topics import CLOCK, JOINT_STATES

#: s of scheduling slack of a loaded 2-core machine (make test-under-load)
SCHEDULING_SLACK_S = 0.2
#: s given to the recorder's side of a discovery this process's side has seen (loaded machine)
DISCOVERY_SLACK_S = 1.0


@pytest.mark.parametrize('signum', [signal.SIGTERM, signal.SIGINT])
def test_records_and_closes_cleanly_on_signal(
    tmp_path, signum, spin_until, domain_id, node_process
):
    bag = tmp_path / 'bag'
    recorder = node_process('ftde_control', 'recorder', f'output:={bag}')
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.node.Node('publisher', context=context)
    publisher = node.create_publisher(
        JointState, JOINT_STATES, RECORDER_QOS
    )  # deep: the test bursts
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() >= 1, 15.0), (
            'recorder never subscribed'
        )
        for k in range(200):
            publisher.publish(
                joint_state_msg(['j1'], [k * 1e-3], [0.0], [0.0], seconds_to_time(k * 1e-3))
            )
        spin_until(executor, lambda: False, 0.5)  # let the messages arrive
        returncode = recorder.stop(signum, timeout=15.0, strict=True)
    finally:
        _clean_up(recorder, node, context)
    assert returncode == 0, recorder.log
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert metadata['topics_with_message_count'][0]['message_count'] == 200
    with AnyReader([bag]) as reader:
        positions = [
            reader.deserialize(raw, c.msgtype).position[0] for c, _, raw in reader.messages()
        ]
    assert positions == pytest.approx([k * 1e-3 for k in range(200)])


def test_unwritable_output_is_a_clear_error(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    result = subprocess.run(
        [
            find_executable('ftde_control', 'recorder'),
            '--ros-args',
            '-p',
            f'output:={blocker / "bag"}',
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 1
    assert 'cannot create bag' in result.stderr and 'Traceback' not in result.stderr


def test_an_output_name_too_long_for_the_file_system_is_one_clear_line(tmp_path):
    result = subprocess.run(
        [
            find_executable('ftde_control', 'recorder'),
            '--ros-args',
            '-p',
            f'output:={tmp_path / ("x" * 300)}',  # beyond NAME_MAX (255 bytes)
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 1, result.stderr
    assert 'Traceback' not in result.stderr, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith('recorder: ')]
    assert len(errors) == 1 and 'File name too long' in errors[0], result.stderr


def test_a_parameter_of_the_wrong_type_is_a_clear_error(tmp_path):
    result = subprocess.run(
        [
            find_executable('ftde_control', 'recorder'),
            '--ros-args',
            '-p',
            f'output:={tmp_path / "bag"}',
            '-p',
            'chunk_size:=big',
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2
    assert "parameter 'chunk_size' expects an int, got a string: 'big'" in result.stderr
    assert 'Traceback' not in result.stderr and not (tmp_path / 'bag').exists()


def _clean_up(recorder, node, context) -> None:
    """Destroy the test's node and context; kill the recorder if it still runs."""
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    if recorder is not None:
        recorder.kill()


def _start_recorder(node_process, bag, *ros_arguments):
    """Start the recorder and wait until it is ready (its stdout lines kept; the log has both)."""
    recorder = node_process(
        'ftde_control',
        'recorder',
        f'output:={bag}',
        ros_arguments=ros_arguments,
        keep_lines=True,
    )
    recorder.wait_for_line('recorder ready', 60.0)
    return recorder


def test_a_killed_recorder_loses_at_most_the_last_second(
    tmp_path, spin_until, domain_id, node_process
):
    """SIGKILL after 3 s of 1 kHz joint states: `ftde bag recover` returns all but the end."""
    bag = tmp_path / 'bag'
    recorder = _start_recorder(node_process, bag, '-p', f'topics:=["{JOINT_STATES}"]')
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.node.Node('arm', context=context)
    publisher = node.create_publisher(JointState, JOINT_STATES, STATE_QOS)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    published = []  # wall time of each message k (its position is k ms)
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() >= 1, 15.0)
        spin_until(executor, lambda: False, 0.5)  # the reader's side matches a little later
        start = time.monotonic()
        while time.monotonic() - start < 3.0:
            k = len(published)
            publisher.publish(joint_state_msg(['j1'], [k * 1e-3], stamp=seconds_to_time(k * 1e-3)))
            published.append(time.monotonic())
            time.sleep(max(0.0, start + (k + 1) * 1e-3 - time.monotonic()))
        recorder.send_signal(signal.SIGKILL)
        killed = time.monotonic()
        recorder.wait(15)
    finally:
        _clean_up(recorder, node, context)
    result = subprocess.run(
        [find_executable('ftde_control', 'ftde'), 'bag', 'recover', str(bag)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    recovered = [
        deserialize_message(data, JointState).position[0]
        for _topic, _type, _time, data in read_messages(tmp_path / 'bag_recovered')
    ]
    # the last chunk (max_chunk_duration 1 s) is lost, and what a recorder on a busy machine
    # had not yet taken from DDS (beside two CPU hogs and a demo loop: 1.05 s in all, once)
    older_than_a_second = sum(1 for t in published if t < killed - 1.0 - SCHEDULING_SLACK_S)
    assert len(recovered) >= older_than_a_second, (len(recovered), len(published))
    assert recovered == pytest.approx([k * 1e-3 for k in range(len(recovered))])  # a prefix


def test_remapped_topics_are_recorded_by_their_remapped_names(
    tmp_path, spin_until, domain_id, node_process
):
    """``-r /joint_states:=/my_arm/joint_states`` as for the controller; silent topics warned."""
    bag = tmp_path / 'bag'
    remapped = '/my_arm/joint_states'
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.node.Node('driver', context=context)
    publisher = node.create_publisher(JointState, remapped, STATE_QOS)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    recorder = None
    try:
        recorder = _start_recorder(
            node_process,
            bag,
            '-r',
            f'{JOINT_STATES}:={remapped}',
            '-p',
            f'topics:=["{JOINT_STATES}", "{CLOCK}"]',
        )
        assert spin_until(executor, lambda: publisher.get_subscription_count() >= 1, 15.0), (
            f'the recorder never subscribed to {remapped}'
        )
        matched_at = time.time()  # the wall clock, as the recorder's log stamps
        spin_until(executor, lambda: False, 0.5)
        for k in range(100):
            publisher.publish(joint_state_msg(['j1'], [k * 1e-3]))
        # past NO_PUBLISHER_WARNING_S and a few discovery rounds more: /clock has no publisher
        spin_until(executor, lambda: False, NO_PUBLISHER_WARNING_S + 1.5)
        returncode = recorder.stop(signal.SIGINT, timeout=15.0, strict=True)
    finally:
        _clean_up(recorder, node, context)
    stderr = recorder.log
    assert returncode == 0, stderr
    assert f'recorder matched {remapped}' in '\n'.join(recorder.lines)
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {
        t['topic_metadata']['name']: t['message_count']
        for t in metadata['topics_with_message_count']
    }
    assert counts == {remapped: 100, CLOCK: 0}
    assert len(list(read_messages(bag, [remapped]))) == 100
    warnings = [line for line in stderr.splitlines() if 'no publisher of' in line]
    assert [line for line in warnings if f'no publisher of {CLOCK} after' in line], stderr
    # The remapped topic had a publisher, so it is not warned of, unless discovery took the
    # warning's time: beside make test-under-load's load the recorder once warned of it 2.9 s
    # after it started, when its publisher was created after the recorder. It is created
    # first now, and the check holds when this process saw the match a second within the time
    # (the recorder's side of the same discovery is given that second)
    started_at = float(re.search(r'\[(\d+\.\d+)\] \[recorder\]: recording', stderr).group(1))
    if matched_at - started_at < NO_PUBLISHER_WARNING_S - DISCOVERY_SLACK_S:
        assert len(warnings) == 1, (matched_at - started_at, stderr)
    else:
        print(f'matched {matched_at - started_at:.2f} s after the recorder started: {warnings}')


def test_messages_lost_before_they_reach_the_recorder_are_reported(
    tmp_path, spin_until, domain_id, node_process
):
    """A writer that keeps only its newest sample, and a stalled recorder: the loss is told.

    DDS reports each sample the writer dropped before the reader had it (a message-lost
    event); the recorder warns by topic and sums them up on exit, so that a bag with a hole
    says so. What it recorded and what it reports lost add up to what was published.
    """
    bag = tmp_path / 'bag'
    recorder = _start_recorder(node_process, bag, '-p', f'topics:=["{JOINT_STATES}"]')
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.node.Node('newest_only', context=context)
    newest_only = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE
    )
    publisher = node.create_publisher(JointState, JOINT_STATES, newest_only)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    published = 5000  # more than any transport's queue toward a reader that takes nothing
    try:
        assert spin_until(executor, lambda: publisher.get_subscription_count() >= 1, 15.0)
        spin_until(executor, lambda: False, 0.5)  # the reader's side matches a little later
        recorder.send_signal(signal.SIGSTOP)
        for k in range(published):
            publisher.publish(joint_state_msg(['j1'], [k * 1e-3], stamp=seconds_to_time(k * 1e-3)))
        recorder.send_signal(signal.SIGCONT)
        spin_until(executor, lambda: False, 0.5)
        # one more: the reader, seeing its sequence number, asks at once for those between,
        # and the writer answers that they are gone (else it tells at its next heartbeat)
        publisher.publish(joint_state_msg(['j1'], [0.0], stamp=seconds_to_time(published * 1e-3)))
        published += 1
        spin_until(executor, lambda: False, 2.0)
        returncode = recorder.stop(signal.SIGINT, timeout=30.0, strict=True)
    finally:
        _clean_up(recorder, node, context)
    stderr = recorder.log
    assert returncode == 0, stderr
    summary = re.search(r'recorder: lost before they were recorded: (\{.*\})', stderr)
    assert summary is not None, stderr
    lost = ast.literal_eval(summary.group(1))
    recorded = sum(1 for _ in read_messages(bag))
    assert set(lost) == {JOINT_STATES} and lost[JOINT_STATES] > 0, stderr
    assert recorded + lost[JOINT_STATES] == published, (recorded, lost)
    assert f'messages on {JOINT_STATES} were lost before the recorder had them' in stderr


#: s the depth-10 publisher of the start-up test publishes at 1 kHz, beside the CPU-bound load
FIRST_MESSAGES_S = 3.0
#: CPU-bound processes beside it: one core busy of two, as in issue 25's 2.1 s stall
BUSY_LOOPS = 1
#: a CPU-bound process for ``seconds`` (argv[1])
BUSY_LOOP = (
    'import sys, time\n'
    'end = time.monotonic() + float(sys.argv[1])\n'
    'while time.monotonic() < end:\n'
    '    pass\n'
)


def test_a_keep_last_publisher_started_after_ready_loses_nothing_once_matched(
    tmp_path, domain_id, node_process
):
    """A 1 kHz KEEP_LAST(10) publisher (as joint_state_broadcaster's), beside a busy loop.

    Started after "recorder ready": every message it publishes once the recorder and it have
    matched each other (its subscription count, the recorder's "recorder matched" line) is in
    the bag, read back with the mcap library. Such a writer keeps its last 10 samples only: a
    recorder that stalled after the match (issue 25: up to 2 s beside a CPU-bound process)
    had its first messages dropped, and told it as lost. What is published before the match
    goes to no reader at all, the recorder's or any other's.
    """
    bag = tmp_path / 'bag'
    recorder = _start_recorder(node_process, bag, '-p', f'topics:=["{JOINT_STATES}"]')
    load = [
        subprocess.Popen([sys.executable, '-c', BUSY_LOOP, str(FIRST_MESSAGES_S + 2.0)])
        for _ in range(BUSY_LOOPS)
    ]
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.node.Node('joint_state_broadcaster', context=context)
    broadcaster_qos = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE
    )
    publisher = node.create_publisher(JointState, JOINT_STATES, broadcaster_qos)
    first_matched: Optional[int] = None  # the first message published once both had matched
    published = 0
    try:
        start = time.monotonic()
        while time.monotonic() - start < FIRST_MESSAGES_S:
            if first_matched is None and publisher.get_subscription_count() >= 1:
                if any(line.startswith('recorder matched') for line in recorder.lines):
                    first_matched = published
            publisher.publish(joint_state_msg(['j1'], [float(published)]))
            published += 1
            time.sleep(max(0.0, start + published * 1e-3 - time.monotonic()))
        time.sleep(0.5)  # the last ones on their way
        returncode = recorder.stop(signal.SIGINT, timeout=30.0, strict=True)
    finally:
        for process in load:
            process.kill()
            process.wait()
        _clean_up(recorder, node, context)
    assert returncode == 0, recorder.log
    assert first_matched is not None, f'no match within {FIRST_MESSAGES_S} s: {recorder.log}'
    with open(next(bag.glob('*.mcap')), 'rb') as stream:
        recorded = [
            round(deserialize_message(message.data, JointState).position[0])
            for _schema, _channel, message in make_reader(stream).iter_messages()
        ]
    print(f'{published} published, matched at message {first_matched}, recorded {len(recorded)}')
    assert recorded == list(range(recorded[0], published)), recorded[:20]  # in order, no hole
    assert recorded[0] <= first_matched, (recorded[0], first_matched)
    # DDS may report as lost what the writer sent between its match and the reader's (the
    # writer matches first): those come before the first recorded one, none after it
    reported = re.search(r"lost before they were recorded: \{'[^']+': (\d+)\}", recorder.log)
    lost = int(reported.group(1)) if reported else 0
    assert lost <= recorded[0], (lost, recorded[0], recorder.log)
