# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Metrics against hand-computed values on synthetic records."""

import numpy as np
import pytest

from ftde_control.analysis import RunRecord, compute_metrics, response_time
from ftde_control.analysis.metrics import MIN_WINDOW_SAMPLES, dissipation_ratio, metrics_table
from ftde_control.core import FtHinfGains, ParameterError


def _record(error, torque=None, **extra):
    t = np.arange(error.shape[0]) * 0.5
    zeros = np.zeros_like(error)
    return RunRecord(
        law='x',
        t=t,
        q=error,
        q_ref=zeros,
        dq_ref=zeros,
        ddq_ref=zeros,
        torque=zeros if torque is None else torque,
        **extra,
    )


def test_response_time_is_first_time_after_which_error_stays_in_band():
    t = np.arange(6.0)
    error = np.array(
        [[0.5, 0.0], [0.005, 0.0], [0.0, 0.02], [0.0, 0.0], [0.009, -0.009], [0.0, 0.0]]
    )
    assert response_time(t, error, 0.01) == 3.0  # joint 2 leaves the band at t = 2
    assert response_time(t, np.zeros((6, 2))) == 0.0
    assert response_time(t, np.full((6, 2), 1.0)) is None  # never settles


def test_windowed_metrics():
    error = np.array([[1.0, -2.0], [0.5, 0.1], [-0.2, 0.0], [0.1, 0.3], [0.0, -0.1], [0.0, 0.0]])
    torque = np.array([[5.0, -9.0]] + [[1.0, 1.0]] * 5)
    m = compute_metrics(_record(error, torque), steady_from=2.0, rms_from=1.0, min_window_samples=2)
    # t = 0, .5, 1, 1.5, 2, 2.5: steady window rows 4-5, RMS window rows 2-5
    assert m['steady_max_abs_error_rad'] == pytest.approx([0.0, 0.1])
    assert m['rms_error_rad'] == pytest.approx(
        [np.sqrt((0.04 + 0.01) / 4), np.sqrt((0.09 + 0.01) / 4)]
    )
    assert m['peak_torque_nm'] == pytest.approx([5.0, 9.0])
    assert m['dissipation_ratio'] is None  # no ground truth in this record


def _sampled(duration, rate_hz=1000.0):
    t = np.arange(int(round(duration * rate_hz)) + 1) / rate_hz
    error = np.column_stack([0.005 * np.cos(t), 0.008 * np.sin(t)])
    zeros = np.zeros_like(error)
    return RunRecord(law='x', t=t, q=error, q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, torque=zeros)


def test_windows_with_too_few_samples_are_unavailable_not_a_one_sample_statistic():
    """A 1 s run has one sample at t >= 1 s and none at t >= 2 s: both metrics are None."""
    m = compute_metrics(_sampled(1.0))
    assert m['rms_error_rad'] is None and m['steady_max_abs_error_rad'] is None
    assert m['response_time_s'] is not None and m['peak_torque_nm'] == [0.0, 0.0]
    # to 1.098 s: 99 samples at t >= 1 s, one short of MIN_WINDOW_SAMPLES; to 1.099 s: 100
    assert compute_metrics(_sampled(1.098))['rms_error_rad'] is None
    longer = compute_metrics(_sampled(1.099))
    assert MIN_WINDOW_SAMPLES == 100 and longer['steady_max_abs_error_rad'] is None
    assert longer['rms_error_rad'] == pytest.approx(
        np.sqrt(np.mean(_sampled(1.099).error[1000:] ** 2, axis=0))
    )
    table = metrics_table({'x': m})
    assert table.splitlines()[-1].split()[2:4] == ['n/a', 'n/a']


def test_dissipation_ratio_hand_value():
    """One joint, x1 = 0, true velocity 1 → η1 = 1; w̃ = 2 constant over [0, 1]."""
    t = np.array([0.0, 1.0])
    ones = np.ones((2, 1))
    record = RunRecord(
        law='x',
        t=t,
        q=0 * ones,
        q_ref=0 * ones,
        dq_ref=0 * ones,
        ddq_ref=0 * ones,
        torque=0 * ones,
        dq=ones,
        w_true=2 * ones,
        w_hat=0 * ones,
    )
    gains = FtHinfGains(1, lambda2=1.0, gamma=1.0)
    # ∫‖z‖² = λ2²·1·1 = 1; γ²∫‖w̃‖² = 4; 2V(0) = η1(0)² = 1 → 1 / 5
    assert dissipation_ratio(record, gains) == pytest.approx(0.2)


def test_record_validates_shapes():
    with pytest.raises(ParameterError, match='increasing'):
        RunRecord(
            law='x',
            t=[0.0, 0.0],
            q=np.zeros((2, 1)),
            q_ref=np.zeros((2, 1)),
            dq_ref=np.zeros((2, 1)),
            ddq_ref=np.zeros((2, 1)),
            torque=np.zeros((2, 1)),
        )
    with pytest.raises(ParameterError, match='torque'):
        RunRecord(
            law='x',
            t=[0.0, 1.0],
            q=np.zeros((2, 1)),
            q_ref=np.zeros((2, 1)),
            dq_ref=np.zeros((2, 1)),
            ddq_ref=np.zeros((2, 1)),
            torque=np.zeros((3, 1)),
        )
