# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller as a process: --help, SIGINT under live traffic, ftde lifecycle, its exit."""

import os
import re
import signal
import subprocess
import sys
import time

import rclpy.node
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.nodes.controller import ACK_TIMEOUT
from ftde_control.processes import find_executable
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.qos import COMMAND_QOS, STATE_QOS
from ftde_msgs_py.topics import CONTROLLER_STATE_RESOLVED, EFFORT_COMMANDS, JOINT_STATES


def _env(context):
    return {**os.environ, 'ROS_DOMAIN_ID': str(context.get_domain_id()), 'PYTHONUNBUFFERED': '1'}


def test_help_prints_the_usage_and_exits_without_starting():
    for flag in ('--help', '-h'):
        result = subprocess.run(
            [find_executable('ftde_control', 'controller'), flag],
            capture_output=True,
            text=True,
            timeout=30,
        )
        assert result.returncode == 0, result.stderr
        assert result.stdout.startswith('usage: ros2 run ftde_control controller')
        assert 'docs/parameters.md' in result.stdout and '[controller]' not in result.stderr


#: the stops under live traffic: 20 SIGINTs (Ctrl-C), then 5 SIGTERMs (a process manager)
STOP_SIGNALS = [signal.SIGINT] * 20 + [signal.SIGTERM] * 5


def test_sigint_and_sigterm_under_live_traffic_send_zero_torque_and_exit_0(
    ros_context, node_process, spin_until
):
    """The issue: rc 1, "publisher's context is invalid"; now zero torque, then rc 0, each time."""
    arm = rclpy.node.Node('arm', context=ros_context)
    states = arm.create_publisher(JointState, JOINT_STATES, STATE_QOS)
    commands = []
    arm.create_subscription(
        Float64MultiArray, EFFORT_COMMANDS, lambda m: commands.append(list(m.data)), COMMAND_QOS
    )
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(arm)
    try:
        for run, stop_signal in enumerate(STOP_SIGNALS):
            commands.clear()
            process = node_process(
                'ftde_control',
                'controller',
                'effort_limits:=[50.0, 50.0]',
                'reference.type:=sine',
                'stop_hold_time:=0.2',
            )
            try:
                assert spin_until(executor, lambda: states.get_subscription_count() >= 1, 20.0)
                t0, k = time.time(), 0

                def traffic(until, done=lambda: False):
                    nonlocal k
                    while time.monotonic() < until and not done():
                        k += 1
                        stamp = seconds_to_time(t0 + 0.001 * k)
                        states.publish(
                            joint_state_msg(['joint1', 'joint2'], [0.2, 0.2], stamp=stamp)
                        )
                        executor.spin_once(timeout_sec=0.001)

                def commanding():
                    return any(any(c) for c in commands)

                traffic(time.monotonic() + 20.0, commanding)
                assert commanding(), f'run {run}: no command under traffic'
                traffic(time.monotonic() + 0.3)
                process.send_signal(stop_signal)
                traffic(time.monotonic() + 0.5)  # traffic goes on while it stops
                returncode = process.stop(stop_signal, timeout=20.0, strict=True)
            finally:
                process.kill()
            output = process.log
            assert returncode == 0, f'run {run}:\n{output}'
            assert 'context is invalid' not in output and 'Traceback' not in output, output
            # what the controller sent is acknowledged (it waits for that before it exits), but a
            # loaded test process may still be taking the backlog: take it all first
            _drain(executor, commands, spin_until)
            assert commands and not any(commands[-1]), f'run {run}: the last command {commands[-1]}'
    finally:
        arm.destroy_node()


