# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Figures in the style of the paper's Figs. 1–8: error and torque per joint, laws overlaid.

Every figure has a title naming its run (law, bag or scenario), axes name the joints by their
names (:attr:`RunRecord.joint_names`), and files are named after the joints too
(:func:`joint_file_stems`). Laws differ in colour *and* line style (:data:`STYLES`), wide
solid lines drawn under thin broken ones, so that curves that coincide stay visible; where
the laws' torques coincide to the eye (all track the same reference), the figures add what
tells them apart: a zoom on the transient and the difference from the first law.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import matplotlib

matplotlib.use('Agg')  # files only; never needs a display
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

from .metrics import RunRecord  # noqa: E402

LABELS = {'ft_tde': 'FT-TDE', 'ft_tde_ob': 'FT-TDE-OB', 'fidc': 'FIDC', 'tdc': 'TDC'}
#: per law: colour, line style, width and drawing order (higher on top)
STYLES = {
    'ft_tde': dict(color='tab:red', linestyle='-', linewidth=1.6, zorder=2),
    'ft_tde_ob': dict(color='tab:green', linestyle=(0, (6, 2)), linewidth=1.2, zorder=3),
    'fidc': dict(color='tab:blue', linestyle=(0, (1.2, 1.2)), linewidth=1.5, zorder=4),
    'tdc': dict(color='tab:purple', linestyle='-.', linewidth=1.2, zorder=3),
}
#: styles of other names (a recorded run, a re-computation), in order of appearance
OTHER_STYLES = (
    dict(color='0.2', linestyle='-', linewidth=1.2, zorder=2),
    dict(color='tab:orange', linestyle=(0, (6, 2)), linewidth=1.2, zorder=3),
    dict(color='tab:brown', linestyle=(0, (1.2, 1.2)), linewidth=1.5, zorder=4),
)
#: the transient shown in the torque zooms, s
TRANSIENT_S = 0.25
#: the shortest run whose torque panels get an inset on the transient, s
INSET_MIN_RUN_S = 2.0
#: the difference panels start here, s: after the transient, where the laws' torques coincide
DIFFERENCE_FROM_S = 0.3


def label(law: str) -> str:
    """Return the display name of a law (``ft_tde`` → ``FT-TDE``); other names unchanged."""
    return LABELS.get(law, law)


def style(law: str, index: int = 0) -> dict:
    """Return the line style of a law; ``index`` picks one for a name not in :data:`STYLES`."""
    return dict(STYLES.get(law, OTHER_STYLES[index % len(OTHER_STYLES)]))


def _styles(records: Sequence[RunRecord]) -> List[dict]:
    styles, others = [], 0
    for record in records:
        styles.append(style(record.law, others))
        others += record.law not in STYLES
    return styles


def joint_file_stems(names: Sequence[str]) -> List[str]:
    """Turn joint names into distinct file-name parts (``arm/elbow`` → ``arm_elbow``)."""
    stems: List[str] = []
    for index, name in enumerate(names):
        stem = re.sub(r'[^A-Za-z0-9_.-]+', '_', name).strip('._') or f'joint{index + 1}'
        while stem in stems:
            stem = f'{stem}_{index + 1}'
        stems.append(stem)
    return stems


def _elapsed(record: RunRecord) -> np.ndarray:
    return record.t - record.t[0]


def _legend(figure, axes) -> None:
    """One legend for the figure, below the panels, from the lines of ``axes``."""
    handles, labels = axes.get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc='outside lower center', ncols=len(handles))


def _finish(axes_list) -> None:
    for axis in axes_list:
        axis.grid(True, alpha=0.3)


def _same_times(records: Sequence[RunRecord]) -> bool:
    first = records[0].t
    return all(r.t.shape == first.shape and np.array_equal(r.t, first) for r in records)


def _torque_with_transient_zoom(axis, records, styles, joint: int) -> None:
    """Plot τ of one joint over the run, with an inset on the first :data:`TRANSIENT_S`.

    The inset is drawn only where it helps and hides nothing: on a run of at least
    :data:`INSET_MIN_RUN_S` whose start-up torques are over twice the rest's, in the corner
    the curves leave empty (above them if the transient overshoots upwards, else below).
    """
    steady_high, steady_low, transient_high, transient_low = -np.inf, np.inf, -np.inf, np.inf
    span = 0.0
    for record, line in zip(records, styles):
        elapsed, torque = _elapsed(record), record.torque[:, joint]
        axis.plot(elapsed, torque, label=label(record.law), **line)
        after = elapsed > 0.4 * elapsed[-1]  # what the inset, on the right, would cover
        steady_high = max(steady_high, float(torque[after].max()))
        steady_low = min(steady_low, float(torque[after].min()))
        start = elapsed <= TRANSIENT_S
        transient_high = max(transient_high, float(torque[start].max()))
        transient_low = min(transient_low, float(torque[start].min()))
        span = max(span, float(elapsed[-1]))
    steady_peak = max(abs(steady_high), abs(steady_low))
    if span < INSET_MIN_RUN_S or max(transient_high, -transient_low) < 2.0 * steady_peak:
        return
    upwards = transient_high >= -transient_low
    low, high = axis.get_ylim()
    box = [0.42, 0.55, 0.55, 0.38] if upwards else [0.42, 0.17, 0.55, 0.38]
    # the room the curves must leave: the box, and below it the inset's tick labels
    bottom = low + (high - low) * (box[1] - 0.1)
    top = low + (high - low) * (box[1] + box[3])
    if (upwards and steady_high > bottom) or (not upwards and steady_low < top):
        return  # the inset would cover the curves
    inset = axis.inset_axes(box)
    for record, line in zip(records, styles):
        elapsed = _elapsed(record)
        window = elapsed <= TRANSIENT_S
        inset.plot(elapsed[window], record.torque[window, joint], **line)
    inset.set_title(f'zoom: t ≤ {TRANSIENT_S:g} s (shaded)', fontsize=8, pad=2)
    inset.tick_params(labelsize=7)
    inset.grid(True, alpha=0.3)
    axis.axvspan(0.0, TRANSIENT_S, color='0.85', zorder=0)


