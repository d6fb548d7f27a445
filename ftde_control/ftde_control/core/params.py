# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Typed, validated parameter sets of the control laws.

Every dataclass validates itself at construction and raises
:class:`~ftde_control.core.errors.ParameterError` with a message that names
the offending field, and with the field's name in its ``fields`` (``('l0', 'lambda1')``
for the theorem condition, ``('limits',)`` for :class:`EffortLimits`). Per-joint gains
accept a scalar (the same value on every joint) or a sequence of length ``n_joints``;
they are stored as read-only float arrays of shape (n_joints,).

Defaults are the values of the paper's Section 4 (Zhang & Zhang 2020).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError
from .linalg import FloatArray

JointVector = Union[float, ArrayLike]

#: M̄ for the Table 1 two-link arm, kg·m². Chosen to minimise
#: max_q ‖I − M(q)⁻¹M̄‖₂ over a diagonal grid (value 0.361 < 1, so (A5) holds);
#: see ``ftde_control.core.stability.tde_contraction`` and test_stability.py.
PAPER_TWO_LINK_INERTIA_BAR: FloatArray = np.diag([7.5, 6.5])


def _check_n_joints(n_joints: int) -> int:
    if isinstance(n_joints, bool) or not isinstance(n_joints, (int, np.integer)) or n_joints < 1:
        raise ParameterError(
            f'n_joints must be a positive integer, got {n_joints!r}', fields=('n_joints',)
        )
    return int(n_joints)


def _number(name: str, value: float) -> float:
    try:
        return float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f'{name} must be a number, got {value!r}', fields=(name,)) from exc


def _positive_scalar(name: str, value: float) -> float:
    value = _number(name, value)
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(f'{name} must be finite and > 0, got {value!r}', fields=(name,))
    return value


def joint_vector(
    name: str, value: JointVector, n_joints: int, *, positive: bool = True
) -> FloatArray:
    """Broadcast a scalar or check a sequence into a read-only vector of shape (n_joints,).

    Raises:
        ParameterError: wrong length, not finite, or (``positive``) not all > 0.
    """
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f'{name} must be a number or a sequence of numbers, got {value!r}', fields=(name,)
        ) from exc
    if array.ndim == 0:
        array = np.full(n_joints, float(array))
    if array.shape != (n_joints,):
        raise ParameterError(
            f'{name} must have {n_joints} entries (one per joint), got shape {array.shape}',
            fields=(name,),
        )
    if not np.all(np.isfinite(array)):
        raise ParameterError(f'{name} must be finite, got {array.tolist()}', fields=(name,))
    if positive and not np.all(array > 0.0):
        raise ParameterError(
            f'{name} must be > 0 on every joint, got {array.tolist()}', fields=(name,)
        )
    array.setflags(write=False)
    return array


def inertia_matrix(name: str, value: ArrayLike, n_joints: int) -> FloatArray:
    """Read a constant inertia matrix (n, n) from a scalar (times I), its diagonal (n,), or itself.

    This is the one reading of M̄ in the library: a vector is always the diagonal.

    Raises:
        ParameterError: wrong shape, not finite, not symmetric, or not positive definite.
    """
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f'{name} must be numeric, got {value!r}', fields=(name,)) from exc
    if array.ndim == 0:
        array = float(array) * np.eye(n_joints)
    elif array.ndim == 1:
        if array.shape != (n_joints,):
            raise ParameterError(
                f'{name} as a diagonal must have {n_joints} entries, got {array.shape[0]}',
                fields=(name,),
            )
        array = np.diag(array)
    if array.shape != (n_joints, n_joints):
        raise ParameterError(
            f'{name} must be {n_joints}x{n_joints}, got shape {array.shape}', fields=(name,)
        )
    if not np.all(np.isfinite(array)):
        raise ParameterError(f'{name} must be finite', fields=(name,))
    if not np.allclose(array, array.T, rtol=1e-12, atol=1e-12):
        raise ParameterError(f'{name} must be symmetric, got {array.tolist()}', fields=(name,))
    eigenvalues = np.linalg.eigvalsh(array)
    if eigenvalues.min() <= 0.0:
        raise ParameterError(
            f'{name} must be positive definite, got eigenvalues {eigenvalues.tolist()}',
            fields=(name,),
        )
    array.setflags(write=False)
    return array


