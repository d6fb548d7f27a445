# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The pure-Python two-link model of eq. (23): Table 1 values, C, G, inverse dynamics."""

import math

import numpy as np
import pytest

from ftde_control.core import ParameterError
from ftde_control.models import TABLE1_ACTUAL, TwoLinkModel, TwoLinkParameters


def test_mass_matrix_table1_at_straight_arm():
    # m11 = 2·1 + 1.5·0.64 + 2·1.5·0.8 + 5 = 10.36, m12 = 0.96 + 1.2 = 2.16, m22 = 0.96 + 5 = 5.96
    np.testing.assert_allclose(
        TwoLinkModel(TABLE1_ACTUAL).mass_matrix(np.zeros(2)), [[10.36, 2.16], [2.16, 5.96]]
    )


def test_coriolis_vector_is_eq_23():
    q, dq = np.array([0.0, 0.5]), np.array([1.5, -2.0])
    b = 1.5 * 1.0 * 0.8 * math.sin(0.5)
    c_matrix = np.array([[-2 * b * dq[1], -b * dq[1]], [b * dq[0], 0.0]])
    np.testing.assert_allclose(TwoLinkModel(TABLE1_ACTUAL).coriolis_vector(q, dq), c_matrix @ dq)


def test_gravity_of_point_masses():
    params = TwoLinkParameters(**{**TABLE1_ACTUAL.__dict__, 'gravity': 9.81})
    g = TwoLinkModel(params).gravity_vector(np.zeros(2))
    np.testing.assert_allclose(g, [2.0 * 9.81 * 1.0 + 1.5 * 9.81 * 0.8, 1.5 * 9.81 * 0.8])
    np.testing.assert_allclose(
        TwoLinkModel(TABLE1_ACTUAL).gravity_vector(np.array([0.3, 0.1])), [0.0, 0.0]
    )


def test_model_parameters_validated():
    with pytest.raises(ParameterError, match='m2'):
        TwoLinkParameters(r1=1.0, r2=0.8, J1=5.0, J2=5.0, m1=0.5, m2=0.0)


def test_inverse_dynamics_is_m_ddq_plus_c_dq_plus_g():
    model = TwoLinkModel(TwoLinkParameters(**{**TABLE1_ACTUAL.__dict__, 'gravity': 9.81}))
    q, dq, ddq = np.array([0.4, -1.1]), np.array([1.5, -2.0]), np.array([-3.0, 7.0])
    expected = model.mass_matrix(q) @ ddq + model.coriolis_vector(q, dq) + model.gravity_vector(q)
    np.testing.assert_allclose(model.inverse_dynamics(q, dq, ddq), expected, rtol=1e-13)
    # and it inverts the forward dynamics the plant integrates
    ddq_back = model.forward_dynamics(q, dq, model.inverse_dynamics(q, dq, ddq))
    np.testing.assert_allclose(ddq_back, ddq, rtol=1e-12)
