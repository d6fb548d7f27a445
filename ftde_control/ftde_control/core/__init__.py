# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Pure numpy core of ftde: no ROS below this package.

The public entry point is :func:`make_controller`, or :data:`LAWS`, the registry of the laws
(a :class:`LawSpec` each), whose :meth:`LawSpec.build` takes the typed parameter dataclasses;
the parameter dataclasses, the building blocks (Sig, TDE, observer) and the stability checks
are exported for users who compose their own loops.
"""

from .errors import (
    FtdeError,
    InputError,
    NumericalError,
    ParameterError,
    SampleTimeError,
    StateError,
)
from .law_specs import LAWS, LawParts, LawSpec, law_spec, make_controller
from .laws import (
    Controller,
    FidcController,
    FtHinfLaw,
    FtTdeController,
    FtTdeObController,
    TdcController,
    ft_hinf_acceleration,
)
from .models import RigidBodyModel
from .observer import HighGainObserver, observer_correction_gains
from .params import (
    PAPER_TWO_LINK_INERTIA_BAR,
    EffortLimits,
    FidcGains,
    FtHinfGains,
    ObserverGains,
    PdGains,
    TdeParams,
)
from .references import (
    HoldReference,
    MultiSineReference,
    SineReference,
    TrajectoryReference,
    paper_reference,
)
from .sig import sig, sig_derivative, sig_derivative_float, sig_float
from .stability import (
    configuration_grid,
    observer_tde_error_matrix,
    observer_tde_spectral_radius,
    tde_contraction,
)
from .tde import TimeDelayEstimator

__all__ = [
    'FtdeError',
    'InputError',
    'NumericalError',
    'ParameterError',
    'SampleTimeError',
    'StateError',
    'LAWS',
    'LawParts',
    'LawSpec',
    'law_spec',
    'Controller',
    'FidcController',
    'FtTdeController',
    'FtTdeObController',
    'TdcController',
    'FtHinfLaw',
    'ft_hinf_acceleration',
    'make_controller',
    'RigidBodyModel',
    'HighGainObserver',
    'observer_correction_gains',
    'PAPER_TWO_LINK_INERTIA_BAR',
    'EffortLimits',
    'FidcGains',
    'FtHinfGains',
    'ObserverGains',
    'PdGains',
    'TdeParams',
    'HoldReference',
    'MultiSineReference',
    'SineReference',
    'TrajectoryReference',
    'paper_reference',
    'sig',
    'sig_derivative',
    'sig_float',
    'sig_derivative_float',
    'configuration_grid',
    'observer_tde_error_matrix',
    'observer_tde_spectral_radius',
    'tde_contraction',
    'TimeDelayEstimator',
]