def _exponent(name: str, value: float) -> float:
    exponent = _number(name, value)
    if not 0.0 < exponent < 1.0:
        raise ParameterError(f'{name} must satisfy 0 < {name} < 1, got {value!r}', fields=(name,))
    return exponent


def _freeze(instance: object, **values: object) -> None:
    """Set the fields of a frozen dataclass from its own ``__init__``."""
    for name, value in values.items():
        object.__setattr__(instance, name, value)


# The parameter sets take scalars or sequences (JointVector, ArrayLike) and store validated
# float arrays: their __init__ is written out (init=False) so that each field has the type it
# is stored with, and each argument the type it is given as.


@dataclass(frozen=True, init=False)
class FtHinfGains:
    """Gains of the finite-time H∞ backstepping law, eqs. (9)–(11).

    Attributes:
        n_joints: number of joints n.
        xi: exponent ξ of Sig^ξ, 0 < ξ < 1.
        l0, l1, l2: diagonals of L0, L1, L2, shape (n,), all > 0 (1/s, rad^(1−ξ)/s); given
            as one value for every joint or n values.
        gamma: L2-gain bound γ > 0.
        lambda1, lambda2: weights λ1, λ2 > 0 of the performance output z (eq. 10).
        zeta: band ζ > 0 (rad) of the singularity-free derivative, eq. (20).
        delta: value Δ > 0 (rad) substituted for |x| inside that band, eq. (20).

    The theorem requires ``min(l0) >= lambda1**2 / 2``; it is enforced.
    """

    n_joints: int
    xi: float
    l0: FloatArray
    l1: FloatArray
    l2: FloatArray
    gamma: float
    lambda1: float
    lambda2: float
    zeta: float
    delta: float

    def __init__(
        self,
        n_joints: int,
        xi: float = 0.8,
        l0: JointVector = 1.0,
        l1: JointVector = 20.0,
        l2: JointVector = 50.0,
        gamma: float = 1.0,
        lambda1: float = 1.0,
        lambda2: float = 1.0,
        zeta: float = 1e-3,
        delta: float = 1e-3,
    ) -> None:
        n = _check_n_joints(n_joints)
        values = dict(
            n_joints=n,
            xi=_exponent('xi', xi),
            l0=joint_vector('l0', l0, n),
            l1=joint_vector('l1', l1, n),
            l2=joint_vector('l2', l2, n),
            gamma=_positive_scalar('gamma', gamma),
            lambda1=_positive_scalar('lambda1', lambda1),
            lambda2=_positive_scalar('lambda2', lambda2),
            zeta=_positive_scalar('zeta', zeta),
            delta=_positive_scalar('delta', delta),
        )
        _freeze(self, **values)
        if self.l0.min() < self.lambda1**2 / 2.0:
            raise ParameterError(
                f'min(l0) = {self.l0.min()} violates the theorem condition '
                f'l0 >= lambda1**2/2 = {self.lambda1**2 / 2.0}',
                fields=('l0', 'lambda1'),
            )

    @property
    def eta_gain(self) -> float:
        """The scalar ``1/(2γ²) + λ2²/2`` multiplying η1 in eq. (11)."""
        return 1.0 / (2.0 * self.gamma**2) + self.lambda2**2 / 2.0


