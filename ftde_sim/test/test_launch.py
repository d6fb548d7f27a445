# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""launch/demo.launch.py: the controller's M̄ follows the backend and satisfies (A5) on it.

`launch` is not installed here, so the file runs against small stand-ins for the launch API
that evaluate its substitutions the way `launch` does (PythonExpression: eval of the
concatenated parts; PathJoinSubstitution: os.path.join). With a real `launch`, the last test
also builds the description with it.
"""

import importlib.util
import math
import os
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import yaml

from ftde_control.config import build_config, controller_parameters
from ftde_control.core import LAWS, configuration_grid, tde_contraction
from ftde_control.models import TABLE1_ACTUAL, TwoLinkModel
from ftde_sim.demo import INERTIA_BAR

REPO = Path(__file__).resolve().parents[2]
LAUNCH_FILE = REPO / 'ftde_sim' / 'launch' / 'demo.launch.py'
SHARE = '<share>'


def _perform(value, context):
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return ''.join(_perform(part, context) for part in value)
    return value.perform(context)


class _Substitution:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class LaunchConfiguration(_Substitution):
    def perform(self, context):
        return context[self.args[0]]


class PythonExpression(_Substitution):
    def perform(self, context):
        return str(eval(_perform(self.args[0], context), {}, dict(vars(math))))


class PathJoinSubstitution(_Substitution):
    def perform(self, context):
        return os.path.join(*[_perform(part, context) for part in self.args[0]])


class FindPackageShare(_Substitution):
    def perform(self, context):
        return f'{SHARE}/{self.args[0]}'


class _Action(_Substitution):
    pass


def _stand_in_modules():
    modules = {
        'launch': dict(LaunchDescription=_Action),
        'launch.actions': dict(DeclareLaunchArgument=_Action),
        'launch.substitutions': dict(
            LaunchConfiguration=LaunchConfiguration,
            PathJoinSubstitution=PathJoinSubstitution,
            PythonExpression=PythonExpression,
        ),
        'launch_ros': {},
        'launch_ros.actions': dict(Node=_Action),
        'launch_ros.substitutions': dict(FindPackageShare=FindPackageShare),
    }
    built = {}
    for name, attributes in modules.items():
        module = types.ModuleType(name)
        module.__dict__.update(attributes)
        built[name] = module
    return built


def _load_launch_file():
    spec = importlib.util.spec_from_file_location('demo_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def description(monkeypatch):
    for name, module in _stand_in_modules().items():
        monkeypatch.setitem(sys.modules, name, module)
    return _load_launch_file().generate_launch_description()


def _controller_parameter_file(description, backend):
    """Resolve the controller's first parameter entry, and map it to the repo's config/."""
    nodes = [a for a in description.args[0] if a.kwargs.get('executable') == 'controller']
    assert len(nodes) == 1
    path = _perform(nodes[0].kwargs['parameters'][0], {'backend': backend, 'law': 'ft_tde_ob'})
    prefix = f'{SHARE}/ftde_control/config/'
    assert path.startswith(prefix), path  # installed by ftde_control/setup.py from config/
    return REPO / 'config' / path[len(prefix) :]


def _mass_matrix(backend):
    if backend == 'analytic':
        return TwoLinkModel(TABLE1_ACTUAL).mass_matrix, None  # the eq. (23) plant arm_sim runs
    from ftde_sim.plants import PybulletArm

    arm = PybulletArm()
    return arm.mass_matrix, arm


def test_every_backend_of_the_launch_argument_has_a_parameter_file(description):
    from ftde_sim.arm_sim_node import BACKENDS

    arguments = {a.args[0]: a.kwargs for a in description.args[0] if 'executable' not in a.kwargs}
    assert sorted(arguments['backend']['choices']) == sorted(BACKENDS)
    assert arguments['backend']['default_value'] in BACKENDS


@pytest.mark.parametrize('backend', ['analytic', 'pybullet'])
def test_controller_m_bar_follows_the_backend_and_satisfies_a5(description, backend):
    path = _controller_parameter_file(description, backend)
    config = build_config(controller_parameters(path))
    inertia_bar = config.tde.inertia_bar
    # the M̄ that `ftde demo` gives the same backend
    np.testing.assert_array_equal(inertia_bar, np.reshape(INERTIA_BAR[backend], (2, 2)))
    mass_matrix, arm = _mass_matrix(backend)
    try:
        grid = configuration_grid([0.0, -np.pi], [0.0, np.pi], 73)  # M(q) depends on q2 only
        assert tde_contraction(mass_matrix, inertia_bar, grid) < 0.4  # (A5): < 1, with margin
    finally:
        if arm is not None:
            arm.close()


def test_builds_with_the_real_launch_api():
    # (`import launch` alone can succeed without it: ftde_sim/launch/ is a namespace package)
    pytest.importorskip('launch.actions')
    pytest.importorskip('launch_ros.actions')
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument
    from launch_ros.actions import Node

    description = _load_launch_file().generate_launch_description()
    assert isinstance(description, LaunchDescription)
    entities = description.entities
    assert sum(isinstance(e, DeclareLaunchArgument) for e in entities) == 2
    assert sum(isinstance(e, Node) for e in entities) == 3


def test_laws_and_the_measured_effort_are_the_demos(description, tmp_path):
    from ftde_sim.demo import write_params

    arguments = {a.args[0]: a.kwargs for a in description.args[0] if 'executable' not in a.kwargs}
    assert sorted(arguments['law']['choices']) == sorted(LAWS)
    node = next(a for a in description.args[0] if a.kwargs.get('executable') == 'controller')
    overrides = node.kwargs['parameters'][1]
    demo = yaml.safe_load(
        write_params(
            tmp_path, 'pybullet', 'ft_tde_ob', 1.0, 'lockstep', tmp_path / 'bag'
        ).read_text()
    )
    assert (
        overrides['use_measured_effort']
        is demo['controller']['ros__parameters']['use_measured_effort']
    )
