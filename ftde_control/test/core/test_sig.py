# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Sig^ξ and its singularity-free derivative (eq. 20) against hand-computed values."""

import numpy as np
import pytest

from ftde_control.core import sig, sig_derivative


def test_sig_matches_signed_power():
    x = np.array([-8.0, -1.0, 0.0, 0.25, 4.0])
    np.testing.assert_allclose(sig(x, 0.5), [-np.sqrt(8.0), -1.0, 0.0, 0.5, 2.0])


def test_sig_is_odd_and_zero_at_zero():
    x = np.linspace(-3.0, 3.0, 13)
    np.testing.assert_allclose(sig(-x, 0.8), -sig(x, 0.8))
    assert sig(np.zeros(1), 0.8)[0] == 0.0


def test_derivative_outside_band_is_exact_chain_rule():
    x = np.array([0.5, -2.0])
    dx = np.array([3.0, 1.5])
    expected = 0.8 * np.abs(x) ** (-0.2) * dx
    np.testing.assert_allclose(sig_derivative(x, dx, 0.8, zeta=1e-3, delta=1e-3), expected)
    # and it is the derivative of sig: compare with a central difference
    h = 1e-7
    numeric = (sig(x + h * dx, 0.8) - sig(x - h * dx, 0.8)) / (2 * h)
    np.testing.assert_allclose(sig_derivative(x, dx, 0.8, 1e-3, 1e-3), numeric, rtol=1e-6)


def test_derivative_inside_band_uses_delta_and_stays_bounded():
    x = np.array([0.0, 1e-12, -5e-4])
    dx = np.array([2.0, 2.0, 2.0])
    value = sig_derivative(x, dx, 0.8, zeta=1e-3, delta=0.01)
    np.testing.assert_allclose(value, 0.8 * 0.01 ** (-0.2) * 2.0)
    assert np.all(np.isfinite(value))


def test_derivative_is_zero_when_signal_is_constant():
    np.testing.assert_array_equal(
        sig_derivative(np.array([0.0, 0.3]), np.zeros(2), 0.8, 1e-3, 1e-3), [0.0, 0.0]
    )


@pytest.mark.parametrize('x', [0.999e-3, 1.001e-3])
def test_derivative_continuous_at_band_edge_when_delta_equals_zeta(x):
    value = sig_derivative(np.array([x]), np.array([1.0]), 0.8, 1e-3, 1e-3)[0]
    assert value == pytest.approx(0.8 * 1e-3 ** (-0.2), rel=1e-3)
