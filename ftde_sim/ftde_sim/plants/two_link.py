# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The two-link arm of eq. (23) as a simulated plant: RK4 under a held torque, compiled.

The arm's parameters and its pure-Python model (:class:`ftde_control.models.TwoLinkModel`,
FIDC's nominal model) live in the controller package; this plant integrates the same
equations from the model's :attr:`~ftde_control.models.TwoLinkModel.constants`, and a test
holds the compiled kernels equal to the model.

The forward dynamics and the RK4 step are compiled with numba: they are the inner loop of
every offline run (4 evaluations per 1 ms step), where CPython spent ~4 µs a step on a
hundred float operations and numba spends ~0.3 µs. ``cache=True`` keeps the machine code
next to this file, so only the first import on a machine pays the ~1 s compilation (later
imports load it in ~0.2 s). With ``error_model='numpy'`` a blow-up gives inf/nan, which
:meth:`TwoLinkPlant.step` reports as divergence, rather than a ZeroDivisionError.
The kernels are plain Python: ``NUMBA_DISABLE_JIT=1`` runs them interpreted (a test compares).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Sequence, Tuple, Union

import numpy as np
from numba import float64, int64, njit, types
from numpy.typing import ArrayLike, NDArray

from ftde_control.models.two_link import TABLE1_ACTUAL, TwoLinkModel, TwoLinkParameters

from .actuators import COULOMB_SWEEPS, NO_ACTUATORS, ActuatorDynamics
from .base import PlantError

# Explicit signatures compile (or load from the cache) at import, so no step pays for it later.
_PAIR, _TRIPLE, _QUAD = (
    types.UniTuple(float64, 2),
    types.UniTuple(float64, 3),
    types.UniTuple(float64, 4),
)
_CONSTANTS = types.UniTuple(float64, 6)
#: (J1, J2, b1, b2, f_c1, f_c2) of :meth:`TwoLinkPlant.actuators`
_ACTUATORS = types.UniTuple(float64, 6)
_COULOMB_SWEEPS = COULOMB_SWEEPS
_KERNEL: Dict[str, Any] = {'cache': True, 'nogil': True, 'error_model': 'numpy'}


@njit(_TRIPLE(_CONSTANTS, float64), **_KERNEL)
def _inertia(constants, q2):
    """``(m11, m12, m22)`` of eq. (23) at q2 (kg·m²)."""
    m11_const, m12_const, m22, coupling, _, _ = constants
    c2 = math.cos(q2)
    return m11_const + 2.0 * coupling * c2, m12_const + coupling * c2, m22


@njit(_PAIR(_CONSTANTS, float64, float64, float64), **_KERNEL)
def _coriolis(constants, q2, dq1, dq2):
    """``C(q, q̇) q̇`` of eq. (23) (N·m), with ``b = m2 r1 r2 sin q2``."""
    b = constants[3] * math.sin(q2)
    return -2.0 * b * dq2 * dq1 - b * dq2 * dq2, b * dq1 * dq1


@njit(_PAIR(_CONSTANTS, float64, float64), **_KERNEL)
def _gravity(constants, q1, q2):
    """``G(q)`` of point masses (N·m); zero without gravity, as in eq. (23)."""
    g1, g2 = constants[4], constants[5]
    if g1 == 0.0 and g2 == 0.0:
        return 0.0, 0.0
    c12 = math.cos(q1 + q2)
    return g1 * math.cos(q1) + g2 * c12, g2 * c12


@njit(_PAIR(_CONSTANTS, float64, float64, float64, float64), **_KERNEL)
def _bias(constants, q1, q2, dq1, dq2):
    """``C(q, q̇) q̇ + G(q)`` of eq. (23) (N·m)."""
    c1, c2 = _coriolis(constants, q2, dq1, dq2)
    g1, g2 = _gravity(constants, q1, q2)
    return c1 + g1, c2 + g2


