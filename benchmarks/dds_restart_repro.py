# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A writer that matched a restarted reader and delivers nothing to it: plain rclpy, no ftde.

A 500 Hz RELIABLE KEEP_LAST(``--depth``) writer of ``std_msgs/Float64MultiArray`` (10 000: the
controller's command QoS) in one process; in another, a RELIABLE depth-1 reader (an arm's
command reader), SIGKILLed at a random time up to 0.5 s after its first message (or after
``--give-up`` s without one) and started again at once, ``--cycles`` times. A restart fails
when the new reader is matched but receives nothing within ``--give-up`` s (one not matched
either is counted apart). With ``--renew``
the writer process, told of such a failure, destroys its publisher and creates a new one, and
the time until the reader's first message is printed.

Run: ``.venv/bin/python benchmarks/dds_restart_repro.py [--cycles N] [--depth D] [--udp]
[--renew] [--domain D]`` (a few seconds per cycle; run it beside CPU load to see more).
The README's Safety section quotes its figures.
"""

from __future__ import annotations

import argparse
import os
import random
import selectors
import signal
import statistics
import subprocess
import sys
import time
from typing import List, Optional

TOPIC = 'dds_restart_repro'
PERIOD_S = 0.002


def _qos(depth: int):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def run_writer(depth: int) -> None:
    """Publish at 500 Hz; on SIGUSR1, replace the publisher by a new one."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import Float64MultiArray

    rclpy.init()
    node = rclpy.create_node('repro_writer')
    publisher = [node.create_publisher(Float64MultiArray, TOPIC, _qos(depth))]
    renew = [False]
    signal.signal(signal.SIGUSR1, lambda *_: renew.__setitem__(0, True))
    msg = Float64MultiArray(data=[0.0, 0.0])

    def tick() -> None:
        if renew[0]:
            renew[0] = False
            node.destroy_publisher(publisher[0])
            publisher[0] = node.create_publisher(Float64MultiArray, TOPIC, _qos(depth))
        msg.data = [msg.data[0] + 1.0, 0.0]
        publisher[0].publish(msg)

    node.create_timer(PERIOD_S, tick)
    print('ready', time.monotonic(), flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass


def run_reader() -> None:
    """Print 'matched T' and 'got T' (steady s) for the first match and the first message."""
    import rclpy
    from rclpy.event_handler import SubscriptionEventCallbacks
    from std_msgs.msg import Float64MultiArray

    rclpy.init()
    node = rclpy.create_node('repro_reader')
    got = [False]

    def on_message(_msg) -> None:
        if not got[0]:
            got[0] = True
            print('got', time.monotonic(), flush=True)

    node.create_subscription(
        Float64MultiArray,
        TOPIC,
        on_message,
        _qos(1),
        event_callbacks=SubscriptionEventCallbacks(
            matched=lambda _info: print('matched', time.monotonic(), flush=True)
        ),
    )
    rclpy.spin(node)


class Lines:
    """The complete lines a child prints, read without blocking."""

    def __init__(self, process: subprocess.Popen) -> None:
        self.process = process
        self.selector = selectors.DefaultSelector()
        self.selector.register(process.stdout, selectors.EVENT_READ)
        self.partial = b''
        self.lines: List[str] = []

    def wait_for(self, word: str, timeout: float) -> Optional[float]:
        """Return the time printed after ``word`` (the first such line), or None by timeout."""
        deadline = time.monotonic() + timeout
        while True:
            for line in self.lines:
                if line.startswith(word + ' '):
                    return float(line.split()[1])
            left = deadline - time.monotonic()
            if left <= 0.0:
                return None
            if self.selector.select(min(left, 0.05)):
                chunk = os.read(self.process.stdout.fileno(), 65536)
                if not chunk:
                    return None
                *complete, self.partial = (self.partial + chunk).split(b'\n')
                self.lines += [line.decode() for line in complete]

    def close(self) -> None:
        self.selector.close()


def _child(mode: str, env: dict, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, os.path.abspath(__file__), mode, *args], env=env, stdout=subprocess.PIPE
    )


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('mode', nargs='?', default='run', choices=('run', 'writer', 'reader'))
    parser.add_argument('--cycles', type=int, default=40)
    parser.add_argument('--depth', type=int, default=10_000, help="the writer's history depth")
    parser.add_argument('--udp', action='store_true', help='Fast DDS over UDPv4 alone')
    parser.add_argument('--renew', action='store_true', help='a new publisher after a failure')
    parser.add_argument('--give-up', type=float, default=8.0, help='s')
    parser.add_argument('--domain', type=int)
    args = parser.parse_args(argv)
    if args.mode == 'writer':
        run_writer(args.depth)
        return 0
    if args.mode == 'reader':
        run_reader()
        return 0
    env = dict(os.environ)
    if args.udp:
        env['FASTDDS_BUILTIN_TRANSPORTS'] = 'UDPv4'
    if args.domain is not None:
        env['ROS_DOMAIN_ID'] = str(args.domain)
    writer = _child('writer', env, '--depth', str(args.depth))
    writer_lines = Lines(writer)
    failures, unmatched, delays, renewed = [], [], [], []
    try:
        if writer_lines.wait_for('ready', 30.0) is None:
            raise SystemExit('the writer did not start')
        for cycle in range(args.cycles):
            reader = _child('reader', env)
            lines = Lines(reader)
            got = lines.wait_for('got', args.give_up)
            matched = lines.wait_for('matched', 1.0)  # printed before 'got', if at all
            if got is None:
                if matched is not None:
                    failures.append(cycle)
                else:
                    unmatched.append(cycle)
                outcome = f'NOTHING within {args.give_up:g} s (matched: {matched is not None})'
                if args.renew:
                    told = time.monotonic()
                    writer.send_signal(signal.SIGUSR1)
                    after = lines.wait_for('got', 5.0)
                    renewed.append(None if after is None else round(after - told, 3))
                    outcome += f'; a new publisher: first message after {renewed[-1]} s'
                print(f'cycle {cycle}: {outcome}', flush=True)
            else:
                delays.append(got - (matched if matched is not None else got))
                time.sleep(random.uniform(0.0, 0.5))
            reader.send_signal(signal.SIGKILL)
            reader.wait()
            lines.close()
            time.sleep(random.uniform(0.0, 0.3))
    finally:
        writer.send_signal(signal.SIGINT)
        try:
            writer.wait(10)
        except subprocess.TimeoutExpired:
            writer.kill()
    median = f'{statistics.median(delays):.3f} s' if delays else 'none'
    print(
        f'depth {args.depth}, {"UDPv4" if args.udp else "default transports"}: '
        f'{len(failures)} of {args.cycles} restarts matched and got nothing {failures} '
        f'({len(unmatched)} not matched either: {unmatched}); median match to first message '
        f'{median}' + (f'; after a new publisher: {renewed}' if args.renew else '')
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