def _torque_difference(axis, records, styles, joint: int, start: float) -> None:
    """Plot τ − τ of the first record for t ≥ ``start``: how the laws differ after the transient."""
    base = records[0]
    window = _elapsed(base) >= start - 1e-9
    for record, line in zip(records, styles):
        difference = record.torque[window, joint] - base.torque[window, joint]
        axis.plot(_elapsed(record)[window], difference, label=label(record.law), **line)
    name = base.joint_names[joint]
    axis.set(
        title=f'{name}: torque minus {label(base.law)}, t ≥ {start:g} s',
        xlabel='t (s)',
        ylabel=f'Δτ {name} (N·m)',
    )


def error_figure(records: Sequence[RunRecord], joint: int, title: str):
    """Tracking error of one joint: the transient (first second) and |e| on a log scale.

    Args:
        records: the runs to overlay (same joints).
        joint: column index of the joint.
        title: the figure's title, naming the run(s).
    """
    figure, (transient, log_axis) = plt.subplots(2, 1, figsize=(7, 6.8), layout='constrained')
    name = records[0].joint_names[joint]
    for record, line in zip(records, _styles(records)):
        elapsed = _elapsed(record)
        error = record.error[:, joint]
        window = elapsed <= 1.0
        transient.plot(elapsed[window], error[window], label=label(record.law), **line)
        log_axis.semilogy(elapsed, np.maximum(np.abs(error), 1e-12), **line)
    transient.set(title=f'{name}: tracking error, first second', xlabel='t (s)')
    transient.set_ylabel(f'e {name} (rad)')
    transient.axhline(0.0, color='0.6', linewidth=0.5)
    log_axis.set(title=f'{name}: |e| on a log scale', xlabel='t (s)', ylabel=f'|e| {name} (rad)')
    log_axis.axhline(0.01, color='0.5', linewidth=0.6, linestyle=':')
    log_axis.annotate(
        '0.01 rad', (1.0, 0.01), xycoords=('axes fraction', 'data'), ha='right', va='bottom'
    )
    _finish((transient, log_axis))
    figure.suptitle(title)
    _legend(figure, transient)
    return figure


def torque_figure(records: Sequence[RunRecord], joint: int, title: str):
    """Control input of one joint: the whole run, zoomed on its transient, and after it.

    Below the whole run: with several runs on the same sample times, each one's difference
    from the first (their torques coincide to the eye); with one run, a zoom on t ≥ 0.5 s.

    Args:
        records: the runs to overlay (same joints).
        joint: column index of the joint.
        title: the figure's title, naming the run(s).
    """
    figure, (whole, below) = plt.subplots(2, 1, figsize=(7, 6.8), layout='constrained')
    styles = _styles(records)
    name = records[0].joint_names[joint]
    _torque_with_transient_zoom(whole, records, styles, joint)
    whole.set(title=f'{name}: control input', xlabel='t (s)', ylabel=f'τ {name} (N·m)')
    if len(records) > 1 and _same_times(records):
        _torque_difference(below, records, styles, joint, 0.5)
    else:
        for record, line in zip(records, styles):
            elapsed = _elapsed(record)
            window = elapsed >= 0.5
            below.plot(elapsed[window], record.torque[window, joint], **line)
        below.set(title=f'{name}: zoom, t ≥ 0.5 s', xlabel='t (s)', ylabel=f'τ {name} (N·m)')
    _finish((whole, below))
    figure.suptitle(title)
    _legend(figure, whole)
    return figure