@njit(_PAIR(_CONSTANTS, float64, float64, float64, float64, float64, float64), **_KERNEL)
def _forward_dynamics(constants, q1, q2, dq1, dq2, f1, f2):
    """Solve ``M q̈ = f − C q̇ − G`` of eq. (23) by the explicit 2×2 inverse (plain floats)."""
    m11, m12, m22 = _inertia(constants, q2)
    h1, h2 = _bias(constants, q1, q2, dq1, dq2)
    r1, r2 = f1 - h1, f2 - h2
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@njit(float64(_TRIPLE, float64, float64, float64), **_KERNEL)
def add_disturbance(coefficients, torque, q, dq):
    """``τ + τ_d`` on one joint, with the disturbance of Section 4 ``τ_d = a q̇² + b q + c`` (N·m).

    ``coefficients`` is (a, b, c) in N·m·s², N·m/rad, N·m; τ in N·m, q in rad, q̇ in rad/s.
    The one definition of τ_d: the RK4 kernel calls it at every stage, :class:`PaperDisturbance`
    with τ = 0. The sum runs left to right from τ, as the kernel always summed it, so that
    simulated runs stay bit-identical.
    """
    a, b, c = coefficients
    return torque + a * dq * dq + b * q + c


# The same function interpreted, for scalar calls from Python: numba's dispatch costs ~0.8 µs a
# call, the interpreted function ~0.3 µs. Without the JIT (NUMBA_DISABLE_JIT) it is the function.
_add_disturbance_interpreted = getattr(add_disturbance, 'py_func', add_disturbance)


@njit(
    _PAIR(_CONSTANTS, _ACTUATORS, float64, float64, float64, float64, float64, float64), **_KERNEL
)
def _actuated_dynamics(constants, actuators, q1, q2, dq1, dq2, f1, f2):
    """Solve ``(M + diag(J)) q̈ = f − B q̇ − C q̇ − G`` (rad/s²): eq. (23) with its drives.

    ``actuators`` is (J1, J2, b1, b2, f_c1, f_c2) (:meth:`TwoLinkPlant.actuators`): the
    reflected rotor inertias (kg·m²) and viscous frictions (N·m·s/rad) enter here; the Coulomb
    frictions are in f. With all zero it is :func:`_forward_dynamics`, bit for bit.
    """
    m11, m12, m22 = _inertia(constants, q2)
    m11 += actuators[0]
    m22 += actuators[1]
    h1, h2 = _bias(constants, q1, q2, dq1, dq2)
    r1, r2 = f1 - actuators[2] * dq1 - h1, f2 - actuators[3] * dq2 - h2
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@njit(
    _PAIR(_CONSTANTS, _ACTUATORS, float64, float64, float64, float64, float64, float64), **_KERNEL
)
def _coulomb_pair(constants, actuators, q2, v1, v2, a1, a2, h):
    """Return the Coulomb torques (N·m) held over a substep of h s (time-stepping stiction).

    :func:`ftde_sim.plants.actuators.coulomb_torques` on two joints, compiled: the torque that
    brings each joint to rest at the substep's end, bounded by ±f_c. ``(a1, a2)`` is q̈ without
    Coulomb friction at the substep's start (rad/s²), ``(v1, v2)`` q̇ (rad/s).
    """
    limit1, limit2 = actuators[4], actuators[5]
    m11, m12, m22 = _inertia(constants, q2)
    m11 += actuators[0]
    m22 += actuators[1]
    det = m11 * m22 - m12 * m12
    w11, w12, w22 = m22 / det, -m12 / det, m11 / det
    t1, t2 = v1 / h + a1, v2 / h + a2
    c1, c2 = 0.0, 0.0
    for _ in range(_COULOMB_SWEEPS):
        if limit1 > 0.0:
            c1 = min(max(c1 - (t1 + w11 * c1 + w12 * c2) / w11, -limit1), limit1)
        if limit2 > 0.0:
            c2 = min(max(c2 - (t2 + w12 * c1 + w22 * c2) / w22, -limit2), limit2)
    return c1, c2


