# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The pytest fixture that starts nodes: ``node_process``, on the test's own ROS domain.

A package's ``test/conftest.py`` imports it beside the DDS fixtures of
:mod:`ftde_msgs_py.testing` (``from ftde_control.testing import node_process``)::

    def test_the_controller_answers(node_process, ros_context):
        controller = node_process('ftde_control', 'controller', 'law:=pd')
        ...
        assert controller.stop() == 0, controller.describe()

Each call starts a :class:`ftde_control.processes.NodeProcess` on the test's domain (the one
``domain_id`` and ``ros_context`` claim), its log in the test's ``tmp_path``. At teardown
every node still running is stopped (SIGINT, then SIGKILL) and every one is reaped; the end of
each log is printed there, so a failing test's report shows it ("Captured stdout teardown").
"""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import pytest

from .processes import STOP_TIMEOUT_S, NodeProcess

__all__ = ['node_process', 'NodeProcesses']


class NodeProcesses:
    """The factory the ``node_process`` fixture gives: call it to start a node.

    Args:
        domain: the test's ROS_DOMAIN_ID.
        folder: where the logs go (``<name>.log``, then ``<name>-2.log``, ...).
    """

    def __init__(self, domain: int, folder: Path) -> None:
        """Start with no node."""
        self.domain = domain
        self.folder = folder
        self.started: List[NodeProcess] = []
        self._names: Dict[str, int] = {}

    def _log(self, name: str, log: Optional[Path]) -> Path:
        if log is not None:
            return Path(log)
        count = self._names[name] = self._names.get(name, 0) + 1
        return self.folder / (f'{name}.log' if count == 1 else f'{name}-{count}.log')

    def __call__(
        self,
        package: str,
        executable: str,
        *parameters: str,
        log: Optional[Path] = None,
        **options,
    ) -> NodeProcess:
        """Start ``executable`` of ``package`` with ``name:=value`` parameters.

        ``options`` are :class:`NodeProcess`'s (``ros_arguments``, ``arguments``, ``env``,
        ``cwd``, ``keep_lines``, ``name``); ``domain`` too, to start it elsewhere than on the
        test's domain.
        """
        domain = options.pop('domain', self.domain)
        name = options.get('name') or executable
        process = NodeProcess(
            package, executable, domain, self._log(name, log), parameters, **options
        )
        self.started.append(process)
        return process

    def command(
        self, argv: Sequence[str], *, name: str, log: Optional[Path] = None, **options
    ) -> NodeProcess:
        """Start ``argv`` (an executable by path, ``python -c`` a script) as a node."""
        domain = options.pop('domain', self.domain)
        process = NodeProcess.command(argv, domain, self._log(name, log), name=name, **options)
        self.started.append(process)
        return process

    def stop_all(self, timeout: float = STOP_TIMEOUT_S) -> None:
        """Stop and reap every node started; print the end of each log."""
        for process in reversed(self.started):  # the last started first: a recorder outlives
            process.send_signal(signal.SIGINT)  # all at once
        for process in reversed(self.started):
            process.stop(timeout=timeout)
        for process in self.started:
            print(f'--- {process.describe()}')


@pytest.fixture
def node_process(domain_id: int, tmp_path: Path):
    """``node_process(package, executable, *parameters, **options)``: a node on the test's domain.

    Returns a :class:`NodeProcess`; every one is stopped and reaped after the test.
    """
    processes = NodeProcesses(domain_id, tmp_path)
    try:
        yield processes
    finally:
        processes.stop_all()
