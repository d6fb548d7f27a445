# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The control laws: FT-TDE (eq. 12), FT-TDE-OB (eqs. 21–22), FIDC (eq. 24), classic TDC.

All laws share one calling convention::

    controller.reset(t, q)                                         # once, before the first step
    tau = controller.step(t, q, q_ref=q_d, dq_ref=dq_d, ddq_ref=ddq_d, dq=dq)  # every sample

The time and the measured position are positional; every other vector is keyword-only, so
a call names what it passes and two vectors of the same shape cannot trade places unnoticed.
The internal hooks follow the same rule and keep one order: the position, then by keyword the
reference ``q_ref, dq_ref, ddq_ref``, the velocity the law uses ``dq`` (measured or observed),
and last the torque-side input (``applied_torque``, or the TDE estimate ``w_hat``)::

    step(t, q, *, q_ref, dq_ref, ddq_ref, dq=None, applied_torque=None)  # and step_floats
    _advance(t, q, *, q_ref, dq_ref, ddq_ref, dq, applied_torque)
    _compute(dt, q, *, q_ref, dq_ref, ddq_ref, dq, applied_torque)
    OuterLoop.command(q, *, q_ref, dq_ref, ddq_ref, dq, w_hat)  # FtHinfLaw, PdLaw

So do the building blocks the laws are made of, with the period first::

    TimeDelayEstimator.propose_from_velocity(dt, *, velocity, previous_velocity,
                                             applied_torque=None)
    HighGainObserver.propose(dt, q, *, u)

Times are in s, positions in rad, velocities in rad/s, accelerations in rad/s², torques
in N·m; vectors have shape (n,). The period used by a step is the measured ``t`` minus
the ``t`` of the previous call, never a nominal one. The first step may be at the reset
time (dt = 0: no history yet, ŵ = 0); later steps must advance time strictly.

