# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""SafeStop: the phases, a stop's zero torque at once and held, the resume after it.

The tests moved from test_runtime.py drive it through ControllerRuntime; the direct tests
below construct the stage alone.
"""

import math

import numpy as np
import pytest
from arms import DT, Arm, feed, make

from ftde_control.runtime import ERROR, OK, Phase, SafeStop


@pytest.mark.parametrize(
    'bad, reason',
    [
        (dict(stamp=0.0), 'stamp zero'),
        (dict(same_stamp=True, jump=1e-4), 'stamp repeated'),  # another state, same stamp
        (dict(stamp_shift=-0.5), 'stamp backwards'),
        (dict(stamp_shift=100.0), 'stamp in the future'),
        (dict(jump=1.0), 'position jump'),
        (dict(nan=True), 'not finite'),
        (dict(names=['joint2', 'joint2']), 'duplicated joint'),
        (dict(short=True), 'wrong length'),
    ],
)
def test_a_refused_sample_while_commanding_stops_safely_and_the_law_resumes(bad, reason):
    runtime = make(stop_hold_time=0.05, start_blend_time=0.2)
    arm = Arm()
    outputs, now = feed(runtime, arm, 200, 0.0)
    if not bad.get('same_stamp'):
        arm.step()
    state = arm.state()
    if 'stamp' in bad:
        state['stamp'] = bad['stamp']
    if bad.get('same_stamp'):
        state['stamp'] = arm.t
    state['stamp'] += bad.get('stamp_shift', 0.0)
    if 'jump' in bad:
        state['positions'] = (arm.q + bad['jump']).tolist()
    if bad.get('nan'):
        state['positions'] = [math.nan, 0.0]
    if 'names' in bad:
        state['names'] = bad['names']
    if bad.get('short'):
        state['positions'] = [0.1]
    stop = runtime.on_joint_state(**state, now_ros=arm.t, now=now)
    assert [o.stop for o in stop] == [True] and np.all(stop[0].torque == 0.0)
    level, message, values = runtime.status()
    assert level == ERROR and reason in message, message
    assert dict(values)[f'rejected: {reason}'] == '1'
    assert [text for level, text in runtime.take_events() if level == 'error'] == [
        f'safe stop: joint state refused ({runtime.intake.last_refusal}); zero torque sent, '
        'not commanding'
    ]
    arm.torque = np.zeros(2)
    during, now = feed(runtime, arm, 40, now)  # the hold: zero torque at every tick
    assert during and all(o.stop and np.all(o.torque == 0.0) for o in during)
    after, now = feed(runtime, arm, 400, now)
    commands = [o for o in after if not o.stop]
    assert commands and runtime.phase == Phase.RUNNING
    # resumed from the measured pose, without a torque spike
    np.testing.assert_allclose(commands[0].state['error'], 0.0, atol=1e-9)
    assert np.abs(commands[0].torque).max() < 5.0
    assert runtime.take_events().count(('error', '')) == 0


def test_feedback_loss_stops_within_the_timeout_on_the_steady_clock():
    runtime = make(feedback_timeout=0.05, stop_hold_time=0.1)
    arm = Arm()
    _, now = feed(runtime, arm, 100, 0.0)
    assert runtime.on_watchdog(now + 0.049, 0.01) == []
    stop = runtime.on_watchdog(now + 0.051, 0.01)  # a simulation's clock stopped: no ticks
    assert len(stop) == 1 and stop[0].stop and np.all(stop[0].torque == 0.0)
    assert runtime.status()[0] == ERROR and 'feedback lost' in runtime.status()[1]
    repeats = [runtime.on_watchdog(now + 0.051 + 0.01 * k, 0.01) for k in range(1, 20)]
    assert sum(len(r) for r in repeats) == 9  # every watchdog period until the hold ends
    assert runtime.on_tick(now + 0.3) == []  # then silence: the driver holds the zero


def test_deactivate_sends_zero_and_shutdown_only_if_commanding():
    runtime = make()
    arm = Arm()
    feed(runtime, arm, 5, 0.0)
    out = runtime.deactivate(1.0)
    assert len(out) == 1 and out[0].stop and np.all(out[0].torque == 0.0)
    assert runtime.phase == Phase.INACTIVE and runtime.status()[0] == OK
    assert feed(runtime, arm, 5, 2.0)[0] == []  # after the hold: silence, whatever comes
    assert runtime.shutdown(3.0, 'signal') == []  # nothing was commanded since the zero
    runtime.activate(4.0)
    feed(runtime, arm, 5, 4.0)
    assert runtime.shutdown(5.0, 'signal')[0].stop


# -- SafeStop alone ----------------------------------------------------------------------------
def test_safe_stop_phases_from_inactive_through_a_stop_and_a_deactivation():
    stop = SafeStop(stop_hold_time=0.05)
    assert stop.phase == Phase.INACTIVE and stop.reason == '' and stop.count == 0
    stop.activate()
    assert stop.phase == Phase.WAITING and not stop.holding(0.0)
    assert not stop.fault('feedback lost', 1.0)  # not running: nothing to stop
    assert stop.phase == Phase.WAITING and stop.count == 0 and stop.reason == ''
    stop.phase = Phase.RUNNING  # the law started (ControllerRuntime sets it)
    assert stop.fault('feedback lost', 1.0)
    assert stop.phase == Phase.STOPPED and stop.reason == 'feedback lost' and stop.count == 1
    assert not stop.fault('law error', 1.01)  # stopped already: reported once
    assert stop.reason == 'feedback lost' and stop.count == 1
    assert stop.holding(1.0) and stop.holding(1.0499) and not stop.holding(1.05)
    stop.phase = Phase.RUNNING  # resumed after the hold
    stop.deactivate('deactivated', 2.0)  # from any phase
    assert stop.phase == Phase.INACTIVE and stop.reason == 'deactivated' and stop.count == 2
    assert stop.holding(2.01)
    stop.activate()  # an activation ends the hold at once
    assert stop.phase == Phase.WAITING and not stop.holding(2.01)


def test_safe_stop_repeats_its_zero_at_most_once_per_half_watchdog_period():
    stop = SafeStop(stop_hold_time=0.1)
    stop.activate()
    stop.phase = Phase.RUNNING
    stop.fault('torque not finite', 10.0)  # its zero went out at 10.0
    assert not stop.repeat_due(10.0, 0.01)
    assert not stop.repeat_due(10.0049, 0.01)
    assert stop.repeat_due(10.005, 0.01)
    assert not stop.repeat_due(10.006, 0.01)  # a control tick sent one just now
    assert stop.repeat_due(10.011, 0.01)
    # the control timer's ticks (interval 0) repeat it at every tick
    assert all(stop.repeat_due(10.011 + k * DT, 0.0) for k in range(1, 5))


def test_safe_stop_hold_time_taken_at_the_next_stop():
    stop = SafeStop(stop_hold_time=0.05)
    stop.activate()
    stop.phase = Phase.RUNNING
    stop.stop_hold_time = 1.0  # a runtime change (ControllerRuntime.reconfigure)
    stop.fault('law error', 5.0)
    assert stop.holding(5.9) and not stop.holding(6.0)
