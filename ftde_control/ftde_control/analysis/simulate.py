"""Sampled-data closed loop: a controller at a fixed rate on a plant with held torque."""

from __future__ import annotations

import numpy as np

from ..core.errors import ParameterError
from ..core.laws import Controller
from .metrics import RunRecord


def simulate(controller: Controller, plant, reference, duration: float, rate_hz: float = 1000.0,
             inertia_bar=None) -> RunRecord:
    """Run ``controller`` on ``plant`` for ``duration`` seconds at ``rate_hz``.

    At each sample t_k the controller reads the plant's position (and velocity, if it is a
    state-feedback law), its torque is held until t_{k+1} while the plant integrates.
    The plant's true uncertainty ``w = q̈ − M̄⁻¹τ`` is recorded for the L2-gain metric.

    Args:
        controller: any law from :func:`ftde_control.core.make_controller`.
        plant: a ``ftde_sim.plants.Plant`` already reset to its initial state.
        reference: object with ``sample(t) -> (q_d, q̇_d, q̈_d)``.
        duration: simulated seconds (> 0).
        rate_hz: controller rate, Hz (> 0).
        inertia_bar: M̄ (n, n) defining w; defaults to the controller's own M̄, else
            no ``w`` is recorded (FIDC has none).

    Returns:
        :class:`RunRecord` with N = round(duration·rate_hz) + 1 samples.
    """
    if not duration > 0.0 or not rate_hz > 0.0:
        raise ParameterError(f'duration and rate_hz must be > 0, got {duration!r}, {rate_hz!r}')
    dt = 1.0 / rate_hz
    count = int(round(duration * rate_hz)) + 1
    n = plant.n_joints
    times = plant.time + dt * np.arange(count)
    if inertia_bar is None:
        inertia_bar = getattr(controller, 'inertia_bar', None)
    inertia_bar_inv = None if inertia_bar is None else np.linalg.inv(np.asarray(inertia_bar, dtype=float))
    q, dq, torque, w_hat, dq_hat = (np.empty((count, n)) for _ in range(5))
    q_ref, dq_ref, ddq_ref = (np.empty((count, n)) for _ in range(3))
    w_true = np.full((count, n), np.nan)
    controller.reset(times[0], plant.position)
    for k, t in enumerate(times):
        qd, dqd, ddqd = reference.sample(t)
        position, velocity = plant.position, plant.velocity
        tau = controller.step(t, position, qd, dqd, ddqd, velocity)
        q[k], dq[k], torque[k] = position, velocity, tau
        q_ref[k], dq_ref[k], ddq_ref[k] = qd, dqd, ddqd
        w_hat[k], dq_hat[k] = controller.uncertainty_estimate, controller.velocity_estimate
        if inertia_bar_inv is not None:
            w_true[k] = plant.acceleration(tau) - inertia_bar_inv @ tau
        plant.step(tau, dt)
    return RunRecord(law=controller.name, t=times, q=q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref,
                     torque=torque, dq=dq, velocity_estimate=dq_hat,
                     w_hat=w_hat if inertia_bar_inv is not None else None,
                     w_true=w_true if inertia_bar_inv is not None else None)
