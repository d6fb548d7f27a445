# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""LawMixer: the running law, the cross-fade from the old one, the command delay.

The tests moved from test_runtime.py drive it through ControllerRuntime; the direct tests
below construct the stage alone.
"""

import numpy as np
import pytest
from arms import DT, T0, Arm, LateArm, change, feed, make, torques

from ftde_control.runtime import LawMixer


def test_a_runtime_gain_change_keeps_the_reference_and_the_torque_continuous():
    runtime = make(law='tdc', **{'reference.type': 'sine'}, start_blend_time=0.5)
    arm = Arm(q=(0.0, 0.0))
    before, now = feed(runtime, arm, 1500, 0.0)
    change(runtime, law='tdc', **{'reference.type': 'sine', 'tdc.kp': [400.0], 'tdc.kd': [40.0]})
    after, now = feed(runtime, arm, 1500, now)
    steps = np.abs(np.diff(torques(before[-200:] + after), axis=0)).max(axis=0)
    typical = np.abs(np.diff(torques(before[-200:]), axis=0)).max(axis=0)
    assert np.all(steps <= 3.0 * typical + 0.5), (steps, typical)
    q_ref = np.array([o.state['q_ref'] for o in before[-10:] + after[:10]])
    assert np.abs(np.diff(q_ref, axis=0)).max() < 0.01  # no step: the clock ran on
    assert runtime.config.gains.kp.tolist() == [400.0, 400.0]
    # ...and a change of law, and of reference, too
    change(runtime, law='ft_tde', **{'reference.type': 'hold'})
    switched, now = feed(runtime, arm, 1500, now)
    assert not any(o.stop for o in switched)
    steps = np.abs(np.diff(torques(after[-5:] + switched), axis=0)).max()
    assert steps < 10.0, steps


def run_late(runtime, steps):
    arm, now, answers, outputs = LateArm(), 0.0, [np.zeros(2), np.zeros(2)], []
    for _ in range(steps):
        arm.torque = answers[-2]  # the answer to the sample before the last
        arm.step()
        now += DT
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        out += runtime.on_tick(now)
        answers.append(out[-1].torque if out else answers[-1])
        outputs += out
    errors = np.array([o.state['error'] for o in outputs if o.state is not None])
    return outputs, float(np.sqrt(np.mean(errors[-1000:] ** 2)))


@pytest.mark.parametrize('law', ['tdc', 'ft_tde'])
def test_command_delay_gives_tde_the_torque_that_acted_on_a_late_arm(law):
    """docs/live_loop.md: without it FT-TDE and TDC diverge on commands one period late."""
    sine = {'reference.type': 'sine', 'reference.amplitude': [0.3, 0.3]}
    told, rms_told = run_late(make(law=law, command_delay=DT, **sine), 3000)
    untold, rms_untold = run_late(make(law=law, **sine), 3000)
    assert not any(o.stop for o in told) and rms_told < 1e-3, rms_told
    assert np.abs(torques(told)).max() < 50.0
    assert rms_untold > 10 * rms_told and np.abs(torques(untold)).max() == 300.0


# -- LawMixer alone ----------------------------------------------------------------------------
class ConstantLaw:
    """A law that returns one torque, and records what it was told."""

    def __init__(self, torque, needs_velocity=True):
        self.torque = np.asarray(torque, dtype=float)
        self.needs_velocity = needs_velocity
        self.velocity_estimate = np.array([0.7, -0.7])
        self.resets, self.applied, self.delays = [], [], []

    def reset(self, t, q, dq=None):
        self.resets.append((t, np.array(q), dq))

    def step(self, t, q, q_ref, dq_ref, ddq_ref, dq=None, applied_torque=None):
        self.applied.append(applied_torque)
        return self.torque.copy()

    def set_command_delay(self, delay, sent_torque=None):
        self.delays.append((delay, sent_torque))


Q = np.array([0.3, -0.2])
REFERENCES = (Q, np.zeros(2), np.zeros(2))


def mixer_of(*laws, blend=0.5, delay=None):
    """Return a mixer whose make_law returns ``laws`` in turn."""
    made = iter(laws)
    return LawMixer(lambda: next(made), blend, delay, needs_velocity=True)


def test_mixer_cross_fade_moves_the_torque_from_the_old_law_to_the_new_over_the_blend_time():
    old, new = ConstantLaw([10.0, -10.0]), ConstantLaw([30.0, 10.0])
    mixer = mixer_of(old, blend=0.5)
    mixer.start(T0, Q, None)
    assert old.resets[0][0] == T0 and mixer.controller is old and not mixer.fading
    np.testing.assert_array_equal(
        mixer.step(T0, 0.0, Q, None, REFERENCES, None, old.torque), old.torque
    )
    assert mixer.reconfigure(lambda: new, 0.5, None, True, law_changed=True)
    assert mixer.fading and mixer.controller is new
    mixed = []
    for tau in (1.0, 1.25, 1.5, 1.6):  # the fade starts at the first sample after the change
        mixed.append(mixer.step(T0 + tau, tau, Q, None, REFERENCES, None, np.zeros(2)))
    np.testing.assert_allclose(mixed[0], old.torque)  # weight 0: the old law's torque
    np.testing.assert_allclose(mixed[1], [20.0, 0.0])  # the quintic's midpoint: half each
    np.testing.assert_allclose(mixed[2], new.torque)  # weight 1: the new law's, and the end
    np.testing.assert_allclose(mixed[3], new.torque)
    assert not mixer.fading and len(old.applied) == 4  # the old law ran until the fade ended
    # the new law started at the first sample after the change, from the old one's velocity
    ((t, q, velocity),) = new.resets
    assert t == T0 + 1.0 and np.array_equal(q, Q)
    np.testing.assert_array_equal(velocity, old.velocity_estimate)


def test_mixer_fades_in_no_law_changed_while_none_runs():
    first, second = ConstantLaw([1.0, 1.0]), ConstantLaw([2.0, 2.0], needs_velocity=False)
    mixer = mixer_of(first)
    assert not mixer.reconfigure(lambda: second, 0.5, None, False, law_changed=True)
    assert not mixer.running and not mixer.fading and not mixer.needs_velocity  # as configured
    mixer.start(T0, Q, np.array([0.1, 0.1]))  # the next start builds the new law
    assert mixer.controller is second and not second.needs_velocity
    np.testing.assert_array_equal(second.resets[0][2], [0.1, 0.1])
    np.testing.assert_array_equal(
        mixer.step(T0, 0.0, Q, None, REFERENCES, None, np.zeros(2)), [2.0, 2.0]
    )
    mixer.stop()
    assert not mixer.running and not mixer.needs_velocity


def test_mixer_tells_the_law_the_torque_sent_when_it_is_not_the_one_it_returned():
    law = ConstantLaw([5.0, 5.0])
    mixer = mixer_of(law)
    mixer.start(T0, Q, None)
    mixer.step(T0, 0.0, Q, None, REFERENCES, None, np.zeros(2))  # its first: zero in force
    mixer.step(T0 + DT, DT, Q, None, REFERENCES, None, np.array([5.0, 5.0]))  # as returned
    clipped = np.array([4.0, 5.0])  # a limit took the torque the law returned
    mixer.step(T0 + 2 * DT, 2 * DT, Q, None, REFERENCES, None, clipped)
    reported = np.array([3.0, 3.0])  # what the arm reports it applied (use_measured_effort)
    mixer.step(T0 + 3 * DT, 3 * DT, Q, None, REFERENCES, reported, clipped)
    np.testing.assert_array_equal(law.applied[0], [0.0, 0.0])
    assert law.applied[1] is None  # what it returned acted: nothing to tell
    np.testing.assert_array_equal(law.applied[2], clipped)
    np.testing.assert_array_equal(law.applied[3], reported)
    mixer.sent(clipped)  # without a command delay the laws are told nothing more
    assert law.delays == []


def test_mixer_with_a_command_delay_tells_both_laws_the_torque_sent_and_when_it_acts():
    old, new = ConstantLaw([10.0, 10.0]), ConstantLaw([20.0, 20.0])
    mixer = mixer_of(old, delay=DT)
    mixer.start(T0, Q, None)
    mixer.step(T0, 0.0, Q, None, REFERENCES, None, np.zeros(2))
    sent = np.array([1.0, 2.0])
    mixer.sent(sent)
    assert [d for d, _ in old.delays] == [DT]
    np.testing.assert_array_equal(old.delays[0][1], sent)
    mixer.reconfigure(lambda: new, 0.5, DT, True, law_changed=True)
    mixer.step(T0 + DT, DT, Q, None, REFERENCES, None, sent)  # not what the old law returned
    assert old.applied == [None, None]  # told through the delay, not as the applied torque
    mixer.sent(sent * 2)
    for law in (old, new):  # the fading law is told too
        assert law.delays[-1][0] == DT
        np.testing.assert_array_equal(law.delays[-1][1], sent * 2)
