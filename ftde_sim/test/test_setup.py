# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde setup`` as a user runs it, on two arms of pybullet_data, and its file on DDS.

The arms: the KUKA iiwa (kuka_iiwa/model.urdf, 7 joints) and the UFactory xArm 6
(xarm/xarm6_robot.urdf, 6 joints; example-robot-data's UR5 is not in the venv). Each with the
rotor inertia of geared drives (``--armature``), around a pose of its own (``--q0``). The file
must configure through the controller's own loader, and its M̄ (as written, rounded) must meet
check-mbar's goal in check-mbar's own closed loop around q0. PyBullet warns that the xArm's
link2 inertia is invalid and zeroes it, so that arm's simulation is not exactly the URDF's
model: TDE must cope, as on a real arm.
"""

import importlib.util
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy.node
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.analysis.arm_setup import REAL_ARM_SETTINGS, load_setup_file
from ftde_control.cli import main
from ftde_control.models import UrdfModel
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py import topics
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import CONTROLLER_STATE_QOS, FEEDBACK_QOS, RECORDER_QOS
from ftde_sim.mbar_check import MbarCheckOptions, prepare_check, verify

FTDE = Path(sys.executable).parent / 'ftde'
# located by its spec, not imported (see test_urdf_model_vs_pybullet.py)
DATA = Path(importlib.util.find_spec('pybullet_data').origin).parent
#: arm -> (URDF, q0, armature)
ARMS = {
    'iiwa': (
        DATA / 'kuka_iiwa' / 'model.urdf',
        (0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0),
        (0.5, 0.5, 0.3, 0.3, 0.1, 0.05, 0.05),
    ),
    'xarm6': (
        DATA / 'xarm' / 'xarm6_robot.urdf',
        (0.0, -0.5, -1.0, 0.0, 1.0, 0.0),
        (0.3, 0.3, 0.2, 0.2, 0.2, 0.2),
    ),
}
SAMPLES = 300
#: s a process gets to start (imports, DDS discovery) on a loaded machine
START_S = 60.0


def _words(values):
    return [f'{value:g}' for value in values]


def _setup_args(arm, out, *extra):
    urdf, q0, armature = ARMS[arm]
    return [
        'setup', '--urdf', str(urdf), '--q0', *_words(q0), '--armature', *_words(armature),
        '--samples', str(SAMPLES), '--out', str(out), *extra,
    ]  # fmt: skip


@pytest.fixture(scope='module', params=sorted(ARMS))
def written(request, tmp_path_factory):
    """Run ``ftde setup`` on an arm, as a user does; give (arm, its result, the file)."""
    out = tmp_path_factory.mktemp('setup') / f'{request.param}.yaml'
    result = subprocess.run(
        [str(FTDE), *_setup_args(request.param, out)], capture_output=True, text=True, timeout=300
    )
    return request.param, result, out


def test_the_file_configures_with_the_urdfs_joints_and_limits(written):
    arm, result, out = written
    assert result.returncode == 0, result.stdout + result.stderr
    assert f'wrote {out}' in result.stdout and 'meets the goal' in result.stdout
    urdf, q0, _ = ARMS[arm]
    model = UrdfModel.from_urdf(urdf)
    loaded = load_setup_file(out)  # build_config, supervision_from, start_checks: configure's
    assert loaded.warnings == ()
    v = loaded.values
    assert loaded.config.joints == model.joint_names and len(q0) == model.n_joints
    assert v['effort_limits'] == model.effort_limits.tolist()
    lower, upper = model.position_limits
    np.testing.assert_allclose(v['position_limits.lower'], lower + 0.05, atol=1e-6)
    np.testing.assert_allclose(v['position_limits.upper'], upper - 0.05, atol=1e-6)
    assert v['max_joint_speed'] == max(model.velocity_limits)
    assert v['thread_priority'] == LOOP_PRIORITY and v['use_measured_effort'] is False
    assert v['command_delay'] == 0.001 and v['feedback_timeout'] == 0.05
    assert {name: v[name] for name in REAL_ARM_SETTINGS} == REAL_ARM_SETTINGS
    assert len(v['inertia_bar']) == model.n_joints**2
    assert all(len(v[name]) == 1 for name in ('ft.l0', 'ft.l1', 'ft.l2'))
    header = out.read_text().split('\ncontroller:\n')[0]
    header = ' '.join(line.lstrip('# ') for line in header.splitlines())  # unwrapped
    assert f'{urdf.name}: <limit effort> of each joint' in header
    assert 'closed loop in PyBullet (live loop) meets its goal' in header


def test_its_mbar_as_written_meets_check_mbars_goal_around_q0(written):
    arm, result, out = written
    assert result.returncode == 0, result.stderr
    urdf, q0, armature = ARMS[arm]
    check = prepare_check(
        MbarCheckOptions(urdf=urdf, q0=q0, armature=armature, live_loop=True, samples=1)
    )
    verification = verify(check, load_setup_file(out).values['inertia_bar'])
    assert verification.meets(), (verification.max_error, verification.saturated_share)


@pytest.mark.parametrize(
    'change, message',
    [
        (('--urdf', 'no_such.urdf'), 'URDF not found: no_such.urdf'),
        (('--joints', 'lbr_iiwa_joint_1', 'no_such_joint'), "no movable joint 'no_such_joint'"),
        (('--q0', '0', '0.5'), '--q0 takes 7 values (one per joint), got 2'),
        (('--q0', '0', 'nan', '0', '-1', '0', '0.5', '0'), '--q0: every value must be finite'),
        (
            ('--q0', '0', '0.5', '0', '-1', '0', '0.5', '3.1'),
            'lbr_iiwa_joint_7 = 3.1 rad is outside',
        ),
        (('--rate', 'inf'), "argument --rate: must be a finite number > 0, got 'inf'"),
        (('--armature', '0.5', 'inf'), "argument --armature: must be a finite number, got 'inf'"),
        (('--armature', '0.5', '0.5'), '--armature takes 1 value (every joint) or 7'),
        (('--effort-scale', '2'), '--effort-scale must be a finite number > 0 and <= 1'),
    ],
)
def test_bad_input_exits_2_in_one_line_and_writes_nothing(tmp_path, capsys, change, message):
    out = tmp_path / 'arm.yaml'
    args = _setup_args('iiwa', out)
    if change[0] in args:  # the option replaced, values and all
        option = args.index(change[0])
        end = next((i for i in range(option + 1, len(args)) if args[i].startswith('--')), len(args))
        args[option:end] = change
    else:
        args += change
    try:
        code = main(args)
    except SystemExit as exited:  # argparse's usage error (--rate: as every rate option of ftde)
        code = exited.code
    assert code == 2
    errors = [line for line in capsys.readouterr().err.splitlines() if line.startswith('ftde')]
    assert len(errors) == 1 and errors[0].startswith('ftde setup: '), errors
    assert message in errors[0], errors
    assert list(tmp_path.iterdir()) == []  # not the file, nor a temporary one


def _lifecycle(context, spin, *args):
    """Run ``ftde lifecycle ARGS`` while ``spin(seconds)`` takes the test's messages."""
    env = {**os.environ, 'ROS_DOMAIN_ID': str(context.get_domain_id())}
    with tempfile.TemporaryFile('w+') as output:
        process = subprocess.Popen(
            [str(FTDE), 'lifecycle', *args], env=env, stdout=output, stderr=subprocess.STDOUT
        )
        deadline = time.monotonic() + 120.0
        while process.poll() is None and time.monotonic() < deadline:
            spin(0.05)
        if process.poll() is None:
            process.kill()
        process.wait()
        output.seek(0)
        return process.returncode, output.read()


@pytest.mark.slow
def test_the_controller_holds_the_iiwa_from_the_file_alone(
    ros_context, node_process, tmp_path, capsys
):
    """The controller started with only the file, against driver_arm on the iiwa's URDF.

    The file as setup writes it, realtime priority included, and the driver's loop at that
    priority too, as in test_real_arm_guide.py: at normal priority, beside other tests on a
    2-core machine (load 5), both loops missed a third of their 1 kHz ticks (up to 17 ms
    apart) and the iiwa's hold lasted 1-4 s before a position jump stopped it.
    """
    out = tmp_path / 'iiwa.yaml'
    assert main(_setup_args('iiwa', out, '--no-verify')) == 0  # (the check: tests above)
    capsys.readouterr()
    urdf, q0, armature = ARMS['iiwa']
    values = load_setup_file(out).values
    joints = values['joints']
    node = rclpy.node.Node('setup_watcher', context=ros_context)
    commands, states = [], []
    node.create_subscription(
        Float64MultiArray,
        topics.EFFORT_COMMANDS,
        lambda msg: commands.append(list(msg.data)),
        RECORDER_QOS,
    )
    node.create_subscription(
        Float64MultiArray, topics.CONTROLLER_STATE_RESOLVED, states.append, CONTROLLER_STATE_QOS
    )
    arm_states = []  # one is enough: the arm is up (then the subscription goes)
    subscription = node.create_subscription(
        JointState, topics.JOINT_STATES, lambda msg: arm_states.append(1), FEEDBACK_QOS
    )
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)

    def spin(seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.005)

    def spin_until(condition, timeout):
        deadline = time.monotonic() + timeout
        while not condition() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.005)
        return bool(condition())

    controller = node_process(
        'ftde_control', 'controller', ros_arguments=['--params-file', str(out)]
    )
    driver = None
    try:
        code, text = _lifecycle(ros_context, spin, 'controller', 'configure', '--timeout', '60')
        assert code == 0 and 'unconfigured -> inactive' in text, (text, controller.describe())
        driver = node_process(
            'ftde_sim',
            'driver_arm',
            f'urdf:={urdf}',
            'joints:=[' + ', '.join(joints) + ']',
            f'initial_positions:={list(map(float, q0))}',  # doubles, as ROS parses them
            f'rotor_inertia:={list(map(float, armature))}',
            # the URDF's <dynamics damping>, as in check-mbar's live loop
            f'viscous_friction:={UrdfModel.from_urdf(urdf).damping.tolist()}',
            'disturbance:=false',
            'rate_hz:=1000.0',  # the file's rate_hz
            'brake_until_command:=true',
            f'thread_priority:={LOOP_PRIORITY}',  # a driver's loop is realtime
            'effort_limits:=[320.0]',  # above the file's (the URDF's 300 N m)
        )
        assert spin_until(lambda: arm_states, START_S), driver.describe()  # the arm is up
        node.destroy_subscription(subscription)
        code, text = _lifecycle(ros_context, spin, 'controller', 'activate')
        assert code == 0 and 'inactive -> active' in text, (text, controller.describe())
        assert spin_until(lambda: states, 30.0), (controller.describe(), driver.describe())
        # 2 s of hold (of the pose measured at activation: the start blend has no gap to close)
        # (a stall of the machine longer than feedback_timeout, 50 ms, stops it safely: the
        # controller's log says so)
        held_for = lambda: states[-1].data[0] - states[0].data[0]  # noqa: E731
        assert spin_until(lambda: held_for() >= 2.0, 30.0), (
            f'held for {held_for():.2f} s only',
            controller.describe(),
            driver.describe(),
        )
        held = CONTROLLER_STATE_LAYOUT.rows(states)
        running = controller.poll() is None and driver.poll() is None
    finally:
        controller_code = controller.stop(signal.SIGINT, timeout=30.0)
        if driver is not None:
            driver.stop(signal.SIGINT, timeout=30.0)
        node.destroy_node()
    assert running and controller_code == 0, controller.describe()
    # the controller logs every safe stop (ERROR, as on /diagnostics)
    assert 'safe stop' not in controller.log, controller.describe()
    assert 'Traceback' not in controller.log + driver.log
    assert held.joints == tuple(joints) and held.t[-1] - held.t[0] >= 2.0, held.t[[0, -1]]
    error = np.max(np.abs(held.field('error')), axis=0)
    print(
        'hold of the iiwa from the setup file: max |error| per joint '
        + ', '.join(f'{e:.2g}' for e in error)
        + ' rad'
    )
    assert np.all(error < 0.02), error  # the check's live loop: 2e-5 rad; a busy machine: more
    sent = np.array(commands)
    limits = np.array(values['effort_limits'])
    assert sent.shape[1] == len(joints) and np.all(np.abs(sent) <= limits), sent.max(axis=0)
    assert 'command rejected' not in driver.log, driver.log[-2000:]


