# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""TorqueLimiter: the rate limit, the start's bound and the effort limits.

The test moved from test_runtime.py drives it through ControllerRuntime; the direct tests
below construct the stage alone.
"""

import math

import numpy as np
from arms import DT, T0, Arm, feed, make, torques

from ftde_control.runtime import Phase, TorqueLimiter


def test_torques_keep_to_the_rate_and_effort_limits():
    runtime = make(law='tdc', max_torque_rate=[100.0, 50.0], effort_limits=[4.0, 3.0])
    arm = Arm(q=(0.3, -0.2))
    outputs, _ = feed(runtime, arm, 500, 0.0)
    tau = torques(outputs)
    assert np.all(np.abs(tau) <= [4.0, 3.0])
    assert np.all(np.abs(np.diff(tau, axis=0)) <= np.array([100.0, 50.0]) * DT + 1e-12)
    assert np.abs(tau[0]).max() <= 0.1 + 1e-12  # from zero


# -- TorqueLimiter alone -----------------------------------------------------------------------
RATE = np.array([100.0, 50.0])  # N m/s


def test_limiter_rate_limit_is_over_the_stamps_and_a_period_for_the_first_command():
    limiter = TorqueLimiter(2, RATE, None, rate_hz=1000.0)
    first = limiter.limit(np.array([10.0, -10.0]), T0, None)
    np.testing.assert_allclose(first, [0.1, -0.05])  # from zero, over one period (1 ms)
    limiter.sent(first, T0)
    second = limiter.limit(np.array([10.0, -10.0]), T0 + 0.004, None)
    np.testing.assert_allclose(second, first + [0.4, -0.2])  # over the 4 ms since the last
    limiter.sent(second, T0 + 0.004)
    # a stamp that does not advance (a clock that jumped back) gets one period, not none
    for t in (T0 + 0.004, T0 - 1.0):
        np.testing.assert_allclose(
            limiter.limit(np.array([10.0, -10.0]), t, None), second + [0.1, -0.05]
        )
    # within the rate: as asked, in either direction
    np.testing.assert_allclose(
        limiter.limit(second - [0.3, -0.1], T0 + 0.008, None), second - [0.3, -0.1]
    )


def test_limiter_clips_to_the_effort_limits_last_whatever_the_bound():
    limits = np.array([4.0, 3.0])
    limiter = TorqueLimiter(2, None, limits, rate_hz=1000.0)
    asked = np.array([100.0, -100.0])
    np.testing.assert_array_equal(limiter.limit(asked, T0, None), [4.0, -3.0])
    np.testing.assert_array_equal(limiter.limit(asked, T0, np.array([10.0, 10.0])), [4.0, -3.0])
    np.testing.assert_array_equal(limiter.limit(asked, T0, np.array([1.0, 2.0])), [1.0, -2.0])
    within = np.array([-3.5, 2.5])
    np.testing.assert_array_equal(limiter.limit(within, T0, None), within)
    # no limits, no rate, no bound: the torque as asked
    free = TorqueLimiter(2, None, None, rate_hz=1000.0)
    np.testing.assert_array_equal(free.limit(asked, T0, None), asked)
    # a NaN is not clipped into a finite torque: the runtime sees it, and stops
    assert np.isnan(limiter.limit(np.array([math.nan, 0.0]), T0, None)[0])


def test_limiter_reset_rate_limits_from_zero_again_and_reconfigure_takes_new_limits():
    limiter = TorqueLimiter(2, RATE, np.array([300.0, 300.0]), rate_hz=500.0)
    limiter.sent(np.array([20.0, 20.0]), T0)
    np.testing.assert_allclose(limiter.limit(np.zeros(2), T0 + DT, None), [19.9, 19.95])
    limiter.reset()  # a stop: zero torque in force
    np.testing.assert_array_equal(limiter.last_sent, [0.0, 0.0])
    np.testing.assert_allclose(limiter.limit(np.array([20.0, 20.0]), T0 + DT, None), [0.2, 0.1])
    limiter.reconfigure(None, np.array([1.0, 2.0]))
    np.testing.assert_array_equal(limiter.limit(np.array([20.0, 20.0]), T0 + DT, None), [1.0, 2.0])


def test_an_infinite_torque_of_the_law_is_a_stop_not_a_torque_at_the_limits():
    runtime = make()
    arm = Arm()
    _, now = feed(runtime, arm, 10, 0.0)
    runtime.mixer.controller.step = lambda *args, **kwargs: np.array([math.inf, 0.0])
    outputs, _ = feed(runtime, arm, 1, now)
    assert outputs and outputs[0].stop and np.all(outputs[0].torque == 0.0), outputs
    assert runtime.phase == Phase.STOPPED and 'torque not finite' in runtime.stop_reason
