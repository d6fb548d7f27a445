# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Every law on a loop that is not lockstep: jitter, command delay, lost commands, late stamps.

The paper's Section 4 scenario (Table 1 arm with τ_d, q_d = sin 2πt from q(0) = 0.2 rad, the
laws with the repository's paper gains and M̄, FIDC on the nominal model), at 1 kHz for 3 s
(the paper runs 5 s; 3 s keeps the run short, the RMS window is t ≥ 0.5 s), through
:func:`ftde_control.analysis.live_loop.simulate_live_loop`.

For each law and condition, four ways of running it:

* ``sent``: no effort feedback, the law assumes its last torque acted (the default node);
* ``effort``: the arm reports the torque it applies at each sample (``use_measured_effort``);
* ``sent+fix`` / ``effort+fix``: the same, the law told each command's delay
  (``Controller.set_command_delay``, the delay a node measures once it has sent a command).

Random conditions run several seeds (``--seeds``, 5) and report the median of the worst joint's
RMS error and how many seeds diverged; the fixed ones run once. The ratio is to the law's
lockstep RMS. A second sweep runs each law at fixed delays 0–2 periods, drawn in the figure
(``docs/live_loop_robustness.png``), with also a driver that reports its mean torque over the
period (``effort (mean)``).

Run: ``.venv/bin/python benchmarks/live_loop_robustness.py [--json FILE] [--seeds N]``
(about 2 minutes on a 2-core VM).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from ftde_control.analysis.live_loop import LiveLoopScenario, simulate_live_loop
from ftde_control.core import LAWS as LAW_SPECS
from ftde_control.core import make_controller
from ftde_control.core.references import paper_reference
from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel
from ftde_sim.plants import paper_two_link_plant

LAWS = tuple(LAW_SPECS)  # every law of the registry
PERIOD_S = 1e-3
DURATION_S = 3.0
GOAL_RATIO = 3.0
FIGURE = Path(__file__).resolve().parent.parent / 'docs' / 'live_loop_robustness.png'


@dataclass(frozen=True)
class Condition:
    label: str
    timing: Dict[str, object]

    @property
    def random(self) -> bool:
        t = self.timing
        return bool(
            t.get('jitter', 0.0)
            or t.get('loss_probability', 0.0)
            or t.get('stamp_latency', 0.0)
            or t.get('delay_distribution') == 'uniform'
        )


CONDITIONS = (
    Condition('lockstep', {}),
    Condition('jitter 20 %', {'jitter': 0.2}),
    Condition('jitter 40 %', {'jitter': 0.4}),
    Condition('delay 0.5 T fixed', {'command_delay': 0.5}),
    Condition('delay 0.8 T fixed', {'command_delay': 0.8}),
    Condition('delay 1 T fixed', {'command_delay': 1.0}),
    Condition('delay U[0, 1] T', {'command_delay': 1.0, 'delay_distribution': 'uniform'}),
    Condition('2 % lost', {'loss_probability': 0.02}),
    Condition('stamps at publish U[0, 0.5] T', {'stamp_latency': 0.5}),
    Condition(
        'goal: U[0, 1] T + jitter 20 % + 2 % lost',
        {
            'command_delay': 1.0,
            'delay_distribution': 'uniform',
            'jitter': 0.2,
            'loss_probability': 0.02,
        },
    ),
)
GOAL_CONDITION = CONDITIONS[-1].label
#: the same with the delay at its bound, one period, every time: the worst case "up to" allows
GOAL_WORST_CASE = Condition(
    'goal, worst case: 1 T fixed + jitter 20 % + 2 % lost',
    {'command_delay': 1.0, 'jitter': 0.2, 'loss_probability': 0.02},
)
CONDITIONS = CONDITIONS + (GOAL_WORST_CASE,)

