# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Closed-loop check of a constant M̄ on a URDF arm in PyBullet (``ftde check-mbar``).

The (A5) norm and the TDE error map (:mod:`ftde_control.analysis.mbar`) leave the outer loop
out, so a proposed M̄ is run here: the URDF in :class:`~ftde_sim.plants.PybulletArm` (gravity
(0, 0, −9.81) by default), the law of :func:`ftde_control.core.make_controller` with that M̄
and the URDF's effort limits, at the control rate, offline (:func:`simulate`), tracking
``q_d,i = q0,i + a sin(π t + i π/4)``, i = 1..n, from q0 at rest. The reference starts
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

from ftde_control.analysis.simulate import simulate
from ftde_control.core import SineReference, make_controller
from ftde_control.core.errors import InputError, NumericalError, ParameterError
from ftde_control.models import STANDARD_GRAVITY, UrdfModel

from .plants import PlantError, PybulletArm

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


def verification_start(model: UrdfModel, amplitude: float) -> Tuple[np.ndarray, np.ndarray]:
    """Return the start pose q0 (mid-range, 0 for a continuous joint) and the amplitudes a (n,).

    The amplitude per joint is ``amplitude`` or less, so that ``q0 ± a`` stays within the limits.
    """
    lower, upper = (np.array(x, dtype=float) for x in model.position_limits)
    finite = np.isfinite(lower) & np.isfinite(upper)
    q0 = np.where(finite, 0.5 * (np.where(finite, lower, 0.0) + np.where(finite, upper, 0.0)), 0.0)
    half_range = np.where(finite, 0.5 * (upper - lower), np.inf)
    return q0, np.minimum(amplitude, 0.9 * half_range)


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
) -> Verification:
    """Run ``law`` with M̄ on the URDF in PyBullet and measure tracking and saturation.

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
    q0, amplitudes = verification_start(model, amplitude)
    reference = SineReference(
        n,
        amplitude=amplitudes,
        frequency_hz=0.5,
        offset=q0,
        phase=math.pi / 4.0 * np.arange(1, n + 1),
    )
    plant = PybulletArm(urdf, gravity=gravity, joint_names=model.joint_names)
    try:
        plant.reset(q0)
        record = simulate(controller, plant, reference, duration, rate_hz)
    except (PlantError, InputError, NumericalError):  # the arm or the law diverged
        infinite = np.full(n, np.inf)
        return Verification(
            model.joint_names, infinite, infinite, 1.0, True, duration, settle_time, rate_hz
        )
    finally:
        plant.close()
    error = record.q - record.q_ref
    settled = record.t >= record.t[0] + settle_time
    limits = np.asarray(model.effort_limits, dtype=float)
    at_limit = np.any(np.abs(record.torque) >= limits * (1.0 - 1e-9), axis=1)
    late = record.t >= record.t[0] + 0.5
    finite = bool(np.all(np.isfinite(error)))
    return Verification(
        joints=model.joint_names,
        max_error=np.max(np.abs(error[settled]), axis=0) if finite else np.full(n, np.inf),
        rms_error=np.sqrt(np.mean(error[settled] ** 2, axis=0)) if finite else np.full(n, np.inf),
        saturated_share=float(np.mean(at_limit[late])),
        diverged=not finite,
        duration=duration,
        settle_time=settle_time,
        rate_hz=rate_hz,
    )
