# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Closed-loop check of a constant M̄ on a URDF arm in PyBullet (``ftde check-mbar``).

The (A5) norm and the TDE error map (:mod:`ftde_control.analysis.mbar`) leave the outer loop
out, so a proposed M̄ is run here: the URDF in :class:`~ftde_sim.plants.PybulletArm` (gravity
(0, 0, −9.81) by default) with the rotor inertia given (``armature``), the law of
:func:`ftde_control.core.make_controller` with that M̄ and the URDF's effort limits, at the
control rate, offline, tracking ``q_d,i = q0,i + a sin(π t + i π/4)``, i = 1..n, from q0 at
rest (q0: the middle of the limits or the ``center`` given).

By default the loop is lockstep (:func:`~ftde_control.analysis.simulate`: each torque acts
from its own sample on) and the arm has no friction. With ``live_loop`` (or
``measured_effort``) it runs as the live loop will
(:func:`ftde_control.analysis.live_loop.simulate_live_loop`), with the URDF's joint damping
and friction: the torque computed from a sample acts from the next sample on, one period late,
as with ``driver_arm`` or ros2_control's read–update–write. The law is told so
(``command_delay`` of one period) unless it uses the measured effort (``measured_effort``: the
arm reports the torque in force when it samples, as ``use_measured_effort`` does). The
reference starts
with a step (q_d(0) = q0 + a sin(i π/4), up to a from the pose), unlike the demo's blended
start: the errors are taken after ``settle_time`` and the saturation after 0.5 s, so the
step tests how the law recovers from a large error, and the figures judge the settled loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from ftde_control.analysis.live_loop import LiveLoopScenario, simulate_live_loop
from ftde_control.analysis.simulate import simulate
from ftde_control.core import SineReference, make_controller
from ftde_control.core.errors import InputError, NumericalError, ParameterError
from ftde_control.models import STANDARD_GRAVITY, UrdfModel

from .plants import PlantError, PybulletArm
from .plants.actuators import ActuatorDynamics

#: the goal of ``ftde check-mbar``: steady max |e| per joint, rad, and share of limited samples
ERROR_GOAL = 1e-3
SATURATION_GOAL = 0.01


@dataclass(frozen=True)
class Verification:
    """The result of :func:`verify_mbar`.

    Attributes:
        joints: joint names, in the order of the arrays.
        max_error: max |q − q_d| per joint after the settling time, shape (n,), rad.
        rms_error: RMS of q − q_d per joint after the settling time, shape (n,), rad.
        saturated_share: share of samples after 0.5 s with some joint's torque at its limit.
        diverged: the simulation or the law failed (non-finite state); the errors are inf.
        duration, settle_time, rate_hz: the run's simulated seconds, settling time (s), Hz.
    """

    joints: Tuple[str, ...]
    max_error: np.ndarray
    rms_error: np.ndarray
    saturated_share: float
    diverged: bool
    duration: float
    settle_time: float
    rate_hz: float

    def meets(self, error_goal: float = ERROR_GOAL, saturation_goal: float = SATURATION_GOAL):
        """Whether every joint's max |e| <= error_goal and the saturated share <= its goal."""
        return (
            not self.diverged
            and bool(np.all(self.max_error <= error_goal))
            and self.saturated_share <= saturation_goal
        )


def verification_start(
    model: UrdfModel, amplitude: float, center: Optional[ArrayLike] = None
) -> Tuple[np.ndarray, np.ndarray]:
    """Return the start pose q0 and the amplitudes a (n,), rad.

    q0 is ``center`` (n values within the limits, e.g. checked by
    :func:`~ftde_control.analysis.mbar.work_configuration`), by default the middle of the
    limits (0 for a continuous joint). The amplitude per joint is ``amplitude`` or less, so
    that ``q0 ± a`` stays within 90 % of the way to the nearer limit.
    """
    lower, upper = (np.array(x, dtype=float) for x in model.position_limits)
    finite = np.isfinite(lower) & np.isfinite(upper)
    if center is None:
        q0 = np.where(
            finite, 0.5 * (np.where(finite, lower, 0.0) + np.where(finite, upper, 0.0)), 0.0
        )
    else:
        q0 = np.array(center, dtype=float).reshape(model.n_joints)
    room = np.minimum(q0 - lower, upper - q0)  # inf for a continuous joint
    return q0, np.minimum(amplitude, 0.9 * np.maximum(room, 0.0))


