# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What the laws that estimate the uncertainty by TDE share: the outer loop and M̄'s product.

:class:`OuterLoop` is the interface of the outer loop v (:class:`~.ft_hinf.FtHinfLaw`,
:class:`~.tdc.PdLaw`); :class:`_TdeController` is the driver of the laws that feed TDE the
measured velocity (FT-TDE and TDC), ``τ = M̄ [q̈_d + v − ŵ]``. FT-TDE-OB, whose TDE is fed by
the observer, uses :func:`_constant_product` too.
"""

from __future__ import annotations

from typing import Callable, Optional, Protocol, Sequence, Tuple

from ..linalg import ConstantInertia, Floats, NominalInertia
from ..params import EffortLimits, TdeParams
from ..tde import TimeDelayEstimator
from .base import Controller


class OuterLoop(Protocol):
    """The outer loop v of a TDE law, as the bracket ``q̈_d + v − ŵ`` it enters (rad/s²)."""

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
        ...


def _constant_product(inertia: NominalInertia) -> Optional[Callable[[Sequence[float]], Floats]]:
    """``M̄ @ v`` of a constant M̄ as one call (the paper's case), else ``None``."""
    return inertia.matrix.apply if isinstance(inertia, ConstantInertia) else None


class _TdeController(Controller):
    """Shared parts of the laws that estimate the uncertainty by TDE from measured velocity.

    Subclasses give their outer loop v (an :class:`OuterLoop`), which makes the bracket
    ``q̈_d + v − ŵ``; the torque is ``τ = M̄ [q̈_d + v − ŵ]``.
    """

    def __init__(
        self,
        n_joints: int,
        law: OuterLoop,
        tde: TdeParams,
        effort_limits: EffortLimits,
        inertia: Optional[NominalInertia] = None,
    ) -> None:
        super().__init__(n_joints, effort_limits)
        # the bound method itself, not a method that calls it: one call less every step
        self._command = law.command
        self.tde = TimeDelayEstimator(tde, inertia)
        self.inertia_bar = tde.inertia_bar
        self._inertia = self.tde.inertia
        self._constant = _constant_product(self._inertia)
        self._previous_velocity = [0.0] * n_joints

    def _reset(self, q: Floats, dq: Optional[Floats]) -> None:
        self.tde.reset(q)
        self._previous_velocity = [0.0] * self.n_joints if dq is None else dq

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
    ) -> Tuple[Floats, Tuple[Floats, Floats, Sequence[float]]]:
        assert dq is not None  # needs_velocity: _advance refused a step without it
        if dt > 0.0 and self._has_history:
            w_hat = self.tde.propose_from_velocity(
                dt,
                velocity=dq,
                previous_velocity=self._previous_velocity,
                applied_torque=applied_torque,
            )
        else:
            w_hat = self.tde.estimate_list
        bracket = self._command(q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq, w_hat=w_hat)
        constant = self._constant
        torque = constant(bracket) if constant is not None else self._inertia.apply(q, bracket)
        return torque, (w_hat, dq, q)

    def _commit(self, pending: Tuple[Floats, Floats, Sequence[float]], torque: Floats) -> None:
        w_hat, velocity, q = pending
        self.tde.accept(w_hat, torque, q)
        self._previous_velocity = velocity
        self._last_uncertainty = w_hat
        self._last_velocity = velocity
