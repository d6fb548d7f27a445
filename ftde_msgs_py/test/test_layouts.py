# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Labelled layouts of ~/state and ~/ground_truth: the labels on the wire, round trips, errors."""

import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray

from ftde_msgs_py.conversions import ConversionError, labelled_array_msg, labels_of
from ftde_msgs_py.layouts import (
    CONTROLLER_STATE_LAYOUT,
    GROUND_TRUTH_LAYOUT,
    LabelledLayout,
)

JOINTS = ('joint1', 'joint2')

#: the labels recorded bags hold (bags/paper_pybullet_1s): they must never change
RECORDED_STATE_LABELS = (
    't,q_ref:joint1,q_ref:joint2,dq_ref:joint1,dq_ref:joint2,ddq_ref:joint1,ddq_ref:joint2,'
    'error:joint1,error:joint2,velocity_estimate:joint1,velocity_estimate:joint2,'
    'uncertainty_estimate:joint1,uncertainty_estimate:joint2,torque:joint1,torque:joint2'
)
RECORDED_TRUTH_LABELS = 't,ddq:joint1,ddq:joint2,tau_d:joint1,tau_d:joint2,tau:joint1,tau:joint2'


def _values(layout, n, scale=1.0):
    return {
        field: scale * (np.arange(n, dtype=float) + 10.0 * i)
        for i, field in enumerate(layout.fields)
    }


def test_the_labels_on_the_wire_are_those_of_recorded_bags():
    state = CONTROLLER_STATE_LAYOUT.message(JOINTS, 0.5, _values(CONTROLLER_STATE_LAYOUT, 2))
    assert state.layout.dim[0].label == RECORDED_STATE_LABELS
    truth = GROUND_TRUTH_LAYOUT.message(JOINTS, 0.5, _values(GROUND_TRUTH_LAYOUT, 2))
    assert truth.layout.dim[0].label == RECORDED_TRUTH_LABELS
    assert list(state.data[:3]) == [0.5, 0.0, 1.0] and len(state.data) == 1 + 7 * 2


@pytest.mark.parametrize('layout', [CONTROLLER_STATE_LAYOUT, GROUND_TRUTH_LAYOUT])
@pytest.mark.parametrize('joints', [('a',), ('shoulder', 'elbow', 'wrist')])
def test_a_message_splits_back_into_what_made_it(layout, joints):
    values = _values(layout, len(joints), scale=0.25)
    msg = layout.message(joints, 1.25, values)
    assert layout.joints_of(labels_of(msg)) == joints
    t, split = layout.split(msg)
    assert t == 1.25 and list(split) == list(layout.fields)
    for field in layout.fields:
        np.testing.assert_array_equal(split[field], values[field])


def test_rows_stack_messages_and_pick_joints_by_name():
    layout = GROUND_TRUTH_LAYOUT
    messages = [
        layout.message(JOINTS, k * 1e-3, _values(layout, 2, scale=k + 1.0)) for k in range(5)
    ]
    rows = layout.rows(messages)
    assert rows.joints == JOINTS
    np.testing.assert_array_equal(rows.t, [k * 1e-3 for k in range(5)])
    assert rows.field('tau').shape == (5, 2)
    np.testing.assert_array_equal(rows.field('tau')[:, 1], [(k + 1.0) * 21.0 for k in range(5)])
    np.testing.assert_array_equal(
        rows.field('ddq', ['joint2', 'joint1']), rows.field('ddq')[:, ::-1]
    )
    with pytest.raises(ConversionError, match=r"lacks joint\(s\) \['gripper'\]"):
        rows.field('ddq', ['joint1', 'gripper'])
    with pytest.raises(ConversionError, match="no field 'torque'"):
        rows.field('torque')


def test_rows_keep_the_messages_of_the_first_ones_joints():
    layout = GROUND_TRUTH_LAYOUT
    two = layout.message(JOINTS, 0.0, _values(layout, 2))
    one = layout.message(['joint1'], 1e-3, _values(layout, 1))
    rows = layout.rows([two, one, two])
    assert rows.t.size == 2 and rows.joints == JOINTS


def test_a_message_of_another_layout_is_refused():
    truth = GROUND_TRUTH_LAYOUT.message(JOINTS, 0.0, _values(GROUND_TRUTH_LAYOUT, 2))
    with pytest.raises(ConversionError, match='q_ref'):
        CONTROLLER_STATE_LAYOUT.rows([truth])
    for labels in (
        [],
        ['t'],
        ['x', 'ddq:a', 'tau_d:a', 'tau:a'],
        ['t', 'ddq:a', 'tau_d:b', 'tau:a'],
    ):
        with pytest.raises(ConversionError, match='per joint'):
            GROUND_TRUTH_LAYOUT.joints_of(labels)
    with pytest.raises(ConversionError, match='no messages'):
        GROUND_TRUTH_LAYOUT.rows([])
    with pytest.raises(ConversionError, match='per joint'):
        GROUND_TRUTH_LAYOUT.split(Float64MultiArray(data=[1.0, 2.0]))


def test_values_must_match_the_fields_and_joints():
    layout = LabelledLayout(('x', 'y'))
    with pytest.raises(ConversionError, match='fields'):
        layout.message(['a'], 0.0, {'x': [1.0]})
    with pytest.raises(ConversionError, match='fields'):
        layout.message(['a'], 0.0, {'x': [1.0], 'y': [2.0], 'z': [3.0]})
    with pytest.raises(ConversionError, match=r"y has shape \(2,\).*\['a'\]"):
        layout.message(['a'], 0.0, {'x': [1.0], 'y': [2.0, 3.0]})
    ragged = labelled_array_msg(['t', 'x:a', 'y:a'], [0.0, 1.0, 2.0])
    ragged.data = [0.0, 1.0]
    with pytest.raises(ConversionError, match='2 values for 3 labels'):
        layout.rows([ragged])


@pytest.mark.parametrize('joints', [(), ('a', 'a'), ('a,b',)])
def test_joint_names_that_labels_cannot_carry_are_refused(joints):
    with pytest.raises(ConversionError, match='joint names'):
        CONTROLLER_STATE_LAYOUT.labels(joints)
