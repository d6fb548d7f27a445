# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Figures in the style of the paper's Figs. 1–8: error and torque per joint, laws overlaid."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Sequence

import matplotlib

matplotlib.use('Agg')  # files only; never needs a display
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

from .metrics import RunRecord  # noqa: E402

LABELS = {'ft_tde': 'FT-TDE', 'ft_tde_ob': 'FT-TDE-OB', 'fidc': 'FIDC', 'tdc': 'TDC'}
STYLES = {
    'ft_tde': dict(color='tab:red'),
    'ft_tde_ob': dict(color='tab:green'),
    'fidc': dict(color='tab:blue', linestyle='--'),
    'tdc': dict(color='tab:purple', linestyle=':'),
}


def _label(law: str) -> str:
    return LABELS.get(law, law)


def error_figure(records: Sequence[RunRecord], joint: int, title: str):
    """Tracking error of one joint: the transient (first second) and |e| on a log scale."""
    figure, (transient, log_axis) = plt.subplots(2, 1, figsize=(7, 6), constrained_layout=True)
    for record in records:
        elapsed = record.t - record.t[0]
        error = record.error[:, joint]
        style = STYLES.get(record.law, {})
        window = elapsed <= 1.0
        transient.plot(elapsed[window], error[window], label=_label(record.law), **style)
        log_axis.semilogy(
            elapsed,
            np.maximum(np.abs(error), 1e-12),
            label=_label(record.law),
            linewidth=0.8,
            **style,
        )
    transient.set(title=title, xlabel='t (s)', ylabel=f'e{joint + 1} (rad)')
    transient.axhline(0.0, color='0.6', linewidth=0.5)
    log_axis.set(title='zoom: |e| on a log scale', xlabel='t (s)', ylabel=f'|e{joint + 1}| (rad)')
    log_axis.axhline(0.01, color='0.5', linewidth=0.6, linestyle=':', label='0.01 rad')
    for axis in (transient, log_axis):
        axis.grid(True, alpha=0.3)
        axis.legend(loc='upper right', fontsize=8)
    return figure


def torque_figure(records: Sequence[RunRecord], joint: int, title: str):
    """Control input of one joint: the whole run and a zoom after the transient."""
    figure, (whole, zoom) = plt.subplots(2, 1, figsize=(7, 6), constrained_layout=True)
    zoom_values: List[np.ndarray] = []
    for record in records:
        elapsed = record.t - record.t[0]
        torque = record.torque[:, joint]
        style = STYLES.get(record.law, {})
        whole.plot(elapsed, torque, label=_label(record.law), linewidth=0.8, **style)
        window = elapsed >= 0.5
        zoom.plot(elapsed[window], torque[window], label=_label(record.law), linewidth=0.8, **style)
        zoom_values.append(torque[window])
    whole.set(title=title, xlabel='t (s)', ylabel=f'τ{joint + 1} (N·m)')
    zoom.set(title='zoom: t ≥ 0.5 s', xlabel='t (s)', ylabel=f'τ{joint + 1} (N·m)')
    if zoom_values and all(v.size for v in zoom_values):
        low = min(v.min() for v in zoom_values)
        high = max(v.max() for v in zoom_values)
        margin = 0.05 * (high - low + 1e-9)
        zoom.set_ylim(low - margin, high + margin)
    for axis in (whole, zoom):
        axis.grid(True, alpha=0.3)
        axis.legend(loc='upper right', fontsize=8)
    return figure


def overview_figure(records: Sequence[RunRecord]):
    """One picture of a comparison: |e| (log) and τ for each joint, every law overlaid."""
    n = records[0].q.shape[1]
    figure, axes = plt.subplots(2, n, figsize=(5 * n, 6), constrained_layout=True, squeeze=False)
    for record in records:
        elapsed = record.t - record.t[0]
        style = STYLES.get(record.law, {})
        for joint in range(n):
            axes[0, joint].semilogy(
                elapsed,
                np.maximum(np.abs(record.error[:, joint]), 1e-12),
                label=_label(record.law),
                linewidth=0.8,
                **style,
            )
            axes[1, joint].plot(
                elapsed, record.torque[:, joint], label=_label(record.law), linewidth=0.8, **style
            )
    for joint in range(n):
        axes[0, joint].set(
            title=f'joint {joint + 1}: tracking error', xlabel='t (s)', ylabel='|e| (rad)'
        )
        axes[1, joint].set(title=f'joint {joint + 1}: torque', xlabel='t (s)', ylabel='τ (N·m)')
        for axis in axes[:, joint]:
            axis.grid(True, alpha=0.3)
            axis.legend(loc='upper right', fontsize=8)
    return figure


def write_paper_figures(records: Dict[str, RunRecord], out_dir: Path) -> List[Path]:
    """Write ``fig1.png`` … ``fig8.png`` (the paper's Figs. 1–8) and ``overview.png``.

    Figs. 1–4 compare FT-TDE with FIDC (state feedback); Figs. 5–8 add FT-TDE-OB.

    Returns:
        The paths written.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    state_feedback = [records[name] for name in ('ft_tde', 'fidc') if name in records]
    output_feedback = [records[name] for name in ('ft_tde_ob', 'ft_tde', 'fidc') if name in records]
    plan = []
    for offset, group, tag in (
        (0, state_feedback, 'FT-TDE vs FIDC'),
        (4, output_feedback, 'FT-TDE-OB vs FIDC'),
    ):
        plan += [
            (
                offset + 1,
                error_figure,
                group,
                0,
                f'Fig. {offset + 1}: tracking error of joint 1 ({tag})',
            ),
            (
                offset + 2,
                error_figure,
                group,
                1,
                f'Fig. {offset + 2}: tracking error of joint 2 ({tag})',
            ),
            (
                offset + 3,
                torque_figure,
                group,
                0,
                f'Fig. {offset + 3}: control input of joint 1 ({tag})',
            ),
            (
                offset + 4,
                torque_figure,
                group,
                1,
                f'Fig. {offset + 4}: control input of joint 2 ({tag})',
            ),
        ]
    written = []
    for number, make, group, joint, title in plan:
        figure = make(group, joint, title)
        path = out_dir / f'fig{number}.png'
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)
    figure = overview_figure(list(records.values()))
    path = out_dir / 'overview.png'
    figure.savefig(path, dpi=110)
    plt.close(figure)
    written.append(path)
    return written
