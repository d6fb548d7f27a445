# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""`ftde analyze`, `ftde rerun` and `ftde bag recover` as a user runs them, on real bags."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
import rclpy.executors
import rclpy.node
import yaml
from mcap.reader import make_reader
from rclpy.context import Context
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState

from ftde_msgs_py.bag import BagWriter, read_messages
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.qos import RECORDER_QOS
from ftde_msgs_py.topics import (
    CONTROLLER_STATE_RESOLVED,
    EFFORT_COMMANDS,
    GROUND_TRUTH_RESOLVED,
    JOINT_STATES,
)

REPO = Path(__file__).resolve().parents[3]
SAMPLE = REPO / 'bags' / 'paper_pybullet_1s'
BIN = Path(sys.executable).parent


def ftde(*args, timeout=120):
    return subprocess.run(
        [str(BIN / 'ftde'), *map(str, args)], capture_output=True, text=True, timeout=timeout
    )


def test_sample_bag_is_small_and_readable_by_independent_readers():
    size = sum(f.stat().st_size for f in SAMPLE.iterdir())
    assert size < 400_000
    info = yaml.safe_load((SAMPLE / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    with AnyReader([SAMPLE]) as reader:
        assert reader.message_count == info['message_count']
        assert reader.start_time == info['starting_time']['nanoseconds_since_epoch']
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
    with open(SAMPLE / 'paper_pybullet_1s_0.mcap', 'rb') as stream:
        statistics = make_reader(stream).get_summary().statistics
    assert statistics.message_count == info['message_count']


def test_analyze_the_sample_bag(tmp_path):
    result = ftde(
        'analyze',
        SAMPLE,
        '--out',
        tmp_path,
        '--params',
        REPO / 'config' / 'controller_pybullet.yaml',
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / 'metrics.json').read_text())
    assert metrics['response_time_s'] < 0.3
    assert 0.0 < metrics['dissipation_ratio'] < 1.0
    assert (tmp_path / 'overview.png').is_file() and (tmp_path / 'error_joint1.png').is_file()


def test_analyze_without_parameters_reports_windows_the_1s_bag_cannot_fill(tmp_path):
    """1 s long: one sample at t >= 1 s is no RMS, and none at t >= 2 s no steady error."""
    result = ftde('analyze', SAMPLE, '--out', tmp_path)
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / 'metrics.json').read_text())
    assert metrics['rms_error_rad'] is None and metrics['steady_max_abs_error_rad'] is None
    assert metrics['response_time_s'] < 0.3 and len(metrics['peak_torque_nm']) == 2
    unavailable = next(line for line in result.stdout.splitlines() if 'unavailable' in line)
    assert 'rms_error_rad' in unavailable and 'steady_max_abs_error_rad' in unavailable
    assert '1 sample' in unavailable  # says why


def test_analyze_takes_the_l2_gains_from_the_parameter_file(tmp_path):
    """γ, λ1, λ2 and the law's gains define z and V of the L2 ratio: the file's, not defaults."""
    import numpy as np

    from ftde_control.analysis.bags import load_run
    from ftde_control.analysis.metrics import dissipation_ratio
    from ftde_control.core import FtHinfGains

    params = tmp_path / 'gains.yaml'
    tree = yaml.safe_load((REPO / 'config' / 'controller_pybullet.yaml').read_text())
    tree['controller']['ros__parameters']['ft'] = {
        'gamma': 2.0,
        'lambda1': 1.2,
        'lambda2': 0.5,
        'l0': [1.5, 1.0],
        'l1': [10.0, 30.0],
        'xi': 0.7,
    }
    params.write_text(yaml.safe_dump(tree))
    result = ftde('analyze', SAMPLE, '--out', tmp_path / 'out', '--params', params)
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    record = load_run(SAMPLE, np.array([[12.0, 5.5], [5.5, 5.5]]))
    gains = FtHinfGains(
        2, gamma=2.0, lambda1=1.2, lambda2=0.5, l0=[1.5, 1.0], l1=[10.0, 30.0], xi=0.7
    )
    expected = dissipation_ratio(record, gains)
    assert metrics['dissipation_ratio'] == pytest.approx(expected, rel=1e-12)
    assert expected != pytest.approx(dissipation_ratio(record, FtHinfGains(2)), rel=0.1)


