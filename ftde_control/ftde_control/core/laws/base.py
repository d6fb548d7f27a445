# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The common driver of the laws: :class:`Controller` (timing, input checks, limits, state).

The calling convention it implements is described in :mod:`ftde_control.core.laws`. A law
subclasses :class:`Controller` and gives :meth:`Controller._reset`, :meth:`Controller._compute`
(which must not mutate state) and :meth:`Controller._commit`; the driver measures the period,
checks the inputs, keeps the command schedule of a declared delay
(:meth:`Controller.set_command_delay`), rejects a non-finite torque and applies the effort
limits, so that a step either commits or leaves the controller as it was.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError, NumericalError, ParameterError, SampleTimeError, StateError
from ..linalg import FloatArray, Floats
from ..params import EffortLimits
from ..tde import CommandSchedule

_FLOAT64 = np.dtype(np.float64)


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
