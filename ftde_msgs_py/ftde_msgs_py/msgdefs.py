# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Full message-definition text of ROS 2 types, for MCAP schemas (encoding ``ros2msg``).

rosbag2 stores a type's ``.msg`` text followed, for each type it depends on, by a line
of 80 ``=``, a line ``MSG: pkg/Type`` and that type's text. The ``.msg`` files are read
from the installed packages' ``share/<pkg>/msg/`` under each ament prefix.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Dict, List

PRIMITIVES = {
    'bool',
    'byte',
    'char',
    'float32',
    'float64',
    'int8',
    'uint8',
    'int16',
    'uint16',
    'int32',
    'uint32',
    'int64',
    'uint64',
    'string',
    'wstring',
}
SEPARATOR = '=' * 80


class MessageDefinitionError(LookupError):
    """A message type's .msg file cannot be found."""


def _prefixes() -> List[Path]:
    prefixes = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    return prefixes + [Path(sys.prefix)]


def msg_file(type_name: str) -> Path:
    """Path of the ``.msg`` file of ``pkg/msg/Type`` (or ``pkg/Type``)."""
    package, _, name = _split(type_name)
    for prefix in _prefixes():
        candidate = prefix / 'share' / package / 'msg' / f'{name}.msg'
        if candidate.is_file():
            return candidate
    raise MessageDefinitionError(
        f'no {package}/msg/{name}.msg under {[str(p) for p in _prefixes()]}'
    )


def _split(type_name: str):
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], 'msg', parts[2]
    if len(parts) == 2:
        return parts[0], 'msg', parts[1]
    raise MessageDefinitionError(f'not a message type name: {type_name!r}')


def _dependencies(text: str, package: str) -> List[str]:
    found = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        tokens = line.split()
        if len(tokens) < 2 or '=' in line.replace('<=', ''):
            continue  # not a field, or a constant (NAME=value)
        base = tokens[0].split('[', 1)[0].split('<=', 1)[0]
        if base in PRIMITIVES:
            continue
        if '/' not in base:
            base = 'std_msgs/Header' if base == 'Header' else f'{package}/{base}'
        found.append(base)
    return found


def message_definition(type_name: str) -> str:
    """Return the rosbag2 ``ros2msg`` schema text of ``pkg/msg/Type`` and its dependencies."""
    package, _, name = _split(type_name)
    root = msg_file(type_name).read_text()
    parts = [root.rstrip('\n')]
    seen: Dict[str, bool] = {f'{package}/{name}': True}
    queue = _dependencies(root, package)
    while queue:
        dependency = queue.pop(0)
        if dependency in seen:
            continue
        seen[dependency] = True
        dep_package, _, dep_name = _split(dependency)
        text = msg_file(dependency).read_text()
        parts.append(f'{SEPARATOR}\nMSG: {dep_package}/{dep_name}\n{text.rstrip(chr(10))}')
        queue.extend(_dependencies(text, dep_package))
    return '\n'.join(parts) + '\n'
