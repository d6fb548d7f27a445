# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Lint and licence checks of this package, which `colcon test` runs with its tests."""

from pathlib import Path

from ftde_msgs_py.testing import missing_licence_headers, ruff_problems

PACKAGE = Path(__file__).resolve().parents[1]


def test_ruff_finds_no_problem():
    assert ruff_problems(PACKAGE) == []


def test_every_source_file_carries_the_licence():
    assert missing_licence_headers(PACKAGE) == []