A step either returns a finite, limited torque and commits its new state, or raises and
leaves the controller exactly as it was (bad input loses nothing).
"""

from __future__ import annotations

import math
import operator
from abc import ABC, abstractmethod
from typing import Any, Callable, Dict, List, Optional, Protocol, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError, NumericalError, ParameterError, SampleTimeError, StateError
from .linalg import (
    ConstantInertia,
    FloatArray,
    Floats,
    NominalInertia,
)
from .models import RigidBodyModel
from .observer import HighGainObserver
from .params import EffortLimits, FidcGains, FtHinfGains, ObserverGains, PdGains, TdeParams
from .sig import sig_derivative_float, sig_float
from .stability import observer_tde_spectral_radius
from .tde import CommandSchedule, TimeDelayEstimator

_FLOAT64 = np.dtype(np.float64)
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


class Controller(ABC):
    """Common driver of the laws: timing, input checks, limits, transactional state.

    Subclasses implement :meth:`_compute`, which must not mutate state, and :meth:`_commit`.
    Inside a step, vectors are lists of n floats (see :mod:`.linalg` for why); what goes
    in and out of the public methods are numpy arrays.
    """

    #: registry name, e.g. ``'ft_tde'``
    name: str = ''
    #: True when ``step`` needs the measured velocity ``dq``
    needs_velocity: bool = True

    def __init__(self, n_joints: int, effort_limits: EffortLimits) -> None:
        self.n_joints = n_joints
        self.effort_limits = effort_limits
        self._limits: Floats = effort_limits.array.tolist()
        self._limited = bool(np.isfinite(effort_limits.array).any())
        self._shape = (n_joints,)
        self._t_previous: Optional[float] = None
        self._has_history = False
        self._clear_diagnostics(None)
        #: the delay from a sample's stamp until its torque acts, s (None: lockstep, no schedule)
        self._command_delay: Optional[float] = None
        self._schedule: Optional[CommandSchedule] = None

    def _clear_diagnostics(self, dq: Optional[Floats]) -> None:
        zeros = [0.0] * self.n_joints
        self._last_uncertainty, self._last_unlimited = zeros, zeros
        self._last_torque = zeros
        self._last_velocity = zeros if dq is None else dq

    @property
    def uncertainty_estimate(self) -> FloatArray:
        """ŵ of the last step, shape (n,), rad/s² (zeros for laws without TDE)."""
        return np.array(self._last_uncertainty)

    @property
    def velocity_estimate(self) -> FloatArray:
        """The velocity the law used in the last step, shape (n,), rad/s."""
        return np.array(self._last_velocity)

    @property
    def uncertainty_estimate_list(self) -> Floats:
        """:attr:`uncertainty_estimate` as n floats, for :meth:`step_floats` (do not mutate)."""
        return self._last_uncertainty

    @property
    def velocity_estimate_list(self) -> Floats:
        """:attr:`velocity_estimate` as n floats, for :meth:`step_floats` (do not mutate)."""
        return self._last_velocity

    @property
    def unlimited_torque(self) -> FloatArray:
        """The torque of the last step before limiting, shape (n,), N·m."""
        return np.array(self._last_unlimited)

    @property
    def command_delay(self) -> Optional[float]:
        """The delay set by :meth:`set_command_delay`, s, or ``None`` (commands act at once)."""
        return self._command_delay

    def set_command_delay(self, delay: float, sent_torque: Optional[ArrayLike] = None) -> None:
        """Declare that a torque acts on the arm ``delay`` s after the stamp of its sample.

        TDE (eq. 5) needs the torque that acted over the last period. Without this call it
        assumes the one returned by the previous step, from that step's stamp on: true on a
        lockstep loop, false when commands arrive late, where it makes FT-TDE and TDC diverge
        for a fixed delay from about 0.7 period (docs/live_loop.md). Once a delay is set,
        the law keeps a :class:`~.tde.CommandSchedule` of when each returned torque takes
        effect (stamp + delay; the arm holding the last one to arrive) and gives TDE and the
        observer the time average of the torque that acted over each period. A measured
        ``applied_torque`` given to :meth:`step` is taken as the torque acting at the end of the
        period (what a driver reports when it samples): the schedule then says since when it
        acted, and the measurement what it was, which also covers a lost or limited command.

        The delay applies to the torque returned by the last step (whose delay may just have
        been measured) and to every later one, until set again. Call it after each step with
        the delay measured for that command, or once with a constant. ``delay = 0`` is the
        lockstep assumption (identical torques). Do not pad it: on the paper's arm at a one-period
        delay, telling 1.5× the true delay diverges, while 0.5× to 1.25× of it stays stable.

        Args:
            delay: seconds from the stamp ``t`` given to :meth:`step` until the torque it
                returned acts on the arm, ≥ 0 and finite.
            sent_torque: the torque (n,) N·m actually sent for the last step, when the caller
                changed the one returned (a limit, a rate limit, a blend of two laws); by
                default the returned one. Ignored before the first step.

        Raises:
            ParameterError: the delay is negative, not finite or not a number.
            InputError: ``sent_torque`` has the wrong shape or is not finite.
        """
        try:
            value = float(delay)
        except (TypeError, ValueError):
            raise ParameterError(
                f'command delay must be a number of s, got {delay!r}', fields=('delay',)
            ) from None
        if not (math.isfinite(value) and value >= 0.0):
            raise ParameterError(
                f'command delay must be finite and >= 0 s, got {delay!r}', fields=('delay',)
            )
        sent = None if sent_torque is None else self._vector('sent_torque', sent_torque)
        if sent is not None and not all(map(math.isfinite, sent)):
            raise InputError(f'{self.name}: sent_torque must be finite, got {sent}')
        if self._schedule is None:
            self._schedule = CommandSchedule(self.n_joints)
            # a run already under way: the arm holds the last torque (the lockstep assumption)
            if self._has_history:
                last = self._last_torque if sent is None else sent
                self._schedule.reset(last)
                self._schedule.add(self._t_previous_checked() + value, last)
        elif self._has_history:
            self._schedule.retime_last(self._t_previous_checked() + value, sent)
        self._command_delay = value

    def _t_previous_checked(self) -> float:
        assert self._t_previous is not None  # there is history only after a reset
        return self._t_previous

    def reset(self, t: float, q: ArrayLike, dq: Optional[ArrayLike] = None) -> None:
        """Start a run at time ``t`` (s) from ``q`` (n,) rad (and ``dq`` (n,) rad/s, if known).

        A command delay (:meth:`set_command_delay`) is kept; its schedule starts afresh, from
        zero torque, as TDE does.
        """
        t = float(t)
        if not math.isfinite(t):
            raise InputError(f'reset time must be finite, got {t!r}')
        position = self._vector('q', q)
        velocity = None if dq is None else self._vector('dq', dq)
        self._t_previous = t
        self._has_history = False
        self._clear_diagnostics(velocity)
        if self._schedule is not None:
            self._schedule.reset()
        self._reset(position, velocity)

    def step(
        self,
        t: float,
        q: ArrayLike,
        *,
        q_ref: ArrayLike,
        dq_ref: ArrayLike,
        ddq_ref: ArrayLike,
        dq: Optional[ArrayLike] = None,
        applied_torque: Optional[ArrayLike] = None,
    ) -> FloatArray:
        """One sample of the law at time ``t`` (s); returns the torque (n,) N·m, limited if set.

        Args:
            t: sample time, s.
            q: measured position (n,), rad.
            q_ref, dq_ref, ddq_ref: reference q_d, q̇_d, q̈_d (n,), rad, rad/s, rad/s².
            dq: measured velocity (n,), rad/s; required by the state-feedback laws
                (:attr:`needs_velocity`), ignored by ``ft_tde_ob``.
            applied_torque: the torque (n,) N·m that acted on the arm over the period ending
                at ``t``, when it is measured (e.g. ``JointState.effort`` of a driver that
                reports the applied effort). TDE (and the observer) then use it instead of
                assuming that the last returned torque acted, which matters when commands
                reach the arm late or not at all.

        Raises:
            StateError: before :meth:`reset`.
            SampleTimeError: ``t`` does not advance past the previous call.
            InputError: wrong shape or non-finite input, or ``dq`` missing for a state-feedback law.
            NumericalError: the law produced a non-finite torque from finite inputs.
        """
        vector = self._vector
        return np.array(
            self._advance(
                t,
                vector('q', q),
                q_ref=vector('q_ref', q_ref),
                dq_ref=vector('dq_ref', dq_ref),
                ddq_ref=vector('ddq_ref', ddq_ref),
                dq=vector('dq', dq) if dq is not None and self.needs_velocity else None,
                applied_torque=(
                    None if applied_torque is None else vector('applied_torque', applied_torque)
                ),
            )
        )

    def step_floats(
        self,
        t: float,
        q: Sequence[float],
        *,
        q_ref: Sequence[float],
        dq_ref: Sequence[float],
        ddq_ref: Sequence[float],
        dq: Optional[Sequence[float]] = None,
        applied_torque: Optional[Sequence[float]] = None,
    ) -> Floats:
        """:meth:`step` on sequences of n Python floats, returning a list of n floats (N·m).

        For callers that already hold plain floats, such as simulators and bag replays: it skips
        the numpy conversions, which at n = 2 cost about as much as the law itself. Lengths are
        checked; the values are checked, as in :meth:`step`, whenever the torque is not finite.
        Same keywords, errors, limits and transactional state as :meth:`step`.
        """
        n = self.n_joints
        # the law keeps the velocity for the next period's TDE: copy it (callers may reuse buffers)
        velocity = list(dq) if dq is not None and self.needs_velocity else None
        if not (
            len(q) == len(q_ref) == len(dq_ref) == len(ddq_ref) == n
            and (velocity is None or len(velocity) == n)
            and (applied_torque is None or len(applied_torque) == n)
        ):
            lengths = {
                name: len(value)
                for name, value in (
                    ('q', q),
                    ('q_ref', q_ref),
                    ('dq_ref', dq_ref),
                    ('ddq_ref', ddq_ref),
                    ('dq', velocity),
                    ('applied_torque', applied_torque),
                )
                if value is not None
            }
            raise InputError(
                f'{self.name}: every vector must have {n} values, got lengths {lengths}'
            )
        return self._advance(
            t,
            q,
            q_ref=q_ref,
            dq_ref=dq_ref,
            ddq_ref=ddq_ref,
            dq=velocity,
            applied_torque=applied_torque,
        )

    def _advance(
        self,
        t: float,
        q: Sequence[float],
        *,
        q_ref: Sequence[float],
        dq_ref: Sequence[float],
        ddq_ref: Sequence[float],
        dq: Optional[Floats],
        applied_torque: Optional[Sequence[float]],
    ) -> Floats:
        """Run the step proper, on sequences of n floats of checked length (``dq`` may be kept)."""
        if self._t_previous is None:
            raise StateError(f'{self.name}: call reset(t, q) before step()')
        if not math.isfinite(t):
            raise InputError(f'{self.name}: step time must be finite, got {t!r}')
        dt = t - self._t_previous
        if not dt > 0.0 and (self._has_history or dt != 0.0):
            raise SampleTimeError(
                f'{self.name}: step time {t!r} does not advance past the previous time '
                f'{self._t_previous!r}'
            )
        if dq is None and self.needs_velocity:
            raise InputError(
                f'{self.name} is a state-feedback law: step() needs the measured velocity dq'
            )
        schedule = self._schedule
        measured = applied_torque
        if schedule is not None and dt > 0.0 and self._has_history:
            # the torque that acted over the period, from when each command took effect (and
            # what the arm reports it applies now, if it does)
            applied_torque = schedule.acted(self._t_previous, t, measured)
        torque, pending = self._compute(
            dt,
            q,
            q_ref=q_ref,
            dq_ref=dq_ref,
            ddq_ref=ddq_ref,
            dq=dq,
            applied_torque=applied_torque,
        )
        # a finite sum means finite entries (an inf or a NaN makes it inf or NaN), 0.1–0.3 µs
        # cheaper than testing each; only a sum that overflows needs the entry-by-entry check
        if not math.isfinite(sum(torque)) and not all(map(math.isfinite, torque)):
            self._raise_non_finite(
                t,
                q,
                q_ref=q_ref,
                dq_ref=dq_ref,
                ddq_ref=ddq_ref,
                dq=dq,
                applied_torque=applied_torque,
                torque=torque,
            )
        limited = (
            [min(max(x, -limit), limit) for x, limit in zip(torque, self._limits)]
            if self._limited
            else torque
        )
        self._commit(pending, limited)
        self._last_unlimited = torque
        self._last_torque = limited
        if schedule is not None:
            assert self._command_delay is not None  # set together with the schedule
            schedule.add(t + self._command_delay, limited)
            schedule.forget_before(t)
        self._t_previous = float(t)
        self._has_history = True
        return limited

    def _vector(self, name: str, value: ArrayLike) -> Floats:
        """Check an (n,) vector and return it as n floats."""
        # the common case, checked without a conversion; `is` (not ==) on the shared dtype of
        # native float64 arrays saves ~70 ns a vector, others take the converting path below
        if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == self._shape:
            floats: Floats = value.tolist()
            return floats
        array = np.asarray(value, dtype=float)
        if array.shape != self._shape:
            raise InputError(
                f'{self.name}: {name} must have shape ({self.n_joints},), got {array.shape}'
            )
        floats = array.tolist()
        return floats

    def _raise_non_finite(
        self,
        t: float,
        q: Sequence[float],
        *,
        q_ref: Sequence[float],
        dq_ref: Sequence[float],
        ddq_ref: Sequence[float],
        dq: Optional[Sequence[float]],
        applied_torque: Optional[Sequence[float]],
        torque: Sequence[float],
    ) -> None:
        """Raise InputError naming the non-finite inputs, or NumericalError if all were finite."""
        inputs: Dict[str, Sequence[float]] = {
            't': [t],
            'q': q,
            'q_ref': q_ref,
            'dq_ref': dq_ref,
            'ddq_ref': ddq_ref,
        }
        for name, value in (('dq', dq), ('applied_torque', applied_torque)):
            if value is not None:
                inputs[name] = value
        bad = [name for name, value in inputs.items() if not all(map(math.isfinite, value))]
        if bad:
            raise InputError(
                f'{self.name}: non-finite input {", ".join(bad)}; state left unchanged'
            )
        raise NumericalError(
            f'{self.name}: torque {list(torque)} is not finite; state left unchanged'
        )

    @abstractmethod
    def _reset(self, q: Floats, dq: Optional[Floats]) -> None:
        """Reset the law's own state."""

    @abstractmethod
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
    ) -> Tuple[Floats, Any]:
        """Return (unlimited torque, n floats; pending state) without mutating anything.

        ``dt`` is the measured period (s, 0 at a first step at the reset time); ``dq`` is
        ``None`` only for a law that does not need it; ``applied_torque`` is the measured
        torque of the last period, or ``None``.
        """

    @abstractmethod
    def _commit(self, pending: Any, torque: Floats) -> None:
        """Adopt the pending state; ``torque`` (n floats, N·m, limited) is sent to the arm."""


def _constant_product(inertia: NominalInertia) -> Optional[Callable[[Sequence[float]], Floats]]:
    """``M̄ @ v`` of a constant M̄ as one call (the paper's case), else ``None``."""
    return inertia.matrix.apply if isinstance(inertia, ConstantInertia) else None


def _difference(a: Sequence[float], b: Sequence[float]) -> Floats:
    return list(map(operator.sub, a, b))  # ~0.15 µs less than a comprehension at n <= 7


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
