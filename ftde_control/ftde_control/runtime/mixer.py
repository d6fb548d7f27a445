# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The law mixer: the running law, and the old one it fades from after a change of gains.

A runtime change of the law's parameters starts a new law at the next sample (its observer from
the old law's velocity estimate) and moves the torque from the old law's to the new one's over
``change_blend_time`` with the quintic weight ``s = 10x³ − 15x⁴ + 6x⁵``; both laws run
meanwhile. Each law's TDE is told the torque that was sent, when that is not what it returned
(a rate limit, a clip, the fade): eq. (5)'s one-sample memory must hold the torque that acted.
With a ``command_delay``, each law is told the torque sent and when it acts instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

from ..core.laws import Controller
from ..core.linalg import FloatArray
from ..core.supervision import quintic
from .timeline import Sample


@dataclass
class _Law:
    """A law and the torque it last returned (to tell it what was sent instead)."""

    controller: Controller
    last_output: Optional[FloatArray] = None
    started: bool = False
    initial_velocity: Optional[FloatArray] = None


class LawMixer:
    """Run the law (and a fading one) on each accepted sample.

    Args:
        make_law: builds a fresh law of the configured parameters (its command delay set).
        change_blend_time: s of a change's cross-fade (> 0).
        command_delay: s from a sample's stamp until its torque acts (``None``: at once).
        needs_velocity: whether the configured law needs measured velocities.
    """

    def __init__(
        self,
        make_law: Callable[[], Controller],
        change_blend_time: float,
        command_delay: Optional[float],
        needs_velocity: bool,
    ) -> None:
        self._make_law = make_law
        self.change_blend_time = change_blend_time
        self.command_delay = command_delay
        self._configured_needs_velocity = needs_velocity
        self._law: Optional[_Law] = None
        self._fading: Optional[_Law] = None
        self._fade_start: Optional[float] = None  # reference time, s

    @property
    def running(self) -> bool:
        """Whether a law runs (from a start to a stop)."""
        return self._law is not None

    @property
    def fading(self) -> bool:
        """Whether an old law is being faded out."""
        return self._fading is not None

    @property
    def controller(self) -> Controller:
        """The current law (after :meth:`start`)."""
        assert self._law is not None
        return self._law.controller

    @property
    def needs_velocity(self) -> bool:
        """Whether a running law (or, when none runs, the configured one) needs velocities."""
        law, fading = self._law, self._fading
        if law is None:
            if fading is None:
                return self._configured_needs_velocity
            return fading.controller.needs_velocity
        return law.controller.needs_velocity or (
            fading is not None and fading.controller.needs_velocity
        )

    def reconfigure(
        self,
        make_law: Callable[[], Controller],
        change_blend_time: float,
        command_delay: Optional[float],
        needs_velocity: bool,
        law_changed: bool,
    ) -> bool:
        """Take new parameters; a changed law is faded in from the next sample if one runs.

        Returns:
            Whether a cross-fade starts.
        """
        self._make_law = make_law
        self.change_blend_time = change_blend_time
        self.command_delay = command_delay
        self._configured_needs_velocity = needs_velocity
        if not (law_changed and self._law is not None):
            return False
        previous = self._law
        self._law = _Law(make_law())
        self._law.initial_velocity = previous.controller.velocity_estimate
        self._fading, self._fade_start = previous, None
        return True

    def start(self, t: float, q: FloatArray, velocity: Optional[FloatArray]) -> None:
        """Start a fresh law at stamp ``t`` from the measured pose (TDE's first difference)."""
        law = _Law(self._make_law())
        law.controller.reset(t, q, velocity)
        law.started = True
        self._law, self._fading = law, None

    def stop(self) -> None:
        """Forget the laws (a stop); the next start builds a fresh one."""
        self._law, self._fading = None, None

    def step(
        self,
        t: float,
        tau: float,
        q: FloatArray,
        dq: Optional[FloatArray],
        references: Sample,
        applied: Optional[FloatArray],
        last_sent: FloatArray,
    ) -> FloatArray:
        """Return the law's torque (n,) N·m for a sample (before limits).

        Args:
            t: the sample's stamp, s. tau: its reference time, s.
            q, dq: measured (n,) rad and rad/s (``dq`` ``None`` for ft_tde_ob).
            references: (q_d, q̇_d, q̈_d) at ``tau``.
            applied: the effort (n,) N·m the arm reports having applied, or ``None``.
            last_sent: the torque (n,) N·m sent last (what acted, unless ``applied``).
        """
        assert self._law is not None  # started
        torque = self._step(self._law, t, q, dq, references, applied, last_sent)
        old = self._fading
        if old is None:
            return torque
        if self._fade_start is None:
            self._fade_start = tau
        weight = quintic(tau - self._fade_start, self.change_blend_time)[0]
        old_torque = self._step(old, t, q, dq, references, applied, last_sent)
        if weight >= 1.0:
            self._fading = None
        mixed: FloatArray = (1.0 - weight) * old_torque + weight * torque
        return mixed

    def sent(self, torque: FloatArray) -> None:
        """Tell the laws the torque sent for this sample (it acts after ``command_delay``)."""
        delay = self.command_delay
        if delay is None:
            return
        for law in (self._law, self._fading):
            if law is not None:
                law.controller.set_command_delay(delay, sent_torque=torque)

    def _step(
        self,
        law: _Law,
        t: float,
        q: FloatArray,
        dq: Optional[FloatArray],
        references: Sample,
        applied: Optional[FloatArray],
        last_sent: FloatArray,
    ) -> FloatArray:
        controller = law.controller
        if not law.started:  # a law changed at runtime starts here, from the old one's state
            controller.reset(t, q, law.initial_velocity)
            law.started = True
            applied = None
        elif (
            applied is None
            and self.command_delay is None
            and (law.last_output is None or law.last_output.tolist() != last_sent.tolist())
        ):
            # what acted is not what this law returned (with a command_delay, the law was told
            # what was sent, and when it acts: sent())
            applied = last_sent
        q_ref, dq_ref, ddq_ref = references
        torque = controller.step(
            t, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq, applied_torque=applied
        )
        law.last_output = torque
        return torque
