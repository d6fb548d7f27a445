# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``controller``: FT-TDE(-OB), FIDC or TDC at a fixed rate, from ROS topics; a lifecycle node.

Thin glue over :class:`ftde_control.runtime.ControllerRuntime`, which holds the whole message
path (checks, safe stops, blends, limits) without ROS. Parameters: see docs/parameters.md (the
schema, declared by :mod:`.parameters`, gives their types and validation; ``joints``,
``rate_hz`` and ``autostart`` are read-only).

Lifecycle (``rclpy.lifecycle``, as ros2_control's controllers): ``configure`` validates the
parameters and the law's stability conditions and builds the law; it fails without
``effort_limits`` unless ``allow_unlimited_effort`` (then it warns), and warns when
``nominal_model: paper_two_link`` says M-bar violates (A5). ``activate`` commands from the
first accepted joint state, the reference blended from the measured pose over
``start_blend_time``. ``deactivate`` publishes zero torque (as JointGroupEffortController does
when deactivated), then stops commanding. ``cleanup`` forgets the law; ``shutdown`` sends zero
torque if it was commanding. ``autostart`` (default true) configures and activates at start,
so that ``ros2 run ftde_control controller`` drives a simulator at once; a real arm's file
(config/controller_real_arm.yaml) starts inactive: ``ftde lifecycle controller configure``,
then ``activate`` (or ``ros2 lifecycle set``).

Sampling: a JointState sampled (by its stamp) at least 0.9 periods of ``rate_hz`` after the
one before it and after the last one used is answered when it arrives; for an arm faster than
that, a timer tick at ``rate_hz`` (ROS clock) marks a sample as due, taken with the newest
accepted JointState, at the tick or when one arrives after it. So a lockstep simulation (which
waits for each command) gets one command per step. The law's time is the JointState's stamp.
While the arm paces the loop (each command answers a state on arrival), the tick timer sleeps
(cancelled: it would only mark as due what is answered anyway); a state that must wait for a
tick wakes it, its first tick a period later (ControllerRuntime.ticks_needed).
A steady-clock watchdog (every 10 ms) detects feedback loss also when a simulation's /clock
stops (use_sim_time).

Safe stop (feedback loss, a refused sample while commanding, position limits, an error of the
law): zero torque on the (reliable) command topic at once and at every tick for
``stop_hold_time``, ERROR once in the log and on /diagnostics (with the reason; the key/values
count the refused samples per reason), and a resume from a fresh sample with a new law and a
blended reference. When the effort check (``use_measured_effort``) stops a start of which the
arm applied no command, the commands go on a new DDS writer from then on (the runtime says
when: :meth:`ControllerRuntime.take_command_writer_renewal`; the stop's zeros go out on both,
README "Safety"). SIGINT/SIGTERM: the node sends its zero torque (held for
``stop_hold_time`` and acknowledged by the subscribers, at most 3.5 s) before it exits 0.

Executor: ``EventsExecutor`` driven by ``spin_once``. Against rclpy's default executor it
raised the share of 1 kHz realtime steps answered from 74 % to 93 % on 2 cores
(benchmarks/bench_realtime.py).
"""

from __future__ import annotations

import copy
import math
import sys
import time
from typing import Any, List, Optional, Sequence, Tuple

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType, JumpThreshold, TimeJump
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.publisher import Publisher
from rclpy.qos import HistoryPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.subscription import Subscription
from rclpy.timer import Timer
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import (
    ConversionError,
    header_stamp_of_serialized,
    trajectory_arrays,
)
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.polled import PolledSubscription
from ftde_msgs_py.qos import (
    CONTROLLER_STATE_QOS,
    DIAGNOSTICS_QOS,
    FEEDBACK_QOS,
    REFERENCE_QOS,
)
from ftde_msgs_py.serialized import Float64ArraySerializer, read_joint_state

from ..config import ControllerConfig, build_config, controller_schema
from ..config.checks import start_checks
from ..config.supervision import Supervision, supervision_from
from ..core.errors import FtdeError
from ..runtime import ControllerRuntime, Output
from . import (
    apply_thread_priority,
    init_with_stop_signals,
    node_usage,
    trajectory_action,
    wants_help,
)
from .command_writer import ACK_TIMEOUT, CommandWriter
from .parameters import DeclaredParameters

#: s between the steady-clock watchdog's checks (feedback loss, a stop's repeated zeros); while
#: commanding, it checks at the feedback timeout's deadline instead (ControllerNode._on_watchdog)
WATCHDOG_PERIOD = 0.01
#: s over which the node judges whether the arm floods it (see ControllerNode._poll_or_not)
FLOOD_WINDOW = 0.1
#: superseded states per period over FLOOD_WINDOW from which the states are read at the tick
FLOOD_SUPERSEDED_PER_TICK = 2.0
#: share of the ticks in FLOOD_WINDOW that may find no new state before the callbacks return
FLOOD_EMPTY_TICK_SHARE = 0.2

USAGE = f"""\
usage: ros2 run ftde_control controller [--ros-args -p NAME:=VALUE | --params-file FILE ...]

The ftde torque controller, a ROS 2 lifecycle node: FT-TDE-OB, FT-TDE, FIDC or TDC on
{topics.JOINT_STATES}, publishing {topics.EFFORT_COMMANDS} (std_msgs/Float64MultiArray, N m).
Its parameters are listed below (also in docs/parameters.md); commented files:
config/controller.yaml (the paper's arm, simulated), config/controller_pybullet.yaml,
config/controller_real_arm.yaml (a real arm's template: starts inactive).

With autostart (the default) it configures and activates at once; else drive it with
  ftde lifecycle controller configure|activate|deactivate|cleanup|shutdown|status
(or `ros2 lifecycle set /controller activate` with a full ROS install).
Exit codes: 0 after SIGINT/SIGTERM (zero torque sent first), 2 on invalid parameters or a
failed autostart.
"""

#: command lines shown under ``examples:`` by ``--help``
EXAMPLES = (
    'ros2 run ftde_control controller --ros-args --params-file config/controller.yaml',
    "controller --ros-args -p law:=fidc -p 'effort_limits:=[300.0, 100.0]'",
    'controller --ros-args --params-file config/controller_real_arm.yaml '
    f'-r {topics.JOINT_STATES}:=/arm{topics.JOINT_STATES}',
)


def usage() -> str:
    """Return the ``--help`` text: :data:`USAGE`, the schema's parameters, :data:`EXAMPLES`."""
    return node_usage(USAGE, controller_schema(), EXAMPLES)


class ControllerNode(LifecycleNode):
    """The controller node; see the module docstring."""

    def __init__(self, **node_options) -> None:
        """Build the node; ``node_options`` go to :class:`rclpy.node.Node` (``context``, …)."""
        super().__init__('controller', **node_options)
        self._proposed: Optional[tuple] = None
        self.parameters = DeclaredParameters(
            self, controller_schema(), check=self._check_config, on_change=self._config_changed
        )
        assert self._proposed is not None  # set by the check at start-up
        self.config: ControllerConfig = self._proposed[0]
        self.supervision: Supervision = self._proposed[1]
        self.runtime: Optional[ControllerRuntime] = None
        self.autostart_error: Optional[str] = None
        self._configure_error: str = ''
        self._state_serializer: Optional[Float64ArraySerializer] = None
        # plain publishers, not lifecycle ones: the zero torque of a stop goes out in any state
        self._commands: CommandWriter = CommandWriter(self, len(self.config.joints))
        self._state_pub: Publisher = self.create_publisher(
            Float64MultiArray, topics.CONTROLLER_STATE, CONTROLLER_STATE_QOS
        )
        self._diagnostics_pub: Publisher = self.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, DIAGNOSTICS_QOS
        )
        #: the joint states, one callback each (raw: a state is deserialized only when it is
        #: judged, ControllerRuntime.defers); None while they are polled at the tick
        self._state_sub: Optional[Subscription] = self._create_state_subscription()
        #: the joint states of an arm that floods the node, read at the tick (newest only)
        self._polled: Optional[PolledSubscription] = None
        self._flood_window: _FloodWindow = _FloodWindow(self.config.rate_hz)
        #: the newest state deferred to the next tick (its bytes, steady arrival time), or None
        self._deferred: Optional[Tuple[bytes, float]] = None
        self.create_subscription(
            JointTrajectory, topics.REFERENCE, self._on_reference, REFERENCE_QOS
        )
        #: ~/follow_joint_trajectory, where control_msgs is importable
        self._trajectory_action: Optional[trajectory_action.TrajectoryAction] = (
            trajectory_action.serve(self)
        )
        # the ROS clock (sim time if set); its rcl handle, read in _ros_now
        self._clock_handle: Any = self.get_clock().handle
        # a jump back (a simulation restarted, a bag looped, sim time switched on) makes every
        # later stamp older than the last one used: the runtime starts afresh
        self._time_jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-1)),
            post_callback=self._on_time_jump,
        )
        self._tick_timer: Timer = self.create_timer(1.0 / self.config.rate_hz, self._on_tick)
        self._ticking: bool = True  # the tick timer runs (it sleeps while the arm paces the loop)
        # feedback loss and health on the steady clock, also when sim time has stopped
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._watchdog: Timer = self.create_timer(WATCHDOG_PERIOD, self._on_watchdog, clock=steady)
        self._watchdog_period: float = WATCHDOG_PERIOD
        self.create_timer(1.0, self._publish_diagnostics, clock=steady)
        if self.parameters['autostart']:
            self._autostart()

    def _create_state_subscription(self) -> Subscription:
        return self.create_subscription(
            JointState,
            topics.JOINT_STATES,
            self._on_joint_state,
            copy.copy(FEEDBACK_QOS),  # rclpy writes the qos_overrides into it
            qos_overriding_options=QoSOverridingOptions.with_default_policies(),
            raw=True,
        )

    def destroy_node(self) -> None:
        """Destroy the node, its polled reader (no executor knows it) first."""
        if self._polled is not None:
            self._retire_polled()
        if self._trajectory_action is not None:
            self._trajectory_action.destroy()
        super().destroy_node()

    # -- lifecycle -----------------------------------------------------------------------------
    def _autostart(self) -> None:
        if self.trigger_configure() != TransitionCallbackReturn.SUCCESS:
            self.autostart_error = f'configure failed: {self._configure_error}'
        elif self.trigger_activate() != TransitionCallbackReturn.SUCCESS:
            self.autostart_error = 'activate failed'

    @property
    def lifecycle_state(self) -> str:
        """The lifecycle state's label: unconfigured, inactive, active, finalized, ..."""
        label: str = self._state_machine.current_state[1]
        return label

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Validate the parameters and the stability conditions; build the law."""
        try:
            config = build_config(self.parameters.values)
            supervision = supervision_from(self.parameters.values, len(config.joints))
            for warning in start_checks(config, supervision):
                self.get_logger().warn(warning)
            self.config, self.supervision = config, supervision
            self.runtime = ControllerRuntime(config, supervision)
        except (FtdeError, ValueError) as error:
            self._configure_error = str(error)
            self.get_logger().error(f'configure failed: {error}')
            return TransitionCallbackReturn.FAILURE
        self.get_logger().info(
            f'configured: {config.law} on joints {list(config.joints)} at {config.rate_hz:g} Hz, '
            f'reference {config.reference_type}'
        )
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Command from the next accepted joint state, from the measured pose."""
        assert self.runtime is not None  # configured
        self._deferred = None  # a state from before: the start takes a fresh one
        self.runtime.activate(time.monotonic())
        self._emit([])
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Publish zero torque, then stop commanding."""
        if self.runtime is not None:
            self._emit(self.runtime.deactivate(time.monotonic()))
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Forget the law (back to unconfigured)."""
        self.runtime = None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Send zero torque if commanding; the node then does nothing more."""
        self.stop('shutdown')
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Send zero torque if commanding, then fall back to unconfigured."""
        self.stop('lifecycle error')
        self.runtime = None
        return TransitionCallbackReturn.SUCCESS

    def stop(self, reason: str) -> None:
        """Send zero torque (repeated for ``stop_hold_time``) if anything was commanded."""
        if self.runtime is not None:
            self._emit(self.runtime.shutdown(time.monotonic(), reason))

    def finish(self, executor, reason: str) -> None:
        """Stop before the process exits: zero torque, held, and acknowledged (:data:`ACK_TIMEOUT`).

        What it published last (the zero torque, ``~/state``) is acknowledged by its reliable
        subscribers (a recorder), or the wait times out, before the process goes.
        """
        self.stop(reason)
        runtime = self.runtime
        deadline = time.monotonic() + self.supervision.stop_hold_time + ACK_TIMEOUT
        while runtime is not None and runtime.holding(time.monotonic()):
            if time.monotonic() > deadline:
                break
            executor.spin_once(timeout_sec=WATCHDOG_PERIOD)
        # one deadline for both: each writer's repairs come within a heartbeat period
        acked_by = time.monotonic() + ACK_TIMEOUT
        for publisher in (self._state_pub, self._commands.publisher):
            left = max(0.0, acked_by - time.monotonic())
            if not publisher.wait_for_all_acked(Duration(seconds=left)):
                self.get_logger().warn(
                    f'a subscriber of {publisher.topic_name} did not acknowledge the last '
                    f'messages within {ACK_TIMEOUT:g} s: it died (an arm that was killed), or '
                    'it fell behind (a recorder) and misses them'
                )

    # -- configuration -------------------------------------------------------------------------
    def _check_config(self, values: dict) -> None:
        # the law is built from the values at start-up and for every change (refused if it fails)
        config = build_config(values)
        supervision = supervision_from(values, len(config.joints))
        CONTROLLER_STATE_LAYOUT.labels(config.joints)  # names ~/state can label
        if hasattr(self, '_state_machine') and self.lifecycle_state in ('inactive', 'active'):
            start_checks(config, supervision)  # no change may remove the effort limits
        self._proposed = (config, supervision)

    def _config_changed(self, _values: dict) -> None:
        assert self._proposed is not None  # set by the check of this change
        self.config, self.supervision = self._proposed
        if self.runtime is not None:
            self.runtime.reconfigure(self.config, self.supervision)
            self._emit([])

    # -- inputs --------------------------------------------------------------------------------
    def _ros_now(self) -> float:
        # the clock's handle, not Clock.now(): its Time object cost 15 µs of a 1 kHz tick
        clock = self._clock_handle
        with clock:
            nanoseconds: int = clock.get_now().nanoseconds
        return nanoseconds * 1e-9

    def _on_joint_state(self, data: bytes) -> None:
        runtime = self.runtime
        if runtime is None:
            return
        if self._polled is not None and self._flood_window.returning:
            self._retire_polled()  # the callbacks deliver again
        now = time.monotonic()
        try:
            stamp = header_stamp_of_serialized(data)
        except ConversionError:
            stamp = math.nan  # judged now, and refused as rclpy cannot read it either
        if not math.isnan(stamp) and runtime.defers(stamp):
            if self._deferred is not None:
                runtime.superseded()
            self._deferred = (data, now)
            if not self._ticking:  # it waits for a tick: wake the timer
                self._set_ticking(True)
            return
        if self._deferred is not None:  # an older state: this one supersedes it
            self._deferred = None
            runtime.superseded()
        self._judge(data, now)

    def _judge(self, data: bytes, arrived: float) -> None:
        """Hand a state (serialized) that arrived at steady time ``arrived`` to the runtime."""
        runtime = self.runtime
        assert runtime is not None
        try:
            msg = read_joint_state(data)  # a fifth of deserialize_message's cost (serialized.py)
        except ConversionError as error:
            runtime.intake.refuse('malformed', str(error))
            return
        self._emit(
            runtime.on_joint_state(
                msg.stamp,
                msg.name,
                msg.position,
                msg.velocity,
                msg.effort,
                self._ros_now(),
                arrived,
            )
        )

    def _on_tick(self) -> None:
        runtime = self.runtime
        if runtime is None:
            return
        polled = self._take_polled() if self._polled is not None else None
        deferred, self._deferred = self._deferred, None
        if polled is not None:  # newer than any state the callbacks brought
            if deferred is not None:
                runtime.superseded()
            deferred = polled
        if deferred is not None:  # the newest state since the last command: it is due now
            self._judge(*deferred)
        self._emit(runtime.on_tick(time.monotonic()))
        self._poll_or_not(polled is not None)

    # -- a flood of joint states ---------------------------------------------------------------
    def _poll_or_not(self, found_one: bool) -> None:
        """Read the states at the tick while the arm floods the node; by callback otherwise.

        A callback per state cost the executor's thread tens of µs in Python each: 17,000
        states a second cut a 1 kHz command rate to 0.7. An arm that supersedes
        ``FLOOD_SUPERSEDED_PER_TICK`` states a period (over ``FLOOD_WINDOW``) is read from a
        KEEP_LAST(1) reader that no executor serves (:class:`PolledSubscription`), the newest
        state at each tick; DDS drops the others in its own threads. Once more than
        ``FLOOD_EMPTY_TICK_SHARE`` of the ticks find no new state, the callbacks return (an
        arm no faster than the rate is answered on arrival). Each switch keeps the old reader
        until the new one delivers, so that no state is missed while DDS matches it.
        """
        runtime = self.runtime
        assert runtime is not None
        window = self._flood_window
        verdict = window.tick(runtime.intake.superseded, found_one, self._polled is not None)
        if verdict == 'poll' and self._polled is None:
            qos = copy.copy(self._state_sub.qos_profile if self._state_sub else FEEDBACK_QOS)
            qos.history, qos.depth = HistoryPolicy.KEEP_LAST, 1
            self._polled = PolledSubscription(self, JointState, topics.JOINT_STATES, qos)
            self.get_logger().info(
                f'{topics.JOINT_STATES} floods the controller (more than '
                f'{FLOOD_SUPERSEDED_PER_TICK:g} states a period): the newest is read at each '
                'tick, not each by a callback'
            )
        elif verdict == 'callbacks' and self._polled is not None and self._state_sub is None:
            self._state_sub = self._create_state_subscription()
            window.returning = True  # its first state retires the polled reader
            self.get_logger().info(
                f'{topics.JOINT_STATES} no longer floods the controller: each state is taken '
                'by a callback again'
            )

    def _take_polled(self) -> Optional[Tuple[bytes, float]]:
        """Take the newest polled state, if newer than the last one seen (bytes, arrival)."""
        assert self._polled is not None and self.runtime is not None
        polled = self._polled
        skipped_before = polled.superseded
        taken = polled.take_newest()
        if polled.superseded > skipped_before:  # DDS overwrote them: never judged
            self.runtime.superseded(polled.superseded - skipped_before)
        if taken is None:
            return None
        data, received_ns = taken
        if self._state_sub is not None and not self._flood_window.returning:
            # it delivers: the callbacks, which it replaces, go
            self.destroy_subscription(self._state_sub)
            self._state_sub = None
        try:
            stamp = header_stamp_of_serialized(data)
        except ConversionError:
            stamp = math.nan
        seen = self.runtime.intake.arrival_stamp
        if seen is not None and stamp <= seen:
            return None  # a callback brought it already (while both readers run)
        arrived = time.monotonic()
        if received_ns:
            arrived -= max(0.0, (time.time_ns() - received_ns) * 1e-9)
        return data, arrived

    def _retire_polled(self) -> None:
        assert self._polled is not None
        self._polled.destroy()
        self._polled = None
        self._flood_window.returning = False

    def _on_watchdog(self) -> None:
        now = time.monotonic()
        if self.runtime is not None:
            self._emit(self.runtime.on_watchdog(now, WATCHDOG_PERIOD))
        self._commands.release_retired(self.runtime is not None and self.runtime.holding(now))
        self._schedule_watchdog(now)

    def _schedule_watchdog(self, now: float) -> None:
        """Check next at the feedback deadline while commanding, else in ``WATCHDOG_PERIOD``.

        While commanding, an arriving state judges the feedback timeout itself: the watchdog
        only has to notice that none came, by the deadline (the last accepted one plus
        ``feedback_timeout``). So it wakes then, not every 10 ms: each wake of an
        EventsExecutor timer cost about 200 µs of CPU, 20 µs a sample at 1 kHz. A stop, a
        hold's repeated zeros and a replaced writer's release need the short period.
        """
        runtime = self.runtime
        deadline = None if runtime is None else runtime.feedback_deadline()
        period = WATCHDOG_PERIOD
        if deadline is not None and self._commands.retired is None:
            period = max(WATCHDOG_PERIOD, deadline - now)
        if period == WATCHDOG_PERIOD == self._watchdog_period:
            return
        self._watchdog.timer_period_ns = int(period * 1e9)
        self._watchdog.reset()  # the next check one period from now
        self._watchdog_period = period

    def _on_time_jump(self, jump: TimeJump) -> None:
        delta = jump.delta.nanoseconds * 1e-9  # a clock change (sim time on or off) too
        if delta >= 0.0:
            return
        self._deferred = None  # stamped on the old clock
        if self._ticking:
            self._tick_timer.reset()  # its next tick was due at a time on the old clock
        if self.runtime is not None:
            self._emit(self.runtime.on_time_jump(time.monotonic(), delta))

    def _on_reference(self, msg: JointTrajectory) -> None:
        try:
            arrays = trajectory_arrays(msg, self.config.joints)
        except ConversionError as error:
            self.get_logger().error(f'trajectory refused: {error}')
            return
        if self.runtime is None:
            self.get_logger().warn('trajectory ignored: not configured', throttle_duration_sec=5.0)
            return
        problem = self.runtime.set_trajectory(*arrays)
        if problem is not None:
            self.get_logger().warn(problem, throttle_duration_sec=5.0)

    # -- outputs -------------------------------------------------------------------------------
    def _emit(self, outputs: Sequence[Output]) -> None:
        runtime = self.runtime
        if runtime is not None and runtime.take_command_writer_renewal():
            self._commands.renew()  # before the stop's zeros, which go on both writers
        for output in outputs:
            # the command first: the arm waits for it
            self._commands.publish(output.torque.tolist(), output.stop)
            if output.state is not None:  # every state_decimation-th command
                self._publish_state(output.stamp, output.state)
        if runtime is None:
            return
        ticking = runtime.ticks_needed or self._deferred is not None or self._polled is not None
        if ticking != self._ticking:
            self._set_ticking(ticking)
        if self._watchdog_period > WATCHDOG_PERIOD and runtime.feedback_deadline() is None:
            self._schedule_watchdog(time.monotonic())  # it stopped: back to the short period
        if runtime.events:
            log = self.get_logger()
            for level, text in runtime.take_events():  # one call site per severity (rclpy's)
                if level == 'error':
                    log.error(text)
                elif level == 'warn':
                    log.warn(text)
                else:
                    log.info(text)
        if runtime.report_now:
            self._publish_diagnostics()

    def _set_ticking(self, ticking: bool) -> None:
        """Run the tick timer (its first tick a period on), or let it sleep (see ticks_needed)."""
        if ticking:
            self._tick_timer.reset()
        else:
            self._tick_timer.cancel()
        self._ticking = ticking

    def _publish_state(self, stamp: float, state: dict) -> None:
        joints = self.config.joints
        if self._state_serializer is None:  # the layout of the first, for every one
            first = CONTROLLER_STATE_LAYOUT.message(joints, stamp, state)
            self._state_serializer = Float64ArraySerializer(first.layout, len(first.data))
        values = CONTROLLER_STATE_LAYOUT.data(joints, stamp, state).tolist()
        self._state_pub.publish(self._state_serializer.serialize(values))

    def _publish_diagnostics(self) -> None:
        values: List[KeyValue] = []
        if self.runtime is not None:
            level, message, pairs = self.runtime.status()
            values = [KeyValue(key=key, value=value) for key, value in pairs]
        elif self._configure_error:
            level, message = 2, f'configure failed: {self._configure_error}'
        else:
            level, message = 1, f'{self.lifecycle_state}: not configured'
        status = DiagnosticStatus(
            level=bytes([level]),
            name=f'{self.get_name()}: {self.config.law}',
            message=message,
            hardware_id=','.join(self.config.joints),
            values=[KeyValue(key='lifecycle_state', value=self.lifecycle_state)] + values,
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics_pub.publish(array)


class _FloodWindow:
    """Counts, over ``FLOOD_WINDOW`` of ticks, what tells a flooding arm from the others."""

    def __init__(self, rate_hz: float) -> None:
        self.ticks_per_window = max(1, int(round(FLOOD_WINDOW * rate_hz)))
        self.ticks = 0
        self.empty = 0
        self.superseded_at_start: Optional[int] = None
        #: the callbacks were resumed; their first state retires the polled reader
        self.returning = False

    def tick(self, superseded: int, found_one: bool, polling: bool) -> Optional[str]:
        """Count a tick; at a window's end, ``'poll'``, ``'callbacks'`` or ``None``."""
        if self.superseded_at_start is None:
            self.superseded_at_start = superseded
        self.ticks += 1
        self.empty += not found_one
        if self.ticks < self.ticks_per_window:
            return None
        dropped = superseded - self.superseded_at_start
        empty_share = self.empty / self.ticks
        flooded = dropped >= FLOOD_SUPERSEDED_PER_TICK * self.ticks
        self.ticks = self.empty = 0
        self.superseded_at_start = superseded
        if polling:
            return 'callbacks' if empty_share > FLOOD_EMPTY_TICK_SHARE else None
        return 'poll' if flooded else None


def main(args=None) -> int:
    """Run the controller node until SIGINT/SIGTERM; returns the exit code (2: bad parameters)."""
    if wants_help(sys.argv if args is None else args):  # before rclpy: no node
        print(usage(), end='')
        return 0
    stopped = init_with_stop_signals(args)  # the node sends its zero torque before it goes
    node = None
    code = 0
    try:
        node = ControllerNode()
        if node.autostart_error is not None:
            print(f'controller: {node.autostart_error}', file=sys.stderr)
            return 2
        apply_thread_priority(node)
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok() and not stopped():
            try:
                executor.spin_once(timeout_sec=0.1)
            except ExternalShutdownException:
                raise
            except Exception as error:  # noqa: BLE001 - a failing callback must not end the node
                node.get_logger().error(f'callback failed: {type(error).__name__}: {error}')
        if rclpy.ok():
            node.finish(executor, 'stopped by a signal')
    except ExternalShutdownException:
        pass
    except (FtdeError, ValueError) as error:
        print(f'controller: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
