# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``controller``: FT-TDE(-OB), FIDC or TDC at a fixed rate, from ROS topics.

Thin glue over :mod:`ftde_control.core`: parameters (see :mod:`ftde_control.config`; the
schema, declared by :mod:`.parameters`, gives their types and validation; ``joints`` and
``rate_hz`` are read-only, a change of the others restarts the law) build the law; a timer at
``rate_hz`` computes one torque per new joint-state sample.

Sampling: a timer tick marks a sample as due; it is taken with the newest JointState
(its header stamp is the sample time, as joint_state_broadcaster and drivers set it)
whose stamp is newer than the last one used, either at the tick or when such a state
arrives after it. So the node never commands twice from the same measurement, and in a
lockstep simulation (which waits for each command) it sends exactly one command per
simulation step. The law's time is the JointState's stamp: measured sample times.

Safety: a torque is published only if finite and within ``effort_limits`` (the law clips
to them). Without new feedback for ``feedback_timeout`` the node stops commanding, reports
ERROR on /diagnostics, and restarts the law when feedback returns.

Executor: ``EventsExecutor`` driven by ``spin_once``. Against rclpy's default executor it
raised the share of 1 kHz realtime steps answered from 74 % to 93 % on 2 cores
(benchmarks/bench_realtime.py); its ``spin()`` ignores SIGINT, ``spin_once`` loops do not.
"""

from __future__ import annotations

import sys
from typing import Optional

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import (
    ConversionError,
    JointStateReader,
    time_to_seconds,
    torque_msg,
    trajectory_arrays,
)
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import (
    COMMAND_QOS,
    CONTROLLER_STATE_QOS,
    DIAGNOSTICS_QOS,
    FEEDBACK_QOS,
    REFERENCE_QOS,
)

from ..config import ControllerConfig, build_config, controller_schema
from ..core.errors import FtdeError
from ..core.references import TrajectoryReference
from .parameters import DeclaredParameters


class ControllerNode(Node):
    """The controller node; see the module docstring."""

    def __init__(self, **node_options) -> None:
        """Build the node; ``node_options`` go to :class:`rclpy.node.Node` (``context``, …)."""
        super().__init__('controller', **node_options)
        self._proposed_config: Optional[ControllerConfig] = None
        self._pending_config: Optional[ControllerConfig] = None
        self.parameters = DeclaredParameters(
            self, controller_schema(), check=self._check_config, on_change=self._config_changed
        )
        config: Optional[ControllerConfig] = self._proposed_config  # set by the check
        assert config is not None
        self._start(config)
        # a driver's QoS may differ from ours: qos_overrides.<topic>.<publisher|subscription>.*
        # parameters (reliability, depth, ...) adapt the feedback and command endpoints
        overridable = QoSOverridingOptions.with_default_policies()
        self._command_pub = self.create_publisher(
            Float64MultiArray,
            topics.EFFORT_COMMANDS,
            COMMAND_QOS,
            qos_overriding_options=overridable,
        )
        self._state_pub = self.create_publisher(
            Float64MultiArray, topics.CONTROLLER_STATE, CONTROLLER_STATE_QOS
        )
        self._diagnostics_pub = self.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, DIAGNOSTICS_QOS
        )
        self.create_subscription(
            JointState,
            topics.JOINT_STATES,
            self._on_joint_state,
            FEEDBACK_QOS,
            qos_overriding_options=overridable,
        )
        self.create_subscription(
            JointTrajectory, topics.REFERENCE, self._on_reference, REFERENCE_QOS
        )
        self._timer = self.create_timer(1.0 / self.config.rate_hz, self._on_tick)
        # health ticks in wall time, also when a simulation (and so sim time) has stopped
        self.create_timer(
            1.0, self._publish_diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self.get_logger().info(
            f'{self.config.law} on joints {list(self.config.joints)} at {self.config.rate_hz:g} Hz'
        )

    # -- configuration -------------------------------------------------------------------------
    def _check_config(self, values: dict) -> None:
        # the law is built from the values at start-up and for every change (refused if it fails)
        self._proposed_config = build_config(values)
        CONTROLLER_STATE_LAYOUT.labels(self._proposed_config.joints)  # names ~/state can label

    def _config_changed(self, _values: dict) -> None:
        self._pending_config = self._proposed_config  # the next tick restarts the law with it

    def _start(self, config: ControllerConfig) -> None:
        self.config = config
        self.controller = config.make_controller()
        self.reader = JointStateReader(config.joints)
        self.reference = config.reference
        self._limits = config.law_kwargs.get('effort_limits')
        self._latest: Optional[JointState] = None
        self._latest_time = -np.inf
        self._last_used_time: Optional[float] = None
        self._start_time: Optional[float] = None
        self._due = True  # the first sample is due at once: a lockstep simulation waits for it
        self._last_feedback_time: Optional[Time] = None
        self.commands_sent = 0
        self._status = (DiagnosticStatus.WARN, 'waiting for joint states')

    # -- inputs --------------------------------------------------------------------------------
    def _on_joint_state(self, msg: JointState) -> None:
        self._latest, self._latest_time = msg, time_to_seconds(msg.header.stamp)
        self._last_feedback_time = self.get_clock().now()
        if self._due:
            self._sample()

    def _on_reference(self, msg: JointTrajectory) -> None:
        if self.config.reference_type != 'topic':
            self.get_logger().warn(
                f'reference.type is not "topic": {topics.REFERENCE} ignored',
                throttle_duration_sec=5.0,
            )
            return
        try:
            offsets, positions, velocities, accelerations = trajectory_arrays(
                msg, self.config.joints
            )
        except ConversionError as error:
            self.get_logger().error(f'trajectory refused: {error}')
            return
        if not offsets.size:
            return
        if self._start_time is None:
            self.get_logger().warn('trajectory ignored: no joint states yet')
            return
        # times relative to the law's start; like ros2_control's trajectory controller, the
        # trajectory starts from where the reference is now (TrajectoryReference fills in the
        # NaN of what the points leave out)
        now = self._latest_time - self._start_time
        n = len(self.config.joints)
        try:
            current = (
                self.reference.sample(now)
                if self.reference is not None
                else (
                    self.reader.positions(self._latest),
                    np.zeros(n),
                    np.zeros(n),
                )
            )
        except ConversionError as error:
            self.get_logger().error(f'trajectory ignored: {error}')
            return
        times = np.concatenate([[now], now + offsets])
        positions = np.vstack([current[0], positions])
        velocities = np.vstack([current[1], velocities])
        accelerations = np.vstack([current[2], accelerations])
        first = 1 if times[1] <= now else 0  # a first point at "now" replaces the current state
        try:
            self.reference = TrajectoryReference(
                times[first:], positions[first:], velocities[first:], accelerations[first:]
            )
        except FtdeError as error:
            self.get_logger().error(f'trajectory refused: {error}')

    # -- sampling ------------------------------------------------------------------------------
    def _on_tick(self) -> None:
        if self._pending_config is not None:
            config, self._pending_config = self._pending_config, None
            self._start(config)
            self.get_logger().info('parameters changed: law restarted')
        stale = (
            self._last_feedback_time is None
            or (self.get_clock().now() - self._last_feedback_time).nanoseconds * 1e-9
            > self.config.feedback_timeout
        )
        if stale and self._last_used_time is not None:
            if self._status[0] != DiagnosticStatus.ERROR:
                self.get_logger().error('joint states stale: commanding stopped')
            self._status = (DiagnosticStatus.ERROR, 'joint states stale; not commanding')
            # restart from the next fresh measurement; the stale one is never used again
            self._last_used_time, self._start_time, self._latest = None, None, None
            return
        self._due = True
        self._sample()

    def _sample(self) -> None:
        msg = self._latest
        if msg is None or (
            self._last_used_time is not None and self._latest_time <= self._last_used_time
        ):
            return
        self._due = False
        t = self._latest_time
        try:
            q = self.reader.positions(msg)
            dq = self.reader.velocities(msg) if self.controller.needs_velocity else None
            if self.controller.needs_velocity and dq is None:
                raise ConversionError(f'{self.config.law} needs velocities in the JointState')
            if self._last_used_time is None:
                self._start_time = t
                self.controller.reset(t, q)
            if (
                self.reference is None
            ):  # reference.type 'topic' before any trajectory: hold where we are
                self.reference = TrajectoryReference([0.0], q[np.newaxis, :])
            assert self._start_time is not None  # set with the first sample
            q_ref, dq_ref, ddq_ref = self.reference.sample(t - self._start_time)
            applied = self.reader.efforts(msg) if self.config.use_measured_effort else None
            torque = self.controller.step(
                t, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq, applied_torque=applied
            )
        except (ConversionError, FtdeError) as error:
            self._status = (DiagnosticStatus.ERROR, str(error))
            self.get_logger().error(f'no command: {error}', throttle_duration_sec=1.0)
            self._last_used_time = t
            return
        if not np.all(np.isfinite(torque)) or (
            self._limits is not None and np.any(np.abs(torque) > self._limits)
        ):
            self._status = (DiagnosticStatus.ERROR, f'torque refused: {torque.tolist()}')
            return
        self._last_used_time = t
        self._command_pub.publish(torque_msg(torque))
        self.commands_sent += 1
        self._status = (DiagnosticStatus.OK, 'tracking')
        self._state_pub.publish(
            CONTROLLER_STATE_LAYOUT.message(
                self.config.joints,
                t,
                {
                    'q_ref': q_ref,
                    'dq_ref': dq_ref,
                    'ddq_ref': ddq_ref,
                    'error': q - q_ref,
                    'velocity_estimate': self.controller.velocity_estimate,
                    'uncertainty_estimate': self.controller.uncertainty_estimate,
                    'torque': torque,
                },
            )
        )

    def _publish_diagnostics(self) -> None:
        level, message = self._status
        status = DiagnosticStatus(
            level=level,
            name=f'{self.get_name()}: {self.config.law}',
            message=message,
            hardware_id=','.join(self.config.joints),
            values=[KeyValue(key='commands_sent', value=str(self.commands_sent))],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics_pub.publish(array)


def main(args=None) -> int:
    """Run the controller node until shutdown; returns the exit code (2: bad parameters)."""
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = ControllerNode()
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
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
