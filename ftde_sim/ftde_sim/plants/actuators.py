# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What a real arm's drives add to its rigid-body dynamics, and no controller's model knows.

Per joint i, with q̇ in rad/s and the torque τ_i at the joint (after the gear):

* **rotor inertia** J_i (kg·m², reflected: gear ratio² × the rotor's inertia), added to the
  diagonal of M(q): the arm's dynamics become ``(M(q) + diag(J)) q̈ + C q̇ + G = τ + τ_f``. The
  rotor spins at ratio × q̇_i relative to its housing, so its kinetic energy ½ J_i q̇_i² has no
  cross terms (the housing's share, the unreflected rotor inertia, is neglected), which is why
  it is a diagonal term and not an inertia added to a link;
* **viscous friction** ``−b_i q̇_i`` (b_i in N·m·s/rad);
* **Coulomb (dry) friction** of magnitude at most f_c,i (N·m), stiction-aware: see
  :func:`coulomb_torques`.

The plants (:class:`~ftde_sim.plants.TwoLinkPlant`, :class:`~ftde_sim.plants.PybulletArm`)
apply them inside each integration substep; :data:`NO_ACTUATORS` leaves them out (the arm
bit-identical to one built without them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np
from numba import float64, njit
from numpy.typing import NDArray

from .base import PlantError

#: projected Gauss–Seidel sweeps of :func:`coulomb_torques` where its active sets did not settle,
#: and of the two-link kernel (each sweep shrinks the error by at least m12²/(m11 m22) < 1)
COULOMB_SWEEPS = 40


@dataclass(frozen=True)
class ActuatorDynamics:
    """Per-joint rotor inertia (kg·m²), viscous (N·m·s/rad) and Coulomb (N·m) friction.

    Each field is a tuple of n floats ≥ 0, one per joint in the plant's joint order; build it
    with :meth:`per_joint` to give one value for all joints.
    """

    rotor_inertia: Tuple[float, ...] = ()
    viscous_friction: Tuple[float, ...] = ()
    coulomb_friction: Tuple[float, ...] = ()

    @classmethod
    def per_joint(
        cls,
        n_joints: int,
        rotor_inertia: Sequence[float] = (0.0,),
        viscous_friction: Sequence[float] = (0.0,),
        coulomb_friction: Sequence[float] = (0.0,),
    ) -> 'ActuatorDynamics':
        """Build it for ``n_joints`` joints: each argument has 1 value (for all) or n, all ≥ 0.

        Raises:
            PlantError: a length other than 1 or n, or a value not finite or negative.
        """
        fields = {}
        for name, values in (
            ('rotor_inertia', rotor_inertia),
            ('viscous_friction', viscous_friction),
            ('coulomb_friction', coulomb_friction),
        ):
            floats = [float(v) for v in values]
            if len(floats) not in (1, n_joints):
                raise PlantError(
                    f'{name} needs 1 or {n_joints} values (one per joint), got {floats}'
                )
            if not all(math.isfinite(v) and v >= 0.0 for v in floats):
                raise PlantError(f'{name} must be finite and >= 0, got {floats}')
            fields[name] = tuple(floats * n_joints if len(floats) == 1 else floats)
        return cls(**fields)

    def for_joints(self, n_joints: int) -> 'ActuatorDynamics':
        """Return these dynamics for n joints, checked: a field left empty is zeros.

        Raises:
            PlantError: a field of the wrong length or with a value not finite or ≥ 0.
        """
        return ActuatorDynamics.per_joint(
            n_joints,
            self.rotor_inertia or (0.0,),
            self.viscous_friction or (0.0,),
            self.coulomb_friction or (0.0,),
        )

    def is_none(self) -> bool:
        """Whether every value is zero (or none given): the rigid arm alone."""
        return not any(self.rotor_inertia + self.viscous_friction + self.coulomb_friction)

    def describe(self) -> str:
        """One line for a start-up log, with units."""
        if self.is_none():
            return 'no rotor inertia or friction'
        return (
            f'rotor inertia {list(self.rotor_inertia)} kg m^2, viscous friction '
            f'{list(self.viscous_friction)} N m s/rad, Coulomb friction '
            f'{list(self.coulomb_friction)} N m'
        )


#: the rigid arm alone: no rotor inertia, no friction
NO_ACTUATORS = ActuatorDynamics()


def coulomb_torques(
    inverse_mass: NDArray[np.float64],
    velocity: NDArray[np.float64],
    free_acceleration: NDArray[np.float64],
    limits: NDArray[np.float64],
    h: float,
) -> NDArray[np.float64]:
    """Coulomb friction torques (n,) N·m held over a substep of h s: time-stepping stiction.

    The friction on each joint is the torque that would bring that joint to rest at the end of
    the substep, bounded by ±f_c: ``v + h (a_free + W c) = 0`` on the joints that stick
    (``|c_i| ≤ f_c,i``), and ``c_i = −f_c,i sign(v_i⁺)`` on those that slide. That is a small
    box-constrained linear problem; it is solved by active sets (the sticking joints' equations
    solved exactly, a joint whose holding torque exceeds f_c set sliding, a sliding one that
    its friction would push through zero set sticking), then polished by
    :data:`COULOMB_SWEEPS` projected Gauss–Seidel sweeps. So a joint at rest under a torque
    below f_c stays at rest, one under more slides against f_c, and a sliding joint that comes
    to rest stops within one substep rather than chattering around zero velocity as
    ``−f_c sign(q̇)`` does (and with no smoothing velocity to choose, so no creep).

    Args:
        inverse_mass: W, the inverse of the arm's mass matrix plus rotor inertia (n, n), 1/(kg·m²).
        velocity: q̇ at the start of the substep (n,), rad/s.
        free_acceleration: q̈ without Coulomb friction at the start (n,), rad/s².
        limits: f_c (n,), N·m, ≥ 0.
        h: the substep, s.
    """
    return _coulomb_kernel(
        np.ascontiguousarray(inverse_mass, dtype=np.float64),
        np.ascontiguousarray(velocity, dtype=np.float64),
        np.ascontiguousarray(free_acceleration, dtype=np.float64),
        np.ascontiguousarray(limits, dtype=np.float64),
        float(h),
    )


@njit(
    float64[::1](float64[:, ::1], float64[::1], float64[::1], float64[::1], float64),
    cache=True,
    nogil=True,
)
def _coulomb_kernel(inverse_mass, velocity, free_acceleration, limits, h):
    """:func:`coulomb_torques`, compiled (numpy's per-call cost was ~150 µs a substep at n = 7)."""
    n = velocity.shape[0]
    torque = np.zeros(n)
    active = limits > 0.0
    if not np.any(active):
        return torque
    target = velocity / h + free_acceleration  # W c must make this zero where sticking
    stuck = active.copy()
    for _ in range(2 * n + 1):
        rows = np.flatnonzero(stuck)
        k = rows.shape[0]
        if k > 0:
            block = np.empty((k, k))
            rhs = np.empty(k)
            for r in range(k):
                i = rows[r]
                rhs[r] = target[i]
                for j in range(n):
                    if active[j] and not stuck[j]:  # a sliding joint's fixed friction
                        rhs[r] += inverse_mass[i, j] * torque[j]
                for c in range(k):
                    block[r, c] = inverse_mass[i, rows[c]]
            solved = np.linalg.solve(block, -rhs)
            for r in range(k):
                torque[rows[r]] = solved[r]
        residual = target + inverse_mass @ torque
        changed = False
        for i in range(n):
            if not active[i]:
                continue
            if stuck[i] and abs(torque[i]) > limits[i]:  # cannot hold it: it slides
                torque[i] = min(max(torque[i], -limits[i]), limits[i])
                stuck[i] = False
                changed = True
            elif not stuck[i] and residual[i] * torque[i] > 0.0:  # pushed through zero: sticks
                stuck[i] = True
                changed = True
        if not changed:
            return torque
    for _ in range(COULOMB_SWEEPS):  # no consistent active set found: polish
        for i in range(n):
            if active[i]:
                value = torque[i] - (target[i] + inverse_mass[i] @ torque) / inverse_mass[i, i]
                torque[i] = min(max(value, -limits[i]), limits[i])
    return torque
