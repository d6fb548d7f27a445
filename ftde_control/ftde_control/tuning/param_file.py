# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Write one parameter, ``inertia_bar``, into a controller parameter file; the rest stays.

A file the schema renderer wrote (``python -m ftde_control.parameters config``, ``ftde setup``)
is rendered again with the new value, so that its header and comments stay; any other file has
its ``inertia_bar:`` entry rewritten in place (a flow list on one line, or a block list), or
the entry is added under ``ros__parameters:``. Either way the file is read back and must hold
the new value and every other value unchanged, or nothing is written. The old file is kept as
``FILE.bak``. Pure Python (no rclpy).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Dict, List, Sequence

import yaml

from ..core.errors import ParameterError
from ..parameters import (
    node_schema,
    read_parameter_file,
    render_parameter_file,
    split_header,
)
from ..parameters.values import format_value

NODE = 'controller'
KEY = 'inertia_bar'


def _rounded(values: Sequence[float]) -> List[float]:
    """Values with 6 significant digits (what a file needs; they are read back exactly)."""
    out = []
    for value in values:
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f'{KEY}: {value} is not finite', fields=(KEY,))
        out.append(float(f'{value:.6g}'))
    return out


def _rewrite_line(text: str, values: List[float]) -> str:
    """Rewrite (or add) the ``inertia_bar`` entry of ``controller: ros__parameters:``."""
    lines = text.splitlines(keepends=True)
    flow = format_value(values)
    # where ros__parameters' entries start, and their indent
    section = next(
        (i for i, line in enumerate(lines) if re.match(r'^\s+ros__parameters:\s*(#.*)?$', line)),
        None,
    )
    if section is None:
        raise ParameterError(f'no ros__parameters: section to put {KEY} in', fields=(KEY,))
    indent = None
    for line in lines[section + 1 :]:
        if line.strip() and not line.lstrip().startswith('#'):
            indent = len(line) - len(line.lstrip())
            break
    if indent is None:
        indent = len(lines[section]) - len(lines[section].lstrip()) + 2
    pattern = re.compile(rf'^ {{{indent}}}{KEY}:(.*)$')
    for i, line in enumerate(lines[section + 1 :], start=section + 1):
        match = pattern.match(line.rstrip('\n'))
        if match is None:
            continue
        end = i + 1
        if not match.group(1).strip():  # a block list: its "- value" lines follow
            while end < len(lines) and re.match(rf'^ {{{indent},}}- ', lines[end]):
                end += 1
        newline = '\n' if line.endswith('\n') else ''
        lines[i:end] = [f'{" " * indent}{KEY}: {flow}{newline}']
        return ''.join(lines)
    lines.insert(section + 1, f'{" " * indent}{KEY}: {flow}\n')
    return ''.join(lines)


def updated_text(text: str, values: Sequence[float]) -> str:
    """Return the parameter file ``text`` with ``inertia_bar`` set to ``values`` (kg·m²).

    Raises:
        ParameterError: the file has no ``controller: ros__parameters:`` section, the new
            value is refused by the schema, or the rewrite would change anything else.
    """
    new = _rounded(values)
    schema = node_schema(NODE)
    before = _read_text(text)
    header, _ = split_header(text)
    try:
        rendered = render_parameter_file(schema, before, header) == text
    except ParameterError:
        rendered = False  # values the schema refuses: the file is not the renderer's
    if rendered:
        out = render_parameter_file(schema, {**before, KEY: new}, header)
    else:
        out = _rewrite_line(text, new)
    after = _read_text(out)
    expected = {**before, KEY: new}
    if after != expected:
        changed = sorted(k for k in set(after) | set(expected) if after.get(k) != expected.get(k))
        raise ParameterError(
            f'rewriting {KEY} would change {", ".join(changed)}: edit the file by hand',
            fields=(KEY,),
        )
    return out


def _read_text(text: str) -> Dict[str, Any]:
    try:
        content = yaml.safe_load(text)
        tree = content[NODE]['ros__parameters']
    except (yaml.YAMLError, TypeError, KeyError) as error:
        raise ParameterError(f'expected {NODE}: ros__parameters: ... ({error})') from error
    if not isinstance(tree, dict):
        raise ParameterError(f'{NODE}: ros__parameters: is not a mapping')
    flat: Dict[str, Any] = {}

    def walk(node: Dict[str, Any], prefix: str) -> None:
        for key, value in node.items():
            if isinstance(value, dict):
                walk(value, f'{prefix}{key}.')
            else:
                flat[f'{prefix}{key}'] = value

    walk(tree, '')
    return flat


def write_inertia_bar(path: Path, values: Sequence[float]) -> Path:
    """Set ``inertia_bar`` in the file at ``path``; the old file goes to ``path.bak``.

    Returns:
        The backup's path.

    Raises:
        ParameterError: see :func:`updated_text` (nothing is written then).
        OSError: the file cannot be read or written.
    """
    path = Path(path)
    text = path.read_text()
    out = updated_text(text, values)
    backup = path.with_name(path.name + '.bak')
    backup.write_text(text)
    temporary = path.with_name(path.name + '.tmp')
    temporary.write_text(out)
    temporary.replace(path)
    read_parameter_file(path, NODE)  # readable as the controller reads it
    return backup


__all__ = ['updated_text', 'write_inertia_bar']
