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

A law's parameters are the fields of its parameter dataclasses, ``<group>.<field>``
(``ft.l0`` is :class:`~ftde_control.core.FtHinfGains`' ``l0``), with the groups of its
:class:`~ftde_control.core.LawSpec`; :func:`build_config` builds them into a typed, frozen
:class:`ControllerConfig`, and names the ROS parameters of a library error from its ``fields``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Mapping, Optional, Tuple, Union

import numpy as np

from ..core.errors import ParameterError
from ..core.law_specs import LAWS, LawSpec
from ..core.laws import Controller
from ..core.linalg import ConfigurationInertia
from ..core.params import EffortLimits, FidcGains, FtHinfGains, ObserverGains, PdGains, TdeParams
from ..core.references import HoldReference, MultiSineReference, SineReference
from ..parameters import Schema, node_schema, read_parameter_file


def controller_schema() -> Schema:
    """Return the controller node's parameter schema."""
    return node_schema('controller')


REFERENCE_TYPES = ('sine', 'hold', 'multisine', 'topic')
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
#: the ROS parameter of the library's names that belong to no law's parameter group: the
#: ``fields`` of a :class:`ParameterError` (``n_joints``, EffortLimits' ``limits``,
#: ConfigurationInertia's ``scale``, FIDC's ``model``, set_command_delay's ``delay``) and
#: make_controller's own arguments
COMMON_PARAMETERS: Dict[str, str] = {
    'n_joints': 'joints',
    'limits': 'effort_limits',
    'effort_limits': 'effort_limits',
    'scale': 'tde.inertia_scale',
    'inertia_scale': 'tde.inertia_scale',
    'inertia_model': 'tde.inertia',
    'model': 'nominal_model',
    'delay': 'command_delay',
    # the observer/TDE loop is checked at the rate it runs: design_period is 1/rate_hz
    'design_period': 'rate_hz',
}
#: the references' fields (their ParameterError's ``fields``) -> ROS parameter, by type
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


def parameter_name(spec: LawSpec[Any], field_name: str) -> Optional[str]:
    """Return the ROS parameter of a field of a law's parameter sets (``None``: none).

    A gain, observer or TDE field is ``<group>.<field>`` of the spec's group
    (``l0`` -> ``ft.l0``, ``filter_time_constant`` -> ``tde.filter_time_constant``); M̄ is
    ``inertia_bar``; the others are :data:`COMMON_PARAMETERS`.
    """
    if field_name in COMMON_PARAMETERS:
        return COMMON_PARAMETERS[field_name]
    group = spec.group_of(field_name)
    if group is None:
        return None
    return field_name if group == 'inertia_bar' else f'{group}.{field_name}'


def used_parameters(law: str, reference_type: str) -> Tuple[str, ...]:
    """Return the names (schema order) that :func:`build_config` reads for a law and reference.

    The other parameters (another law's gains, another reference's) are validated but unused.
    """
    groups = LAWS[law].parameter_groups
    used = set(_COMMON) | {'reference.type'}
    used |= {f'reference.{name}' for name in REFERENCE_PARAMETERS[reference_type]}
    return tuple(
        name
        for name in controller_schema().parameters
        if name in used or name.split('.')[0] in groups
    )


#: the gains of any law (the :attr:`LawSpec.gains` of ``law``)
LawGains = Union[FtHinfGains, FidcGains, PdGains]


@dataclass(frozen=True)
class ControllerConfig:
    """The validated node configuration, typed.

    The law is its name in :data:`~ftde_control.core.LAWS` and its typed parameter sets;
    :meth:`make_controller` builds a fresh one through its :class:`LawSpec`.

    Attributes:
        law: the law's name (:attr:`spec` is its :class:`LawSpec`).
        gains: its gains, an instance of ``spec.gains``.
        effort_limits: the effort limits (unlimited where not set).
        tde: the TDE parameters of a law with TDE (else ``None``); with ``inertia_scale`` set,
            its M̄ is M̄(0), only reported.
        observer: the observer gains of an observer law (else ``None``).
        inertia_scale: s of M̄(q) = s·M(q) of ``nominal_model`` (``tde.inertia: model``);
            ``None``: the constant M̄ of ``tde``.
        nominal_model: the rigid-body model of ``nominal_model`` (``None``: not set); for
            fidc, the model the law runs on (the paper's nominal arm if not set).
        command_delay: s from a sample's stamp until its torque acts on the arm (``None``: at
            once, lockstep).
        state_decimation: ~/state carries every k-th command's state.
    """

    law: str
    joints: Tuple[str, ...]
    rate_hz: float
    feedback_timeout: float
    gains: LawGains
    effort_limits: EffortLimits
    use_measured_effort: bool
    reference_type: str
    reference: Any  # a reference object, or None for 'topic'
    state_decimation: int
    tde: Optional[TdeParams] = None
    observer: Optional[ObserverGains] = None
    inertia_scale: Optional[float] = None
    nominal_model: Optional[Any] = None
    command_delay: Optional[float] = None

    @property
    def spec(self) -> LawSpec[Any]:
        """The law's :class:`LawSpec`."""
        return LAWS[self.law]

    @property
    def design_period(self) -> float:
        """The period, s, at which an observer law checks its observer–TDE loop: 1/rate_hz."""
        return 1.0 / self.rate_hz

    def make_controller(self) -> Controller:
        """Build a fresh law with these parameters (and its ``command_delay``, if set)."""
        spec, n = self.spec, len(self.joints)
        inertia = None
        if self.inertia_scale is not None:
            assert self.nominal_model is not None  # build_config requires it
            inertia = ConfigurationInertia(self.nominal_model.mass_matrix, self.inertia_scale, n)
        controller = spec.build(
            n,
            gains=self.gains,
            tde=self.tde,
            observer=self.observer,
            limits=self.effort_limits,
            inertia=inertia,
            model=self.nominal_model if spec.needs_model else None,
            design_period=self.design_period,
        )
        if self.command_delay is not None:
            controller.set_command_delay(self.command_delay)
        return controller

    def law_signature(self) -> Tuple[Any, ...]:
        """Return what the law is built from, comparable (a model by its type).

        Two configurations with equal signatures build the same law.
        """
        spec = self.spec
        model = self.nominal_model if (spec.needs_model or self.inertia_scale) else None
        return (
            self.law,
            _plain(self.gains),
            _plain(self.tde),
            _plain(self.observer),
            _plain(self.effort_limits.array),
            self.inertia_scale,
            None if model is None else type(model).__name__,
            self.design_period if spec.uses_observer else None,
        )


def _plain(value: Any) -> Any:
    """Return a parameter set or value as nested tuples of plain values, for comparison."""
    if isinstance(value, np.ndarray):
        return tuple(value.ravel().tolist())
    if value is None or isinstance(value, (int, float, str, bool)):
        return value
    if hasattr(value, '__dataclass_fields__'):
        return (type(value).__name__,) + tuple(
            (f.name, _plain(getattr(value, f.name))) for f in fields(value)
        )
    return type(value).__name__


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
        f'inertia_bar must have {n} (diagonal) or {n * n} values, got {m_bar.size}',
        fields=('inertia_bar',),
    )


