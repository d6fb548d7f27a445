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


def test_only_a_state_that_would_wait_for_the_tick_may_be_deferred():
    """``defers``: a state commanded on arrival is judged at once.

    One that waits for the tick may stay unjudged until then (the node keeps the newest).
    """
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'})
    arm = Arm()
    assert not runtime.defers(arm.t)  # waiting: every state is judged (the start's)
    outputs, now = feed(runtime, arm, 5, 0.0)  # each state commanded: a tick after each
    assert outputs and runtime.phase == Phase.RUNNING
    newest = runtime.intake.newest.stamp
    assert not runtime.defers(newest + 1e-3)  # an arm at the rate: answered on arrival
    runtime.on_joint_state(**{**arm.state(), 'stamp': newest + 1e-3}, now_ros=arm.t, now=now)
    newest = runtime.intake.newest.stamp
    assert runtime.defers(newest + 2.5e-4)  # faster than the rate, no tick since: it may wait
    runtime.on_tick(now + 5e-4)  # a tick with nothing new: the next state is due at once
    assert not runtime.defers(newest + 2.5e-4)
    runtime.superseded()
    assert ('samples_superseded', '1') in runtime.status()[2]


def test_deferring_all_but_the_newest_state_between_ticks_keeps_the_rate():
    """A 20 kHz stream, deferred as the node defers it: the law runs at rate_hz, on the newest."""
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'})
    arm, now, deferred, judged, commands = Arm(), 0.0, None, 0, 0
    for k in range(4000):  # 0.2 s at 20 kHz, a tick every ms
        now += 5e-5
        arm.t += 5e-5
        state = arm.state()
        if runtime.defers(state['stamp']):
            deferred = state
        else:
            deferred, judged = None, judged + 1
            commands += len(runtime.on_joint_state(**state, now_ros=arm.t, now=now))
        if k % 20 == 19:
            if deferred is not None:
                judged += 1
                commands += len(runtime.on_joint_state(**deferred, now_ros=arm.t, now=now))
                deferred = None
            commands += len(runtime.on_tick(now))
    assert runtime.phase == Phase.RUNNING and runtime.counts.stops == 0
    assert 190 <= commands <= 230, commands  # about one a ms (the rate), not one a state
    assert judged <= 2 * commands, (judged, commands)  # the rest were never judged


def test_ticks_are_needed_except_while_the_arm_paces_the_loop():
    """``ticks_needed``: False only while each command answers a spaced state on arrival."""
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'}, feedback_timeout=0.05)
    arm = Arm()
    assert runtime.ticks_needed  # waiting for the first state: the tick starts the law
    now = 0.0
    for _ in range(5):  # an arm at the rate, no tick: each state answered on arrival
        now += 1e-3
        arm.step()
        assert runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
    assert runtime.phase == Phase.RUNNING and not runtime.ticks_needed
    # a state 0.25 ms after the last: it waits for a tick, which must come
    early = {**arm.state(), 'stamp': arm.t + 2.5e-4}
    assert runtime.on_joint_state(**early, now_ros=arm.t, now=now) == []
    assert runtime.ticks_needed
    assert runtime.on_tick(now + 5e-4)  # the tick commands it
    assert runtime.ticks_needed  # commanded at a tick: the arm does not pace the loop
    arm.t += 2e-3  # a period after the early state
    now += 2e-3
    assert runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
    assert not runtime.ticks_needed  # spaced again
    # a stop: the ticks repeat its zeros and start the resume
    assert runtime.on_watchdog(now + 0.1, 0.01)[0].stop
    assert runtime.phase == Phase.STOPPED and runtime.ticks_needed


def test_the_feedback_deadline_is_the_last_accepted_arrival_plus_the_timeout_while_commanding():
    runtime = make(feedback_timeout=0.05)
    assert runtime.feedback_deadline() is None  # not commanding yet
    _, now = feed(runtime, Arm(), 10, 0.0)
    assert runtime.feedback_deadline() == now + 0.05
    assert runtime.on_watchdog(now + 0.049, 0.01) == []  # before it: nothing
    assert runtime.on_watchdog(now + 0.051, 0.01)[0].stop  # after it: the stop
    assert runtime.feedback_deadline() is None


def test_zero_stamps_on_a_wall_clock_are_explained_once_with_what_to_set():
    """A lockstep simulation's states (stamped from sim time 0) to a wall-clock controller."""
    runtime = make()
    state = {**Arm().state(), 'stamp': 0.0}
    for _ in range(3):
        assert runtime.on_joint_state(**state, now_ros=1.7e9, now=0.0) == []
    warnings = [text for level, text in runtime.take_events() if level == 'warn']
    assert len(warnings) == 1 and 'use_sim_time: true' in warnings[0], warnings
    assert runtime.counts.rejected['stamp zero'] == 3


def test_a_ros_time_jump_back_stops_and_resumes_from_the_states_of_the_new_clock():
    """A simulation restarted: its stamps begin again near 0, older than every one used."""
    runtime = make(stop_hold_time=0.02, start_blend_time=0.2)
    arm = Arm()
    _, now = feed(runtime, arm, 50, 0.0)
    stop = runtime.on_time_jump(now, -(arm.t - 0.001))
    assert stop and stop[0].stop and runtime.phase == Phase.STOPPED
    assert 'ROS time jumped back' in runtime.stop_reason
    restarted = Arm()
    restarted.t = 0.001  # the new simulation's clock
    outputs, _ = feed(runtime, restarted, 100, now)
    assert runtime.phase == Phase.RUNNING and any(not o.stop for o in outputs)
    assert runtime.counts.rejected['stamp backwards'] == 0


def test_a_ros_time_jump_back_after_a_stop_lets_the_new_clocks_states_start_the_law():
    """The simulation died (a stop) and restarted: its states come before its /clock's jump.

    Without the jump's reset no tick came (the ticks' ROS clock went back), and no state was
    spaced from the last command (stamped on the old clock): a lockstep arm waited for ever.
    """
    runtime = make(feedback_timeout=0.05, stop_hold_time=0.02)
    arm = Arm()
    _, now = feed(runtime, arm, 50, 0.0)
    arm.step()  # commanded on arrival, and no tick since (the ROS clock stops with the arm)
    assert runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now + 0.001)
    assert runtime.on_watchdog(now + 0.06, 0.01)[0].stop  # the arm died
    restarted = Arm()
    restarted.t = 0.001
    now += 0.2  # after the hold
    assert runtime.on_joint_state(**restarted.state(), now_ros=0.001, now=now) == []
    assert runtime.on_time_jump(now, -(arm.t - 0.001)) == []  # its /clock: back to 0.001 s
    restarted.step()
    started = runtime.on_joint_state(**restarted.state(), now_ros=0.002, now=now + 0.001)
    assert started and not started[0].stop and runtime.phase == Phase.RUNNING
