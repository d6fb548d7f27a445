# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Documents generated from a schema: Markdown tables and commented ROS 2 parameter files.

Both are deterministic, so tests hold the committed files (docs/parameters.md,
config/*.yaml) equal to their rendering. A parameter file is::

    <header: free comment lines>
    <node>:
      ros__parameters:
        # <description> (<type>, <constraints>)
        <name>: <value>
        <group>:
          # ...

with the given values only, in schema order, nested by group.
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import yaml

from ..core.errors import ParameterError
from .schema import ParameterSpec, Schema, format_value

#: the width of generated files, as the repository's code
WIDTH = 100


# -- Markdown -----------------------------------------------------------------------------------
def _cell(text: str) -> str:
    """Escape text for a table cell (not code): ``|`` ends a cell, ``<`` may start HTML."""
    return text.replace('|', '\\|').replace('<', '\\<').replace('\n', ' ')


def _default_cell(spec: ParameterSpec) -> str:
    if spec.default is not None:
        return f'`{format_value(spec.default)}`'
    return '*required*' if spec.required else '*not set*'


def _default_in_cell(spec: ParameterSpec) -> str:
    """Return the default as a table cell shows it: code, in which only ``|`` is special."""
    return _default_cell(spec).replace('|', '\\|')


def render_markdown(schema: Schema, heading: str = '##') -> str:
    """Render ``schema`` as a Markdown section: a heading (the node name) and one table.

    Columns: parameter, type, default (*not set* for an optional one), read-only,
    constraints and description.
    """
    lines = [
        f'{heading} {schema.node}',
        '',
        '| Parameter | Type | Default | Read-only | Constraints | Description |',
        '| --- | --- | --- | --- | --- | --- |',
    ]
    for spec in schema:
        constraints = '; '.join(spec.constraints())
        default = _default_in_cell(spec)
        lines.append(
            f'| `{spec.name}` | {spec.type} | {default} | '
            f'{"yes" if spec.read_only else ""} | {_cell(constraints)} | '
            f'{_cell(spec.description)} |'
        )
    return '\n'.join(lines) + '\n'


def render_markdown_document(schemas: Iterable[Schema], preamble: str = '') -> str:
    """Render several schemas as one Markdown document: ``preamble``, then a section each."""
    sections = [render_markdown(schema) for schema in schemas]
    return (preamble.rstrip('\n') + '\n\n' if preamble else '') + '\n'.join(sections)


def _member(spec: ParameterSpec) -> str:
    """Return a group's parameter as the summary lists it: ``key: default`` (read-only)."""
    key = spec.name.partition('.')[2]
    if spec.default is not None:
        text = f'`{key}: {format_value(spec.default)}`'.replace('|', '\\|')
    else:
        text = f'`{key}` {_default_cell(spec)}'
    return text + (' (read-only)' if spec.read_only else '')


def render_markdown_summary(schema: Schema) -> str:
    """Render ``schema`` as a short Markdown table: names, types and defaults, no descriptions.

    One row per parameter outside a group; one row per group (the first part of a dotted
    name, ``ft.*``), at its first parameter's place, listing its parameters with their
    defaults (``key: default``). The descriptions stay in the full table
    (:func:`render_markdown`), so that the schema is still the only place they are written.
    """
    lines = [
        '| Parameter | Type | Default | Read-only |',
        '| --- | --- | --- | --- |',
    ]
    groups: Dict[str, List[ParameterSpec]] = {}
    order: List[Union[ParameterSpec, str]] = []
    for spec in schema:
        group, dot, _ = spec.name.partition('.')
        if not dot:
            order.append(spec)
            continue
        if group not in groups:
            groups[group] = []
            order.append(group)
        groups[group].append(spec)
    for item in order:
        if isinstance(item, str):
            members = ', '.join(_member(spec) for spec in groups[item])
            lines.append(f'| `{item}.*` | | {members} | |')
        else:
            read_only = 'yes' if item.read_only else ''
            lines.append(
                f'| `{item.name}` | {item.type} | {_default_in_cell(item)} | {read_only} |'
            )
    return '\n'.join(lines) + '\n'


#: the lines around the generated block of the README (:func:`update_readme`)
README_BEGIN = (
    '<!-- generated from the schema: python -m ftde_control.parameters.render README.md -->'
)
README_END = '<!-- end of generated table -->'


def readme_block(text: str) -> Tuple[int, int]:
    """Return where the generated block of ``text`` starts and ends (between the markers).

    Raises:
        ValueError: a marker is missing, or they are out of order.
    """
    begin = text.index(README_BEGIN) + len(README_BEGIN) + 1
    end = text.index(README_END, begin)
    return begin, end


def update_readme(text: str, schema: Schema) -> str:
    """Return ``text`` with its generated block replaced by ``schema``'s summary."""
    begin, end = readme_block(text)
    return text[:begin] + render_markdown_summary(schema) + text[end:]


# -- a node's --help ----------------------------------------------------------------------------
def render_help(schema: Schema, width: int = WIDTH) -> str:
    """Render ``schema`` as the parameter list of a node's ``--help``, one entry a parameter.

    Each entry is ``<name> (<type>, default <value> | not set | required[, read-only][;
    constraints])``, indented by 2 (its continuation lines by 4), and below it the description,
    indented by 6; all wrapped to ``width`` columns, in schema order. The list starts with a
    ``parameters (...)`` line saying how to set them.
    """
    lines = ['parameters (--ros-args -p NAME:=VALUE, or --params-file FILE):']
    for spec in schema:
        if spec.default is not None:
            default = f'default {format_value(spec.default)}'
        else:
            default = 'required' if spec.required else 'not set'
        details = ', '.join([spec.type, default] + (['read-only'] if spec.read_only else []))
        constraints = [c for c in spec.constraints() if c != 'required']
        if constraints:
            details += '; ' + '; '.join(constraints)
        lines += textwrap.wrap(
            f'{spec.name} ({details})',
            width,
            initial_indent=' ' * 2,
            subsequent_indent=' ' * 4,
            break_long_words=False,
            break_on_hyphens=False,
        )
        if spec.description:
            lines += textwrap.wrap(
                spec.description,
                width,
                initial_indent=' ' * 6,
                subsequent_indent=' ' * 6,
                break_long_words=False,
                break_on_hyphens=False,
            )
    return '\n'.join(lines) + '\n'


# -- parameter files ----------------------------------------------------------------------------
def _comment(spec: ParameterSpec, indent: str) -> str:
    details = ', '.join(
        [spec.type] + (['read-only'] if spec.read_only else []) + spec.constraints()
    )
    text = f'{spec.description} ({details})' if spec.description else f'({details})'
    return '\n'.join(
        textwrap.wrap(
            text,
            WIDTH,
            initial_indent=f'{indent}# ',
            subsequent_indent=f'{indent}# ',
            break_long_words=False,
            break_on_hyphens=False,
        )
    )


def _value_lines(key: str, value: Any, indent: str) -> str:
    flow = f'{indent}{key}: {format_value(value)}'
    if len(flow) <= WIDTH or not isinstance(value, list):
        return flow
    return '\n'.join([f'{indent}{key}:'] + [f'{indent}- {format_value(v)}' for v in value])


def render_parameter_file(schema: Schema, values: Mapping[str, Any], header: str = '') -> str:
    """Render ``values`` as a commented ROS 2 parameter file of ``schema``'s node.

    Args:
        schema: the node's schema (its top-level key is the file's node name).
        values: flat dotted names to values, validated and converted through the schema (an
            int given for a double is written ``500.0``); only these are written, with a
            ``# description (type, constraints)`` comment above each.
        header: free text put first (comment lines, as a licence header and a note).

    Raises:
        ParameterError: a value the schema refuses (unknown, of the wrong type, invalid).
    """
    checked = schema.validate(values, require=False)
    lines = [header.rstrip('\n')] if header else []
    lines += [f'{schema.node}:', '  ros__parameters:']
    opened: Tuple[str, ...] = ()
    for spec in schema:
        if spec.name not in values or values[spec.name] is None:
            continue
        *groups, key = spec.name.split('.')
        common = 0
        while common < min(len(opened), len(groups)) and opened[common] == groups[common]:
            common += 1
        for depth in range(common, len(groups)):
            lines.append(f'{"  " * (depth + 2)}{groups[depth]}:')
        opened = tuple(groups)
        indent = '  ' * (len(groups) + 2)
        lines.append(_comment(spec, indent))
        lines.append(_value_lines(key, checked[spec.name], indent))
    return '\n'.join(lines) + '\n'


def split_header(text: str) -> Tuple[str, str]:
    """Split a file into its leading comment block (the free header) and the rest."""
    lines = text.splitlines(keepends=True)
    count = 0
    while count < len(lines) and lines[count].startswith('#'):
        count += 1
    return ''.join(lines[:count]), ''.join(lines[count:])


def _flatten(tree: Mapping[str, Any], prefix: str = '') -> Dict[str, Any]:
    flat: Dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def read_parameter_file(path: Union[str, Path], node: str) -> Dict[str, Any]:
    """Read the flat parameters (``a.b: value``) of ``node`` from a ROS 2 parameter file.

    Raises:
        ParameterError: the file is not YAML or has no ``<node>: ros__parameters:`` section.
    """
    try:
        content = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as error:
        raise ParameterError(f'{path}: not valid YAML: {error}') from error
    try:
        tree = content[node]['ros__parameters']
    except (TypeError, KeyError) as error:
        raise ParameterError(f'{path}: expected {node}: ros__parameters: ...') from error
    if not isinstance(tree, dict):
        raise ParameterError(f'{path}: {node}: ros__parameters: is not a mapping')
    return _flatten(tree)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Rewrite the README's generated block from the controller's schema.

    ``python -m ftde_control.parameters.render README.md``; the full tables of every node are
    ``python -m ftde_control.parameters markdown ...`` (docs/parameters.md).
    """
    import sys

    from . import node_schema

    paths = list(sys.argv[1:] if argv is None else argv)
    if len(paths) != 1:
        print('usage: python -m ftde_control.parameters.render README.md', file=sys.stderr)
        return 2
    path = Path(paths[0])
    try:
        path.write_text(update_readme(path.read_text(), node_schema('controller')))
    except (OSError, ValueError) as error:
        print(f'{path}: {error}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