def _naming_parameters(
    error: ParameterError, name_of: Callable[[str], Optional[str]], otherwise: Iterable[str]
) -> ParameterError:
    """Put the ROS parameters that a library error is about in front of its message.

    Args:
        error: raised by the library, its ``fields`` naming the library's fields (``l0``, ...).
        name_of: library field -> ROS parameter, or ``None`` (:func:`parameter_name`, ...).
        otherwise: the parameters to name if the error's fields name none.

    Returns:
        ``ParameterError('ft.l0, ft.lambda1: <the library's message>')``, the parameters in the
        order of the error's fields and its ``fields`` theirs.
    """
    named = dict.fromkeys(
        name for name in (name_of(field_name) for field_name in error.fields) if name is not None
    )  # ordered, without repeats
    parameters = tuple(named) or tuple(otherwise)
    return ParameterError(f'{", ".join(parameters)}: {error}', fields=parameters)


def _group_values(v: Mapping[str, Any], spec: LawSpec[Any], group: str, n: int) -> Dict[str, Any]:
    """Return the values set of a group's parameters ``<group>.<field>``, by field.

    A list is a per-joint value, broadcast to n; a parameter not set is left out (the
    dataclass's default).
    """
    values = {}
    for field_name in spec.group_fields(group):
        value = v[f'{group}.{field_name}']
        if value is not None:
            values[field_name] = _per_joint(value, n) if isinstance(value, list) else value
    return values


