# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The constant M̄ against M̄(q) = s·M(q) of the URDF model, on the KUKA iiwa in PyBullet.

FT-TDE-OB at 1 kHz, gravity −9.81 ẑ, the URDF's effort limits, q_d = q0 + 0.3 sin(πt + iπ/4)
per joint from q0 at rest; 3 s simulated. Prints, per M̄: the largest |e| after 0.5 s per
joint, the RMS error, the share of samples at a torque limit after 0.5 s, the peak torque and
the mean wall time of one loop step (law and PyBullet).
Run: ``.venv/bin/python benchmarks/compare_inertia_bar.py``.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import numpy as np

from ftde_control.analysis.simulate import simulate
from ftde_control.core import SineReference, make_controller
from ftde_control.models.rigid_body import UrdfModel
from ftde_sim.plants import PybulletArm

DURATION_S = 3.0
SETTLED_FROM_S = 0.5


def iiwa_urdf() -> Path:
    spec = importlib.util.find_spec('pybullet_data')
    assert spec is not None and spec.origin is not None, 'pybullet_data is not installed'
    return Path(spec.origin).parent / 'kuka_iiwa' / 'model.urdf'


def run(model: UrdfModel, q0: np.ndarray, **inertia) -> dict:
    n = model.n_joints
    limits = model.effort_limits
    controller = make_controller('ft_tde_ob', n, effort_limits=limits, **inertia)
    plant = PybulletArm(iiwa_urdf(), joint_names=model.joint_names)
    plant.reset(q0, np.zeros(n))
    reference = SineReference(
        n, amplitude=0.3, frequency_hz=0.5, offset=q0, phase=np.arange(n) * np.pi / 4
    )
    started = time.perf_counter()
    record = simulate(controller, plant, reference, DURATION_S)
    wall = time.perf_counter() - started
    plant.close()
    settled = record.t - record.t[0] >= SETTLED_FROM_S
    error = record.q - record.q_ref
    at_limit = np.any(np.abs(record.torque[settled]) >= 0.999 * limits, axis=1)
    return {
        'max_error': np.abs(error[settled]).max(axis=0),
        'rms': float(np.sqrt(np.mean(error[settled] ** 2))),
        'saturated': float(at_limit.mean()),
        'peak': float(np.abs(record.torque).max()),
        'step_us': 1e6 * wall / record.t.size,
    }


def main() -> None:
    model = UrdfModel.from_urdf(iiwa_urdf())
    lower, upper = model.position_limits
    print(f'iiwa, ft_tde_ob, 1 kHz, {DURATION_S:g} s; after {SETTLED_FROM_S:g} s:')
    print(
        f'{"q0":>9s} {"M-bar":16s} {"max |e| (worst joint)":>22s} {"RMS":>9s} {"at limit":>9s} '
        f'{"peak N m":>9s} {"loop step":>10s}'
    )
    for start in (0.0, 0.3):  # q0 = 0, and 0.3 rad on every joint
        q0 = np.clip(np.full(model.n_joints, start), lower + 0.4, upper - 0.4)
        cases = {
            'constant M(q0)': {'inertia_bar': model.mass_matrix(q0)},
            'M(q), s = 1': {'inertia_model': model},
            'M(q), s = 0.7': {'inertia_model': model, 'inertia_scale': 0.7},
        }
        for name, inertia in cases.items():
            result = run(model, q0, **inertia)
            print(
                f'{start:6.1f} rad {name:16s} {result["max_error"].max():22.2e} '
                f'{result["rms"]:9.2e} {100 * result["saturated"]:8.2f}% {result["peak"]:9.1f} '
                f'{result["step_us"]:7.1f} us'
            )


if __name__ == '__main__':
    main()