@dataclass(frozen=True)
class ObserverGains:
    """Gains of the high-gain observer, eq. (21).

    Attributes:
        h1, h2: observer coefficients; [[-h1, 1], [-h2, 0]] must be Hurwitz (h1, h2 > 0).
        epsilon: the small time constant ε > 0, s; the error poles are the roots of
            ``s² + (h1/ε) s + h2/ε²``.
    """

    h1: float = 1.0
    h2: float = 1.0
    epsilon: float = 1e-3

    def __post_init__(self) -> None:
        for name in ('h1', 'h2', 'epsilon'):
            value = _number(name, getattr(self, name))
            if not math.isfinite(value):
                raise ParameterError(f'{name} must be finite, got {value!r}', fields=(name,))
            object.__setattr__(self, name, value)
        poles = np.linalg.eigvals(np.array([[-self.h1, 1.0], [-self.h2, 0.0]]))
        if not np.all(poles.real < 0.0):
            raise ParameterError(
                'observer matrix [[-h1, 1], [-h2, 0]] must be Hurwitz (needs h1 > 0 and '
                f'h2 > 0); h1={self.h1}, h2={self.h2} give eigenvalues {poles.tolist()}',
                fields=('h1', 'h2'),
            )
        if self.epsilon <= 0.0:
            raise ParameterError(f'epsilon must be > 0, got {self.epsilon!r}', fields=('epsilon',))

    @property
    def continuous_poles(self) -> NDArray[np.complex128]:
        """Observer error poles in rad/s, roots of ``s² + (h1/ε)s + h2/ε²``; shape (2,)."""
        poles: NDArray[np.complex128] = np.roots(
            [1.0, self.h1 / self.epsilon, self.h2 / self.epsilon**2]
        ).astype(complex)
        return poles


@dataclass(frozen=True, init=False)
class TdeParams:
    """Time-delay estimation of the lumped uncertainty w, eqs. (2)–(5).

    Attributes:
        n_joints: number of joints n.
        inertia_bar: the constant M̄ (kg·m²), shape (n, n), symmetric positive definite;
            given as a scalar (times I), its diagonal (n,) or the matrix
            (:func:`inertia_matrix`). It must satisfy (A5), ``‖I − M(q)⁻¹M̄‖ < 1``, on the
            arm; check with :func:`ftde_control.core.stability.tde_contraction`. ``None``
            takes :data:`PAPER_TWO_LINK_INERTIA_BAR` when n = 2 and is an error otherwise.
        filter_time_constant: time constant T_w ≥ 0 (s) of a first-order low-pass on the
            estimate; 0 is the unfiltered TDE. The observer-based law needs T_w > 0 (see
            :mod:`ftde_control.core.observer`).
    """

    n_joints: int
    inertia_bar: FloatArray
    filter_time_constant: float

    def __init__(
        self,
        n_joints: int,
        inertia_bar: Optional[ArrayLike] = None,
        filter_time_constant: float = 0.0,
    ) -> None:
        n = _check_n_joints(n_joints)
        if inertia_bar is None:
            if n != 2:
                raise ParameterError(
                    "inertia_bar (M̄) has a default only for the paper's two-link arm; give one "
                    f'for {n} joints and check (A5) with '
                    'ftde_control.core.stability.tde_contraction',
                    fields=('inertia_bar',),
                )
            inertia_bar = PAPER_TWO_LINK_INERTIA_BAR
        time_constant = _number('filter_time_constant', filter_time_constant)
        if not math.isfinite(time_constant) or time_constant < 0.0:
            raise ParameterError(
                f'filter_time_constant must be finite and >= 0, got {filter_time_constant!r}',
                fields=('filter_time_constant',),
            )
        _freeze(
            self,
            n_joints=n,
            inertia_bar=inertia_matrix('inertia_bar', inertia_bar, n),
            filter_time_constant=time_constant,
        )


