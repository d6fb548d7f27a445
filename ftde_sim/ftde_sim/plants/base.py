# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The interface every simulated arm offers to nodes and analyses."""

from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable

import numpy as np


class PlantError(ValueError):
    """A plant was given an invalid torque, period or configuration."""


@runtime_checkable
class Plant(Protocol):
    """An n-joint arm driven by joint torques held constant over each step.

    Attributes:
        n_joints: number of actuated joints n.
        joint_names: names of the joints, in the order of every array.
        time: simulated time, s.
        position: q, shape (n,), rad.
        velocity: q̇, shape (n,), rad/s.

    A plant may also offer ``step_floats(torque, dt) -> (q, q̇, q̈_start)``: :meth:`step` on a
    sequence of n floats, returning the state after the step and the start acceleration as
    lists of n floats. Offline simulations use it when present, to skip numpy conversions.
    """

    n_joints: int
    joint_names: Sequence[str]
    time: float
    position: np.ndarray
    velocity: np.ndarray

    def reset(self, q: np.ndarray, dq: np.ndarray, t: float = 0.0) -> None:
        """Set the state: q (n,) rad, q̇ (n,) rad/s, at time t (s)."""

    def step(self, torque: np.ndarray, dt: float) -> np.ndarray:
        """Apply ``torque`` (n,) N·m, held constant, for ``dt`` seconds.

        Returns:
            The true q̈ (n,) rad/s² at the start of the step (disturbance included): the ground
            truth of TDE, which the integrator computes anyway.
        """

    def acceleration(self, torque: np.ndarray) -> np.ndarray:
        """Return the true q̈ (n,) rad/s² under ``torque`` (n,) N·m, disturbance included."""

    def disturbance(self) -> np.ndarray:
        """Return the external disturbance τ_d (n,) N·m acting at the current state."""