def test_analyze_a_real_arm_bag_without_ground_truth(tmp_path):
    """Only joint states, commands and controller state: metrics that need truth are unavailable."""
    bag = tmp_path / 'arm'
    with BagWriter(bag) as writer:
        for topic, _type, log_time, data in read_messages(
            SAMPLE, [JOINT_STATES, EFFORT_COMMANDS, CONTROLLER_STATE_RESOLVED]
        ):
            writer.add_topic(topic, _type)
            writer.write(topic, data, log_time)
    result = ftde(
        'analyze',
        bag,
        '--out',
        tmp_path / 'out',
        '--params',
        REPO / 'config' / 'controller_pybullet.yaml',
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    assert metrics['dissipation_ratio'] is None and metrics['response_time_s'] < 0.3
    assert 'unavailable in this bag: ' in result.stdout and 'dissipation_ratio' in result.stdout


def test_rerun_with_the_recorded_parameters_reproduces_every_torque(tmp_path):
    result = ftde(
        'rerun', SAMPLE, '--params', REPO / 'config' / 'controller_pybullet.yaml', '--out', tmp_path
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / 'rerun.json').read_text())
    assert summary['samples'] == 1001 and summary['max_abs_difference_nm'] == [0.0, 0.0]
    assert (tmp_path / 'rerun.png').is_file()


def test_rerun_with_other_gains_commands_differently(tmp_path):
    params = tmp_path / 'soft.yaml'
    params.write_text(
        yaml.safe_dump(
            {
                'controller': {
                    'ros__parameters': {
                        'inertia_bar': [12.0, 5.5, 5.5, 5.5],
                        'ft': {'l2': [10.0, 10.0]},
                    }
                }
            }
        )
    )
    result = ftde('rerun', SAMPLE, '--params', params, '--out', tmp_path / 'out')
    assert result.returncode == 0, result.stderr
    assert (
        min(json.loads((tmp_path / 'out' / 'rerun.json').read_text())['max_abs_difference_nm'])
        > 1.0
    )


def test_rerun_refuses_bad_parameters(tmp_path):
    params = tmp_path / 'bad.yaml'
    params.write_text('controller:\n  ros__parameters:\n    ft:\n      xi: 2.0\n')
    result = ftde('rerun', SAMPLE, '--params', params, '--out', tmp_path / 'out')
    assert result.returncode == 2 and 'xi' in result.stderr and 'Traceback' not in result.stderr


def test_bag_without_controller_state_is_a_clear_error(tmp_path):
    bag = tmp_path / 'only_states'
    with BagWriter(bag) as writer:
        writer.add_topic(JOINT_STATES, 'sensor_msgs/msg/JointState')
        writer.write(JOINT_STATES, bytes(64), 0)
    result = ftde('analyze', bag, '--out', tmp_path / 'out')
    assert (
        result.returncode == 1
        and CONTROLLER_STATE_RESOLVED in result.stderr
        and 'Traceback' not in result.stderr
    )


def test_recover_refuses_a_file_that_is_not_a_bag(tmp_path):
    text = tmp_path / 'notes.txt'
    text.write_text('not a bag\n')
    result = ftde('bag', 'recover', text)
    assert result.returncode == 1 and 'Traceback' not in result.stderr
    assert str(text) in result.stderr and 'not an MCAP file' in result.stderr
    assert not (tmp_path / 'notes.txt_recovered').exists()


