# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The rigid-body model of any arm described by a URDF, computed by pinocchio.

Why: FIDC (eq. 24) and the (A5) check of M̄ need a nominal model, and the eq. (23) model
(:mod:`.two_link`) describes one planar two-link arm only. :class:`UrdfModel` reads any fixed-base
URDF with pinocchio (PyPI ``pin``), keeps the joints the controller commands and locks the others
at 0, and offers the joint-space dynamics

    τ = M(q) q̈ + C(q, q̇) q̇ + G(q)

through the methods of :class:`ftde_control.core.RigidBodyModel` (``mass_matrix``,
``coriolis_vector``, ``gravity_vector``, ``inverse_dynamics``), so that FIDC runs on n joints with
it; the pure core never imports pinocchio, the model is passed in.

Conventions: arrays are numpy float64, vectors of shape (n,) and matrices (n, n), in the order
of :attr:`UrdfModel.joint_names` (the order the caller chose, not the URDF's). SI units: q in rad
(m for a prismatic joint), q̇ in rad/s (m/s), q̈ in rad/s² (m/s²), τ in N·m (N), M in kg·m² (kg).
The gravity vector (m/s², default (0, 0, −9.81): z up) is expressed in the URDF's root frame.
G(q) is the torque that holds the arm still against gravity (τ = G(q) at q̇ = q̈ = 0), the sign
of PyBullet's ``calculateInverseDynamics`` too (a test in ftde_sim compares the two).

Revolute, continuous (pinocchio stores cos and sin of their angle; here they take the angle) and
prismatic joints can be selected; a joint that is not selected is locked at 0 (pinocchio's
``buildReducedModel``), its links still carried by the joints above it. An instance keeps one
pinocchio ``Data`` workspace: it is not safe to call from two threads at once. Cost: one
``inverse_dynamics`` of the 7-joint iiwa takes about 25 µs here (RNEA 8 µs, the rest converting
the arguments), 2.5 % of a 1 kHz period.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple, Union

import numpy as np
import pinocchio
from numpy.typing import ArrayLike

from ..core.errors import InputError, ParameterError
from ..core.linalg import FloatArray

#: gravitational acceleration in the URDF's root frame, m/s²: z up
STANDARD_GRAVITY = (0.0, 0.0, -9.81)
#: pinocchio's joint models with one degree of freedom, by kind (``JointModel.shortname()``)
_REVOLUTE = frozenset(
    ('JointModelRX', 'JointModelRY', 'JointModelRZ', 'JointModelRevoluteUnaligned')
)
_CONTINUOUS = frozenset(
    ('JointModelRUBX', 'JointModelRUBY', 'JointModelRUBZ', 'JointModelRevoluteUnboundedUnaligned')
)
_PRISMATIC = frozenset(
    ('JointModelPX', 'JointModelPY', 'JointModelPZ', 'JointModelPrismaticUnaligned')
)


class UrdfModelError(ParameterError):
    """A URDF cannot be read or a model cannot be built from it as asked."""


class MissingJointError(UrdfModelError):
    """Joints were asked for that the URDF does not have as movable joints.

    Attributes:
        missing: the names asked for and not found.
        available: the URDF's movable joints (revolute, continuous, prismatic, ...), tree order.
    """

    def __init__(self, urdf: str, missing: Sequence[str], available: Sequence[str]) -> None:
        self.missing = tuple(missing)
        self.available = tuple(available)
        super().__init__(
            f'URDF {urdf} has no movable joint {", ".join(map(repr, self.missing))}; '
            f'its movable joints are {list(self.available)} (fixed joints cannot be selected)'
        )


def _gravity(gravity: ArrayLike) -> FloatArray:
    vector = np.array(gravity, dtype=float)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise UrdfModelError(f'gravity must be 3 finite values (x, y, z) in m/s², got {gravity!r}')
    return vector


class UrdfModel:
    """Joint-space dynamics of the selected joints of a URDF arm (see the module docstring).

    Build it with :meth:`from_urdf`. Satisfies :class:`ftde_control.core.RigidBodyModel`.

    Attributes:
        joint_names: the selected joints, in the order of every array (tuple of n names).
        n_joints: n.
        gravity: gravitational acceleration in the root frame, shape (3,), m/s² (read-only).
        effort_limits: the URDF's ``<limit effort>`` per joint, shape (n,), N·m (N); inf where
            the URDF gives none (a continuous joint may omit ``<limit>``).
        velocity_limits: the URDF's ``<limit velocity>`` per joint, shape (n,), rad/s (m/s);
            inf where it gives none.
        position_limits: (lower, upper), each shape (n,), rad (m), the URDF's ``<limit lower
            upper>``; (−inf, inf) for a continuous joint.
        damping: the URDF's ``<dynamics damping>`` per joint (viscous friction), shape (n,),
            N·m·s/rad (N·s/m); 0 where it gives none. Not part of the dynamics below.
        friction: the URDF's ``<dynamics friction>`` per joint (dry, Coulomb), shape (n,), N·m
            (N); 0 where it gives none. Not part of the dynamics below.
        urdf: the file the model was read from.
    """

    def __init__(
        self,
        model: pinocchio.Model,
        joint_names: Sequence[str],
        *,
        gravity: ArrayLike = STANDARD_GRAVITY,
        urdf: str = '<pinocchio model>',
    ) -> None:
        """Select ``joint_names`` of a pinocchio model (the others locked at 0).

        Args:
            model: a pinocchio ``Model`` (not modified).
            joint_names: the joints to keep, in the order of the arrays; unique, not empty.
            gravity: m/s² in the model's root frame, 3 values.
            urdf: where the model came from, for messages.

        Raises:
            MissingJointError: a name is not a joint of the model.
            UrdfModelError: an empty or repeated name list, a selected joint with more than one
                degree of freedom (planar, spherical, floating), or a bad gravity vector.
        """
        gravity_vector = _gravity(gravity)
        names = list(joint_names)
        available = list(model.names)[1:]  # 0 is pinocchio's 'universe'
        if not names:
            raise UrdfModelError(f'select at least one joint of {urdf}; it has {available}')
        if len(set(names)) != len(names):
            raise UrdfModelError(f'joint names must be unique, got {names}')
        missing = [name for name in names if not model.existJointName(name)]
        if missing:
            raise MissingJointError(urdf, missing, available)
        kinds: Dict[str, str] = {}
        for name in names:
            kind = model.joints[model.getJointId(name)].shortname()
            if kind not in _REVOLUTE | _CONTINUOUS | _PRISMATIC:
                raise UrdfModelError(
                    f'joint {name!r} of {urdf} is a {kind}; only revolute, continuous and '
                    'prismatic joints (one degree of freedom) can be selected: name the joints '
                    'to keep, and the others are locked at their neutral configuration'
                )
            kinds[name] = kind
        selected = set(names)
        locked = [model.getJointId(name) for name in available if name not in selected]
        reduced = (
            pinocchio.buildReducedModel(model, locked, pinocchio.neutral(model))
            if locked
            else pinocchio.Model(model)
        )
        reduced.gravity.linear = gravity_vector
        self._model = reduced
        self._data = reduced.createData()
        self._model_without_gravity = pinocchio.Model(reduced)
        self._model_without_gravity.gravity.linear = np.zeros(3)
        self._data_without_gravity = self._model_without_gravity.createData()
        self.urdf = urdf
        self.joint_names: Tuple[str, ...] = tuple(names)
        self.n_joints: int = len(names)

        joints = [reduced.joints[reduced.getJointId(name)] for name in names]
        #: v index of each selected joint in pinocchio's (tree) order
        self._v = np.array([joint.idx_v for joint in joints], dtype=np.intp)
        continuous = [kinds[name] in _CONTINUOUS for name in names]
        self._linear_user = np.array([i for i, c in enumerate(continuous) if not c], dtype=np.intp)
        self._linear_q = np.array([joints[i].idx_q for i in self._linear_user], dtype=np.intp)
        self._angle_user = np.array([i for i, c in enumerate(continuous) if c], dtype=np.intp)
        self._angle_q = np.array([joints[i].idx_q for i in self._angle_user], dtype=np.intp)
        # no reordering and no cos/sin pairs: pinocchio's vectors are the caller's
        self._identity = not any(continuous) and np.array_equal(self._v, np.arange(self.n_joints))

        q_index = np.empty(self.n_joints, dtype=np.intp)  # (the cos entry of a continuous one)
        q_index[self._linear_user] = self._linear_q
        q_index[self._angle_user] = self._angle_q
        lower = np.array(reduced.lowerPositionLimit[q_index], dtype=float)
        upper = np.array(reduced.upperPositionLimit[q_index], dtype=float)
        lower[continuous] = -np.inf  # pinocchio's bounds of cos and sin, not an angle's
        upper[continuous] = np.inf
        self.position_limits: Tuple[FloatArray, FloatArray] = (lower, upper)
        self.effort_limits: FloatArray = np.array(reduced.effortLimit[self._v], dtype=float)
        self.velocity_limits: FloatArray = np.array(reduced.velocityLimit[self._v], dtype=float)
        self.damping: FloatArray = np.array(reduced.damping[self._v], dtype=float)
        self.friction: FloatArray = np.array(reduced.friction[self._v], dtype=float)
        for array in (
            lower,
            upper,
            self.effort_limits,
            self.velocity_limits,
            self.damping,
            self.friction,
        ):
            array.setflags(write=False)

    @classmethod
    def from_urdf(
        cls,
        path: Union[str, Path],
        joints: Optional[Sequence[str]] = None,
        *,
        gravity: ArrayLike = STANDARD_GRAVITY,
    ) -> UrdfModel:
        """Read a fixed-base URDF and keep ``joints`` (the others locked at 0).

        Only the kinematics and inertias are read (no meshes).

        Args:
            path: the URDF file.
            joints: names of the joints to keep, in the order of the arrays; ``None``, every
                movable joint in the URDF's tree order (all must then have one degree of freedom).
            gravity: gravitational acceleration in the URDF's root frame, 3 values, m/s².

        Raises:
            UrdfModelError: the file is missing or pinocchio cannot read it, or see
                :meth:`__init__` (a :class:`MissingJointError` for a name the URDF lacks).
        """
        urdf = Path(path)
        if not urdf.is_file():
            raise UrdfModelError(f'URDF not found: {urdf}')
        try:
            model = pinocchio.buildModelFromUrdf(str(urdf))
        except (RuntimeError, ValueError) as error:
            raise UrdfModelError(f'pinocchio cannot read the URDF {urdf}: {error}') from error
        names = list(model.names)[1:] if joints is None else joints
        return cls(model, names, gravity=gravity, urdf=str(urdf))

    @property
    def gravity(self) -> FloatArray:
        """Gravitational acceleration in the root frame, shape (3,), m/s² (a copy)."""
        return np.array(self._model.gravity.linear, dtype=float)

    def __repr__(self) -> str:
        return (
            f'UrdfModel({self.urdf!r}, joints={list(self.joint_names)}, '
            f'gravity={self.gravity.tolist()})'
        )

    # the caller's vectors <-> pinocchio's

    def _vector(self, name: str, value: ArrayLike) -> FloatArray:
        vector = np.asarray(value, dtype=float)
        if vector.shape != (self.n_joints,):
            raise InputError(f'{name} must have shape ({self.n_joints},), got {vector.shape}')
        return vector

    def _configuration(self, q: ArrayLike) -> FloatArray:
        position = self._vector('q', q)
        if self._identity:
            return position
        configuration = np.empty(self._model.nq)
        configuration[self._linear_q] = position[self._linear_user]
        angles = position[self._angle_user]
        configuration[self._angle_q] = np.cos(angles)
        configuration[self._angle_q + 1] = np.sin(angles)
        return configuration

    def _tangent(self, name: str, value: ArrayLike) -> FloatArray:
        vector = self._vector(name, value)
        if self._identity:
            return vector
        tangent = np.empty(self._model.nv)
        tangent[self._v] = vector
        return tangent

    def _joint_vector(self, tangent: ArrayLike) -> FloatArray:
        """Return pinocchio's vector (a new array, not a view of its Data) in our order, (n,)."""
        values = np.asarray(tangent, dtype=float)
        return values if self._identity else values[self._v]

    # the dynamics

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q), shape (n, n), kg·m² (kg for prismatic rows), symmetric positive definite.

        Args:
            q: joint positions, shape (n,), rad (m).
        """
        # pinocchio 4's binding returns a new, whole symmetric matrix (tests hold both)
        mass: FloatArray = np.asarray(
            pinocchio.crba(self._model, self._data, self._configuration(q)), dtype=float
        )
        if self._identity:
            return mass
        selected: FloatArray = mass[np.ix_(self._v, self._v)]
        return selected

    def coriolis_times_velocity(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, q̇) q̇, the Coriolis and centrifugal torques, shape (n,), N·m (N).

        Args:
            q: joint positions, shape (n,), rad (m).
            dq: joint velocities, shape (n,), rad/s (m/s).
        """
        # RNEA at q̈ = 0 on the copy without gravity: the velocity terms alone (not h − G,
        # which would lose digits to a large G)
        torque = pinocchio.rnea(
            self._model_without_gravity,
            self._data_without_gravity,
            self._configuration(q),
            self._tangent('dq', dq),
            np.zeros(self._model.nv),
        )
        return self._joint_vector(torque)

    def gravity_torque(self, q: ArrayLike) -> FloatArray:
        """G(q), the torque that holds the arm still against gravity, shape (n,), N·m (N).

        Args:
            q: joint positions, shape (n,), rad (m).
        """
        torque = pinocchio.computeGeneralizedGravity(
            self._model, self._data, self._configuration(q)
        )
        return self._joint_vector(torque)

    #: :class:`~ftde_control.core.RigidBodyModel`'s name of :meth:`coriolis_times_velocity`
    coriolis_vector = coriolis_times_velocity
    #: :class:`~ftde_control.core.RigidBodyModel`'s name of :meth:`gravity_torque`
    gravity_vector = gravity_torque

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = M(q) q̈ + C(q, q̇) q̇ + G(q), shape (n,), N·m (N), by RNEA (FIDC's hot path).

        Args:
            q: joint positions, shape (n,), rad (m).
            dq: joint velocities, shape (n,), rad/s (m/s).
            ddq: joint accelerations, shape (n,), rad/s² (m/s²).
        """
        torque = pinocchio.rnea(
            self._model,
            self._data,
            self._configuration(q),
            self._tangent('dq', dq),
            self._tangent('ddq', ddq),
        )
        return self._joint_vector(torque)

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, torque: ArrayLike) -> FloatArray:
        """q̈ under the generalized force ``torque``: M q̈ = τ − C q̇ − G, shape (n,), rad/s² (m/s²).

        Args:
            q: joint positions, shape (n,), rad (m).
            dq: joint velocities, shape (n,), rad/s (m/s).
            torque: joint torques, shape (n,), N·m (N).
        """
        acceleration = pinocchio.aba(
            self._model,
            self._data,
            self._configuration(q),
            self._tangent('dq', dq),
            self._tangent('torque', torque),
        )
        return self._joint_vector(acceleration)
