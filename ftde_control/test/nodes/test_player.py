# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The player as a process: record → play → record keeps every message, also of foreign bags."""

import os
import signal
import subprocess
import time
from pathlib import Path

from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from ftde_control.processes import find_executable
from ftde_msgs_py.bag import BagWriter, read_messages
from ftde_msgs_py.conversions import (
    joint_state_msg,
    labelled_array_msg,
    seconds_to_time,
    torque_msg,
)
from ftde_msgs_py.topics import CLOCK, CONTROLLER_STATE_RESOLVED, EFFORT_COMMANDS, JOINT_STATES

TOPICS = [JOINT_STATES, EFFORT_COMMANDS, CONTROLLER_STATE_RESOLVED]


def _own_bag(path: Path, steps: int = 300) -> Path:
    with BagWriter(path) as writer:
        writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
        writer.add_topic(EFFORT_COMMANDS, 'std_msgs/msg/Float64MultiArray')
        writer.add_topic(CONTROLLER_STATE_RESOLVED, 'std_msgs/msg/Float64MultiArray')
        for k in range(steps):
            t, stamp = k * 1e-3, seconds_to_time(k * 1e-3)
            base = 1_000_000_000 + k * 1_000_000
            writer.write(
                JOINT_STATES,
                serialize_message(
                    joint_state_msg(
                        ['joint1', 'joint2'], [t, -t], [1.0, -1.0], [0.1 * k, 0.0], stamp
                    )
                ),
                base,
            )
            writer.write(
                EFFORT_COMMANDS,
                serialize_message(torque_msg([0.1 * k, 0.0])),
                base + 10,
            )
            writer.write(
                CONTROLLER_STATE_RESOLVED,
                serialize_message(labelled_array_msg(['t', 'x'], [t, 2 * t])),
                base + 20,
            )
    return path


