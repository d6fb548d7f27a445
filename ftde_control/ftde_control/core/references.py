"""Reference trajectories ``q_d(t)`` with their first two derivatives."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError
from .params import joint_vector


@dataclass(frozen=True)
class SineReference:
    """``q_d = offset + amplitude · sin(2π frequency · t + phase)`` per joint.

    The paper's reference is ``SineReference(2, amplitude=1, frequency_hz=1)``.

    Attributes:
        n_joints: number of joints n.
        amplitude: rad, scalar or (n,).
        frequency_hz: Hz, scalar or (n,), >= 0.
        offset: rad, scalar or (n,).
        phase: rad, scalar or (n,).
    """

    n_joints: int
    amplitude: ArrayLike = 1.0
    frequency_hz: ArrayLike = 1.0
    offset: ArrayLike = 0.0
    phase: ArrayLike = 0.0

    def __post_init__(self) -> None:
        for name in ('amplitude', 'offset', 'phase'):
            object.__setattr__(self, name, joint_vector(name, getattr(self, name), self.n_joints, positive=False))
        frequency = joint_vector('frequency_hz', self.frequency_hz, self.n_joints, positive=False)
        if np.any(frequency < 0.0):
            raise ParameterError(f'frequency_hz must be >= 0, got {frequency.tolist()}')
        object.__setattr__(self, 'frequency_hz', frequency)
        object.__setattr__(self, '_omega', 2.0 * np.pi * frequency)

    def sample(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_d, q̇_d, q̈_d) at time ``t`` (s): shapes (n,), in rad, rad/s, rad/s²."""
        omega = self._omega
        angle = omega * t + self.phase
        s = np.sin(angle)
        return (self.offset + self.amplitude * s, self.amplitude * omega * np.cos(angle),
                -self.amplitude * omega * omega * s)


def paper_reference(n_joints: int = 2) -> SineReference:
    """The reference of the paper's Section 4: ``q_d = sin(2πt)`` on every joint."""
    return SineReference(n_joints, amplitude=1.0, frequency_hz=1.0)
