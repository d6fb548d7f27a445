# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""docs/real_arm.md's bring-up, over real DDS between real processes, and its templates.

driver_arm (the driver-like stand-in, analytic backend) plays the arm; the controller runs
with config/controller_ros2_control.yaml, its placeholders replaced by ``-p`` overrides as the
guide says; ``ftde lifecycle`` drives it. Bounds are generous: the machine may be a busy
2-core box, where a Python loop at 1 kHz misses ticks and a process stalls for a tenth of a
second.
"""

import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy.node
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.parameters import (
    node_schema,
    read_parameter_file,
    render_parameter_file,
    split_header,
)
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py import topics
from ftde_msgs_py.conversions import JointStateReader
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import CONTROLLER_STATE_QOS, DIAGNOSTICS_QOS, FEEDBACK_QOS, RECORDER_QOS

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / 'config' / 'controller_ros2_control.yaml'
ROS2_CONTROL = REPO / 'config' / 'ros2_controllers_effort.yaml'
GUIDE = REPO / 'docs' / 'real_arm.md'
#: the rehearsal arm's joints, in command order (its JointState lists them alphabetically,
#: with a gripper joint that no controller claims)
JOINTS = ['shoulder', 'elbow']
#: the arm's torque limit, N m, and the controller's, below it
ARM_LIMIT = 300.0
CONTROLLER_LIMIT = 250.0
#: s a process gets to start (imports, numba, DDS discovery) on a loaded machine
START_S = 60.0
#: s without a command after which the test takes the command topic as at rest: longer than
#: Fast DDS's heartbeat period (3 s), after which a reliable writer sends a missed sample again
QUIET_S = 3.5


def test_the_template_is_the_rendering_of_its_values():
    """Regenerate: ``python -m ftde_control.parameters config controller --values F --out F``."""
    text = TEMPLATE.read_text()
    header, _ = split_header(text)
    schema = node_schema('controller')
    values = read_parameter_file(TEMPLATE, schema.node)
    assert render_parameter_file(schema, values, header) == text
    # what the guide promises of it
    assert values['autostart'] is False and values['reference.type'] == 'hold'
    assert all(joint.startswith('PLACEHOLDER') for joint in values['joints'])
    assert values['effort_limits'] and values['position_limits.lower']
    for name in (topics.JOINT_STATES, '/<controller_name>/commands', 'issue #95'):
        assert name in header, name


def test_the_ros2_control_template_names_a_joint_group_effort_controller():
    content = yaml.safe_load(ROS2_CONTROL.read_text())
    manager = content['controller_manager']['ros__parameters']
    assert manager['update_rate'] == 1000
    assert (
        manager['joint_state_broadcaster']['type']
        == 'joint_state_broadcaster/JointStateBroadcaster'
    )
    name = topics.EFFORT_COMMANDS.strip('/').split('/')[0]  # effort_controller: no remap needed
    assert manager[name]['type'] == 'effort_controllers/JointGroupEffortController'
    assert content[name]['ros__parameters']['interface_name'] == 'effort'
    assert all(j.startswith('PLACEHOLDER') for j in content[name]['ros__parameters']['joints'])


def test_the_guide_links_its_files_and_the_readme_links_the_guide():
    guide = GUIDE.read_text()
    for name in (
        'config/controller_ros2_control.yaml',
        'config/ros2_controllers_effort.yaml',
        'benchmarks/tuning_figures.py',
        'ftde check-mbar',
    ):
        assert name in guide, name
    for figure in ('xi', 'gains', 'hinf', 'observer', 'mbar'):
        assert (
            f'tuning_{figure}.png' in guide and (REPO / 'docs' / f'tuning_{figure}.png').is_file()
        )
    # ftde check-mbar's full description is the guide's (the README has it in short)
    assert '### Choosing M̄: `ftde check-mbar`' in guide
    for option in ('--half-width', '--no-verify', '--out snippet.yaml', 'exit status'):
        assert option in guide, option
    readme = (REPO / 'README.md').read_text()
    assert '(docs/real_arm.md)' in readme
    assert '(docs/real_arm.md#choosing-m̄-ftde-check-mbar)' in readme


def _env(context):
    return {**os.environ, 'ROS_DOMAIN_ID': str(context.get_domain_id()), 'PYTHONUNBUFFERED': '1'}


def _lifecycle(context, watcher, *args):
    """Run ``ftde lifecycle ARGS``; the watcher takes its messages meanwhile.

    A lifecycle call takes seconds on a busy machine (up to 16 s beside its load), and messages
    at 1 kHz that queued in DDS meanwhile took the test up to a minute to take afterwards.
    """
    with tempfile.TemporaryFile('w+') as out, tempfile.TemporaryFile('w+') as err:
        process = subprocess.Popen(
            [sys.executable, '-m', 'ftde_control.cli', 'lifecycle', *args],
            env=_env(context),
            stdout=out,
            stderr=err,
            text=True,
        )
        deadline = time.monotonic() + 120.0
        while process.poll() is None and time.monotonic() < deadline:
            watcher.spin(0.05)
        if process.poll() is None:
            process.kill()
        process.wait()
        out.seek(0)
        err.seek(0)
        return subprocess.CompletedProcess(process.args, process.returncode, out.read(), err.read())


def _last_commands(watcher, count=5):
    """Return how many commands the test took and the newest, with arrival times (s, monotonic)."""
    return len(watcher.commands), [(round(t, 3), c) for t, c in watcher.commands[-count:]]


def _stop(process):
    """SIGINT; fails (with its log) if it had to be killed after 30 s."""
    return process.stop(signal.SIGINT, timeout=30.0, strict=True)


class Watcher:
    """The test's node: JointStates, commands, the controller's state and /diagnostics."""

    def __init__(self, context):
        self.node = rclpy.node.Node('guide_watcher', context=context)
        self.reader = JointStateReader(JOINTS)  # by name: the arm lists them alphabetically
        self.positions = []  # the newest positions of JOINTS (the arm is up)
        self.commands = []  # (arrival, values)
        self.diagnostics = []  # DiagnosticStatus of the controller
        self.controller_states = []  # its ~/state: reference, error, torque per sample
        # the newest joint state, until the arm is up: 1 kHz more for the test to take after
        self._state_sub = self.node.create_subscription(
            JointState, topics.JOINT_STATES, self._on_state, FEEDBACK_QOS
        )
        self.node.create_subscription(
            Float64MultiArray,
            topics.EFFORT_COMMANDS,
            lambda msg: self.commands.append((time.monotonic(), list(msg.data))),
            RECORDER_QOS,
        )
        self.node.create_subscription(
            DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics, DIAGNOSTICS_QOS
        )
        self.node.create_subscription(
            Float64MultiArray,
            topics.CONTROLLER_STATE_RESOLVED,
            self.controller_states.append,
            CONTROLLER_STATE_QOS,
        )
        # the events executor takes messages faster: beside a busy machine's load and two loops
        # at SCHED_FIFO, the test fell a minute behind the 1 kHz topics with the waitset one
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)

    def _on_state(self, msg):
        self.positions[:] = [self.reader.positions(msg)]

    def stop_taking_states(self):
        """Leave the joint states out from now on (the arm is up)."""
        if self._state_sub is not None:
            self.node.destroy_subscription(self._state_sub)
            self._state_sub = None

    def _on_diagnostics(self, msg):
        self.diagnostics += [s for s in msg.status if s.name.startswith('controller')]

    def spin(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)

    def spin_until(self, condition, timeout):
        deadline = time.monotonic() + timeout
        while not condition() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)
        return condition()

    def spin_until_quiet(self, count, quiet, timeout):
        """Spin until ``count()`` did not change for ``quiet`` s; False after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        last, since = count(), time.monotonic()
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)
            if count() != last:
                last, since = count(), time.monotonic()
            elif time.monotonic() - since >= quiet:
                return True
        return False

    def close(self):
        self.node.destroy_node()