@njit(
    types.Tuple((_QUAD, _PAIR))(
        _CONSTANTS, _TRIPLE, _ACTUATORS, _QUAD, float64, float64, float64, int64
    ),
    **_KERNEL,
)
def _rk4_held_torque(constants, disturbance, actuators, state, tau1, tau2, h, substeps):
    """``substeps`` classic RK4 steps of length h (s) under the held torque τ plus τ_d.

    ``disturbance`` is (a, b, c) of ``τ_d = a q̇² + b q + c`` per joint
    (:func:`add_disturbance`, evaluated at each stage's state); ``actuators`` is
    (J1, J2, b1, b2, f_c1, f_c2): rotor inertia and viscous friction act at each stage
    (:func:`_actuated_dynamics`), the Coulomb friction is computed at each substep's start
    (:func:`_coulomb_pair`) and held over it, so that the stages integrate smooth dynamics.
    ``state`` is (q1, q2, q̇1, q̇2). Returns the new state and the acceleration at the start
    (rad/s²).
    """
    q1, q2, v1, v2 = state
    half = 0.5 * h
    sixth = h / 6.0
    start1, start2 = 0.0, 0.0
    dry = actuators[4] > 0.0 or actuators[5] > 0.0
    for i in range(substeps):
        d1 = add_disturbance(disturbance, tau1, q1, v1)
        d2 = add_disturbance(disturbance, tau2, q2, v2)
        a11, a12 = _actuated_dynamics(constants, actuators, q1, q2, v1, v2, d1, d2)
        c1, c2 = 0.0, 0.0
        if dry:
            c1, c2 = _coulomb_pair(constants, actuators, q2, v1, v2, a11, a12, h)
            a11, a12 = _actuated_dynamics(constants, actuators, q1, q2, v1, v2, d1 + c1, d2 + c2)
        if i == 0:
            start1, start2 = a11, a12
        p1, p2, w1, w2 = q1 + half * v1, q2 + half * v2, v1 + half * a11, v2 + half * a12
        a21, a22 = _actuated_dynamics(
            constants,
            actuators,
            p1,
            p2,
            w1,
            w2,
            add_disturbance(disturbance, tau1, p1, w1) + c1,
            add_disturbance(disturbance, tau2, p2, w2) + c2,
        )
        p1, p2, u1, u2 = q1 + half * w1, q2 + half * w2, v1 + half * a21, v2 + half * a22
        a31, a32 = _actuated_dynamics(
            constants,
            actuators,
            p1,
            p2,
            u1,
            u2,
            add_disturbance(disturbance, tau1, p1, u1) + c1,
            add_disturbance(disturbance, tau2, p2, u2) + c2,
        )
        p1, p2, s1, s2 = q1 + h * u1, q2 + h * u2, v1 + h * a31, v2 + h * a32
        a41, a42 = _actuated_dynamics(
            constants,
            actuators,
            p1,
            p2,
            s1,
            s2,
            add_disturbance(disturbance, tau1, p1, s1) + c1,
            add_disturbance(disturbance, tau2, p2, s2) + c2,
        )
        q1 += sixth * (v1 + 2.0 * w1 + 2.0 * u1 + s1)
        q2 += sixth * (v2 + 2.0 * w2 + 2.0 * u2 + s2)
        v1 += sixth * (a11 + 2.0 * a21 + 2.0 * a31 + a41)
        v2 += sixth * (a12 + 2.0 * a22 + 2.0 * a32 + a42)
    return (q1, q2, v1, v2), (start1, start2)


@dataclass(frozen=True)
class PaperDisturbance:
    """The disturbance of Section 4, elementwise: ``τ_d = a q̇² + b q + c`` (N·m).

    The paper's values are a = 0.5, b = 0.2, c = 0.1; all zero disables it.
    """

    velocity_squared: float = 0.5
    position: float = 0.2
    constant: float = 0.1

    @property
    def coefficients(self) -> Tuple[float, float, float]:
        """(a, b, c) as floats, as :func:`add_disturbance` and the RK4 kernel take them."""
        return float(self.velocity_squared), float(self.position), float(self.constant)

    def __call__(self, q: float, dq: float) -> float:
        """τ_d (N·m) of one joint at q (rad), q̇ (rad/s), by :func:`add_disturbance`."""
        coefficients = (self.velocity_squared, self.position, self.constant)
        return float(_add_disturbance_interpreted(coefficients, 0.0, q, dq))


