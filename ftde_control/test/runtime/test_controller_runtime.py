# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ControllerRuntime's wiring: when a sample is due, and the order of the stages."""

import numpy as np
from arms import Arm, feed, make, torques

from ftde_control.runtime import Phase


def test_a_state_after_a_stall_longer_than_the_timeout_stops_instead_of_stepping_the_law():
    # the controller's process stalled (no tick, no watchdog) while the arm ran on under the
    # held torque: the first state after the stall finds the gap, as the watchdog would have
    runtime = make(feedback_timeout=0.05, stop_hold_time=0.1, start_blend_time=0.2)
    arm = Arm()
    _, now = feed(runtime, arm, 100, 0.0)
    for _ in range(300):  # 0.3 s of the arm under its last torque, unseen
        arm.step()
    stop = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now + 0.3)
    assert len(stop) == 1 and stop[0].stop and np.all(stop[0].torque == 0.0)
    assert runtime.phase == Phase.STOPPED and 'feedback lost' in runtime.status()[1]
    assert 'no accepted joint state for 0.300 s' in runtime.stop_reason
    # after the hold it resumes from the arm's pose, with no torque step
    arm.torque = np.zeros(2)
    resumed, _ = feed(runtime, arm, 400, now + 0.3)
    torque = torques(resumed)
    assert len(torque) and not any(o.stop for o in resumed[-300:])
    assert np.abs(torque[0]).max() < 0.2 * np.abs(torque).max()


def _answered(runtime, arm, period, seconds, tick_period=None):
    """Feed ``arm``'s states every ``period`` s (ticks every ``tick_period`` s, or none).

    Returns how many states were answered on arrival, and how many commands there were.
    """
    now, next_tick = 0.0, 0.0
    on_arrival = commands = 0
    for _ in range(int(round(seconds / period))):
        now += period
        arm.t += period
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        on_arrival += bool(out)
        commands += len(out)
        while tick_period is not None and next_tick <= now:
            commands += len(runtime.on_tick(next_tick))
            next_tick += tick_period
    return on_arrival, commands


def test_an_arm_no_faster_than_the_rate_is_answered_on_arrival_without_ticks():
    """States at 500 Hz, the controller at 1 kHz, its ticks late or drifting (here: none).

    Each state is answered when it arrives: waiting for the next tick cost up to a period.
    """
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'})
    on_arrival, _ = _answered(runtime, Arm(), 2e-3, 0.2)
    assert on_arrival == 100


def test_an_arm_faster_than_the_rate_is_still_decimated_to_it():
    """States at 4 kHz: the law runs at ``rate_hz`` (1 kHz), at the ticks."""
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'})
    _, commands = _answered(runtime, Arm(), 2.5e-4, 0.2, tick_period=1e-3)
    assert abs(commands - 200) <= 2  # a tick every ms, and the first state at once


def test_the_state_that_ends_a_stall_starts_no_resume_by_itself():
    runtime = make(feedback_timeout=0.05, stop_hold_time=0.02)
    arm = Arm()
    _, now = feed(runtime, arm, 100, 0.0)
    for _ in range(100):  # 0.1 s of the arm, unseen
        arm.step()
    stop = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now + 0.1)
    assert stop and stop[0].stop and runtime.phase == Phase.STOPPED
    # the hold is over and no state came since: nothing to resume from
    assert runtime.on_tick(now + 0.121) == []
    assert runtime.phase == Phase.STOPPED
