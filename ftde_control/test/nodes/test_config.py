# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller node's configuration, without ROS: defaults, files in config/, errors."""

from pathlib import Path

import numpy as np
import pytest

from ftde_control.config import DEFAULTS, build_config, controller_parameters
from ftde_control.core import ParameterError

CONFIG = Path(__file__).resolve().parents[3] / 'config'


def _controller_params(name):
    return controller_parameters(CONFIG / name)


def test_defaults_are_the_paper_arm():
    config = build_config({})
    assert (
        config.law == 'ft_tde_ob'
        and config.joints == ('joint1', 'joint2')
        and config.rate_hz == 1000.0
    )
    assert config.make_controller().name == 'ft_tde_ob'


@pytest.mark.parametrize('name', ['controller.yaml', 'controller_pybullet.yaml'])
def test_shipped_files_are_valid_and_complete(name):
    params = _controller_params(name)
    assert set(params) <= set(DEFAULTS)
    config = build_config(params)
    assert config.reference_type == 'sine'


def test_paper_file_states_the_defaults():
    from_file = build_config(_controller_params('controller.yaml'))
    defaults = build_config({})
    for key in ('xi', 'gamma', 'h1', 'h2', 'epsilon'):
        assert from_file.law_kwargs[key] == defaults.law_kwargs[key]
    np.testing.assert_array_equal(from_file.law_kwargs['inertia_bar'], np.diag([7.5, 6.5]))


@pytest.mark.parametrize(
    'values, words',
    [
        ({'law': 'pid'}, 'law'),
        ({'ft.xi': 1.2}, 'xi'),
        ({'joints': ['a', 'a']}, 'joints'),
        ({'rate_hz': 0.0}, 'rate_hz'),
        ({'feedback_timeout': 0.0}, 'feedback_timeout'),
        ({'inertia_bar': [1.0, 2.0, 3.0]}, 'inertia_bar'),
        ({'effort_limits': [1.0, 0.0]}, 'effort_limits'),
        ({'ft.l1': [1.0, 2.0, 3.0]}, 'ft.l1'),
        ({'reference.type': 'spiral'}, 'reference.type'),
        ({'tde.filter_time_constant': 0.0}, 'unstable'),
        ({'no_such': 1}, 'unknown parameter'),
        ({'law': 'fidc', 'joints': ['a', 'b', 'c']}, 'two-link'),
    ],
)
def test_invalid_values_are_named(values, words):
    with pytest.raises(ParameterError, match=words):
        build_config(values)


def test_integer_values_are_accepted_like_floats():
    config = build_config({'rate_hz': 500, 'ft.l1': [20, 20], 'effort_limits': [100, 100]})
    assert config.rate_hz == 500.0
    np.testing.assert_array_equal(config.law_kwargs['effort_limits'], [100.0, 100.0])


def test_reference_generators():
    hold = build_config({'reference.type': 'hold', 'reference.offset': [0.5, -0.5]}).reference
    np.testing.assert_array_equal(hold.sample(3.0)[0], [0.5, -0.5])
    multi = build_config(
        {
            'reference.type': 'multisine',
            'reference.components_amplitude': [0.1, 0.2],
            'reference.components_frequency_hz': [1.0, 2.0],
        }
    ).reference
    q, dq, _ = multi.sample(0.125)
    np.testing.assert_allclose(q, 0.1 * np.sin(2 * np.pi * 0.125) + 0.2 * np.sin(4 * np.pi * 0.125))
    assert dq[0] == pytest.approx(
        0.1 * 2 * np.pi * np.cos(np.pi / 4) + 0.2 * 4 * np.pi * np.cos(np.pi / 2)
    )
    assert build_config({'reference.type': 'topic'}).reference is None
