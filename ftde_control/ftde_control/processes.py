# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Starting ftde's nodes as processes: executables found as ``ros2 run`` finds them, a free domain.

Used by ``ftde demo`` (in ``ftde_sim``), the benchmarks and the tests over real DDS.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import signal
import sys
import time
from pathlib import Path
from typing import Callable

from ftde_msgs_py.domains import DomainClaim, DomainClaimError, claim_domain_id


class ProcessError(RuntimeError):
    """An executable cannot be found, or no free ROS domain is left."""


#: prctl's option that asks for a signal when the parent dies (linux/prctl.h)
_PR_SET_PDEATHSIG = 1


def _prctl():
    """Return libc's ``prctl``, or ``None`` where there is none (not Linux)."""
    if not sys.platform.startswith('linux'):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


def ends_with_parent(signum: int = signal.SIGTERM) -> Callable[[], None]:
    """Return a ``preexec_fn`` that sends the child ``signum`` when its parent dies (Linux).

    A node started in a session of its own outlives a parent that is killed: a benchmark's
    controller, left running on a domain whose claim died with the parent, started commanding
    the arm of the next ``ftde demo`` that claimed the domain. With this the kernel stops it
    (SIGTERM: the node sends its zero torque and exits), even after a SIGKILL. The parent is
    the thread that starts the child: start nodes from a thread that lives as long as they do
    (the main thread, here). Elsewhere than Linux it does nothing.
    """
    parent = os.getpid()
    prctl = _prctl()  # resolved here: the child, forked from a threaded parent, only calls it

    def preexec() -> None:
        if prctl is None or prctl(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0) != 0:
            return
        if os.getppid() != parent:  # the parent died before the request: nobody else will tell
            os.kill(os.getpid(), signum)

    return preexec


def find_executable(package: str, name: str) -> str:
    """Find an executable as ``ros2 run`` does (``<prefix>/lib/<package>/<name>``).

    The prefixes are ``AMENT_PREFIX_PATH``'s and this Python's; failing those, the folder of
    this Python and ``PATH`` (where ``make venv`` links the executables).

    Raises:
        ProcessError: not found anywhere.
    """
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p] + [
        sys.prefix
    ]
    for prefix in prefixes:
        candidate = Path(prefix) / 'lib' / package / name
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    found = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if found is None:
        raise ProcessError(
            f'cannot find executable {name} of {package}; '
            'run `make venv` or source a colcon install'
        )
    return found


def pick_domain_id(candidates: int = 10, listen_s: float = 0.5) -> DomainClaim:
    """Claim a ROS domain that no other ftde process uses and where no other node is seen.

    The claim (:mod:`ftde_msgs_py.domains`) keeps ftde's own runs apart; listening for
    ``listen_s`` seconds finds ROS systems that do not claim (a user's own nodes).

    Returns:
        The claim; keep it for as long as the domain is in use (its ``domain_id``).

    Raises:
        ProcessError: every one of ``candidates`` claimed domains had a node in it, or no
            domain could be claimed.
    """
    occupied: list[int] = []
    for _ in range(candidates):
        try:
            claim = claim_domain_id(exclude=occupied)
        except DomainClaimError as error:
            raise ProcessError(str(error)) from None
        try:
            others = _nodes_seen(claim.domain_id, listen_s)
        except BaseException:
            claim.release()
            raise
        if not others:
            return claim
        occupied.append(claim.domain_id)
        claim.release()
    raise ProcessError(
        f'no free ROS_DOMAIN_ID found in {candidates} tries: nodes seen on domains {occupied}'
    )


def _nodes_seen(domain_id: int, listen_s: float) -> list[str]:
    """Return the nodes seen on ``domain_id`` within ``listen_s`` s (stops at the first)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    # a probe installs no signal handlers: those of the program that asks (ftde demo) stay
    rclpy.init(context=context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = Node('ftde_demo_probe', context=context)
        try:
            deadline = time.monotonic() + listen_s
            others: list[str] = []
            while time.monotonic() < deadline and not others:
                time.sleep(0.05)
                others = [name for name in node.get_node_names() if name != 'ftde_demo_probe']
            return others
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
