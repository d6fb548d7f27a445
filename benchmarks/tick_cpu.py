# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""CPU per sample of the controller node and of ``bench_echo``, interleaved, in rounds.

``ftde bench`` measures each node once, in a 3 s window; on a shared machine the same code
measured twice has differed by 20 % there. This runs each node several times, alternating,
each for ``--seconds`` against the bench's pulse (JointState at ``--rate``, the commands taken
with their DDS timestamps; no other reader of the node's topics), and prints each window's
process CPU per command and the medians. The controller is ``ftde bench``'s (FT-TDE-OB
holding, ``ftde_sim.bench.probe.controller_parameters``). ``--states`` sends the states faster
than the controller's rate (a flood).
Run: ``.venv/bin/python benchmarks/tick_cpu.py [--rounds 3] [--seconds 8]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path
from typing import Dict, List

import rclpy
from rclpy.context import Context

from ftde_msgs_py.domains import claim_domain_id
from ftde_sim.bench.cpu import ProcessCpu
from ftde_sim.bench.probe import JOINTS, START_TIMEOUT_S, controller_parameters
from ftde_sim.bench.processes import NodeProcess
from ftde_sim.bench.pulse import Pulse, node_rate_figures, tick_cpu


def window(kind: str, rate: float, states: float, seconds: float, domain: int, folder: Path):
    """Run one node for ``seconds`` against the pulse; returns (µs per command, rate ratio)."""
    if kind == 'controller':
        parameters = controller_parameters(rate)
        node = NodeProcess('ftde_control', 'controller', domain, folder / 'c.log', parameters)
    else:
        node = NodeProcess('ftde_sim', 'bench_echo', domain, folder / 'e.log', [])
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    pulse = Pulse(context, JOINTS)
    try:
        with node:
            pulse.await_matched(node, START_TIMEOUT_S)
            pulse.await_answers(rate, node, START_TIMEOUT_S)
            pulse.discard()
            cpu = ProcessCpu(node.proc.pid)
            run = pulse.run(states, seconds + 1.0, node, cpu.seconds, (0.5, 0.5 + seconds))
            start = float(run.published[0]) + 0.5
            ratio = node_rate_figures(run.window(start, start + seconds), rate, seconds)
            return tick_cpu(run)['us_per_sample'], ratio['rate_ratio']
    finally:
        pulse.close()
        rclpy.shutdown(context=context)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--seconds', type=float, default=8.0)
    parser.add_argument('--rate', type=float, default=1000.0, help="the nodes' rate, Hz")
    parser.add_argument('--states', type=float, help='the states, Hz (default: --rate)')
    args = parser.parse_args()
    states = args.states or args.rate
    figures: Dict[str, List[float]] = {'controller': [], 'echo': []}
    with claim_domain_id() as claim, tempfile.TemporaryDirectory() as folder:
        for round_ in range(args.rounds):
            for kind in figures:
                us, ratio = window(
                    kind, args.rate, states, args.seconds, claim.domain_id, Path(folder)
                )
                figures[kind].append(us)
                print(f'round {round_ + 1}: {kind:<10} {us:7.1f} µs per command, rate {ratio:.3f}')
    medians = {kind: statistics.median(values) for kind, values in figures.items()}
    print(
        f'medians: controller {medians["controller"]:.1f} µs, echo {medians["echo"]:.1f} µs, '
        f'ratio {medians["controller"] / medians["echo"]:.2f} '
        f'(states at {states:g} Hz, nodes at {args.rate:g} Hz)'
    )


if __name__ == '__main__':
    main()
