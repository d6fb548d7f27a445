# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Benchmark: recorder throughput without drops, and bag reading speed.

For each load (topics × rate), a publisher in this process sends JointState messages
(2 joints, 1 kHz and up per topic) to a real ``recorder`` process over FastDDS for a few
seconds; the bag is then read back and its message count compared with what was sent.
Then the bag reader's speed (messages/s, with and without CDR decoding) is measured.
Run with ``make bench`` (after the step benchmark) or ``.venv/bin/python benchmarks/bench_bags.py``.
"""

from __future__ import annotations

import os
import signal
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import rclpy
import rclpy.executors
import rclpy.node
from rclpy.context import Context
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from ftde_control.processes import find_executable
from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.domains import claim_domain_id
from ftde_msgs_py.qos import RECORDER_QOS

LOADS = [(1, 1000), (5, 1000), (1, 5000), (5, 2000), (5, 4000)]  # (topics, messages/s per topic)
SECONDS = 3.0


def record_load(folder: Path, topics: int, rate: float) -> tuple:
    claim = claim_domain_id()  # no other ftde run (a test, a demo) shares the domain
    domain = claim.domain_id
    names = [f'/bench{i}' for i in range(topics)]
    bag = folder / f'load_{topics}x{int(rate)}'
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain)}
    recorder = subprocess.Popen(
        [
            find_executable('ftde_control', 'recorder'),
            '--ros-args',
            '-p',
            f'output:={bag}',
            '-p',
            'topics:=[' + ','.join(f'"{n}"' for n in names) + ']',
        ],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.node.Node('bench_publisher', context=context)
    publishers = [node.create_publisher(JointState, name, RECORDER_QOS) for name in names]
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    matched = set()
    while len(matched) < topics:  # the recorder announces each topic it has subscribed to
        line = recorder.stdout.readline()
        if line.startswith('recorder matched'):
            matched.add(line.split()[-1])
    settle = time.monotonic() + 0.5
    while time.monotonic() < settle:
        executor.spin_once(timeout_sec=0.05)
    sent, period = 0, 1.0 / rate
    start = time.monotonic()
    tick = 0
    while True:
        due = start + tick * period
        now = time.monotonic()
        if now - start >= SECONDS:
            break
        if due > now:
            time.sleep(due - now)
        message = joint_state_msg(
            ['joint1', 'joint2'],
            [tick * 1e-3, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            seconds_to_time(tick * period),
        )
        for publisher in publishers:
            publisher.publish(message)
            sent += 1
        tick += 1
    achieved = sent / (time.monotonic() - start)
    time.sleep(1.0)
    recorder.send_signal(signal.SIGINT)
    recorder.communicate(timeout=30)
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    claim.release()
    recorded = sum(1 for _ in read_messages(bag))
    return sent, recorded, achieved, bag


def read_speed(bag: Path, repeats: int = 3) -> tuple:
    raw, decoded = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        count = sum(1 for _ in read_messages(bag))
        raw.append(count / (time.perf_counter() - start))
        start = time.perf_counter()
        for _topic, _type, _time, data in read_messages(bag):
            deserialize_message(data, JointState)
        decoded.append(count / (time.perf_counter() - start))
    return statistics.median(raw), statistics.median(decoded), count


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        print(f'recorder over FastDDS, {SECONDS:g} s per load, JointState with 2 joints')
        print(
            f'{"topics":>6} {"rate/topic":>10} {"sent msg/s":>11} {"sent":>7} '
            f'{"recorded":>9} {"dropped":>8}'
        )
        largest = None
        for topics, rate in LOADS:
            sent, recorded, achieved, bag = record_load(Path(folder), topics, rate)
            print(
                f'{topics:>6} {rate:>10.0f} {achieved:>11.0f} {sent:>7} {recorded:>9} '
                f'{sent - recorded:>8}'
            )
            largest = bag
        raw, decoded, count = read_speed(largest)
        print()
        print(
            f'reading {count} messages: {raw:,.0f} msg/s raw, {decoded:,.0f} msg/s decoded '
            '(median of 3)'
        )


if __name__ == '__main__':
    main()
