# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Claiming a ROS_DOMAIN_ID on this machine, so that ftde's own runs never share one.

A random domain per test run cross-talks sooner or later: with a hundred domains, a few
hundred tests a run and a second ROS system beside them (``make test-under-load`` runs
``ftde demo`` in a loop), two of them land on one domain and a recorder test counts 250
messages where 200 were sent. Every ftde process that needs a private domain (the tests'
fixtures, ``ftde demo``, the benchmarks) therefore claims one here first:

* a claim is an exclusive ``flock`` on ``<lock dir>/<id>.lock``; the kernel drops it when the
  claiming process exits, however it exits (SIGKILL included), so no claim goes stale;
* among the free domains the least recently claimed one is taken (each claim touches its
  file), so a domain is reused only after every other one was: nodes a finished test leaves
  behind (a child still shutting down) have long gone before their domain comes round again.

Claims only order ftde's own processes. ROS systems that do not claim (a user's own nodes)
are found by looking at the graph, which :func:`ftde_control.processes.pick_domain_id` does
on top of a claim. The lock folder is ``$FTDE_DOMAIN_LOCK_DIR``, or ``ftde-ros-domains`` in
the temporary folder; it is shared by all users of the machine (mode 1777, like /tmp), its
files readable by all, and a claim opens them read-only (enough for ``flock``).
"""

from __future__ import annotations

import errno
import fcntl
import os
import random
import tempfile
import time
from pathlib import Path
from typing import IO, Iterable, Optional

#: the domains claimed from: 1..101, the range ROS 2 documents as safe on Linux (above it, a
#: domain's ports can fall into the ephemeral port range); 0, the default, is left to the user
CLAIMABLE_DOMAINS = range(1, 102)
#: environment variable that moves the lock folder (tests of this module use it)
LOCK_DIR_VARIABLE = 'FTDE_DOMAIN_LOCK_DIR'


class DomainClaimError(RuntimeError):
    """Every candidate domain is claimed by another process, or the lock folder is unusable."""


def lock_dir() -> Path:
    """Return the folder of the claim files (created on first use)."""
    folder = Path(
        os.environ.get(LOCK_DIR_VARIABLE) or Path(tempfile.gettempdir()) / 'ftde-ros-domains'
    )
    if not folder.is_dir():
        try:
            folder.mkdir(parents=True, exist_ok=True)
            folder.chmod(0o1777)  # other users of the machine claim here too
        except OSError as error:
            raise DomainClaimError(
                f'cannot create the domain lock folder {folder}: {error}'
            ) from None
    return folder


class DomainClaim:
    """An exclusive claim on one ROS domain, held until :meth:`release` or the process exits.

    Use as a context manager, or keep the object for as long as the domain is in use.
    """

    def __init__(self, domain_id: int, lock_file: IO[bytes]) -> None:
        """Wrap an open, locked claim file; use :func:`claim_domain_id` to make one."""
        self.domain_id = domain_id
        self._lock_file: Optional[IO[bytes]] = lock_file

    @property
    def held(self) -> bool:
        """Tell whether the claim is still held."""
        return self._lock_file is not None

    def release(self) -> None:
        """Give the domain back (idempotent)."""
        if self._lock_file is not None:
            self._lock_file.close()  # closing the descriptor drops the flock
            self._lock_file = None

    def __enter__(self) -> DomainClaim:
        """Return the claim itself."""
        return self

    def __exit__(self, *exc_info: object) -> None:
        """Release the claim."""
        self.release()

    def __repr__(self) -> str:
        """Show the domain and whether it is held."""
        return f'DomainClaim({self.domain_id}, held={self.held})'


def _open_lock(path: Path) -> Optional[IO[bytes]]:
    """Open a claim file to lock it (read-only: flock needs no more), creating it if missing.

    A new file is readable by every user (0o644, whatever the umask): flock needs only a
    read-only descriptor, so other users claim through it; and an existing file is never
    opened with ``O_CREAT``, which ``fs.protected_regular`` refuses on another user's file in
    a sticky folder. Returns ``None`` if this user may not open it.
    """
    try:
        descriptor = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except FileNotFoundError:
        try:
            descriptor = os.open(path, os.O_RDONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o644)
            os.fchmod(descriptor, 0o644)  # whatever the umask: others must be able to read it
        except FileExistsError:  # another process created it just now
            return _open_lock(path)
    except PermissionError:
        return None
    return os.fdopen(descriptor, 'rb')


def _try_claim(folder: Path, domain_id: int) -> Optional[DomainClaim]:
    path = folder / f'{domain_id}.lock'
    try:
        lock_file = _open_lock(path)
    except OSError as error:
        raise DomainClaimError(f'cannot open the domain lock {path}: {error}') from None
    if lock_file is None:
        return None  # another user's file this user cannot read: not this domain
    try:
        fcntl.flock(lock_file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as error:
        lock_file.close()
        if error.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return None
        raise DomainClaimError(f'cannot lock {path}: {error}') from None
    try:
        # marks the claim's time (the least recently claimed domain goes first), to the ns: the
        # kernel's own touch has the coarse clock's resolution, so quick claims would tie
        now = time.time_ns()
        os.utime(path, ns=(now, now))
    except PermissionError:
        pass  # another user's file: its claims are ordered by its owner's touches only
    return DomainClaim(domain_id, lock_file)


def claim_domain_id(
    candidates: Iterable[int] = CLAIMABLE_DOMAINS, exclude: Iterable[int] = ()
) -> DomainClaim:
    """Claim the least recently claimed free domain among ``candidates``.

    Args:
        candidates: ROS domain IDs to choose from; by default 1..101.
        exclude: domains not to take (e.g. those a caller found occupied by foreign nodes).

    Returns:
        The claim; its ``domain_id`` is the domain.

    Raises:
        DomainClaimError: every candidate is claimed, or the lock folder is unusable.
    """
    folder = lock_dir()
    excluded = set(exclude)
    domains = [d for d in dict.fromkeys(candidates) if d not in excluded]
    shuffle = random.SystemRandom()

    def last_claimed(domain_id: int) -> tuple[int, float]:
        try:
            claimed = (folder / f'{domain_id}.lock').stat().st_mtime_ns
        except FileNotFoundError:
            claimed = -1  # never claimed: first
        return claimed, shuffle.random()  # ties (never claimed) in random order

    for domain_id in sorted(domains, key=last_claimed):
        claim = _try_claim(folder, domain_id)
        if claim is not None:
            return claim
    raise DomainClaimError(
        f'all {len(domains)} candidate ROS domains are claimed by other processes '
        f'(their locks are in {folder})'
    )
