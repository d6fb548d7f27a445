# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller's message path without ROS: joint states in, torques and safe stops out.

:class:`ControllerRuntime` wires the stages (docs/design.md has the diagram)::

    JointState ─► SampleIntake ─► CommandPathCheck ─► ReferenceTimeline ─► LawMixer
                                                                              │
         Output ◄── SafeStop (zero on any fault) ◄── TorqueLimiter ◄──────────┘

and is what the ``controller`` node does with each message and timer tick, as plain Python
(the node, :mod:`ftde_control.nodes.controller`, is glue: it converts messages, reads clocks
and publishes what this returns), so that property-based tests can drive it with any sequence
of inputs.

Every joint state is judged when it arrives (:class:`~.intake.SampleIntake`), and answered
then if a tick of ``rate_hz`` came since the last command, or if the arm samples no faster
than ``rate_hz`` (:class:`~.pacing.SamplePacing`); else at the next tick, with the newest accepted
sample. A commanding controller stops safely (:class:`~.safe_stop.SafeStop`) on a refused
sample, on ``feedback_timeout`` without an accepted one (measured on the steady clock the
caller passes, so that it fires when a simulation's clock stops too; judged at every tick,
watchdog tick and arriving state, so that a state ending a stall of the caller stops the law
instead of stepping it across the gap), on any error of the law, on a non-finite torque, or
when the command-path check (:class:`~.command_path.CommandPathCheck`) finds that the
commands do not reach the arm: it sends zero torque at once and repeats it for
``stop_hold_time``, reports ERROR once (with the reason), forgets the old samples, and
resumes only after the hold, from a fresh accepted sample, with a new law (observer and TDE
reset at that sample) and the reference blended from the measured pose
(:class:`~.timeline.ReferenceTimeline`): no torque step on resume. Deactivation sends zero
torque too (as ros2_control's JointGroupEffortController writes zero when it is deactivated)
and holds it the same way.

A runtime change of the law's or the reference's parameters keeps the reference clock and
cross-fades over ``change_blend_time`` (:class:`~.mixer.LawMixer`, the timeline). Every
torque goes through :class:`~.limiter.TorqueLimiter` last.
"""

from __future__ import annotations

import math
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from ..config import ControllerConfig
from ..config.supervision import Supervision, effort_limits_of
from ..core.linalg import FloatArray
from ..core.supervision import Reference, RejectReason
from .command_path import CommandPathCheck
from .goal_follower import GoalFollower
from .intake import AcceptedSample, SampleIntake
from .limiter import TorqueLimiter
from .mixer import LawMixer
from .outputs import Counts, Output
from .pacing import ARRIVAL_SPACING, SamplePacing
from .safe_stop import Phase, SafeStop
from .status import ERROR, OK, WARN, diagnostic_status
from .timeline import ReferenceTimeline
from .trajectory_goal import INVALID_GOAL, GoalMonitor, PlannedGoal, Tolerances, Verdict


def _reference_signature(config: ControllerConfig) -> Tuple[Any, ...]:
    return (config.reference_type, repr(config.reference))


def _configured_target(config: ControllerConfig) -> Optional[Reference]:
    """Return the configured reference (reference clock); ``None``: hold the pose at start."""
    if config.reference_type in ('hold', 'topic'):
        return None
    reference: Reference = config.reference
    return reference


class ControllerRuntime:
    """The controller's message path; see the module docstring.

    Args:
        config: the validated configuration (:func:`ftde_control.config.build_config`).
        supervision: the supervision parameters
            (:func:`ftde_control.config.supervision.supervision_from`).

    Every method that may publish returns the torques to publish, in order; ``events`` holds
    the log lines (level, text) since :meth:`take_events`, and ``report_now`` is set when the
    status changed in a way /diagnostics must show at once (a stop).
    """

    def __init__(self, config: ControllerConfig, supervision: Supervision) -> None:
        self.n = n = len(config.joints)
        self.config, self.supervision = config, supervision
        self.events: List[Tuple[str, str]] = []
        self.report_now = False
        self._zero = np.zeros(n)
        limits = effort_limits_of(config)
        self.intake = SampleIntake(
            config.joints,
            supervision.max_joint_speed,
            supervision.position_lower,
            supervision.position_upper,
            config.use_measured_effort,
        )
        self.timeline = ReferenceTimeline(
            n,
            supervision.start_blend_time,
            supervision.change_blend_time,
            supervision.max_joint_speed,
            self._say,
        )
        self.mixer = LawMixer(
            config.make_controller,
            supervision.change_blend_time,
            config.command_delay,
            config.law != 'ft_tde_ob',
        )
        self.limiter = TorqueLimiter(n, supervision.max_torque_rate, limits, config.rate_hz)
        self.command_path = CommandPathCheck(
            config.joints,
            limits,
            config.use_measured_effort,
            supervision.effort_mismatch_timeout,
            supervision.effort_mismatch_tolerance,
        )
        self.safe_stop = SafeStop(supervision.stop_hold_time)
        self._commands_sent = 0
        self._last_accepted: Optional[float] = None  # steady time of the last accepted sample
        self.pacing = SamplePacing(config.rate_hz)
        self._explained_zero_stamps = False  # why zero stamps are refused: said once
        #: the FollowJointTrajectory goal being followed, and how the last one ended
        self.goals = GoalFollower(config.joints, self.timeline, self._say)

    # -- state -----------------------------------------------------------------------------
    @property
    def phase(self) -> Phase:
        """What the controller is doing (:class:`Phase`)."""
        return self.safe_stop.phase

    @property
    def stop_reason(self) -> str:
        """Why it last stopped or was deactivated ('' before any)."""
        return self.safe_stop.reason

    @property
    def counts(self) -> Counts:
        """What it did so far (commands, samples accepted and refused, stops)."""
        return Counts(
            commands_sent=self._commands_sent,
            rejected=dict(self.intake.rejected),
            accepted=self.intake.accepted,
            stops=self.safe_stop.count,
        )

    @property
    def ticks_needed(self) -> bool:
        """Whether the caller's tick timer must run (else it may sleep until a state waits).

        Not while the arm paces the loop: commanding, nothing waiting for a tick, and the last
        command answered a state on arrival because it came at least ``ARRIVAL_SPACING``
        periods after the one before (an arm no faster than ``rate_hz``). Then a tick would
        only mark a sample as due that the spacing rule answers anyway, and the feedback
        timeout is judged by the watchdog and by each arriving state. A 1 kHz timer cost
        about 80 µs of CPU per period in an idle EventsExecutor node, a quarter of the echo
        node's whole cost per sample (benchmarks/tick_cpu.py). A state that must wait for a
        tick (:meth:`defers`, or one held as pending) wants the timer again.
        """
        paced = self.pacing.paced
        return not (paced and self.phase == Phase.RUNNING and self.intake.pending is None)

    def feedback_deadline(self) -> Optional[float]:
        """Return the steady time (s) a state must be accepted by; ``None`` if not commanding.

        The last accepted state's arrival plus ``feedback_timeout``: a watchdog that checks
        then finds feedback loss as one that checks often would (:meth:`on_watchdog`).
        """
        if self.phase != Phase.RUNNING or self._last_accepted is None:
            return None
        return self._last_accepted + self.config.feedback_timeout

    def holding(self, now: float) -> bool:
        """Whether a stop's zero torque is still being repeated at ``now`` (steady, s)."""
        return self.safe_stop.holding(now)

    def take_command_writer_renewal(self) -> bool:
        """Whether the caller should replace its command writer now (true once per request).

        Requested when the applied-effort check stops a start of which the arm applied no
        command, at the 1st, 4th, 16th, ... such start in a row (counted from activation or
        from the last command the arm was seen to apply): a writer that matched the arm's
        reader but delivers nothing to it stays so, and a new writer is matched afresh. The
        request comes with the stop's zero torque, which should go out on both writers.
        """
        return self.command_path.take_renewal()

    def _say(self, level: str, text: str) -> None:
        self.events.append((level, text))

    # -- lifecycle -------------------------------------------------------------------------
    def activate(self, now: float) -> None:
        """Start commanding from the next accepted sample (``now``: steady clock, s)."""
        self.safe_stop.activate()
        self.intake.forget()
        self.mixer.stop()
        self.timeline.reset(_configured_target(self.config))
        self.limiter.reset()
        self.command_path.activate()
        self.pacing.restart()
        self._say('info', 'active: starts at the first accepted joint state')
        self.report_now = True

    def deactivate(self, now: float, reason: str = 'deactivated') -> List[Output]:
        """Stop commanding: zero torque now, repeated for ``stop_hold_time``."""
        self.safe_stop.deactivate(reason, now)
        self._say('warn', f'{reason}: zero torque sent, not commanding')
        self.goals.abort(f'the controller stopped commanding ({reason})')
        return self._zero_stop()

    def shutdown(self, now: float, reason: str) -> List[Output]:
        """Stop before the process ends: zero torque if anything was commanded since the last."""
        if self.phase == Phase.RUNNING or self.holding(now):
            return self.deactivate(now, reason)
        self.safe_stop.phase = Phase.INACTIVE
        return []

    def reconfigure(self, config: ControllerConfig, supervision: Supervision) -> None:
        """Take new runtime parameters (``joints`` and ``rate_hz`` are read-only).

        The limits, timeouts and gate bounds apply from the next sample; a changed law or
        reference is cross-faded in over ``change_blend_time`` from the next command (the
        reference clock runs on).
        """
        old = self.config
        self.config, self.supervision = config, supervision
        limits = effort_limits_of(config)
        self.intake.reconfigure(
            supervision.max_joint_speed, supervision.position_lower, supervision.position_upper
        )
        self.intake.use_measured_effort = config.use_measured_effort
        self.timeline.reconfigure(
            supervision.start_blend_time, supervision.change_blend_time, supervision.max_joint_speed
        )
        self.limiter.reconfigure(supervision.max_torque_rate, limits)
        self.command_path.reconfigure(
            limits,
            config.use_measured_effort,
            supervision.effort_mismatch_timeout,
            supervision.effort_mismatch_tolerance,
        )
        self.safe_stop.stop_hold_time = supervision.stop_hold_time
        running = self.phase == Phase.RUNNING
        law_changed = old.law_signature() != config.law_signature()
        if self.mixer.reconfigure(
            config.make_controller,
            supervision.change_blend_time,
            config.command_delay,
            config.law != 'ft_tde_ob',
            law_changed and running,
        ):
            self._say('info', 'law parameters changed: cross-fading to the new law')
        if _reference_signature(old) != _reference_signature(config):
            if self.goals.goal is not None:
                self.goals.end(Verdict(INVALID_GOAL, 'aborted: the reference parameters changed'))
            self.timeline.retarget(_configured_target(config), running)

    # -- inputs ----------------------------------------------------------------------------
    def on_joint_state(
        self,
        stamp: float,
        names: Sequence[str],
        positions: Sequence[float],
        velocities: Sequence[float],
        efforts: Sequence[float],
        now_ros: float,
        now: float,
    ) -> List[Output]:
        """Judge a joint state; command from it if a sample is due.

        Args:
            stamp: its header stamp, s.
            names, positions, velocities, efforts: its arrays (velocities, efforts may be empty).
            now_ros: the node's ROS clock (the stamps' time base), s.
            now: the steady clock, s.
        """
        # a state that ends a gap longer than feedback_timeout stops the law as the watchdog
        # would have: after a stall of this process (its timers had no chance to fire first),
        # the law's step across the gap took an arm that had drifted 0.67 rad under the held
        # torque to the effort limits. The state itself starts the history the resume needs.
        stopped = self._check_feedback(now)
        intake = self.intake
        previous = intake.arrival_stamp
        running = self.phase == Phase.RUNNING
        try:
            sample = intake.judge(
                stamp,
                names,
                positions,
                velocities,
                efforts,
                now_ros,
                now,
                self.mixer.needs_velocity,
                waiting=self.phase in (Phase.WAITING, Phase.STOPPED),
            )
        except Exception as error:  # noqa: BLE001 - nothing that arrives may stop the node
            intake.refuse('malformed', f'{type(error).__name__}: {error}')
            sample = None
        if sample is None:
            if not self._explained_zero_stamps and intake.last_refusal.startswith(_ZERO_STAMP):
                self._explain_zero_stamps(now_ros)
            if running and not intake.resent:
                return self._fault(f'joint state refused ({intake.last_refusal})', now)
            return stopped
        self._last_accepted = now
        if stopped:  # the state starts the resume's history; a fresh one starts the resume
            intake.pending = None
            return stopped
        if not self.pacing.answers_on_arrival(sample.stamp, previous):  # waits for the tick
            return []
        return self._process(now)

    def _explain_zero_stamps(self, now_ros: float) -> None:
        """Say, once, why states stamped 0 are refused, and what to set."""
        self._explained_zero_stamps = True
        self._say(
            'warn',
            f'joint states stamped 0 s are refused: the ROS clock reads {now_ros:.3f} s, so '
            '0 is an unset stamp. A simulation that stamps its states with its own time from '
            '0 (ftde_sim arm_sim, lockstep by default) needs the controller on its clock: set '
            'use_sim_time: true (-p use_sim_time:=true); a driver must stamp its states',
        )

    def defers(self, stamp: float) -> bool:
        """Whether a joint state stamped ``stamp`` (s) may wait, unjudged, for the next tick.

        While commanding, a state that would not be commanded on arrival (no tick since the
        last command, and less than ``ARRIVAL_SPACING / rate_hz`` after the state before it,
        accepted or deferred, or after the last command) matters only if it is still the
        newest at the next tick: the node keeps the newest such state and hands it over then,
        dropping the ones it supersedes (counted, :meth:`superseded`). A driver that
        publishes far faster than ``rate_hz`` then costs a stamp read per state, not a judged
        sample (a 20 kHz flood cut the command rate to 0.3 of 1 kHz when every state was
        judged). Not commanding, with a tick due, or for an arm no faster than the rate, every
        state is judged on arrival.
        """
        intake = self.intake
        previous = intake.arrival_stamp
        if self.phase != Phase.RUNNING or previous is None:
            return False
        wait = self.pacing.waits(stamp, previous)
        if wait:  # it arrived: the next state's spacing is from it (on_joint_state's rule)
            intake.arrival_stamp = stamp
        return wait

    def superseded(self, count: int = 1) -> None:
        """Count ``count`` states that a newer one replaced before they were judged."""
        self.intake.superseded += count

    def on_tick(self, now: float) -> List[Output]:
        """Handle a tick of the control timer (``rate_hz``, ROS clock): a sample is due."""
        outputs = self._check_feedback(now)
        if outputs:
            return outputs
        if self.holding(now):
            return self._repeat_zero(now, 0.0)
        self.pacing.tick()
        return self._process(now)

    def on_watchdog(self, now: float, period: float) -> List[Output]:
        """Handle a steady-clock tick (every ``period`` s): feedback loss, a stop's repetitions."""
        outputs = self._check_feedback(now)
        if outputs:
            return outputs
        if self.holding(now):
            return self._repeat_zero(now, period)
        return []

    def on_time_jump(self, now: float, delta: float) -> List[Output]:
        """Handle a jump back of the ROS clock by ``-delta`` s (at steady ``now``): start afresh.

        A simulation restarted (its clock back to 0) or a bag looped: every stamp to come is
        older than the last one used, so the gate would refuse them all, and a lockstep arm
        waits for a command for ever. Every sample is forgotten; while commanding, the law
        stops (zero torque, held for ``stop_hold_time``) and resumes from the first state after
        the jump, with a new law and a blended reference, as after any stop.
        """
        self.pacing.forget_stamps()
        what = f'ROS time jumped back {-delta:.3f} s (a simulation restarted, a bag looped)'
        if self.phase == Phase.RUNNING:
            return self._fault(what, now)  # forgets the samples
        self.intake.forget()
        if self.phase != Phase.INACTIVE:
            self._say('warn', f'{what}: earlier samples forgotten; starts from the next state')
        return []

    def set_trajectory(
        self,
        offsets: FloatArray,
        positions: FloatArray,
        velocities: FloatArray,
        accelerations: FloatArray,
    ) -> Optional[str]:
        """Follow a trajectory (``reference.type`` topic); returns why not, or ``None``.

        Times are relative to now (the last command); like ros2_control's trajectory
        controller, it starts from where the reference is now (NaN: left out).
        """
        if self.config.reference_type != 'topic':
            return 'reference.type is not "topic": trajectory ignored'
        if self.phase != Phase.RUNNING:
            return 'trajectory ignored: not commanding'
        problem = self.timeline.set_trajectory(offsets, positions, velocities, accelerations)
        if problem is None and self.goals.goal is not None:  # it replaces the goal's trajectory
            self.goals.end(Verdict(INVALID_GOAL, 'Current goal preempted by a trajectory topic'))
        return problem

    # -- FollowJointTrajectory goals --------------------------------------------------------
    @property
    def goal(self) -> Optional[GoalMonitor]:
        """The accepted FollowJointTrajectory goal being followed, or ``None``."""
        return self.goals.goal

    def follow_goal(self, planned: PlannedGoal, tolerances: Tolerances) -> Optional[str]:
        """Follow an accepted goal from the current reference state; returns why not, or None.

        A goal being followed is replaced (its verdict is the caller's: it preempted it).
        Each command is then judged (:class:`~.goal_follower.GoalFollower`); a violated
        tolerance ends the goal and holds the reference where the arm is, and
        :meth:`take_goal_verdict` returns the verdict once.
        """
        if self.config.reference_type != 'topic':
            return 'reference.type is not "topic"'
        if self.phase != Phase.RUNNING:
            return f'not commanding ({self.phase.value})'
        return self.goals.follow(planned, tolerances)

    def cancel_goal(self) -> None:
        """End the goal being followed without a verdict; the reference rests where the arm is."""
        self.goals.cancel()

    def take_goal_verdict(self) -> Optional[Verdict]:
        """Return how the last goal ended (once), or ``None`` while it runs or was taken."""
        return self.goals.take_verdict()

    # -- the sample path -------------------------------------------------------------------
    def _check_feedback(self, now: float) -> List[Output]:
        if self.phase != Phase.RUNNING or self._last_accepted is None:
            return []
        quiet = now - self._last_accepted
        timeout = self.config.feedback_timeout
        if quiet > timeout:
            return self._fault(
                f'feedback lost: no accepted joint state for {quiet:.3f} s '
                f'(feedback_timeout {timeout:g} s)',
                now,
            )
        return []

    def _process(self, now: float) -> List[Output]:
        intake = self.intake
        sample = intake.pending
        if sample is None or self.phase == Phase.INACTIVE or self.holding(now):
            return []
        if self.phase in (Phase.WAITING, Phase.STOPPED):
            if now - sample.received > self.config.feedback_timeout:
                intake.pending = None  # too old to start from
                return []
            try:
                self._start(sample)
            except Exception as error:  # noqa: BLE001 - a law that cannot start: stop
                intake.pending = None
                self.safe_stop.phase = Phase.RUNNING
                return self._fault(f'law failed to start: {type(error).__name__}: {error}', now)
        intake.pending = None
        self.pacing.commanded(sample.stamp)
        fault = self.command_path.check(sample.effort, now)
        if fault is not None:
            return self._fault(fault, now)
        try:
            output = self._command(sample, now)
        except Exception as error:  # noqa: BLE001 - any error of the law stops it safely
            return self._fault(f'law error: {type(error).__name__}: {error}', now)
        if output is None:
            return self._fault('torque not finite', now)
        return [output]

    def _start(self, sample: AcceptedSample) -> None:
        """Start (or resume) the law at an accepted sample, from its measured pose."""
        t = sample.stamp
        velocity = self.intake.start_velocity(sample)
        resuming = self.timeline.start(t, sample.q, velocity)
        self.mixer.start(t, sample.q, velocity)  # TDE's first difference from it, not 0
        self.limiter.reset()
        self.command_path.start(sample.received)
        self.safe_stop.phase = Phase.RUNNING
        what = 'resumed' if resuming else 'started'
        self._say(
            'info',
            f'{self.config.law} {what} at t = {t:.6f} s from q = {np.round(sample.q, 4).tolist()}',
        )
        self.report_now = True

    def _command(self, sample: AcceptedSample, now: float) -> Optional[Output]:
        t = sample.stamp
        tau, references = self.timeline.sample(t)
        limiter = self.limiter
        torque = self.mixer.step(
            t, tau, sample.q, sample.dq, references, sample.effort, limiter.last_sent
        )
        # before the limiter too: it would clip an infinite torque to the effort limits
        if not _all_finite(torque):
            return None
        torque = limiter.limit(torque, t, self.command_path.bound)
        if not _all_finite(torque):
            return None
        limiter.sent(torque, t)
        self.mixer.sent(torque)
        self.command_path.sent(torque, now)
        q_ref = references[0]
        self.timeline.commanded(t, tau, q_ref)
        self._commands_sent += 1
        goals = self.goals
        velocity = sample.dq
        if goals.goal is not None and velocity is None:  # ft_tde_ob: the observer's estimate
            velocity = self.mixer.controller.velocity_estimate
        goals.commanded(tau, references, sample.q, velocity)
        if (self._commands_sent - 1) % self.config.state_decimation:  # the 1st, 1 + k-th, ...
            return Output(torque, stamp=t)
        controller = self.mixer.controller
        return Output(
            torque,
            stamp=t,
            state={
                'q_ref': q_ref,
                'dq_ref': references[1],
                'ddq_ref': references[2],
                'error': sample.q - q_ref,
                'velocity_estimate': controller.velocity_estimate,
                'uncertainty_estimate': controller.uncertainty_estimate,
                'torque': torque,
            },
        )

    # -- stops -----------------------------------------------------------------------------
    def _fault(self, reason: str, now: float) -> List[Output]:
        """Stop safely after a fault: zero torque, ERROR once, resume after the hold."""
        if not self.safe_stop.fault(reason, now):
            return []
        self._say('error', f'safe stop: {reason}; zero torque sent, not commanding')
        self.goals.abort(f'safe stop: {reason}')
        return self._zero_stop()

    def _zero_stop(self) -> List[Output]:
        self.intake.forget()
        self.mixer.stop()
        self.limiter.reset()
        self.report_now = True
        return [Output(self._zero.copy(), stop=True)]

    def _repeat_zero(self, now: float, interval: float) -> List[Output]:
        if not self.safe_stop.repeat_due(now, interval):
            return []
        return [Output(self._zero.copy(), stop=True)]

    # -- reporting -------------------------------------------------------------------------
    def take_events(self) -> List[Tuple[str, str]]:
        """Return and forget the log lines (level, text) since the last call."""
        events = list(self.events)
        self.events.clear()
        return events

    def status(self) -> Tuple[int, str, List[Tuple[str, str]]]:
        """Return (level, message, key/values) for /diagnostics; clears ``report_now``."""
        self.report_now = False
        return diagnostic_status(self)


#: how SampleIntake.last_refusal begins for a zero stamp
_ZERO_STAMP = RejectReason.STAMP_ZERO.value


def _all_finite(values: FloatArray) -> bool:
    """Whether every entry of (n,) ``values`` is finite (a finite sum is; 0.5 µs, not 3)."""
    floats = values.tolist()
    return math.isfinite(sum(floats)) or all(map(math.isfinite, floats))


__all__ = ['ARRIVAL_SPACING', 'ControllerRuntime', 'Counts', 'ERROR', 'OK', 'Output', 'WARN']