#: (label, effort_feedback, effort_report, delay_compensation)
MODES: Tuple[Tuple[str, bool, str, str], ...] = (
    ('sent', False, 'instant', 'none'),
    ('effort', True, 'instant', 'none'),
    ('sent+fix', False, 'instant', 'measured'),
    ('effort+fix', True, 'instant', 'measured'),
)
SWEEP_MODES = MODES + (('effort (mean)', True, 'interval_mean', 'none'),)
SWEEP_DELAYS = tuple(round(0.1 * i, 1) for i in range(21))


def controller(law: str):
    params: Dict[str, object] = {}
    spec = LAW_SPECS[law]
    if spec.needs_model:
        params['model'] = TwoLinkModel(TABLE1_NOMINAL)  # nominal model, the plant is actual
    if spec.uses_observer:
        params['design_period'] = PERIOD_S
    return make_controller(law, 2, **params)


def run_once(law: str, scenario: LiveLoopScenario) -> Tuple[float, bool]:
    plant = paper_two_link_plant(gravity=0.0)  # horizontal, as Section 4
    result = simulate_live_loop(controller(law), plant, paper_reference(2), scenario)
    return result.rms_worst, result.diverged


def scenario_for(timing: Dict[str, object], mode: Tuple[str, bool, str, str], seed: int):
    _, feedback, report, compensation = mode
    return LiveLoopScenario(
        period=PERIOD_S,
        duration=DURATION_S,
        effort_feedback=feedback,
        effort_report=report,
        delay_compensation=compensation,
        seed=seed,
        **timing,  # type: ignore[arg-type]
    )


def table(seeds: int) -> List[dict]:
    rows = []
    for law in LAWS:
        lockstep = None
        for condition in CONDITIONS:
            for mode in MODES:
                runs = [
                    run_once(law, scenario_for(condition.timing, mode, seed))
                    for seed in (range(seeds) if condition.random else (0,))
                ]
                diverged = sum(d for _, d in runs)
                settled = [rms for rms, d in runs if not d]
                median = statistics.median(settled) if settled else float('inf')
                if condition.label == 'lockstep' and mode[0] == 'sent':
                    lockstep = median
                assert lockstep is not None
                rows.append(
                    {
                        'law': law,
                        'condition': condition.label,
                        'mode': mode[0],
                        'runs': len(runs),
                        'diverged': diverged,
                        'rms_worst_joint_rad': median,
                        'ratio_to_lockstep': median / lockstep,
                    }
                )
    return rows


def sweep() -> Dict[str, Dict[str, List[float]]]:
    ratios: Dict[str, Dict[str, List[float]]] = {}
    for law in LAWS:
        lockstep, _ = run_once(law, scenario_for({}, MODES[0], 0))
        ratios[law] = {}
        for mode in SWEEP_MODES:
            values = []
            for delay in SWEEP_DELAYS:
                rms, diverged = run_once(law, scenario_for({'command_delay': delay}, mode, 0))
                values.append(float('inf') if diverged else rms / lockstep)
            ratios[law][mode[0]] = values
    return ratios


def cell(row: dict) -> str:
    if row['diverged'] == row['runs']:
        return 'diverged' if row['runs'] == 1 else f'diverged {row["diverged"]}/{row["runs"]}'
    text = f'{row["rms_worst_joint_rad"]:.3g} ({row["ratio_to_lockstep"]:.2f}×)'
    return text + (f', diverged {row["diverged"]}/{row["runs"]}' if row['diverged'] else '')


def print_table(rows: Sequence[dict]) -> None:
    modes = [m[0] for m in MODES]
    print('| law | condition | ' + ' | '.join(modes) + ' |')
    print('|---|---|' + '---|' * len(modes))
    for law in LAWS:
        for condition in CONDITIONS:
            cells = [
                cell(r)
                for mode in modes
                for r in rows
                if r['law'] == law and r['condition'] == condition.label and r['mode'] == mode
            ]
            print(f'| {law} | {condition.label} | ' + ' | '.join(cells) + ' |')