@pytest.mark.slow
def test_the_guides_bring_up_on_the_driver_stand_in(ros_context, node_process, tmp_path):
    watcher = Watcher(ros_context)
    joints = '[' + ', '.join(JOINTS) + ']'
    # none of the nodes runs on (at realtime priority) if the test dies: see NodeProcess
    controller = node_process(
        'ftde_control',
        'controller',
        f'joints:={joints}',
        f'effort_limits:=[{CONTROLLER_LIMIT}]',
        'inertia_bar:=[7.5, 6.5]',  # the analytic arm's (docs/design.md)
        ros_arguments=['--params-file', str(TEMPLATE)],
    )
    driver = None

    def logs():
        return '\n'.join(
            f'--- {name}\n{(tmp_path / name).read_text()}'
            for name in ('driver_arm.log', 'controller.log')
            if (tmp_path / name).is_file()
        )

    try:
        # 1. the controller is up, unconfigured, and commands nothing
        status = _lifecycle(ros_context, watcher, 'controller', 'status', '--timeout', str(START_S))
        assert status.returncode == 0 and 'unconfigured' in status.stdout, (status, logs())
        # 2. configure: validates the parameters and the law
        configure = _lifecycle(ros_context, watcher, 'controller', 'configure')
        assert configure.returncode == 0, (configure, logs())
        assert 'unconfigured -> inactive' in configure.stdout, configure
        # the arm, only now: braked until the first command (left to drift, it went past the
        # template's position limits while a busy machine took 20 s to activate), then the
        # paper's disturbance makes it drift (about 0.01 t^2 rad on the elbow), so that
        # holding it takes torque
        driver = node_process(
            'ftde_sim',
            'driver_arm',
            'backend:=analytic',
            f'joints:={joints}',
            'rate_hz:=1000.0',  # the controller's rate_hz
            f'effort_limits:=[{ARM_LIMIT}]',
            f'thread_priority:={LOOP_PRIORITY}',  # a driver's loop is realtime
            'brake_until_command:=true',
        )
        assert watcher.spin_until(lambda: watcher.positions, START_S), logs()
        watcher.stop_taking_states()
        watcher.spin(1.0)
        assert not watcher.commands, watcher.commands[:3]  # inactive: no command
        # 3. activate: holds the pose measured now
        activate = _lifecycle(ros_context, watcher, 'controller', 'activate')
        assert activate.returncode == 0 and 'inactive -> active' in activate.stdout, activate
        assert watcher.spin_until(lambda: watcher.commands, 30.0), logs()
        watcher.spin(4.0)  # the start blend (3 s) and some hold after it
        assert watcher.spin_until(
            lambda: any(s.message == 'tracking' for s in watcher.diagnostics), 10.0
        ), [s.message for s in watcher.diagnostics[-3:]]
        # 4. deactivate: zero torque, then no more commands
        deactivate = _lifecycle(ros_context, watcher, 'controller', 'deactivate')
        assert deactivate.returncode == 0 and 'active -> inactive' in deactivate.stdout, deactivate
        # its zero torque is held for stop_hold_time (0.5 s) and sent by now; unpowered, the
        # stand-in drifts on (the paper's disturbance) until its simulation diverges some 20 s
        # later, so it stops now: beside a busy machine's load, the test has then had up to a
        # minute of messages left to take from DDS
        watcher.spin(1.0)
        running = driver.poll() is None and controller.poll() is None
        driver_code = _stop(driver)
        # the zero torque arrives after what the test has not taken from DDS yet (a reliable
        # reader gets a writer's samples in order); a sample the test's reader missed (a busy
        # machine starved it) is sent again at the writer's next heartbeat, every 3 s in Fast
        # DDS: so wait for a zero, then until no command came for longer than that
        assert watcher.spin_until(
            lambda: watcher.commands and not any(watcher.commands[-1][1]), 60.0
        ), ('no zero torque after deactivate', _last_commands(watcher), logs())
        assert watcher.spin_until_quiet(lambda: len(watcher.commands), QUIET_S, 60.0), (
            'commands went on after deactivate',
            _last_commands(watcher),
            logs(),
        )
        commands_at_rest = len(watcher.commands)
        watcher.spin(1.5)
        commands_before_sigint = len(watcher.commands)
        running = running and controller.poll() is None
    finally:
        controller_code = _stop(controller)
        driver_code = None if driver is None else _stop(driver)
        watcher.spin(0.5)
        watcher.close()
    assert running and controller_code == 0 and driver_code == 0, logs()
    assert 'Traceback' not in logs(), logs()
    # the template and the test's driver ask for realtime priority: given, or refused with a
    # warning (then the loops run on at normal priority)
    for name in ('controller.log', 'driver_arm.log'):
        log = (tmp_path / name).read_text()
        assert re.search(f'SCHED_FIFO priority {LOOP_PRIORITY}(:| refused)', log), log

    commands = np.array([values for _, values in watcher.commands])
    assert commands.shape[1] == len(JOINTS)
    # every command within the controller's limits (so the arm never rejected one)
    assert np.all(np.isfinite(commands)) and np.max(np.abs(commands)) <= CONTROLLER_LIMIT
    assert 'command rejected' not in (tmp_path / 'driver_arm.log').read_text()
    # it commanded (a nonzero torque: the drifting arm needs some to hold still)
    assert np.any(commands != 0.0)
    # deactivate: the last command is zero, and none followed it while inactive (at SIGINT
    # the node may send zero torque once more)
    assert not np.any(commands[commands_at_rest - 1]), (_last_commands(watcher), logs())
    assert commands_before_sigint == commands_at_rest, commands[commands_at_rest:]
    assert np.all(commands[commands_at_rest:] == 0.0), commands[commands_at_rest:]
    # the arm was held near its pose at activation: the error from the hold reference (the pose
    # measured at activation, blended in) stays small. (The test's own arrival times are no
    # clock for this: on a busy machine, messages queue whenever the test falls behind.)
    rows = CONTROLLER_STATE_LAYOUT.rows(watcher.controller_states)
    assert rows.joints == tuple(JOINTS)
    error = rows.field('error')
    drift = np.max(np.abs(error))
    held = rows.t >= rows.t[0] + 3.5  # after the start blend (3 s)
    torque = rows.field('torque')[held]
    print(
        f'hold: max |error| {np.max(np.abs(error), axis=0)} rad over {len(error)} samples; '
        f'after the blend RMS torque {np.sqrt(np.mean(torque**2, axis=0))} N m, '
        f'RMS change per sample {np.sqrt(np.mean(np.diff(torque, axis=0) ** 2, axis=0))} N m'
    )
    # seen: 2-12 mrad (TDE from the last command; 23-36 mrad beside two CPU hogs), 0.7-14 mrad
    # with the measured effort; a stalled controller stops safely and resumes from where it is
    assert drift < 0.1, drift
