# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""`ftde demo --robot/--urdf`: URDF arms under gravity through the real nodes over DDS.

Three arms the controller was not written for, each for a short lockstep run (so the numbers do
not depend on the machine's load): a 3-joint arm written here (its joints given in reverse
order, one with a small range), the xArm 6 and the KUKA iiwa of ``pybullet_data``. Each run
must track its reference q0 + a sin(pi t + i pi/4) within 1e-3 rad once the 0.5 s start blend
is over, within the URDF's effort limits, with every sample in the bag.
"""

import importlib.util
import json
import os
import subprocess
from pathlib import Path
from typing import List

import numpy as np
import pytest
import yaml

from ftde_control.analysis.bags import load_run
from ftde_control.cli import main
from ftde_control.processes import find_executable

PYBULLET_DATA = Path(importlib.util.find_spec('pybullet_data').origin).parent
XARM6 = PYBULLET_DATA / 'xarm' / 'xarm6_robot.urdf'
PANDA = PYBULLET_DATA / 'franka_panda' / 'panda.urdf'
DURATION_S = 1.5
SETTLED_FROM_S = 0.5

THREE_JOINT_URDF = """<?xml version="1.0"?>
<robot name="three_joint_test_arm">
  <link name="base">
    <inertial><mass value="2.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit effort="80" lower="-2.5" upper="2.5" velocity="5"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit effort="60" lower="0.5" upper="2.0" velocity="5"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0 0 0.15"/><mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="fore"/><child link="hand"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit effort="20" lower="-0.2" upper="0.2" velocity="5"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.5"/>
      <inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
