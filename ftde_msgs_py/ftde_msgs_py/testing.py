# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Pytest fixtures for tests over real DDS: a private ROS domain per test, and a spin helper.

The three packages' test suites share these; a package's ``test/conftest.py`` imports the
fixtures it uses (``from ftde_msgs_py.testing import domain_id, ...``).
"""

import random
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor


def private_domain_id() -> int:
    """A random ROS_DOMAIN_ID in 1..100, so parallel runs do not cross-talk."""
    return random.SystemRandom().randint(1, 100)


@pytest.fixture
def domain_id():
    """A private ROS_DOMAIN_ID for one test."""
    return private_domain_id()


@pytest.fixture
def ros_context():
    context = Context()
    rclpy.init(context=context, domain_id=private_domain_id())
    yield context
    rclpy.try_shutdown(context=context)


def _spin_until(executor: SingleThreadedExecutor, condition, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    return condition()


@pytest.fixture
def spin_until():
    """``spin_until(executor, condition, timeout)``: spin until ``condition()`` or the timeout."""
    return _spin_until
