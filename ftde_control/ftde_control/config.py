# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller node's parameters as plain data: defaults, validation, and the law they build.

Pure Python (no rclpy), so the mapping from ROS parameters to the library is tested
without ROS. Parameter names are flat with dotted groups, as ROS 2 YAML nests them::

    controller:
      ros__parameters:
        law: ft_tde_ob
        joints: [joint1, joint2]
        ft: {l1: [20.0, 20.0]}
        reference: {type: sine, amplitude: [1.0, 1.0]}

Per-joint values are arrays of length n (a single value is broadcast). Unset optional
numbers use a sentinel (``-1.0`` or ``[]``) that means "the library default".
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
import yaml

from .core.errors import ParameterError
from .core.laws import LAW_PARAMETERS, Controller, make_controller
from .core.references import HoldReference, MultiSineReference, SineReference

#: every parameter the controller node declares, with its default and description
DEFAULTS: Dict[str, Tuple[Any, str]] = {
    'law': ('ft_tde_ob', 'ft_tde | ft_tde_ob | fidc | tdc'),
    'joints': (['joint1', 'joint2'], 'joint names, in command order'),
    'rate_hz': (1000.0, 'control rate, Hz'),
    'effort_limits': ([0.0], 'N m per joint (one value: all joints); 0: unlimited'),
    'feedback_timeout': (0.1, 's without new joint states before the controller stops commanding'),
    'use_measured_effort': (
        False,
        'TDE uses JointState.effort as the torque that acted (if the driver reports '
        'the applied effort in N m), instead of the last command',
    ),
    'inertia_bar': (
        [0.0],
        'M-bar: n values (diagonal) or n*n (row-major); [0.0]: the two-link default',
    ),
    'ft.xi': (0.8, 'exponent xi of Sig, 0 < xi < 1'),
    'ft.l0': ([1.0], 'L0 diagonal'),
    'ft.l1': ([20.0], 'L1 diagonal'),
    'ft.l2': ([50.0], 'L2 diagonal'),
    'ft.gamma': (1.0, 'L2-gain bound gamma'),
    'ft.lambda1': (1.0, 'weight lambda1 of z'),
    'ft.lambda2': (1.0, 'weight lambda2 of z'),
    'ft.zeta': (1e-3, 'band zeta of eq. (20), rad'),
    'ft.delta': (1e-3, 'Delta of eq. (20), rad'),
    'observer.h1': (1.0, 'high-gain observer h1'),
    'observer.h2': (1.0, 'high-gain observer h2'),
    'observer.epsilon': (1e-3, 'high-gain observer epsilon, s'),
    'tde.filter_time_constant': (
        -1.0,
        'TDE low-pass T_w, s; -1: the law default (4 ms for ft_tde_ob, else 0)',
    ),
    'fidc.kp': ([100.0], 'FIDC k_p'),
    'fidc.kd': ([50.0], 'FIDC k_d'),
    'fidc.beta1': (0.7, 'FIDC beta1'),
    'fidc.beta2': (-1.0, 'FIDC beta2; -1: 2 beta1/(beta1+1)'),
    'tdc.kp': ([100.0], 'TDC k_p'),
    'tdc.kd': ([20.0], 'TDC k_d'),
    'reference.type': (
        'sine',
        'sine | hold | multisine | topic (trajectory_msgs/JointTrajectory on ~/reference)',
    ),
    'reference.amplitude': ([1.0], 'sine amplitude, rad'),
    'reference.frequency_hz': ([1.0], 'sine frequency, Hz'),
    'reference.offset': ([0.0], 'sine/multisine offset or hold position, rad'),
    'reference.phase': ([0.0], 'sine phase, rad'),
    'reference.components_amplitude': ([0.5, 0.3, 0.2], 'multisine amplitudes, rad'),
    'reference.components_frequency_hz': ([0.2, 0.5, 1.1], 'multisine frequencies, Hz'),
}
REFERENCE_TYPES = ('sine', 'hold', 'multisine', 'topic')


@dataclass(frozen=True)
class ControllerConfig:
    """The validated node configuration."""

    law: str
    joints: Tuple[str, ...]
    rate_hz: float
    feedback_timeout: float
    law_kwargs: Dict[str, Any]
    use_measured_effort: bool
    reference_type: str
    reference: Any  # a reference object, or None for 'topic'

    def make_controller(self) -> Controller:
        """A fresh law with these parameters."""
        return make_controller(self.law, len(self.joints), **self.law_kwargs)


def _per_joint(name: str, values, n: int) -> np.ndarray:
    array = np.asarray(values, dtype=float).ravel()
    if array.size == 1:
        return np.full(n, array[0])
    if array.size != n:
        raise ParameterError(f'{name} must have 1 or {n} values (one per joint), got {array.size}')
    return array


def inertia_bar_parameter(values, n: int) -> Optional[np.ndarray]:
    """M̄ from the ``inertia_bar`` parameter: n values (diagonal) or n·n (row-major); ``[0.0]``: ``None``."""
    m_bar = np.asarray(values, dtype=float).ravel()
    if m_bar.size == 1 and m_bar[0] == 0.0:
        return None
    if m_bar.size == n:
        return np.diag(m_bar)
    if m_bar.size == n * n:
        return m_bar.reshape(n, n)
    raise ParameterError(
        f'inertia_bar must have {n} (diagonal) or {n * n} values, got {m_bar.size}'
    )


