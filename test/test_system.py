# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The three nodes as separate processes over real DDS, as `ftde demo` runs them."""

import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.processes import find_executable
from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.topics import (
    CONTROLLER_STATE_RESOLVED,
    EFFORT_COMMANDS,
    GROUND_TRUTH_RESOLVED,
    JOINT_STATES,
)
from ftde_sim.demo import run_demo


def _joint_states(bag: Path) -> np.ndarray:
    rows = []
    for _topic, _type, _time, data in read_messages(bag, [JOINT_STATES]):
        msg = deserialize_message(data, JointState)
        rows.append(
            [msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, *msg.position, *msg.velocity]
        )
    return np.unique(np.array(rows), axis=0)


def _last_message(bag: Path, topic: str) -> Float64MultiArray:
    *_, (_topic, _type, _time, data) = read_messages(bag, [topic])
    return deserialize_message(data, Float64MultiArray)


@pytest.fixture(scope='module')
def pybullet_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp('demo')
    return [
        run_demo(base / f'run{i}', backend='pybullet', duration=1.0, show_progress=False)
        for i in (1, 2)
    ], base


def test_full_loop_converges_on_pybullet_and_every_process_exits_cleanly(pybullet_runs):
    (summary, _), base = pybullet_runs
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}
    assert summary['samples'] == 1000 and summary['recording_complete']
    assert summary['metrics']['response_time_s'] < 0.3
    # the demo stops the controller when the simulation ends, before the arm falls silent: its
    # only stop is the signal's, not a "feedback lost" ERROR at the end of every run
    log = (base / 'run1' / 'controller.log').read_text()
    assert 'ERROR' not in log and 'stopped by a signal' in log, log
    # the controller stopped last on its zero torque, acknowledged: the bag's last command
    last_command = _last_message(base / 'run1' / 'bag', EFFORT_COMMANDS)
    assert not any(last_command.data), last_command


def test_lockstep_runs_are_reproducible(pybullet_runs):
    _, base = pybullet_runs
    first, second = _joint_states(base / 'run1' / 'bag'), _joint_states(base / 'run2' / 'bag')
    assert first.shape[0] == 1001  # t = 0 … 1 s at 1 kHz
    np.testing.assert_array_equal(first, second)


def test_demo_bag_reads_in_rosbags_with_counts_of_metadata(pybullet_runs):
    _, base = pybullet_runs
    bag = base / 'run1' / 'bag'
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {
        t['topic_metadata']['name']: t['message_count']
        for t in metadata['topics_with_message_count']
    }
    # one command and one controller state per simulation step: exactly 1000 + the first at t = 0;
    # once the simulation has ended, the controller's safe stop (feedback lost, then SIGINT)
    # publishes zero torques, which the recorder still sees
    assert counts[CONTROLLER_STATE_RESOLVED] == 1001 <= counts[EFFORT_COMMANDS]
    assert counts[GROUND_TRUTH_RESOLVED] == 1000
    decoded = {}
    commands = []
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            decoded[connection.topic] = decoded.get(connection.topic, 0) + 1
            if connection.topic == EFFORT_COMMANDS:
                commands.append(list(msg.data))
    assert decoded == counts
    assert all(any(c) for c in commands[:1001]) and all(not any(c) for c in commands[1001:])


def test_analytic_backend_over_dds_matches_the_offline_reproduction(tmp_path):
    """Lockstep over DDS is the same sampled-data loop as `ftde reproduce`: same numbers."""
    from ftde_control.analysis import compute_metrics, simulate
    from ftde_control.core import make_controller, paper_reference
    from ftde_sim.plants import paper_two_link_plant

    summary = run_demo(tmp_path / 'analytic', backend='analytic', duration=1.0, show_progress=False)
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}
    offline = compute_metrics(
        simulate(make_controller('ft_tde_ob', 2), paper_two_link_plant(), paper_reference(2), 0.999)
    )
    assert summary['metrics']['response_time_s'] == offline['response_time_s']
    np.testing.assert_allclose(
        summary['metrics']['peak_torque_nm'], offline['peak_torque_nm'], rtol=1e-9
    )


def test_controller_refuses_bad_parameters_at_startup():
    result = subprocess.run(
        [find_executable('ftde_control', 'controller'), '--ros-args', '-p', 'ft.xi:=1.5'],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2
    assert "parameter 'ft.xi' (double) = 1.5: must be < 1.0" in result.stderr
    assert 'Traceback' not in result.stderr


def test_arm_sim_refuses_unknown_backend():
    result = subprocess.run(
        [find_executable('ftde_sim', 'arm_sim'), '--ros-args', '-p', 'backend:=mujoco'],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2 and 'backend' in result.stderr


def test_realtime_mode_runs_at_wall_clock_rate_and_converges(tmp_path):
    # Realtime on a shared 2-core machine is timing-dependent: the arm steps on the wall clock
    # whether or not a command came in time. With the EventsExecutor in arm_sim and controller,
    # 2 s runs answered 86-98 % of the steps with RMS errors of 5e-5 to 2e-4 rad (6 runs); with
    # the default executor 3 runs in 5 took over 2 s to converge, at RMS 1e-3 to 1e-2 rad
    # (benchmarks/bench_realtime.py). An arm left alone drifts by ~0.7 rad RMS; lockstep gets 4e-5.
    summary = run_demo(
        tmp_path / 'realtime',
        backend='analytic',
        duration=2.0,
        mode='realtime',
        show_progress=False,
    )
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}
    assert summary['wall_s'] >= 2.0  # simulated seconds take at least real ones
    metrics = summary['metrics']
    assert metrics['response_time_s'] is not None and metrics['response_time_s'] < 0.3, metrics
    assert max(metrics['rms_error_rad']) < 2e-3, metrics


def test_picked_domain_is_claimed_and_free(monkeypatch):
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    from ftde_control import processes
    from ftde_msgs_py import domains

    claim = processes.pick_domain_id(listen_s=0.3)
    domain = claim.domain_id
    assert 1 <= domain <= 101 and claim.held
    with pytest.raises(domains.DomainClaimError):  # no other ftde process can take it now
        domains.claim_domain_id(candidates=[domain])
    claim.release()
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    squatter = Node('squatter', context=context)  # a ROS system that claims nothing
    try:
        time.sleep(0.3)
        real_claim = domains.claim_domain_id
        # every claim lands on the squatted domain
        monkeypatch.setattr(
            processes, 'claim_domain_id', lambda exclude=(): real_claim(candidates=[domain])
        )
        # a probe stops listening as soon as it sees a node: a long listen_s costs nothing here,
        # and a busy machine took more than 1 s to discover the squatter
        with pytest.raises(processes.ProcessError, match='no free'):
            processes.pick_domain_id(candidates=2, listen_s=10.0)
    finally:
        squatter.destroy_node()
        rclpy.try_shutdown(context=context)