def goal_verdicts(rows: Sequence[dict]) -> Dict[str, Dict[str, bool]]:
    """Per law and effort-feedback mode: stable in every seed and within 3× of lockstep."""
    verdicts: Dict[str, Dict[str, bool]] = {}
    for row in rows:
        if row['condition'] in (GOAL_CONDITION, GOAL_WORST_CASE.label) and row['mode'].startswith(
            'effort'
        ):
            met = row['diverged'] == 0 and row['ratio_to_lockstep'] <= GOAL_RATIO
            key = row['mode'] + (', worst case' if row['condition'] != GOAL_CONDITION else '')
            verdicts.setdefault(row['law'], {})[key] = met
    return verdicts


def figure(ratios: Dict[str, Dict[str, List[float]]], path: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    ceiling = 1e4
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    styles = {
        'sent': ('tab:red', '-', 'o'),
        'effort': ('tab:blue', '-', 's'),
        'sent+fix': ('tab:green', '-', '^'),
        'effort+fix': ('tab:olive', '--', 'v'),
        'effort (mean)': ('tab:purple', ':', 'd'),
    }
    for ax, law in zip(axes.flat, LAWS):
        for rank, (mode, values) in enumerate(ratios[law].items()):
            color, line, marker = styles[mode]
            y = np.array(values)
            finite = np.isfinite(y)
            ax.plot(
                np.array(SWEEP_DELAYS)[finite], y[finite], line, color=color, marker=marker,
                markersize=3.5, label=mode,
            )  # fmt: skip
            if (~finite).any():
                top = np.full((~finite).sum(), ceiling / 2**rank)  # one row per mode
                ax.plot(np.array(SWEEP_DELAYS)[~finite], top, 'x', color=color, markersize=7)
        ax.axhline(GOAL_RATIO, color='grey', lw=0.8, ls='--')
        ax.set_yscale('log')
        ax.set_ylim(0.5, 2 * ceiling)
        ax.set_title(law)
        ax.grid(True, which='both', alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel('fixed command delay d (periods T = 1 ms)')
    for ax in axes[:, 0]:
        ax.set_ylabel('worst-joint RMS error / lockstep')
    axes[0, 0].legend(fontsize=8, loc='upper left')
    fig.suptitle(
        'Paper Section 4 scenario, 1 kHz, 3 s (RMS for t ≥ 0.5 s); x at the top: diverged (one '
        'row per mode); '
        f'dashed grey: {GOAL_RATIO:g}× lockstep',
        fontsize=10,
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def finite_or_none(value):
    """Replace inf (a diverged run) by None, so that the JSON is standard (null)."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: finite_or_none(item) for key, item in value.items()}
    if isinstance(value, list):
        return [finite_or_none(item) for item in value]
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', type=int, default=5, help='seeds per random condition')
    parser.add_argument(
        '--json', type=Path, help='write the table and the sweep here (diverged: null)'
    )
    parser.add_argument('--figure', type=Path, default=FIGURE, help='the figure (PNG)')
    args = parser.parse_args()
    started = time.perf_counter()
    rows = table(args.seeds)
    ratios = sweep()
    print_table(rows)
    print()
    verdicts = goal_verdicts(rows)
    for law, by_mode in verdicts.items():
        marks = ', '.join(f'{mode}: {"met" if met else "MISSED"}' for mode, met in by_mode.items())
        print(f'goal (≤ {GOAL_RATIO:g}× lockstep, no divergence) {law}: {marks}')
    figure(ratios, args.figure)
    elapsed = time.perf_counter() - started
    print(f'figure: {args.figure}; {elapsed:.0f} s on {platform.machine()}, {platform.node()}')
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                finite_or_none(
                    {
                        'date': datetime.now(timezone.utc).isoformat(timespec='seconds'),
                        'machine': platform.machine(),
                        'period_s': PERIOD_S,
                        'duration_s': DURATION_S,
                        'seeds': args.seeds,
                        'table': rows,
                        'sweep_delays_periods': list(SWEEP_DELAYS),
                        'sweep_ratio_to_lockstep': ratios,
                        'goal': verdicts,
                        'wall_s': elapsed,
                    }
                ),
                indent=2,
            )
            + '\n'
        )


if __name__ == '__main__':
    main()
