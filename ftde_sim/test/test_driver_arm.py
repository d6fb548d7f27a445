# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""driver_arm as a process over real DDS: its own clock and rate, names, timeout, rejections.

Bounds are generous: the tests must hold on a busy 2-core machine, where a Python loop at
500 Hz misses ticks and a test process may stall for a tenth of a second.
"""

import math
import signal
import subprocess
import time

import numpy as np
import pytest
import rclpy.node
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.processes import find_executable
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py import topics
from ftde_msgs_py.conversions import time_to_seconds
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT, DRIVER_STATS_LAYOUT
from ftde_msgs_py.qos import COMMAND_QOS, CONTROLLER_STATE_QOS, DIAGNOSTICS_QOS, RECORDER_QOS

#: s a process gets to start (imports, numba, DDS discovery) on a loaded machine
START_S = 60.0
#: a closed loop's nodes ask for realtime priority, as on a real arm (docs/real_arm.md); a
#: refusal leaves them at normal priority
REALTIME = [f'thread_priority:={LOOP_PRIORITY}']


def _driver(node_process, *parameters):
    """Start driver_arm with ``parameters``; its log is the test's ``driver_arm.log``."""
    return node_process('ftde_sim', 'driver_arm', *parameters)


def _stop(process, signum=signal.SIGINT):
    """Stop a process with ``signum``; returns its exit code (fails if it had to be killed)."""
    return process.stop(signum, timeout=30.0, strict=True)


class Probe:
    """A test node: the driver's JointStates and counters, and a command publisher."""

    def __init__(self, context):
        self.node = rclpy.node.Node('probe', context=context)
        self.states = []
        self.received = []  # wall-clock time at which each state was taken from DDS
        self.stats = []
        self.controller_states = []
        self._state_sub = self.node.create_subscription(
            JointState, topics.JOINT_STATES, self._on_state, RECORDER_QOS
        )
        self.node.create_subscription(
            Float64MultiArray,
            topics.DRIVER_STATS_RESOLVED,
            lambda msg: self.stats.append(DRIVER_STATS_LAYOUT.read(msg)[1]),
            DIAGNOSTICS_QOS,
        )
        self.node.create_subscription(
            Float64MultiArray,
            topics.CONTROLLER_STATE_RESOLVED,
            self.controller_states.append,
            CONTROLLER_STATE_QOS,
        )
        self.commands = self.node.create_publisher(
            Float64MultiArray, topics.EFFORT_COMMANDS, COMMAND_QOS
        )
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)

    def _on_state(self, msg):
        self.states.append(msg)
        self.received.append(time.time())

    def stop_taking_states(self):
        """Leave the driver's JointStates out from now on: fewer messages to take."""
        self.node.destroy_subscription(self._state_sub)

    def controller_seconds(self):
        """Return the span of the controller's ``~/state`` stamps taken so far, s."""
        if not self.controller_states:
            return 0.0
        first_and_last = [self.controller_states[0], self.controller_states[-1]]
        return float(np.ptp(CONTROLLER_STATE_LAYOUT.rows(first_and_last).t))

    def command(self, values):
        self.commands.publish(Float64MultiArray(data=[float(v) for v in values]))

    def spin(self, seconds, publish=None, period=0.01):
        """Spin for ``seconds``, calling ``publish()`` every ``period`` s if given."""
        deadline = time.monotonic() + seconds
        due = time.monotonic()
        while time.monotonic() < deadline:
            if publish is not None and time.monotonic() >= due:
                publish()
                due += period
            self.executor.spin_once(timeout_sec=0.002)

    def close(self):
        self.node.destroy_node()


@pytest.fixture
def probe(ros_context):
    probe = Probe(ros_context)
    yield probe
    probe.close()


def _wait_for_states(probe, spin_until, process, log_path):
    """Wait for the driver's first JointState; fail at once, with its log, if it exited."""
    spin_until(probe.executor, lambda: probe.states or process.poll() is not None, START_S)
    assert probe.states, f'no JointState from driver_arm:\n{log_path.read_text()}'


def _stamps(states):
    return np.array([time_to_seconds(msg.header.stamp) for msg in states])


