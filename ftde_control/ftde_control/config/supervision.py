# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The supervision parameters: what guards the arm around the law (limits, gate, stops, blends).

Pure Python (no rclpy). :func:`supervision_from` reads them from the node's validated
parameter values (the schema, ``ftde_control/parameters/controller.yaml``, holds their
defaults and ranges) and checks what a schema cannot (a NaN in a list, lower >= upper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ..core.errors import ParameterError
from ..core.linalg import FloatArray
from . import ControllerConfig

#: the arms ``nominal_model`` can name
NOMINAL_MODELS = ('paper_two_link', 'urdf')


@dataclass(frozen=True)
class Supervision:
    """The supervision parameters (the schema's; see docs/parameters.md).

    Attributes:
        allow_unlimited_effort: run without effort limits (a simulation).
        max_torque_rate: N·m/s per joint, or ``None``.
        position_lower, position_upper: rad per joint, or ``None``.
        max_joint_speed: rad/s, the gate's bound on position jumps.
        stop_hold_time: s of repeated zero torque after a stop.
        start_blend_time: s of the blend from the measured pose (0: none at activation;
            a resume then blends over ``change_blend_time``).
        change_blend_time: s of a runtime change's cross-fade (> 0).
        effort_mismatch_timeout: s of reported efforts away from every torque sent before a
            safe stop (use_measured_effort, with effort limits); 0: no such check.
        effort_mismatch_tolerance: the check's tolerance, a fraction of each effort limit.
        nominal_model: the arm, if known (``'paper_two_link'``), or ``None``.
    """

    allow_unlimited_effort: bool
    max_torque_rate: Optional[FloatArray]
    position_lower: Optional[FloatArray]
    position_upper: Optional[FloatArray]
    max_joint_speed: float
    stop_hold_time: float
    start_blend_time: float
    change_blend_time: float
    effort_mismatch_timeout: float
    effort_mismatch_tolerance: float
    nominal_model: Optional[str]


def _finite_positive(name: str, value: float, zero: bool = False) -> float:
    value = float(value)
    if math.isnan(value) or value < 0.0 or (value == 0.0 and not zero) or math.isinf(value):
        raise ParameterError(f'{name} must be finite and {">=" if zero else ">"} 0, got {value!r}')
    return value


def _joint_values(name: str, values: Optional[Sequence[float]], n: int) -> Optional[FloatArray]:
    if values is None:
        return None
    array = np.asarray(values, dtype=float).ravel()
    if array.size not in (1, n):
        raise ParameterError(f'{name} must have 1 or {n} values, got {array.size}')
    if np.any(np.isnan(array)):
        raise ParameterError(f'{name} must not be NaN, got {array.tolist()}')
    return np.full(n, array[0]) if array.size == 1 else array


def supervision_from(values: Mapping[str, Any], n: int) -> Supervision:
    """Build the supervision of the node's parameter values (flat names; ``None``: not set).

    The values are completed with the schema's defaults (the only place they are written).

    Raises:
        ParameterError: a value of the wrong type or range (the schema's checks), or one the
            schema cannot refuse (a NaN in a list, lower >= upper), with the parameter named.
    """
    from . import controller_schema

    v = controller_schema().validate(values)
    rate = _joint_values('max_torque_rate', v['max_torque_rate'], n)
    if rate is not None and not np.all(rate > 0.0):
        raise ParameterError(f'max_torque_rate must be > 0, got {rate.tolist()}')
    lower = _joint_values('position_limits.lower', v['position_limits.lower'], n)
    upper = _joint_values('position_limits.upper', v['position_limits.upper'], n)
    if lower is not None and upper is not None and not np.all(lower < upper):
        raise ParameterError(
            f'position_limits.lower must be below position_limits.upper, got {lower.tolist()} '
            f'and {upper.tolist()}'
        )
    model = v['nominal_model']
    if model is not None and model not in NOMINAL_MODELS:
        raise ParameterError(f'nominal_model must be one of {NOMINAL_MODELS}, got {model!r}')

    def finite(name: str, zero: bool = True) -> float:
        return _finite_positive(name, v[name], zero)

    return Supervision(
        allow_unlimited_effort=bool(v['allow_unlimited_effort']),
        max_torque_rate=rate,
        position_lower=lower,
        position_upper=upper,
        max_joint_speed=finite('max_joint_speed', zero=False),
        stop_hold_time=finite('stop_hold_time'),
        start_blend_time=finite('start_blend_time'),
        change_blend_time=finite('change_blend_time', zero=False),
        effort_mismatch_timeout=finite('effort_mismatch_timeout'),
        effort_mismatch_tolerance=finite('effort_mismatch_tolerance', zero=False),
        nominal_model=model,
    )


def effort_limits_of(config: ControllerConfig) -> Optional[FloatArray]:
    """Return the finite effort limits (n,) N·m of a configuration (``None``: unlimited)."""
    array = config.effort_limits.array
    return array if np.all(np.isfinite(array)) else None
