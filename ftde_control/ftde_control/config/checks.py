# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Configure-time checks: whether this configuration may command an arm, and its warnings.

Run by the node's ``configure`` transition (and before a runtime change while configured),
never per sample: effort limits must be set unless ``allow_unlimited_effort``; on the paper's
two-link arm, M̄ is checked against condition (A5); on a URDF arm, TDE's error map is checked
for divergence over the sampled workspace (``ftde check-mbar`` does the closed-loop check).
"""

from __future__ import annotations

import math
from typing import List, Optional

import numpy as np

from ..core.errors import ParameterError
from ..core.params import ObserverGains
from . import ControllerConfig
from .supervision import Supervision, effort_limits_of


def start_checks(config: ControllerConfig, supervision: Supervision) -> List[str]:
    """Check a configuration before it commands an arm; returns the warnings, as text.

    Raises:
        ParameterError: the configuration must not command an arm: no (finite) effort
            limits without ``allow_unlimited_effort``.
    """
    warnings = []
    if effort_limits_of(config) is None:
        if not supervision.allow_unlimited_effort:
            raise ParameterError(
                'effort_limits: not set (or infinite), so the torque would be unlimited; set '
                'effort_limits (N m per joint) for the arm, or allow_unlimited_effort: true for '
                'a simulation'
            )
        warnings.append('effort_limits not set: the torque is unlimited (allow_unlimited_effort)')
    if supervision.nominal_model == 'urdf':
        warning = urdf_arm_tde_check(config, supervision)
        if warning:
            warnings.append(warning)
    if supervision.nominal_model == 'paper_two_link' and len(config.joints) == 2:
        contraction = paper_arm_contraction(config, supervision)
        if contraction is not None and contraction >= 1.0:
            warnings.append(
                'inertia_bar violates condition (A5) on the paper two-link arm: '
                f'max ||I - M(q)^-1 M-bar|| = {contraction:.3f} >= 1, so TDE may diverge'
            )
    return warnings


#: configurations :func:`urdf_arm_tde_check` samples (about 50 ms at 7 joints)
URDF_CHECK_SAMPLES = 500


def urdf_arm_tde_check(config: ControllerConfig, supervision: Supervision) -> str:
    """Warn if the constant M̄ makes TDE's error map unstable somewhere on the URDF arm.

    Samples :data:`URDF_CHECK_SAMPLES` configurations within ``position_limits`` (else the
    URDF's) and takes the worst spectral radius of the TDE error map
    (:func:`ftde_control.analysis.mbar.worst_case`). A radius ≥ 1 means TDE diverges there
    whatever the gains; a radius < 1 is necessary, not sufficient (``ftde check-mbar`` runs the
    closed loop). Nothing to check for a law without TDE (fidc) or ``tde.inertia: model``.

    Returns:
        The warning, or ``''``.
    """
    model, tde = config.nominal_model, config.tde
    if model is None or tde is None or config.inertia_scale is not None:
        return ''
    from ..analysis.mbar import TdeLoop, sample_configurations, worst_case

    configurations = sample_configurations(model, URDF_CHECK_SAMPLES, seed=0)
    lower, upper = supervision.position_lower, supervision.position_upper
    if lower is not None:
        configurations = np.maximum(configurations, lower)
    if upper is not None:
        configurations = np.minimum(configurations, upper)
    observer = config.observer if config.observer is not None else ObserverGains()
    loop = TdeLoop(config.law, config.design_period, tde.filter_time_constant, observer)
    worst = worst_case(model, tde.inertia_bar, configurations, loop)
    if worst.stable:
        return ''
    where = ', '.join(f'{q:.2f}' for q in worst.radius_configuration)
    return (
        f'inertia_bar makes TDE diverge on the URDF arm: the error map of {config.law} has '
        f'spectral radius {worst.spectral_radius:.3f} >= 1 at q = [{where}] (worst of '
        f'{worst.samples} sampled configurations); run ftde check-mbar for an M-bar, or use '
        'tde.inertia: model'
    )


def paper_arm_contraction(config: ControllerConfig, supervision: Supervision) -> Optional[float]:
    """``max ‖I − M(q)⁻¹M̄‖`` of the configured M̄ on the paper's Table 1 arm.

    Over the elbow's range (M depends on q2 only): its position limits, else a full turn.
    ``None`` for a law without TDE (fidc) or with M̄(q) of the model.
    """
    if config.tde is None or config.inertia_scale is not None:
        return None  # no M-bar, or M-bar(q) of the model: (A5) holds by construction
    from ..core.stability import configuration_grid, tde_contraction
    from ..models import TABLE1_ACTUAL, TwoLinkModel

    m_bar = config.tde.inertia_bar
    low, high = -math.pi, math.pi
    if supervision.position_lower is not None and math.isfinite(supervision.position_lower[1]):
        low = max(low, float(supervision.position_lower[1]))
    if supervision.position_upper is not None and math.isfinite(supervision.position_upper[1]):
        high = min(high, float(supervision.position_upper[1]))
    grid = configuration_grid([0.0, low], [0.0, high], 73)
    return float(tde_contraction(TwoLinkModel(TABLE1_ACTUAL).mass_matrix, m_bar, grid))
