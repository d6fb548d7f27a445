# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller node's parameters as plain data: the schema's values and the law they build.

Pure Python (no rclpy), so the mapping from ROS parameters to the library is tested
without ROS. The parameters, their types, defaults and validation are the schema
``ftde_control/parameters/controller.yaml`` (tables in docs/parameters.md). Names are flat
with dotted groups, as ROS 2 YAML nests them::

    controller:
      ros__parameters:
        law: ft_tde_ob
        joints: [joint1, joint2]
        ft: {l1: [20.0, 20.0]}
        reference: {type: sine, amplitude: [1.0, 1.0]}

Per-joint values are arrays of length n (a single value is broadcast). An optional
parameter that is not set (``None``) means the library default (``inertia_bar``,
``tde.filter_time_constant``, ``fidc.beta2``) or none (``effort_limits``: unlimited).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Dict, Iterable, Mapping, Optional, Tuple, Union

import numpy as np

from ..core.errors import ParameterError
from ..core.law_specs import make_controller
from ..core.laws import Controller
from ..core.references import HoldReference, MultiSineReference, SineReference
from ..parameters import Schema, node_schema, read_parameter_file


def controller_schema() -> Schema:
    """Return the controller node's parameter schema."""
    return node_schema('controller')


REFERENCE_TYPES = ('sine', 'hold', 'multisine', 'topic')
#: the parameter groups each law reads (besides the common parameters)
LAW_GROUPS: Dict[str, Tuple[str, ...]] = {
    'ft_tde': ('inertia_bar', 'tde', 'ft'),
    'ft_tde_ob': ('inertia_bar', 'tde', 'ft', 'observer'),
    'fidc': ('fidc',),
    'tdc': ('inertia_bar', 'tde', 'tdc'),
}
#: the reference parameters each reference type reads
REFERENCE_PARAMETERS: Dict[str, Tuple[str, ...]] = {
    'sine': ('amplitude', 'frequency_hz', 'offset', 'phase'),
    'hold': ('offset',),
    'multisine': ('components_amplitude', 'components_frequency_hz', 'offset'),
    'topic': (),
}
_COMMON = (
    'law',
    'joints',
    'rate_hz',
    'effort_limits',
    'feedback_timeout',
    'use_measured_effort',
    'command_delay',
    'nominal_model',
    'state_decimation',
)
_FT = ('xi', 'l0', 'l1', 'l2', 'gamma', 'lambda1', 'lambda2', 'zeta', 'delta')
#: the library's names for what each law parameter group sets (make_controller's keywords and
#: the parameter dataclasses' fields, as its error messages spell them) -> the ROS parameter
LIBRARY_NAMES: Dict[str, Dict[str, str]] = {
    'common': {'n_joints': 'joints', 'effort_limits': 'effort_limits'},
    'inertia_bar': {
        'inertia_bar': 'inertia_bar',
        'inertia_model': 'tde.inertia',
        'inertia_scale': 'tde.inertia_scale',
        'scale': 'tde.inertia_scale',
    },
    'tde': {
        'tde_filter_time_constant': 'tde.filter_time_constant',
        'filter_time_constant': 'tde.filter_time_constant',
    },
    'ft': {key: f'ft.{key}' for key in _FT},
    # design_period is 1/rate_hz: the observer/TDE loop is checked at the rate it runs
    'observer': {
        'h1': 'observer.h1',
        'h2': 'observer.h2',
        'epsilon': 'observer.epsilon',
        'design_period': 'rate_hz',
    },
    'fidc': {key: f'fidc.{key}' for key in ('kp', 'kd', 'beta1', 'beta2')},
    'tdc': {key: f'tdc.{key}' for key in ('kp', 'kd')},
}
#: the same for the references' arguments and fields, by reference type
REFERENCE_LIBRARY_NAMES: Dict[str, Dict[str, str]] = {
    'sine': {key: f'reference.{key}' for key in ('amplitude', 'frequency_hz', 'offset', 'phase')},
    'hold': {'position': 'reference.offset'},
    'multisine': {
        'amplitudes': 'reference.components_amplitude',
        'frequencies_hz': 'reference.components_frequency_hz',
        'offset': 'reference.offset',
    },
    'topic': {},
}


def used_parameters(law: str, reference_type: str) -> Tuple[str, ...]:
    """Return the names (schema order) that :func:`build_config` reads for a law and reference.

    The other parameters (another law's gains, another reference's) are validated but unused.
    """
    groups = LAW_GROUPS[law]
    used = set(_COMMON) | {'reference.type'}
    used |= {f'reference.{name}' for name in REFERENCE_PARAMETERS[reference_type]}
    return tuple(
        name
        for name in controller_schema().parameters
        if name in used or name.split('.')[0] in groups
    )


