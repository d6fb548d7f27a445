# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller's message path without ROS: joint states in, torques and safe stops out.

:class:`ControllerRuntime` is what the ``controller`` node does with each message and timer
tick, as plain Python (the node, :mod:`ftde_control.nodes.controller`, is glue: it converts
messages, reads clocks and publishes what this returns), so that property-based tests can drive
it with any sequence of inputs.

Phases: ``inactive`` (the lifecycle node is not active: nothing is commanded), ``waiting``
(active, no accepted sample yet), ``running`` (commanding), ``stopped`` (active, after a safe
stop; it resumes by itself). The law starts at the first accepted sample after activation.

Every joint state is judged when it arrives (and answered then if a tick of ``rate_hz`` came
since the last command, or if the arm samples no faster than ``rate_hz``:
:data:`ARRIVAL_SPACING`; else at the next tick): read by name (:class:`JointStateReader`:
missing or duplicated joints, wrong lengths, non-finite values), then :class:`SampleGate`
(stamps zero,
repeated, backwards or in the future, position jumps beyond ``max_joint_speed``) and
``position_limits``. A refused sample is counted per reason (:meth:`ControllerRuntime.status`)
and never reaches the estimators. A commanding controller stops safely on a refused sample, on
``feedback_timeout`` without an accepted one (measured on the steady clock the caller passes,
so that it fires when a simulation's clock stops too; judged at every tick, watchdog tick and
arriving state, so that a state ending a stall of the caller stops the law instead of stepping
it across the gap), on any error of the law, on a non-finite
torque, or when the arm's reported effort (``use_measured_effort``) matches none of the torques
sent for ``effort_mismatch_timeout`` (the commands do not reach the arm:
:class:`~ftde_control.core.supervision.AppliedEffortMonitor`): it sends zero torque at once and
repeats it at every tick for ``stop_hold_time``, reports ERROR once (with the reason), forgets
the old samples (``SampleGate.reset``), and resumes only after the hold, from a fresh accepted
sample, with a new law (observer and TDE reset at that sample) and the reference blended from
the measured pose over ``start_blend_time``
(:class:`~ftde_control.core.supervision.BlendedReference`): no torque step on resume. A blend
or cross-fade over a wide gap takes longer, so that it moves at no more than half of
``max_joint_speed`` (:func:`~ftde_control.core.supervision.blend_duration`): the arm that
follows it stays within the gate's bound on its samples.
Deactivation sends zero torque too (as ros2_control's JointGroupEffortController writes zero
when it is deactivated) and holds it the same way.

The reference clock is the samples' stamps, from the first sample after activation: a resume
continues it (the sine is where it would have been), and a clock that jumped back (a bag that
loops, a driver that restarted) continues from where it stopped. ``hold`` (and ``topic``
before any trajectory) holds the pose measured at activation.

