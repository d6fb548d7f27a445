# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The lockstep closed loop of ``ftde demo`` (arm, controller, recorder as processes), timed.

The nodes are ``ftde demo``'s (:mod:`ftde_sim.demo`: its parameters, its start order), on the
analytic backend at 1 kHz. The loop's speed is timed from ``arm_sim``'s progress lines (one
every 0.5 simulated s) as this process reads them: simulated seconds between the first one and
the end of the simulation, over the wall seconds between them; start-up and shutdown are left
out.

The floor: the same loop with the ``bench_echo`` node (:mod:`ftde_sim.echo_node`, answering
each state at once with zero torques) in the controller's place: what the loop costs without
a controller.
"""

from __future__ import annotations

import contextlib
import io
import time
from pathlib import Path
from typing import Any, Dict, List, Tuple

import yaml

from ..demo import _Nodes, write_params
from ..progress import FINISHED, PROGRESS
from .processes import BenchError


class _TimedLines(list):
    """A list of lines that also notes the steady-clock time each line was appended."""

    def __init__(self, lines: List[str]) -> None:
        super().__init__(lines)
        self.times: List[Tuple[float, str]] = []

    def append(self, line: str) -> None:
        self.times.append((time.monotonic(), line))
        super().append(line)


class _TimedNodes(_Nodes):
    """``ftde demo``'s nodes, arm_sim's stdout lines timed on arrival; or the echo's loop.

    With ``echo`` (set on the instance), ``bench_echo`` is started where the controller would
    be, and is the ``'controller'`` of :attr:`processes` (which the demo's run stops first).
    """

    echo = False

    def start(self, package: str, name: str) -> Any:
        if name == 'controller' and self.echo:
            process = super().start('ftde_sim', 'bench_echo')
            self.processes['controller'] = self.processes.pop('bench_echo')
            return process
        process = super().start(package, name)
        if name == 'arm_sim':
            process.lines = _TimedLines(process.lines)
        return process


def _simulated(line: str) -> float:
    """Return the simulated time of a progress or finished line, s."""
    if line.startswith(PROGRESS):
        return float(line.split()[1].partition('/')[0])
    return float(line.rpartition('=')[2].split()[0])


def lockstep(
    out: Path, duration: float, domain: int, law: str = 'ft_tde_ob', echo: bool = False
) -> Dict[str, float]:
    """Run the lockstep demo for ``duration`` simulated s on ``domain`` (claimed by the caller).

    With ``echo``, the echo node (zero torques) takes the controller's place: the floor.

    Returns:
        ``realtime_factor`` (simulated s per wall s), ``simulated_s`` and ``wall_s`` of the
        timed span; the bag is ``out / 'bag'``.

    Raises:
        BenchError: a node failed, or arm_sim printed too few progress lines.
    """
    out.mkdir(parents=True, exist_ok=True)
    params = write_params(out, 'analytic', law, duration, 'lockstep', out / 'bag')
    if echo:  # the echo node's own block in the file every node reads
        blocks = yaml.safe_load(params.read_text())
        # and the controller's ~/state decimation in this loop (every state: the demo's), so
        # that the floor publishes what the controller does
        decimation = blocks['controller']['ros__parameters']['state_decimation']
        blocks['echo'] = {'ros__parameters': {'answer': 'zeros', 'state_decimation': decimation}}
        params.write_text(yaml.safe_dump(blocks, sort_keys=False))
    nodes = _TimedNodes(out, params, domain, [])
    nodes.echo = echo
    with contextlib.redirect_stdout(io.StringIO()):  # its "started <node>: pid" lines
        codes = nodes.run('lockstep', duration, show_progress=False)
    failed = {name: code for name, code in codes.items() if code != 0}
    if failed:
        raise BenchError(f'lockstep demo: nodes exited with errors {failed}; logs in {out}')
    lines = nodes.processes['arm_sim'].lines
    timed = [
        (at, line)
        for at, line in getattr(lines, 'times', [])
        if line.startswith(PROGRESS) or line.startswith(FINISHED)
    ]
    if len(timed) < 2:
        raise BenchError(f'lockstep demo: {len(timed)} progress lines from arm_sim; logs in {out}')
    (first_at, first), (last_at, last) = timed[0], timed[-1]
    simulated = _simulated(last) - _simulated(first)
    wall = last_at - first_at
    return {'realtime_factor': simulated / wall, 'simulated_s': simulated, 'wall_s': wall}