@dataclass(frozen=True)
class ControllerConfig:
    """The validated node configuration."""

    law: str
    joints: Tuple[str, ...]
    rate_hz: float
    feedback_timeout: float
    law_kwargs: Dict[str, Any]
    use_measured_effort: bool
    reference_type: str
    reference: Any  # a reference object, or None for 'topic'
    #: ~/state carries every k-th command's state
    state_decimation: int
    #: the rigid-body model of ``nominal_model`` (``None``: not set)
    nominal_model: Optional[Any] = None
    #: s from a sample's stamp until its torque acts on the arm (``None``: at once, lockstep)
    command_delay: Optional[float] = None

    def make_controller(self) -> Controller:
        """Build a fresh law with these parameters (and its ``command_delay``, if set)."""
        controller = make_controller(self.law, len(self.joints), **self.law_kwargs)
        if self.command_delay is not None:
            controller.set_command_delay(self.command_delay)
        return controller


def _per_joint(values, n: int) -> np.ndarray:
    """Broadcast a per-joint value (its size, 1 or n, is the schema's to check) to shape (n,)."""
    array = np.asarray(values, dtype=float).ravel()
    return np.full(n, array[0]) if array.size == 1 else array


def inertia_bar_parameter(values, n: int) -> Optional[np.ndarray]:
    """M̄ from ``inertia_bar``: n values (diagonal) or n·n (row-major); ``None``: not set."""
    if values is None:
        return None
    m_bar = np.asarray(values, dtype=float).ravel()
    if m_bar.size == n:
        return np.diag(m_bar)
    if m_bar.size == n * n:
        return m_bar.reshape(n, n)
    raise ParameterError(
        f'inertia_bar must have {n} (diagonal) or {n * n} values, got {m_bar.size}'
    )


def _naming_parameters(
    error: ParameterError, names: Mapping[str, str], otherwise: Iterable[str]
) -> ParameterError:
    """Put the ROS parameters that a library error is about in front of its message.

    Args:
        error: raised by the library, its message naming the library's fields (``l0``, ...).
        names: library name -> ROS parameter (:data:`LIBRARY_NAMES`, ...).
        otherwise: the parameters to name if the message names none of ``names``.

    Returns:
        ``ParameterError('ft.l0, ft.lambda1: <the library's message>')``, in the order the
        message names them.
    """
    message = str(error)
    named: Dict[str, None] = {}  # ordered, without repeats
    for word in re.findall(r'\w+', message):
        if word in names:
            named[names[word]] = None
    return ParameterError(f'{", ".join(named or otherwise)}: {message}')


def build_config(values: Mapping[str, Any]) -> ControllerConfig:
    """Validate parameter values (defaults filled in) and build the configuration.

    Args:
        values: flat dotted names (``ft.l1``) to values; a name left out takes the schema's
            default (or is not set, for an optional one).

    Raises:
        ParameterError: any invalid value, with the parameter named. The schema checks
            types and bounds; the law and the reference are built once here, so every error of
            the library's validation (such as its theorem conditions) surfaces at configuration
            time, its message led by the ROS parameters involved (``ft.l0, ft.lambda1: min(l0)
            = 0.1 violates ...``).
    """
    v = controller_schema().validate(values)
    law, reference_type = v['law'], v['reference.type']
    joints = tuple(v['joints'])
    n = len(joints)
    rate_hz, timeout = v['rate_hz'], v['feedback_timeout']
    kwargs: Dict[str, Any] = {}
    if v['effort_limits'] is not None:
        kwargs['effort_limits'] = _per_joint(v['effort_limits'], n)
    groups = LAW_GROUPS[law]
    model = nominal_model(v, joints)
    if 'tde' in groups:
        m_bar = inertia_bar_parameter(v['inertia_bar'], n)
        if v['tde.inertia'] == 'model':
            if m_bar is not None:
                raise ParameterError(
                    'inertia_bar, tde.inertia: inertia_bar is the constant M-bar; with '
                    'tde.inertia model leave it unset'
                )
            if model is None:
                raise ParameterError(
                    'tde.inertia, nominal_model: tde.inertia model needs a nominal_model '
                    '(urdf, with the parameter urdf, or paper_two_link)'
                )
            kwargs['inertia_model'] = model
            kwargs['inertia_scale'] = v['tde.inertia_scale']
        elif m_bar is not None:
            kwargs['inertia_bar'] = m_bar
        if v['tde.filter_time_constant'] is not None:
            kwargs['tde_filter_time_constant'] = v['tde.filter_time_constant']
    if 'ft' in groups:
        for key in ('xi', 'gamma', 'lambda1', 'lambda2', 'zeta', 'delta'):
            kwargs[key] = v[f'ft.{key}']
        for key in ('l0', 'l1', 'l2'):
            kwargs[key] = _per_joint(v[f'ft.{key}'], n)
    if 'observer' in groups:
        for key in ('h1', 'h2', 'epsilon'):
            kwargs[key] = v[f'observer.{key}']
        kwargs['design_period'] = 1.0 / rate_hz  # the observer/TDE loop, at the rate it runs
    if law == 'fidc':
        if model is None and n != 2:
            raise ParameterError(
                'law, nominal_model: fidc is model-based; without nominal_model it takes the '
                f'paper two-link arm, which has 2 joints, not {n}: set nominal_model urdf'
            )
        if model is None:
            from ..models.two_link import TABLE1_NOMINAL, TwoLinkModel

            model = TwoLinkModel(TABLE1_NOMINAL)
        kwargs['model'] = model
        kwargs['kp'], kwargs['kd'] = _per_joint(v['fidc.kp'], n), _per_joint(v['fidc.kd'], n)
        kwargs['beta1'] = v['fidc.beta1']
        if v['fidc.beta2'] is not None:
            kwargs['beta2'] = v['fidc.beta2']
    if law == 'tdc':
        kwargs['kp'], kwargs['kd'] = _per_joint(v['tdc.kp'], n), _per_joint(v['tdc.kd'], n)
    try:
        reference = _reference(v, reference_type, n)
    except ParameterError as error:
        names = REFERENCE_LIBRARY_NAMES[reference_type]
        raise _naming_parameters(error, names, sorted(set(names.values()))) from error
    config = ControllerConfig(
        law=law,
        joints=joints,
        rate_hz=rate_hz,
        feedback_timeout=timeout,
        law_kwargs=kwargs,
        use_measured_effort=v['use_measured_effort'],
        reference_type=reference_type,
        reference=reference,
        state_decimation=v['state_decimation'],
        nominal_model=model,
        command_delay=v['command_delay'],
    )
    try:
        config.make_controller()  # surfaces every validation error of the library now
    except ParameterError as error:
        names = {
            key: name
            for group in ('common',) + LAW_GROUPS[law]
            for key, name in LIBRARY_NAMES[group].items()
        }
        raise _naming_parameters(error, names, ('law',)) from error
    return config


