# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The runtime tests' test arms, their configuration, and the loop that feeds them.

:class:`Arm` is a unit-inertia double integrator per joint under a gravity-like load;
:class:`ReportingArm` reports the effort it applies, :class:`LateArm` applies each command one
period late. :func:`make` builds a :class:`ControllerRuntime` for them from :data:`ARM`,
:func:`feed` runs the closed loop.
"""

import numpy as np

from ftde_control.config import build_config, controller_schema
from ftde_control.runtime import ControllerRuntime, supervision_from

JOINTS = ('joint1', 'joint2')
DT = 1e-3
T0 = 1000.0  # stamps and the ROS clock, s (a wall clock would be ~1.7e9)
#: parameters for the test arm below (inertia 2 kg m^2: M-bar 1.5 keeps (A5), 0.25 < 1)
#: and ~/state with every command (state_decimation 1), which these tests read
ARM = {
    'effort_limits': [300.0, 300.0],
    'law': 'tdc',
    'inertia_bar': [1.5, 1.5],
    'state_decimation': 1,
}


def make(**values):
    """Return a configured runtime, activated at steady time 0."""
    values = {**ARM, **values}
    checked = controller_schema().validate(values)
    runtime = ControllerRuntime(build_config(checked), supervision_from(checked, 2))
    runtime.activate(0.0)
    return runtime


def change(runtime, **values):
    """Set runtime parameters, as the node does after validating them."""
    checked = controller_schema().validate({**ARM, **values})
    runtime.reconfigure(build_config(checked), supervision_from(checked, 2))


class Arm:
    """A unit-inertia double integrator per joint, with gravity-like load, stepped at 1 kHz."""

    def __init__(self, q=(0.3, -0.2)):
        self.q, self.dq, self.t = np.array(q, dtype=float), np.zeros(2), T0
        self.torque = np.zeros(2)

    def step(self):
        ddq = self.torque / 2.0 - np.array([3.0, 1.0])
        self.dq = self.dq + DT * ddq
        self.q = self.q + DT * self.dq
        self.t += DT

    def state(self):
        return dict(
            stamp=self.t,
            names=list(JOINTS),
            positions=self.q.tolist(),
            velocities=self.dq.tolist(),
            efforts=[],
        )


def feed(runtime, arm, steps, now, apply=True):
    """Run the loop: the arm publishes, the runtime commands; returns (outputs, steady now)."""
    outputs = []
    for _ in range(steps):
        arm.step()
        now += DT
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        out += runtime.on_tick(now)
        for output in out:
            if apply:
                arm.torque = output.torque
        outputs += out
    return outputs, now


def torques(outputs):
    return np.array([o.torque for o in outputs])


class ReportingArm(Arm):
    """The test arm, reporting the effort it applies (as ``use_measured_effort`` expects)."""

    def __init__(self, q=(0.3, -0.2), applies=True):
        super().__init__(q)
        self.applies = applies

    def state(self):
        return {**super().state(), 'efforts': self.torque.tolist()}


def feed_reporting(runtime, arm, steps, now):
    """As :func:`feed`, but an arm that does not apply the commands keeps zero torque."""
    return feed(runtime, arm, steps, now, apply=arm.applies)


class LateArm(Arm):
    """The test arm with inertia 1 kg m^2 (M-bar 1.5: (A5) holds in lockstep), commanded late.

    The torque that answers a sample acts from the next sample on, one period late: a driver
    that writes each command at its next cycle (ros2_control's read, update, write).
    """

    def step(self):
        ddq = self.torque / 1.0 - np.array([3.0, 1.0])
        self.dq = self.dq + DT * ddq
        self.q = self.q + DT * self.dq
        self.t += DT
