# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The finite-time H∞ laws: v of eq. (11), FT-TDE (eq. 12) and FT-TDE-OB (eqs. 21–22).

:class:`FtHinfLaw` is the one definition of the virtual control v (and
:func:`ft_hinf_acceleration` evaluates it on arrays); :class:`FtTdeController` closes it with
TDE on the measured velocity, :class:`FtTdeObController` with the high-gain observer and the
filtered TDE on the observed one.
"""

from __future__ import annotations

import operator
from typing import List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError, ParameterError
from ..linalg import FloatArray, Floats, NominalInertia
from ..observer import HighGainObserver
from ..params import EffortLimits, FtHinfGains, ObserverGains, TdeParams
from ..sig import sig_derivative_float, sig_float
from ..stability import observer_tde_spectral_radius
from ..tde import TimeDelayEstimator
from .base import Controller
from .tde_law import _constant_product, _TdeController

#: the period, s, at which FT-TDE-OB checks its observer–TDE loop unless given (1 kHz)
DEFAULT_DESIGN_PERIOD = 1e-3


class FtHinfLaw:
    """The virtual control v of eq. (11), evaluated joint by joint.

    ``v = ρ2(η1) − x1 − (1/(2γ²) + λ2²/2) η1 + ρ̇1(x1)`` with ``ρ1 = −L0 x1 − L1 Sig^ξ(x1)``,
    ``η1 = x2 − ρ1`` (8), ``ρ2 = −L2 Sig^ξ(η1)`` (9), and ``ρ̇1 = −L0 x2 − L1 [Sig^ξ(x1)]'``
    with the singularity-free derivative of eq. (20) and ``ẋ1 = x2``.

    The gains are diagonal, so the law is decoupled per joint; it is written on Python
    floats because for n ≲ 10 numpy's per-call overhead would cost ~6× more than the math.
    This is the one definition of v: it is composed of the float kernels
    :func:`~.sig.sig_float` and :func:`~.sig.sig_derivative_float` (eq. 20), and
    :func:`ft_hinf_acceleration` evaluates it on arrays.
    """

    def __init__(self, gains: FtHinfGains) -> None:
        self.gains = gains
        self._per_joint: List[Tuple[float, float, float]] = list(
            zip(gains.l0.tolist(), gains.l1.tolist(), gains.l2.tolist())
        )
        self._constants = (gains.xi, gains.zeta, gains.delta, gains.eta_gain)

    def __call__(self, x1: Sequence[float], x2: Sequence[float]) -> Floats:
        """V for x1 = q − q_d (n floats, rad) and x2 ≈ q̇ − q̇_d (rad/s); n floats, rad/s²."""
        zeros = [0.0] * len(x1)
        return self.command(x1, q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, dq=x2, w_hat=zeros)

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
        """Evaluate the bracket ``q̈_d + v(q − q_d, q̇ − q̇_d) − ŵ`` of eqs. (12) and (22), rad/s².

        Every argument is n floats; so is the result.

        ``dq`` is the measured q̇ (eq. 12) or the observer's estimate (eq. 22), rad/s;
        ``w_hat`` is the TDE estimate, rad/s². One pass over the joints: the law's hot path.
        """
        xi, zeta, delta, eta_gain = self._constants
        sig, sig_derivative = sig_float, sig_derivative_float  # local names: read once per step
        bracket = []
        for position, reference, reference_speed, reference_acceleration, speed, w, (
            l0,
            l1,
            l2,
        ) in zip(q, q_ref, dq_ref, ddq_ref, dq, w_hat, self._per_joint):
            e1 = position - reference  # x1
            e2 = speed - reference_speed  # x2 = ẋ1
            eta1 = e2 + l0 * e1 + l1 * sig(e1, xi)  # η1 = x2 − ρ1(x1), (8)
            # q̈_d + v − ŵ, v = ρ2(η1) − x1 − (1/(2γ²) + λ2²/2) η1 + ρ̇1 (11) with ρ2 of (9) and
            # ρ̇1 = −L0 x2 − L1 [Sig^ξ(x1)]' (20), summed in one expression (no temporaries)
            bracket.append(
                reference_acceleration
                - l2 * sig(eta1, xi)
                - e1
                - eta_gain * eta1
                - l0 * e2
                - l1 * sig_derivative(e1, e2, xi, zeta, delta)
                - w
            )
        return bracket


def ft_hinf_acceleration(gains: FtHinfGains, x1: ArrayLike, x2: ArrayLike) -> FloatArray:
    """Evaluate the virtual control v of eq. (11) on arrays, e.g. a run's records (offline).

    The controllers' own :class:`FtHinfLaw` applied to each sample: one definition of v.

    Args:
        gains: the FT-H∞ gains (n joints).
        x1: ``q − q_d``, shape (..., n), rad (a leading axis may hold samples).
        x2: ``q̇ − q̇_d``, broadcastable to the shape of x1, rad/s.

    Returns:
        v, the broadcast shape (..., n), rad/s².

    Raises:
        InputError: the last axis is not n long.
    """
    x1, x2 = np.broadcast_arrays(np.asarray(x1, dtype=float), np.asarray(x2, dtype=float))
    n = gains.n_joints
    if x1.shape[-1:] != (n,):
        raise InputError(f'x1 and x2 must have shape (..., {n}), got {x1.shape}')
    law = FtHinfLaw(gains)
    rows = zip(x1.reshape(-1, n).tolist(), x2.reshape(-1, n).tolist())
    v: FloatArray = np.array([law(a, b) for a, b in rows], dtype=float).reshape(x1.shape)
    return v


class FtTdeController(_TdeController):
    """FT-TDE: the finite-time H∞ law with TDE and measured velocity, eq. (12).

    ``τ = M̄ [q̈_d + v(x1, x2) − ŵ]`` with v of eq. (11) (:class:`FtHinfLaw`).
    """

    name = 'ft_tde'
    needs_velocity = True

    def __init__(
        self,
        gains: FtHinfGains,
        tde: TdeParams,
        effort_limits: EffortLimits,
        inertia: Optional[NominalInertia] = None,
    ) -> None:
        self._law = FtHinfLaw(gains)
        super().__init__(gains.n_joints, self._law, tde, effort_limits, inertia)
        self.gains = gains


class FtTdeObController(Controller):
    """FT-TDE-OB: position-only output feedback, observer (21) + law (22).

    ``τ̂ = M̄ [q̈_d + v(x1, x̂2) − ŵ]`` with ``x̂2 = q̂̇ − q̇_d`` from :class:`HighGainObserver`,
    whose input is ``M̄⁻¹τ̂ + ŵ``, and ŵ from the observer's acceleration through the
    filtered TDE. The measured velocity, if given, is ignored.

    Raises:
        ParameterError: the observer–TDE loop is unstable at ``design_period``.
    """

    name = 'ft_tde_ob'
    needs_velocity = False

    def __init__(
        self,
        gains: FtHinfGains,
        observer: ObserverGains,
        tde: TdeParams,
        effort_limits: EffortLimits,
        design_period: float = DEFAULT_DESIGN_PERIOD,
        inertia: Optional[NominalInertia] = None,
    ) -> None:
        super().__init__(gains.n_joints, effort_limits)
        if not design_period > 0.0:
            raise ParameterError(
                f'design_period must be > 0, got {design_period!r}', fields=('design_period',)
            )
        radius = observer_tde_spectral_radius(observer, tde.filter_time_constant, design_period)
        if radius >= 1.0:
            raise ParameterError(
                f'observer/TDE loop is unstable at design_period = {design_period} s (spectral '
                f'radius {radius:.4f}); increase tde_filter_time_constant (needs '
                'h1*(T_w + design_period) > epsilon; see core/observer.py)',
                fields=('design_period', 'filter_time_constant', 'h1', 'epsilon'),
            )
        self.gains = gains
        self._law = FtHinfLaw(gains)
        self.observer_gains = observer
        self.observer = HighGainObserver(observer, gains.n_joints)
        self.tde = TimeDelayEstimator(tde, inertia)
        self.inertia_bar = tde.inertia_bar
        self._inertia = self.tde.inertia
        self._constant = _constant_product(self._inertia)
        self._observer_input = [0.0] * gains.n_joints

    def _reset(self, q: Floats, dq: Optional[Floats]) -> None:
        self.observer.reset(q, dq)
        self.tde.reset(q)
        self._observer_input = [0.0] * self.n_joints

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
    ) -> Tuple[Floats, Tuple[Floats, Floats, Floats, Sequence[float]]]:
        observer, tde = self.observer, self.tde
        if dt > 0.0:
            # input u = M̄⁻¹τ + ŵ of the observer (21), in joint coordinates
            observer_input = (
                self._observer_input
                if applied_torque is None
                else list(
                    map(
                        operator.add,
                        tde.normalize(applied_torque, tde.configuration),
                        tde.estimate_list,
                    )
                )
            )
            position, velocity = observer.propose(dt, q, u=observer_input)
        else:
            position, velocity = observer.position_list, observer.velocity_list
        if dt > 0.0 and self._has_history:
            w_hat = tde.propose_from_velocity(
                dt,
                velocity=velocity,
                previous_velocity=observer.velocity_list,
                applied_torque=applied_torque,
            )
        else:
            w_hat = tde.estimate_list
        bracket = self._law.command(  # (22): the law on the observed velocity
            q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=velocity, w_hat=w_hat
        )
        constant = self._constant
        torque = constant(bracket) if constant is not None else self._inertia.apply(q, bracket)
        return torque, (position, velocity, w_hat, q)

    def _commit(
        self, pending: Tuple[Floats, Floats, Floats, Sequence[float]], torque: Floats
    ) -> None:
        position, velocity, w_hat, q = pending
        self.observer.accept(position, velocity)
        normalized_torque = self.tde.accept(w_hat, torque, q)
        self._observer_input = list(map(operator.add, normalized_torque, w_hat))
        self._last_uncertainty = w_hat
        self._last_velocity = velocity