def nominal_model(v: Mapping[str, Any], joints: Tuple[str, ...]) -> Optional[Any]:
    """Return the rigid-body model of ``nominal_model`` (validated values); ``None``: not set.

    Raises:
        ParameterError: ``urdf`` missing or unreadable, a joint the URDF lacks, or the paper's
            arm for other than 2 joints; the parameters named.
    """
    kind = v['nominal_model']
    if kind is None:
        return None
    if kind == 'paper_two_link':
        if len(joints) != 2:
            raise ParameterError(
                f'nominal_model, joints: paper_two_link has 2 joints, not {len(joints)}'
            )
        from ..models.two_link import TABLE1_NOMINAL, TwoLinkModel

        return TwoLinkModel(TABLE1_NOMINAL)
    if v['urdf'] is None:
        raise ParameterError('nominal_model, urdf: nominal_model urdf needs the file urdf')
    try:
        return _urdf_model(str(v['urdf']), joints, tuple(v['nominal_gravity']))
    except ParameterError as error:
        raise ParameterError(f'urdf, joints: {error}') from error


@lru_cache(maxsize=8)
def _urdf_model(path: str, joints: Tuple[str, ...], gravity: Tuple[float, ...]) -> Any:
    """Load a URDF model once per (file, joints, gravity): a runtime change rebuilds the law."""
    from ..models.rigid_body import UrdfModel  # pinocchio, only for an arm given by its URDF

    return UrdfModel.from_urdf(path, list(joints), gravity=gravity)


def _reference(
    v: Mapping[str, Any], reference_type: str, n: int
) -> Union[SineReference, HoldReference, MultiSineReference, None]:
    """Build the reference generator of validated values (``None`` for ``topic``)."""
    offset = _per_joint(v['reference.offset'], n)
    reference: Union[SineReference, HoldReference, MultiSineReference, None]
    if reference_type == 'sine':
        reference = SineReference(
            n,
            _per_joint(v['reference.amplitude'], n),
            _per_joint(v['reference.frequency_hz'], n),
            offset,
            _per_joint(v['reference.phase'], n),
        )
    elif reference_type == 'hold':
        reference = HoldReference(n, offset)
    elif reference_type == 'multisine':
        reference = MultiSineReference(
            n,
            tuple(v['reference.components_amplitude']),
            tuple(v['reference.components_frequency_hz']),
            offset=offset,
        )
    else:
        reference = None
    return reference


def controller_parameters(path: Path) -> Dict[str, object]:
    """Read the flat controller parameters of a ROS parameter file (``controller:`` section)."""
    values = read_parameter_file(path, 'controller')
    return {k: v for k, v in values.items() if k != 'use_sim_time'}
