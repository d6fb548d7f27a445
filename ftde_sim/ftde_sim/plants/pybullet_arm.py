# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A URDF arm simulated by PyBullet (DIRECT mode), behind the :class:`Plant` interface.

Torque control is real: the default velocity motors are disabled (zero force), link and
joint damping are set to zero, and every substep applies the held torque plus the
optional disturbance through ``TORQUE_CONTROL``.

**The drives' rotor inertia and friction** (:class:`~ftde_sim.plants.actuators.ActuatorDynamics`,
which neither the URDF nor the controller's model has) act within each substep of h. At the
substep's start the plant solves the arm's dynamics with them, on the actuated joints (the
held ones locked),

    ``(M_aa + diag(J) + h diag(B)) q̈ = τ + τ_d − b_a(q, q̇) − B q̇ + c``,

with ``c`` the Coulomb torques (time-stepping stiction,
:func:`~ftde_sim.plants.actuators.coulomb_torques`), and gives PyBullet the torque with which
its rigid arm has exactly that q̈: ``M_aa q̈ + b_a``. PyBullet then integrates it as it
integrates every torque (semi-implicit Euler), so the arm moves as ``M + diag(J)`` would, to
PyBullet's own accuracy. Why not the alternatives:

* **rotor inertia added to the link's inertia** (``changeDynamics(localInertiaDiagonal=...)``)
  is not the reflected rotor inertia: an inertia on the link turns with the link's absolute
  angular velocity, so it also enters M's rows of every joint before it (cross terms a rotor
  spinning at ratio × q̇_i relative to its housing does not have), and PyBullet takes it in the
  link's principal axes only, which a joint axis need not be;
* **−J q̈ from the previous substep's acceleration** is an explicit fixed-point iteration on q̈
  that diverges once J_i exceeds the joint's own inertia (the spectral radius of M⁻¹ diag(J)
  at ≥ 1), which is the usual case on a wrist joint;
