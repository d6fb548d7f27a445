# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The search of ``ftde tune-mbar`` on synthetic measurements (no ROS, no arm)."""

import math

import numpy as np
import pytest

from ftde_control.core.errors import ParameterError
from ftde_control.tuning.search import (
    BUDGET,
    CHATTER,
    PLATEAU,
    RANGE_FLOOR,
    TOP,
    MbarSearch,
    SearchSettings,
    StepMeasurement,
    TuningError,
    measure_window,
    scaled_inertia,
)


def _measurement(rms_error, step_ratio=0.05, limit_share=0.0, n=None):
    """Return a window of these RMS errors (rad), step ratios and shares at a limit."""
    rms = np.atleast_1d(np.asarray(rms_error, dtype=float))
    n = rms.size if n is None else n
    ratio = np.broadcast_to(np.asarray(step_ratio, dtype=float), (n,)).copy()
    share = np.broadcast_to(np.asarray(limit_share, dtype=float), (n,)).copy()
    return StepMeasurement(
        ticks=1000,
        max_abs_error=3.0 * rms,
        rms_error=rms,
        rms_step=ratio * 10.0,
        torque_range=np.full(n, 10.0),
        step_ratio=ratio,
        limit_share=share,
    )


def _arm(scales, chatter_from, knee=math.inf):
    """Measure a synthetic arm: error 1e-3/s (flat beyond ``knee``), chatter from a scale."""
    scales = np.asarray(scales, dtype=float)
    onset = np.broadcast_to(np.asarray(chatter_from, dtype=float), scales.shape)
    rms = 1e-3 / np.minimum(scales, knee)
    ratio = np.where(scales >= onset, 0.4, 0.05 * (1 + 0.05 * scales))
    share = np.where(scales >= onset, 0.03, 0.0)
    return _measurement(rms, ratio, share)


def _run(search, arm):
    records = []
    while not search.done:
        records.append(search.record(arm(search.scales)))
    return records


def test_the_steps_rise_geometrically_and_the_planned_scales_stop_at_the_top():
    settings = SearchSettings(start=0.5, ratio=1.25, max_scale=2.0, max_steps=20)
    np.testing.assert_allclose(
        settings.planned_scales(),
        [0.5, 0.625, 0.78125, 0.9765625, 1.220703125, 1.52587890625, 1.9073486328125],
    )
    search = MbarSearch(2, settings)
    np.testing.assert_allclose(search.scales, [0.5, 0.5])
    search.record(_measurement([1e-3, 1e-3]))
    np.testing.assert_allclose(search.scales, [0.625, 0.625])
    search.record(_measurement([0.5e-3, 0.5e-3]))
    np.testing.assert_allclose(search.scales, [0.78125, 0.78125])


def test_chatter_stops_a_joint_and_the_result_is_the_margin_of_its_onset():
    settings = SearchSettings(start=0.5, ratio=1.25, max_scale=4.0, margin=0.7)
    search = MbarSearch(1, settings)
    records = _run(search, lambda s: _arm(s, chatter_from=1.2))
    onset = 0.5 * 1.25**4  # 1.22, the first planned scale >= 1.2
    assert [r.verdicts for r in records][-1] == [CHATTER]
    assert len(records) == 5
    np.testing.assert_allclose(search.stopped_at, [onset])
    np.testing.assert_allclose(search.result, [0.7 * onset])
    assert search.reasons == [CHATTER]


def test_each_joint_stops_at_its_own_onset_and_is_held_at_its_result_meanwhile():
    search = MbarSearch(2, SearchSettings(start=0.5, ratio=1.25, max_scale=4.0, margin=0.7))
    records = _run(search, lambda s: _arm(s, chatter_from=[0.7, 1.5]))
    first, second = 0.5 * 1.25**2, 0.5 * 1.25**5  # 0.78 >= 0.7, 1.53 >= 1.5
    np.testing.assert_allclose(search.result, [0.7 * first, 0.7 * second])
    assert records[2].verdicts == [CHATTER, '']
    # from then on joint 0 runs at its result, not at its onset
    for record in records[3:]:
        assert record.scales[0] == pytest.approx(0.7 * first)
        assert record.verdicts[0] == 'held'
    assert records[-1].verdicts == ['held', CHATTER]


