# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Any URDF arm, as a user brings it up: setup, tune-mbar, the controller, over real DDS.

Issue 23, item 4: on a 6-joint and a 7-joint arm of pybullet_data (the UFactory xArm 6 and the
KUKA iiwa; example-robot-data's UR5 is not in the venv), each step a process of its own:

1. ``ftde setup`` (a subprocess) writes the controller file, with the drives' rotor inertia
   as ``--armature`` and ``--measured-effort``;
2. ``driver_arm`` plays the arm at 500 Hz on its own steady clock, SCHED_FIFO at the priority
   setup writes: the URDF in PyBullet under gravity, plus what no model of the controller has,
   rotor inertia on every joint (at least the URDF's own diagonal inertia on the wrists),
   viscous and Coulomb friction; it reports the applied effort;
3. ``ftde tune-mbar --params FILE`` (a subprocess, 30 s of arm time) tunes M̄ on it and
   rewrites the file;
4. the ``controller`` executable with that file alone, plus a sine reference about the setup
   pose, on a fresh stand-in from the same pose; ``configure`` and ``activate`` through the
   project's lifecycle client, as ``ftde lifecycle`` calls them; it holds (the start blend
   from the measured pose) and tracks 0.1 rad at 0.25 Hz on every joint.

Asserted: every step's exit status, no safe stop, at most 0.5 % of the ticks at a torque
limit, every command within the limits, and the tracking error's bound (see ``MAX_ERROR``).
About 55 s per arm on a busy 2-core machine. Seen failing twice in five runs: a 0.333 s gap
of driver_arm's loop as tune-mbar's controller came up stopped it (feedback lost) and
tune-mbar aborted, or one in the tracking (once beside the benchmark); docs/live_loop.md,
"Defects found".
"""

import importlib.util
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy.node
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.lifecycle_client import LifecycleClient
from ftde_control.parameters import read_parameter_file
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py import topics
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import CONTROLLER_STATE_QOS, FEEDBACK_QOS, RECORDER_QOS

FTDE = Path(sys.executable).parent / 'ftde'
# located by its spec, not imported (see ftde_sim/test/test_urdf_model_vs_pybullet.py)
DATA = Path(importlib.util.find_spec('pybullet_data').origin).parent
#: arm -> (URDF, q0 rad, rotor inertia kg m², Coulomb friction N m); viscous 0.5 N m s/rad.
#: The URDFs' own M_ii(q0) of the wrist joints: xArm 6 0.0043, 0.0084, 0.0001; iiwa 0.011,
#: 0.0088, 0.001 kg m²: the rotor inertia is well above.
ARMS = {
    'xarm6': (
        DATA / 'xarm' / 'xarm6_robot.urdf',
        (0.0, -0.5, -1.0, 0.0, 1.0, 0.0),
        (0.3, 0.3, 0.2, 0.2, 0.2, 0.2),
        (2.0, 2.0, 2.0, 0.5, 0.5, 0.5),
    ),
    'iiwa': (
        DATA / 'kuka_iiwa' / 'model.urdf',
        (0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0),
        (0.5, 0.5, 0.3, 0.3, 0.1, 0.05, 0.05),
        (2.0, 2.0, 2.0, 2.0, 0.5, 0.5, 0.5),
    ),
}
VISCOUS = 0.5
RATE_HZ = 500.0
#: s of tune-mbar's arm time (--max-time): its default 60 s is too long for a test; 20 s
#: left 3 steps (0.5-0.78 of the file's M-bar), none chattered, and the step budget's margin
#: kept 0.7 x 0.78 = 0.55 of setup's M-bar; 30 s reaches the onset (1.22 x on the xArm)
TUNE_S = 30.0
#: s of the sine judged, after the start blend and 1 s
TRACK_S = 4.0
#: rad: the goal of issue 23 is 0.2-0.3 mrad (benchmarks/any_arm.py measures it); seen here
#: 0.06-0.2 mrad. 1 mrad leaves room for a loaded machine, where a late tick of the stand-in
#: moves the arm longer under the held torque (test_tune_mbar.py's bound)
MAX_ERROR = 1e-3
#: s for a process to start, or to end, on a loaded machine
START_S = 60.0


def _words(values):
    return [f'{value:g}' for value in values]


def _doubles(values):
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'  # doubles, as ROS parses them


class Watcher:
    """The test's node: whether the arm is up, the controller's ~/state and its commands."""

    def __init__(self, context):
        self.node = rclpy.node.Node('any_arm_watcher', context=context)
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)
        self.states, self.commands = [], []

    def spin_until(self, condition, timeout, *processes):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            for process in processes:
                process.check()
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def wait_for_arm(self, driver):
        seen = []
        subscription = self.node.create_subscription(
            JointState, topics.JOINT_STATES, lambda msg: seen.append(1), FEEDBACK_QOS
        )
        try:
            assert self.spin_until(lambda: seen, START_S, driver), driver.describe()
        finally:
            self.node.destroy_subscription(subscription)

    def take_controller(self):
        self.node.create_subscription(
            Float64MultiArray, topics.CONTROLLER_STATE_RESOLVED, self.states.append,
            CONTROLLER_STATE_QOS,
        )  # fmt: skip
        self.node.create_subscription(
            Float64MultiArray,
            topics.EFFORT_COMMANDS,
            lambda msg: self.commands.append(list(msg.data)),
            RECORDER_QOS,
        )


@pytest.mark.slow
@pytest.mark.parametrize('arm', sorted(ARMS))
def test_setup_then_tune_mbar_then_the_controller_tracks_a_sine(
    arm, node_process, ros_context, tmp_path
):
    urdf, q0, rotor_inertia, coulomb = ARMS[arm]
    params = tmp_path / f'{arm}.yaml'
    setup = subprocess.run(
        [
            str(FTDE), 'setup', '--urdf', str(urdf), '--q0', *_words(q0),
            '--armature', *_words(rotor_inertia), '--rate', f'{RATE_HZ:g}', '--measured-effort',
            '--samples', '500', '--out', str(params),
        ],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert setup.returncode == 0, setup.stdout + setup.stderr
    written = read_parameter_file(params, 'controller')
    joints = written['joints']
    limits = np.broadcast_to(np.array(written['effort_limits'], dtype=float), (len(joints),))
    assert written['thread_priority'] == LOOP_PRIORITY and written['use_measured_effort'] is True
    driver_arm = [
        f'urdf:={urdf}',
        'joints:=[' + ', '.join(joints) + ']',
        f'initial_positions:={_doubles(q0)}',
        f'rotor_inertia:={_doubles(rotor_inertia)}',
        f'viscous_friction:=[{VISCOUS}]',
        f'coulomb_friction:={_doubles(coulomb)}',
        'disturbance:=false',
        f'rate_hz:={RATE_HZ}',
        'brake_until_command:=true',
        'publish_effort:=true',
        f'thread_priority:={written["thread_priority"]}',  # the loop of a driver is realtime
        f'effort_limits:={_doubles(1.1 * limits)}',  # above the file's: the controller limits
    ]
    watcher = Watcher(ros_context)

    # tune-mbar on the stand-in
    driver = node_process('ftde_sim', 'driver_arm', *driver_arm)
    watcher.wait_for_arm(driver)
    shutil.copy(params, tmp_path / 'as_setup_wrote.yaml')
    tuner = node_process.command(
        [str(FTDE), 'tune-mbar', '--params', str(params), '--max-time', f'{TUNE_S:g}'],
        name='tune-mbar',
        keep_lines=True,
    )
    assert watcher.spin_until(lambda: not tuner.running(), TUNE_S + 2 * START_S), tuner.describe()
    assert tuner.wait(timeout=5.0) == 0, tuner.describe()
    print('\n'.join(line for line in tuner.lines if not line.startswith('[')))
    tuned = read_parameter_file(params, 'controller')
    assert tuned['inertia_bar'] != written['inertia_bar']
    assert {k: v for k, v in tuned.items() if k != 'inertia_bar'} == {
        k: v for k, v in written.items() if k != 'inertia_bar'
    }
    assert driver.stop(timeout=30.0) == 0, driver.describe()

    # the controller from the file alone (+ the sine about the setup pose), on a fresh arm
    watcher.take_controller()
    controller = node_process(
        'ftde_control',
        'controller',
        'state_decimation:=1',
        'reference.type:=sine',
        'reference.amplitude:=[0.1]',
        'reference.frequency_hz:=[0.25]',
        f'reference.offset:={_doubles(q0)}',
        ros_arguments=['--params-file', str(params)],
    )
    with LifecycleClient('controller', START_S, ros_context.get_domain_id()) as lifecycle:
        assert lifecycle.change_state('configure') == ('unconfigured', 'inactive')
        driver = node_process('ftde_sim', 'driver_arm', *driver_arm)
        watcher.wait_for_arm(driver)
        assert not watcher.commands  # nothing before activation
        assert lifecycle.change_state('activate') == ('inactive', 'active')
    blend = float(tuned['start_blend_time'])

    def tracked_long_enough():
        if not watcher.states:
            return False
        first = CONTROLLER_STATE_LAYOUT.split(watcher.states[0])[0]
        return CONTROLLER_STATE_LAYOUT.split(watcher.states[-1])[0] - first >= blend + 1 + TRACK_S

    assert watcher.spin_until(tracked_long_enough, 2 * START_S, controller, driver), (
        controller.describe()
    )
    assert controller.stop(timeout=30.0) == 0, controller.describe()
    assert driver.stop(timeout=30.0) == 0, driver.describe()
    rows = CONTROLLER_STATE_LAYOUT.rows(watcher.states)
    assert rows.joints == tuple(joints)
    judged = rows.t >= rows.t[0] + blend + 1.0
    max_error = np.abs(rows.field('error')[judged]).max(axis=0)
    torque = rows.field('torque')[judged]
    at_limit = float(np.mean(np.any(np.abs(torque) >= limits * (1 - 1e-6), axis=1)))
    hold = np.abs(rows.field('error')[~judged]).max(axis=0)  # the start blend and 1 s
    print(
        f'{arm} at {RATE_HZ:g} Hz, M-bar of tune-mbar: 0.1 rad 0.25 Hz sine over '
        f'{rows.t[judged][-1] - rows.t[judged][0]:.1f} s: max |e| per joint '
        f'{np.round(1e3 * max_error, 4).tolist()} mrad (blend and 1 s: '
        f'{np.round(1e3 * hold, 4).tolist()} mrad), {100 * at_limit:.2f} % of ticks at a limit'
    )
    # the controller logs every safe stop (ERROR, as on /diagnostics)
    assert 'safe stop' not in controller.log, controller.describe()
    assert 'Traceback' not in controller.log + driver.log
    assert 'command rejected' not in driver.log, driver.log[-2000:]
    sent = np.array(watcher.commands)
    assert sent.shape[1] == len(joints) and np.all(np.isfinite(sent))
    assert np.all(np.abs(sent) <= limits), np.abs(sent).max(axis=0)
    assert at_limit <= 0.005, at_limit
    assert np.all(max_error <= MAX_ERROR), max_error
