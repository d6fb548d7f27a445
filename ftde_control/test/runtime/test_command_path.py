# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""CommandPathCheck: whether the commands reach the arm; the bound and writer renewals.

The tests moved from test_runtime.py drive it through ControllerRuntime; the direct tests
below construct the stage alone.
"""

import numpy as np
from arms import DT, JOINTS, ReportingArm, feed_reporting, make, torques

from ftde_control.runtime import OK, CommandPathCheck, Phase


def test_an_arm_that_applies_and_reports_the_commands_runs_without_a_stop():
    runtime = make(use_measured_effort=True, **{'reference.type': 'sine'})
    arm = ReportingArm()
    outputs, _ = feed_reporting(runtime, arm, 3000, 0.0)
    assert len(outputs) == 3000 and not any(o.stop for o in outputs)
    assert np.abs(torques(outputs)).max() > 0.05 * 300.0  # beyond the tolerance: checked


def test_commands_that_do_not_reach_the_arm_stop_it_safely_and_say_why():
    """The arm reports zero effort while the controller commands: a command path down.

    Seen over DDS: a restarted arm_sim that never received the commands while the controller's
    torque sat at its 1500 N m limit, with diagnostics "OK tracking".
    """
    runtime = make(
        use_measured_effort=True,
        stop_hold_time=0.05,
        start_blend_time=0.2,
        **{'reference.type': 'sine'},
    )
    arm = ReportingArm(applies=False)
    outputs, now = feed_reporting(runtime, arm, 2000, 0.0)
    stopped = [o.stop for o in outputs]
    starts = [i for i in range(1, len(outputs)) if stopped[i - 1] and not stopped[i]]
    stops = [i for i in range(1, len(outputs)) if stopped[i] and not stopped[i - 1]]
    errors = [text for level, text in runtime.take_events() if level == 'error']
    assert errors and all('the arm does not apply the commands' in text for text in errors)
    assert len(errors) == len(stops) >= 5, (len(errors), len(stops))
    # each try commands until its torque leaves the 15 N m tolerance, then 0.05 s more (at
    # 1 kHz); then zero torque for the hold, and a fresh start from the pose
    tries = [stop - start for start, stop in zip([0] + starts, stops)]
    assert max(tries) <= 200, tries
    assert all(np.all(o.torque == 0.0) for o in outputs if o.stop)


def _renewals(runtime, arm, steps, now):
    """Feed ``steps`` samples one at a time; return the stop count at each renewal request.

    Each request must come with the stop's zero torque, in the same call's outputs (the node
    publishes those on both writers).
    """
    asked = []
    for _ in range(steps):
        outputs, now = feed_reporting(runtime, arm, 1, now)
        if runtime.take_command_writer_renewal():
            assert outputs and outputs[0].stop and not np.any(outputs[0].torque), outputs
            asked.append(runtime.counts.stops)
    return asked, now


def test_starts_of_which_nothing_reached_the_arm_ask_for_a_new_command_writer_backing_off():
    """A request at the 1st, 4th, 16th, ... such start in a row, not at every one.

    Over DDS a restarted arm_sim was seen to get nothing, start after start, from a command
    writer that DDS reported matched with it; a new writer delivers.
    """
    runtime = make(
        use_measured_effort=True,
        stop_hold_time=0.05,
        start_blend_time=0.2,
        **{'reference.type': 'sine'},
    )
    arm = ReportingArm(applies=False)
    asked, now = _renewals(runtime, arm, 5000, 0.0)
    stops = runtime.counts.stops
    assert stops >= 16 and asked == [1, 4, 16], (asked, stops)
    # the arm applies the commands again: no request while it does; a later fault asks again
    arm.applies = True
    asked, now = _renewals(runtime, arm, 2000, now)
    assert asked == [] and runtime.phase == Phase.RUNNING
    arm.applies = False
    arm.torque = np.zeros(2)
    stops = runtime.counts.stops
    asked, now = _renewals(runtime, arm, 300, now)
    # the stop of the start that had worked asks nothing; the next, of which the arm applies
    # nothing, asks
    assert asked and asked[0] == stops + 2, (asked, stops)
    # and so does the first such start after a deactivation and activation
    runtime.deactivate(now)
    runtime.activate(now)
    stops = runtime.counts.stops
    asked, now = _renewals(runtime, arm, 300, now)
    assert asked and asked[0] == stops + 1, (asked, stops)


def test_a_fault_after_commands_were_applied_asks_for_no_new_writer():
    """A path that worked in this start is no writer that never delivered: the stop alone."""
    runtime = make(use_measured_effort=True, stop_hold_time=10.0, **{'reference.type': 'sine'})
    arm = ReportingArm()
    _, now = feed_reporting(runtime, arm, 1000, 0.0)
    arm.applies = False  # the arm goes on reporting the last torque it applied
    asked, now = _renewals(runtime, arm, 1000, now)
    assert runtime.phase == Phase.STOPPED, runtime.status()
    assert 'the arm does not apply the commands' in runtime.stop_reason
    assert asked == []


def test_without_the_check_such_commands_wind_up_to_the_limits():
    runtime = make(
        use_measured_effort=True, effort_mismatch_timeout=0.0, **{'reference.type': 'sine'}
    )
    arm = ReportingArm(applies=False)
    outputs, _ = feed_reporting(runtime, arm, 2000, 0.0)
    assert not any(o.stop for o in outputs)
    at_limit = np.abs(torques(outputs)).max(axis=1) >= 300.0
    assert at_limit[-1000:].all()  # for ever at the limit, "OK tracking"
    assert runtime.status()[:2] == (OK, 'tracking')


def _first_applied_torque(runtime, path_up_after):
    """Start against an arm whose command path comes up ``path_up_after`` steps late.

    Returns the torque the arm gets first (N m), and the runtime's outputs.
    """
    arm = ReportingArm(applies=False)
    outputs, now = feed_reporting(runtime, arm, path_up_after, 0.0)
    arm.applies = True
    later, _ = feed_reporting(runtime, arm, 1000, now)
    return np.abs(later[0].torque).max(), outputs + later


def test_a_command_path_that_comes_up_late_gets_no_torque_risen_meanwhile():
    """Until the arm reports a command applied, the torque stays within twice the tolerance.

    Seen over DDS: a restarted arm whose command reader was matched 80 ms after its states
    reached the controller got 1100 N m at once (limit 1500), its controller having raised the
    torque for an arm that did not move. The tolerance here is 0.05 of 300 N m.
    """
    values = dict(use_measured_effort=True, start_blend_time=0.2, **{'reference.type': 'sine'})
    first, outputs = _first_applied_torque(make(**values), path_up_after=80)
    assert first <= 2.0 * 0.05 * 300.0 + 1e-9, first
    assert not any(o.stop for o in outputs)
    # once the arm applies them, the bound is gone: the sine takes more than it
    assert np.abs(torques(outputs[-500:])).max() > 2.0 * 0.05 * 300.0
    # without the check (and so without the bound) the arm gets the torque risen meanwhile
    unchecked, _ = _first_applied_torque(make(**values, effort_mismatch_timeout=0.0), 80)
    assert unchecked > 3.0 * first, (unchecked, first)


# -- CommandPathCheck alone --------------------------------------------------------------------
LIMITS = np.array([300.0, 300.0])  # N m: a tolerance of 15 N m (0.05), a bound of 30 N m


def check_of(limits=LIMITS, use_measured_effort=True, timeout=0.05):
    return CommandPathCheck(JOINTS, limits, use_measured_effort, timeout, 0.05)


def unapplied_start(check, now, torque=(20.0, 0.0)):
    """Start, send ``torque`` at 1 kHz to an arm that reports zero; returns (fault, now)."""
    check.start(now)
    for _ in range(1000):
        now += DT
        fault = check.check(np.zeros(2), now)
        if fault is not None:
            return fault, now
        check.sent(np.array(torque), now)
    raise AssertionError('no fault in 1 s')


def test_command_path_bounds_the_torque_until_the_arm_is_seen_to_apply_a_command():
    check = check_of()
    assert check.bound is None  # before any start
    check.start(0.0)
    np.testing.assert_allclose(check.bound, [30.0, 30.0])  # twice the tolerance
    assert check.check(np.zeros(2), DT) is None  # zero reported, zero in force: no news
    check.sent(np.array([20.0, 0.0]), DT)
    assert check.check(np.array([5.0, 0.0]), 2 * DT) is None  # within the tolerance of zero
    assert check.bound is not None
    assert check.check(np.array([20.0, 0.0]), 3 * DT) is None  # the torque sent, applied
    assert check.bound is None
    # an arm that reports no effort: nothing to judge, and no bound
    check.start(1.0)
    assert check.check(None, 1.0 + DT) is None and check.bound is None


def test_command_path_without_measured_effort_or_limits_or_timeout_checks_nothing():
    for check in (
        check_of(use_measured_effort=False),
        check_of(limits=None),
        check_of(timeout=0.0),
    ):
        check.start(0.0)
        assert check.bound is None
        fault = None
        for k in range(1, 300):
            check.sent(np.array([200.0, 0.0]), k * DT)
            fault = fault or check.check(np.zeros(2), k * DT)
        assert fault is None and not check.take_renewal()


def test_command_path_asks_for_a_new_writer_at_the_1st_4th_16th_start_in_a_row():
    check = check_of()
    now, asked = 0.0, []
    for start in range(1, 21):
        fault, now = unapplied_start(check, now)
        assert fault.startswith('the arm does not apply the commands: joint1 reports 0 N m')
        if check.take_renewal():
            asked.append(start)
        assert not check.take_renewal()  # once per request
    assert asked == [1, 4, 16]


def test_command_path_counts_again_after_an_applied_command_or_an_activation():
    check = check_of()
    now = 0.0
    for _ in range(2):
        _, now = unapplied_start(check, now)
    assert check.take_renewal()  # the first start in a row asked
    _, now = unapplied_start(check, now)  # the third: no request
    assert not check.take_renewal()
    # a start the arm applied a command of: the count starts afresh
    check.start(now)
    check.sent(np.array([20.0, 0.0]), now + DT)
    assert check.check(np.array([20.0, 0.0]), now + 2 * DT) is None and check.bound is None
    # ...and its fault, later, is no writer that never delivered: no request
    fault = None
    for k in range(3, 300):
        fault = fault or check.check(np.array([20.0, 0.0]), now + k * DT)
        check.sent(np.array([-20.0, 0.0]), now + k * DT)
    assert fault is not None and not check.take_renewal()
    _, now = unapplied_start(check, now + 1.0)
    assert check.take_renewal()  # the first in a row again
    _, now = unapplied_start(check, now)
    assert not check.take_renewal()
    check.activate()  # an activation counts afresh too
    _, now = unapplied_start(check, now)
    assert check.take_renewal()
