# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde tune-mbar`` against the driver-like stand-in, over real DDS between real processes.

driver_arm (the paper's arm at 500 Hz on its own clock, with rotor inertia, viscous and dry
friction its controller's model lacks, reporting the applied effort) plays the arm; tune-mbar
runs the controller of a parameter file on it, tunes M̄ and writes it into the file; then the
``controller`` executable, with that file, tracks a 0.1 rad 0.25 Hz sine. Waits are on
events with generous timeouts: the machine may be a busy 2-core box.
"""

import sys
import time
from pathlib import Path

import numpy as np
import rclpy.node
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
from ftde_msgs_py.qos import CONTROLLER_STATE_QOS, FEEDBACK_QOS

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / 'config' / 'controller_ros2_control.yaml'
JOINTS = ['shoulder', 'elbow']
RATE_HZ = 500.0
#: the file's M-bar: the rigid arm's, without the drives' rotor inertia (as from a URDF)
FILE_MBAR = [7.5, 6.5]
ARM = [
    'backend:=analytic',
    f'joints:=[{", ".join(JOINTS)}]',
    f'rate_hz:={RATE_HZ}',
    'effort_limits:=[300.0]',
    'rotor_inertia:=[2.0, 1.0]',
    'viscous_friction:=[0.5]',
    'coulomb_friction:=[2.0, 0.5]',
    'brake_until_command:=true',
    'publish_effort:=true',
    f'thread_priority:={LOOP_PRIORITY}',  # a driver's loop is realtime
]
#: s for a process to start, or to end, on a loaded machine
START_S = 60.0
#: s that the tracking is judged over (two periods of the sine), after the start blend and 1 s
TRACK_S = 8.0


def _parameter_file(path: Path) -> None:
    """Write the template with the stand-in's joints, limits, rate and the rigid arm's M-bar."""
    header, _ = split_header(TEMPLATE.read_text())
    values = read_parameter_file(TEMPLATE, 'controller')
    values.update(
        {
            'joints': JOINTS,
            'rate_hz': RATE_HZ,
            # realtime, as the template asks (and the stand-in's loop): the tuner gives it to
            # its process, as the controller does
            'thread_priority': LOOP_PRIORITY,
            'effort_limits': [250.0],
            'position_limits.lower': [-3.0],
            'position_limits.upper': [3.0],
            # a stall of a process on a loaded 2-core machine exceeded the template's 50 ms
            # and stopped the controller safely (as it must), which aborts the tuning
            'feedback_timeout': 0.25,
            'start_blend_time': 2.0,
            'change_blend_time': 0.5,
            'use_measured_effort': True,
            'command_delay': 1.0 / RATE_HZ,  # a command acts from the driver's next tick
            'inertia_bar': FILE_MBAR,
        }
    )
    path.write_text(render_parameter_file(node_schema('controller'), values, header))


class Watcher:
    """The test's node: the arm's pose, and the controller's ~/state."""

    def __init__(self, context):
        self.node = rclpy.node.Node('tune_watcher', context=context)
        self.reader = JointStateReader(JOINTS)
        self.pose = []
        self.states = []
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)

    def _on_joint_state(self, msg):
        self.pose[:] = [self.reader.positions(msg)]

    def read_pose(self, timeout):
        """Return the arm's pose (rad, JOINTS) now; 500 states a second are not taken for long."""
        self.pose.clear()
        sub = self.node.create_subscription(
            JointState, topics.JOINT_STATES, self._on_joint_state, FEEDBACK_QOS
        )
        try:
            assert self.spin_until(lambda: self.pose, timeout), 'no joint state from the arm'
        finally:
            self.node.destroy_subscription(sub)
        return self.pose[0]

    def take_states(self):
        """Take the controller's ~/state from now on (the tuner's, also /controller, is over)."""
        self.node.create_subscription(
            Float64MultiArray,
            topics.CONTROLLER_STATE_RESOLVED,
            self.states.append,
            CONTROLLER_STATE_QOS,
        )

    def spin_until(self, condition, timeout, process=None):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            if process is not None:
                process.check()
            self.executor.spin_once(timeout_sec=0.02)
        return True


