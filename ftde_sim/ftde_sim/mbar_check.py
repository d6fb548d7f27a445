# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The check of ``ftde check-mbar`` as functions, for it and for ``ftde setup``.

:class:`MbarCheckOptions` holds what the check is asked (the command's options, typed and
validated up front); :func:`prepare_check` reads the URDF and builds what every step needs
(the model with the rotor inertia, the TDE loop of the law, the work pose q0 and the sampled
configurations) as a :class:`PreparedCheck`; :func:`propose` proposes M̄ over that sample
(:func:`ftde_control.analysis.mbar.propose_mbar`) and :func:`verify` runs one M̄ in closed loop
(:func:`ftde_sim.verify_mbar.verify_mbar`) as the options ask. The printing is the commands'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, Mapping, Optional, Tuple

import numpy as np

from ftde_control.analysis.mbar import (
    ArmatureModel,
    MbarProposal,
    TdeLoop,
    a5_norm,
    propose_mbar,
    sample_configurations,
    work_configuration,
)
from ftde_control.core import LAWS
from ftde_control.core.errors import ParameterError
from ftde_control.core.params import ObserverGains

if TYPE_CHECKING:  # pinocchio and PyBullet are imported when the check runs, not with ``ftde``
    from ftde_control.models import UrdfModel

    from .verify_mbar import Verification


def gain_parameters(law: str) -> Dict[str, str]:
    """Return ``check-mbar --gain``'s names for a law -> the controller node's parameters.

    The names are make_controller's keywords of the fields of the law's gains and observer
    (:class:`~ftde_control.core.LawSpec`) and ``tde_filter_time_constant``: ``l1`` -> ``ft.l1``.
    """
    from ftde_control.config import parameter_name

    spec = LAWS[law]
    names = {
        name: parameter_name(spec, name)
        for group in spec.parameter_sets
        if group != 'tde'
        for name in spec.group_fields(group)
    }
    if spec.uses_tde:
        names['tde_filter_time_constant'] = parameter_name(spec, 'filter_time_constant')
    return {name: parameter for name, parameter in names.items() if parameter is not None}


def _finite_vector(name: str, values: Any) -> Optional[np.ndarray]:
    if values is None:
        return None
    array = np.array(values, dtype=float).ravel()
    if not np.all(np.isfinite(array)):
        raise ParameterError(f'{name}: every value must be finite, got {array.tolist()}')
    return array


@dataclass(frozen=True)
class MbarCheckOptions:
    """What the M̄ check is asked; validated when built (``ParameterError`` naming the option).

    Attributes:
        urdf: the arm's URDF file.
        joints: the joints, in command order (``None``: every movable joint).
        law: a law with TDE (``ft_tde_ob``, ``ft_tde``, ``tdc``).
        rate: control rate, Hz, finite and > 0.
        samples, seed: configurations sampled (>= 1) and the seed of the sample.
        half_width: sample only q0 ± this many rad (> 0); ``None``: the whole joint range.
        q0: the work pose, rad, one per joint (``None``: the middle of the limits).
        armature: reflected rotor inertia, kg·m², >= 0: one value for every joint or one per
            joint (``None``: none).
        live_loop: verify with each command one period late, the law told so.
        measured_effort: as ``live_loop``, TDE on the measured effort.
        margin: the goal of the TDE radius, <= 1 − margin (0 <= margin < 1).
        amplitude, duration, settle: the verification's sine amplitude (rad), simulated
            seconds and the time after which errors count (s).
        gains: make_controller keywords (``xi``, ``l1``, ``h1``, ``tde_filter_time_constant``).
        mbar: an M̄ to check too, n or n² values, kg·m² (``None``: none).
    """

    urdf: Path
    joints: Optional[Tuple[str, ...]] = None
    law: str = 'ft_tde_ob'
    rate: float = 1000.0
    samples: int = 2000
    seed: int = 0
    half_width: Optional[float] = None
    q0: Optional[Tuple[float, ...]] = None
    armature: Optional[Tuple[float, ...]] = None
    live_loop: bool = False
    measured_effort: bool = False
    margin: float = 0.05
    amplitude: float = 0.3
    duration: float = 2.5
    settle: float = 1.0
    gains: Mapping[str, float] = field(default_factory=dict)
    mbar: Optional[Tuple[float, ...]] = None

    def __post_init__(self) -> None:
        if self.law not in LAWS or not LAWS[self.law].uses_tde:
            raise ParameterError(f'--law: {self.law!r} is not a law with TDE')
        if not (math.isfinite(self.rate) and self.rate > 0.0):
            raise ParameterError(f'--rate must be a finite number > 0, got {self.rate!r}')
        if int(self.samples) < 1:
            raise ParameterError(f'--samples must be >= 1, got {self.samples!r}')
        if self.half_width is not None and not (
            math.isfinite(self.half_width) and self.half_width > 0.0
        ):
            raise ParameterError(f'--half-width must be finite and > 0, got {self.half_width!r}')
        _finite_vector('--q0', self.q0)
        armature = _finite_vector('--armature', self.armature)
        if armature is not None and np.any(armature < 0.0):
            raise ParameterError(f'--armature must be >= 0 kg m^2, got {armature.tolist()}')
        _finite_vector('--mbar', self.mbar)
        accepted = gain_parameters(self.law)
        for name, value in self.gains.items():
            if name not in accepted:
                raise ParameterError(
                    f'--gain {name}: {self.law} takes NAME=VALUE with NAME in {sorted(accepted)}'
                )
            if not math.isfinite(float(value)):
                raise ParameterError(f'--gain {name}={value}: not finite')