def test_a_common_scale_stops_every_joint_at_the_first_onset():
    search = MbarSearch(
        2, SearchSettings(start=0.5, ratio=1.25, max_scale=4.0, margin=0.7, common_scale=True)
    )
    _run(search, lambda s: _arm(s, chatter_from=[0.7, 1.5]))
    np.testing.assert_allclose(search.result, [0.7 * 0.78125] * 2)
    assert search.reasons == [CHATTER, CHATTER]


def test_an_error_that_stops_improving_twice_in_a_row_is_a_plateau_kept_at_the_best_step():
    settings = SearchSettings(start=0.5, ratio=1.25, min_improvement=0.05, plateau_steps=2)
    search = MbarSearch(1, settings)
    records = _run(search, lambda s: _arm(s, chatter_from=math.inf, knee=0.9))
    # 0.5, 0.625, 0.78 improve; 0.98 is past the knee (error as at 0.9: 8 % better, the best);
    # 1.22 and 1.53 are not better
    assert [r.verdicts[0] for r in records] == ['', '', '', '', '', PLATEAU]
    np.testing.assert_allclose(search.stopped_at, [0.5 * 1.25**5])
    # the best step's scale, which is below the margin of the last one (0.7 x 1.53 = 1.07)
    np.testing.assert_allclose(search.result, [0.5 * 1.25**3])


def test_one_noisy_window_is_no_plateau():
    search = MbarSearch(1, SearchSettings(start=0.5, ratio=1.25, plateau_steps=2))
    for rms in (4e-3, 2e-3, 2.5e-3):  # the third is worse, once
        assert search.record(_measurement([rms])).verdicts == ['']
    assert search.record(_measurement([1e-3])).verdicts == ['']
    assert not search.done


def test_a_sudden_growth_of_the_torque_steps_is_chatter_even_below_the_absolute_bound():
    search = MbarSearch(1, SearchSettings(chatter_ratio=0.15, chatter_growth=2.0))
    search.record(_measurement([1e-3], step_ratio=0.04))
    record = search.record(_measurement([0.5e-3], step_ratio=0.09))  # < 0.15, but 2.25 times
    assert record.verdicts == [CHATTER]


def test_a_share_of_ticks_at_the_limit_with_a_worse_error_is_chatter_as_is_a_large_step_ratio():
    search = MbarSearch(3, SearchSettings(limit_share=0.002, chatter_ratio=0.15))
    search.record(_measurement([1e-3] * 3, step_ratio=0.1))
    record = search.record(
        _measurement([1.2e-3] * 3, step_ratio=[0.1, 0.16, 0.1], limit_share=[0.003, 0, 0])
    )
    assert record.verdicts == [CHATTER, CHATTER, '']


def test_ticks_at_the_limit_while_the_error_still_improves_are_a_low_m_bar_not_chatter():
    search = MbarSearch(1, SearchSettings(limit_share=0.01))
    # the first, conservative step: poor tracking at the limit, calm steps: no abort
    assert search.record(_measurement([6e-3], step_ratio=0.05, limit_share=0.03)).verdicts == ['']
    assert not search.aborted
    # higher: better, still at the limit now and then
    assert search.record(_measurement([2e-3], step_ratio=0.05, limit_share=0.02)).verdicts == ['']
    # higher still: worse and at the limit: chatter
    record = search.record(_measurement([3e-3], step_ratio=0.06, limit_share=0.02))
    assert record.verdicts == [CHATTER]


def test_the_top_of_the_range_and_the_step_budget_stop_the_search():
    top = MbarSearch(1, SearchSettings(start=0.5, ratio=2.0, max_scale=2.0, max_steps=10))
    records = _run(top, lambda s: _arm(s, chatter_from=math.inf))
    assert [r.scales[0] for r in records] == [0.5, 1.0, 2.0]
    assert top.reasons == [TOP]
    np.testing.assert_allclose(top.result, [0.7 * 2.0])
    budget = MbarSearch(1, SearchSettings(start=0.5, ratio=1.25, max_steps=3))
    assert len(_run(budget, lambda s: _arm(s, chatter_from=math.inf))) == 3
    assert budget.reasons == [BUDGET]


