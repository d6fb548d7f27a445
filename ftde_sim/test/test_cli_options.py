# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The simulator's ``ftde`` commands refuse a duration or rate that is not finite and > 0.

In-process (``ftde`` is :func:`ftde_control.cli.main`), with each command's handler replaced
by one that records its arguments: only the parsing is under test, nothing is simulated.
"""

import pytest

from ftde_control.cli import main

#: (command line before the option, module and name of the command's handler, option)
CASES = [
    (['reproduce', '--out', 'unused'], 'ftde_sim.cli.reproduce._reproduce', '--duration'),
    (['reproduce', '--out', 'unused'], 'ftde_sim.cli.reproduce._reproduce', '--rate'),
    (['demo'], 'ftde_sim.cli.demo._demo', '--duration'),
    (['check-mbar', '--urdf', 'unused.urdf'], 'ftde_sim.cli.check_mbar._check_mbar', '--rate'),
    (['check-mbar', '--urdf', 'unused.urdf'], 'ftde_sim.cli.check_mbar._check_mbar', '--duration'),
]


@pytest.fixture
def handled(monkeypatch):
    """Replace each command's handler by one that records the parsed arguments, nothing more."""
    calls = []
    for _, handler, _ in CASES:
        monkeypatch.setattr(handler, lambda args: calls.append(args) or 0)
    return calls


@pytest.mark.parametrize('text', ['inf', '-inf', 'nan', '0', '-1', 'soon'])
@pytest.mark.parametrize('before, handler, option', CASES)
def test_not_finite_positive_is_one_usage_error(before, handler, option, text, handled, capsys):
    with pytest.raises(SystemExit) as exited:
        main([*before, f'{option}={text}'])
    assert exited.value.code == 2 and not handled
    errors = [line for line in capsys.readouterr().err.splitlines() if 'error:' in line]
    assert errors == [
        f"ftde {before[0]}: error: argument {option}: must be a finite number > 0, got '{text}'"
    ]


@pytest.mark.parametrize('before, handler, option', CASES)
def test_a_finite_positive_value_reaches_the_command(before, handler, option, handled):
    assert main([*before, option, '7.5']) == 0
    assert getattr(handled[0], option.lstrip('-')) == 7.5
