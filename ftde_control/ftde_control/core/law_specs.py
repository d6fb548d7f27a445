# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The registry of the control laws: what defines each law, written once.

A :class:`LawSpec` says of a law its name, its controller class, its typed gains, whether it
estimates the uncertainty by TDE (and so takes a :class:`~.params.TdeParams`, M̄), whether it
observes the velocity (:class:`~.params.ObserverGains`), whether it needs measured velocities
or a rigid-body model, its default TDE filter time constant, and the parameter groups of the
controller node's schema it reads. :data:`LAWS` maps each name to its spec. A law is built
from typed parameter sets by :meth:`LawSpec.build`, or from keywords by
:func:`make_controller`, the library's convenience::

    spec = LAWS['ft_tde_ob']
    controller = spec.build(2, gains=FtHinfGains(2, l1=10.0), limits=EffortLimits(2, 100.0))
    controller = make_controller('ft_tde_ob', 2, l1=10.0, effort_limits=100.0)  # the same

The defaults (the paper's values) are written once, in the signatures of the parameter
dataclasses (:mod:`.params`); :meth:`LawSpec.defaults` reads them from there. The only default
a spec itself states is its TDE filter time constant, which depends on the law (4 ms for
FT-TDE-OB, which needs one to be stable; see :mod:`.observer`).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import (
    Any,
    Callable,
    Dict,
    Generic,
    Mapping,
    Optional,
    Tuple,
    Type,
    TypeVar,
)

from .errors import ParameterError
from .laws import (
    DEFAULT_DESIGN_PERIOD,
    Controller,
    FidcController,
    FtTdeController,
    FtTdeObController,
    TdcController,
)
from .linalg import ConfigurationInertia
from .models import RigidBodyModel
from .params import EffortLimits, FidcGains, FtHinfGains, ObserverGains, PdGains, TdeParams

#: the gains of one law: one of the gain dataclasses of :mod:`.params`
G = TypeVar('G', FtHinfGains, FidcGains, PdGains)


@dataclass(frozen=True)
class LawParts:
    """What a law is built from besides its gains, checked by :meth:`LawSpec.build`.

    Attributes:
        limits: the effort limits.
        tde: the TDE parameters (``None`` exactly for a law without TDE).
        observer: the observer gains (``None`` exactly for a law without the observer).
        inertia: M̄(q) of a model, for a law with TDE (``None``: the constant ``tde``'s M̄).
        model: the nominal rigid-body model of a model-based law (``None`` otherwise).
        design_period: s, the period at which an observer law checks its observer–TDE loop.
    """

    limits: EffortLimits
    tde: Optional[TdeParams] = None
    observer: Optional[ObserverGains] = None
    inertia: Optional[ConfigurationInertia] = None
    model: Optional[RigidBodyModel] = None
    design_period: float = DEFAULT_DESIGN_PERIOD

    def required_tde(self) -> TdeParams:
        """``tde``, which :meth:`LawSpec.build` has set for a law with TDE."""
        assert self.tde is not None
        return self.tde

    def required_observer(self) -> ObserverGains:
        """``observer``, which :meth:`LawSpec.build` has set for an observer law."""
        assert self.observer is not None
        return self.observer

    def required_model(self) -> RigidBodyModel:
        """``model``, which :meth:`LawSpec.build` has checked for a model-based law."""
        assert self.model is not None
        return self.model


def _field_names(cls: type) -> Tuple[str, ...]:
    """Return the fields of a parameter dataclass that its user sets (not ``n_joints``)."""
    return tuple(f.name for f in fields(cls) if f.name != 'n_joints' and not f.name.startswith('_'))


def _signature_defaults(cls: type) -> Dict[str, Any]:
    """Return the defaults of a parameter dataclass's fields, from its ``__init__``."""
    parameters = inspect.signature(cls).parameters
    return {name: parameters[name].default for name in _field_names(cls)}


#: make_controller's keywords for the TDE parameters -> :class:`TdeParams`' fields
_TDE_KEYWORDS = {'inertia_bar': 'inertia_bar', 'tde_filter_time_constant': 'filter_time_constant'}
#: make_controller's keywords for M̄(q) = s·M(q) of a model (:class:`ConfigurationInertia`)
_INERTIA_KEYWORDS = ('inertia_model', 'inertia_scale')


@dataclass(frozen=True)
class LawSpec(Generic[G]):
    """What defines one control law.

    Attributes:
        name: the registry name, e.g. ``'ft_tde_ob'`` (the controller's ``name``).
        controller: the controller class.
        gains: the class of its gains (:class:`FtHinfGains`, :class:`FidcGains` or
            :class:`PdGains`).
        gain_group: the schema's parameter group of those gains (``ft``, ``fidc``, ``tdc``).
        description: one line.
        uses_tde: it estimates the uncertainty by TDE: takes a :class:`TdeParams` (M̄, T_w),
            or M̄(q) of a model.
        uses_observer: it estimates the velocity with the high-gain observer
            (:class:`ObserverGains`) and checks the observer–TDE loop at a design period.
        needs_model: it is model-based: takes a nominal :class:`RigidBodyModel`.
        default_tde_filter_time_constant: T_w, s, of its TDE low-pass unless given
            (``None`` for a law without TDE).
    """

    name: str
    controller: Type[Controller]
    gains: Type[G]
    gain_group: str
    description: str
    uses_tde: bool
    uses_observer: bool
    needs_model: bool
    default_tde_filter_time_constant: Optional[float]
    _construct: Callable[[G, LawParts], Controller] = field(repr=False, compare=False)

    @property
    def needs_velocity(self) -> bool:
        """Whether ``step`` needs the measured velocity ``dq`` (the controller class says)."""
        return self.controller.needs_velocity

    @property
    def parameter_groups(self) -> Tuple[str, ...]:
        """The groups of the controller node's schema this law reads, besides the common ones.

        ``inertia_bar`` and ``tde`` for a law with TDE, its gains' group, and ``observer``.
        """
        groups: Tuple[str, ...] = ('inertia_bar', 'tde') if self.uses_tde else ()
        groups += (self.gain_group,)
        return groups + (('observer',) if self.uses_observer else ())

    @property
    def parameter_sets(self) -> Mapping[str, type]:
        """The parameter dataclass of each group it reads: ``{'ft': FtHinfGains, ...}``.

        M̄ (the ``inertia_bar`` group) is the field of :class:`TdeParams` of that name.
        """
        sets: Dict[str, type] = {self.gain_group: self.gains}
        if self.uses_tde:
            sets['tde'] = TdeParams
        if self.uses_observer:
            sets['observer'] = ObserverGains
        return MappingProxyType(sets)

    def group_fields(self, group: str) -> Tuple[str, ...]:
        """Return the fields of a group's parameter dataclass (``'observer'`` -> h1, h2, epsilon).

        Raises:
            KeyError: a group this law does not read from a dataclass.
        """
        return _field_names(self.parameter_sets[group])

    def group_of(self, field_name: str) -> Optional[str]:
        """Return the group of a field of this law's parameter sets (``'l0'`` -> ``'ft'``).

        The field names of one law's sets are distinct, so a :class:`ParameterError`'s
        ``fields`` name their groups; ``None`` for a name that is no such field.
        """
        if field_name == 'inertia_bar' and self.uses_tde:
            return 'inertia_bar'
        for group, cls in self.parameter_sets.items():
            if field_name in _field_names(cls):
                return group
        return None

    def defaults(self) -> Mapping[str, Mapping[str, Any]]:
        """Return the law's defaults by group, read from the dataclasses' signatures.

        Per-joint gains are given as the scalar every joint takes; ``None`` is a default that
        the dataclass derives (``fidc``'s ``beta2``) or that it has only for the paper's arm
        (``inertia_bar``). The ``tde`` group's ``filter_time_constant`` is the law's.
        """
        result: Dict[str, Mapping[str, Any]] = {}
        for group, cls in self.parameter_sets.items():
            values = _signature_defaults(cls)
            if cls is TdeParams:
                values['filter_time_constant'] = self.default_tde_filter_time_constant
            result[group] = MappingProxyType(values)
        return MappingProxyType(result)

    def keywords(self) -> Tuple[str, ...]:
        """Return the keywords :func:`make_controller` takes for this law, sorted."""
        names = set(_field_names(self.gains)) | {'effort_limits'}
        if self.uses_tde:
            names |= set(_TDE_KEYWORDS) | set(_INERTIA_KEYWORDS)
        if self.uses_observer:
            names |= set(_field_names(ObserverGains)) | {'design_period'}
        if self.needs_model:
            names.add('model')
        return tuple(sorted(names))

    def build(
        self,
        n_joints: int,
        *,
        gains: Optional[G] = None,
        tde: Optional[TdeParams] = None,
        observer: Optional[ObserverGains] = None,
        limits: Optional[EffortLimits] = None,
        inertia: Optional[ConfigurationInertia] = None,
        model: Optional[RigidBodyModel] = None,
        design_period: float = DEFAULT_DESIGN_PERIOD,
    ) -> Controller:
        """Build a fresh controller of this law from typed parameter sets.

        Args:
            n_joints: n.
            gains: an instance of :attr:`gains` (default: its defaults, the paper's).
            tde: for a law with TDE (default: the paper's M̄ for n = 2, or M̄(0) of
                ``inertia``, and :attr:`default_tde_filter_time_constant`).
            observer: for an observer law (default: the paper's gains).
            limits: effort limits (default: none).
            inertia: M̄(q) = s·M(q) of a model, for a law with TDE (an extension beyond the
                paper; ``tde``'s M̄ is then only reported).
            model: the nominal model, required by a model-based law.
            design_period: s, at which an observer law checks its observer–TDE loop.

        Raises:
            ParameterError: a parameter set of the wrong type or joint count, one this law
                does not take, a missing model, or an invalid value (``fields`` set).
        """
        if gains is None:
            gains = self.gains(n_joints)
        elif not isinstance(gains, self.gains):
            raise ParameterError(
                f'{self.name} takes {self.gains.__name__}, got {type(gains).__name__}',
                fields=('gains',),
            )
        if limits is None:
            limits = EffortLimits(n_joints)
        given = {'gains': gains.n_joints, 'limits': limits.n_joints}
        if tde is not None:
            given['tde'] = tde.n_joints
        if inertia is not None:
            given['inertia'] = inertia.n_joints
        if model is not None:
            given['model'] = model.n_joints
        wrong = tuple(name for name, n in given.items() if n != n_joints)
        if wrong:
            got = ', '.join(f'{name} for {given[name]}' for name in wrong)
            raise ParameterError(f'{self.name} for {n_joints} joints got {got}', fields=wrong)
        refused = [
            name
            for name, value, taken in (
                ('tde', tde, self.uses_tde),
                ('inertia', inertia, self.uses_tde),
                ('observer', observer, self.uses_observer),
                ('model', model, self.needs_model),
            )
            if value is not None and not taken
        ]
        if refused:
            raise ParameterError(f'{self.name} does not take {refused}', fields=tuple(refused))
        if self.needs_model and not isinstance(model, RigidBodyModel):
            raise ParameterError(
                f'{self.name} is model-based: pass model= a RigidBodyModel (mass_matrix, '
                'coriolis_vector, gravity_vector), e.g. ftde_control.models.TwoLinkModel('
                "ftde_control.models.TABLE1_NOMINAL) for the paper's arm",
                fields=('model',),
            )
        if self.uses_tde and tde is None:
            inertia_bar = None if inertia is None else inertia.at([0.0] * n_joints).copy()
            tde = TdeParams(n_joints, inertia_bar, self.default_tde_filter_time_constant or 0.0)
        if self.uses_observer and observer is None:
            observer = ObserverGains()
        parts = LawParts(limits, tde, observer, inertia, model, design_period)
        return self._construct(gains, parts)


def _ft_tde(gains: FtHinfGains, parts: LawParts) -> Controller:
    return FtTdeController(gains, parts.required_tde(), parts.limits, parts.inertia)


def _ft_tde_ob(gains: FtHinfGains, parts: LawParts) -> Controller:
    return FtTdeObController(
        gains,
        parts.required_observer(),
        parts.required_tde(),
        parts.limits,
        parts.design_period,
        parts.inertia,
    )


def _fidc(gains: FidcGains, parts: LawParts) -> Controller:
    return FidcController(gains, parts.required_model(), parts.limits)


def _tdc(gains: PdGains, parts: LawParts) -> Controller:
    return TdcController(gains, parts.required_tde(), parts.limits, parts.inertia)


_SPECS: Tuple[LawSpec[Any], ...] = (
    LawSpec(
        name='ft_tde',
        controller=FtTdeController,
        gains=FtHinfGains,
        gain_group='ft',
        description='finite-time H-infinity law with TDE on measured velocities, eq. (12)',
        uses_tde=True,
        uses_observer=False,
        needs_model=False,
        default_tde_filter_time_constant=0.0,
        _construct=_ft_tde,
    ),
    LawSpec(
        name='ft_tde_ob',
        controller=FtTdeObController,
        gains=FtHinfGains,
        gain_group='ft',
        description='FT-TDE on positions only, with the high-gain observer, eqs. (21)-(22)',
        uses_tde=True,
        uses_observer=True,
        needs_model=False,
        default_tde_filter_time_constant=4e-3,
        _construct=_ft_tde_ob,
    ),
    LawSpec(
        name='fidc',
        controller=FidcController,
        gains=FidcGains,
        gain_group='fidc',
        description='finite-time inverse dynamics on a nominal model, eq. (24) (the baseline)',
        uses_tde=False,
        uses_observer=False,
        needs_model=True,
        default_tde_filter_time_constant=None,
        _construct=_fidc,
    ),
    LawSpec(
        name='tdc',
        controller=TdcController,
        gains=PdGains,
        gain_group='tdc',
        description='classic time-delay control: PD outer loop with TDE',
        uses_tde=True,
        uses_observer=False,
        needs_model=False,
        default_tde_filter_time_constant=0.0,
        _construct=_tdc,
    ),
)

#: every law by name, in the order above (ft_tde, ft_tde_ob, fidc, tdc)
LAWS: Mapping[str, LawSpec[Any]] = MappingProxyType({spec.name: spec for spec in _SPECS})


def law_spec(name: str) -> LawSpec[Any]:
    """Return the spec of a law by name.

    Raises:
        ParameterError: an unknown name (``fields == ('name',)``).
    """
    try:
        return LAWS[name]
    except (KeyError, TypeError):
        raise ParameterError(
            f'unknown law {name!r}; choose one of {sorted(LAWS)}', fields=('name',)
        ) from None


def make_controller(name: str, n_joints: int, **params: Any) -> Controller:
    """Build a law by name with the paper's parameters as defaults.

    The keywords are split by the fields of the law's parameter dataclasses and given to
    :meth:`LawSpec.build`; :meth:`LawSpec.keywords` lists the ones a law takes.

    Args:
        name: ``'ft_tde'``, ``'ft_tde_ob'``, ``'fidc'`` or ``'tdc'`` (:data:`LAWS`).
        n_joints: number of joints n.
        **params: overrides, by the field names of the parameter dataclasses:
            the gains ``xi, l0, l1, l2, gamma, lambda1, lambda2, zeta, delta``
            (:class:`FtHinfGains`) of ``ft_tde`` and ``ft_tde_ob``, ``kp, kd, beta1, beta2``
            (:class:`FidcGains`) of ``fidc``, ``kp, kd`` (:class:`PdGains`) of ``tdc``;
            for the laws with TDE ``inertia_bar`` (M̄) and ``tde_filter_time_constant``
            (:class:`TdeParams`), or instead of M̄ ``inertia_model`` (anything with
            ``mass_matrix(q)``, e.g. a :class:`~ftde_control.models.rigid_body.UrdfModel`)
            and ``inertia_scale`` s (default 1) for ``M̄(q) = s·M(q)``, an extension beyond the
            paper (:class:`~ftde_control.core.linalg.ConfigurationInertia`); observer
            ``h1, h2, epsilon`` (:class:`ObserverGains`) and ``design_period`` (s) for
            ``ft_tde_ob``; the required nominal ``model`` (a :class:`RigidBodyModel`) for
            ``fidc``; ``effort_limits`` for all (N·m: one value or n, ``None`` or ``inf``
            unlimited; :class:`EffortLimits`).

    Raises:
        ParameterError: unknown law or parameter name, or an invalid value; its ``fields``
            name the parameters (by the dataclasses' field names).
    """
    spec = law_spec(name)
    accepted = spec.keywords()
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise ParameterError(
            f'{name} does not take {unknown}; it takes {list(accepted)}', fields=tuple(unknown)
        )
    limits = EffortLimits(n_joints, params.pop('effort_limits', None))
    gain_fields = _field_names(spec.gains)
    gains = spec.gains(n_joints, **{key: params.pop(key) for key in gain_fields if key in params})
    tde: Optional[TdeParams] = None
    inertia: Optional[ConfigurationInertia] = None
    if spec.uses_tde:
        tde_values = {_TDE_KEYWORDS[key]: params.pop(key) for key in _TDE_KEYWORDS if key in params}
        inertia = _model_inertia(n_joints, params.pop('inertia_model', None), params)
        if inertia is not None:
            if 'inertia_bar' in tde_values:
                raise ParameterError(
                    'give inertia_bar (a constant M̄) or inertia_model, not both',
                    fields=('inertia_bar', 'inertia_model'),
                )
            # M̄(0), what TdeParams reports
            tde_values['inertia_bar'] = inertia.at([0.0] * n_joints).copy()
        tde_values.setdefault('filter_time_constant', spec.default_tde_filter_time_constant)
        tde = TdeParams(n_joints, **tde_values)
    observer = None
    if spec.uses_observer:
        observer_fields = _field_names(ObserverGains)
        observer = ObserverGains(
            **{key: params.pop(key) for key in observer_fields if key in params}
        )
    return spec.build(
        n_joints,
        gains=gains,
        tde=tde,
        observer=observer,
        limits=limits,
        inertia=inertia,
        model=params.pop('model', None),
        design_period=params.pop('design_period', DEFAULT_DESIGN_PERIOD),
    )


def _model_inertia(
    n_joints: int, inertia_model: Any, params: Dict[str, Any]
) -> Optional[ConfigurationInertia]:
    """M̄(q) = s·M(q) of ``inertia_model`` with ``inertia_scale`` (popped from ``params``)."""
    scale = params.pop('inertia_scale', None)
    if inertia_model is None:
        if scale is not None:
            raise ParameterError(
                'inertia_scale scales an inertia_model, and none is given',
                fields=('inertia_scale',),
            )
        return None
    mass_matrix = getattr(inertia_model, 'mass_matrix', None)
    if not callable(mass_matrix):
        raise ParameterError(
            'inertia_model needs a mass_matrix(q) method (n, n)', fields=('inertia_model',)
        )
    return ConfigurationInertia(mass_matrix, 1.0 if scale is None else scale, n_joints)