def overview_figure(records: Sequence[RunRecord], title: str):
    """One picture of a run or a comparison: |e| (log) and τ for each joint, laws overlaid.

    With several runs on the same sample times a third row shows each run's torque minus the
    first run's after the transient, where the torques coincide to the eye.

    Args:
        records: the runs (same joints); the first is the reference of the differences.
        title: the figure's title, naming the run(s).
    """
    n = records[0].q.shape[1]
    names = records[0].joint_names
    compare = len(records) > 1 and _same_times(records)
    rows = 3 if compare else 2
    figure, axes = plt.subplots(
        rows, n, figsize=(5.5 * n, 3.2 * rows + 0.8), layout='constrained', squeeze=False
    )
    styles = _styles(records)
    for record, line in zip(records, styles):
        elapsed = _elapsed(record)
        for joint in range(n):
            axes[0, joint].semilogy(
                elapsed,
                np.maximum(np.abs(record.error[:, joint]), 1e-12),
                label=label(record.law),
                **line,
            )
    for joint, name in enumerate(names):
        axes[0, joint].set(
            title=f'{name}: tracking error', xlabel='t (s)', ylabel=f'|e| {name} (rad)'
        )
        _torque_with_transient_zoom(axes[1, joint], records, styles, joint)
        axes[1, joint].set(title=f'{name}: torque', xlabel='t (s)', ylabel=f'τ {name} (N·m)')
        if compare:
            _torque_difference(axes[2, joint], records, styles, joint, DIFFERENCE_FROM_S)
    _finish(axes.ravel())
    figure.suptitle(title)
    _legend(figure, axes[0, 0])
    return figure


def rerun_figure(record: RunRecord, recomputed: np.ndarray, law: str, title: str):
    """Plot the recorded against the recomputed torque per joint, and their difference.

    Args:
        record: the recorded run.
        recomputed: the torques the other parameters command on the same samples, (N, n).
        law: the law that recomputed them.
        title: the figure's title, naming the bag and the parameters.
    """
    n = record.q.shape[1]
    figure, axes = plt.subplots(n, 2, figsize=(11, 3 * n + 0.8), layout='constrained')
    axes = np.reshape(axes, (n, 2))
    elapsed = _elapsed(record)
    recorded_style = style('recorded', 0)
    recomputed_style = dict(style(law), zorder=3, linewidth=1.2)
    recomputed_style['linestyle'] = (0, (6, 2))
    for joint, name in enumerate(record.joint_names):
        overlay, difference = axes[joint]
        overlay.plot(elapsed, record.torque[:, joint], label='recorded', **recorded_style)
        overlay.plot(
            elapsed, recomputed[:, joint], label=f'recomputed ({label(law)})', **recomputed_style
        )
        overlay.set(title=f'{name}: torque', xlabel='t (s)', ylabel=f'τ {name} (N·m)')
        difference.plot(elapsed, recomputed[:, joint] - record.torque[:, joint], color='0.2')
        difference.set(
            title=f'{name}: recomputed minus recorded',
            xlabel='t (s)',
            ylabel=f'Δτ {name} (N·m)',
        )
    _finish(axes.ravel())
    figure.suptitle(title)
    _legend(figure, axes[0, 0])
    return figure


def _save(figure, path: Path) -> Path:
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def write_run_figures(record: RunRecord, out_dir: Path, title: str) -> List[Path]:
    """Write ``error_<joint>.png`` and ``torque_<joint>.png`` per joint and ``overview.png``.

    Args:
        record: the run.
        out_dir: the folder (created if missing).
        title: names the run in every figure's title.

    Returns:
        The paths written.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    stems = joint_file_stems(record.joint_names)
    for joint, stem in enumerate(stems):
        for make, kind in ((error_figure, 'error'), (torque_figure, 'torque')):
            figure = make([record], joint, title)
            written.append(_save(figure, out_dir / f'{kind}_{stem}.png'))
    written.append(_save(overview_figure([record], title), out_dir / 'overview.png'))
    return written


def write_paper_figures(
    records: Dict[str, RunRecord], out_dir: Path, scenario: Optional[str] = None
) -> List[Path]:
    """Write ``fig1.png`` … ``fig8.png`` (the paper's Figs. 1–8) and ``overview.png``.

    Figs. 1–4 compare FT-TDE with FIDC (state feedback); Figs. 5–8 add FT-TDE-OB. The file
    names are the paper's; the titles name the joints and the laws.

    Args:
        records: the runs by law.
        out_dir: the folder (created if missing).
        scenario: names the run in every figure's title.

    Returns:
        The paths written.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    scenario = scenario or "the paper's Section 4 scenario"
    state_feedback = [records[name] for name in ('ft_tde', 'fidc') if name in records]
    output_feedback = [records[name] for name in ('ft_tde_ob', 'ft_tde', 'fidc') if name in records]
    written = []
    number = 0
    for group in (state_feedback, output_feedback):
        laws = ' vs '.join(label(r.law) for r in group)
        names = group[0].joint_names
        for make, kind in ((error_figure, 'tracking error'), (torque_figure, 'control input')):
            for joint, name in enumerate(names):
                number += 1
                title = f'Fig. {number}: {kind} of {name}, {laws}\n{scenario}'
                written.append(_save(make(group, joint, title), out_dir / f'fig{number}.png'))
    overview = overview_figure(list(records.values()), scenario)
    written.append(_save(overview, out_dir / 'overview.png'))
    return written
