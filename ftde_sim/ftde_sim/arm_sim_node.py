# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``arm_sim``: a simulated arm that publishes JointState and takes torque commands.

Thin ROS glue over :mod:`ftde_sim.plants`. Backends ``pybullet`` (default, any URDF) and
``analytic`` (the eq. (23) plant). Modes:

* ``lockstep``: the simulation advances exactly one period per torque command, so a run is
  the same whatever the machine's load. Until a command arrives it re-publishes the
  current state every ``command_timeout`` seconds (so late subscribers get started).
* ``realtime``: a wall-clock timer advances one period per tick, applying the newest
  command, or zero torque if none arrived within ``command_timeout``.

The drives' ``rotor_inertia``, ``viscous_friction`` and ``coulomb_friction`` per joint, which
the controller's model does not know, act inside every substep of either plant
(:class:`~ftde_sim.plants.ActuatorDynamics`); all 0 by default, and the start-up log states
them.

Publishes ``/joint_states`` (position, velocity, effort = applied torque), ``/clock`` and
``~/ground_truth`` (labelled Float64MultiArray: ``t``, true ``ddq:<joint>``, disturbance
``tau_d:<joint>`` and applied ``tau:<joint>`` at the start of each period).

Realtime commands are taken at the tick, the newest only, from a KEEP_LAST(1) reader that no
executor serves (:class:`ftde_msgs_py.polled.PolledSubscription`): any command traffic costs
the loop no Python per message, and its states keep their period, as a driver's do.

