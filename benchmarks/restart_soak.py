# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Kill and restart a realtime arm under one controller, again and again: does each restart track.

One ``controller`` (FT-TDE-OB, ``use_measured_effort``, the effort check on) and a series of
``arm_sim`` processes in realtime mode at 500 Hz (their own clock, like a driver), started one
after the other: each runs until the controller tracks it (its ``~/state`` error within
``--tolerance`` rad over 0.5 s) or ``--give-up`` s pass, then is killed with SIGKILL, and the
next starts at once, while the dead one's DDS participant is still within its lease. This is
the restart of ``test/test_faults.py``, repeated often enough to bring out a fault seen there in
1 restart of 64: the restarted arm never got a command (README, Safety).

Printed per restart: seconds to tracking (or ``never``), to the first torque the arm applied
(arm_sim reports it as the effort), safe stops for unapplied commands, renewals of the command
writer. At the end: how many restarts never tracked, and the median
time to tracking. ``--json FILE`` writes them.

Run: ``.venv/bin/python benchmarks/restart_soak.py [--restarts N] [--domain D]``
(about 5 s per restart on a 2-core VM).
"""

from __future__ import annotations

import argparse
import bisect
import json
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import List, Optional

import numpy as np
import rclpy
import rclpy.node
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.processes import pick_domain_id
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import CONTROLLER_STATE_QOS, FEEDBACK_QOS
from ftde_msgs_py.topics import CONTROLLER_STATE_RESOLVED, JOINT_STATES
from ftde_sim.bench.processes import NodeProcess

CONTROLLER = [
    'law:=ft_tde_ob',
    'inertia_bar:=[7.5, 0.0, 0.0, 6.5]',  # the analytic paper arm's (ftde_sim.demo)
    'effort_limits:=[1500.0, 1500.0]',
    'reference.type:=sine',
    'use_measured_effort:=true',
    'feedback_timeout:=0.1',
    'stop_hold_time:=0.3',
    'start_blend_time:=0.5',
]
ARM = [
    'backend:=analytic',
    'mode:=realtime',
    'rate_hz:=500.0',
    'wait_for_subscribers:=0',
    'disturbance:=false',
    'effort_limit:=3000.0',
]
UNAPPLIED = 'the arm does not apply the commands'
RENEWED = 'new DDS writer'


class StateWatcher:
    """The controller's ``~/state`` (its stamps and errors), and when the arm applied a torque."""

    def __init__(self, context) -> None:
        self.node = rclpy.node.Node('restart_soak', context=context)
        self.errors: List[tuple] = []  # (stamp s, worst joint's |error| rad, arrival s)
        self.applied: List[float] = []  # arrival s of each arm state with a nonzero effort
        self.node.create_subscription(
            Float64MultiArray, CONTROLLER_STATE_RESOLVED, self._on_state, CONTROLLER_STATE_QOS
        )
        # arm_sim reports the torque it applies as the effort
        self.node.create_subscription(JointState, JOINT_STATES, self._on_arm_state, FEEDBACK_QOS)
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)

    def _on_state(self, msg: Float64MultiArray) -> None:
        stamp, values = CONTROLLER_STATE_LAYOUT.split(msg)
        self.errors.append((stamp, float(np.max(np.abs(values['error']))), time.monotonic()))

    def _on_arm_state(self, msg: JointState) -> None:
        if any(msg.effort):
            self.applied.append(time.monotonic())

    def first_applied_since(self, since: float) -> Optional[float]:
        """Arrival (steady s) of the first arm state after ``since`` that shows a torque applied."""
        first = bisect.bisect_left(self.applied, since)
        return self.applied[first] if first < len(self.applied) else None

    def tracking_since(self, since: float, tolerance: float) -> bool:
        """Whether the states that came after ``since`` (steady s) end in 0.5 s within tolerance."""
        recent = [(s, e) for s, e, arrived in self.errors[-400:] if arrived >= since]
        if not recent or recent[-1][0] - recent[0][0] < 0.5:
            return False
        last = recent[-1][0]
        return all(e < tolerance for s, e in recent if s >= last - 0.5)

    def spin(self, seconds: float, until) -> bool:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if until():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return until()


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--restarts', type=int, default=30)
    parser.add_argument('--domain', type=int, help='default: a free one')
    parser.add_argument('--tolerance', type=float, default=0.05, help='rad')
    parser.add_argument('--give-up', type=float, default=15.0, help='s per restart')
    parser.add_argument(
        '--kill-after',
        type=float,
        help='kill each arm at a random time up to this many s after the first torque it '
        'applies (or after --give-up), without waiting for tracking: restarts as often as '
        'a plain-rclpy reproduction of the fault had them',
    )
    parser.add_argument('--json', type=Path)
    parser.add_argument('--logs', type=Path, help='folder for the node logs; default: a temp one')
    args = parser.parse_args(argv)
    claim = None
    if args.domain is None:
        claim = pick_domain_id()
        domain = claim.domain_id
    else:
        domain = args.domain
    logs = args.logs or Path(tempfile.mkdtemp(prefix='restart_soak_'))
    logs.mkdir(parents=True, exist_ok=True)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    watcher = StateWatcher(context)
    controller_log = logs / 'controller.log'
    controller = NodeProcess('ftde_control', 'controller', domain, controller_log, CONTROLLER).proc
    rows = []
    arm = None
    try:
        for k in range(args.restarts):
            log_before = controller_log.read_text(errors='replace')
            started = time.monotonic()
            arm = NodeProcess('ftde_sim', 'arm_sim', domain, logs / f'arm_{k}.log', ARM).proc
            if args.kill_after is None:
                tracked = watcher.spin(
                    args.give_up, lambda: watcher.tracking_since(started, args.tolerance)
                )
                time.sleep(random.uniform(0.0, 0.5))  # killed at a random point of its run
            else:  # killed soon after the first torque it applies, tracking or not
                tracked = False
                watcher.spin(args.give_up, lambda: watcher.first_applied_since(started) is not None)
                watcher.spin(random.uniform(0.0, args.kill_after), lambda: False)
            took = time.monotonic() - started
            applied = watcher.first_applied_since(started)
            arm.send_signal(signal.SIGKILL)
            arm.wait(10)
            watcher.spin(0.5, lambda: False)  # the controller's stop for the lost feedback
            new_lines = controller_log.read_text(errors='replace')[len(log_before) :]
            row = {
                'restart': k,
                'tracked_after_s': round(took, 3) if tracked else None,
                'applied_after_s': None if applied is None else round(applied - started, 3),
                'unapplied_stops': new_lines.count(UNAPPLIED),
                'renewals': new_lines.count(RENEWED),
            }
            rows.append(row)
            print(
                f'restart {k}: tracking after '
                f'{"never" if not tracked else f"{took:.2f} s"}, first torque applied after '
                f'{"never" if applied is None else f"{applied - started:.2f} s"}, '
                f'{row["unapplied_stops"]} unapplied stops, {row["renewals"]} renewals',
                flush=True,
            )
    finally:
        if arm is not None and arm.poll() is None:
            arm.kill()
        controller.send_signal(signal.SIGINT)
        try:
            controller.wait(20)
        except subprocess.TimeoutExpired:
            controller.kill()
        watcher.node.destroy_node()
        rclpy.shutdown(context=context)
        if claim is not None:
            claim.release()
    times = [r['tracked_after_s'] for r in rows if r['tracked_after_s'] is not None]
    applied_times = [r['applied_after_s'] for r in rows if r['applied_after_s'] is not None]
    summary = {
        'restarts': len(rows),
        'never_tracked': None  # not waited for
        if args.kill_after is not None
        else sum(r['tracked_after_s'] is None for r in rows),
        'never_applied': sum(r['applied_after_s'] is None for r in rows),
        'median_applied_after_s': statistics.median(applied_times) if applied_times else None,
        'median_tracked_after_s': statistics.median(times) if times else None,
        'with_unapplied_stops': sum(r['unapplied_stops'] > 0 for r in rows),
        'with_renewals': sum(r['renewals'] > 0 for r in rows),
        'controller_exit': controller.returncode,
        'controller_errors': sum(
            controller_log.read_text(errors='replace').count(text)
            for text in ('callback failed', 'Traceback')
        ),
        'logs': str(logs),
    }
    print(json.dumps(summary))
    if args.json is not None:
        args.json.write_text(json.dumps({'summary': summary, 'restarts': rows}, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