def test_a_check_that_misses_its_goal_exits_1_and_says_so_in_the_file(tmp_path, capsys):
    # the iiwa around the middle without the drives' rotor inertia: in the live loop the
    # proposal hits the torque limits (docs/real_arm.md, "Choosing M-bar")
    out = tmp_path / 'iiwa.yaml'
    urdf = ARMS['iiwa'][0]
    code = main(['setup', '--urdf', str(urdf), '--samples', str(SAMPLES), '--out', str(out)])
    captured = capsys.readouterr()
    assert code == 1, captured.out + captured.err
    assert 'MISSES the goal' in captured.out and 'do not move the arm' in captured.err
    header = out.read_text().split('\ncontroller:\n')[0]
    assert 'MISSES its goal' in ' '.join(line.lstrip('# ') for line in header.splitlines())
    load_setup_file(out)  # a file that configures all the same: the check judges M-bar only


def test_a_proposal_past_the_live_loops_margin_is_backed_off_until_it_meets_the_goal(
    tmp_path, capsys
):
    # the iiwa with its drives at 500 Hz: the proposal (its radius has no one-period lag) hit
    # the torque limits on 1.4 % of the samples in the live loop, and setup exited 1; 0.7 times
    # it tracks to 7 µrad (issue 23)
    out = tmp_path / 'iiwa.yaml'
    code = main(_setup_args('iiwa', out, '--rate', '500'))
    captured = capsys.readouterr()
    assert code == 0, captured.out + captured.err
    assert 'the proposal MISSES the goal' in captured.out
    assert 'backed off to 0.7 times it' in captured.out, captured.out
    assert 'closed loop (live loop): meets the goal' in captured.out, captured.out
    header = out.read_text().split('\ncontroller:\n')[0]
    header = ' '.join(line.lstrip('# ') for line in header.splitlines())
    assert "ftde check-mbar's proposal times 0.7 (the proposal itself missed" in header, header
    assert 'closed loop in PyBullet (live loop) meets its goal' in header
    urdf, q0, armature = ARMS['iiwa']
    check = prepare_check(
        MbarCheckOptions(urdf=urdf, q0=q0, armature=armature, live_loop=True, rate=500.0)
    )
    written = np.reshape(load_setup_file(out).values['inertia_bar'], (7, 7))
    assert verify(check, written).meets()
