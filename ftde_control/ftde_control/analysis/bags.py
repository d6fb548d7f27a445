# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Runs rebuilt from bags: the same :class:`RunRecord` and metrics as a simulation.

The controller's ``~/state`` carries, per sample, its time and the reference, error,
velocity estimate, ŵ and torque (labelled); ``/joint_states`` carries the measured
velocity; the simulator's ``~/ground_truth`` the true acceleration and applied torque,
from which ``w = q̈ − M̄⁻¹τ``. A bag from a real arm has no ground truth: the record then
has ``w_true = None`` and the metrics that need it are reported unavailable.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_msgs_py import topics
from ftde_msgs_py.bag import BagFormatError, read_messages
from ftde_msgs_py.conversions import ConversionError, JointStateReader, time_to_seconds
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT, GROUND_TRUTH_LAYOUT

from ..core.errors import ParameterError
from .metrics import RunRecord

STATE_TOPIC = topics.CONTROLLER_STATE_RESOLVED
JOINT_STATES_TOPIC = topics.JOINT_STATES
GROUND_TRUTH_TOPIC = topics.GROUND_TRUTH_RESOLVED


def load_run(
    bag: Path,
    inertia_bar: Optional[np.ndarray] = None,
    law: str = '',
    state_topic: str = STATE_TOPIC,
    joint_states_topic: str = JOINT_STATES_TOPIC,
    ground_truth_topic: str = GROUND_TRUTH_TOPIC,
) -> RunRecord:
    """Rebuild the run recorded in ``bag`` (folder or .mcap file).

    Args:
        bag: the bag.
        inertia_bar: M̄ (n, n) that defines w for the ground-truth metric; without it (or
            without ground truth in the bag) ``w_true`` is ``None``.
        law: name for the record.

    Raises:
        BagFormatError: the bag has no controller state (or is not a complete MCAP bag).
        BagIOError: no bag at ``bag``, or it cannot be read.
        ConversionError: the controller state or ground truth is not of ftde's layout.
    """
    states, joint_states, truths = [], [], []
    for topic, _type, _log_time, data in read_messages(
        bag, [state_topic, joint_states_topic, ground_truth_topic]
    ):
        if topic == state_topic:
            states.append(deserialize_message(data, Float64MultiArray))
        elif topic == joint_states_topic:
            joint_states.append(deserialize_message(data, JointState))
        else:
            truths.append(deserialize_message(data, Float64MultiArray))
    if not states:
        raise BagFormatError(f'{bag} has no messages on {state_topic}: nothing to analyse')
    rows = CONTROLLER_STATE_LAYOUT.rows(states)
    t, unique = np.unique(rows.t, return_index=True)
    truth = GROUND_TRUTH_LAYOUT.rows(truths) if truths and inertia_bar is not None else None
    if truth is not None:
        # the simulator publishes the truth of a period when it starts it: the last sample has none
        keep = np.isin(t, truth.t)
        t, unique = t[keep], unique[keep]
    joints = list(rows.joints)

    def field(name: str) -> np.ndarray:
        return rows.field(name)[unique]

    q_ref, error = field('q_ref'), field('error')
    record = dict(
        law=law,
        joints=joints,
        t=t,
        q=q_ref + error,
        q_ref=q_ref,
        dq_ref=field('dq_ref'),
        ddq_ref=field('ddq_ref'),
        torque=field('torque'),
        velocity_estimate=field('velocity_estimate'),
    )
    w_hat = field('uncertainty_estimate')
    record['w_hat'] = w_hat if np.any(w_hat != 0.0) else None
    reader = JointStateReader(joints)
    velocity_by_time = {}
    for msg in joint_states:
        try:
            velocity = reader.velocities(msg)
        except ConversionError:
            continue  # not this arm's joints, or not usable: no measured velocity at this time
        if velocity is not None:
            velocity_by_time[time_to_seconds(msg.header.stamp)] = velocity
    if all(time in velocity_by_time for time in t):
        record['dq'] = np.array([velocity_by_time[time] for time in t]).reshape(t.size, len(joints))
    if truth is not None and record['w_hat'] is not None:
        index = {time: i for i, time in enumerate(truth.t)}
        if all(time in index for time in t):
            rows_at = [index[time] for time in t]
            acceleration = truth.field('ddq', joints)[rows_at]
            applied = truth.field('tau', joints)[rows_at]
            inertia_bar = np.asarray(inertia_bar, dtype=float)
            if inertia_bar.shape != (len(joints), len(joints)):
                raise ParameterError(f'inertia_bar must be {len(joints)}x{len(joints)}')
            record['w_true'] = acceleration - applied @ np.linalg.inv(inertia_bar).T
    return RunRecord(**record)