def _foreign_bag(path: Path, steps: int = 300) -> Path:
    """Write a rosbag2 MCAP bag with the rosbags library, not with ftde."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    JointState = typestore.types['sensor_msgs/msg/JointState']
    Header = typestore.types['std_msgs/msg/Header']
    Time = typestore.types['builtin_interfaces/msg/Time']
    import numpy as np

    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection(
            JOINT_STATES, JointState.__msgtype__, typestore=typestore
        )
        for k in range(steps):
            msg = JointState(
                header=Header(stamp=Time(sec=0, nanosec=k * 1_000_000), frame_id=''),
                name=['shoulder', 'elbow'],
                position=np.array([k * 1e-3, 1.0]),
                velocity=np.array([0.5, 0.0]),
                effort=np.array([0.0, 0.0]),
            )
            writer.write(
                connection,
                2_000_000_000 + k * 1_000_000,
                typestore.serialize_cdr(msg, JointState.__msgtype__),
            )
    return path


def _record_playback(tmp_path: Path, source: Path, topics, node_process, rate: float = 2.0):
    env = {**os.environ, 'ROS_DOMAIN_ID': str(node_process.domain)}
    copy = tmp_path / 'replayed'
    recorder = node_process(
        'ftde_control',
        'recorder',
        f'output:={copy}',
        f'topics:={topics!r}'.replace("'", '"'),
        keep_lines=True,
    )
    try:
        recorder.wait_for_line('recorder ready', 60.0)
        player = subprocess.run(
            [
                find_executable('ftde_control', 'player'),
                '--ros-args',
                '-p',
                f'bag:={source}',
                '-p',
                f'rate:={rate}',
                '-p',
                'wait_for_subscribers:=1',
            ],
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert player.returncode == 0, player.stderr
        time.sleep(0.5)
    finally:
        returncode = recorder.stop(signal.SIGINT, timeout=15.0, strict=True)
    assert returncode == 0, recorder.log
    return copy, player.stdout


def _by_topic(bag, topics):
    messages = {}
    for topic, _type, _time, data in read_messages(bag, topics):
        messages.setdefault(topic, []).append(data)
    return messages


def test_record_play_record_gives_the_same_messages(tmp_path, node_process):
    source = _own_bag(tmp_path / 'source')
    copy, output = _record_playback(tmp_path, source, TOPICS + [CLOCK], node_process)
    assert 'player done: 900 messages' in output
    original, replayed = _by_topic(source, TOPICS), _by_topic(copy, TOPICS)
    assert {t: len(m) for t, m in replayed.items()} == {t: 300 for t in TOPICS}
    assert replayed == original  # byte for byte, in order
    clock = list(read_messages(copy, [CLOCK]))
    assert len(clock) == 900  # one /clock per replayed time stamp


def test_plays_a_bag_written_by_another_library(tmp_path, node_process):
    source = _foreign_bag(tmp_path / 'foreign')
    copy, _ = _record_playback(tmp_path, source, [JOINT_STATES], node_process)
    assert _by_topic(copy, [JOINT_STATES]) == _by_topic(source, [JOINT_STATES])


def test_start_offset_and_topic_selection(tmp_path, domain_id):
    source = _own_bag(tmp_path / 'source')
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain_id)}
    result = subprocess.run(
        [
            find_executable('ftde_control', 'player'),
            '--ros-args',
            '-p',
            f'bag:={source}',
            '-p',
            'start_offset:=0.2',
            '-p',
            f'topics:=["{JOINT_STATES}"]',
            '-p',
            'rate:=10.0',
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert 'player done: 100 messages' in result.stdout  # the last 0.1 s of 0.3 s, one topic


def test_missing_bag_is_a_clear_error(tmp_path):
    result = subprocess.run(
        [
            find_executable('ftde_control', 'player'),
            '--ros-args',
            '-p',
            f'bag:={tmp_path / "nothing"}',
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2 and 'no bag at' in result.stderr


def test_no_bag_is_an_error_naming_the_parameter_not_a_replay_of_the_current_folder(
    tmp_path, domain_id
):
    # the current folder is a bag: without the bag parameter the player used to play it
    # (str(Path('')) is '.'); bag is now a required parameter
    here = _own_bag(tmp_path / 'here', steps=10)
    result = subprocess.run(
        [find_executable('ftde_control', 'player')],
        cwd=here,
        env={**os.environ, 'ROS_DOMAIN_ID': str(domain_id)},
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2, result.stdout + result.stderr
    assert "parameter 'bag' (string) is required and not set" in result.stderr
    assert 'player done' not in result.stdout and 'Traceback' not in result.stderr


def test_loop_plays_again_until_stopped(tmp_path, node_process):
    source = _own_bag(tmp_path / 'source', steps=100)  # 0.1 s of messages
    player = node_process(
        'ftde_control',
        'player',
        f'bag:={source}',
        'loop:=true',
        'rate:=1.0',
        keep_lines=True,
    )
    # from when it plays: a busy machine took more than 1.5 s to start the player
    player.wait_for_line('player ready', 60.0)
    time.sleep(1.5)
    assert player.stop(signal.SIGINT, timeout=15.0, strict=True) == 0, player.log
    played = int(player.wait_for_line('player done: ', 0.0).split('player done: ')[1].split()[0])
    assert played > 3 * 300  # several passes over the 300 messages


#: a topic whose message type is installed nowhere
UNKNOWN_TOPIC, UNKNOWN_TYPE = '/camera/thing', 'no_such_pkg/msg/Thing'


def _bag_with_an_uninstalled_type(path: Path, steps: int = 50) -> Path:
    """Joint states and a topic of a type only the bag knows (written with rosbags)."""
    from rosbags.typesys import get_types_from_msg

    typestore = get_typestore(Stores.ROS2_JAZZY)
    typestore.register(get_types_from_msg('float64 value\n', UNKNOWN_TYPE))
    Thing = typestore.types[UNKNOWN_TYPE]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        states = writer.add_connection(
            JOINT_STATES, 'sensor_msgs/msg/JointState', typestore=typestore
        )
        things = writer.add_connection(UNKNOWN_TOPIC, UNKNOWN_TYPE, typestore=typestore)
        for k in range(steps):
            stamp = seconds_to_time(k * 1e-3)
            state = joint_state_msg(['shoulder'], [k * 1e-3], [0.0], [0.0], stamp)
            writer.write(states, 1_000_000_000 + k * 1_000_000, serialize_message(state))
            writer.write(
                things,
                1_000_000_000 + k * 1_000_000 + 10,
                typestore.serialize_cdr(Thing(value=float(k)), UNKNOWN_TYPE),
            )
    return path


def _play(source: Path, domain: int, *parameters: str):
    arguments = [find_executable('ftde_control', 'player'), '--ros-args', '-p', f'bag:={source}']
    for parameter in ('rate:=10.0', *parameters):
        arguments += ['-p', parameter]
    return subprocess.run(
        arguments,
        env={**os.environ, 'ROS_DOMAIN_ID': str(domain)},
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_a_topic_of_an_uninstalled_type_is_left_out_with_a_warning(tmp_path, domain_id):
    """Without ``topics``: the rest of the bag plays; the warning names the topic and type."""
    result = _play(_bag_with_an_uninstalled_type(tmp_path / 'bag'), domain_id)
    assert result.returncode == 0, result.stderr
    assert 'player done: 50 messages' in result.stdout  # the joint states only
    warning = next(line for line in result.stderr.splitlines() if UNKNOWN_TOPIC in line)
    assert 'WARN' in warning and UNKNOWN_TYPE in warning and 'not installed' in warning


def test_a_selected_topic_of_an_uninstalled_type_is_an_error_naming_it(tmp_path, domain_id):
    source = _bag_with_an_uninstalled_type(tmp_path / 'bag')
    result = _play(source, domain_id, f'topics:=["{JOINT_STATES}", "{UNKNOWN_TOPIC}"]')
    assert result.returncode == 2, result.stdout + result.stderr
    assert f'player: cannot play {UNKNOWN_TOPIC}: message type {UNKNOWN_TYPE}' in result.stderr
    assert 'Traceback' not in result.stderr and 'player done' not in result.stdout


def test_a_selected_topic_the_bag_lacks_is_named_in_a_warning(tmp_path, domain_id):
    source = _own_bag(tmp_path / 'source', steps=20)
    result = _play(source, domain_id, f'topics:=["{JOINT_STATES}", "/not/recorded"]')
    assert result.returncode == 0, result.stderr
    assert 'player done: 20 messages' in result.stdout
    warning = next(line for line in result.stderr.splitlines() if '/not/recorded' in line)
    assert 'WARN' in warning and 'no messages on' in warning
    # none of the selected topics in the bag: nothing to play is an error
    result = _play(source, domain_id, 'topics:=["/not/recorded"]')
    assert result.returncode == 2 and 'has none of the topics' in result.stderr
    assert 'Traceback' not in result.stderr