NO_DISTURBANCE = PaperDisturbance(0.0, 0.0, 0.0)


class TwoLinkPlant:
    """Eq. (23) plus τ_d, with the torque held over each step (ZOH, as a digital controller does).

    Integration is classic fourth-order Runge–Kutta with ``ceil(dt / max_step)`` equal
    substeps, so accuracy is set by ``max_step`` and not by the controller's rate. Under a
    held torque the dynamics are smooth: at the default 1 ms the paper's closed-loop run
    differs from one at 0.1 ms by ~1e-11 rad (test_two_link_plant.py), and open-loop
    steps agree with scipy's DOP853 at rtol 1e-12.

    Args:
        parameters: arm parameters (Table 1 actual values by default; ``gravity`` optional).
        disturbance: τ_d as a function of one joint's (q, q̇); :data:`NO_DISTURBANCE` disables it.
        max_step: largest integration substep, s.
        joint_names: names of the two joints.
        actuators: rotor inertia and viscous and Coulomb friction per joint
            (:class:`~ftde_sim.plants.actuators.ActuatorDynamics`), which eq. (23), and so the
            controller's model, does not have: J on M's diagonal and ``−b q̇`` at every RK4
            stage, the Coulomb torque (time-stepping stiction,
            :func:`~ftde_sim.plants.actuators.coulomb_torques`) at each substep's start, held
            over it. The viscous term is explicit within RK4: keep ``b h / (M_ii + J_i)`` well
            below RK4's limit of about 2.8 (on the Table 1 arm, 1/(M⁻¹)_ii ≥ 5.5 kg·m², so at
            h = 1 ms any b below ~10⁴ N·m·s/rad). :data:`~ftde_sim.plants.actuators.NO_ACTUATORS`
            (the default): none, the arm bit-identical to one without them.
    """

    n_joints = 2

    def __init__(
        self,
        parameters: TwoLinkParameters = TABLE1_ACTUAL,
        disturbance: PaperDisturbance = PaperDisturbance(),
        max_step: float = 1e-3,
        joint_names: Sequence[str] = ('joint1', 'joint2'),
        actuators: ActuatorDynamics = NO_ACTUATORS,
    ) -> None:
        if not max_step > 0.0:
            raise PlantError(f'max_step must be > 0, got {max_step!r}')
        if len(joint_names) != 2:
            raise PlantError(f'a two-link plant has 2 joint names, got {list(joint_names)}')
        self.model = TwoLinkModel(parameters)
        self.parameters = parameters
        self.disturbance_model = disturbance
        self._disturbance_constants = disturbance.coefficients
        self.max_step = float(max_step)
        self.joint_names = tuple(joint_names)
        #: the drives' rotor inertia and friction, one value per joint
        self.actuators = actuators.for_joints(2)
        a = self.actuators
        self._actuator_constants = (
            a.rotor_inertia + a.viscous_friction + a.coulomb_friction
        )  # (J1, J2, b1, b2, f_c1, f_c2), as the kernels take them
        self.time = 0.0
        self._state = (0.0, 0.0, 0.0, 0.0)

    @property
    def position(self) -> np.ndarray:
        """Joint positions q (2,), rad."""
        return np.array(self._state[:2])

    @property
    def velocity(self) -> np.ndarray:
        """Joint velocities q̇ (2,), rad/s."""
        return np.array(self._state[2:])

    def reset(self, q: ArrayLike, dq: ArrayLike = (0.0, 0.0), t: float = 0.0) -> None:
        """Place the arm at q (2,) rad with q̇ (2,) rad/s at time t (s)."""
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        if (
            q.shape != (2,)
            or dq.shape != (2,)
            or not (np.isfinite(q).all() and np.isfinite(dq).all())
        ):
            raise PlantError(f'reset needs finite q and dq of shape (2,), got {q!r}, {dq!r}')
        self._state = (float(q[0]), float(q[1]), float(dq[0]), float(dq[1]))
        self.time = float(t)

    def step(self, torque: np.ndarray, dt: float) -> np.ndarray:
        """Advance dt (s) under the held torque (2,) N·m; returns q̈ (2,) rad/s² at the start."""
        return np.array(self.step_floats(torque, dt)[2])

    def step_floats(
        self, torque: Union[Sequence[float], NDArray[np.float64]], dt: float
    ) -> Tuple[List[float], List[float], List[float]]:
        """:meth:`step` on 2 floats (N·m).

        Returns:
            (q rad, q̇ rad/s after the step; q̈ rad/s² at its start), lists of 2 floats.
        """
        if not dt > 0.0 or not math.isfinite(dt):
            raise PlantError(f'dt must be finite and > 0, got {dt!r}')
        tau1, tau2 = float(torque[0]), float(torque[1])
        if not (math.isfinite(tau1) and math.isfinite(tau2)):
            raise PlantError(f'torque must be finite, got {torque!r}')
        substeps = 1 if dt <= self.max_step else math.ceil(dt / self.max_step - 1e-9)
        state, start_acceleration = _rk4_held_torque(
            self.model.constants,
            self._disturbance_constants,
            self._actuator_constants,
            self._state,
            tau1,
            tau2,
            dt / substeps,
            substeps,
        )
        q1, q2, v1, v2 = state
        if not (
            math.isfinite(q1) and math.isfinite(q2) and math.isfinite(v1) and math.isfinite(v2)
        ):
            raise PlantError(
                f'the simulation diverged within this step (torque {torque!r}); state left at t = '
                f'{self.time:.6f} s'
            )
        self._state = state
        self.time += dt
        return [q1, q2], [v1, v2], list(start_acceleration)

    def acceleration(self, torque: np.ndarray) -> np.ndarray:
        """Return the true q̈ (2,) rad/s² now, under ``torque`` (2,) N·m plus τ_d.

        The drives' rotor inertia and friction included; the Coulomb friction is the one of a
        substep of ``max_step`` from now (what :meth:`step` applies over its first substep).
        """
        q1, q2, dq1, dq2 = self._state
        d = self.disturbance_model
        f1 = float(torque[0]) + d(q1, dq1)
        f2 = float(torque[1]) + d(q2, dq2)
        constants, actuators = self.model.constants, self._actuator_constants
        a1, a2 = _actuated_dynamics(constants, actuators, q1, q2, dq1, dq2, f1, f2)
        if actuators[4] > 0.0 or actuators[5] > 0.0:
            c1, c2 = _coulomb_pair(constants, actuators, q2, dq1, dq2, a1, a2, self.max_step)
            a1, a2 = _actuated_dynamics(constants, actuators, q1, q2, dq1, dq2, f1 + c1, f2 + c2)
        return np.array([a1, a2])

    def disturbance(self) -> np.ndarray:
        """τ_d (2,) N·m at the current state."""
        q1, q2, dq1, dq2 = self._state
        return np.array([self.disturbance_model(q1, dq1), self.disturbance_model(q2, dq2)])


def paper_two_link_plant(gravity: float = 0.0, max_step: float = 1e-3) -> TwoLinkPlant:
    """Build the plant of Section 4: Table 1 actual values and τ_d, at rest at q = (0.2, 0.2)."""
    parameters = (
        TABLE1_ACTUAL
        if gravity == 0.0
        else TwoLinkParameters(**{**TABLE1_ACTUAL.__dict__, 'gravity': gravity})
    )
    plant = TwoLinkPlant(parameters, PaperDisturbance(), max_step)
    plant.reset(np.array([0.2, 0.2]), np.zeros(2))
    return plant