Exit codes: 0 at the end of ``duration`` or on SIGINT/SIGTERM, 1 if the simulation ended by
failing (the plant's step failed: it diverged; the ERROR is logged), 2 on invalid parameters.

Executor: ``EventsExecutor`` driven by ``spin_once``; at 1 kHz realtime it takes about half
a core, where rclpy's default executor took 93 % of one (benchmarks/bench_realtime.py).
"""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional, Sequence

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.models.two_link import TABLE1_ACTUAL, TwoLinkParameters
from ftde_control.nodes import (
    apply_thread_priority,
    init_with_stop_signals,
    node_usage,
    wants_help,
)
from ftde_control.nodes.parameters import DeclaredParameters
from ftde_control.parameters import ParameterValueError
from ftde_msgs_py import topics
from ftde_msgs_py.conversions import (
    ConversionError,
    joint_state_msg,
    seconds_to_time,
    time_to_seconds,
    torque_from_msg,
)
from ftde_msgs_py.layouts import GROUND_TRUTH_LAYOUT
from ftde_msgs_py.polled import PolledSubscription
from ftde_msgs_py.qos import (
    CLOCK_QOS,
    COMMAND_QOS,
    FEEDBACK_QOS,
    LIVE_STATE_QOS,
    STATE_QOS,
    publish_waiting,
)

from .parameters import actuators_from, arm_sim_schema
from .plants import NO_DISTURBANCE, PaperDisturbance, PlantError, TwoLinkPlant
from .progress import ACK_TIMEOUT_S, finished_line, progress_line

BACKENDS = ('pybullet', 'analytic')
MODES = ('lockstep', 'realtime')

USAGE = f"""\
usage: ros2 run ftde_sim arm_sim [--ros-args -p NAME:=VALUE | --params-file FILE ...]

A simulated arm: the paper's Table 1 arm (or any URDF) in PyBullet, or the paper's eq. (23)
model (backend analytic). It publishes {topics.JOINT_STATES} (effort: the applied torque),
{topics.CLOCK} (simulated time, for use_sim_time) and {topics.GROUND_TRUTH_RESOLVED}, and
applies the torques of {topics.EFFORT_COMMANDS} (N m, in joints order). In lockstep mode (the
default) it advances one period per command, so a run is the same whatever the load; in
realtime mode one per wall-clock tick. config/arm_sim.yaml is a commented parameter file.
Exit codes: 0 after SIGINT/SIGTERM or at the end of duration, 2 on invalid parameters.
"""

#: command lines shown under ``examples:`` by ``--help``
EXAMPLES = (
    'ros2 run ftde_sim arm_sim --ros-args --params-file config/arm_sim.yaml',
    'arm_sim --ros-args -p backend:=analytic -p mode:=realtime -p duration:=5.0',
)


def usage() -> str:
    """Return the ``--help`` text: :data:`USAGE`, the schema's parameters, :data:`EXAMPLES`."""
    return node_usage(USAGE, arm_sim_schema(), EXAMPLES)


def planar_gravity(gravity: Optional[Sequence[float]]) -> float:
    """Map the ``gravity`` parameter (x, y, z), m/s², onto the analytic arm's g ≥ 0, m/s².

    The eq. (23) arm moves in the x-y plane about z axes, like the shipped URDF, with q1 from
    the x axis; its point-mass G(q) takes gravity along −y (``TwoLinkParameters.gravity``). A z
    component exerts no torque on it; not set, it is horizontal (g = 0), as the paper's.

    Raises:
        ParameterValueError: an x component, or y > 0 (G(q) of the analytic arm has neither).
    """
    if gravity is None:
        return 0.0
    x, y, _ = gravity
    if x != 0.0 or y > 0.0:
        raise ParameterValueError(
            'gravity',
            'double_array',
            list(gravity),
            'the analytic arm takes gravity along -y of its x-y plane (and z, which exerts no '
            'torque), not along x or +y; use the pybullet backend for any direction',
        )
    return -y if y != 0.0 else 0.0  # not -0.0


class ArmSimNode(Node):
    """Simulated arm node; see the module docstring for topics and modes."""

    def __init__(self, stopping: Callable[[], bool] = lambda: False, **node_options) -> None:
        """Declare the parameters and build the plant; ``node_options`` go to :class:`Node`.

        ``stopping()``: true once the process is to stop (a signal); a publish waiting for a
        stalled reader then gives up.
        """
        super().__init__('arm_sim', **node_options)
        self._stopping = stopping
        p = DeclaredParameters(self, arm_sim_schema()).values  # all read-only: read once
        if self.get_parameter('use_sim_time').value:
            # its timers would wait on its own /clock, which they drive: it never stepped
            raise ParameterValueError(
                'use_sim_time',
                'bool',
                True,
                f'arm_sim is the clock: it publishes the simulated time on {topics.CLOCK}, and '
                'its own steps cannot wait for it. Give use_sim_time: true to the other nodes',
            )
        self.joint_names = list(p['joints'])
        disturbance = PaperDisturbance() if p['disturbance'] else NO_DISTURBANCE
        if p['backend'] == 'analytic':
            gravity = planar_gravity(p['gravity'])
            parameters = TwoLinkParameters(**{**TABLE1_ACTUAL.__dict__, 'gravity': gravity})
            self.plant = TwoLinkPlant(
                parameters,
                disturbance,
                joint_names=self.joint_names,
                actuators=actuators_from(p, len(self.joint_names)),
            )
        else:
            # on first use: PyBullet prints its build banner on import (not before --help)
            from .plants import PybulletArm

            self.plant = PybulletArm(  # urdf not set: the shipped Table 1 arm, and no gravity
                p['urdf'],
                p['gravity'],
                disturbance,
                joint_names=self.joint_names,
                actuators=actuators_from(p, len(self.joint_names)),
            )
        self.plant.reset(
            np.asarray(p['initial_positions'], dtype=float), np.zeros(self.plant.n_joints)
        )
        self.period = 1.0 / p['rate_hz']
        self.mode = p['mode']
        self.command_timeout = p['command_timeout']
        self.duration = p['duration'] or 0.0  # not set: run until stopped
        self.effort_limit = p['effort_limit']
        self.wait_for_subscribers = p['wait_for_subscribers']
        self.start_delay = p['start_delay']
        self._subscribed_since: Optional[float] = None
        self.finished = False
        #: the simulation ended by failing (its plant's step raised): the process exits 1
        self.failed = False
        self.steps = 0
        self._command: Optional[np.ndarray] = None
        self._command_wall_time = -np.inf
        self._applied = np.zeros(self.plant.n_joints)
        # lockstep waits for slow readers and loses nothing; realtime keeps its own clock as a
        # driver does, and never waits (ftde_msgs_py.qos)
        lockstep = self.mode == 'lockstep'
        self._state_pub = self.create_publisher(
            JointState, topics.JOINT_STATES, STATE_QOS if lockstep else LIVE_STATE_QOS
        )
        self._clock_pub = self.create_publisher(
            Clock, topics.CLOCK, CLOCK_QOS if lockstep else LIVE_STATE_QOS
        )
        self._truth_pub = self.create_publisher(
            Float64MultiArray, topics.GROUND_TRUTH, STATE_QOS if lockstep else LIVE_STATE_QOS
        )
        GROUND_TRUTH_LAYOUT.labels(self.joint_names)  # refuses names it cannot label, now
        # realtime: the newest command is taken at the tick, from a KEEP_LAST(1) reader that no
        # executor serves, so commands cost nothing per message in Python. Decoding and checking
        # each one on arrival (about 35 us) let a 20 kHz command flood fill the executor's queue
        # ahead of the timer (the arm ran at 2-28 % of real time); keeping only each one's bytes
        # in a callback still left 406 states a second and gaps of 0.12 s under that flood.
        realtime = self.mode == 'realtime'
        self._polled_commands: Optional[PolledSubscription] = None
        if realtime:
            self._polled_commands = PolledSubscription(
                self, Float64MultiArray, topics.EFFORT_COMMANDS, FEEDBACK_QOS
            )
        else:  # lockstep: every command is one step, none may be overwritten unread
            self.create_subscription(
                Float64MultiArray, topics.EFFORT_COMMANDS, self._on_command, COMMAND_QOS
            )
        if realtime:
            self.create_timer(self.period, self._advance_realtime)
        else:
            self.create_timer(self.command_timeout, self._heartbeat)
        self.get_logger().info(
            f'{p["backend"]} arm, {self.mode}, joints {self.joint_names}, {1.0 / self.period:g} Hz;'
            f" drives the controller's model does not know: {self.plant.actuators.describe()}"
        )

    def _checked(self, msg: Float64MultiArray) -> Optional[np.ndarray]:
        """Return the command's torque (n,) N m, or ``None`` (and a warning) if it is refused."""
        try:
            torque = torque_from_msg(msg, self.plant.n_joints)
        except ConversionError as error:
            self.get_logger().warn(f'ignored command: {error}', throttle_duration_sec=1.0)
            return None
        if np.any(np.abs(torque) > self.effort_limit):
            self.get_logger().warn(
                f'ignored command beyond {self.effort_limit} N m: {torque.tolist()}',
                throttle_duration_sec=1.0,
            )
            return None
        return torque

    def _on_command(self, msg: Float64MultiArray) -> None:
        """Lockstep: each command advances the simulation one period."""
        torque = self._checked(msg)
        if torque is not None:
            self._command, self._command_wall_time = torque, time.monotonic()
            self._advance(torque)

    def _take_newest_command(self) -> None:
        """Realtime: take the newest command (if one came since the last tick) and check it.

        A refused one leaves the last accepted command in force, until its timeout.
        """
        newest = self._polled_commands.take_newest() if self._polled_commands else None
        if newest is None:
            return
        data, received_ns = newest
        now = time.monotonic()
        # its arrival on the steady clock, from DDS's reception time (system clock, ns)
        age_s = max(0.0, (time.time_ns() - received_ns) * 1e-9) if received_ns else 0.0
        try:
            msg = deserialize_message(data, Float64MultiArray)
        except (RuntimeError, ValueError) as error:  # RCLError: bytes that are not a message
            self.get_logger().warn(f'ignored command: {error}', throttle_duration_sec=1.0)
            return
        torque = self._checked(msg)
        if torque is not None:
            self._command, self._command_wall_time = torque, now - age_s

    def _ready(self) -> bool:
        """Tell whether to start, so that nothing is lost.

        Start once /joint_states has ``wait_for_subscribers`` subscribers and, if that is not 0,
        ground truth and /clock have one each (a recorder).
        """
        if self.wait_for_subscribers > 0 and self._subscribed_since is None:
            if not (
                self._state_pub.get_subscription_count() >= self.wait_for_subscribers
                and self._truth_pub.get_subscription_count() >= 1
                and self._clock_pub.get_subscription_count() >= 1
            ):
                return False
        if self._subscribed_since is None:
            self._subscribed_since = time.monotonic()
        # matching is seen first by the writer: give the readers' side time to match too,
        # or a reliable, volatile topic drops what is published in between
        return time.monotonic() - self._subscribed_since >= self.start_delay

    def _heartbeat(self) -> None:
        if (
            time.monotonic() - self._command_wall_time > self.command_timeout
            and not self.finished
            and self._ready()
        ):
            self._publish()

    def _advance_realtime(self) -> None:
        if not self._ready():
            return
        self._take_newest_command()
        fresh = time.monotonic() - self._command_wall_time <= self.command_timeout
        self._advance(
            self._command if fresh and self._command is not None else np.zeros(self.plant.n_joints)
        )

    def _advance(self, torque: np.ndarray) -> None:
        if self.finished:
            return
        self._applied = torque
        # the time as the JointState stamp carries it (whole ns), so bags join on it exactly
        t = time_to_seconds(seconds_to_time(self.plant.time))
        disturbance = self.plant.disturbance()
        try:
            acceleration = self.plant.step(torque, self.period)
        except PlantError as error:
            self.get_logger().error(f'simulation stopped: {error}')
            self.finished = self.failed = True
            return
        self._send(
            self._truth_pub,
            GROUND_TRUTH_LAYOUT.message(
                self.joint_names, t, {'ddq': acceleration, 'tau_d': disturbance, 'tau': torque}
            ),
        )
        self.steps += 1
        self._publish()
        if self.duration > 0.0 and self.plant.time >= self.duration - 1e-9:
            self.finished = True

    def _publish(self) -> None:
        stamp = seconds_to_time(self.plant.time)
        self._send(self._clock_pub, Clock(clock=stamp))
        self._send(
            self._state_pub,
            joint_state_msg(
                self.joint_names, self.plant.position, self.plant.velocity, self._applied, stamp
            ),
        )

    def wait_for_acks(self, timeout_s: float) -> bool:
        """Wait until every reliable subscriber acknowledged all states; false on a timeout."""
        deadline = time.monotonic() + timeout_s
        return all(
            publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
            for publisher in (self._truth_pub, self._clock_pub, self._state_pub)
        )

    def destroy_node(self) -> None:
        """Destroy the polled command subscription, then the node and its other entities."""
        if self._polled_commands is not None:
            self._polled_commands.destroy()
            self._polled_commands = None
        super().destroy_node()

    def _send(self, publisher, msg) -> None:
        # KEEP_ALL (ftde_msgs_py.qos): a reader that has not acknowledged 5000 samples, e.g. a
        # stalled recorder, makes this wait (the loop slows) rather than lose what it has not got
        try:
            publish_waiting(
                publisher,
                msg,
                lambda: self.context.ok() and not self._stopping(),
                lambda: self.get_logger().warn(
                    f'waiting for a subscriber of {publisher.topic_name} to catch up (a recorder?)',
                    throttle_duration_sec=5.0,
                ),
            )
        except _rclpy.RCLError:
            if not self._stopping():
                raise
            # stopping: what the stalled reader has not taken is not sent


def main(args=None) -> int:
    """Run the simulated arm until its duration ends or SIGINT/SIGTERM; returns the exit code.

    With ``-h``/``--help`` it prints :func:`usage` and returns 0 before ``rclpy.init``.
    """
    if wants_help(sys.argv if args is None else args):
        print(usage(), end='')
        return 0
    # the loop ends on a signal, between callbacks: rclpy's own handler shut the context down
    # in the middle of one, whose publish then raised (exit 1 after a flood, beside a busy
    # machine's load)
    stopped = init_with_stop_signals(args)
    node = None
    code = 0
    try:
        node = ArmSimNode(stopping=stopped)
        apply_thread_priority(node)
        executor = EventsExecutor()
        executor.add_node(node)
        last_report = 0.0
        while rclpy.ok() and not stopped() and not node.finished:
            executor.spin_once(timeout_sec=0.1)
            if node.duration > 0.0 and node.plant.time - last_report >= 0.5:
                last_report = node.plant.time
                print(progress_line(node.plant.time, node.duration), flush=True)
        if node.finished and not node.failed:
            # before the wait for acknowledgements: who runs the arm may stop the rest now
            print(finished_line(node.plant.time), flush=True)
        code = 1 if node.failed else 0
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, PlantError) as error:
        print(f'arm_sim: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            if node.finished and rclpy.ok() and not node.wait_for_acks(ACK_TIMEOUT_S):
                node.get_logger().warn(
                    f'a subscriber did not acknowledge the last states within {ACK_TIMEOUT_S:g} s'
                )
            close = getattr(node.plant, 'close', None)  # PybulletArm's; the analytic has none
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
