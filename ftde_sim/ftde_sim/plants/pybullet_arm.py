# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A URDF arm simulated by PyBullet (DIRECT mode), behind the :class:`Plant` interface.

Torque control is real: the default velocity motors are disabled (zero force), link and
joint damping are set to zero, and every substep applies the held torque plus the
optional disturbance through ``TORQUE_CONTROL``.

What a real arm adds and a URDF's rigid bodies lack can be given per joint: the reflected rotor
inertia (``armature``, added to the diagonal of M(q)), viscous and dry (Coulomb) friction. Each
substep then solves ``(M(q) + diag(armature)) q̈ = τ + τ_d − τ_f − b(q, q̇)`` at its start and
hands PyBullet the torque ``τ + τ_d − τ_f − diag(armature) q̈`` that gives its rigid bodies that
q̈. The friction is ``τ_f = D (q̇ + h q̈) + clip(s, ±F)`` per joint (viscous at the end of the
substep h, so that a light joint stays stable), with ``s`` the dry friction that would stop the
joints within the substep (``s = τ + τ_d − D q̇ − b + (M + diag(armature + h D)) q̇ / h``):
F sign(q̇) while a joint slides, and at rest no more than holds it (stiction), so that an
explicit step cannot make it chatter.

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
        armature: reflected rotor inertia per actuated joint, n values, kg·m² (kg), >= 0
            (default none).
        viscous_friction: per actuated joint, n values, N·m·s/rad (N·s/m), >= 0 (default none).
        coulomb_friction: dry friction per actuated joint, n values, N·m (N), >= 0 (default
            none).
    """

    def __init__(
        self,
        urdf: Optional[Path] = None,
        gravity: Optional[Sequence[float]] = None,
        disturbance: PaperDisturbance = NO_DISTURBANCE,
        max_step: float = 1e-3,
        joint_names: Optional[Sequence[str]] = None,
        armature: Optional[Sequence[float]] = None,
        viscous_friction: Optional[Sequence[float]] = None,
        coulomb_friction: Optional[Sequence[float]] = None,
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
        extras = {}
        for name, values in (
            ('armature', armature),
            ('viscous_friction', viscous_friction),
            ('coulomb_friction', coulomb_friction),
        ):
            vector = np.zeros(self.n_joints) if values is None else np.array(values, dtype=float)
            if vector.shape != (self.n_joints,) or not np.all(
                np.isfinite(vector) & (vector >= 0.0)
            ):
                self.close()
                raise PlantError(
                    f'{name} must be {self.n_joints} finite values >= 0, got {values!r}'
                )
            vector.setflags(write=False)
            extras[name] = vector
        #: reflected rotor inertia (n,), kg·m²; viscous (n,), N·m·s/rad; dry friction (n,), N·m
        self.armature = extras['armature']
        self.viscous_friction = extras['viscous_friction']
        self.coulomb_friction = extras['coulomb_friction']
        self._extra_dynamics = any(np.any(v > 0.0) for v in extras.values())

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
        start_acceleration = self.acceleration(torque)
        substeps = max(1, math.ceil(dt / self.max_step - 1e-9))
        step_size = dt / substeps
        if step_size != self._step_size:
            pybullet.setTimeStep(step_size, physicsClientId=self._client)
            self._step_size = step_size
        disturbed = self.disturbance_model is not NO_DISTURBANCE
        for _ in range(substeps):
            forces = torque + self.disturbance() if disturbed else torque
            if self._extra_dynamics:
                acceleration, net = self._with_extra_dynamics(forces, step_size)
                forces = net - self.armature * acceleration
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

    def acceleration(self, torque: np.ndarray) -> np.ndarray:
        """Return the true q̈ (n,) rad/s² under ``torque`` plus the disturbance.

        The held joints at rest and locked: ``M_aa q̈_a = τ + τ_d − b_a(q, q̇)``, with ``b`` the
        bias of PyBullet's inverse dynamics at zero acceleration, on every degree of freedom
        (with ``M_aa + diag(armature)`` and the friction, if given, over a step of ``max_step``).
        """
        forces = np.asarray(torque, dtype=float) + self.disturbance()
        if self._extra_dynamics:
            return self._with_extra_dynamics(forces, self.max_step)[0]
        mass, bias = self._mass_and_bias()
        return np.linalg.solve(mass, forces - bias)

    def _with_extra_dynamics(self, forces: np.ndarray, step: float):
        """Return q̈ (n,) rad/s² with armature and friction, and the net torque (n,) N·m.

        ``forces``: the joint torque plus disturbance (n,), N·m; ``step``: the substep, s.
        The net torque is ``forces − τ_f`` (see the module docstring).
        """
        mass, bias = self._mass_and_bias()
        # viscous friction at the end of the step (semi-implicit: stable on a light wrist)
        inertia = mass + np.diag(self.armature + step * self.viscous_friction)
        velocity = self.velocity
        driving = forces - self.viscous_friction * velocity
        # the dry friction that would stop every joint within the step, within ±F per joint
        stopping = driving - bias + inertia @ velocity / step
        net = driving - np.clip(stopping, -self.coulomb_friction, self.coulomb_friction)
        acceleration = np.linalg.solve(inertia, net - bias)
        return acceleration, net - step * self.viscous_friction * acceleration

    def _mass_and_bias(self):
        """M_aa (n, n), kg·m², and the bias b_a (n,), N·m, at the current state (see above)."""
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
        return mass, bias