"""


def _ftde_demo(arguments: List[str], timeout: float = 150.0) -> subprocess.CompletedProcess:
    return subprocess.run(
        [find_executable('ftde_control', 'ftde'), 'demo', *arguments],
        env={**os.environ, 'PYTHONUNBUFFERED': '1'},
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _run(out: Path, arm: List[str]) -> dict:
    """Run the demo on ``arm`` (its --robot/--urdf/--joints), check the run; return metrics.json."""
    done = _ftde_demo([*arm, '--duration', f'{DURATION_S:g}', '--out', str(out)])
    assert done.returncode == 0, done.stdout + done.stderr
    summary = json.loads((out / 'metrics.json').read_text())
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}
    assert summary['recording_complete']  # every step from t = 0
    assert summary['samples'] == round(DURATION_S * 1000.0)
    joints = summary['arm']['joints']
    n = len(joints)
    assert summary['recorded_joints'] == joints  # columns of the bag, in command order
    # the controller ran on n joints with a full n x n M-bar and the URDF's effort limits
    params = yaml.safe_load((out / 'params.yaml').read_text())
    controller = params['controller']['ros__parameters']
    assert controller['joints'] == joints and len(controller['inertia_bar']) == n * n
    assert controller['effort_limits'] == summary['arm']['effort_limits_nm']
    assert params['arm_sim']['ros__parameters']['gravity'] == [0.0, 0.0, -9.81]
    # the reference: blended from the measured pose, then q0 + a sin(pi t + i pi/4) per joint
    record = load_run(out / 'bag')
    q0 = np.array(summary['arm']['initial_positions_rad'])
    amplitude = np.array(summary['arm']['amplitude_rad'])
    np.testing.assert_allclose(record.q_ref[0], q0, atol=1e-12)
    after = record.t >= SETTLED_FROM_S
    t = record.t[after, np.newaxis]
    expected = q0 + amplitude * np.sin(np.pi * t + np.arange(n) * np.pi / 4.0)
    np.testing.assert_allclose(record.q_ref[after], expected, atol=1e-9)
    # tracking after the blend, torque within every joint's limit, the printed figures
    settled = summary['settled']
    assert settled['from_s'] == SETTLED_FROM_S
    assert max(settled['max_abs_error_rad']) <= 1e-3, settled
    assert settled['at_torque_limit_fraction'] <= 0.01
    limits = np.array(summary['arm']['effort_limits_nm'])
    assert np.all(np.abs(record.torque) <= limits * (1.0 + 1e-12))
    assert summary['metrics']['response_time_s'] is not None
    for name in joints:
        assert name in done.stdout
    assert 'of samples at a torque limit' in done.stdout
    assert (out / 'overview.png').stat().st_size > 0
    return summary


def test_three_joint_urdf_written_here_joints_in_reverse_order(tmp_path):
    urdf = tmp_path / 'three_joint.urdf'
    urdf.write_text(THREE_JOINT_URDF)
    joints = ['wrist', 'shoulder_pitch', 'shoulder_yaw']  # the URDF's order reversed
    summary = _run(tmp_path / 'out', ['--urdf', str(urdf), '--joints', *joints])
    arm = summary['arm']
    assert arm['joints'] == joints
    assert arm['effort_limits_nm'] == [20.0, 60.0, 80.0]
    # the wrist's range of 0.4 rad gets a fifth of it as amplitude; the pitch starts inside
    # its range [0.5, 2] by the amplitude and a margin, where gravity loads it
    np.testing.assert_allclose(arm['amplitude_rad'], [0.08, 0.3, 0.3])
    np.testing.assert_allclose(arm['initial_positions_rad'], [0.0, 0.9, 0.0])


def test_xarm6_all_movable_joints_by_default(tmp_path):
    summary = _run(tmp_path / 'out', ['--urdf', str(XARM6)])
    assert summary['arm']['joints'] == [f'joint{i}' for i in range(1, 7)]
    assert summary['arm']['effort_limits_nm'] == [50.0, 50.0, 32.0, 32.0, 32.0, 20.0]


def test_iiwa(tmp_path):
    summary = _run(tmp_path / 'out', ['--robot', 'iiwa'])
    assert summary['arm']['joints'] == [f'lbr_iiwa_joint_{i}' for i in range(1, 8)]
    assert summary['arm']['effort_limits_nm'] == [300.0] * 7


def test_panda_its_arm_joints_by_default_and_its_fingers_held(tmp_path):
    """A gripper's prismatic joints are held where they start; the seven arm joints track.

    Its 12 N m wrist limits slow the start: the window opens at 1 s, not 0.5 s.
    """
    out = tmp_path / 'out'
    done = _ftde_demo(['--urdf', str(PANDA), '--duration', '2', '--out', str(out)])
    assert done.returncode == 0, done.stdout + done.stderr
    summary = json.loads((out / 'metrics.json').read_text())
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}
    assert summary['recording_complete'] and summary['samples'] == 2000
    assert summary['arm']['joints'] == [f'panda_joint{i}' for i in range(1, 8)]
    record = load_run(out / 'bag')
    late = record.t >= 1.0
    assert np.abs(record.q[late] - record.q_ref[late]).max() <= 1e-3
    limits = np.array(summary['arm']['effort_limits_nm'])
    assert np.all(np.abs(record.torque) <= limits * (1.0 + 1e-12))


@pytest.mark.parametrize(
    'arguments, code, message',
    [
        (
            ['--robot', 'iiwa', '--joints', 'lbr_iiwa_joint_1', 'elbow'],
            1,
            "no movable joint 'elbow'",
        ),
        (['--joints', 'joint1'], 1, '--joints selects joints of a --robot or --urdf arm'),
        (['--urdf', 'no/such/arm.urdf'], 1, 'URDF not found'),
        (['--robot', 'iiwa', '--urdf', str(XARM6)], 2, 'not allowed with argument'),
        (['--robot', 'iiwa', '--backend', 'analytic'], 1, 'pybullet backend'),
    ],
)
def test_bad_arm_arguments_fail_clearly_before_any_node_starts(
    tmp_path, capsys, arguments, code, message
):
    # in-process (``ftde`` is ftde_control.cli:main): nothing starts, so no process is needed
    try:
        returned = main(['demo', *arguments, '--out', str(tmp_path / 'out')])
    except SystemExit as exit_:  # argparse's usage errors
        returned = exit_.code
    captured = capsys.readouterr()
    assert returned == code, captured.out + captured.err
    assert message in captured.err
    assert 'Traceback' not in captured.err
    assert 'started' not in captured.out
    assert not (tmp_path / 'out').exists()
