# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Re-run a recorded experiment through the controller core with other parameters.

The recorded positions (from ``/joint_states``, exactly as the controller saw them, or
``q_ref + error`` from its state), velocities, references and sample times are fed to a
fresh law built from a controller parameter file; the recomputed torque is what those
parameters would have commanded *on the same measurements* (open loop: the arm's response
to the new torque is not simulated).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, TypedDict

import numpy as np
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.conversions import JointStateReader, time_to_seconds

from ..config import build_config, controller_parameters
from ..core.errors import ParameterError
from .bags import JOINT_STATES_TOPIC, STATE_TOPIC, load_run
from .metrics import RunRecord


class RerunResult(TypedDict):
    """What :func:`rerun` returns."""

    record: RunRecord
    recomputed: np.ndarray  # (N, n) N·m
    law: str


def rerun(
    bag: Path,
    params_file: Optional[Path],
    state_topic: str = STATE_TOPIC,
    joint_states_topic: str = JOINT_STATES_TOPIC,
) -> RerunResult:
    """Recompute the torques of ``bag`` with the controller parameters in ``params_file``.

    Args:
        bag: the bag (folder or .mcap file).
        params_file: a controller parameter file; ``None``: the defaults.
        state_topic, joint_states_topic: where the bag holds the controller's state and the
            joint states (a remapped or namespaced run).

    Returns:
        ``{'record': RunRecord, 'recomputed': (N, n) N·m, 'law': name}``.
    """
    config = build_config(controller_parameters(params_file) if params_file else {})
    record: RunRecord = load_run(
        bag, state_topic=state_topic, joint_states_topic=joint_states_topic
    )
    if len(config.joints) != record.q.shape[1]:
        raise ParameterError(
            f'{params_file} has {len(config.joints)} joints, the bag {record.q.shape[1]}'
        )
    reader = JointStateReader(config.joints)
    measured = {}
    for _topic, _type, _time, data in read_messages(bag, [joint_states_topic]):
        msg = deserialize_message(data, JointState)
        measured[time_to_seconds(msg.header.stamp)] = msg
    controller = config.make_controller()
    torques = []
    for k, t in enumerate(record.t):
        msg = measured.get(t)
        q = reader.positions(msg) if msg is not None else record.q[k]
        dq = (
            reader.velocities(msg)
            if msg is not None
            else record.dq[k]
            if record.dq is not None
            else None
        )
        if config.spec.needs_velocity and dq is None:
            raise ParameterError(f'{config.law} needs velocities, and the bag has none at t = {t}')
        if k == 0:
            controller.reset(t, q)
        applied = reader.efforts(msg) if (config.use_measured_effort and msg is not None) else None
        torques.append(
            controller.step(
                t,
                q,
                q_ref=record.q_ref[k],
                dq_ref=record.dq_ref[k],
                ddq_ref=record.ddq_ref[k],
                dq=dq,
                applied_torque=applied,
            )
        )
    return {'record': record, 'recomputed': np.array(torques), 'law': config.law}