* the viscous term is implicit in the velocity (the ``h diag(B)``: the friction of the
  substep's end velocity), so no damping is too stiff for a substep.

For the shipped Table 1 URDF, M(q) differs from eq. (23): link 2's inertia J2 about its
mass centre adds to m11, m12 and m22, whereas eq. (23) adds J2 to m22 only (a rotor-like
inertia a rigid link cannot have). So the PyBullet arm is a close plant, and the analytic
:class:`~ftde_sim.plants.TwoLinkPlant` is the exact one for reproducing the paper.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Optional, Sequence

import numpy as np
import pybullet

from ftde_control.models import STANDARD_GRAVITY

from .actuators import NO_ACTUATORS, ActuatorDynamics, coulomb_torques
from .base import PlantError
from .two_link import NO_DISTURBANCE, PaperDisturbance

#: the shipped Table 1 arm's gravity, m/s²: none, the paper simulates it horizontal (eq. (23))
PAPER_ARM_GRAVITY = (0.0, 0.0, 0.0)


def shipped_urdf(name: str = 'two_link.urdf') -> Path:
    """Path of a URDF shipped in this package (``ftde_sim/urdf/``)."""
    return Path(str(resources.files('ftde_sim') / 'urdf' / name))


#: PyBullet's one-degree-of-freedom joints (a continuous URDF joint is a revolute one here)
MOVABLE_JOINT_TYPES = (pybullet.JOINT_REVOLUTE, pybullet.JOINT_PRISMATIC)
#: N (N·m) with which a movable joint that is not actuated is held where it was reset
HOLDING_FORCE = 1e5


class PybulletArm:
    """An arm from a URDF: the named movable joints are torque-controlled, the others held.

    ``joint_names`` selects the actuated joints, in any order (the arrays follow it); the URDF's
    other movable joints (a gripper's fingers, a joint left out) are held at their reset
    positions by stiff position motors, as if locked. The model quantities (M(q), the true q̈)
    are those of the actuated joints with the others locked: PyBullet's full-model calls are
    made on every degree of freedom, in its own order, and the actuated rows taken out.

    Args:
        urdf: URDF path (the Table 1 two-link arm by default).
        gravity: gravitational acceleration (x, y, z) in the URDF's root frame, m/s², 3 values;
            ``None``, :data:`PAPER_ARM_GRAVITY` (none) for the shipped Table 1 arm (``urdf``
            ``None``), which the paper simulates horizontal, and ``STANDARD_GRAVITY``
            (0, 0, −9.81), z up, for any other URDF. The shipped arm moves in the x-y plane
            about z axes: (0, −9.81, 0) hangs it vertically, a z component exerts no torque.
        disturbance: τ_d per joint from that joint's (q, q̇); :data:`NO_DISTURBANCE` disables it.
        max_step: largest physics substep, s.
        joint_names: the joints to actuate, in array order (default: all movable joints,
            revolute, continuous and prismatic, in the URDF's order).
        actuators: rotor inertia and viscous and Coulomb friction per actuated joint, in
            ``joint_names`` order (see the module docstring for how they act);
            :data:`~ftde_sim.plants.actuators.NO_ACTUATORS` (the default), none: the torque
            goes to PyBullet as it is.
    """

    def __init__(
        self,
        urdf: Optional[Path] = None,
        gravity: Optional[Sequence[float]] = None,
        disturbance: PaperDisturbance = NO_DISTURBANCE,
        max_step: float = 1e-3,
        joint_names: Optional[Sequence[str]] = None,
        actuators: ActuatorDynamics = NO_ACTUATORS,
    ) -> None:
        if not max_step > 0.0:
            raise PlantError(f'max_step must be > 0, got {max_step!r}')
        if gravity is None:
            gravity = PAPER_ARM_GRAVITY if urdf is None else STANDARD_GRAVITY
        gravity_vector = np.array(gravity, dtype=float)
        if gravity_vector.shape != (3,) or not np.all(np.isfinite(gravity_vector)):
            raise PlantError(f'gravity must be 3 finite values (x, y, z), m/s², got {gravity!r}')
        urdf = shipped_urdf() if urdf is None else Path(urdf)
        if not urdf.is_file():
            raise PlantError(f'URDF not found: {urdf}')
        self._client = pybullet.connect(pybullet.DIRECT)
        try:
            self._robot = pybullet.loadURDF(
                str(urdf),
                useFixedBase=True,
                physicsClientId=self._client,
                flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
            )
        except pybullet.error as error:
            pybullet.disconnect(self._client)
            raise PlantError(f'PyBullet cannot load {urdf}: {error}') from error
        movable = {}
        for index in range(pybullet.getNumJoints(self._robot, physicsClientId=self._client)):
            info = pybullet.getJointInfo(self._robot, index, physicsClientId=self._client)
            if info[2] in MOVABLE_JOINT_TYPES:
                movable[info[1].decode()] = index
        names = list(movable) if joint_names is None else list(joint_names)
        missing = [n for n in names if n not in movable]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if missing or repeated or not names:
            self.close()
            raise PlantError(
                f'URDF {urdf}: joint(s) {missing or repeated or names} '
                f'{"given twice" if repeated and not missing else "not movable there"}; '
                f'its movable joints are {list(movable)}'
            )
        self.joint_names = tuple(names)
        self.n_joints = len(names)
        self._indices = [movable[n] for n in names]
        #: every movable joint, in PyBullet's order (its full-model calls take them all)
        self._all_indices = sorted(movable.values())
        self._held_indices = [i for i in self._all_indices if i not in self._indices]
        # where the actuated joints sit in PyBullet's vectors of every degree of freedom
        self._slots = [self._all_indices.index(i) for i in self._indices]
        try:
            #: the drives' rotor inertia and friction, one value per actuated joint
            self.actuators = actuators.for_joints(self.n_joints)
        except PlantError:
            self.close()
            raise
        self._rotor_inertia = np.array(self.actuators.rotor_inertia)
        self._viscous = np.array(self.actuators.viscous_friction)
        self._coulomb = np.array(self.actuators.coulomb_friction)
        self.disturbance_model = disturbance
        self.max_step = float(max_step)
        #: gravitational acceleration in the root frame, (3,), m/s²
        self.gravity = gravity_vector
        self.gravity.setflags(write=False)
        pybullet.setGravity(*self.gravity.tolist(), physicsClientId=self._client)
        pybullet.setTimeStep(self.max_step, physicsClientId=self._client)
        for link in range(-1, pybullet.getNumJoints(self._robot, physicsClientId=self._client)):
            pybullet.changeDynamics(
                self._robot,
                link,
                linearDamping=0.0,
                angularDamping=0.0,
                jointDamping=0.0,
                physicsClientId=self._client,
            )
        # disable the default velocity motors, or they would hold the joints
        pybullet.setJointMotorControlArray(
            self._robot,
            self._indices,
            pybullet.VELOCITY_CONTROL,
            forces=[0.0] * self.n_joints,
            physicsClientId=self._client,
        )
        self._hold_others()
        self._step_size = self.max_step
        self.time = 0.0

    def _hold_others(self) -> None:
        """Hold the movable joints that are not actuated where they are now."""
        if not self._held_indices:
            return
        states = pybullet.getJointStates(
            self._robot, self._held_indices, physicsClientId=self._client
        )
        pybullet.setJointMotorControlArray(
            self._robot,
            self._held_indices,
            pybullet.POSITION_CONTROL,
            targetPositions=[state[0] for state in states],
            forces=[HOLDING_FORCE] * len(self._held_indices),
            physicsClientId=self._client,
        )

    def close(self) -> None:
        """Disconnect from the physics server."""
        if self._client is not None and pybullet.isConnected(self._client):
            pybullet.disconnect(self._client)
        self._client = None

    def _states(self):
        return pybullet.getJointStates(self._robot, self._indices, physicsClientId=self._client)

    @property
    def position(self) -> np.ndarray:
        """Joint positions q (n,), rad."""
        return np.array([s[0] for s in self._states()])

    @property
    def velocity(self) -> np.ndarray:
        """Joint velocities q̇ (n,), rad/s."""
        return np.array([s[1] for s in self._states()])

    def reset(self, q: np.ndarray, dq: Optional[np.ndarray] = None, t: float = 0.0) -> None:
        """Set q (n,) rad and q̇ (n,) rad/s (default at rest) at time t (s)."""
        q = np.asarray(q, dtype=float)
        dq = np.zeros(self.n_joints) if dq is None else np.asarray(dq, dtype=float)
        if (
            q.shape != (self.n_joints,)
            or dq.shape != (self.n_joints,)
            or not np.all(np.isfinite([q, dq]))
        ):
            raise PlantError(f'reset needs finite q and dq of shape ({self.n_joints},)')
        for index, position, velocity in zip(self._indices, q, dq):
            pybullet.resetJointState(
                self._robot, index, float(position), float(velocity), physicsClientId=self._client
            )
        for index in self._held_indices:  # at rest where they are
            position = pybullet.getJointState(self._robot, index, physicsClientId=self._client)[0]
            pybullet.resetJointState(
                self._robot, index, position, 0.0, physicsClientId=self._client
            )
        self._hold_others()
        self.time = float(t)

    def disturbance(self) -> np.ndarray:
        """Return τ_d (n,) N·m at the current state."""
        d = self.disturbance_model
        return np.array([d(s[0], s[1]) for s in self._states()])

    def step(self, torque: np.ndarray, dt: float) -> np.ndarray:
        """Apply ``torque`` (n,) N·m held for ``dt`` s; returns the true q̈ at the start (n,)."""
        torque = np.asarray(torque, dtype=float)
        if not dt > 0.0 or not math.isfinite(dt):
            raise PlantError(f'dt must be finite and > 0, got {dt!r}')
        if torque.shape != (self.n_joints,) or not np.all(np.isfinite(torque)):
            raise PlantError(f'torque must be finite with shape ({self.n_joints},), got {torque!r}')
        substeps = max(1, math.ceil(dt / self.max_step - 1e-9))
        step_size = dt / substeps
        if step_size != self._step_size:
            pybullet.setTimeStep(step_size, physicsClientId=self._client)
            self._step_size = step_size
        disturbed = self.disturbance_model is not NO_DISTURBANCE
        actuated = not self.actuators.is_none()
        start_acceleration = None if actuated else self.acceleration(torque)
        for _ in range(substeps):
            forces = torque + self.disturbance() if disturbed else torque
            if actuated:
                acceleration, forces = self._with_actuators(forces, step_size)
                if start_acceleration is None:
                    start_acceleration = acceleration
            pybullet.setJointMotorControlArray(
                self._robot,
                self._indices,
                pybullet.TORQUE_CONTROL,
                forces=forces.tolist(),
                physicsClientId=self._client,
            )
            pybullet.stepSimulation(physicsClientId=self._client)
        if not np.all(np.isfinite(self.position)):
            raise PlantError('the PyBullet simulation diverged')
        self.time += dt
        assert start_acceleration is not None  # substeps >= 1
        return start_acceleration

    def _full(self, q: np.ndarray) -> list:
        """Return every degree of freedom's position, in PyBullet's order.

        ``q`` (n,) for the actuated joints; the held ones where they are.
        """
        states = pybullet.getJointStates(
            self._robot, self._all_indices, physicsClientId=self._client
        )
        full = [state[0] for state in states]
        for slot, value in zip(self._slots, np.asarray(q, dtype=float).tolist()):
            full[slot] = value
        return full

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) (n, n), kg·m², of the actuated joints in their order, from PyBullet's model."""
        full = np.array(
            pybullet.calculateMassMatrix(self._robot, self._full(q), physicsClientId=self._client)
        )
        return full[np.ix_(self._slots, self._slots)]

    def _rigid_model(self):
        """M_aa (n, n) kg·m² and b_a (n,) N·m of the actuated joints now, the held ones locked.

        ``b`` is the bias of PyBullet's inverse dynamics at zero acceleration (C q̇ + G), on
        every degree of freedom; returns (M_aa, b_a, q̇_a rad/s).
        """
        states = pybullet.getJointStates(
            self._robot, self._all_indices, physicsClientId=self._client
        )
        q_full = [state[0] for state in states]
        dq_full = [state[1] for state in states]
        for index in self._held_indices:  # locked: no velocity of their own
            dq_full[self._all_indices.index(index)] = 0.0
        bias = np.array(
            pybullet.calculateInverseDynamics(
                self._robot, q_full, dq_full, [0.0] * len(q_full), physicsClientId=self._client
            )
        )[self._slots]
        mass = np.array(
            pybullet.calculateMassMatrix(self._robot, q_full, physicsClientId=self._client)
        )[np.ix_(self._slots, self._slots)]
        return mass, bias, np.array(dq_full)[self._slots]

    def _with_actuators(self, forces: np.ndarray, h: float):
        """q̈ (n,) rad/s² with the drives' dynamics under ``forces`` (n,) N·m over h s.

        Returns (q̈, the torque (n,) N·m with which PyBullet's rigid arm has that q̈): see the
        module docstring.
        """
        mass, bias, velocity = self._rigid_model()
        effective = mass + np.diag(self._rotor_inertia + h * self._viscous)
        inverse = np.linalg.inv(effective)
        acceleration = inverse @ (forces - bias - self._viscous * velocity)
        coulomb = coulomb_torques(inverse, velocity, acceleration, self._coulomb, h)
        acceleration = acceleration + inverse @ coulomb
        return acceleration, mass @ acceleration + bias

    def acceleration(self, torque: np.ndarray) -> np.ndarray:
        """Return the true q̈ (n,) rad/s² under ``torque`` plus the disturbance.

        The held joints at rest and locked: ``M_aa q̈_a = τ + τ_d − b_a(q, q̇)``, with ``b`` the
        bias of PyBullet's inverse dynamics at zero acceleration, on every degree of freedom.
        With the drives' dynamics, those of a substep of ``max_step`` from now (what
        :meth:`step` applies over its first substep).
        """
        forces = np.asarray(torque, dtype=float) + self.disturbance()
        if not self.actuators.is_none():
            return self._with_actuators(forces, self.max_step)[0]
        mass, bias, _ = self._rigid_model()
        return np.linalg.solve(mass, forces - bias)
