# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``arm_sim`` as a process: under a command flood and when its simulation fails.

Its states keep their period under any command traffic, as a driver's do, and a simulation
that ends by failing (its plant diverged) exits non-zero.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from typing import List, Tuple

import numpy as np
import rclpy.node
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.parameters import node_schema
from ftde_msgs_py.conversions import time_to_seconds
from ftde_msgs_py.qos import COMMAND_QOS, LIVE_STATE_QOS
from ftde_msgs_py.topics import EFFORT_COMMANDS, JOINT_STATES

ARM_RATE_HZ = 1000.0
#: commands a second of the flood, one in ten of them invalid (issue 25)
FLOOD_RATE_HZ = 20_000.0
#: s of each phase: the same CPU load without commands, then the flood
PHASE_S = 3.0
#: s at the start of each phase left out (a starting flood, a load coming up)
SETTLE_S = 0.5

#: a flood publisher of commands: rate in Hz, seconds; 9 in 10 valid, 1 in 10 invalid
#: (not finite, the wrong length, beyond the effort limit), cycling; prints what it sent
FLOOD = r"""
import math, sys, time
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from ftde_msgs_py.qos import FEEDBACK_QOS
from ftde_msgs_py.topics import EFFORT_COMMANDS

rate, seconds = float(sys.argv[1]), float(sys.argv[2])
rclpy.init()
node = Node('command_flood')
publisher = node.create_publisher(Float64MultiArray, EFFORT_COMMANDS, FEEDBACK_QOS)
valid = [Float64MultiArray(data=[0.1 * i, -0.1 * i]) for i in range(9)]
invalid = [Float64MultiArray(data=d) for d in ([math.nan, 0.0], [1.0, 2.0, 3.0], [1e12, 0.0])]
messages = [m for bad in invalid for m in valid + [bad]]
deadline = time.monotonic() + 30.0
while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
    time.sleep(0.01)
print('flooding', flush=True)
sent, start = 0, time.monotonic()
while (elapsed := time.monotonic() - start) < seconds:
    while sent < rate * elapsed and time.monotonic() - start < seconds:
        publisher.publish(messages[sent % len(messages)])
        sent += 1
    time.sleep(0.0005)
print(f'sent {sent} in {time.monotonic() - start:.3f} s', flush=True)
node.destroy_node()
rclpy.shutdown()
"""
#: a CPU-bound process for ``seconds`` (argv[1]): the load a flood publisher puts on the machine
BUSY_LOOP = (
    'import sys, time\n'
    'end = time.monotonic() + float(sys.argv[1])\n'
    'while time.monotonic() < end:\n'
    '    pass\n'
)


def _busy_loop(seconds: float) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-c', BUSY_LOOP, str(seconds)])