def test_help_prints_the_usage_and_exits_without_starting():
    for flag in ('--help', '-h'):
        result = subprocess.run(
            [find_executable('ftde_sim', 'driver_arm'), flag],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert result.returncode == 0, result.stderr
        assert result.stdout.startswith('usage: ros2 run ftde_sim driver_arm'), result.stdout
        assert 'driver_arm.yaml' in result.stdout
        assert '[driver_arm]' not in result.stderr and 'pybullet build' not in result.stdout


def test_publishes_on_the_wall_clock_at_its_rate_as_a_driver_does(
    ros_context, probe, spin_until, node_process, tmp_path
):
    # the pybullet arm, at realtime priority as a driver's loop runs: at normal priority beside
    # make test-under-load's load its median interval was once 3.3 ms
    process = _driver(node_process, 'stats_period:=0.2', *REALTIME)
    try:
        _wait_for_states(probe, spin_until, process, tmp_path / 'driver_arm.log')
        first = len(probe.states)
        probe.spin(2.0)
        assert process.poll() is None, (tmp_path / 'driver_arm.log').read_text()
    finally:
        code = _stop(process)
    probe.spin(0.5)  # what it sent before it exited: the last states and counters
    log = (tmp_path / 'driver_arm.log').read_text()
    assert code == 0 and 'Traceback' not in log, log
    states = probe.states[first:]
    for msg in states:
        # alphabetical, with the extra joint; position and velocity filled, effort empty
        assert list(msg.name) == ['gripper_finger_joint', 'joint1', 'joint2']
        assert len(msg.position) == len(msg.velocity) == 3 and len(msg.effort) == 0
        assert msg.position[0] == 0.0 and msg.velocity[0] == 0.0
    stamps = _stamps(states)
    assert np.all(np.diff(stamps) > 0.0)
    # the stamp is the wall clock (ROS time, not simulated time from 0: that would be 1.8e9 s
    # off), within the delivery delay of a loaded machine (2.8 s was seen beside make
    # test-under-load's load)
    assert np.all(np.abs(np.array(probe.received[first:]) - stamps) < 10.0)
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    # 500 Hz nominal; a timer skips the ticks it missed, so it never runs fast on average
    assert 100.0 < rate < 550.0, rate
    assert np.median(np.diff(stamps)) == pytest.approx(0.002, rel=0.5)
    # unforced but for the paper's disturbance (no command: zero torque), the arm moves
    assert np.ptp([msg.position[1] for msg in states]) > 0.0
    last = probe.stats[-1]
    assert last['ticks'] >= len(probe.states) and last['idle_ticks'] == last['ticks'], last
    assert 'stopped: ticks' in log, log


def test_runs_its_drives_dynamics_at_1_khz_on_its_own_clock_and_logs_them(
    ros_context, probe, spin_until, node_process, tmp_path
):
    # rotor inertia, viscous and dry friction: the paper's disturbance (0.14 N m at q = 0.2)
    # is below the dry friction, so the arm that moved without it stands still
    process = _driver(
        node_process,
        'rate_hz:=1000.0',
        'stats_period:=0.2',
        'rotor_inertia:=[0.1, 0.02]',
        'viscous_friction:=[0.5]',
        'coulomb_friction:=[2.0, 0.5]',
        *REALTIME,
    )
    try:
        _wait_for_states(probe, spin_until, process, tmp_path / 'driver_arm.log')
        first = len(probe.states)
        probe.spin(2.0)
        assert process.poll() is None, (tmp_path / 'driver_arm.log').read_text()
    finally:
        code = _stop(process)
    probe.spin(0.5)
    log = (tmp_path / 'driver_arm.log').read_text()
    assert code == 0 and 'Traceback' not in log, log
    assert (
        '1000 Hz' in log
        and 'rotor inertia [0.1, 0.02] kg m^2, viscous friction [0.5, 0.5] N m s/rad, '
        'Coulomb friction [2.0, 0.5] N m'
        in log
    ), log
    stamps = _stamps(probe.states[first:])
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    assert 200.0 < rate < 1050.0, rate  # 1 kHz nominal, on a busy machine
    assert np.median(np.diff(stamps)) == pytest.approx(0.001, rel=0.5)
    positions = np.array([msg.position[1:] for msg in probe.states[first:]])
    np.testing.assert_allclose(positions, [[0.2, 0.2]] * len(positions), atol=1e-9)


def test_applies_zero_torque_after_its_command_timeout(
    ros_context, probe, spin_until, node_process, tmp_path
):
    process = _driver(
        node_process,
        'backend:=analytic',
        'joints:=[joint2, joint1]',  # command order; JointState stays alphabetical
        'initial_positions:=[0.2, 0.2]',
        'publish_effort:=true',
        'command_timeout:=0.1',
        'stats_period:=0.2',
    )
    try:
        _wait_for_states(probe, spin_until, process, tmp_path / 'driver_arm.log')
        assert spin_until(probe.executor, lambda: probe.commands.get_subscription_count(), START_S)
        commanding_from = len(probe.states)
        probe.spin(1.5, publish=lambda: probe.command([5.0, -5.0]), period=0.01)
        stopped_at, stopped_wall = len(probe.states), time.time()
        # ten timeouts' worth without a command, on the driver's (wall) clock: until a state
        # stamped a second after the last command has come (a loaded probe takes them late)
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and not (
            probe.states and time_to_seconds(probe.states[-1].header.stamp) > stopped_wall + 1.0
        ):
            probe.spin(0.1)
        stats = probe.stats[-1]
        assert process.poll() is None
    finally:
        code = _stop(process, signal.SIGTERM)
    log = (tmp_path / 'driver_arm.log').read_text()
    assert code == 0 and 'Traceback' not in log, log
    efforts = [list(msg.effort) for msg in probe.states]
    assert all(
        list(msg.name) == ['gripper_finger_joint', 'joint1', 'joint2'] for msg in probe.states
    )
    # joints:=[joint2, joint1]: the command [5, -5] is joint2 = 5, joint1 = -5
    assert [0.0, -5.0, 5.0] in efforts[commanding_from:stopped_at], efforts[commanding_from:]
    # half a second after the last command was sent (the timeout is 0.1 s), only zero torque:
    # judged by the states' stamps against the wall clock at the last command, not by when a
    # loaded probe received them (beside make test's load, states stamped up to half a second
    # after the first one it took after the last command still carried the command)
    stamps = _stamps(probe.states[stopped_at:])
    late = [e for e, t in zip(efforts[stopped_at:], stamps) if t > stopped_wall + 0.5]
    assert late and all(e == [0.0, 0.0, 0.0] for e in late), late
    assert stats['fresh_command_ticks'] > 0 and stats['timeout_ticks'] > 0, stats
    assert stats['ticks'] == sum(
        stats[f'{kind}_ticks'] for kind in ('fresh_command', 'held_command', 'timeout', 'idle')
    ), stats


def test_rejects_invalid_commands_and_stays_up(
    ros_context, probe, spin_until, node_process, tmp_path
):
    process = _driver(
        node_process,
        'backend:=analytic',
        'effort_limits:=[10.0]',
        'publish_effort:=true',
        'command_timeout:=60.0',  # the accepted command stays in force through the test
        'stats_period:=0.1',
    )
    bad = {
        'rejected_non_finite': [math.nan, 1.0],
        'rejected_wrong_length': [1.0, 1.0, 1.0],
        'rejected_over_limit': [20.0, 0.0],
    }
    try:
        _wait_for_states(probe, spin_until, process, tmp_path / 'driver_arm.log')
        assert spin_until(probe.executor, lambda: probe.commands.get_subscription_count(), START_S)

        def counted(name, at_least=1):
            return bool(probe.stats) and probe.stats[-1][name] >= at_least

        # until the driver's side has matched too, a command may not arrive: repeat it
        good = [2.0, -1.0]
        deadline = time.monotonic() + START_S
        while not counted('commands_accepted') and time.monotonic() < deadline:
            probe.command(good)
            probe.spin(0.2)
        assert counted('commands_accepted'), probe.stats[-1:]
        for name, values in bad.items():
            probe.command(values)
            assert spin_until(probe.executor, lambda: counted(name), 30.0), (name, probe.stats[-1])
        before = len(probe.states)
        probe.spin(0.5)
        assert process.poll() is None and len(probe.states) > before, 'the driver went down'
        stats = probe.stats[-1]
    finally:
        code = _stop(process)
    log = (tmp_path / 'driver_arm.log').read_text()
    assert code == 0 and 'Traceback' not in log, log
    assert 'command rejected' in log, log
    # what was applied: zero, then the one accepted command; never a rejected one
    applied = {tuple(msg.effort) for msg in probe.states}
    assert applied <= {(0.0, 0.0, 0.0), (0.0, 2.0, -1.0)}, applied
    assert (0.0, 2.0, -1.0) in applied
    assert stats['timeout_ticks'] == 0 and stats['fresh_command_ticks'] >= 1, stats


def test_refuses_extra_joints_that_are_controlled_joints(ros_context, node_process, tmp_path):
    process = _driver(node_process, 'backend:=analytic', 'extra_joints:=[joint1]')
    assert process.wait(timeout=START_S) == 2
    assert 'extra_joints' in (tmp_path / 'driver_arm.log').read_text()


@pytest.mark.slow
def test_the_controller_process_tracks_on_the_driver(
    ros_context, probe, spin_until, node_process, tmp_path
):
    """The real controller against the driver: its own clocks, names not in command order."""
    joints = '[shoulder, elbow]'  # JointState: elbow, gripper_finger_joint, shoulder
    driver = _driver(
        node_process,
        'backend:=analytic',
        f'joints:={joints}',
        'effort_limits:=[300.0]',
        'stats_period:=0.2',
        *REALTIME,
    )
    controller = node_process(
        'ftde_control',
        'controller',
        f'joints:={joints}',
        'rate_hz:=500.0',
        'effort_limits:=[250.0]',  # below the driver's: it never rejects the controller
        'reference.type:=sine',
        'reference.amplitude:=[0.3]',
        'reference.frequency_hz:=[0.5]',
        'start_blend_time:=0.5',
        'feedback_timeout:=0.5',  # a loaded machine stalls; the test is about tracking
        *REALTIME,
    )
    try:
        _wait_for_states(probe, spin_until, driver, tmp_path / 'driver_arm.log')
        probe.stop_taking_states()  # two loops at 500 Hz on a busy machine: the test lags less
        assert spin_until(probe.executor, lambda: probe.controller_states, START_S), (
            tmp_path / 'controller.log'
        ).read_text()
        probe.spin(1.5)  # the blend from the measured pose, and convergence
        stats_before = probe.stats[-1]
        probe.spin(3.0)
        # and until it has taken 4.5 s of the controller's samples, by their stamps
        assert spin_until(probe.executor, lambda: probe.controller_seconds() >= 4.5, START_S), (
            probe.controller_seconds()
        )
        stats = probe.stats[-1]
        running = driver.poll() is None and controller.poll() is None
    finally:
        controller_code = _stop(controller)
        driver_code = _stop(driver)
    driver_log = (tmp_path / 'driver_arm.log').read_text()
    controller_log = (tmp_path / 'controller.log').read_text()
    assert running and controller_code == 0 and driver_code == 0, driver_log + controller_log
    assert 'Traceback' not in driver_log + controller_log
    ticks = stats['ticks'] - stats_before['ticks']
    fresh = stats['fresh_command_ticks'] - stats_before['fresh_command_ticks']
    timeouts = stats['timeout_ticks'] - stats_before['timeout_ticks']
    rejected = sum(stats[name] for name in stats if name.startswith('rejected_'))
    # seen unloaded: a new command for 70-99 % of the ticks, the others held, no timeouts
    assert ticks > 0 and fresh / ticks > 0.4, stats
    assert timeouts / ticks < 0.2 and rejected == 0, stats
    rows = CONTROLLER_STATE_LAYOUT.rows(probe.controller_states)
    assert rows.joints == ('shoulder', 'elbow')
    # tracking from 1.5 s after its first sample, by the controller's own stamps: the test's
    # arrival times are no clock for it (messages queue whenever the test falls behind)
    tracked = rows.t >= rows.t[0] + 1.5
    error = rows.field('error')[tracked]
    reference = rows.field('q_ref')[tracked]
    assert np.ptp(reference[:, 0]) > 0.3  # the sine is being tracked, not a pose held
    # seen unloaded: 1-4 mrad (the lockstep demo: 0.1 mrad); the bound leaves room for load
    assert np.max(np.abs(error)) < 0.05, np.max(np.abs(error), axis=0)
