# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Tuning figures: FT-TDE-OB on the paper's two-link arm, one parameter varied at a time.

The scenario of ``ftde reproduce`` (``ftde_sim/ftde_sim/reproduce.py``): the Table 1 arm as the
analytic eq. (23) plant with the paper's disturbance, q_d = sin 2πt on both joints from
q(0) = 0.2 rad at rest, FT-TDE-OB (positions only) at 1 kHz for 5 s, no effort limits. Around
the paper's values (ξ = 0.8, L0 = 1, L1 = 20, L2 = 50, γ = 1, λ1 = λ2 = 1, h1 = h2 = 1,
ε = 1 ms) and the project's T_w = 4 ms and M̄ = diag(7.5, 6.5) kg·m², each parameter in turn
takes the values below, the others staying at theirs. Per run, the worst joint's:

* steady RMS error: RMS of e for t ≥ 1 s, rad;
* peak torque: max |τ| over the whole run (the first samples' ≈ 2 kN·m come from the
  scenario's start) and over t ≥ 1 s, N·m;
* torque chatter: RMS of the sample-to-sample change Δτ_k = τ_k − τ_{k−1} for t ≥ 1 s, N·m.
  The tracked sine's own torque changes too: about 2.2 N·m per sample here, the floor of
  Δτ. So the second difference Δ²τ_k = τ_k − 2τ_{k−1} + τ_{k−2}, which a smooth torque keeps
  near zero, is printed and plotted beside it.

A value the law refuses at construction (e.g. an observer–TDE loop unstable at 1 kHz) or a
run that diverges is printed as such and left out of the plot. Prints a table and writes
``docs/tuning_<group>.png``. Run with ``.venv/bin/python benchmarks/tuning_figures.py [OUT_DIR]``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ftde_control.analysis.simulate import simulate
from ftde_control.core import make_controller
from ftde_control.core.errors import FtdeError
from ftde_control.core.references import paper_reference
from ftde_control.core.stability import configuration_grid, tde_contraction
from ftde_control.models import TABLE1_ACTUAL, TwoLinkModel
from ftde_sim.plants import paper_two_link_plant

RATE_HZ = 1000.0
DURATION_S = 5.0
STEADY_FROM_S = 1.0
#: the project's default M̄ for the Table 1 arm (docs/design.md)
MBAR = np.diag([7.5, 6.5])
#: a run whose error exceeds this (rad) at any time after the start is counted as diverged
DIVERGED_RAD = 1.0

#: parameter -> (label, values, how a value becomes make_controller keywords)
SWEEPS: Dict[str, Tuple[str, Sequence[float]]] = {
    'xi': ('ξ', [0.5, 0.6, 0.7, 0.8, 0.9, 0.95]),
    'l0': ('L0', [0.5, 1.0, 2.0, 5.0, 10.0, 20.0]),
    'l1': ('L1', [2.0, 5.0, 10.0, 20.0, 40.0, 80.0]),
    'l2': ('L2', [10.0, 25.0, 50.0, 100.0, 200.0, 400.0]),
    'gamma': ('γ', [0.2, 0.5, 1.0, 2.0, 5.0, 10.0]),
    'lambda2': ('λ2', [0.25, 0.5, 1.0, 2.0, 4.0, 8.0]),
    'epsilon': ('ε (s)', [0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3]),
    'tde_filter_time_constant': ('T_w (s)', [0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3, 16e-3, 32e-3]),
    'mbar_scale': ('M̄ / diag(7.5, 6.5)', [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0]),
}
PAPER_VALUES = {
    'xi': 0.8,
    'l0': 1.0,
    'l1': 20.0,
    'l2': 50.0,
    'gamma': 1.0,
    'lambda2': 1.0,
    'epsilon': 1e-3,
    'tde_filter_time_constant': 4e-3,
    'mbar_scale': 1.0,
}
#: one figure per group
GROUPS = {
    'xi': ['xi'],
    'gains': ['l0', 'l1', 'l2'],
    'hinf': ['gamma', 'lambda2'],
    'observer': ['epsilon', 'tde_filter_time_constant'],
    'mbar': ['mbar_scale'],
}


#: a row's second line: (metric, legend)
SECOND_LINES = {'peak_torque': ('peak_torque_steady', 't ≥ 1 s'), 'chatter': ('chatter2', 'Δ²τ')}


def _keywords(name: str, value: float) -> dict:
    if name == 'mbar_scale':
        return {'inertia_bar': MBAR * value}
    return {name: value}


def run_one(name: str, value: float) -> Tuple[str, Optional[Dict[str, float]]]:
    """Simulate one value; returns (status, metrics or None)."""
    params = {'design_period': 1.0 / RATE_HZ, 'inertia_bar': MBAR, **_keywords(name, value)}
    try:
        controller = make_controller('ft_tde_ob', 2, **params)
    except FtdeError as error:
        return f'refused: {str(error).splitlines()[0][:60]}', None
    plant = paper_two_link_plant(gravity=0.0)
    try:
        record = simulate(controller, plant, paper_reference(2), DURATION_S, RATE_HZ)
    except (FtdeError, ValueError, FloatingPointError) as error:
        return f'diverged: {str(error).splitlines()[0][:60]}', None
    error = record.q - record.q_ref
    steady = record.t >= STEADY_FROM_S
    if not np.all(np.isfinite(error)) or np.max(np.abs(error[steady])) > DIVERGED_RAD:
        return 'diverged', None
    torque = record.torque
    chatter = np.diff(torque[steady], axis=0)
    second = np.diff(torque[steady], n=2, axis=0)
    return 'ok', {
        'rms_error': float(np.max(np.sqrt(np.mean(error[steady] ** 2, axis=0)))),
        'peak_torque': float(np.max(np.abs(torque))),
        'peak_torque_steady': float(np.max(np.abs(torque[steady]))),
        'chatter': float(np.max(np.sqrt(np.mean(chatter**2, axis=0)))),
        'chatter2': float(np.max(np.sqrt(np.mean(second**2, axis=0)))),
    }


def _plot(group: str, names: List[str], results: dict, out_dir: Path) -> Path:
    import matplotlib
    import matplotlib.ticker

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    rows = [
        ('rms_error', 'steady RMS error (rad)'),
        ('peak_torque', 'peak |τ| (N·m)'),
        ('chatter', 'torque chatter, RMS (N·m)'),
    ]
    fig, axes = plt.subplots(
        len(rows), len(names), figsize=(4.2 * len(names), 7.5), squeeze=False, sharex='col'
    )
    for column, name in enumerate(names):
        label, _ = SWEEPS[name]
        points = [(v, m) for v, (status, m) in results[name] if m is not None]
        failed = [v for v, (status, m) in results[name] if m is None]
        xs = [v for v, _ in points]
        for row, (key, ylabel) in enumerate(rows):
            ax = axes[row][column]
            ax.plot(xs, [m[key] for _, m in points], 'o-', color='C0', label='whole run')
            if key in SECOND_LINES:
                other, text = SECOND_LINES[key]
                ax.lines[-1].set_label('whole run' if key == 'peak_torque' else 'Δτ')
                ax.plot(xs, [m[other] for _, m in points], 's--', color='C1', label=text)
                ax.legend(fontsize=8)
            ax.axvline(PAPER_VALUES[name], color='0.6', linestyle=':', linewidth=1)
            for v in failed:
                ax.axvline(v, color='C3', alpha=0.3, linewidth=6)
            ax.set_xscale('log')
            ax.set_xticks(values := SWEEPS[name][1])
            ax.set_xticklabels([f'{v:g}' for v in values], fontsize=8)
            ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
            shown = [m[k] for _, m in points for k in (key, *SECOND_LINES.get(key, ())[:1])]
            if shown and max(shown) > 10.0 * min(shown) > 0.0:
                ax.set_yscale('log')
            ax.grid(True, which='both', alpha=0.3)
            if column == 0:
                ax.set_ylabel(ylabel)
            if row == len(rows) - 1:
                ax.set_xlabel(label)
        axes[0][column].set_title(
            f'{label}' + (' (red: refused or diverged)' if failed else ''), fontsize=10
        )
    fig.suptitle(
        'FT-TDE-OB, paper two-link arm, 1 kHz, 5 s; one parameter varied (dotted: the default)',
        fontsize=11,
    )
    fig.tight_layout()
    path = out_dir / f'tuning_{group}.png'
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _format(value: float) -> str:
    return f'{value:.3g}' if math.isfinite(value) else str(value)


def main(argv: Sequence[str] = ()) -> int:
    out_dir = Path(argv[0]) if argv else Path(__file__).resolve().parents[1] / 'docs'
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    print(
        'FT-TDE-OB on the paper two-link arm (analytic plant), 1 kHz, 5 s; '
        'worst joint; RMS e and chatter for t >= 1 s'
    )
    print(
        f'{"parameter":<26} {"value":>8} {"RMS e (rad)":>12} {"peak|tau|":>10} '
        f'{"peak t>=1s":>11} {"chatter":>9} {"d2 tau":>8}  status'
    )
    results: Dict[str, list] = {}
    for name, (label, values) in SWEEPS.items():
        results[name] = []
        for value in values:
            status, metrics = run_one(name, value)
            results[name].append((value, (status, metrics)))
            mark = ' *' if value == PAPER_VALUES[name] else ''
            if metrics is None:
                print(
                    f'{label:<26} {_format(value):>8} {"":>12} {"":>10} {"":>11} {"":>9}  {status}'
                )
            else:
                print(
                    f'{label:<26} {_format(value):>8} {metrics["rms_error"]:>12.3g} '
                    f'{metrics["peak_torque"]:>10.0f} {metrics["peak_torque_steady"]:>11.0f} '
                    f'{metrics["chatter"]:>9.3g} {metrics["chatter2"]:>8.3g}  {status}{mark}'
                )
    # (A5) of the paper's Appendix A, max over the workspace of ||I - M(q)^-1 M-bar||_2, for
    # the M-bar sweep: the arm's true mass matrix on a 37 x 37 grid of q in [-pi, pi]^2
    grid = configuration_grid([-math.pi] * 2, [math.pi] * 2, 37)
    mass_matrix = TwoLinkModel(TABLE1_ACTUAL).mass_matrix
    print('(A5) max ||I - M(q)^-1 M-bar||_2 (< 1 required) over q in [-pi, pi]^2:')
    for scale in SWEEPS['mbar_scale'][1]:
        value = tde_contraction(mass_matrix, MBAR * scale, grid)
        print(f'  M-bar = {scale:g} x diag(7.5, 6.5): {value:.3f}')
    for group, names in GROUPS.items():
        print(f'wrote {_plot(group, names, results, out_dir)}')
    print(f'(* the default) {time.perf_counter() - start:.0f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
