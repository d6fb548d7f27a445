# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Starting ftde's nodes as processes: executables found as ``ros2 run`` finds them, a free domain.

:class:`NodeProcess` is the one way a node is started by ``ftde demo`` (in ``ftde_sim``), the
benchmarks and the tests over real DDS (its pytest fixture is ``node_process``, in
:mod:`ftde_control.testing`).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import IO, Callable, Dict, List, Optional, Self, Sequence, Union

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


#: s a node gets to exit after its stop signal before it is killed
STOP_TIMEOUT_S = 10.0
#: characters of a node's log quoted in an error
LOG_TAIL = 2000


class NodeExited(ProcessError):
    """A node exited while it was expected to run, or did not say what was waited for."""


class NodeProcess:
    """One node as a child process: on a claimed domain, ending with its parent, logging to a file.

    * the domain: ``domain`` is a ROS_DOMAIN_ID, a :class:`DomainClaim` kept by the caller, or
      ``None``: the node then claims a domain of its own (:func:`claim_domain_id`), held until it
      is stopped (:attr:`domain_id` tells which);
    * it runs in a session of its own (a Ctrl-C reaches its parent alone), and the kernel sends
      it SIGTERM if its parent dies (:func:`ends_with_parent`), even by SIGKILL;
    * its stdout and stderr go to ``log``; with ``keep_lines`` its stdout lines are also kept in
      :attr:`lines` as they come (to wait for one, :meth:`wait_for_line`), and its stderr goes to
      the log alone;
    * :meth:`stop` sends a signal (SIGINT, Ctrl-C), waits, kills it after a timeout and reaps
      it; so does leaving a ``with`` block. :meth:`stop` may be called any number of times.

    Args:
        package, executable: found as ``ros2 run`` finds them (:func:`find_executable`).
        domain: see above.
        log: the log file (overwritten).
        parameters: ``name:=value`` items, each passed as ``-p``.
        ros_arguments: arguments after ``--ros-args`` (``--params-file``, ``-r``), before the
            parameters' ``-p`` items (which override a params file's values).
        arguments: arguments before ``--ros-args`` (a ``--help``).
        env: its environment, by default this process's (PYTHONUNBUFFERED and ROS_DOMAIN_ID
            are set on top).
        cwd: the folder it runs in.
        keep_lines: keep its stdout lines in :attr:`lines` (a thread reads them).
        name: the name used in messages; by default the executable's.

    Raises:
        ProcessError: the executable cannot be found or no domain can be claimed.
    """

    #: what :meth:`check` and :meth:`wait_for_line` raise (a user's subclass of NodeExited)
    exited_error: type[NodeExited] = NodeExited

    def __init__(
        self,
        package: str,
        executable: str,
        domain: Union[int, DomainClaim, None],
        log: Path,
        parameters: Sequence[str] = (),
        *,
        ros_arguments: Sequence[str] = (),
        arguments: Sequence[str] = (),
        env: Optional[Dict[str, str]] = None,
        cwd: Optional[Path] = None,
        keep_lines: bool = False,
        name: Optional[str] = None,
    ) -> None:
        """Start the node."""
        argv = [find_executable(package, executable), *arguments]
        if parameters or ros_arguments:
            argv += ['--ros-args', *ros_arguments]  # first: a later -p overrides a params file
            for parameter in parameters:
                argv += ['-p', parameter]
        self._start(name or executable, argv, domain, log, env, cwd, keep_lines)

    @classmethod
    def command(
        cls,
        argv: Sequence[str],
        domain: Union[int, DomainClaim, None],
        log: Path,
        *,
        env: Optional[Dict[str, str]] = None,
        cwd: Optional[Path] = None,
        keep_lines: bool = False,
        name: Optional[str] = None,
    ) -> Self:
        """Start ``argv`` as a node: an executable given by path, or ``python -c`` a script.

        Everything else is as for a node started by package and name.
        """
        process = cls.__new__(cls)
        process._start(name or Path(argv[0]).name, list(argv), domain, log, env, cwd, keep_lines)
        return process

    def _start(
        self,
        name: str,
        argv: List[str],
        domain: Union[int, DomainClaim, None],
        log: Path,
        env: Optional[Dict[str, str]],
        cwd: Optional[Path],
        keep_lines: bool,
    ) -> None:
        self.name = name
        self.argv = argv
        self.log_path = Path(log)
        self.lines: List[str] = []
        self.returncode: Optional[int] = None
        self._reader: Optional[threading.Thread] = None
        self._sent: Optional[int] = None  # the last signal sent (a stop does not repeat it)
        self._own_claim: Optional[DomainClaim] = None
        if domain is None:
            try:
                domain = self._own_claim = claim_domain_id()
            except DomainClaimError as error:
                raise ProcessError(str(error)) from None
        self.domain_id = domain.domain_id if isinstance(domain, DomainClaim) else int(domain)
        environment = dict(os.environ if env is None else env)
        environment.update(PYTHONUNBUFFERED='1', ROS_DOMAIN_ID=str(self.domain_id))
        self._log: IO[str] = open(self.log_path, 'w')
        try:
            self.proc = subprocess.Popen(
                argv,
                env=environment,
                cwd=cwd,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE if keep_lines else self._log,
                stderr=self._log if keep_lines else subprocess.STDOUT,
                text=True,
                start_new_session=True,
                preexec_fn=ends_with_parent(),
            )
        except BaseException:
            self._log.close()
            self._release()
            raise
        if keep_lines:
            self._reader = threading.Thread(target=self._read, name=f'{name} stdout', daemon=True)
            self._reader.start()
        else:
            self._log.close()  # the child has its own descriptor

    def _read(self) -> None:
        assert self.proc.stdout is not None  # stdout=PIPE
        for line in self.proc.stdout:
            self.lines.append(line.rstrip('\n'))
            self._log.write(line)
            self._log.flush()

    def _release(self) -> None:
        if self._own_claim is not None:
            self._own_claim.release()
            self._own_claim = None

    @property
    def pid(self) -> int:
        """The process id."""
        return self.proc.pid

    @property
    def log(self) -> str:
        """The node's whole log so far."""
        try:
            return self.log_path.read_text(errors='replace')
        except OSError:
            return ''

    def tail(self, characters: int = LOG_TAIL) -> str:
        """Return the end of the node's log."""
        return self.log[-characters:]

    def describe(self) -> str:
        """Say which node this is, how it ended (if it did) and how its log ends."""
        code = self.proc.poll()
        state = 'running' if code is None else f'exit code {code}'
        return f'{self.name} (pid {self.pid}, {state}), its log {self.log_path}:\n{self.tail()}'

    def poll(self) -> Optional[int]:
        """Return the exit code, or ``None`` while it runs."""
        return self.proc.poll()

    def running(self) -> bool:
        """Tell whether the node still runs."""
        return self.proc.poll() is None

    def check(self) -> None:
        """Raise :class:`NodeExited` (with the log's end) if the node has exited."""
        code = self.proc.poll()
        if code is not None:
            raise self.exited_error(
                f'{self.name} exited early with code {code}; its log {self.log_path}:\n'
                + self.tail()
            )

    def wait_for_line(self, text: str, timeout: float) -> str:
        """Wait for a stdout line containing ``text`` (needs ``keep_lines``); returns the line.

        Raises:
            NodeExited: the node exited first, or ``timeout`` s passed.
        """
        if self._reader is None:
            raise ValueError(f'{self.name} was started without keep_lines')
        deadline = time.monotonic() + timeout
        seen = 0
        while True:
            for line in self.lines[seen:]:
                if text in line:
                    return line
            seen = len(self.lines)
            if self.proc.poll() is not None and not self._reader.is_alive():
                if any(text in line for line in self.lines[seen:]):
                    continue
                raise self.exited_error(
                    f'{self.name} exited with code {self.proc.returncode} before saying '
                    f'{text!r}; its log {self.log_path}:\n{self.tail()}'
                )
            if time.monotonic() > deadline:
                raise self.exited_error(
                    f'{self.name} did not say {text!r} within {timeout:g} s; '
                    f'its log {self.log_path}:\n{self.tail()}'
                )
            time.sleep(0.02)

    def send_signal(self, signum: int) -> None:
        """Send ``signum`` to the node, if it still runs."""
        if self.proc.poll() is None:
            self.proc.send_signal(signum)
            self._sent = signum

    def kill(self) -> int:
        """SIGKILL the node and reap it; returns its exit code."""
        return self.stop(signal.SIGKILL)

    def wait(self, timeout: Optional[float] = None) -> int:
        """Wait for the node to exit by itself; returns the exit code.

        Raises:
            subprocess.TimeoutExpired: it still runs after ``timeout`` s (it is not stopped).
        """
        code = self.proc.wait(timeout)
        self._finish()
        return code

    def stop(
        self, signum: int = signal.SIGINT, timeout: float = STOP_TIMEOUT_S, strict: bool = False
    ) -> int:
        """Send ``signum``, wait up to ``timeout`` s, then SIGKILL; reap it, return its exit code.

        Args:
            signum: the stop signal (SIGINT: Ctrl-C).
            timeout: s it gets to exit before it is killed.
            strict: raise :class:`NodeExited` if it had to be killed.
        """
        killed = False
        if self.proc.poll() is None:
            if self._sent != signum:  # not twice: a second SIGINT would cut a node's own stop short
                self.send_signal(signum)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                killed = signum != signal.SIGKILL
        self._finish()
        if killed and strict:
            raise NodeExited(
                f'{self.name} did not stop within {timeout:g} s of {signal.Signals(signum).name} '
                f'and was killed; its log {self.log_path}:\n{self.tail()}'
            )
        assert self.returncode is not None  # reaped
        return self.returncode

    def _finish(self) -> None:
        """After the process exited: the reader's last lines, the log closed, the claim released."""
        self.returncode = self.proc.returncode
        if self._reader is not None:
            self._reader.join(timeout=5.0)
            if not self._reader.is_alive():
                self._log.close()
        self._release()

    def rss_kib(self) -> int:
        """Return the node's resident memory in KiB (Linux)."""
        for line in Path(f'/proc/{self.pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
        raise ProcessError(f'no VmRSS for {self.name} (pid {self.pid})')

    def __enter__(self) -> Self:
        """Return the process itself."""
        return self

    def __exit__(self, *exc_info: object) -> None:
        """Stop the node (and reap it)."""
        self.stop()

    def __repr__(self) -> str:
        """Show the node's name, pid and domain."""
        return f'NodeProcess({self.name}, pid {self.pid}, domain {self.domain_id})'


def stop_all(
    processes: Sequence[NodeProcess], timeout: float = STOP_TIMEOUT_S, signum: int = signal.SIGINT
) -> List[int]:
    """Send ``signum`` to all at once, kill those still running after ``timeout``, reap all.

    Returns:
        Their exit codes, in order.
    """
    for process in processes:
        process.send_signal(signum)
    deadline = time.monotonic() + timeout
    return [process.stop(signum, max(0.0, deadline - time.monotonic())) for process in processes]
