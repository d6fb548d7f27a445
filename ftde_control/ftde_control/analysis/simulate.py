# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Sampled-data closed loop: a controller at a fixed rate on a plant with held torque."""

from __future__ import annotations

from typing import Callable, List, Tuple

import numpy as np

from ..core.errors import ParameterError
from ..core.laws import Controller
from .metrics import RunRecord


def _float_stepper(
    plant,
) -> Callable[[List[float], float], Tuple[List[float], List[float], List[float]]]:
    """Return ``plant.step_floats`` if the plant has that fast path, else one on its arrays."""
    fast = getattr(plant, 'step_floats', None)
    if fast is not None:
        return fast

    def step_floats(torque: List[float], dt: float):
        start_acceleration = plant.step(np.array(torque), dt)
        return (
            plant.position.tolist(),
            plant.velocity.tolist(),
            np.asarray(start_acceleration, dtype=float).tolist(),
        )

    return step_floats


def simulate(
    controller: Controller,
    plant,
    reference,
    duration: float,
    rate_hz: float = 1000.0,
    inertia_bar=None,
) -> RunRecord:
    """Run ``controller`` on ``plant`` for ``duration`` seconds at ``rate_hz``.

    At each sample t_k the controller reads the plant's position (and velocity, if it is a
    state-feedback law), its torque is held until t_{k+1} while the plant integrates.
    The plant's true uncertainty ``w = q̈ − M̄⁻¹τ`` is recorded for the L2-gain metric.

    Args:
        controller: any law from :func:`ftde_control.core.make_controller`.
        plant: a ``ftde_sim.plants.Plant`` already reset to its initial state.
        reference: object with ``sample(t) -> (q_d, q̇_d, q̈_d)`` that broadcasts over a column
            of times (shape (N, 1) -> (N, n)), like :class:`~ftde_control.core.SineReference`.
        duration: simulated seconds (> 0).
        rate_hz: controller rate, Hz (> 0).
        inertia_bar: M̄ (n, n) defining w; defaults to the controller's own M̄, else
            no ``w`` is recorded (FIDC has none).

    Returns:
        :class:`RunRecord` with N = round(duration·rate_hz) + 1 samples, its joints named
        after the plant's ``joint_names`` (if it has them).
    """
    if not duration > 0.0 or not rate_hz > 0.0:
        raise ParameterError(f'duration and rate_hz must be > 0, got {duration!r}, {rate_hz!r}')
    dt = 1.0 / rate_hz
    count = int(round(duration * rate_hz)) + 1
    n = plant.n_joints
    times = plant.time + dt * np.arange(count)
    if inertia_bar is None:
        inertia_bar = getattr(controller, 'inertia_bar', None)
    inertia_bar_inv = (
        None if inertia_bar is None else np.linalg.inv(np.asarray(inertia_bar, dtype=float))
    )
    # references are analytic in t: sample the whole grid at once (t as a column broadcasts)
    q_ref, dq_ref, ddq_ref = (
        np.broadcast_to(a, (count, n)) for a in reference.sample(times[:, np.newaxis])
    )
    # The loop runs on plain floats (Controller.step_floats): at n = 2, numpy conversions
    # would cost as much as the law and the compiled plant together.
    q_ref_rows, dq_ref_rows, ddq_ref_rows = q_ref.tolist(), dq_ref.tolist(), ddq_ref.tolist()
    # Logs are flat lists of floats, reshaped at the end: lists of per-step rows would be
    # thousands of long-lived containers for the garbage collector to traverse again and again.
    q, dq, torque, w_hat, dq_hat, acceleration = [], [], [], [], [], []
    controller.reset(times[0], plant.position)
    step, plant_step = controller.step_floats, _float_stepper(plant)
    position, velocity = plant.position.tolist(), plant.velocity.tolist()
    for k, t in enumerate(times.tolist()):
        tau = step(
            t,
            position,
            q_ref=q_ref_rows[k],
            dq_ref=dq_ref_rows[k],
            ddq_ref=ddq_ref_rows[k],
            dq=velocity,
        )
        q.extend(position)
        dq.extend(velocity)
        torque.extend(tau)
        w_hat.extend(controller.uncertainty_estimate_list)
        dq_hat.extend(controller.velocity_estimate_list)
        position, velocity, start_acceleration = plant_step(tau, dt)
        acceleration.extend(start_acceleration)  # the true q̈ at t_k under τ_k

    def rows(flat):
        return np.array(flat).reshape(count, n)

    has_w = inertia_bar_inv is not None
    torque = rows(torque)
    w_true = None if inertia_bar_inv is None else rows(acceleration) - torque @ inertia_bar_inv.T
    return RunRecord(
        law=controller.name,
        t=times,
        q=rows(q),
        q_ref=np.array(q_ref),
        dq_ref=np.array(dq_ref),
        ddq_ref=np.array(ddq_ref),
        torque=torque,
        dq=rows(dq),
        velocity_estimate=rows(dq_hat),
        w_hat=rows(w_hat) if has_w else None,
        w_true=w_true,
        joints=getattr(plant, 'joint_names', None),
    )