@dataclass(frozen=True)
class PreparedCheck:
    """What every step of the check needs, built once by :func:`prepare_check`.

    Attributes:
        options: the options it was built from.
        urdf_model: the URDF's model of the selected joints.
        model: ``urdf_model`` with the armature on the diagonal of M(q) (or ``urdf_model``).
        loop: the TDE loop of the law at the period 1/rate, with the options' gains.
        q0: the work pose, (n,), rad (the options' or the middle of the limits).
        q0_given: whether ``q0`` is the options' (else the middle of the limits).
        armature: the rotor inertia per joint, (n,), kg·m², or ``None``.
        samples: the sampled configurations, (m, n), rad.
        given: the options' M̄ as n values or (n, n), or ``None``.
    """

    options: MbarCheckOptions
    urdf_model: 'UrdfModel'
    model: Any
    loop: TdeLoop
    q0: np.ndarray
    q0_given: bool
    armature: Optional[np.ndarray]
    samples: np.ndarray
    given: Optional[np.ndarray]

    @property
    def n_joints(self) -> int:
        """The number of joints n."""
        return int(self.urdf_model.n_joints)


def prepare_check(options: MbarCheckOptions) -> PreparedCheck:
    """Read the URDF, check the pose, armature and M̄ against it, sample the region.

    Raises:
        ParameterError: a URDF that cannot be read, an unknown joint (UrdfModelError,
            MissingJointError), a --q0, --armature or --mbar of the wrong count or out of range.
    """
    from ftde_control.models import UrdfModel

    from .verify_mbar import verification_start

    gains = dict(options.gains)
    urdf_model = UrdfModel.from_urdf(
        options.urdf, None if options.joints is None else list(options.joints)
    )
    n = urdf_model.n_joints
    center = None if options.q0 is None else work_configuration(urdf_model, options.q0, '--q0')
    armature = None
    if options.armature is not None:
        if len(options.armature) not in (1, n):
            raise ParameterError(
                f'--armature takes 1 value (every joint) or {n} (one per joint, kg m^2), '
                f'got {len(options.armature)}'
            )
        armature = np.broadcast_to(np.array(options.armature, dtype=float), (n,)).copy()
    # M(q) + the rotor inertia, for the radius and the proposal alike
    model = urdf_model if armature is None else ArmatureModel(urdf_model, armature)
    observer = {key: gains[key] for key in ('h1', 'h2', 'epsilon') if key in gains}
    loop = TdeLoop(
        law=options.law,
        period=1.0 / options.rate,
        filter_time_constant=gains.get('tde_filter_time_constant'),
        observer=ObserverGains(**observer),
    )
    given = None
    if options.mbar is not None:
        if len(options.mbar) not in (n, n * n):
            raise ParameterError(
                f'--mbar takes {n} values (a diagonal) or {n * n} (row-major), '
                f'got {len(options.mbar)}'
            )
        values = np.array(options.mbar, dtype=float)
        given = values.reshape(n, n) if values.size == n * n else values
        a5_norm(model, given, np.zeros(n), loop)  # validates M̄ (SPD, shape)
    q0, _ = verification_start(urdf_model, options.amplitude, center)
    samples = sample_configurations(
        model, options.samples, options.seed, center=q0, half_width=options.half_width
    )
    return PreparedCheck(
        options, urdf_model, model, loop, q0, center is not None, armature, samples, given
    )


def propose(check: PreparedCheck) -> MbarProposal:
    """Propose M̄ over the check's sample (:func:`~ftde_control.analysis.mbar.propose_mbar`).

    Raises:
        ParameterError: the model's M(q) is not positive definite somewhere in the sample.
    """
    return propose_mbar(check.model, check.samples, margin=check.options.margin, loop=check.loop)


def verify(check: PreparedCheck, inertia_bar: Any) -> 'Verification':
    """Run one M̄ (n values, (n, n) or n² values, kg·m²) in closed loop as the options ask.

    Raises:
        ParameterError: a bad M̄ or gain. PlantError: PyBullet cannot load the URDF.
    """
    from .verify_mbar import verify_mbar

    options = check.options
    return verify_mbar(
        options.urdf,
        inertia_bar,
        joints=check.urdf_model.joint_names,
        law=options.law,
        rate_hz=options.rate,
        duration=options.duration,
        settle_time=options.settle,
        amplitude=options.amplitude,
        law_parameters=dict(options.gains),
        center=check.q0,
        armature=check.armature,
        live_loop=options.live_loop,
        measured_effort=options.measured_effort,
    )
