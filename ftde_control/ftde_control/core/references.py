# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Reference trajectories ``q_d(t)`` with their first two derivatives."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError
from .linalg import FloatArray
from .params import joint_vector

#: (q_d, q̇_d, q̈_d) in rad, rad/s, rad/s²
Sample = Tuple[FloatArray, FloatArray, FloatArray]


def _set(instance: object, **values: object) -> None:
    """Set the fields of a frozen dataclass from its own ``__init__``."""
    for name, value in values.items():
        object.__setattr__(instance, name, value)


# As in params.py, the references take scalars or sequences and store (n,) arrays: __init__ is
# written out (init=False) so that fields and arguments each have their own types.


@dataclass(frozen=True, init=False)
class SineReference:
    """``q_d = offset + amplitude · sin(2π frequency · t + phase)`` per joint.

    The paper's reference is ``SineReference(2, amplitude=1, frequency_hz=1)``.

    Attributes:
        n_joints: number of joints n.
        amplitude: rad, shape (n,) (given as one value or n).
        frequency_hz: Hz, >= 0, shape (n,) (one value or n).
        offset: rad, shape (n,) (one value or n).
        phase: rad, shape (n,) (one value or n).
    """

    n_joints: int
    amplitude: FloatArray
    frequency_hz: FloatArray
    offset: FloatArray
    phase: FloatArray
    _omega: FloatArray = field(repr=False, compare=False)

    def __init__(
        self,
        n_joints: int,
        amplitude: ArrayLike = 1.0,
        frequency_hz: ArrayLike = 1.0,
        offset: ArrayLike = 0.0,
        phase: ArrayLike = 0.0,
    ) -> None:
        frequency = joint_vector('frequency_hz', frequency_hz, n_joints, positive=False)
        if np.any(frequency < 0.0):
            raise ParameterError(
                f'frequency_hz must be >= 0, got {frequency.tolist()}', fields=('frequency_hz',)
            )
        _set(
            self,
            n_joints=n_joints,
            amplitude=joint_vector('amplitude', amplitude, n_joints, positive=False),
            frequency_hz=frequency,
            offset=joint_vector('offset', offset, n_joints, positive=False),
            phase=joint_vector('phase', phase, n_joints, positive=False),
            _omega=2.0 * np.pi * frequency,
        )

    def sample(self, t: ArrayLike) -> Sample:
        """(q_d, q̇_d, q̈_d) at time ``t`` (s): shapes (n,), in rad, rad/s, rad/s².

        A column of times, shape (N, 1), gives rows: shapes (N, n).
        """
        omega = self._omega
        angle = omega * np.asarray(t, dtype=float) + self.phase
        s = np.sin(angle)
        return (
            self.offset + self.amplitude * s,
            self.amplitude * omega * np.cos(angle),
            -self.amplitude * omega * omega * s,
        )


def paper_reference(n_joints: int = 2) -> SineReference:
    """Return the reference of the paper's Section 4: ``q_d = sin(2πt)`` on every joint."""
    return SineReference(n_joints, amplitude=1.0, frequency_hz=1.0)


@dataclass(frozen=True, init=False)
class HoldReference:
    """A constant position ``q_d = position`` (rad, (n,)) with zero velocity and acceleration."""

    n_joints: int
    position: FloatArray

    def __init__(self, n_joints: int, position: ArrayLike = 0.0) -> None:
        _set(
            self,
            n_joints=n_joints,
            position=joint_vector('position', position, n_joints, positive=False),
        )

    def sample(self, t: ArrayLike) -> Sample:
        """(q_d, 0, 0); broadcasts like :meth:`SineReference.sample`."""
        if type(t) is float or np.ndim(t) == 0:  # one sample time, as a controller asks
            return self.position.copy(), np.zeros(self.n_joints), np.zeros(self.n_joints)
        shape = np.broadcast(np.asarray(t, dtype=float), self.position).shape
        return np.broadcast_to(self.position, shape).copy(), np.zeros(shape), np.zeros(shape)


@dataclass(frozen=True, init=False)
class MultiSineReference:
    """``q_d = offset + Σ_k a_k sin(2π f_k t + φ_k)``, the same sum on every joint.

    Attributes:
        n_joints: number of joints n.
        amplitudes: rad, one per component.
        frequencies_hz: Hz, one per component.
        phases: rad, one per component (default zeros).
        offset: rad, shape (n,) (given as one value or n).
    """

    n_joints: int
    amplitudes: Tuple[float, ...]
    frequencies_hz: Tuple[float, ...]
    phases: Optional[Tuple[float, ...]]
    offset: FloatArray
    _components: Tuple[FloatArray, FloatArray, FloatArray] = field(repr=False, compare=False)

    def __init__(
        self,
        n_joints: int,
        amplitudes: Sequence[float] = (0.5, 0.3, 0.2),
        frequencies_hz: Sequence[float] = (0.2, 0.5, 1.1),
        phases: Optional[Sequence[float]] = None,
        offset: ArrayLike = 0.0,
    ) -> None:
        amplitude_array = np.asarray(amplitudes, dtype=float).ravel()
        frequencies = np.asarray(frequencies_hz, dtype=float).ravel()
        phase_array = (
            np.zeros_like(amplitude_array)
            if phases is None
            else np.asarray(phases, dtype=float).ravel()
        )
        if (
            not (amplitude_array.size == frequencies.size == phase_array.size)
            or amplitude_array.size == 0
        ):
            raise ParameterError(
                'amplitudes, frequencies_hz and phases must have the same, non-zero length',
                fields=('amplitudes', 'frequencies_hz', 'phases'),
            )
        if np.any(frequencies < 0.0) or not np.all(
            np.isfinite(np.concatenate([amplitude_array, frequencies, phase_array]))
        ):
            raise ParameterError(
                'amplitudes, frequencies_hz and phases must be finite, and frequencies_hz >= 0',
                fields=('amplitudes', 'frequencies_hz', 'phases'),
            )
        _set(
            self,
            n_joints=n_joints,
            amplitudes=tuple(amplitude_array.tolist()),
            frequencies_hz=tuple(frequencies.tolist()),
            phases=None if phases is None else tuple(phase_array.tolist()),
            offset=joint_vector('offset', offset, n_joints, positive=False),
            _components=(amplitude_array, 2.0 * np.pi * frequencies, phase_array),
        )

    def sample(self, t: ArrayLike) -> Sample:
        """(q_d, q̇_d, q̈_d); broadcasts like :meth:`SineReference.sample`."""
        amplitudes, omegas, phases = self._components
        # components on a new last axis, summed away
        times = np.asarray(t, dtype=float)[..., np.newaxis]
        angle = omegas * times + phases
        s, c = np.sin(angle), np.cos(angle)
        q = (amplitudes * s).sum(axis=-1)
        dq = (amplitudes * omegas * c).sum(axis=-1)
        ddq = -(amplitudes * omegas**2 * s).sum(axis=-1)
        shape = np.broadcast(q, self.offset).shape
        return (
            self.offset + q,
            np.broadcast_to(dq, shape).copy(),
            np.broadcast_to(ddq, shape).copy(),
        )


