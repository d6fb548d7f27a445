# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ConstantMatrix: every storage path (diagonal, small dense, numpy dense) is the matrix product."""

import numpy as np
import pytest

from ftde_control.core import ParameterError
from ftde_control.core.linalg import ConstantMatrix


@pytest.mark.parametrize('n', [1, 2, 3, 7])
@pytest.mark.parametrize('dense', [False, True])
def test_apply_is_the_matrix_product(n, dense):
    rng = np.random.default_rng(n)
    matrix = np.diag(rng.uniform(1.0, 5.0, n))
    if dense:
        matrix += rng.uniform(-0.3, 0.3, (n, n))
    vector = rng.uniform(-2.0, 2.0, n).tolist()
    result = ConstantMatrix(matrix).apply(vector)
    assert type(result) is list and all(type(x) is float for x in result)
    np.testing.assert_allclose(result, matrix @ np.array(vector), rtol=1e-14, atol=1e-15)


def test_the_matrix_cannot_be_changed_through_its_array():
    constant = ConstantMatrix(np.eye(3))
    with pytest.raises(ValueError):
        constant.array[0, 1] = 1.0


@pytest.mark.parametrize('shape', [(2,), (2, 3), ()])
def test_only_a_square_matrix_is_accepted(shape):
    with pytest.raises(ParameterError, match='square'):
        ConstantMatrix(np.ones(shape))
