# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""FIDC, the finite-time inverse-dynamics baseline of eq. (24) (Su & Zheng 2011)."""

from __future__ import annotations

import operator
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from ..errors import ParameterError
from ..linalg import Floats
from ..models import RigidBodyModel
from ..params import EffortLimits, FidcGains
from ..sig import sig_float
from .base import Controller


def _difference(a: Sequence[float], b: Sequence[float]) -> Floats:
    return list(map(operator.sub, a, b))  # ~0.15 µs less than a comprehension at n <= 7


#: ``inverse_dynamics(q, dq, ddq) -> τ`` of a model, on sequences of n floats
InverseDynamics = Callable[[Sequence[float], Sequence[float], Sequence[float]], Sequence[float]]


class FidcController(Controller):
    """FIDC, the finite-time inverse-dynamics baseline of eq. (24) (Su & Zheng 2011).

    ``τ = M0(q) [q̈_d − kp Sig^β1(e) − kd Sig^β2(ė)] + C0(q, q̇) q̇ + G0(q)`` on a nominal model;
    state feedback (needs ``dq``). Sig is :func:`~.sig.sig_float`, called per joint.
    """

    name = 'fidc'
    needs_velocity = True

    def __init__(
        self, gains: FidcGains, model: RigidBodyModel, effort_limits: EffortLimits
    ) -> None:
        if model.n_joints != gains.n_joints:
            raise ParameterError(
                f'model has {model.n_joints} joints, gains have {gains.n_joints}', fields=('model',)
            )
        super().__init__(gains.n_joints, effort_limits)
        self.gains = gains
        self.model = model
        self._gains: List[Tuple[float, float]] = list(zip(gains.kp.tolist(), gains.kd.tolist()))
        self._inverse_dynamics: Optional[InverseDynamics] = getattr(model, 'inverse_dynamics', None)

    def _reset(self, q: Floats, dq: Optional[Floats]) -> None:
        pass

    def _compute(
        self,
        dt: float,
        q: Sequence[float],
        *,
        q_ref: Sequence[float],
        dq_ref: Sequence[float],
        ddq_ref: Sequence[float],
        dq: Optional[Floats],
        applied_torque: Optional[Sequence[float]],
    ) -> Tuple[Floats, Floats]:
        assert dq is not None  # needs_velocity: _advance refused a step without it
        beta1, beta2, sig = self.gains.beta1, self.gains.beta2, sig_float
        acceleration = [  # the bracket of (24)
            dd - kp * sig(e, beta1) - kd * sig(de, beta2)
            for e, de, dd, (kp, kd) in zip(
                _difference(q, q_ref), _difference(dq, dq_ref), ddq_ref, self._gains
            )
        ]
        if self._inverse_dynamics is not None:
            return list(self._inverse_dynamics(q, dq, acceleration)), dq
        model, position, velocity = self.model, np.array(q), np.array(dq)
        torque = (
            model.mass_matrix(position) @ np.array(acceleration)
            + model.coriolis_vector(position, velocity)
            + model.gravity_vector(position)
        )
        floats: Floats = torque.tolist()
        return floats, dq

    def _commit(self, pending: Floats, torque: Floats) -> None:
        self._last_velocity = pending