@dataclass(frozen=True, init=False)
class FidcGains:
    """Gains of the finite-time inverse-dynamics baseline, eq. (24) (Su & Zheng 2011).

    Attributes:
        n_joints: number of joints n.
        kp, kd: per-joint gains k_p, k_d > 0, shape (n,); given as one value or n.
        beta1: exponent β1 of the position term, 0 < β1 < 1.
        beta2: exponent β2 of the velocity term, 0 < β2 < 1; given as ``None``, it is the
            homogeneity relation 2β1/(β1 + 1) = 0.8235 for β1 = 0.7, which the paper prints
            rounded as 0.82.
    """

    n_joints: int
    kp: FloatArray
    kd: FloatArray
    beta1: float
    beta2: float

    def __init__(
        self,
        n_joints: int,
        kp: JointVector = 100.0,
        kd: JointVector = 50.0,
        beta1: float = 0.7,
        beta2: Optional[float] = None,
    ) -> None:
        n = _check_n_joints(n_joints)
        beta1 = _exponent('beta1', beta1)
        _freeze(
            self,
            n_joints=n,
            kp=joint_vector('kp', kp, n),
            kd=joint_vector('kd', kd, n),
            beta1=beta1,
            beta2=2.0 * beta1 / (beta1 + 1.0) if beta2 is None else _exponent('beta2', beta2),
        )


@dataclass(frozen=True, init=False)
class PdGains:
    """Gains of the PD outer loop of classic TDC: ``v = -kp e - kd ė``.

    Attributes:
        n_joints: number of joints n.
        kp, kd: per-joint gains > 0 (1/s², 1/s), shape (n,); given as one value or n.

    Defaults place both closed-loop poles of each joint at -10 rad/s (critically damped).
    """

    n_joints: int
    kp: FloatArray
    kd: FloatArray

    def __init__(self, n_joints: int, kp: JointVector = 100.0, kd: JointVector = 20.0) -> None:
        n = _check_n_joints(n_joints)
        _freeze(self, n_joints=n, kp=joint_vector('kp', kp, n), kd=joint_vector('kd', kd, n))


#: torque limits as :class:`EffortLimits` takes them: ``None`` (no limits), one value for every
#: joint, or one per joint, where ``None`` or ``inf`` leaves that joint unlimited
EffortLimitsLike = Union[None, float, Sequence[Optional[float]], ArrayLike]


def _effort_limit_vector(value: EffortLimitsLike, n_joints: int) -> FloatArray:
    """Limits (n,) N·m, ``inf`` where unlimited; ``None`` (anywhere) and ``inf`` mean unlimited."""
    if value is None:
        value = math.inf
    elif isinstance(value, (list, tuple)) or (
        isinstance(value, np.ndarray) and value.dtype == object
    ):
        value = [math.inf if entry is None else entry for entry in value]
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f'effort_limits must be a number or a sequence of numbers (None: unlimited), '
            f'got {value!r}',
            fields=('limits',),
        ) from exc
    if array.ndim == 0:
        array = np.full(n_joints, float(array))
    if array.shape != (n_joints,):
        raise ParameterError(
            f'effort_limits must have {n_joints} entries (one per joint), got shape {array.shape}',
            fields=('limits',),
        )
    if np.any(np.isnan(array)):
        raise ParameterError(
            f'effort_limits must not be NaN (None or inf: unlimited), got {array.tolist()}',
            fields=('limits',),
        )
    if not np.all(array > 0.0):
        raise ParameterError(
            f'effort_limits must be > 0 on every joint (None or inf: unlimited), '
            f'got {array.tolist()}',
            fields=('limits',),
        )
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class EffortLimits:
    """Symmetric per-joint torque limits ``|τ_i| <= limit_i``, N·m.

    Attributes:
        n_joints: number of joints n.
        limits: ``None`` for no limits at all; one value for every joint; or n values, where
            ``None`` or ``inf`` leaves that joint unlimited. Limits are > 0; NaN is refused.

    Raises:
        ParameterError: a NaN, a limit <= 0, or not 1 or n values.
    """

    n_joints: int
    limits: EffortLimitsLike = None
    _array: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = _check_n_joints(self.n_joints)
        object.__setattr__(self, '_array', _effort_limit_vector(self.limits, n))

    @property
    def array(self) -> FloatArray:
        """Limits as shape (n,), N·m, ``inf`` where unlimited (read-only)."""
        return self._array
