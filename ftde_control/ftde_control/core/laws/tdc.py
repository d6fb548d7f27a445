# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Classic time-delay control: the PD outer loop and TDE, ``τ = M̄ [q̈_d − kp e − kd ė − ŵ]``."""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

from ..linalg import Floats, NominalInertia
from ..params import EffortLimits, PdGains, TdeParams
from .tde_law import _TdeController


class PdLaw:
    """The PD outer loop of classic TDC, ``v = −kp (q − q_d) − kd (q̇ − q̇_d)``, per joint."""

    def __init__(self, gains: PdGains) -> None:
        self.gains = gains
        self._gains: List[Tuple[float, float]] = list(zip(gains.kp.tolist(), gains.kd.tolist()))

    def command(
        self,
        q: Sequence[float],
        *,
        q_ref: Sequence[float],
        dq_ref: Sequence[float],
        ddq_ref: Sequence[float],
        dq: Sequence[float],
        w_hat: Sequence[float],
    ) -> Floats:
        """Evaluate ``q̈_d + v − ŵ`` on n floats per argument; n floats, rad/s²."""
        return [
            dd - kp * (p - pr) - kd * (v - vr) - w
            for p, pr, vr, dd, v, w, (kp, kd) in zip(
                q, q_ref, dq_ref, ddq_ref, dq, w_hat, self._gains
            )
        ]


class TdcController(_TdeController):
    """Classic time-delay control: PD outer loop plus TDE, ``τ = M̄ [q̈_d − kp e − kd ė − ŵ]``."""

    name = 'tdc'
    needs_velocity = True

    def __init__(
        self,
        gains: PdGains,
        tde: TdeParams,
        effort_limits: EffortLimits,
        inertia: Optional[NominalInertia] = None,
    ) -> None:
        self._law = PdLaw(gains)
        super().__init__(gains.n_joints, self._law, tde, effort_limits, inertia)
        self.gains = gains
