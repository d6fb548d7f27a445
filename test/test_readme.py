# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The README is the user's guide: its example runs as printed, and what it names exists.

Its Python example runs and gives what its comments say; it is short and has no lab notes
(no commit ids); its links lead to files and headings that exist; every test its safety table
names exists in the file it names; the parameters it explains are the schemas' parameters.
"""

import ast
import math
import re
import unicodedata
from pathlib import Path

import numpy as np

from ftde_control.parameters import node_schema
from ftde_sim.parameters import arm_sim_schema, driver_arm_schema

REPO = Path(__file__).resolve().parents[1]
README = REPO / 'README.md'
#: the user's guide, not a lab notebook (issue 22: at most about 350 lines)
MAX_LINES = 350
#: the parameters the README's prose explains (the ROS, safety and bag sections): each must be
#: a parameter of one of the nodes' schemas, so that a rename there shows here
PARAMETERS_THE_README_EXPLAINS = (
    'allow_unlimited_effort',
    'change_blend_time',
    'command_delay',
    'effort_limits',
    'effort_mismatch_timeout',
    'feedback_timeout',
    'max_joint_speed',
    'max_torque_rate',
    'position_limits.lower',
    'reference.type',
    'start_blend_time',
    'state_decimation',
    'stop_hold_time',
    'tde.inertia',
    'tde.inertia_scale',
    'thread_priority',
    'use_measured_effort',
    'command_timeout',  # driver_arm's
    'max_bag_duration',  # the recorder's
    'max_bag_size',
    'start_offset',  # the player's
)
#: the safety table must keep at least this many guarantees, each with a test
MIN_GUARANTEES = 12


def _text():
    return README.read_text()


def test_library_example_runs_and_returns_a_finite_torque():
    blocks = re.findall(r'```python\n(.*?)```', _text(), flags=re.DOTALL)
    assert blocks, 'the README lost its Python example'
    namespace = {}
    exec(compile(blocks[0], str(README), 'exec'), namespace)  # noqa: S102 - our own README
    tau = namespace['tau']
    assert tau.shape == (2,) and np.all(np.isfinite(tau))
    # from rest at 0.2 rad with the reference at 0 moving at 2π rad/s, the law pushes forward hard
    assert np.all(tau > 100.0) and namespace['dq_d'][0] == math.tau


def test_the_two_commands_come_first():
    text = _text()
    first_block = re.search(r'```(\w*)\n(.*?)```', text, flags=re.DOTALL)
    assert first_block and first_block.group(1) == 'sh'
    commands = [line.split('#')[0].strip() for line in first_block.group(2).splitlines()]
    assert commands == ['make demo', 'make test']
    # and nothing but the title before them
    assert text[: first_block.start()].strip().startswith('# ')
    assert text[: first_block.start()].strip().count('\n') == 0


def test_it_is_short_and_carries_no_lab_notes():
    text = _text()
    assert len(text.splitlines()) <= MAX_LINES, len(text.splitlines())
    # a commit id: 7 to 40 hex digits with a letter and a digit among them, as a word
    hashes = [
        word
        for word in re.findall(r'(?<![\w.-])[0-9a-f]{7,40}(?![\w.-])', text)
        if re.search('[a-f]', word) and re.search('[0-9]', word)
    ]
    assert not hashes, f'commit ids belong in CHANGELOG.md or docs/benchmarks.md: {hashes}'
    for note in ('before the fix', 'test-under-load passed', 'at commit'):
        assert note not in text, note


def _slug(heading: str) -> str:
    """Return GitHub's anchor of a Markdown heading."""
    kept = ''.join(
        c for c in heading.strip().lower() if c in ' -_' or unicodedata.category(c)[0] in 'LMN'
    )
    return kept.replace(' ', '-')


def _anchors(path: Path):
    return {
        _slug(line.lstrip('#'))
        for line in path.read_text().splitlines()
        if re.match(r'#{1,6} ', line)
    }


def test_the_slug_is_githubs():
    assert (
        _slug(' Restarts of a realtime arm, 2026-12-16') == 'restarts-of-a-realtime-arm-2026-12-16'
    )
    assert _slug(' Choosing M̄: `ftde check-mbar`') == 'choosing-m̄-ftde-check-mbar'


def test_every_link_leads_to_a_file_and_heading_that_exist():
    links = re.findall(r'\]\(([^)\s]+)\)', _text())
    assert len(links) >= 10, links
    for link in links:
        if re.match(r'[a-z]+://', link):
            continue
        target, _, anchor = link.partition('#')
        path = README.parent / target if target else README
        assert path.exists(), link
        if anchor:
            assert anchor in _anchors(path), (link, sorted(_anchors(path)))
    for needed in ('docs/real_arm.md', 'docs/parameters.md', 'docs/benchmarks.md', 'CHANGELOG.md'):
        assert f']({needed}' in _text(), needed


def _section(text: str, title: str) -> str:
    start = text.index(f'\n## {title}\n')
    end = text.find('\n## ', start + 1)
    return text[start : end if end >= 0 else len(text)]


def test_every_safety_guarantee_names_tests_that_exist():
    safety = _section(_text(), 'Safety')
    rows = [line for line in safety.splitlines() if line.startswith('| ') and '::' in line]
    assert len(rows) >= MIN_GUARANTEES, rows
    for row in rows:
        guarantee, held_by = [cell.strip() for cell in row.strip('|').split(' | ')]
        tests = re.findall(r'`([\w/.]+\.py)::(test_\w+)`', held_by)
        assert guarantee and tests, row
        for path, name in tests:
            file = REPO / path
            assert file.is_file(), f'{path} (moved? update the README safety table)'
            defined = {
                node.name
                for node in ast.walk(ast.parse(file.read_text()))
                if isinstance(node, ast.FunctionDef)
            }
            assert name in defined, f'{path}::{name} (moved or renamed? update the README)'


def test_the_parameters_it_explains_are_the_nodes_parameters():
    schemas = [
        node_schema('controller'),
        node_schema('recorder'),
        node_schema('player'),
        arm_sim_schema(),
        driver_arm_schema(),
    ]
    names = {spec.name for schema in schemas for spec in schema}
    text = _text()
    for name in PARAMETERS_THE_README_EXPLAINS:
        assert name in names, f'{name}: no such parameter (renamed? update the README)'
        shown = name.removesuffix('.lower')  # position_limits is explained as a whole
        assert f'`{shown}' in text, name
