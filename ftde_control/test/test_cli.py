# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The ``ftde`` parser: every duration and rate option takes a finite number > 0 or says why not."""

import argparse

import pytest

from ftde_control.cli import build_parser, finite_positive_float, main

#: what a duration (s), a rate (Hz) or a timeout (s) cannot be
REFUSED = ['inf', '-inf', 'nan', '0', '-0', '-1', '1e400', 'soon', '']


def _subparsers(parser: argparse.ArgumentParser):
    """Yield every (sub)command's parser under ``parser``, ``parser`` first."""
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _subparsers(sub)


@pytest.mark.parametrize('text', ['0.5', '5', '1e3', ' 2.5 '])
def test_finite_positive_float_returns_the_number(text):
    assert finite_positive_float(text) == float(text)


@pytest.mark.parametrize('text', REFUSED)
def test_finite_positive_float_refuses_what_no_duration_or_rate_can_be(text):
    with pytest.raises(argparse.ArgumentTypeError, match=r'must be a finite number > 0, got '):
        finite_positive_float(text)


def test_every_duration_rate_and_timeout_option_uses_the_shared_type():
    checked = []
    for parser in _subparsers(build_parser()):
        for action in parser._actions:
            names = ' '.join(action.option_strings)
            if any(word in names for word in ('duration', 'rate', 'timeout')):
                checked.append(f'{parser.prog} {names}')
                assert action.type is finite_positive_float, f'{parser.prog} {names}'
    assert 'ftde lifecycle --timeout' in checked, checked


@pytest.mark.parametrize('text', ['inf', 'nan', '0', '-1'])
def test_lifecycle_timeout_not_finite_positive_is_one_usage_error(text, capsys):
    with pytest.raises(SystemExit) as exited:  # argparse's exit: before any node is created
        main(['lifecycle', 'controller', 'status', '--timeout', text])
    assert exited.value.code == 2
    errors = [line for line in capsys.readouterr().err.splitlines() if 'error:' in line]
    assert errors == [
        f"ftde lifecycle: error: argument --timeout: must be a finite number > 0, got '{text}'"
    ]