def test_tune_mbar_finds_an_m_bar_on_the_stand_in_that_then_tracks_a_sine(
    node_process, ros_context, tmp_path
):
    params = tmp_path / 'arm.yaml'
    _parameter_file(params)
    before = read_parameter_file(params, 'controller')
    watcher = Watcher(ros_context)
    node_process('ftde_sim', 'driver_arm', *ARM)
    watcher.read_pose(START_S)  # the arm is up
    started = time.monotonic()
    tuner = node_process.command(
        [sys.executable, '-m', 'ftde_control.cli', 'tune-mbar', '--params', str(params)],
        name='tune-mbar',
        keep_lines=True,
    )
    # it runs until it is done: at most a minute of arm time, plus starting up
    assert watcher.spin_until(lambda: not tuner.running(), 60.0 + 2 * START_S), tuner.describe()
    tuning_s = time.monotonic() - started
    code = tuner.wait(timeout=5.0)
    report = '\n'.join(tuner.lines)
    print(report)
    print(f'tune-mbar took {tuning_s:.1f} s')
    assert code == 0, tuner.describe()
    after = read_parameter_file(params, 'controller')
    found = after['inertia_bar']
    assert found != FILE_MBAR and len(found) == len(JOINTS), found
    assert {k: v for k, v in after.items() if k != 'inertia_bar'} == {
        k: v for k, v in before.items() if k != 'inertia_bar'
    }
    assert read_parameter_file(tmp_path / 'arm.yaml.bak', 'controller') == before
    arm_time = float(report.split(' s of arm time')[-2].rsplit(' ', 1)[-1])
    assert arm_time <= 60.0, report
    assert 'step' in report and 'result' in report and 'safe stop' not in tuner.log

    # the M-bar found, in the controller as the live loop runs it: a 0.1 rad 0.25 Hz sine
    # about where the arm is now
    offset = ', '.join(f'{q:.4f}' for q in watcher.read_pose(START_S))
    watcher.take_states()
    controller = node_process(
        'ftde_control',
        'controller',
        'autostart:=true',
        'state_decimation:=1',
        'reference.type:=sine',
        'reference.amplitude:=[0.1]',
        'reference.frequency_hz:=[0.25]',
        f'reference.offset:=[{offset}]',
        ros_arguments=['--params-file', str(params)],
    )
    blend = float(after['start_blend_time'])

    def tracked_long_enough():
        if not watcher.states:
            return False
        first = CONTROLLER_STATE_LAYOUT.split(watcher.states[0])[0]
        last = CONTROLLER_STATE_LAYOUT.split(watcher.states[-1])[0]
        return last - first >= blend + 1.0 + TRACK_S

    assert watcher.spin_until(tracked_long_enough, 2 * START_S, controller), controller.describe()
    assert controller.stop(timeout=30.0) == 0, controller.describe()
    rows = CONTROLLER_STATE_LAYOUT.rows(watcher.states)
    judged = rows.t >= rows.t[0] + blend + 1.0
    error = np.abs(rows.field('error', JOINTS)[judged])
    torque = rows.field('torque', JOINTS)[judged]
    at_limit = np.mean(np.abs(torque) >= 250.0 * (1 - 1e-6))
    max_error = error.max(axis=0)
    print(
        f'inertia_bar {found} (file {FILE_MBAR}); 0.1 rad 0.25 Hz sine at {RATE_HZ:g} Hz over '
        f'{rows.t[judged][-1] - rows.t[judged][0]:.1f} s: max |e| {1e3 * max_error} mrad, '
        f'{100 * at_limit:.2f} % of the ticks at a limit'
    )
    assert 'safe stop' not in controller.log, controller.describe()
    # seen: 0.02-0.05 mrad on an idle machine; 1 mrad leaves room for a loaded one, where a
    # late tick of the stand-in moves the arm longer under the held torque
    assert np.all(max_error <= 1e-3), max_error
    assert at_limit <= 0.005, at_limit


def test_an_arm_that_dies_during_the_tuning_aborts_it_with_the_file_untouched(
    node_process, ros_context, tmp_path
):
    params = tmp_path / 'arm.yaml'
    _parameter_file(params)
    text = params.read_text()
    watcher = Watcher(ros_context)
    arm = node_process('ftde_sim', 'driver_arm', *ARM)
    watcher.read_pose(START_S)
    tuner = node_process.command(
        [sys.executable, '-m', 'ftde_control.cli', 'tune-mbar', '--params', str(params)],
        name='tune-mbar',
        keep_lines=True,
    )
    tuner.wait_for_line('step    scale', 2 * START_S)  # the table begins: it commands the arm
    arm.kill()
    assert watcher.spin_until(lambda: not tuner.running(), START_S), tuner.describe()
    assert tuner.wait(timeout=5.0) == 1, tuner.describe()
    assert 'aborted: the controller stopped safely: feedback lost' in tuner.log, tuner.describe()
    assert params.read_text() == text and not (tmp_path / 'arm.yaml.bak').exists()