def build_config(values: Mapping[str, Any]) -> ControllerConfig:
    """Validate parameter values (defaults filled in) and build the configuration.

    Raises:
        ParameterError: any invalid value, with the parameter named. The law itself is built
            once here, so every error of the library's validation surfaces at configuration time.
    """
    unknown = sorted(set(values) - set(DEFAULTS))
    if unknown:
        raise ParameterError(f'unknown parameter(s) {unknown}')
    v = {name: values.get(name, default) for name, (default, _) in DEFAULTS.items()}
    law = v['law']
    if law not in LAW_PARAMETERS:
        raise ParameterError(f'law must be one of {sorted(LAW_PARAMETERS)}, got {law!r}')
    joints = tuple(v['joints'])
    if (
        not joints
        or len(set(joints)) != len(joints)
        or not all(isinstance(j, str) and j for j in joints)
    ):
        raise ParameterError(f'joints must be unique non-empty names, got {list(joints)}')
    n = len(joints)
    rate_hz, timeout = float(v['rate_hz']), float(v['feedback_timeout'])
    if not 0.0 < rate_hz <= 20000.0:
        raise ParameterError(f'rate_hz must be in (0, 20000], got {rate_hz}')
    if not timeout > 0.0:
        raise ParameterError(f'feedback_timeout must be > 0, got {timeout}')
    kwargs: Dict[str, Any] = {}
    limits = _per_joint('effort_limits', v['effort_limits'], n)
    if np.any(limits < 0.0):
        raise ParameterError(f'effort_limits must be >= 0 (0: unlimited), got {limits.tolist()}')
    if np.any(limits > 0.0):
        if not np.all(limits > 0.0):
            raise ParameterError('effort_limits: give a limit for every joint, or 0 for none')
        kwargs['effort_limits'] = limits
    if law != 'fidc':
        m_bar = inertia_bar_parameter(v['inertia_bar'], n)
        if m_bar is not None:
            kwargs['inertia_bar'] = m_bar
        if float(v['tde.filter_time_constant']) >= 0.0:
            kwargs['tde_filter_time_constant'] = float(v['tde.filter_time_constant'])
    if law in ('ft_tde', 'ft_tde_ob'):
        for key in ('xi', 'gamma', 'lambda1', 'lambda2', 'zeta', 'delta'):
            kwargs[key] = float(v[f'ft.{key}'])
        for key in ('l0', 'l1', 'l2'):
            kwargs[key] = _per_joint(f'ft.{key}', v[f'ft.{key}'], n)
    if law == 'ft_tde_ob':
        for key in ('h1', 'h2', 'epsilon'):
            kwargs[key] = float(v[f'observer.{key}'])
        kwargs['design_period'] = (
            1.0 / rate_hz
        )  # the observer/TDE loop is checked at the rate it runs
    if law == 'fidc':
        if n != 2:
            raise ParameterError(
                'the fidc node law has a nominal model only for the two-link arm (2 joints)'
            )
        from .models.two_link import TABLE1_NOMINAL, TwoLinkModel

        kwargs['model'] = TwoLinkModel(TABLE1_NOMINAL)
        kwargs['kp'], kwargs['kd'] = (
            _per_joint('fidc.kp', v['fidc.kp'], n),
            _per_joint('fidc.kd', v['fidc.kd'], n),
        )
        kwargs['beta1'] = float(v['fidc.beta1'])
        if float(v['fidc.beta2']) >= 0.0:
            kwargs['beta2'] = float(v['fidc.beta2'])
    if law == 'tdc':
        kwargs['kp'], kwargs['kd'] = (
            _per_joint('tdc.kp', v['tdc.kp'], n),
            _per_joint('tdc.kd', v['tdc.kd'], n),
        )
    reference_type = v['reference.type']
    if reference_type not in REFERENCE_TYPES:
        raise ParameterError(
            f'reference.type must be one of {REFERENCE_TYPES}, got {reference_type!r}'
        )
    offset = _per_joint('reference.offset', v['reference.offset'], n)
    if reference_type == 'sine':
        reference = SineReference(
            n,
            _per_joint('reference.amplitude', v['reference.amplitude'], n),
            _per_joint('reference.frequency_hz', v['reference.frequency_hz'], n),
            offset,
            _per_joint('reference.phase', v['reference.phase'], n),
        )
    elif reference_type == 'hold':
        reference = HoldReference(n, offset)
    elif reference_type == 'multisine':
        reference = MultiSineReference(
            n,
            tuple(v['reference.components_amplitude']),
            tuple(v['reference.components_frequency_hz']),
            offset=offset,
        )
    else:
        reference = None
    if not isinstance(v['use_measured_effort'], bool):
        raise ParameterError(
            f'use_measured_effort must be true or false, got {v["use_measured_effort"]!r}'
        )
    config = ControllerConfig(
        law, joints, rate_hz, timeout, kwargs, v['use_measured_effort'], reference_type, reference
    )
    config.make_controller()  # surfaces every validation error of the library now
    return config


def controller_parameters(path: Path) -> Dict[str, object]:
    """The flat controller parameters of a ROS parameter file (``controller: ros__parameters:``)."""
    try:
        content = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as error:
        raise ParameterError(f'{path}: not valid YAML: {error}') from error
    try:
        tree = content['controller']['ros__parameters']
    except (TypeError, KeyError) as error:
        raise ParameterError(f'{path}: expected controller: ros__parameters: ...') from error

    def flatten(node, prefix=''):
        flat = {}
        for key, value in node.items():
            if isinstance(value, dict):
                flat.update(flatten(value, f'{prefix}{key}.'))
            else:
                flat[f'{prefix}{key}'] = value
        return flat

    return {k: v for k, v in flatten(tree).items() if k != 'use_sim_time'}
