# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The paper's Section 4 two-link comparison, reproduced without ROS."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple

import yaml

from ftde_control.analysis.metrics import RunRecord, compute_metrics
from ftde_control.analysis.simulate import simulate
from ftde_control.core import LAWS, make_controller
from ftde_control.core.errors import ParameterError
from ftde_control.core.params import FtHinfGains
from ftde_control.core.references import paper_reference
from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel

from .plants import paper_two_link_plant

PAPER_LAWS = ('ft_tde', 'ft_tde_ob', 'fidc')


def scenario_title(duration: float = 5.0, rate_hz: float = 1000.0) -> str:
    """Name the paper's scenario in figure titles."""
    return (
        'Paper Section 4: Table 1 two-link arm, q_d = sin 2πt from q(0) = 0.2 rad, '
        f'{rate_hz:g} Hz, {duration:g} s'
    )


def load_law_parameters(path: Path) -> Dict[str, dict]:
    """Per-law parameter overrides from a YAML file like ``config/paper_section4.yaml``.

    Raises:
        ParameterError: not a mapping of known law names to mappings of parameters.
        OSError: the file cannot be read.
    """
    try:
        content = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as error:
        raise ParameterError(f'{path}: not valid YAML: {error}') from error
    if content is None:
        return {}
    if not isinstance(content, dict) or not all(isinstance(v, dict) for v in content.values()):
        raise ParameterError(f'{path}: expected a mapping of law name -> mapping of parameters')
    unknown = sorted(set(content) - set(PAPER_LAWS))
    if unknown:
        raise ParameterError(
            f'{path}: unknown law(s) {unknown}; the paper compares {list(PAPER_LAWS)}'
        )
    return content


def run_paper_scenario(
    laws: Sequence[str] = PAPER_LAWS,
    duration: float = 5.0,
    rate_hz: float = 1000.0,
    law_parameters: Optional[Dict[str, dict]] = None,
) -> Tuple[Dict[str, RunRecord], Dict[str, float]]:
    """Simulate each law on the Table 1 arm tracking ``q_d = sin 2πt`` from q(0) = 0.2 rad.

    Args:
        laws: law names.
        duration: simulated seconds.
        rate_hz: controller rate, Hz.
        law_parameters: optional overrides per law, as :func:`make_controller` keywords.

    Returns:
        (records by law, wall-clock seconds of each simulation).
    """
    records: Dict[str, RunRecord] = {}
    wall: Dict[str, float] = {}
    for law in laws:
        params = dict((law_parameters or {}).get(law, {}))
        spec = LAWS[law]
        if spec.needs_model:
            # FIDC is model-based: it gets the Table 1 *nominal* values, the plant the actual ones
            params.setdefault('model', TwoLinkModel(TABLE1_NOMINAL))
        if spec.uses_observer:
            params.setdefault('design_period', 1.0 / rate_hz)  # check the loop at the rate it runs
        controller = make_controller(law, 2, **params)
        plant = paper_two_link_plant(gravity=0.0)  # horizontal, as Section 4 (eq. (23) has no G)
        start = time.perf_counter()
        records[law] = simulate(controller, plant, paper_reference(2), duration, rate_hz)
        wall[law] = time.perf_counter() - start
    return records, wall


def reproduce(
    out_dir: Path,
    duration: float = 5.0,
    rate_hz: float = 1000.0,
    figures: bool = True,
    law_parameters: Optional[Dict[str, dict]] = None,
) -> Tuple[Dict[str, dict], Dict[str, float]]:
    """Run the comparison, write ``metrics.json`` (and Figs. 1–8 as PNG) under ``out_dir``.

    FIDC has no TDE estimate ŵ, so eq. (19) says nothing about it: its ``dissipation_ratio``
    is ``None`` (null in JSON).

    Returns:
        (metrics keyed by law, wall-clock seconds per simulated second of each run).
    """
    records, wall = run_paper_scenario(PAPER_LAWS, duration, rate_hz, law_parameters)
    gains = FtHinfGains(2)
    metrics = {law: compute_metrics(record, gains) for law, record in records.items()}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / 'metrics.json').write_text(json.dumps(metrics, indent=2) + '\n')
    if figures:
        from ftde_control.analysis.plots import write_paper_figures  # matplotlib only if wanted

        write_paper_figures(records, out_dir, scenario_title(duration, rate_hz))
    return metrics, {law: seconds / duration for law, seconds in wall.items()}
