# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde tune-mbar`` on a live arm: the real controller, in this process, tuned step by step.

The tuner *is* the controller: it builds :class:`~ftde_control.nodes.controller.ControllerNode`
(the class the ``controller`` executable runs) from the parameter file, as ``--params-file``
gives it, with these overrides only: ``autostart: false``, ``state_decimation: 1`` (every
command's state is recorded in the process; ``~/state`` is still published at the file's
decimation), ``reference.type: hold`` and ``inertia_bar`` = the search's first, conservative
M̄. Then, over the node's own lifecycle and parameter paths:

1. wait for a joint state of the arm (on the usual topics, remapped by ``--ros-args``), refuse
   to go on if another node publishes commands, set ``position_limits`` to the envelope
   (``--envelope`` about that pose, within the file's limits), ``configure`` and
   ``activate``: the controller holds the measured pose, blended in over
   ``start_blend_time``;
2. change ``reference.*`` to a small sine about the hold pose (``--amplitude``,
   ``--frequency``), which the controller cross-fades in;
3. each step sets ``inertia_bar`` (the mixer cross-fades the law over ``change_blend_time``),
   waits ``--settle``, records one window of the excitation's period, and hands its
   measurement to :class:`~.search.MbarSearch`, which says the next M̄ or stops;
4. runs the result (the margin times where each joint stopped) for one more window, which must
   not chatter; deactivates (zero torque, held for ``stop_hold_time``) and writes the file.

Any safe stop of the controller (the envelope's position limits, feedback loss, a refused
sample, an error of the law), a signal, or no progress ends the tuning at once: the
controller has sent its zero torque, it is deactivated, and the file is left as it was
(exit 1). Every torque goes through the controller's own limiter: effort limits, rate limit,
never a non-finite value.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import ConversionError, JointStateReader
from ftde_msgs_py.qos import FEEDBACK_QOS

from ..config import build_config, controller_parameters
from ..config.supervision import effort_limits_of, supervision_from
from ..core.errors import FtdeError, ParameterError
from ..core.linalg import FloatArray
from ..nodes import apply_thread_priority, init_with_stop_signals
from ..nodes.controller import ControllerNode
from ..runtime.safe_stop import Phase
from .param_file import updated_text, write_inertia_bar
from .search import MbarSearch, SearchSettings, StepMeasurement, measure_window, scaled_inertia

#: exit codes
DONE, ABORTED, BAD_INPUT = 0, 1, 2
#: a window ends early when more than this share of its ticks so far are at an effort limit
#: (over at least EARLY_MIN_S of it): chatter is plain, and the arm should not take more of it
EARLY_LIMIT_SHARE = 0.05
EARLY_MIN_S = 0.2
#: s the result's confirmation waits after its cross-fade (at least --settle)
CONFIRM_SETTLE_S = 1.0
#: s of wall time beyond the planned arm time after which the tuning gives up (no progress)
SLACK_S = 30.0


class TuningAborted(FtdeError):
    """The tuning stopped before a result: a safe stop, a signal, no progress, chatter."""


@dataclass(frozen=True)
class TuneOptions:
    """What ``ftde tune-mbar`` was asked to do (validated in :meth:`__post_init__`).

    Attributes:
        params: the controller's parameter file (``controller: ros__parameters:``).
        envelope: rad, the half-width of the position envelope about the start pose.
        amplitude: rad, the excitation's sine amplitude (every joint), < envelope / 2.
        frequency_hz: Hz, the excitation's frequency; a window is one period.
        settle: s after each change's cross-fade before its window.
        max_time: s of arm time at most (from activation to the result's window's end).
        wait_arm: s to wait for the arm's first joint state.
        dry_run: print the result, do not write the file.
        settings: the search's.
        ros_args: the arguments after ``--ros-args`` (remaps, QoS overrides), for the node.
    """

    params: Path
    envelope: float = 0.2
    amplitude: float = 0.05
    frequency_hz: float = 0.5
    settle: float = 0.1
    max_time: float = 60.0
    wait_arm: float = 30.0
    dry_run: bool = False
    settings: SearchSettings = field(default_factory=SearchSettings)
    ros_args: Tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ('envelope', 'amplitude', 'frequency_hz', 'max_time', 'wait_arm'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ParameterError(f'--{name}: must be a finite number > 0, got {value!r}')
        if not (math.isfinite(self.settle) and self.settle >= 0.0):
            raise ParameterError(f'--settle: must be a finite number >= 0, got {self.settle!r}')
        if self.amplitude * 2.0 > self.envelope:
            raise ParameterError(
                f'--amplitude {self.amplitude:g} rad needs an --envelope of at least twice it '
                f'(got {self.envelope:g} rad): the excitation and its errors must fit in it'
            )

    @property
    def window(self) -> float:
        """Return the window's length, s: one period of the excitation."""
        return 1.0 / self.frequency_hz


@dataclass
class Plan:
    """The file's controller, what it tunes, and the timing (all validated before ROS starts).

    Attributes:
        joints: the controller's joints.
        rate_hz: its rate.
        inertia_bar: (n, n) the file's M̄ (or the paper arm's default), kg·m².
        as_diagonal: the file gave M̄ as n values (and so does the result).
        effort_limits: (n,) N·m.
        lower, upper: (n,) rad, the file's position limits (±inf where none).
        start_blend: s, change_blend: s (the file's).
        step_time: s of one step (cross-fade, settle, window).
        settings: the search's, with ``max_steps`` cut to the time budget.
        values: the file's parameter values.
    """

    joints: Tuple[str, ...]
    rate_hz: float
    inertia_bar: FloatArray
    as_diagonal: bool
    effort_limits: FloatArray
    lower: FloatArray
    upper: FloatArray
    start_blend: float
    change_blend: float
    step_time: float
    settings: SearchSettings
    values: Dict[str, object]

    def mbar(self, scales: FloatArray) -> List[float]:
        """Return the ``inertia_bar`` parameter value of ``scales``: n or n·n values."""
        m = scaled_inertia(self.inertia_bar, scales)
        return [float(v) for v in (np.diag(m) if self.as_diagonal else m.ravel())]

    def arm_time(self, steps: int) -> float:
        """Return the most arm time (s) of ``steps`` steps, a repeated first one and the check."""
        return self.start_blend + (steps + 2) * self.step_time + CONFIRM_SETTLE_S


def make_plan(options: TuneOptions) -> Plan:
    """Read and check the parameter file; plan the steps within ``options.max_time``.

    Raises:
        ParameterError: a file the controller would refuse, a law without a constant M̄, no
            effort limits, or a time budget too short for two steps.
        OSError: the file cannot be read.
    """
    values = controller_parameters(options.params)
    config = build_config(values)
    n = len(config.joints)
    supervision = supervision_from(values, n)
    if config.tde is None:
        raise ParameterError(f'law {config.law} has no TDE, so no M-bar to tune')
    if values.get('tde.inertia', 'constant') != 'constant':
        raise ParameterError(
            'tde.inertia is model: M-bar(q) comes from the URDF model; tune-mbar tunes a '
            'constant inertia_bar'
        )
    inertia_bar = np.asarray(config.tde.inertia_bar, dtype=float)
    given = values.get('inertia_bar')
    as_diagonal = given is None or np.asarray(given).size == n
    if as_diagonal and not np.allclose(inertia_bar, np.diag(np.diag(inertia_bar))):
        as_diagonal = False
    limits = effort_limits_of(config)
    if limits is None:
        raise ParameterError(
            f'{options.params}: effort_limits must be set (finite): the tuning drives the arm '
            'to the onset of chatter and needs the limits'
        )
    lower = supervision.position_lower
    upper = supervision.position_upper
    step_time = supervision.change_blend_time + options.settle + options.window
    start_blend = max(supervision.start_blend_time, 0.5)
    steps = math.floor((options.max_time - start_blend - CONFIRM_SETTLE_S) / step_time) - 2
    if steps < 2:
        raise ParameterError(
            f'--max-time {options.max_time:g} s leaves {max(steps, 0)} steps of '
            f'{step_time:.2g} s (change_blend_time + --settle + one period of --frequency) '
            f'after the start blend of {start_blend:g} s, a repeated first step and the '
            'confirmation; at least 2 are needed'
        )
    settings = replace(options.settings, max_steps=min(options.settings.max_steps, steps))
    return Plan(
        joints=tuple(config.joints),
        rate_hz=config.rate_hz,
        inertia_bar=inertia_bar,
        as_diagonal=as_diagonal,
        effort_limits=np.broadcast_to(np.asarray(limits, dtype=float), (n,)).copy(),
        lower=np.full(n, -np.inf) if lower is None else np.asarray(lower, dtype=float),
        upper=np.full(n, np.inf) if upper is None else np.asarray(upper, dtype=float),
        start_blend=start_blend,
        change_blend=supervision.change_blend_time,
        step_time=step_time,
        settings=settings,
        values=values,
    )


class TuningControllerNode(ControllerNode):
    """The controller, recording every command's state (stamp, q, error, torque) as it goes.

    Args:
        publish_every: publish ``~/state`` for every k-th command only (the file's
            ``state_decimation``; the node itself runs at decimation 1 to record them all).
        node_options: :class:`ControllerNode`'s.
    """

    def __init__(self, publish_every: int, **node_options) -> None:
        self._publish_every = max(1, int(publish_every))
        self._count = 0
        self.stamps: List[float] = []
        self.positions: List[FloatArray] = []
        self.errors: List[FloatArray] = []
        self.torques: List[FloatArray] = []
        super().__init__(**node_options)

    def _publish_state(self, stamp: float, state: dict) -> None:
        self.stamps.append(stamp)
        self.errors.append(np.array(state['error'], dtype=float))
        self.positions.append(np.asarray(state['q_ref'], dtype=float) + self.errors[-1])
        self.torques.append(np.array(state['torque'], dtype=float))
        if self._count % self._publish_every == 0:
            super()._publish_state(stamp, state)
        self._count += 1


def _format(values: Union[Sequence[float], FloatArray], digits: int = 4) -> str:
    return '[' + ', '.join(f'{float(v):.{digits}g}' for v in values) + ']'


class Tuner:
    """One tuning run on a live arm (see the module docstring).

    Args:
        options: what was asked.
        plan: :func:`make_plan`'s.
        out: where the report goes (``print``).
    """

    def __init__(
        self, options: TuneOptions, plan: Plan, out: Callable[[str], None] = print
    ) -> None:
        self.options, self.plan, self.out = options, plan, out
        self.search = MbarSearch(len(plan.joints), plan.settings)
        self.node: Optional[TuningControllerNode] = None
        self.executor: Optional[Any] = None  # an EventsExecutor
        self.activated_at: Optional[float] = None
        self.arm_time = 0.0
        self.confirmation: Optional[StepMeasurement] = None

    # -- the ROS side ------------------------------------------------------------------------
    def build(self) -> TuningControllerNode:
        """Create the controller node from the file, with the tuner's overrides."""
        plan = self.plan
        start = plan.mbar(self.search.scales)
        overrides = [
            'autostart:=false',
            'state_decimation:=1',
            'reference.type:=hold',
            f'inertia_bar:={_yaml_list(start)}',
        ]
        # the file, then the user's remaps (and QoS overrides), then the tuner's values
        cli_args = ['--ros-args', '--params-file', str(self.options.params)]
        cli_args += [a for a in self.options.ros_args if a != '--ros-args']
        for override in overrides:
            cli_args += ['-p', override]
        node = TuningControllerNode(
            int(plan.values.get('state_decimation', 10)),  # type: ignore[call-overload]
            cli_args=cli_args,
        )
        self.node = node
        apply_thread_priority(node)
        self.executor = EventsExecutor()
        self.executor.add_node(node)
        return node

    def spin(self, seconds: float, stopped: Callable[[], bool]) -> None:
        """Serve the node for ``seconds``; raises :class:`TuningAborted` on a signal or a stop."""
        assert self.executor is not None
        deadline = time.monotonic() + seconds
        while True:
            self.executor.spin_once(timeout_sec=min(0.01, max(0.0, deadline - time.monotonic())))
            self._check(stopped)
            if time.monotonic() >= deadline:
                return

    def _check(self, stopped: Callable[[], bool]) -> None:
        node = self.node
        assert node is not None
        if stopped():
            raise TuningAborted('interrupted by a signal')
        runtime = node.runtime
        if runtime is not None and runtime.phase == Phase.STOPPED:
            raise TuningAborted(f'the controller stopped safely: {runtime.stop_reason}')
        if self.activated_at is not None:
            elapsed = time.monotonic() - self.activated_at
            limit = self.plan.arm_time(self.plan.settings.max_steps) + SLACK_S
            if elapsed > limit:
                raise TuningAborted(
                    f'no progress: {elapsed:.0f} s since activation (planned '
                    f'{self.plan.arm_time(self.plan.settings.max_steps):.0f} s)'
                )

    def wait_for_arm(self, stopped: Callable[[], bool]) -> FloatArray:
        """Wait for a joint state with every joint; return its positions (n,) rad."""
        node = self.node
        assert node is not None
        reader = JointStateReader(list(self.plan.joints))
        seen: List[FloatArray] = []
        refusals: List[str] = []

        def on_state(msg: JointState) -> None:
            try:
                seen.append(np.asarray(reader.positions(msg), dtype=float))
            except ConversionError as error:
                refusals[:] = [str(error)]

        subscription = node.create_subscription(
            JointState, topics.JOINT_STATES, on_state, FEEDBACK_QOS
        )
        deadline = time.monotonic() + self.options.wait_arm
        try:
            while not seen:
                if time.monotonic() > deadline:
                    why = f' (the last one: {refusals[-1]})' if refusals else ''
                    raise TuningAborted(
                        f'no joint state with joints {list(self.plan.joints)} on '
                        f'{node.resolve_topic_name(topics.JOINT_STATES)} within '
                        f'{self.options.wait_arm:g} s{why}'
                    )
                self.spin(0.05, stopped)
            self.spin(0.5, stopped)  # discovery of the other writers on the command topic
        finally:
            node.destroy_subscription(subscription)
        return seen[-1]

    def other_commanders(self) -> List[str]:
        """Return the other nodes that publish on the command topic."""
        node = self.node
        assert node is not None
        topic = node.resolve_topic_name(topics.EFFORT_COMMANDS)
        own = (node.get_name(), node.get_namespace())
        return [
            f'{info.node_namespace.rstrip("/")}/{info.node_name}'
            for info in node.get_publishers_info_by_topic(topic)
            if (info.node_name, info.node_namespace) != own
        ]

    def set(self, **values: object) -> None:
        """Set the controller's parameters at once (the node's runtime path: cross-faded)."""
        node = self.node
        assert node is not None
        parameters = [Parameter(name.replace('__', '.'), value=v) for name, v in values.items()]
        result = node.set_parameters_atomically(parameters)
        if not result.successful:
            raise TuningAborted(f'the controller refused {sorted(values)}: {result.reason}')

    # -- the run -----------------------------------------------------------------------------
    def run(self, stopped: Callable[[], bool]) -> FloatArray:
        """Tune; return the result's scales (n,). Raises :class:`TuningAborted`."""
        node = self.node
        assert node is not None
        plan, options = self.plan, self.options
        pose = self.wait_for_arm(stopped)
        others = self.other_commanders()
        if others:
            raise TuningAborted(
                f'{", ".join(others)} also publish(es) on '
                f'{node.resolve_topic_name(topics.EFFORT_COMMANDS)}: stop that controller '
                'first (two would command the arm)'
            )
        lower = np.maximum(plan.lower, pose - options.envelope)
        upper = np.minimum(plan.upper, pose + options.envelope)
        if np.any(pose <= plan.lower) or np.any(pose >= plan.upper):
            raise TuningAborted(
                f"the arm is at {_format(pose)} rad, outside the file's position limits"
            )
        self.set(
            position_limits__lower=[float(v) for v in lower],
            position_limits__upper=[float(v) for v in upper],
        )
        self.out(
            f'arm at {_format(pose)} rad; envelope ±{options.envelope:g} rad (position limits '
            f'{_format(lower)} .. {_format(upper)})'
        )
        if node.trigger_configure() != TransitionCallbackReturn.SUCCESS:
            raise TuningAborted(f'configure failed: {node._configure_error}')
        if node.trigger_activate() != TransitionCallbackReturn.SUCCESS:
            raise TuningAborted('activate failed')
        self.activated_at = time.monotonic()
        # the hold, blended in from the measured pose
        self._wait_stamps(lambda first, last: last - first >= plan.start_blend, stopped)
        hold = self._hold_pose()
        tau = node.stamps[-1] - node.stamps[0]
        f = options.frequency_hz
        phase = (-2.0 * math.pi * f * (tau + plan.change_blend)) % (2.0 * math.pi)
        self.set(
            reference__type='sine',
            reference__amplitude=[options.amplitude],
            reference__frequency_hz=[f],
            reference__offset=[float(v) for v in hold],
            reference__phase=[phase],
        )
        self.out(
            f'holding {_format(hold)} rad; excitation {options.amplitude:g} rad at {f:g} Hz on '
            f'every joint; each step {plan.step_time:.2g} s (cross-fade '
            f'{plan.change_blend:g} s, settle {options.settle:g} s, window {options.window:g} s)'
        )
        self._header()
        step = 0
        retried = False
        while True:
            search = self.search
            measurement, early = self._window(stopped)
            step += 1
            record = search.record(measurement)
            self._row(str(step), record.scales, measurement, record.verdicts, early)
            if search.aborted and not retried and len(search.history) == 1:
                # the first window may still hold the start's transient (an arm that moved
                # when it was activated): the start M-bar gets one more window
                retried = True
                self.search = MbarSearch(len(plan.joints), plan.settings)
                self.out('        the first window chattered: once more at the start M-bar')
                step -= 1
                continue
            if search.aborted:
                raise TuningAborted(search.aborted)
            if search.done:
                break
            self.set(inertia_bar=plan.mbar(search.scales))
        search = self.search
        result = search.result
        assert result is not None
        self.set(inertia_bar=plan.mbar(result))
        # after a step that chattered the arm needs a moment to settle
        measurement, early = self._window(stopped, max(options.settle, CONFIRM_SETTLE_S))
        self.confirmation = measurement
        ok, chatter = search.confirms(measurement)
        verdicts = ['CHATTER' if c else 'ok' for c in chatter]
        self._row('result', result, measurement, verdicts, early)
        if not ok:
            raise TuningAborted(
                'the result chatters in its confirmation window: tune again with a smaller --margin'
            )
        return result

    def _hold_pose(self) -> FloatArray:
        node = self.node
        assert node is not None
        return np.asarray(node.positions[0], dtype=float)

    def _wait_stamps(
        self, condition: Callable[[float, float], bool], stopped: Callable[[], bool]
    ) -> None:
        node = self.node
        assert node is not None
        while not (node.stamps and condition(node.stamps[0], node.stamps[-1])):
            self.spin(0.01, stopped)

    def _window(
        self, stopped: Callable[[], bool], settle: Optional[float] = None
    ) -> Tuple[StepMeasurement, bool]:
        """Wait out a change's cross-fade and settling, record a window; return it and early."""
        node = self.node
        assert node is not None
        plan, options = self.plan, self.options
        self._wait_stamps(lambda first, last: True, stopped)
        changed = len(node.stamps)
        settle = options.settle if settle is None else settle
        begin = node.stamps[-1] + plan.change_blend + settle
        end = begin + options.window
        early = False
        start_index: Optional[int] = None
        seen = changed  # the states looked at so far
        at_limit = np.zeros(len(plan.joints))  # ticks at a limit in the window so far
        bound = plan.effort_limits * (1 - 1e-6)
        while True:
            self.spin(0.02, stopped)
            stamps, torques = node.stamps, node.torques
            for i in range(seen, len(stamps)):
                if start_index is None and stamps[i] >= begin:
                    start_index = i
                if start_index is not None:
                    at_limit += np.abs(torques[i]) >= bound
            seen = len(stamps)
            if start_index is None:
                continue
            if stamps[-1] >= end:
                break
            if stamps[-1] - stamps[start_index] >= EARLY_MIN_S:
                if np.any(at_limit > EARLY_LIMIT_SHARE * (seen - start_index)):
                    early = True
                    break
        stop_index = len(node.stamps)
        torque = np.asarray(node.torques[start_index:stop_index])
        error = np.asarray(node.errors[start_index:stop_index])
        self.arm_time = time.monotonic() - (self.activated_at or time.monotonic())
        return measure_window(torque, error, plan.effort_limits), early

    # -- the report --------------------------------------------------------------------------
    def _header(self) -> None:
        self.out(
            'step    scale of M-bar (per joint)   max |e| (mrad)        RMS e (mrad)          '
            'RMS dtau/range        at limit (%)    verdict'
        )

    def _row(
        self,
        step: str,
        scales: FloatArray,
        m: StepMeasurement,
        verdicts: Sequence[str],
        early: bool,
    ) -> None:
        verdict = (
            ', '.join(f'{self.plan.joints[i]}: {v}' for i, v in enumerate(verdicts) if v)
            or 'rising'
        )
        if early:
            verdict += ' (window cut short: at the limits)'
        self.out(
            f'{step:<7} {_format(scales, 3):<28} {_format(1e3 * m.max_abs_error, 3):<21} '
            f'{_format(1e3 * m.rms_error, 3):<21} {_format(m.step_ratio, 2):<21} '
            f'{_format(100 * m.limit_share, 2):<15} {verdict}'
        )

    def finish(self, reason: str) -> None:
        """Deactivate (zero torque, held, acknowledged), whatever state the controller is in."""
        node, executor = self.node, self.executor
        if node is None or executor is None:
            return
        if node.lifecycle_state == 'active':
            node.trigger_deactivate()
        node.finish(executor, reason)


def _yaml_list(values: Sequence[float]) -> str:
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'


def run(options: TuneOptions, out: Callable[[str], None] = print) -> int:
    """Run ``ftde tune-mbar``; returns the exit code (0 done, 1 aborted, 2 bad input)."""
    try:
        plan = make_plan(options)
    except (FtdeError, ValueError, OSError) as error:
        print(f'ftde tune-mbar: {error}', file=sys.stderr)
        return BAD_INPUT
    settings = plan.settings
    out(
        f'ftde tune-mbar: {options.params}: {settings.ratio:g}x per step from '
        f"{settings.start:g} up to {settings.max_scale:g} x the file's M-bar "
        f'{_format(plan.mbar(np.ones(len(plan.joints))))} on joints {list(plan.joints)}, at '
        f'{plan.rate_hz:g} Hz, {"one common scale" if settings.common_scale else "per joint"}; '
        f'result: {settings.margin:g} x where each stopped; at most {settings.max_steps} steps, '
        f'{plan.arm_time(settings.max_steps):.0f} s of arm time'
    )
    stopped = init_with_stop_signals(['ftde'])
    tuner = Tuner(options, plan, out)
    code = DONE
    result: Optional[FloatArray] = None
    try:
        tuner.build()
        try:
            result = tuner.run(stopped)
        finally:
            tuner.finish('tuning over')
    except TuningAborted as error:
        what = 'nothing was commanded' if tuner.activated_at is None else 'zero torque sent'
        print(f'ftde tune-mbar: aborted: {error}; {what}, the file is untouched', file=sys.stderr)
        code = ABORTED
    except ExternalShutdownException:
        print('ftde tune-mbar: aborted: ROS shut down; the file is untouched', file=sys.stderr)
        code = ABORTED
    except (FtdeError, ValueError) as error:  # the file's values, refused by the node
        print(f'ftde tune-mbar: {error}', file=sys.stderr)
        code = BAD_INPUT
    finally:
        if tuner.node is not None:
            tuner.node.destroy_node()
        rclpy.try_shutdown()
    if code != DONE or result is None:
        return code
    mbar = plan.mbar(result)
    out(
        f"result: inertia_bar {_format(mbar, 6)} (scales {_format(result, 3)} of the file's; "
        f'{", ".join(f"{j}: {r}" for j, r in zip(plan.joints, tuner.search.reasons))}); '
        f'{tuner.arm_time:.1f} s of arm time'
    )
    if options.dry_run:
        updated_text(options.params.read_text(), mbar)  # would it write? (raises if not)
        out(f'--dry-run: {options.params} not written')
        return DONE
    try:
        backup = write_inertia_bar(options.params, mbar)
    except (FtdeError, OSError) as error:
        print(f'ftde tune-mbar: the file was not written: {error}', file=sys.stderr)
        return ABORTED
    out(f'wrote inertia_bar to {options.params} (the old file: {backup})')
    return DONE


__all__ = ['TuneOptions', 'Tuner', 'TuningAborted', 'TuningControllerNode', 'make_plan', 'run']