class StateTimes:
    """The test's node: each /joint_states sample's arrival (steady clock) and stamp, s."""

    def __init__(self, context) -> None:
        self.node = rclpy.node.Node('state_times', context=context)
        self.times: List[float] = []
        self.stamps: List[float] = []
        self.node.create_subscription(JointState, JOINT_STATES, self._on_state, LIVE_STATE_QOS)
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)

    def _on_state(self, msg: JointState) -> None:
        self.times.append(time.monotonic())
        self.stamps.append(time_to_seconds(msg.header.stamp))

    def spin(self, seconds: float, until=lambda: False) -> bool:
        """Spin for ``seconds`` or until ``until()``."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and not until():
            self.executor.spin_once(timeout_sec=0.01)
        return until()

    def judge(self, start: float, end: float) -> Tuple[float, float]:
        """Return the arm's states a second and its longest stall, s, of arrivals in [start, end].

        The stall is the arm's, not this process's: a realtime arm's stamp advances one period
        a tick and a late tick is not made up, so a stall of the arm adds to the delay
        (arrival - stamp) of every later state for good, while a stall of this process delays
        the states only until it has taken them. The least delay of the states from each one
        on (a lower envelope) rises by the arm's stalls alone.
        """
        times, stamps = np.asarray(self.times), np.asarray(self.stamps)
        inside = (times >= start) & (times <= end)
        delay = times[inside] - stamps[inside]
        if len(delay) < 2:
            return 0.0, math.inf
        envelope = np.minimum.accumulate(delay[::-1])[::-1]
        stall = float(np.max(np.diff(envelope))) + 1.0 / ARM_RATE_HZ  # a gap of one period: 0
        return float(np.count_nonzero(inside)) / (end - start), stall

    def close(self) -> None:
        self.node.destroy_node()


def test_a_command_flood_does_not_slow_the_states(ros_context, node_process, tmp_path):
    """20 kHz commands (10 % invalid) into a realtime arm at 1 kHz: its states keep their period.

    Judged against the same arm under the same CPU load without commands (a busy loop in place
    of the flood publisher), beside one more CPU-bound process, so that what is measured is what
    the commands cost the arm, not what the machine's load does. Measured here (2 cores, shared):
    with a callback per command (the bytes kept, decoded at the tick), the flood left 102-338
    states a second against 621-904 without it, and stalls of 44-78 ms against 10-20 ms; with
    the newest command taken at the tick, 471-788 against 701-945, and 10-15 ms against 10-13 ms.
    The flood costs the arm's process DDS's work of receiving it, so not every tick is kept.
    """
    states = StateTimes(ros_context)
    arm = node_process(
        'ftde_sim',
        'arm_sim',
        'backend:=analytic',
        'mode:=realtime',
        f'rate_hz:={ARM_RATE_HZ}',
        'wait_for_subscribers:=0',
        'disturbance:=false',  # unpowered with it, the arm diverges after some 20 s
        'effort_limit:=100.0',
    )
    load: List[subprocess.Popen] = []
    flood = None
    try:
        assert states.spin(60.0, lambda: len(states.times) >= 500), arm.log
        # a CPU-bound process beside both phases (a busy machine: the arm cannot take the
        # commands one by one on a core of its own), and in the first one a busy loop where
        # the flood publisher will be: the same load without commands
        load = [_busy_loop(4 * PHASE_S + 30.0), _busy_loop(PHASE_S)]
        quiet_start = time.monotonic()
        states.spin(PHASE_S)
        quiet_end = time.monotonic()
        load[1].wait(10.0)
        flood = node_process.command(
            [sys.executable, '-c', FLOOD, str(FLOOD_RATE_HZ), str(PHASE_S)],
            name='command_flood',
            keep_lines=True,
        )
        assert states.spin(30.0, lambda: any('flooding' in line for line in flood.lines))
        flood_start = time.monotonic()
        states.spin(PHASE_S)
        flood_end = time.monotonic()
        assert flood.wait(30.0) == 0, flood.log
        sent = int(next(line for line in flood.lines if line.startswith('sent')).split()[1])
        assert arm.running(), arm.log
    finally:
        for process in load:
            process.kill()
            process.wait()
        states.close()
    quiet_rate, quiet_gap = states.judge(quiet_start + SETTLE_S, quiet_end)
    flood_rate, flood_gap = states.judge(flood_start + SETTLE_S, flood_end)
    arrivals = np.asarray(states.times)
    during = arrivals[(arrivals >= flood_start + SETTLE_S) & (arrivals <= flood_end)]
    print(f'longest gap between arrivals here under the flood: {np.max(np.diff(during)):.4f} s')
    print(
        f'states a second {quiet_rate:.0f} without commands, {flood_rate:.0f} under '
        f'{sent / PHASE_S:.0f} commands a second; longest stalls of the arm '
        f'{quiet_gap * 1e3:.1f} ms and {flood_gap * 1e3:.1f} ms'
    )
    # a flood it was: more commands than the arm has ticks, many times over (a loaded flood
    # publisher sends less than its rate)
    assert sent / PHASE_S >= 5 * ARM_RATE_HZ, sent
    # the states keep their period: no stall that a controller would take for lost feedback
    # (its feedback_timeout, 0.1 s by default), none beyond twice the longest the same load
    # makes without commands and 25 periods (beside make test and two CPU-bound processes the
    # fixed arm's longest was 33 ms against 5 without commands; the per-command callbacks it
    # replaced stalled it 44-122 ms), and not half the ticks lost to the commands
    feedback_timeout = node_schema('controller')['feedback_timeout'].default
    assert flood_gap < feedback_timeout, (flood_gap, feedback_timeout)
    assert flood_gap <= 2.0 * quiet_gap + 25.0 / ARM_RATE_HZ, (flood_gap, quiet_gap)
    assert flood_rate >= 0.5 * quiet_rate, (flood_rate, quiet_rate)
    assert arm.stop(timeout=20.0, strict=True) == 0, arm.log


def test_a_diverged_simulation_logs_the_error_and_exits_1(ros_context, node_process):
    """A simulation that diverges logs the ERROR and exits 1, as driver_arm does.

    A constant 1 N m into the unpowered arm with the paper's disturbance spins it up until
    the step fails, at about 11 s simulated.

    Lockstep at 10 Hz (a step of 0.1 s, in 1 ms substeps): some 115 commands get there.
    """
    arm = node_process(
        'ftde_sim',
        'arm_sim',
        'backend:=analytic',
        'mode:=lockstep',
        'rate_hz:=10.0',
        'wait_for_subscribers:=0',
        'effort_limit:=100.0',
    )
    node = rclpy.node.Node('constant_torque', context=ros_context)
    publisher = node.create_publisher(Float64MultiArray, EFFORT_COMMANDS, COMMAND_QOS)
    executor = EventsExecutor(context=ros_context)
    executor.add_node(node)
    try:
        deadline = time.monotonic() + 60.0
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        assert publisher.get_subscription_count() >= 1, arm.log
        time.sleep(0.5)  # the reader's side matches a little later
        for _ in range(300):  # KEEP_LAST(10 000) both ways: each one a step
            publisher.publish(Float64MultiArray(data=[1.0, 1.0]))
        code = arm.wait(60.0)
    finally:
        node.destroy_node()
    assert code == 1, arm.log
    assert 'simulation stopped: the simulation diverged' in arm.log, arm.log
