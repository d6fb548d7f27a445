# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Topic names and QoS profiles are defined once, in ftde_msgs_py; everything else uses them."""

import ast
import re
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


#: characters a ROS name is made of: a product name next to one is part of another name
NAME_CHARACTERS = r'\w/~'


def topic_pattern(names):
    """Match any of ``names`` as a whole token: not inside a longer name (``/joint_states_x``)."""
    alternatives = '|'.join(re.escape(name) for name in sorted(names, key=len, reverse=True))
    return re.compile(rf'(?<![{NAME_CHARACTERS}])(?:{alternatives})(?![{NAME_CHARACTERS}])')


def docstrings(tree: ast.AST) -> set:
    """Return the string constants that are module, class or function docstrings."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0] if node.body else None
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                found.add(id(first.value))
    return found


def literal_topic_names(path: Path, names):
    """(line, name) of every one of ``names`` written in a string constant of ``path``.

    A string constant is a whole string, or a constant part of an f-string; a name counts as a
    whole token anywhere in it (``'topics:=["/joint_states"]'``), docstrings excepted.
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    pattern, skipped = topic_pattern(names), docstrings(tree)
    found = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and id(node) not in skipped
        ):
            found += [(node.lineno, match.group()) for match in pattern.finditer(node.value)]
    return sorted(found)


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


def test_the_check_finds_names_inside_strings_and_f_strings_as_whole_tokens(tmp_path):
    sample = tmp_path / 'test_node.py'
    sample.write_text(
        'args = [\'topics:=["/joint_states", "/clock"]\']\n'
        "remap = f'{ns}/effort_controller/commands:=/arm{ns}'\n"
        "log = f'reference.type is {kind}: ~/reference ignored'\n"
        "others = ['/joint_states_raw', '/arm/joint_states', 'x/clock', '~/states', 'a~/state']\n"
        "resolved = 'echo /controller/state'\n"
    )
    assert literal_topic_names(sample, product_topic_names()) == [
        (1, '/clock'),
        (1, '/joint_states'),
        (2, '/effort_controller/commands'),
        (3, '~/reference'),
        (5, '/controller/state'),
    ]


def test_the_check_lets_docstrings_name_topics(tmp_path):
    sample = tmp_path / 'node.py'
    sample.write_text(
        '"""Publishes /joint_states."""\n'
        'class Node:\n'
        '    """Subscribes to ~/reference."""\n'
        '    def run(self):\n'
        '        """Writes /clock."""\n'
        "        return 'not a docstring: /clock'\n"
        'async def go():\n'
        '    """Reads /diagnostics."""\n'
    )
    assert literal_topic_names(sample, product_topic_names()) == [(6, '/clock')]


#: the profiles ftde_msgs_py.qos defines
QOS_PROFILES = {name for name in vars(qos) if name.endswith('_QOS')}


def _copied(argument: ast.expr) -> ast.expr:
    """Return X of ``copy.copy(X)``, else the argument itself."""
    if (
        isinstance(argument, ast.Call)
        and ast.unparse(argument.func) == 'copy.copy'
        and len(argument.args) == 1
    ):
        return argument.args[0]
    return argument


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
            # a profile, or a choice between two (``STATE_QOS if lockstep else LIVE_STATE_QOS``)
            choices = (
                [argument.body, argument.orelse] if isinstance(argument, ast.IfExp) else [argument]
            )
            # or a copy of one (rclpy writes qos_overrides into the profile it is given)
            choices = [_copied(c) for c in choices]
            if not all(isinstance(c, ast.Name) and c.id in QOS_PROFILES for c in choices):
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
        'node.create_publisher(T, JOINT_STATES, STATE_QOS if a else LIVE_STATE_QOS)\n'
        'node.create_publisher(T, JOINT_STATES, STATE_QOS if a else 5)\n'
        'node.create_publisher(T, JOINT_STATES, copy.copy(STATE_QOS))\n'
        'node.create_publisher(T, JOINT_STATES, copy.copy(MY_QOS))\n'
    )
    assert qos_arguments_not_from_the_qos_module(sample) == [
        (1, '10'),
        (2, 'MY_QOS'),
        (5, 'STATE_QOS if a else 5'),
        (7, 'copy.copy(MY_QOS)'),
    ]
