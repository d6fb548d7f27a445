# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Sig^ξ and its singularity-free derivative (eq. 20) against hand-computed values."""

import math

import numpy as np
import pytest

from ftde_control.core import sig, sig_derivative, sig_derivative_float, sig_float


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


def test_float_kernels_by_hand():
    assert sig_float(-8.0, 0.5) == -math.sqrt(8.0) and sig_float(0.25, 0.5) == 0.5
    assert math.copysign(1.0, sig_float(-0.0, 0.8)) == -1.0  # Sig keeps the sign of zero
    assert sig_derivative_float(0.5, 3.0, 0.8, 1e-3, 1e-3) == pytest.approx(
        0.8 * 0.5 ** (-0.2) * 3.0, rel=1e-14
    )
    # inside the band |x| < ζ of eq. (20), |x| is replaced by Δ; on its edge it is not
    inside = sig_derivative_float(1e-12, 2.0, 0.8, 1e-3, 0.01)
    assert inside == pytest.approx(0.8 * 0.01 ** (-0.2) * 2.0, rel=1e-14)
    edge = sig_derivative_float(1e-3, 1.0, 0.8, 1e-3, 0.01)
    assert edge == pytest.approx(0.8 * 1e-3 ** (-0.2), rel=1e-14)


def test_array_forms_are_the_float_kernels_elementwise():
    rng = np.random.default_rng(1)
    x = rng.normal(scale=1e-3, size=(6, 3))
    dx = rng.normal(size=(6, 3))
    np.testing.assert_array_equal(
        sig(x, 0.8), [[sig_float(a, 0.8) for a in row] for row in x.tolist()]
    )
    expected = [
        [sig_derivative_float(a, b, 0.8, 1e-3, 2e-3) for a, b in zip(row, rates)]
        for row, rates in zip(x.tolist(), dx.tolist())
    ]
    np.testing.assert_array_equal(sig_derivative(x, dx, 0.8, 1e-3, 2e-3), expected)


def test_array_forms_keep_shapes_and_broadcast():
    assert sig(2.0, 0.5).shape == () and sig(2.0, 0.5) == math.sqrt(2.0)
    assert sig(np.zeros((0, 2)), 0.8).shape == (0, 2)
    assert sig([1, -4], 0.5).dtype == np.float64  # integers are read as floats
    value = sig_derivative(np.array([[0.5], [-2.0]]), np.array([1.0, 2.0, 3.0]), 0.8, 1e-3, 1e-3)
    assert value.shape == (2, 3) and value.dtype == np.float64
    np.testing.assert_allclose(value[1], 0.8 * 2.0 ** (-0.2) * np.array([1.0, 2.0, 3.0]))