def test_chatter_at_the_first_step_aborts_without_a_result():
    search = MbarSearch(2, SearchSettings())
    record = search.record(_measurement([1e-3, 1e-3], step_ratio=[0.05, 0.3]))
    assert search.done and search.result is None
    assert 'first, conservative M-bar' in search.aborted and 'joints 1' in search.aborted
    assert record.verdicts == ['', CHATTER]
    with pytest.raises(TuningError, match='over'):
        search.record(_measurement([1e-3, 1e-3]))


def test_the_confirmation_judges_against_the_last_calm_step_of_each_joint():
    search = MbarSearch(1, SearchSettings(chatter_growth=2.0))
    _run(search, lambda s: _arm(s, chatter_from=1.0))
    calm = search.history[-2].measurement.step_ratio[0]
    ok, chatter = search.confirms(_measurement([1e-4], step_ratio=1.5 * calm))
    assert ok and not chatter.any()
    ok, chatter = search.confirms(_measurement([1e-4], step_ratio=2.5 * calm))
    assert not ok and chatter.tolist() == [True]
    ok, _ = search.confirms(_measurement([1e-4], step_ratio=calm, limit_share=0.02))
    assert not ok


def test_measure_window_by_hand():
    torque = np.array([[0.0, 1.0], [1.0, 1.0], [0.0, 1.0], [1.0, 100.0]])
    error = np.array([[1e-3, 0.0], [-2e-3, 0.0], [0.0, 0.0], [1e-3, 0.0]])
    m = measure_window(torque, error, np.array([50.0, 100.0]))
    assert m.ticks == 4
    np.testing.assert_allclose(m.max_abs_error, [2e-3, 0.0])
    np.testing.assert_allclose(m.rms_error, [math.sqrt(6e-6 / 4), 0.0])
    np.testing.assert_allclose(m.rms_step, [1.0, math.sqrt(99.0**2 / 3)])
    np.testing.assert_allclose(m.torque_range, [1.0, 99.0])
    np.testing.assert_allclose(m.limit_share, [0.0, 0.25])
    # a torque that hardly moves has its range floored at a share of the limit
    flat = measure_window(np.full((3, 1), 5.0), np.zeros((3, 1)), np.array([200.0]))
    np.testing.assert_allclose(flat.torque_range, [RANGE_FLOOR * 200.0])
    np.testing.assert_allclose(flat.step_ratio, [0.0])


@pytest.mark.parametrize(
    'torque, error, limits, match',
    [
        (np.zeros((3, 2)), np.zeros((3, 1)), np.ones(2), 'do not match'),
        (np.zeros((1, 2)), np.zeros((1, 2)), np.ones(2), 'at least 2'),
        (np.full((3, 2), np.nan), np.zeros((3, 2)), np.ones(2), 'not finite'),
        (np.zeros((3, 2)), np.zeros((3, 2)), np.array([1.0, np.inf]), 'effort limits'),
    ],
)
def test_measure_window_refuses_bad_windows(torque, error, limits, match):
    with pytest.raises(TuningError, match=match):
        measure_window(torque, error, limits)


def test_scaled_inertia_scales_the_diagonal_and_keeps_a_full_m_bar_positive_definite():
    m0 = np.array([[2.0, 0.5], [0.5, 1.0]])
    m = scaled_inertia(m0, np.array([4.0, 0.25]))
    np.testing.assert_allclose(np.diag(m), [8.0, 0.25])
    np.testing.assert_allclose(m, m.T)
    np.testing.assert_allclose(m[0, 1], 0.5 * math.sqrt(4.0 * 0.25))
    assert np.all(np.linalg.eigvalsh(m) > 0.0)


@pytest.mark.parametrize(
    'field, value',
    [
        ('start', 0.0),
        ('ratio', 1.0),
        ('max_scale', 0.1),
        ('margin', 1.5),
        ('chatter_ratio', 0.0),
        ('chatter_growth', 1.0),
        ('limit_share', 1.0),
        ('min_improvement', -0.1),
        ('plateau_steps', 0),
        ('max_steps', 0),
    ],
)
def test_settings_are_validated_up_front(field, value):
    with pytest.raises(ParameterError, match=field) as raised:
        SearchSettings(**{field: value})
    assert raised.value.fields == (field,)


def test_a_measurement_of_the_wrong_joint_count_is_refused():
    with pytest.raises(TuningError, match='expected 2'):
        MbarSearch(2, SearchSettings()).record(_measurement([1e-3, 1e-3, 1e-3]))