def build_config(values: Mapping[str, Any]) -> ControllerConfig:
    """Validate parameter values (defaults filled in) and build the configuration.

    Args:
        values: flat dotted names (``ft.l1``) to values; a name left out takes the schema's
            default (or is not set, for an optional one).

    Raises:
        ParameterError: any invalid value, with the parameter named. The schema checks
            types and bounds; the law's parameter sets and the reference are built here and
            the law once, so every error of the library's validation (such as its theorem
            conditions) surfaces at configuration time, its message led by the ROS parameters
            of its ``fields`` (``ft.l0, ft.lambda1: min(l0) = 0.1 violates ...``).
    """
    v = controller_schema().validate(values)
    law, reference_type = v['law'], v['reference.type']
    spec = LAWS[law]
    joints = tuple(v['joints'])
    n = len(joints)
    rate_hz, timeout = v['rate_hz'], v['feedback_timeout']
    model = nominal_model(v, joints)
    inertia_scale: Optional[float] = None
    if spec.uses_tde and v['tde.inertia'] == 'model':
        if v['inertia_bar'] is not None:
            raise ParameterError(
                'inertia_bar, tde.inertia: inertia_bar is the constant M-bar; with '
                'tde.inertia model leave it unset'
            )
        if model is None:
            raise ParameterError(
                'tde.inertia, nominal_model: tde.inertia model needs a nominal_model '
                '(urdf, with the parameter urdf, or paper_two_link)'
            )
        inertia_scale = v['tde.inertia_scale']
    if spec.needs_model and model is None:
        if n != 2:
            raise ParameterError(
                f'law, nominal_model: {law} is model-based; without nominal_model it takes the '
                f'paper two-link arm, which has 2 joints, not {n}: set nominal_model urdf'
            )
        from ..models.two_link import TABLE1_NOMINAL, TwoLinkModel

        model = TwoLinkModel(TABLE1_NOMINAL)
    try:
        reference = _reference(v, reference_type, n)
    except ParameterError as error:
        names = REFERENCE_LIBRARY_NAMES[reference_type]
        raise _naming_parameters(error, names.get, sorted(set(names.values()))) from error
    try:
        config = ControllerConfig(
            law=law,
            joints=joints,
            rate_hz=rate_hz,
            feedback_timeout=timeout,
            gains=spec.gains(n, **_group_values(v, spec, spec.gain_group, n)),
            effort_limits=EffortLimits(
                n,
                None
                if v['effort_limits'] is None
                else tuple(_per_joint(v['effort_limits'], n).tolist()),
            ),
            use_measured_effort=v['use_measured_effort'],
            reference_type=reference_type,
            reference=reference,
            state_decimation=v['state_decimation'],
            tde=_tde_params(v, spec, n, model, inertia_scale),
            observer=(
                ObserverGains(**_group_values(v, spec, 'observer', n))
                if spec.uses_observer
                else None
            ),
            inertia_scale=inertia_scale,
            nominal_model=model,
            command_delay=v['command_delay'],
        )
        config.make_controller()  # surfaces every validation error of the library now
    except ParameterError as error:
        raise _naming_parameters(
            error, lambda field_name: parameter_name(spec, field_name), ('law',)
        ) from error
    return config


def _tde_params(
    v: Mapping[str, Any],
    spec: LawSpec[Any],
    n: int,
    model: Optional[Any],
    inertia_scale: Optional[float],
) -> Optional[TdeParams]:
    """Return the TdeParams of ``inertia_bar`` and ``tde.*`` (``None``: a law without TDE).

    With M̄(q) of the model (``inertia_scale`` set), its M̄ is M̄(0), which it only reports.
    """
    if not spec.uses_tde:
        return None
    time_constant = v['tde.filter_time_constant']
    if time_constant is None:
        time_constant = spec.default_tde_filter_time_constant
    m_bar: Optional[np.ndarray]
    if inertia_scale is not None:
        assert model is not None  # build_config requires it
        m_bar = ConfigurationInertia(model.mass_matrix, inertia_scale, n).at([0.0] * n).copy()
    else:
        m_bar = inertia_bar_parameter(v['inertia_bar'], n)
    return TdeParams(n, m_bar, time_constant)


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
