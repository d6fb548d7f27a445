"""The analytic two-link arm of eq. (23), integrated with classic RK4 under a held torque."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from ftde_control.core.models import TABLE1_ACTUAL, TwoLinkModel, TwoLinkParameters

from .base import PlantError


@dataclass(frozen=True)
class PaperDisturbance:
    """The disturbance of Section 4, elementwise: ``τ_d = a q̇² + b q + c`` (N·m).

    The paper's values are a = 0.5, b = 0.2, c = 0.1; all zero disables it.
    """

    velocity_squared: float = 0.5
    position: float = 0.2
    constant: float = 0.1

    def __call__(self, q: float, dq: float) -> float:
        return self.velocity_squared * dq * dq + self.position * q + self.constant


NO_DISTURBANCE = PaperDisturbance(0.0, 0.0, 0.0)


class TwoLinkPlant:
    """Eq. (23) plus τ_d, with the torque held over each step (ZOH, as a digital controller does).

    Integration is classic fourth-order Runge–Kutta with ``ceil(dt / max_step)`` equal
    substeps, so accuracy is set by ``max_step`` and not by the controller's rate. Under a
    held torque the dynamics are smooth, and at the default 0.5 ms the global error over the
    paper's 5 s run is below 1e-9 rad (test_plants.py checks it against scipy's DOP853).

    Args:
        parameters: arm parameters (Table 1 actual values by default; ``gravity`` optional).
        disturbance: τ_d as a function of one joint's (q, q̇); :data:`NO_DISTURBANCE` disables it.
        max_step: largest integration substep, s.
        joint_names: names of the two joints.
    """

    n_joints = 2

    def __init__(self, parameters: TwoLinkParameters = TABLE1_ACTUAL,
                 disturbance: PaperDisturbance = PaperDisturbance(), max_step: float = 5e-4,
                 joint_names: Sequence[str] = ('joint1', 'joint2')) -> None:
        if not max_step > 0.0:
            raise PlantError(f'max_step must be > 0, got {max_step!r}')
        if len(joint_names) != 2:
            raise PlantError(f'a two-link plant has 2 joint names, got {list(joint_names)}')
        self.model = TwoLinkModel(parameters)
        self.parameters = parameters
        self.disturbance_model = disturbance
        self.max_step = float(max_step)
        self.joint_names = tuple(joint_names)
        self.time = 0.0
        self._state = (0.0, 0.0, 0.0, 0.0)

    @property
    def position(self) -> np.ndarray:
        return np.array(self._state[:2])

    @property
    def velocity(self) -> np.ndarray:
        return np.array(self._state[2:])

    def reset(self, q: np.ndarray, dq: np.ndarray = (0.0, 0.0), t: float = 0.0) -> None:
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        if q.shape != (2,) or dq.shape != (2,) or not (np.isfinite(q).all() and np.isfinite(dq).all()):
            raise PlantError(f'reset needs finite q and dq of shape (2,), got {q!r}, {dq!r}')
        self._state = (float(q[0]), float(q[1]), float(dq[0]), float(dq[1]))
        self.time = float(t)

    def _derivative(self, state: Tuple[float, float, float, float], tau1: float,
                    tau2: float) -> Tuple[float, float, float, float]:
        q1, q2, dq1, dq2 = state
        d = self.disturbance_model
        ddq1, ddq2 = self.model.forward_dynamics_scalar(q1, q2, dq1, dq2, tau1 + d(q1, dq1), tau2 + d(q2, dq2))
        return dq1, dq2, ddq1, ddq2

    def step(self, torque: np.ndarray, dt: float) -> None:
        if not dt > 0.0 or not math.isfinite(dt):
            raise PlantError(f'dt must be finite and > 0, got {dt!r}')
        tau1, tau2 = float(torque[0]), float(torque[1])
        if not (math.isfinite(tau1) and math.isfinite(tau2)):
            raise PlantError(f'torque must be finite, got {torque!r}')
        substeps = max(1, math.ceil(dt / self.max_step - 1e-9))
        h = dt / substeps
        half = 0.5 * h
        sixth = h / 6.0
        q1, q2, v1, v2 = self._state
        accel = self.model.forward_dynamics_scalar
        d = self.disturbance_model
        a, b, c = d.velocity_squared, d.position, d.constant
        # Classic RK4, unrolled on plain floats: this loop is the reproduction's hot path.
        for _ in range(substeps):
            a11, a12 = accel(q1, q2, v1, v2, tau1 + a * v1 * v1 + b * q1 + c, tau2 + a * v2 * v2 + b * q2 + c)
            p1, p2, w1, w2 = q1 + half * v1, q2 + half * v2, v1 + half * a11, v2 + half * a12
            a21, a22 = accel(p1, p2, w1, w2, tau1 + a * w1 * w1 + b * p1 + c, tau2 + a * w2 * w2 + b * p2 + c)
            p1, p2, u1, u2 = q1 + half * w1, q2 + half * w2, v1 + half * a21, v2 + half * a22
            a31, a32 = accel(p1, p2, u1, u2, tau1 + a * u1 * u1 + b * p1 + c, tau2 + a * u2 * u2 + b * p2 + c)
            p1, p2, s1, s2 = q1 + h * u1, q2 + h * u2, v1 + h * a31, v2 + h * a32
            a41, a42 = accel(p1, p2, s1, s2, tau1 + a * s1 * s1 + b * p1 + c, tau2 + a * s2 * s2 + b * p2 + c)
            q1 += sixth * (v1 + 2.0 * w1 + 2.0 * u1 + s1)
            q2 += sixth * (v2 + 2.0 * w2 + 2.0 * u2 + s2)
            v1 += sixth * (a11 + 2.0 * a21 + 2.0 * a31 + a41)
            v2 += sixth * (a12 + 2.0 * a22 + 2.0 * a32 + a42)
        self._state = (q1, q2, v1, v2)
        self.time += dt

    def acceleration(self, torque: np.ndarray) -> np.ndarray:
        return np.array(self._derivative(self._state, float(torque[0]), float(torque[1]))[2:])

    def disturbance(self) -> np.ndarray:
        q1, q2, dq1, dq2 = self._state
        return np.array([self.disturbance_model(q1, dq1), self.disturbance_model(q2, dq2)])


def paper_two_link_plant(gravity: float = 0.0, max_step: float = 5e-4) -> TwoLinkPlant:
    """The plant of Section 4: Table 1 actual values, the paper's τ_d, at rest at q = (0.2, 0.2) rad."""
    parameters = TABLE1_ACTUAL if gravity == 0.0 else TwoLinkParameters(
        **{**TABLE1_ACTUAL.__dict__, 'gravity': gravity})
    plant = TwoLinkPlant(parameters, PaperDisturbance(), max_step)
    plant.reset(np.array([0.2, 0.2]), np.zeros(2))
    return plant
