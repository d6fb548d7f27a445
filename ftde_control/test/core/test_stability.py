# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Condition (A5) for the default M̄ and the grid helper."""

import numpy as np
import pytest

from ftde_control.core import (
    PAPER_TWO_LINK_INERTIA_BAR,
    ParameterError,
    configuration_grid,
    tde_contraction,
)
from ftde_control.models import TABLE1_ACTUAL, TwoLinkModel


def test_default_inertia_bar_satisfies_a5_over_the_whole_circle():
    model = TwoLinkModel(TABLE1_ACTUAL)
    grid = configuration_grid([-np.pi, -np.pi], [np.pi, np.pi], 73)
    value = tde_contraction(model.mass_matrix, PAPER_TWO_LINK_INERTIA_BAR, grid)
    assert value < 1.0
    assert value == pytest.approx(0.361, abs=2e-3)  # the figure documented in params.py


def test_contraction_flags_a_bad_inertia_bar():
    model = TwoLinkModel(TABLE1_ACTUAL)
    grid = configuration_grid([0.0, -np.pi], [0.0, np.pi], 73)
    assert tde_contraction(model.mass_matrix, 25.0 * np.eye(2), grid) > 1.0  # far too large M̄


def test_contraction_hand_value_for_constant_mass():
    assert tde_contraction(
        lambda q: np.diag([2.0, 4.0]), np.diag([1.0, 1.0]), [np.zeros(2)]
    ) == pytest.approx(0.75)  # I − diag(1/2, 1/4) has norm 3/4


def test_grid_shape_and_corners():
    grid = configuration_grid([0.0, -1.0, 2.0], [1.0, 1.0, 2.0], 3)
    assert grid.shape == (27, 3)
    np.testing.assert_array_equal(grid[0], [0.0, -1.0, 2.0])
    np.testing.assert_array_equal(grid[-1], [1.0, 1.0, 2.0])


@pytest.mark.parametrize(
    'inertia_bar', [[2.0, 0.8], (2.0, 0.8), np.array([2.0, 0.8])], ids=['list', 'tuple', 'array']
)
def test_a_one_dimensional_inertia_bar_is_its_diagonal(inertia_bar):
    """As everywhere in the library (``params.inertia_matrix``): n values are diag(M̄)."""
    model = TwoLinkModel(TABLE1_ACTUAL)
    grid = configuration_grid([-np.pi, -np.pi], [np.pi, np.pi], 19)
    assert tde_contraction(model.mass_matrix, inertia_bar, grid) == tde_contraction(
        model.mass_matrix, np.diag([2.0, 0.8]), grid
    )


def test_a_scalar_inertia_bar_is_that_multiple_of_the_identity():
    grid = configuration_grid([0.0, -1.0], [0.0, 1.0], 5)
    model = TwoLinkModel(TABLE1_ACTUAL)
    assert tde_contraction(model.mass_matrix, 6.0, grid) == tde_contraction(
        model.mass_matrix, 6.0 * np.eye(2), grid
    )


@pytest.mark.parametrize(
    'inertia_bar, words',
    [
        ([2.0, 0.8, 1.0], 'diagonal must have 2 entries'),
        ([[1.0, 0.5], [0.0, 1.0]], 'symmetric'),
        ([[1.0, 2.0], [2.0, 1.0]], 'positive definite'),
        ([1.0, np.nan], 'finite'),
    ],
)
def test_an_invalid_inertia_bar_is_refused_by_name(inertia_bar, words):
    with pytest.raises(ParameterError, match=f'inertia_bar.*{words}'):
        tde_contraction(lambda q: np.eye(2), inertia_bar, [np.zeros(2)])
