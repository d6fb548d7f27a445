# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde lifecycle NODE TRANSITION|status``: drive a ROS 2 lifecycle node, as ``ros2 lifecycle``.

Calls the node's standard services, ``<node>/change_state`` (lifecycle_msgs/srv/ChangeState,
the transition given by its label, which rclpy and rclcpp nodes both resolve) and
``<node>/get_state`` (lifecycle_msgs/srv/GetState), so it works against any lifecycle node,
with or without a full ROS install. Exit codes: 0 done, 1 the node (its service) is not
found or does not answer, 3 the node refused the transition (not available in its state, or
its callback failed). ROS is imported when a client is made, so that ``ftde`` itself starts
fast.
"""

from __future__ import annotations

import sys
from typing import Any, Optional, Tuple

#: the transitions by their labels (``shutdown`` is resolved from the node's current state)
TRANSITIONS = ('configure', 'activate', 'deactivate', 'cleanup', 'shutdown')
COMMANDS = TRANSITIONS + ('status',)


class LifecycleClientError(RuntimeError):
    """The node cannot be reached, or it refused the transition.

    Attributes:
        exit_code: 1 unreachable, 3 refused.
    """

    def __init__(self, message: str, exit_code: int) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def service_name(node: str, service: str) -> str:
    """``<node>/<service>``, the node's name made absolute (``controller`` -> ``/controller``)."""
    return f'/{node.strip("/")}/{service}'


class LifecycleClient:
    """A client of one lifecycle node, on its own rclpy context.

    Args:
        node: the node's name, with its namespace if any (``controller``, ``/arm/controller``).
        timeout: s to wait for the services and for each answer.
        domain_id: the ROS domain (default: ``ROS_DOMAIN_ID``).
    """

    def __init__(self, node: str, timeout: float = 5.0, domain_id: Optional[int] = None) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        self.target, self.timeout = node, timeout
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain_id)
        self._node = Node('ftde_lifecycle_client', context=self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)

    def close(self) -> None:
        """Destroy the client node and its context."""
        import rclpy

        self._executor.shutdown()
        self._node.destroy_node()
        rclpy.try_shutdown(context=self._context)

    def __enter__(self) -> 'LifecycleClient':
        return self

    def __exit__(self, *_exc) -> None:
        self.close()

    def _call(self, service_type: Any, service: str, request: Any) -> Any:
        name = service_name(self.target, service)
        client = self._node.create_client(service_type, name)
        try:
            if not client.wait_for_service(timeout_sec=self.timeout):
                raise LifecycleClientError(
                    f'no lifecycle node {self.target!r}: service {name} not found within '
                    f'{self.timeout:g} s (is the node running, in this ROS_DOMAIN_ID, and a '
                    'lifecycle node?)',
                    1,
                )
            future = client.call_async(request)
            self._executor.spin_until_future_complete(future, timeout_sec=self.timeout)
            if not future.done() or future.result() is None:
                raise LifecycleClientError(f'{name} did not answer within {self.timeout:g} s', 1)
            return future.result()
        finally:
            self._node.destroy_client(client)

    def state(self) -> str:
        """Return the node's current state's label (``unconfigured``, ``active``, ...)."""
        from lifecycle_msgs.srv import GetState

        label: str = self._call(GetState, 'get_state', GetState.Request()).current_state.label
        return label

    def change_state(self, transition: str) -> Tuple[str, str]:
        """Trigger a transition by its label; returns (the state before, the state after).

        Raises:
            LifecycleClientError: the node is unreachable, or it refused the transition.
        """
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState

        if transition not in TRANSITIONS:
            raise LifecycleClientError(
                f'unknown transition {transition!r}; choose one of {", ".join(TRANSITIONS)}', 3
            )
        before = self.state()
        request = ChangeState.Request(transition=Transition(label=transition))
        response = self._call(ChangeState, 'change_state', request)
        after = self.state()
        if not response.success:
            raise LifecycleClientError(
                f'{self.target}: transition {transition!r} failed in state {before!r} (now '
                f'{after!r}): not available in that state, or the node refused it (see its '
                'log)',
                3,
            )
        return before, after


def run(node: str, command: str, timeout: float = 5.0) -> int:
    """Run one ``ftde lifecycle`` command; prints the outcome; returns the exit code."""
    try:
        with LifecycleClient(node, timeout) as client:
            if command == 'status':
                print(f'{node}: {client.state()}')
            else:
                before, after = client.change_state(command)
                print(f'{node}: {command}: {before} -> {after}')
    except LifecycleClientError as error:
        print(f'ftde lifecycle: {error}', file=sys.stderr)
        return error.exit_code
    return 0
