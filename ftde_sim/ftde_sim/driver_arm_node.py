# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``driver_arm``: a simulated arm that behaves like a real arm's driver, for tests and benchmarks.

What ros2_control's ``joint_state_broadcaster`` and ``JointGroupEffortController`` offer a
controller on a real arm, over a plant of :mod:`ftde_sim.plants` (``pybullet``, any URDF, or
``analytic``, the eq. (23) arm); unlike ``arm_sim`` it never waits for the controller:

* **Its own loop.** A timer at ``rate_hz`` (default 500 Hz) on the steady clock, whatever the
  controller's rate. Each tick advances the arm by the wall time measured since the previous
  tick (not by the nominal period: a late tick means the arm moved longer under the held
  torque, as a real one does), samples it, and publishes the sample. Only then is the torque
  for the next period chosen, so a command acts from the first tick after it arrived: a
  controller that answers a sample within the period sees its torque act one period later
  (ros2_control's read, update, write, with the controller outside the loop). TDE that takes
  its last command as the torque that acted is off by that period; with ``publish_effort``
  the controller's ``use_measured_effort`` reads the torque that did act. With
  ``brake_until_command`` the arm stays still until the first accepted command (its brakes),
  then moves from there.
* **/joint_states** (sensor_msgs/JointState): the stamp is the node's clock (wall-clock ROS
  time, as a driver's) read at the instant the arm was sampled; the names are the ``joints``
  and the ``extra_joints`` (a gripper's, constant at 0, taking no command) in alphabetical
  order, not in command order; position and velocity filled; effort empty unless
  ``publish_effort`` (then the torque applied over the last period, 0 for the extra joints).
  Published with a deep KEEP_LAST history (:data:`~ftde_msgs_py.qos.LIVE_STATE_QOS`): a driver
  never waits for a slow reader.
* **/effort_controller/commands** (std_msgs/Float64MultiArray, N m, in ``joints`` order, as
  JointGroupEffortController takes it). A command of the wrong length, with a non-finite value,
  or beyond ``effort_limits`` on any joint is *rejected whole* (not clamped: a driver refuses
  it and says so): the last accepted command stays in force until the command timeout. A tick
  whose newest accepted command is older than ``command_timeout`` (steady clock) applies zero
  torque, and so does every tick before the first command.
* **~/stats** (std_msgs/Float64MultiArray labelled as
  :data:`~ftde_msgs_py.layouts.DRIVER_STATS_LAYOUT`): the counters since start, every
  ``stats_period`` s and once more at exit, when they are also logged. Each tick is fresh (a
  command arrived since the last tick), held (the last one, within the timeout), timeout or
  idle (zero torque, after a command or before any); rejected commands by reason; late ticks
  (more than two periods after the previous one) and the longest tick interval.

**What a real arm's drives add**, which the controller's model does not know:
``rotor_inertia`` (reflected, on M's diagonal), ``viscous_friction`` and ``coulomb_friction``
per joint (:class:`~ftde_sim.plants.ActuatorDynamics`, applied inside every substep of either
plant); all 0 by default. The start-up log line states them.

Gravity is the plant's own default (no parameter yet): PybulletArm's for the URDF, none for
the analytic arm. The plant's time is the wall time since the first tick. Executor:
``EventsExecutor`` driven by ``spin_once``, as arm_sim's.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Dict, List, Optional

import numpy as np
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.models.two_link import TABLE1_ACTUAL
from ftde_control.nodes import (
    apply_thread_priority,
    init_with_stop_signals,
    node_usage,
    wants_help,
)
from ftde_control.nodes.parameters import DeclaredParameters
from ftde_msgs_py import topics
from ftde_msgs_py.conversions import joint_state_msg
from ftde_msgs_py.layouts import DRIVER_STATS_LAYOUT
from ftde_msgs_py.qos import DIAGNOSTICS_QOS, FEEDBACK_QOS, LIVE_STATE_QOS

from .parameters import actuators_from, driver_arm_schema
from .plants import NO_DISTURBANCE, PaperDisturbance, PlantError, TwoLinkPlant

#: a tick more than this many periods after the one before is counted late
LATE_TICK_PERIODS = 2.0
#: s that the node waits at exit for its subscribers to acknowledge the last counters
ACK_TIMEOUT_S = 1.0

USAGE = f"""\
usage: ros2 run ftde_sim driver_arm [--ros-args -p NAME:=VALUE | --params-file FILE ...]

A simulated arm that behaves like a real arm's driver (joint_state_broadcaster and
JointGroupEffortController): on its own steady-clock loop at rate_hz (default 500 Hz) it
publishes {topics.JOINT_STATES} (stamped with the wall clock, joint names in alphabetical order
with extra_joints, effort empty unless publish_effort) and applies the newest command of
{topics.EFFORT_COMMANDS} (N m, in joints order); commands of the wrong length, not finite or
beyond effort_limits are rejected, and without a command for command_timeout it applies zero
torque. Its counters go to {topics.DRIVER_STATS} every stats_period s and to the log at exit.
Its parameters below come from ftde_sim/ftde_sim/parameters/driver_arm.yaml (`ros2 param
describe` shows them too).

Exit codes: 0 after SIGINT/SIGTERM, 1 if the simulation diverged, 2 on invalid parameters.
"""

#: command lines shown under ``examples:`` by ``--help``
EXAMPLES = (
    'ros2 run ftde_sim driver_arm --ros-args -p backend:=analytic -p rate_hz:=1000.0',
    "driver_arm --ros-args -p publish_effort:=true -p 'effort_limits:=[50.0, 30.0]'",
    "driver_arm --ros-args -p 'rotor_inertia:=[0.1, 0.02]' -p viscous_friction:=[0.5] "
    "-p 'coulomb_friction:=[2.0, 0.5]'",
)


def usage() -> str:
    """Return the ``--help`` text: :data:`USAGE`, the schema's parameters, :data:`EXAMPLES`."""
    return node_usage(USAGE, driver_arm_schema(), EXAMPLES)


class DriverArmNode(Node):
    """The driver stand-in; see the module docstring for its topics and behaviour."""

    def __init__(self, **node_options) -> None:
        """Declare the parameters and build the plant; ``node_options`` go to :class:`Node`."""
        super().__init__('driver_arm', **node_options)
        p = DeclaredParameters(self, driver_arm_schema()).values  # all read-only: read once
        self.joints: List[str] = list(p['joints'])
        extra = list(p['extra_joints'])
        both = sorted(set(self.joints) & set(extra))
        if both:
            raise ValueError(f'extra_joints {both} are in joints too')
        n = len(self.joints)
        limits = list(p['effort_limits'])
        self.effort_limits = np.array(limits * n if len(limits) == 1 else limits, dtype=float)
        self.period = 1.0 / p['rate_hz']
        self.command_timeout = p['command_timeout']
        self.publish_effort = p['publish_effort']
        self.brake_until_command = p['brake_until_command']
        self.plant = self._build_plant(p)
        self.plant.reset(np.asarray(p['initial_positions'], dtype=float), np.zeros(n))
        # JointState in alphabetical order, as joint_state_broadcaster lists a URDF's joints
        self.names: List[str] = sorted(self.joints + extra)
        self._slots = [self.names.index(joint) for joint in self.joints]
        self.failed = False
        self.counts: Dict[str, float] = dict.fromkeys(DRIVER_STATS_LAYOUT.names, 0.0)
        self._command: Optional[np.ndarray] = None  # the newest accepted command
        self._command_time = -math.inf  # its arrival, steady clock
        self._new_command = False  # one arrived since the last tick
        self._applied = np.zeros(n)  # the torque held until the next tick
        self._last_tick: Optional[float] = None
        # a driver never waits for a reader (ftde_msgs_py.qos)
        self._state_pub = self.create_publisher(JointState, topics.JOINT_STATES, LIVE_STATE_QOS)
        self._stats_pub = self.create_publisher(
            Float64MultiArray, topics.DRIVER_STATS, DIAGNOSTICS_QOS
        )
        self.create_subscription(
            Float64MultiArray, topics.EFFORT_COMMANDS, self._on_command, FEEDBACK_QOS
        )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.period, self._on_tick, clock=steady)
        self.create_timer(p['stats_period'], self.publish_stats, clock=steady)
        self.get_logger().info(
            f'{p["backend"]} arm, joints {self.joints} (+ {extra}), {p["rate_hz"]:g} Hz, '
            f'command timeout {self.command_timeout:g} s, effort limits '
            f"{self.effort_limits.tolist()} N m; drives the controller's model does not know: "
            f'{self.plant.actuators.describe()}'
        )

    def _build_plant(self, p: dict):
        disturbance = PaperDisturbance() if p['disturbance'] else NO_DISTURBANCE
        actuators = actuators_from(p, len(self.joints))
        if p['backend'] == 'analytic':
            return TwoLinkPlant(
                TABLE1_ACTUAL, disturbance, joint_names=self.joints, actuators=actuators
            )
        from .plants import PybulletArm  # on first use: PyBullet prints a banner on import

        # gravity and max_step: the plant's defaults; urdf not set: the shipped Table 1 arm
        return PybulletArm(
            p['urdf'], disturbance=disturbance, joint_names=self.joints, actuators=actuators
        )

    # -- the command interface ------------------------------------------------------------------
    def _on_command(self, msg: Float64MultiArray) -> None:
        torque = np.asarray(msg.data, dtype=float)
        if torque.shape != self._applied.shape:
            self._reject('wrong_length', f'{torque.size} values for {self._applied.size} joints')
        elif not np.all(np.isfinite(torque)):
            self._reject('non_finite', f'not finite: {torque.tolist()}')
        elif np.any(np.abs(torque) > self.effort_limits):
            self._reject(
                'over_limit',
                f'{torque.tolist()} beyond the limits {self.effort_limits.tolist()} N m',
            )
        else:
            self.counts['commands_accepted'] += 1
            self._command, self._command_time = torque, time.monotonic()
            self._new_command = True

    def _reject(self, reason: str, text: str) -> None:
        self.counts[f'rejected_{reason}'] += 1
        self.get_logger().warn(f'command rejected: {text}', throttle_duration_sec=1.0)

    # -- the loop -------------------------------------------------------------------------------
    def _on_tick(self) -> None:
        if self.failed:
            return
        now = time.monotonic()
        stamp = self.get_clock().now().to_msg()  # the arm is sampled at `now`
        braked = self.brake_until_command and self._command is None
        if self._last_tick is not None and now > self._last_tick:
            interval = now - self._last_tick
            if interval > LATE_TICK_PERIODS * self.period:
                self.counts['late_ticks'] += 1
            self.counts['max_tick_interval'] = max(self.counts['max_tick_interval'], interval)
            try:
                if not braked:
                    self.plant.step(self._applied, interval)
            except PlantError as error:
                self.get_logger().error(f'simulation stopped: {error}')
                self.failed = True
                return
        self._last_tick = now
        self.counts['ticks'] += 1
        position = np.zeros(len(self.names))
        velocity = np.zeros(len(self.names))
        position[self._slots] = self.plant.position
        velocity[self._slots] = self.plant.velocity
        effort = None
        if self.publish_effort:
            effort = np.zeros(len(self.names))
            effort[self._slots] = self._applied
        self._state_pub.publish(joint_state_msg(self.names, position, velocity, effort, stamp))
        self._applied = self._next_torque(now)

    def _next_torque(self, now: float) -> np.ndarray:
        """Choose the torque for the next period, and count the tick by what it applies."""
        fresh, self._new_command = self._new_command, False
        if self._command is None:
            self.counts['idle_ticks'] += 1
        elif now - self._command_time > self.command_timeout:
            self.counts['timeout_ticks'] += 1
        else:
            self.counts['fresh_command_ticks' if fresh else 'held_command_ticks'] += 1
            return self._command
        return np.zeros_like(self._applied)

    # -- the counters ---------------------------------------------------------------------------
    def publish_stats(self) -> None:
        """Publish the counters on ~/stats, at the node's clock."""
        t = self.get_clock().now().nanoseconds * 1e-9
        self._stats_pub.publish(DRIVER_STATS_LAYOUT.message(t, self.counts))

    def summary(self) -> str:
        """Return the counters as one line of text."""
        return ', '.join(
            f'{name} {value:.6f}' if name == 'max_tick_interval' else f'{name} {value:.0f}'
            for name, value in self.counts.items()
        )

    def finish(self) -> None:
        """Publish and log the final counters; wait (at most 1 s) for them to be acknowledged."""
        self.publish_stats()
        self.get_logger().info(f'stopped: {self.summary()}')
        self._stats_pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))

    def close(self) -> None:
        """Release the plant (PyBullet's physics server)."""
        close = getattr(self.plant, 'close', None)  # PybulletArm's; the analytic one has none
        if close is not None:
            close()


def main(args=None) -> int:
    """Run the driver stand-in until SIGINT/SIGTERM; returns the exit code."""
    if wants_help(sys.argv if args is None else args):
        print(usage(), end='')
        return 0
    stopped = init_with_stop_signals(args)  # the loop ends on a signal, then the counters go
    node = None
    code = 0
    try:
        node = DriverArmNode()
        apply_thread_priority(node)
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok() and not stopped() and not node.failed:
            executor.spin_once(timeout_sec=0.1)
        if rclpy.ok():
            node.finish()
        code = 1 if node.failed else 0
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, PlantError) as error:  # ParameterError is a ValueError
        print(f'driver_arm: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