def test_sigkilled_recorder_bag_is_recovered(tmp_path, domain_id, node_process):
    """A SIGKILLed recorder leaves no summary, no metadata.yaml: recover keeps every whole chunk."""
    domain = domain_id
    bag = tmp_path / 'killed'
    recorder = node_process('ftde_control', 'recorder', f'output:={bag}', 'chunk_size:=4096')
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.node.Node('publisher', context=context)
    publisher = node.create_publisher(JointState, JOINT_STATES, RECORDER_QOS)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        deadline = time.monotonic() + 15
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        settle = time.monotonic() + 0.5  # matching completes on the recorder's side too
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        for k in range(3000):
            publisher.publish(
                joint_state_msg(['j1'], [k * 1e-3], [0.0], [0.0], seconds_to_time(k * 1e-3))
            )
            if k % 100 == 0:
                executor.spin_once(timeout_sec=0.001)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        recorder.stop(signal.SIGKILL, timeout=10.0)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert not (bag / 'metadata.yaml').exists()
    result = ftde('bag', 'recover', bag)
    assert result.returncode == 0, result.stderr
    clean = Path(str(bag) + '_recovered')
    with AnyReader([clean]) as reader:
        positions = [
            reader.deserialize(raw, c.msgtype).position[0] for c, _, raw in reader.messages()
        ]
    assert len(positions) > 2000  # all but the chunk being filled (4 KiB ≈ 40 messages)
    first = round(positions[0] / 1e-3)
    assert positions == pytest.approx(
        [(first + k) * 1e-3 for k in range(len(positions))]
    )  # a gap-free run


def test_analyze_refuses_params_together_with_inertia_bar(tmp_path):
    """--inertia-bar would be ignored next to --params: the two are mutually exclusive."""
    result = ftde(
        'analyze',
        SAMPLE,
        '--out',
        tmp_path,
        '--params',
        REPO / 'config' / 'controller_pybullet.yaml',
        '--inertia-bar',
        '12',
        '5.5',
    )
    assert result.returncode == 2 and 'Traceback' not in result.stderr
    assert 'argument --inertia-bar: not allowed with argument --params' in result.stderr
    assert not (tmp_path / 'metrics.json').exists()


def test_analyze_and_rerun_a_namespaced_run_with_the_topic_options(tmp_path):
    """The sample bag's messages under /arm1/...: the same metrics and torques, given the topics."""
    renamed = {
        topic: f'/arm1{topic}'
        for topic in (CONTROLLER_STATE_RESOLVED, JOINT_STATES, GROUND_TRUTH_RESOLVED)
    }
    bag = tmp_path / 'arm1'
    with BagWriter(bag) as writer:
        for topic, type_name, log_time, data in read_messages(SAMPLE):
            writer.add_topic(renamed.get(topic, topic), type_name)
            writer.write(renamed.get(topic, topic), data, log_time)
    params = ('--params', REPO / 'config' / 'controller_pybullet.yaml')
    result = ftde(
        'analyze',
        bag,
        '--out',
        tmp_path / 'out',
        *params,
        '--state-topic',
        renamed[CONTROLLER_STATE_RESOLVED],
        '--joint-states-topic',
        renamed[JOINT_STATES],
        '--ground-truth-topic',
        renamed[GROUND_TRUTH_RESOLVED],
    )
    assert result.returncode == 0, result.stderr
    expected = ftde('analyze', SAMPLE, '--out', tmp_path / 'expected', *params)
    assert expected.returncode == 0, expected.stderr
    metrics = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    # the L2 ratio needs the joint states' velocities and the ground truth: all three are read
    assert metrics['dissipation_ratio'] is not None
    assert metrics == json.loads((tmp_path / 'expected' / 'metrics.json').read_text())
    # without the options the bag has no controller state where ftde's own runs put it
    result = ftde('analyze', bag, '--out', tmp_path / 'default')
    assert result.returncode == 1 and CONTROLLER_STATE_RESOLVED in result.stderr
    # rerun reads the same two topics of the controller (it needs no ground truth)
    rerun_topics = (
        '--state-topic',
        renamed[CONTROLLER_STATE_RESOLVED],
        '--joint-states-topic',
        renamed[JOINT_STATES],
    )
    result = ftde('rerun', bag, *params, '--out', tmp_path / 'rerun', *rerun_topics)
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / 'rerun' / 'rerun.json').read_text())
    assert summary['samples'] == 1001 and summary['max_abs_difference_nm'] == [0.0, 0.0]
