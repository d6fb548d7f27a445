# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The configure-time checks (:func:`start_checks`), which the runtime package re-exports.

They live in :mod:`ftde_control.config.checks`, beside the configuration, and run at
``configure`` and before a runtime change, never per sample (docs/design.md).
"""

import math

import numpy as np
import pytest

from ftde_control.config import build_config, controller_schema
from ftde_control.core import ParameterError
from ftde_control.runtime import start_checks, supervision_from


def test_configure_needs_effort_limits_and_checks_a5_on_the_paper_arm():
    def checks(**values):
        checked = controller_schema().validate(values)
        return start_checks(build_config(checked), supervision_from(checked, 2))

    with pytest.raises(ParameterError, match='effort_limits: not set'):
        checks()
    with pytest.raises(ParameterError, match='effort_limits'):
        checks(effort_limits=[math.inf])
    assert 'unlimited' in checks(allow_unlimited_effort=True)[0]
    assert checks(effort_limits=[10.0], nominal_model='paper_two_link') == []  # M-bar: 0.361
    (warning,) = checks(
        effort_limits=[10.0], nominal_model='paper_two_link', inertia_bar=[25.0, 25.0]
    )
    assert '(A5)' in warning
    assert checks(effort_limits=[10.0], inertia_bar=[25.0, 25.0]) == []  # arm not known
    with pytest.raises(ParameterError, match='position_limits.lower must be below'):
        checks(**{'position_limits.lower': [1.0], 'position_limits.upper': [0.0]})


def test_configure_warns_when_a_constant_m_bar_makes_tde_diverge_on_a_urdf_arm(three_joint_urdf):
    def checks(**values):
        values = {
            'effort_limits': [50.0],
            'joints': ['j1', 'j2', 'j3'],
            'nominal_model': 'urdf',
            'urdf': three_joint_urdf,
            **values,
        }
        checked = controller_schema().validate(values)
        return start_checks(build_config(checked), supervision_from(checked, 3))

    (warning,) = checks(inertia_bar=[100.0, 100.0, 100.0])  # 100x and more the arm's inertia
    assert warning.startswith('inertia_bar makes TDE diverge on the URDF arm: the error map of')
    assert 'of 500 sampled configurations' in warning and 'ftde check-mbar' in warning
    assert checks(**{'tde.inertia': 'model'}) == []  # M-bar(q) = M(q): (A5) holds everywhere
    from ftde_control.analysis.mbar import TdeLoop, propose_mbar, sample_configurations

    urdf = {'joints': ['j1', 'j2', 'j3'], 'nominal_model': 'urdf', 'urdf': three_joint_urdf}
    model = build_config({**urdf, 'law': 'fidc'}).nominal_model
    # M(0) is what one would try first: the arm folds, and elsewhere its inertia is 6x smaller
    q0 = np.zeros(3)
    (warning,) = checks(inertia_bar=model.mass_matrix(q0).ravel().tolist(), law='ft_tde')
    assert 'spectral radius' in warning
    # what check-mbar proposes for the same sample (worst radius 0.78 for ft_tde): no warning
    samples = sample_configurations(model, 500, seed=0)
    proposal = propose_mbar(model, samples, loop=TdeLoop('ft_tde'))
    assert proposal.worst.stable
    assert checks(inertia_bar=proposal.inertia_bar.ravel().tolist(), law='ft_tde') == []