A runtime change of the law's or the reference's parameters keeps the reference clock and
cross-fades over ``change_blend_time``: the old and the new law both run, the new one reset
at the first sample after the change (its observer from the old law's velocity estimate), and
the torque moves from the old law's to the new one's with the quintic weight
``s = 10x³ − 15x⁴ + 6x⁵``; a changed reference fades the same way. Both laws' TDE are told the
torque that was sent. Every torque is rate limited (``max_torque_rate``); after a start, with
the effort check, it stays within twice ``effort_mismatch_tolerance`` until the arm reports an
effort that shows a command applied (so a command path that comes up late, or never, gets no
torque risen meanwhile: the check stops such a start); it is clipped to ``effort_limits`` last.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Deque, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ftde_msgs_py.conversions import ConversionError, JointStateReader

from .config import ControllerConfig
from .core.errors import FtdeError, ParameterError
from .core.laws import Controller
from .core.linalg import FloatArray
from .core.references import HoldReference, TrajectoryReference
from .core.supervision import (
    RELATIVE_REASONS,
    AppliedEffortMonitor,
    BlendedReference,
    Reference,
    RejectReason,
    SampleChecks,
    SampleGate,
    blend_duration,
    quintic,
)

Sample = Tuple[FloatArray, FloatArray, FloatArray]

#: diagnostic levels (diagnostic_msgs/DiagnosticStatus)
OK, WARN, ERROR = 0, 1, 2
#: why a sample is refused before the gate (JointStateReader's reasons), and by the limits
READ_REASONS = ('missing joint', 'duplicated joint', 'wrong length', 'no velocity', 'malformed')
LIMIT_REASON = 'outside position limits'
#: every reason a sample can be refused for, in the order /diagnostics lists them
REJECT_REASONS: Tuple[str, ...] = (
    tuple(reason.value for reason in RejectReason) + READ_REASONS + (LIMIT_REASON,)
)
NOMINAL_MODELS = ('paper_two_link', 'urdf')
#: samples a start velocity is fitted to (:meth:`ControllerRuntime._start_velocity`)
START_VELOCITY_SAMPLES = 5
#: a sample is answered when it arrives, without waiting for a tick, if it was sampled at
#: least this many control periods (``1 / rate_hz``) after the one before it and after the
#: last one the law ran on: an arm no faster than ``rate_hz`` is answered at once, and a
#: faster one is still decimated by the ticks
ARRIVAL_SPACING = 0.9
#: rad by which they may leave the fitted line (quantisation, and the curvature of a few ms)
START_VELOCITY_RESIDUAL = 1e-3


class Phase(str, Enum):
    """What the controller is doing."""

    INACTIVE = 'inactive'
    WAITING = 'waiting'
    RUNNING = 'running'
    STOPPED = 'stopped'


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

    allow_unlimited_effort: bool = False
    max_torque_rate: Optional[FloatArray] = None
    position_lower: Optional[FloatArray] = None
    position_upper: Optional[FloatArray] = None
    max_joint_speed: float = 100.0
    stop_hold_time: float = 0.5
    start_blend_time: float = 2.0
    change_blend_time: float = 0.5
    effort_mismatch_timeout: float = 0.05
    effort_mismatch_tolerance: float = 0.05
    nominal_model: Optional[str] = None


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

    Raises:
        ParameterError: a value that the schema cannot refuse (a NaN, lower >= upper), with the
            parameter named.
    """
    rate = _joint_values('max_torque_rate', values.get('max_torque_rate'), n)
    if rate is not None and not np.all(rate > 0.0):
        raise ParameterError(f'max_torque_rate must be > 0, got {rate.tolist()}')
    lower = _joint_values('position_limits.lower', values.get('position_limits.lower'), n)
    upper = _joint_values('position_limits.upper', values.get('position_limits.upper'), n)
    if lower is not None and upper is not None and not np.all(lower < upper):
        raise ParameterError(
            f'position_limits.lower must be below position_limits.upper, got {lower.tolist()} '
            f'and {upper.tolist()}'
        )
    model = values.get('nominal_model')
    if model is not None and model not in NOMINAL_MODELS:
        raise ParameterError(f'nominal_model must be one of {NOMINAL_MODELS}, got {model!r}')
    return Supervision(
        allow_unlimited_effort=bool(values.get('allow_unlimited_effort', False)),
        max_torque_rate=rate,
        position_lower=lower,
        position_upper=upper,
        max_joint_speed=_finite_positive('max_joint_speed', values.get('max_joint_speed', 100.0)),
        stop_hold_time=_finite_positive('stop_hold_time', values.get('stop_hold_time', 0.5), True),
        start_blend_time=_finite_positive(
            'start_blend_time', values.get('start_blend_time', 2.0), True
        ),
        change_blend_time=_finite_positive(
            'change_blend_time', values.get('change_blend_time', 0.5)
        ),
        effort_mismatch_timeout=_finite_positive(
            'effort_mismatch_timeout', values.get('effort_mismatch_timeout', 0.05), True
        ),
        effort_mismatch_tolerance=_finite_positive(
            'effort_mismatch_tolerance', values.get('effort_mismatch_tolerance', 0.05)
        ),
        nominal_model=model,
    )


def effort_limits_of(config: ControllerConfig) -> Optional[FloatArray]:
    """Return the finite effort limits (n,) N·m of a configuration (``None``: unlimited)."""
    limits = config.law_kwargs.get('effort_limits')
    if limits is None:
        return None
    array = np.asarray(limits, dtype=float)
    return array if np.all(np.isfinite(array)) else None


def start_checks(config: ControllerConfig, supervision: Supervision) -> List[str]:
    """Check a configuration before it commands an arm; returns the warnings, as text.

    Raises:
        ParameterError: the configuration must not command an arm: no (finite) effort
            limits without ``allow_unlimited_effort``.
    """
    warnings = []
    if effort_limits_of(config) is None:
        if not supervision.allow_unlimited_effort:
            raise ParameterError(
                'effort_limits: not set (or infinite), so the torque would be unlimited; set '
                'effort_limits (N m per joint) for the arm, or allow_unlimited_effort: true for '
                'a simulation'
            )
        warnings.append('effort_limits not set: the torque is unlimited (allow_unlimited_effort)')
    if supervision.nominal_model == 'urdf':
        warning = urdf_arm_tde_check(config, supervision)
        if warning:
            warnings.append(warning)
    if supervision.nominal_model == 'paper_two_link' and len(config.joints) == 2:
        contraction = paper_arm_contraction(config, supervision)
        if contraction is not None and contraction >= 1.0:
            warnings.append(
                'inertia_bar violates condition (A5) on the paper two-link arm: '
                f'max ||I - M(q)^-1 M-bar|| = {contraction:.3f} >= 1, so TDE may diverge'
            )
    return warnings


#: configurations :func:`urdf_arm_tde_check` samples (about 50 ms at 7 joints)
URDF_CHECK_SAMPLES = 500


def urdf_arm_tde_check(config: ControllerConfig, supervision: Supervision) -> str:
    """Warn if the constant M̄ makes TDE's error map unstable somewhere on the URDF arm.

    Samples :data:`URDF_CHECK_SAMPLES` configurations within ``position_limits`` (else the
    URDF's) and takes the worst spectral radius of the TDE error map
    (:func:`ftde_control.analysis.mbar.worst_case`). A radius ≥ 1 means TDE diverges there
    whatever the gains; a radius < 1 is necessary, not sufficient (``ftde check-mbar`` runs the
    closed loop). Nothing to check for fidc or ``tde.inertia: model``.

    Returns:
        The warning, or ``''``.
    """
    model = config.nominal_model
    if model is None or config.law == 'fidc' or 'inertia_model' in config.law_kwargs:
        return ''
    from .analysis.mbar import TdeLoop, sample_configurations, worst_case
    from .core.params import inertia_matrix

    configurations = sample_configurations(model, URDF_CHECK_SAMPLES, seed=0)
    lower, upper = supervision.position_lower, supervision.position_upper
    if lower is not None:
        configurations = np.maximum(configurations, lower)
    if upper is not None:
        configurations = np.minimum(configurations, upper)
    from .core.params import PAPER_TWO_LINK_INERTIA_BAR  # TdeParams' default at 2 joints

    given = config.law_kwargs.get('inertia_bar', PAPER_TWO_LINK_INERTIA_BAR)
    m_bar = inertia_matrix('inertia_bar', given, len(config.joints))
    from .core.params import ObserverGains

    kwargs = config.law_kwargs
    observer = ObserverGains(**{k: kwargs[k] for k in ('h1', 'h2', 'epsilon') if k in kwargs})
    loop = TdeLoop(
        config.law, 1.0 / config.rate_hz, kwargs.get('tde_filter_time_constant'), observer
    )
    worst = worst_case(model, m_bar, configurations, loop)
    if worst.stable:
        return ''
    where = ', '.join(f'{q:.2f}' for q in worst.radius_configuration)
    return (
        f'inertia_bar makes TDE diverge on the URDF arm: the error map of {config.law} has '
        f'spectral radius {worst.spectral_radius:.3f} >= 1 at q = [{where}] (worst of '
        f'{worst.samples} sampled configurations); run ftde check-mbar for an M-bar, or use '
        'tde.inertia: model'
    )


def paper_arm_contraction(config: ControllerConfig, supervision: Supervision) -> Optional[float]:
    """``max ‖I − M(q)⁻¹M̄‖`` of the configured M̄ on the paper's Table 1 arm (``None``: fidc).

    Over the elbow's range (M depends on q2 only): its position limits, else a full turn.
    """
    if config.law == 'fidc' or 'inertia_model' in config.law_kwargs:
        return None  # no M-bar, or M-bar(q) of the model: (A5) holds by construction
    from .core.params import PAPER_TWO_LINK_INERTIA_BAR
    from .core.stability import configuration_grid, tde_contraction
    from .models import TABLE1_ACTUAL, TwoLinkModel

    m_bar = config.law_kwargs.get('inertia_bar', PAPER_TWO_LINK_INERTIA_BAR)
    low, high = -math.pi, math.pi
    if supervision.position_lower is not None and math.isfinite(supervision.position_lower[1]):
        low = max(low, float(supervision.position_lower[1]))
    if supervision.position_upper is not None and math.isfinite(supervision.position_upper[1]):
        high = min(high, float(supervision.position_upper[1]))
    grid = configuration_grid([0.0, low], [0.0, high], 73)
    return float(tde_contraction(TwoLinkModel(TABLE1_ACTUAL).mass_matrix, m_bar, grid))


@dataclass
class Output:
    """One torque to publish.

    Attributes:
        torque: (n,) N·m.
        stop: True for the zero torque of a stop (or its repetition).
        stamp: the sample time of a law's command, s (NaN for a stop).
        state: the controller state of a law's command (:data:`CONTROLLER_STATE_LAYOUT`'s
            fields), ``None`` for a stop.
    """

    torque: FloatArray
    stop: bool = False
    stamp: float = math.nan
    state: Optional[Dict[str, FloatArray]] = None


@dataclass
class _Accepted:
    """A sample that passed every check, not yet used."""

    stamp: float
    q: FloatArray
    dq: Optional[FloatArray]
    effort: Optional[FloatArray]
    received: float  # steady clock, s


@dataclass
class _Law:
    """A running law and the torque it last returned (to tell it what was sent instead)."""

    controller: Controller
    last_output: Optional[FloatArray] = None
    started: bool = False
    initial_velocity: Optional[FloatArray] = None


def _is_power_of_four(count: int) -> bool:
    return count > 0 and count & (count - 1) == 0 and (count.bit_length() - 1) % 2 == 0


@dataclass
class _Shifted:
    """``reference.sample(t + shift)``: a reference on another clock."""

    reference: Reference
    shift: float

    def sample(self, t: float) -> Sample:
        """Sample the reference at ``t + shift``."""
        return self.reference.sample(t + self.shift)


@dataclass
class _CrossFade:
    """``(1 − s) old + s new`` from ``start`` over ``duration`` s, with its derivatives."""

    old: Reference
    new: Reference
    start: float
    duration: float

    def done(self, t: float) -> bool:
        """Whether the fade is over at ``t``."""
        return t >= self.start + self.duration

    def sample(self, t: float) -> Sample:
        """Return the faded (q_d, q̇_d, q̈_d) at ``t``."""
        new = [np.asarray(v, dtype=float) for v in self.new.sample(t)]
        if self.done(t):
            return new[0], new[1], new[2]
        old = [np.asarray(v, dtype=float) for v in self.old.sample(t)]
        s, ds, dds = quintic(t - self.start, self.duration)
        gap = [b - a for a, b in zip(old, new)]
        return (
            old[0] + s * gap[0],
            old[1] + s * gap[1] + ds * gap[0],
            old[2] + s * gap[2] + 2.0 * ds * gap[1] + dds * gap[0],
        )


def _law_signature(config: ControllerConfig) -> Tuple[Any, ...]:
    """Return what a law is built from, comparable (a model object by its type)."""

    def plain(value: Any) -> Any:
        if isinstance(value, np.ndarray):
            return tuple(value.ravel().tolist())
        if isinstance(value, (int, float, str, bool, type(None))):
            return value
        return type(value).__name__

    return (config.law,) + tuple(sorted((k, plain(v)) for k, v in config.law_kwargs.items()))


def _reference_signature(config: ControllerConfig) -> Tuple[Any, ...]:
    return (config.reference_type, repr(config.reference))


@dataclass
class _JointSample:
    """A JointState's arrays, as :class:`JointStateReader` reads them."""

    name: Sequence[str]
    position: Sequence[float]
    velocity: Sequence[float]
    effort: Sequence[float]


@dataclass
class _Counts:
    accepted: int = 0
    commands_sent: int = 0
    stops: int = 0
    rejected: Dict[str, int] = field(default_factory=lambda: dict.fromkeys(REJECT_REASONS, 0))


class ControllerRuntime:
    """The controller's message path; see the module docstring.

    Args:
        config: the validated configuration (:func:`ftde_control.config.build_config`).
        supervision: the supervision parameters (:func:`supervision_from`).

    Every method that may publish returns the torques to publish, in order; ``events`` holds
    the log lines (level, text) since :meth:`take_events`, and ``report_now`` is set when the
    status changed in a way /diagnostics must show at once (a stop).
    """

    def __init__(self, config: ControllerConfig, supervision: Supervision) -> None:
        self.n = len(config.joints)
        self.config, self.supervision = config, supervision
        self._effort_limits = effort_limits_of(config)  # (n,) N m, or None: read per command
        self._reader = JointStateReader(config.joints)
        self._gate = SampleGate(SampleChecks(max_joint_speed=supervision.max_joint_speed), self.n)
        self.counts = _Counts()
        self.phase = Phase.INACTIVE
        self.stop_reason = ''
        self.events: List[Tuple[str, str]] = []
        self.report_now = False
        self._zero = np.zeros(self.n)
        self._hold_until = -math.inf
        self._last_zero = -math.inf
        self._pending: Optional[_Accepted] = None
        self._newest: Optional[_Accepted] = None  # the last accepted sample
        self._resent = False  # the last refused sample was the last accepted one sent again
        #: the last accepted samples since the last stop or activation, for a start velocity
        self._history: Deque[_Accepted] = deque(maxlen=START_VELOCITY_SAMPLES)
        self._last_accepted: Optional[float] = None  # steady time of the last accepted sample
        self._last_refusal = ''
        self._due = True
        self._commanded_stamp = -math.inf  # of the last sample the law was run on
        self._law: Optional[_Law] = None
        self._fading: Optional[Tuple[_Law, Optional[float]]] = None  # old law, fade start τ
        self._target: Optional[Reference] = None  # the configured reference, on the ref clock
        self._reference: Optional[Reference] = None  # what is sampled (blends included)
        self._change_reference: Optional[Reference] = None  # a changed target to fade into
        self._anchor: Optional[float] = None  # the stamp at reference time 0
        self._last_stamp: Optional[float] = None  # of the last command
        self._last_tau = 0.0
        self._last_sent = self._zero.copy()
        self._last_command: Optional[Tuple[FloatArray, FloatArray]] = None  # q_ref, q
        self._effort_monitor: Optional[AppliedEffortMonitor] = None  # built at each start
        #: (n,) N m the torque stays within until the arm is seen to apply a command
        self._unconfirmed_bound: Optional[FloatArray] = None
        #: the command writer is to be renewed (take_command_writer_renewal)
        self._renew_command_writer = False
        #: starts in a row the effort check stopped with no command applied
        self._unapplied_starts = 0

    # -- lifecycle -----------------------------------------------------------------------------
    def activate(self, now: float) -> None:
        """Start commanding from the next accepted sample (``now``: steady clock, s)."""
        self.phase = Phase.WAITING
        self._hold_until = -math.inf
        self._gate.reset()
        self._pending, self._law, self._fading = None, None, None
        self._newest = None
        self._history.clear()
        self._anchor, self._last_stamp, self._last_tau = None, None, 0.0
        self._target = self._configured_target()
        self._reference, self._change_reference = None, None
        self._last_sent = self._zero.copy()
        self._due = True
        self._unapplied_starts = 0
        self.events.append(('info', 'active: starts at the first accepted joint state'))
        self.report_now = True

    def deactivate(self, now: float, reason: str = 'deactivated') -> List[Output]:
        """Stop commanding: zero torque now, repeated for ``stop_hold_time``."""
        self.phase = Phase.INACTIVE
        self.stop_reason = reason
        self.events.append(('warn', f'{reason}: zero torque sent, not commanding'))
        return self._zero_stop(now)

    def shutdown(self, now: float, reason: str) -> List[Output]:
        """Stop before the process ends: zero torque if anything was commanded since the last."""
        if self.phase == Phase.RUNNING or now < self._hold_until:
            return self.deactivate(now, reason)
        self.phase = Phase.INACTIVE
        return []

    def take_command_writer_renewal(self) -> bool:
        """Whether the caller should replace its command writer now (true once per request).

        Requested when the applied-effort check stops a start of which the arm applied no
        command, at the 1st, 4th, 16th, ... such start in a row (counted from activation or
        from the last command the arm was seen to apply): a writer that matched the arm's
        reader but delivers nothing to it stays so, and a new writer is matched afresh. The
        request comes with the stop's zero torque, which should go out on both writers.
        """
        renew, self._renew_command_writer = self._renew_command_writer, False
        return renew

    def holding(self, now: float) -> bool:
        """Whether a stop's zero torque is still being repeated at ``now`` (steady, s)."""
        return now < self._hold_until

    # -- configuration -------------------------------------------------------------------------
    def reconfigure(self, config: ControllerConfig, supervision: Supervision) -> None:
        """Take new runtime parameters (``joints`` and ``rate_hz`` are read-only).

        The limits, timeouts and gate bounds apply from the next sample; a changed law or
        reference is cross-faded in over ``change_blend_time`` from the next command (the
        reference clock runs on).
        """
        old = self.config
        self.config, self.supervision = config, supervision
        self._effort_limits = effort_limits_of(config)
        self._gate.checks = SampleChecks(max_joint_speed=supervision.max_joint_speed)
        reference_changed = _reference_signature(old) != _reference_signature(config)
        if self.phase != Phase.RUNNING:
            if reference_changed:
                self._target = self._configured_target()  # for the next start
            return
        if _law_signature(old) != _law_signature(config) and self._law is not None:
            previous = self._law
            self._law = _Law(config.make_controller())
            self._law.initial_velocity = previous.controller.velocity_estimate
            self._fading = (previous, None)
            self.events.append(('info', 'law parameters changed: cross-fading to the new law'))
        if reference_changed and self._last_command is not None:
            # to hold (or to topic, until a trajectory comes): where the reference is now
            target = self._configured_target() or HoldReference(self.n, self._last_command[0])
            self._change_reference = target
            self.events.append(('info', 'reference parameters changed: cross-fading'))

    def _configured_target(self) -> Optional[Reference]:
        """Return the configured reference (reference clock); ``None``: hold the pose at start."""
        if self.config.reference_type in ('hold', 'topic'):
            return None
        reference: Reference = self.config.reference
        return reference

    # -- inputs --------------------------------------------------------------------------------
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
        previous = self._newest
        try:
            sample = self._judge(stamp, names, positions, velocities, efforts, now_ros, now)
        except Exception as error:  # noqa: BLE001 - nothing that arrives may stop the node
            self._refuse('malformed', f'{type(error).__name__}: {error}')
            sample = None
        if sample is None:
            if self.phase == Phase.RUNNING and not self._resent:
                return self._stop(f'joint state refused ({self._last_refusal})', now)
            return stopped
        self._last_accepted = now
        if stopped:
            return stopped
        self._pending = sample
        # at once if a tick came since the last command, or if the arm samples no faster than
        # rate_hz: waiting for the next tick cost up to a period, for a third of the samples
        # against a probe at half the rate and two in three against an arm on its own clock
        # at the rate (py-spy: the tick's phase drifts against the arm's)
        spacing = ARRIVAL_SPACING / self.config.rate_hz
        spaced = (
            previous is not None
            and sample.stamp - previous.stamp >= spacing
            and sample.stamp - self._commanded_stamp >= spacing
        )
        return self._process(now) if self._due or spaced else []

    def on_tick(self, now: float) -> List[Output]:
        """Handle a tick of the control timer (``rate_hz``, ROS clock): a sample is due."""
        outputs = self._check_feedback(now)
        if outputs:
            return outputs
        if self.holding(now):
            return self._repeat_zero(now, 0.0)
        self._due = True
        return self._process(now)

    def on_watchdog(self, now: float, period: float) -> List[Output]:
        """Handle a steady-clock tick (every ``period`` s): feedback loss, a stop's repetitions."""
        outputs = self._check_feedback(now)
        if outputs:
            return outputs
        if self.holding(now):
            return self._repeat_zero(now, period)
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
        if self.phase != Phase.RUNNING or self._reference is None:
            return 'trajectory ignored: not commanding'
        if not offsets.size:
            return None
        now = self._last_tau
        current = self._reference.sample(now)
        times = np.concatenate([[now], now + offsets])
        q = np.vstack([current[0], positions])
        dq = np.vstack([current[1], velocities])
        ddq = np.vstack([current[2], accelerations])
        first = 1 if times[1] <= now else 0  # a first point at "now" replaces the current state
        try:
            trajectory = TrajectoryReference(times[first:], q[first:], dq[first:], ddq[first:])
        except FtdeError as error:
            return f'trajectory refused: {error}'
        self._target = self._reference = trajectory
        self._change_reference = None
        return None

    # -- the sample path -----------------------------------------------------------------------
    def _refuse(self, reason: str, text: str) -> None:
        self.counts.rejected[reason] = self.counts.rejected.get(reason, 0) + 1
        self._last_refusal = f'{reason}: {text}' if text else reason

    def _needs_velocity(self) -> bool:
        laws = [self._law] + ([self._fading[0]] if self._fading is not None else [])
        needed = [law.controller.needs_velocity for law in laws if law is not None]
        if not needed:  # not running: what the configured law needs
            return self.config.law != 'ft_tde_ob'
        return any(needed)

    def _judge(
        self,
        stamp: float,
        names: Sequence[str],
        positions: Sequence[float],
        velocities: Sequence[float],
        efforts: Sequence[float],
        now_ros: float,
        now: float,
    ) -> Optional[_Accepted]:
        self._resent = False
        msg = _JointSample(names, positions, velocities, efforts)
        needs_velocity = self._needs_velocity()
        try:
            q = self._reader.positions(msg)
            dq = self._reader.velocities(msg) if needs_velocity else None
            if needs_velocity and dq is None:
                self._refuse('no velocity', f'{self.config.law} needs velocities')
                return None
            effort = self._reader.efforts(msg) if self.config.use_measured_effort else None
        except ConversionError as error:
            reason = error.reason if error.reason in REJECT_REASONS else 'malformed'
            self._refuse(reason, str(error))
            return None
        stamp = float(stamp)
        gate_reason = self._gate.check(stamp, q, now_ros, dq)
        if gate_reason is not None:
            self.counts.rejected[gate_reason.value] += 1
            self._last_refusal = f'{gate_reason.value} (stamp {stamp!r})'
            # the last accepted state sent again (a driver's or a lockstep arm's heartbeat) is
            # not used twice, but it is no fault: no stop. A driver that only repeats itself
            # still ends in the feedback timeout, since nothing new is accepted.
            newest = self._newest
            self._resent = (
                gate_reason is RejectReason.STAMP_REPEATED
                and newest is not None
                and np.array_equal(np.asarray(q, dtype=float), np.asarray(newest.q, dtype=float))
            )
            if gate_reason in RELATIVE_REASONS and self.phase in (Phase.WAITING, Phase.STOPPED):
                # not commanding, and this sample contradicts the last accepted one: judge the
                # next against this one, so that the arm's own samples start the law once a
                # stray one (another publisher, a far-future stamp) or a restarted driver's
                # older clock has stopped contradicting them: the law starts from the first
                # sample consistent with this one.
                self._gate.restart_from(stamp, q)
                self._pending = None
                # nor may the sample this contradicts give the start velocity
                self._history.clear()
            return None
        outside = self._outside_limits(q)
        if outside:
            self._refuse(LIMIT_REASON, outside)
            return None
        self.counts.accepted += 1
        accepted = _Accepted(stamp, q, dq, effort, now)
        self._newest = accepted
        self._history.append(accepted)
        return accepted

    def _outside_limits(self, q: FloatArray) -> str:
        lower, upper = self.supervision.position_lower, self.supervision.position_upper
        for i, name in enumerate(self.config.joints):
            if (lower is not None and q[i] < lower[i]) or (upper is not None and q[i] > upper[i]):
                low = -math.inf if lower is None else lower[i]
                high = math.inf if upper is None else upper[i]
                return f'{name} at {q[i]:.4g} rad, limits [{low:.4g}, {high:.4g}]'
        return ''

    def _check_feedback(self, now: float) -> List[Output]:
        if self.phase != Phase.RUNNING or self._last_accepted is None:
            return []
        quiet = now - self._last_accepted
        if quiet > self.config.feedback_timeout:
            return self._stop(
                f'feedback lost: no accepted joint state for {quiet:.3f} s '
                f'(feedback_timeout {self.config.feedback_timeout:g} s)',
                now,
            )
        return []

    def _process(self, now: float) -> List[Output]:
        sample = self._pending
        if sample is None or self.phase == Phase.INACTIVE or self.holding(now):
            return []
        if self.phase in (Phase.WAITING, Phase.STOPPED):
            if now - sample.received > self.config.feedback_timeout:
                self._pending = None  # too old to start from
                return []
            try:
                self._start(sample)
            except Exception as error:  # noqa: BLE001 - a law that cannot start: stop
                self._pending = None
                self.phase = Phase.RUNNING
                return self._stop(f'law failed to start: {type(error).__name__}: {error}', now)
        self._pending = None
        self._due = False
        self._commanded_stamp = sample.stamp
        monitor = self._effort_monitor
        if monitor is not None and sample.effort is not None:
            fault = monitor.check(sample.effort, now)
            if fault is not None:
                if self._unconfirmed_bound is not None:
                    # nothing of this start reached the arm: a DDS writer can match a
                    # restarted reader and never deliver to it, where a new writer delivers
                    # (README, Safety); at the 1st, 4th, 16th, ... such start in a row
                    self._unapplied_starts += 1
                    if _is_power_of_four(self._unapplied_starts):
                        self._renew_command_writer = True
                return self._stop(fault, now)
            if self._unconfirmed_bound is not None and monitor.confirms(sample.effort):
                self._unconfirmed_bound = None
                self._unapplied_starts = 0
        elif sample.effort is None:
            self._unconfirmed_bound = None  # an arm that reports no effort: nothing to see
        try:
            output = self._command(sample, now)
        except Exception as error:  # noqa: BLE001 - any error of the law stops it safely
            return self._stop(f'law error: {type(error).__name__}: {error}', now)
        if output is None:
            return self._stop('torque not finite', now)
        return [output]

    def _start(self, sample: _Accepted) -> None:
        """Start (or resume) the law at an accepted sample, from its measured pose."""
        t = sample.stamp
        resuming = self._anchor is not None
        if self._anchor is None:
            self._anchor = t
        elif self._last_stamp is not None and t <= self._last_stamp:
            self._anchor = t - self._last_tau  # the clock jumped back: continue from the stop
        tau = t - self._anchor
        if self._target is None:  # hold, or topic before any trajectory: the pose at start
            self._target = HoldReference(self.n, sample.q)
        velocity = self._start_velocity(sample)
        reference: Reference = self._target
        blend = self.supervision.start_blend_time
        if resuming and blend == 0.0:
            # the paper's unblended start is for t = 0 alone: after a stop the reference ran
            # on (up to 2 rad away on the paper's sine) and an unblended resume steps to it
            blend = self.supervision.change_blend_time
        if blend > 0.0:  # from the measured pose (and velocity, if the arm moves)
            shifted = _Shifted(self._target, tau)
            gap = np.asarray(shifted.sample(0.0)[0], dtype=float) - sample.q
            stretched = self._stretched(blend, gap, 'the blend from the measured pose')
            # the arm's own velocity fades over the configured time, not the stretched one
            blended = BlendedReference(shifted, sample.q, stretched, velocity, blend)
            reference = _Shifted(blended, -tau)
        self._reference, self._change_reference = reference, None
        law = _Law(self.config.make_controller())
        law.controller.reset(t, sample.q, velocity)  # TDE's first difference from it, not 0
        law.started = True
        self._law, self._fading = law, None
        self._last_sent = self._zero.copy()
        self._effort_monitor = monitor = self._make_effort_monitor(sample.received)
        self._unconfirmed_bound = (
            None if monitor is None else monitor.UNCONFIRMED_BOUND * monitor.tolerance
        )
        self._last_stamp = None
        self.phase = Phase.RUNNING
        what = 'resumed' if resuming else 'started'
        self.events.append(
            (
                'info',
                f'{self.config.law} {what} at t = {t:.6f} s from q = '
                f'{np.round(sample.q, 4).tolist()}',
            )
        )
        self.report_now = True

    def _stretched(self, duration: float, gap: FloatArray, what: str) -> float:
        """Return ``duration`` stretched for ``gap`` (:func:`blend_duration`), said if it is."""
        speed = self.supervision.max_joint_speed
        stretched = blend_duration(duration, gap, speed)
        if stretched > duration:
            self.events.append(
                (
                    'info',
                    f'{what} takes {stretched:.3g} s, not {duration:g}: the reference is '
                    f'{float(np.max(np.abs(gap))):.4g} rad away, and a blend moves at no more '
                    f'than half of max_joint_speed ({speed:g} rad/s)',
                )
            )
        return stretched

    def _make_effort_monitor(self, now: float) -> Optional[AppliedEffortMonitor]:
        """Return the check that the arm applies the commands (or ``None``: not checked)."""
        limits = effort_limits_of(self.config)
        timeout = self.supervision.effort_mismatch_timeout
        if not self.config.use_measured_effort or limits is None or timeout <= 0.0:
            return None
        monitor = AppliedEffortMonitor(
            self.supervision.effort_mismatch_tolerance * limits,
            timeout,
            joint_names=self.config.joints,
        )
        monitor.reset(self._zero, now)  # a stopped or new arm: zero (or nothing) in force
        return monitor

    def _start_velocity(self, sample: _Accepted) -> Optional[FloatArray]:
        """Return the velocity at a start: measured, or fitted to the last samples (or none).

        Without a measured velocity (ft_tde_ob), a straight line is fitted to the last
        :data:`START_VELOCITY_SAMPLES` accepted samples (at least 3, the start sample the
        newest). If they do not lie on it within ``START_VELOCITY_RESIDUAL`` rad, one of
        them is not the arm's (a stray sample from another publisher, a glitch within the
        speed bound): two samples alone gave such a stray's 56 rad/s as the start velocity,
        and a torque step to the limits. Then, as with too few samples, the arm is taken to
        be at rest.
        """
        if sample.dq is not None:
            return sample.dq
        history = list(self._history)
        if len(history) < 3 or history[-1] is not sample:
            return None
        t = np.array([h.stamp for h in history]) - sample.stamp
        if not np.all(np.diff(t) > 0.0):
            return None
        q = np.array([h.q for h in history])  # (k, n)
        design = np.column_stack([np.ones_like(t), t])
        coefficients, *_ = np.linalg.lstsq(design, q, rcond=None)
        residual = np.abs(design @ coefficients - q).max()
        velocity = coefficients[1]
        if not (residual <= START_VELOCITY_RESIDUAL and np.all(np.isfinite(velocity))):
            return None
        return np.asarray(velocity, dtype=float)

    def _step_law(
        self,
        law: _Law,
        sample: _Accepted,
        references: Sample,
        applied: Optional[FloatArray],
    ) -> FloatArray:
        controller = law.controller
        if not law.started:  # a law changed at runtime starts here, from the old one's state
            controller.reset(sample.stamp, sample.q, law.initial_velocity)
            law.started = True
            applied = None
        elif (
            applied is None
            and self.config.command_delay is None
            and (law.last_output is None or not np.array_equal(law.last_output, self._last_sent))
        ):
            # what acted is not what this law returned (with a command_delay, the law was told
            # what was sent, and when it acts: set_command_delay in _command)
            applied = self._last_sent
        q_ref, dq_ref, ddq_ref = references
        torque = controller.step(
            sample.stamp,
            sample.q,
            q_ref=q_ref,
            dq_ref=dq_ref,
            ddq_ref=ddq_ref,
            dq=sample.dq,
            applied_torque=applied,
        )
        law.last_output = torque
        return torque

    def _command(self, sample: _Accepted, now: float) -> Optional[Output]:
        assert self._law is not None and self._reference is not None and self._anchor is not None
        t = sample.stamp
        tau = t - self._anchor
        if self._change_reference is not None:
            gap = np.asarray(self._change_reference.sample(tau)[0], dtype=float) - np.asarray(
                self._reference.sample(tau)[0], dtype=float
            )
            fade = self._stretched(self.supervision.change_blend_time, gap, 'the cross-fade')
            self._reference = _CrossFade(self._reference, self._change_reference, tau, fade)
            self._target, self._change_reference = self._change_reference, None
        if isinstance(self._reference, _CrossFade) and self._reference.done(tau):
            self._reference = self._reference.new
        q_ref, dq_ref, ddq_ref = (np.asarray(v, dtype=float) for v in self._reference.sample(tau))
        applied = sample.effort  # measured (use_measured_effort), else None
        torque = self._step_law(self._law, sample, (q_ref, dq_ref, ddq_ref), applied)
        if self._fading is not None:
            old, start = self._fading
            if start is None:
                start = tau
                self._fading = (old, start)
            weight = quintic(tau - start, self.supervision.change_blend_time)[0]
            old_torque = self._step_law(old, sample, (q_ref, dq_ref, ddq_ref), applied)
            torque = (1.0 - weight) * old_torque + weight * torque
            if weight >= 1.0:
                self._fading = None
        torque = self._limit(torque, t)
        if not np.isfinite(torque).all():
            return None
        self._last_sent = torque
        delay = self.config.command_delay
        if delay is not None:  # TDE's torque that acted: this one, from stamp + delay on
            self._law.controller.set_command_delay(delay, sent_torque=torque)
            if self._fading is not None:
                self._fading[0].controller.set_command_delay(delay, sent_torque=torque)
        if self._effort_monitor is not None:
            self._effort_monitor.sent(torque, now)
        self._last_stamp, self._last_tau = t, tau
        self._last_command = (q_ref, sample.q)
        self.counts.commands_sent += 1
        controller = self._law.controller
        return Output(
            torque,
            stamp=t,
            state={
                'q_ref': q_ref,
                'dq_ref': dq_ref,
                'ddq_ref': ddq_ref,
                'error': sample.q - q_ref,
                'velocity_estimate': controller.velocity_estimate,
                'uncertainty_estimate': controller.uncertainty_estimate,
                'torque': torque,
            },
        )

    def _limit(self, torque: FloatArray, t: float) -> FloatArray:
        rate = self.supervision.max_torque_rate
        if rate is not None:
            dt = (
                t - self._last_stamp
                if self._last_stamp is not None and t > self._last_stamp
                else 1.0 / self.config.rate_hz
            )
            step = rate * dt
            torque = self._last_sent + np.clip(torque - self._last_sent, -step, step)
        bound = self._unconfirmed_bound
        if bound is not None:  # the arm is not yet seen to apply a command (AppliedEffortMonitor)
            torque = np.minimum(np.maximum(torque, -bound), bound)
        limits = self._effort_limits
        if limits is not None:
            torque = np.minimum(np.maximum(torque, -limits), limits)  # np.clip, at a third
        return np.asarray(torque, dtype=float)

    # -- stops ---------------------------------------------------------------------------------
    def _stop(self, reason: str, now: float) -> List[Output]:
        """Stop safely after a fault: zero torque, ERROR once, resume after the hold."""
        if self.phase != Phase.RUNNING:
            return []
        self.phase = Phase.STOPPED
        self.stop_reason = reason
        self.events.append(('error', f'safe stop: {reason}; zero torque sent, not commanding'))
        return self._zero_stop(now)

    def _zero_stop(self, now: float) -> List[Output]:
        self.counts.stops += 1
        self._hold_until = now + self.supervision.stop_hold_time
        self._last_zero = now
        self._gate.reset()
        self._pending, self._law, self._fading = None, None, None
        self._newest = None
        self._history.clear()
        self._last_sent = self._zero.copy()
        self.report_now = True
        return [Output(self._zero.copy(), stop=True)]

    def _repeat_zero(self, now: float, interval: float) -> List[Output]:
        if now - self._last_zero < 0.5 * interval:  # the control timer sent one just now
            return []
        self._last_zero = now
        return [Output(self._zero.copy(), stop=True)]

    # -- reporting -----------------------------------------------------------------------------
    def take_events(self) -> List[Tuple[str, str]]:
        """Return and forget the log lines (level, text) since the last call."""
        events, self.events = self.events, []
        return events

    def status(self) -> Tuple[int, str, List[Tuple[str, str]]]:
        """Return (level, message, key/values) for /diagnostics; clears ``report_now``."""
        self.report_now = False
        phase = self.phase
        if phase == Phase.RUNNING:
            level, message = OK, 'tracking'
            if self._fading is not None or isinstance(self._reference, _CrossFade):
                message = 'tracking; blending in changed parameters'
        elif phase == Phase.STOPPED:
            level, message = ERROR, f'safe stop: {self.stop_reason}; not commanding'
        elif phase == Phase.WAITING:
            level, message = WARN, 'waiting for joint states'
            if self._last_refusal:
                message = f'waiting for a valid joint state (last refused: {self._last_refusal})'
        else:
            level, message = OK, 'inactive: not commanding'
            if self.stop_reason:
                message += f' ({self.stop_reason}; zero torque sent)'
        values = [
            ('state', phase.value),
            ('commands_sent', str(self.counts.commands_sent)),
            ('samples_accepted', str(self.counts.accepted)),
            ('safe_stops', str(self.counts.stops)),
            ('last_stop', self.stop_reason),
        ]
        values += [
            (f'rejected: {reason}', str(count)) for reason, count in self.counts.rejected.items()
        ]
        return level, message, values


__all__ = [
    'ControllerRuntime',
    'Output',
    'Phase',
    'REJECT_REASONS',
    'Supervision',
    'effort_limits_of',
    'paper_arm_contraction',
    'start_checks',
    'supervision_from',
]
