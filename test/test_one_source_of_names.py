# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Topic names and QoS profiles are defined once, in ftde_msgs_py; everything else uses them."""

import ast
from pathlib import Path

from ftde_msgs_py import qos, topics

REPO = Path(__file__).resolve().parents[1]
SOURCE_ROOTS = ('ftde_msgs_py', 'ftde_control', 'ftde_sim', 'test', 'benchmarks')
DEFINITION = REPO / 'ftde_msgs_py' / 'ftde_msgs_py' / 'topics.py'
#: this file spells names out on purpose: they are the check's own test data
EXEMPT = (DEFINITION, Path(__file__).resolve())


def product_topic_names():
    names = {
        value for key, value in vars(topics).items() if key.isupper() and isinstance(value, str)
    }
    names -= {topics.CONTROLLER_NODE, topics.ARM_SIM_NODE}
    return names | set(topics.MESSAGE_TYPES)


def literal_topic_names(path: Path, names):
    """(line, text) of every string constant in ``path`` that is one of ``names``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in names:
            found.append((node.lineno, node.value))
    return found


def python_files():
    for root in SOURCE_ROOTS:
        for path in sorted((REPO / root).rglob('*.py')):
            if path not in EXEMPT and not {'build', 'install', 'log'} & set(path.parts):
                yield path


def test_the_names_are_all_known():
    names = product_topic_names()
    assert {'/joint_states', '/effort_controller/commands', '/controller/state', '~/state'} <= names


def test_no_topic_literal_outside_the_topics_module():
    names = product_topic_names()
    offenders = [
        f'{path.relative_to(REPO)}:{line}: {text!r}'
        for path in python_files()
        for line, text in literal_topic_names(path, names)
    ]
    assert not offenders, 'use ftde_msgs_py.topics instead of:\n' + '\n'.join(offenders)


def test_the_check_finds_a_literal(tmp_path):
    sample = tmp_path / 'node.py'
    sample.write_text("pub = node.create_publisher(T, '/joint_states', 10)\n")
    assert literal_topic_names(sample, product_topic_names()) == [(1, '/joint_states')]


#: the profiles ftde_msgs_py.qos defines
QOS_PROFILES = {name for name in vars(qos) if name.endswith('_QOS')}


def qos_arguments_not_from_the_qos_module(path: Path):
    """(line, text) of create_publisher/create_subscription calls whose QoS is not a named profile.

    The QoS is the third positional argument of ``create_publisher`` and the fourth of
    ``create_subscription`` (or ``qos_profile=``); it must be one of the profiles of
    ``ftde_msgs_py.qos``, not a depth or a profile built on the spot.
    """
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)):
            continue
        position = {'create_publisher': 2, 'create_subscription': 3}.get(node.func.attr)
        if position is None:
            continue
        given = [k.value for k in node.keywords if k.arg == 'qos_profile']
        if len(node.args) > position:
            given.append(node.args[position])
        for argument in given:
            if not (isinstance(argument, ast.Name) and argument.id in QOS_PROFILES):
                found.append((node.lineno, ast.unparse(argument)))
    return found


def test_nodes_take_their_qos_profiles_from_ftde_msgs_py():
    offenders = [
        f'{path.relative_to(REPO)}:{line}: {text}'
        for root in ('ftde_control', 'ftde_sim')
        for path in sorted((REPO / root / root).rglob('*.py'))
        for line, text in qos_arguments_not_from_the_qos_module(path)
    ]
    assert not offenders, 'use a profile of ftde_msgs_py.qos instead of:\n' + '\n'.join(offenders)


def test_the_qos_check_finds_a_depth(tmp_path):
    sample = tmp_path / 'node.py'
    sample.write_text(
        'node.create_subscription(T, JOINT_STATES, callback, 10)\n'
        'node.create_publisher(T, JOINT_STATES, MY_QOS)\n'
        'node.create_publisher(T, JOINT_STATES, STATE_QOS)\n'
    )
    assert qos_arguments_not_from_the_qos_module(sample) == [(1, '10'), (2, 'MY_QOS')]