def verify_mbar(
    urdf: Path,
    inertia_bar: ArrayLike,
    *,
    joints: Optional[Sequence[str]] = None,
    law: str = 'ft_tde_ob',
    rate_hz: float = 1000.0,
    duration: float = 2.5,
    settle_time: float = 1.0,
    amplitude: float = 0.3,
    gravity: Sequence[float] = STANDARD_GRAVITY,
    law_parameters: Optional[Dict[str, Any]] = None,
    center: Optional[ArrayLike] = None,
    armature: Optional[ArrayLike] = None,
    live_loop: bool = False,
    measured_effort: bool = False,
) -> Verification:
    """Run ``law`` with M̄ on the URDF in PyBullet, as the live loop will; measure the tracking.

    Args:
        urdf: the arm's URDF.
        inertia_bar: M̄, kg·m²: n values (a diagonal) or (n, n) (or n² values, row-major).
        joints: the joints to actuate, in M̄'s order (default: every movable joint).
        law: a law with TDE (``ft_tde_ob``, ``ft_tde``, ``tdc``).
        rate_hz: control rate, Hz.
        duration: simulated seconds (> settle_time).
        settle_time: errors are measured from this time on, s.
        amplitude: sine amplitude a, rad (reduced where a joint's range is smaller).
        gravity: m/s² in the URDF's root frame.
        law_parameters: further keyword arguments of :func:`make_controller` (gains).
        center: the start pose q0 the sine is centred on, n values, rad (default: the middle
            of the limits; see :func:`verification_start`).
        armature: reflected rotor inertia per joint the arm has and its URDF lacks, n values,
            kg·m², >= 0 (default none).
        live_loop: run as the live loop will: each command one period late, the law told so
            (``command_delay``), the URDF's joint damping and friction on the arm.
        measured_effort: as ``live_loop``, but the law gets the effort the arm applies
            (``use_measured_effort``) and no command delay.

    Returns:
        :class:`Verification`.

    Raises:
        UrdfModelError: the URDF cannot be read or a joint is unknown.
        ParameterError: a bad M̄, law, gain or time.
    """
    if not 0.0 <= settle_time < duration:
        raise ParameterError(f'need 0 <= settle_time < duration, got {settle_time}, {duration}')
    model = UrdfModel.from_urdf(urdf, joints, gravity=gravity)
    n = model.n_joints
    matrix = np.asarray(inertia_bar, dtype=float)
    if matrix.size == n * n:
        matrix = matrix.reshape(n, n)
    controller = make_controller(
        law,
        n,
        inertia_bar=matrix,
        effort_limits=model.effort_limits,
        **(law_parameters or {}),
    )
    q0, amplitudes = verification_start(model, amplitude, center)
    reference = SineReference(
        n,
        amplitude=amplitudes,
        frequency_hz=0.5,
        offset=q0,
        phase=math.pi / 4.0 * np.arange(1, n + 1),
    )
    live = live_loop or measured_effort
    actuators = ActuatorDynamics.per_joint(
        n,
        rotor_inertia=(0.0,) if armature is None else np.asarray(armature, dtype=float).tolist(),
        viscous_friction=np.asarray(model.damping, dtype=float).tolist() if live else (0.0,),
        coulomb_friction=np.asarray(model.friction, dtype=float).tolist() if live else (0.0,),
    )
    plant = PybulletArm(urdf, gravity=gravity, joint_names=model.joint_names, actuators=actuators)
    diverged = Verification(
        model.joint_names,
        np.full(n, np.inf),
        np.full(n, np.inf),
        1.0,
        True,
        duration,
        settle_time,
        rate_hz,
    )
    try:
        plant.reset(q0)
        if not live:
            record = simulate(controller, plant, reference, duration, rate_hz)
        else:
            scenario = LiveLoopScenario(
                period=1.0 / rate_hz,
                duration=duration,
                command_delay=1.0,  # the next sample's tick applies it
                effort_feedback=measured_effort,
                delay_compensation='none' if measured_effort else 'nominal',
                settle_time=settle_time,
            )
            result = simulate_live_loop(controller, plant, reference, scenario)
    except (PlantError, InputError, NumericalError):  # the arm or the law diverged
        return diverged
    finally:
        plant.close()
    if not live:
        elapsed, error, torque = record.t - record.t[0], record.q - record.q_ref, record.torque
        return _measured(model, diverged, elapsed, error, torque)
    if result.diverged:
        return diverged
    return _measured(
        model, diverged, result.sample_time - result.sample_time[0], result.error, result.torque
    )


def _measured(
    model: UrdfModel,
    template: Verification,
    elapsed: np.ndarray,
    error: np.ndarray,
    torque: np.ndarray,
) -> Verification:
    """Reduce a run to its :class:`Verification`.

    Args:
        model: the arm (its effort limits, N·m).
        template: the run's :class:`Verification` if it diverged (its settings are kept).
        elapsed: time of each sample since the start, (m,), s.
        error: q − q_d at each sample, (m, n), rad.
        torque: the commands, (k, n) with k <= m, N·m.
    """
    if not np.all(np.isfinite(error)):
        return template
    settled = error[elapsed >= template.settle_time]
    limits = np.asarray(model.effort_limits, dtype=float)
    at_limit = np.any(np.abs(torque) >= limits * (1.0 - 1e-9), axis=1)
    late = elapsed[: len(at_limit)] >= 0.5
    return Verification(
        joints=template.joints,
        max_error=np.max(np.abs(settled), axis=0),
        rms_error=np.sqrt(np.mean(settled**2, axis=0)),
        saturated_share=float(np.mean(at_limit[late])),
        diverged=False,
        duration=template.duration,
        settle_time=template.settle_time,
        rate_hz=template.rate_hz,
    )