class TrajectoryReference:
    """A joint trajectory through waypoints, quintic between them.

    The trajectory is C² where the accelerations are given.

    Args:
        times: waypoint times, s, strictly increasing, shape (m,).
        positions: (m, n) rad.
        velocities: (m, n) rad/s, or ``None`` for all unknown. Unknown (NaN) entries are filled
            in: by central differences of the positions at interior waypoints, zero at the ends.
        accelerations: (m, n) rad/s², or ``None``; unknown (NaN) entries are zero.

    Known values are kept as given, so a trajectory that starts from the current reference
    state (as the controller's ``~/reference`` does) keeps its velocity and acceleration there.
    Before the first waypoint the reference holds it; after the last, it holds the last.

    Raises:
        ParameterError: shapes disagree, times do not increase strictly, or a value is infinite
            (or a position unknown).
    """

    def __init__(
        self,
        times: ArrayLike,
        positions: ArrayLike,
        velocities: Optional[ArrayLike] = None,
        accelerations: Optional[ArrayLike] = None,
    ) -> None:
        times = np.asarray(times, dtype=float)
        positions = np.asarray(positions, dtype=float)
        if (
            times.ndim != 1
            or positions.ndim != 2
            or positions.shape[0] != times.size
            or times.size < 1
        ):
            raise ParameterError(
                'trajectory needs times (m,) and positions (m, n) with m >= 1',
                fields=('times', 'positions'),
            )
        if (
            np.any(np.diff(times) <= 0.0)
            or not np.all(np.isfinite(positions))
            or not np.all(np.isfinite(times))
        ):
            raise ParameterError(
                'trajectory times must increase strictly and all values be finite',
                fields=('times', 'positions'),
            )
        unknown = np.full_like(positions, np.nan)
        velocities = unknown if velocities is None else np.asarray(velocities, dtype=float)
        accelerations = unknown if accelerations is None else np.asarray(accelerations, dtype=float)
        if velocities.shape != positions.shape or accelerations.shape != positions.shape:
            raise ParameterError(
                'velocities and accelerations must have the shape of positions',
                fields=('velocities', 'accelerations'),
            )
        estimated = np.zeros_like(positions)
        if times.size > 2:
            estimated[1:-1] = (positions[2:] - positions[:-2]) / (times[2:] - times[:-2])[
                :, np.newaxis
            ]
        velocities = np.where(np.isnan(velocities), estimated, velocities)
        accelerations = np.where(np.isnan(accelerations), 0.0, accelerations)
        if not (np.all(np.isfinite(velocities)) and np.all(np.isfinite(accelerations))):
            raise ParameterError(
                'trajectory velocities and accelerations must be finite (or NaN for unknown)',
                fields=('velocities', 'accelerations'),
            )
        self.n_joints = positions.shape[1]
        self.times, self.positions, self.velocities, self.accelerations = (
            times,
            positions,
            velocities,
            accelerations,
        )

    def sample(self, t: float) -> Sample:
        """(q_d, q̇_d, q̈_d) at a scalar time ``t`` (s)."""
        times = self.times
        if t <= times[0] or times.size == 1:
            return self.positions[0].copy(), np.zeros(self.n_joints), np.zeros(self.n_joints)
        if t >= times[-1]:
            return self.positions[-1].copy(), np.zeros(self.n_joints), np.zeros(self.n_joints)
        i = int(np.searchsorted(times, t, side='right')) - 1
        h = times[i + 1] - times[i]
        s = (t - times[i]) / h
        p0, p1 = self.positions[i], self.positions[i + 1]
        v0, v1 = self.velocities[i] * h, self.velocities[i + 1] * h
        a0, a1 = self.accelerations[i] * h * h, self.accelerations[i + 1] * h * h
        # quintic Hermite basis on s in [0, 1] and its first two derivatives
        c0 = p0
        c1 = v0
        c2 = a0 / 2.0
        c3 = 10 * (p1 - p0) - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1
        c4 = -15 * (p1 - p0) + 8 * v0 + 7 * v1 + 1.5 * a0 - a1
        c5 = 6 * (p1 - p0) - 3 * (v0 + v1) - 0.5 * a0 + 0.5 * a1
        q = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        dq = (c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))) / h
        ddq = (2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))) / (h * h)
        return q, dq, ddq