def _drain(executor, messages, spin_until, quiet=0.5, timeout=20.0):
    """Spin until no message has come for ``quiet`` s (or ``timeout`` s have passed)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        count = len(messages)
        if not spin_until(executor, lambda: len(messages) > count, quiet):
            return


#: the start of a line that Fast DDS itself logs to stdout (a shared-memory port that another
#: process holds, beside parallel tests: it takes another), not the command's output
FASTDDS_LOG = re.compile(r'^\x1b\[[0-9;]*m\d{4}-\d\d-\d\d .*\[[^]]*RTPS_[A-Z_]+', re.MULTILINE)


def _without_middleware_log(text):
    return ''.join(line for line in text.splitlines(True) if not FASTDDS_LOG.match(line))


def _lifecycle(context, *args):
    result = subprocess.run(
        [sys.executable, '-m', 'ftde_control.cli', 'lifecycle', *args],
        env=_env(context),
        capture_output=True,
        text=True,
        timeout=60,
    )
    result.stdout = _without_middleware_log(result.stdout)
    return result


def test_ftde_lifecycle_drives_the_controller_through_its_states(ros_context, node_process):
    process = node_process(
        'ftde_control', 'controller', 'autostart:=false', 'effort_limits:=[10.0]'
    )
    try:
        status = _lifecycle(ros_context, 'controller', 'status', '--timeout', '20')
        assert (status.returncode, status.stdout) == (0, 'controller: unconfigured\n'), status
        refused = _lifecycle(ros_context, 'controller', 'activate')
        assert refused.returncode == 3 and "'activate' failed in state 'unconfigured'" in (
            refused.stderr
        ), refused
        for transition, before, after in (
            ('configure', 'unconfigured', 'inactive'),
            ('activate', 'inactive', 'active'),
            ('deactivate', 'active', 'inactive'),
            ('cleanup', 'inactive', 'unconfigured'),
            ('shutdown', 'unconfigured', 'finalized'),
        ):
            result = _lifecycle(ros_context, '/controller', transition)
            assert result.returncode == 0, result
            assert result.stdout == f'/controller: {transition}: {before} -> {after}\n'
    finally:
        returncode = process.stop(signal.SIGINT, timeout=20.0, strict=True)
    assert returncode == 0, process.log
    missing = _lifecycle(ros_context, 'no_such_node', 'status', '--timeout', '1')
    assert missing.returncode == 1
    assert "no lifecycle node 'no_such_node'" in missing.stderr, missing.stderr


#: a subscriber of the controller's ~/state in its own process, as a recorder subscribes it
STATE_READER = """
import sys, rclpy
from std_msgs.msg import Float64MultiArray
from ftde_msgs_py.qos import RECORDER_QOS
from ftde_msgs_py.topics import CONTROLLER_STATE_RESOLVED
rclpy.init()
node = rclpy.create_node('stalled_recorder')
node.create_subscription(Float64MultiArray, CONTROLLER_STATE_RESOLVED, lambda m: None, RECORDER_QOS)
print('subscribed', flush=True)
rclpy.spin(node)
"""


def test_a_stalled_recorder_of_its_state_is_warned_about_at_exit(
    ros_context, node_process, spin_until
):
    """A ~/state subscriber that never acknowledges (SIGSTOP): the exit says so, and exits 0."""
    arm = rclpy.node.Node('arm', context=ros_context)
    states = arm.create_publisher(JointState, JOINT_STATES, STATE_QOS)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(arm)
    reader = node_process.command(
        [sys.executable, '-c', STATE_READER], name='stalled_recorder', keep_lines=True
    )
    process = node_process(
        'ftde_control', 'controller', 'effort_limits:=[50.0, 50.0]', 'stop_hold_time:=0.0'
    )
    try:
        assert reader.wait_for_line('subscribed', 60.0).strip() == 'subscribed'
        assert spin_until(executor, lambda: states.get_subscription_count() >= 1, 20.0)
        t0 = time.time()
        for k in range(1500):  # 1.5 s of live traffic: the controller commands and reports
            states.publish(
                joint_state_msg(
                    ['joint1', 'joint2'], [0.2, 0.2], stamp=seconds_to_time(t0 + 1e-3 * k)
                )
            )
            executor.spin_once(timeout_sec=0.001)
        reader.send_signal(signal.SIGSTOP)  # what it has not acknowledged, it never will
        for k in range(1500, 1700):
            states.publish(
                joint_state_msg(
                    ['joint1', 'joint2'], [0.2, 0.2], stamp=seconds_to_time(t0 + 1e-3 * k)
                )
            )
            executor.spin_once(timeout_sec=0.001)
        returncode = process.stop(signal.SIGINT, timeout=20.0, strict=True)
    finally:
        for child in (process, reader):
            child.kill()
        arm.destroy_node()
    output = process.log
    assert returncode == 0, output
    assert f'did not acknowledge the last messages within {ACK_TIMEOUT:g} s' in output, output
    assert CONTROLLER_STATE_RESOLVED in output, output


def test_a_wall_clock_controller_facing_a_lockstep_simulation_says_what_to_set(node_process):
    """A lockstep ``arm_sim`` (stamps from sim time 0), a controller without use_sim_time.

    It refuses the zero stamps, and says so once, naming the parameter.
    """
    node_process('ftde_sim', 'arm_sim')
    controller = node_process('ftde_control', 'controller', 'effort_limits:=[300.0, 100.0]')
    deadline = time.monotonic() + 30.0
    while 'joint states stamped 0 s are refused' not in controller.log:
        assert time.monotonic() < deadline and controller.running(), controller.tail()
        time.sleep(0.1)
    time.sleep(1.0)  # more refused states: said once all the same
    said = [line for line in controller.log.splitlines() if 'stamped 0 s are refused' in line]
    assert len(said) == 1 and 'use_sim_time: true' in said[0], said


def test_a_restarted_lockstep_simulation_is_commanded_again_under_use_sim_time(
    ros_context, node_process, spin_until
):
    """arm_sim (lockstep) killed and started again: its clock goes back to 0.

    The controller (use_sim_time) stops when the states stop, and commands the new simulation
    from its first states: the lockstep arm advances only if it is commanded.
    """
    watcher = rclpy.node.Node('watcher', context=ros_context)
    stamps = []
    watcher.create_subscription(
        JointState,
        JOINT_STATES,
        lambda msg: stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9),
        STATE_QOS,
    )
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(watcher)
    try:
        arm = node_process('ftde_sim', 'arm_sim', 'backend:=analytic')
        controller = node_process(
            'ftde_control', 'controller', 'use_sim_time:=true', 'effort_limits:=[300.0, 100.0]'
        )
        assert spin_until(executor, lambda: stamps and stamps[-1] >= 0.5, 60.0), controller.log
        arm.kill()
        # the watcher's backlog of the old simulation's states (it may lag), then quiet
        deadline, count = time.monotonic() + 20.0, -1
        while count != len(stamps) and time.monotonic() < deadline:
            count = len(stamps)
            spin_until(executor, lambda: False, 0.5)
        first_after_restart = len(stamps)
        node_process('ftde_sim', 'arm_sim', 'backend:=analytic')

        def new() -> list:  # the stamps of the new simulation's states
            return stamps[first_after_restart:]

        assert spin_until(executor, lambda: new() and max(new()) >= 0.5, 60.0), (
            f'the new simulation was not commanded: its newest stamp {new()[-1:]}\n{controller.log}'
        )
        assert min(new()) < 0.1  # it did start again from 0
        assert 'ROS time jumped back' in controller.log
    finally:
        watcher.destroy_node()
