# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Declarative, typed node parameters: the schema format, its loader and value validation.

Pure Python (no rclpy). A schema file describes one node's parameters, in the spirit of
generate_parameter_library (ros2_controllers' parameter YAML). Its one top-level key is the
node name; below it, nested mappings are groups (the dotted prefixes of ROS 2 parameter
names) and a mapping whose ``type`` is a string is a parameter (a leaf; a group may hold a
parameter named ``type``, as ``reference.type``)::

    controller:
      rate_hz:
        type: double
        default_value: 1000.0
        read_only: true
        description: control rate, Hz
        validation:
          gt: [0.0]
          lt_eq: [20000.0]
      ft:
        l1:                        # the parameter ft.l1
          type: double_array
          default_value: [20.0]
          description: L1 diagonal
          validation:
            per_joint: [joints]
            gt: [0.0]

Leaf keys:

``type`` (required)
    ``bool``, ``int``, ``double``, ``string``, or ``bool_array``, ``int_array``,
    ``double_array``, ``string_array``. Values are checked strictly, with one coercion: an
    integer given for a double (YAML's ``500``) is the float ``500.0``, also inside arrays.
``default_value``
    The value when none is given; it must pass the parameter's own validation. Without one
    the parameter is *optional*: not set, it is declared with its type only and reads as
    ``None``, which is how the user of the value spells "the library default" or "none"
    (no sentinel values). An empty array is not a default (ROS 2 cannot declare one): leave
    the default out instead.
``required``
    ``true`` for a parameter without a default that must be given (an error names it if
    not). Unlike generate_parameter_library, a missing default alone means optional.
``description``
    One line of text, shown by ``ros2 param describe`` and in the generated docs.
``read_only``
    ``true``: set at start-up only (ROS refuses runtime changes).
``validation``
    A mapping of validator name to its list of arguments, as generate_parameter_library
    spells them (``gt_eq: [0]``, ``one_of: [[a, b]]``, ``unique: []`` or ``unique: null``;
    a trailing ``<>`` on the name, as older versions wrote it, is accepted).

Validators (bounds apply to each element of a numeric array):

=====================  ================  =====================================================
name                   arguments         the value must
=====================  ================  =====================================================
``gt``, ``gt_eq``      ``[bound]``       be > (>=) bound (int, double and their arrays)
``lt``, ``lt_eq``      ``[bound]``       be < (<=) bound
``bounds``             ``[low, high]``   lie in [low, high], ends included
``one_of``             ``[[v1, v2]]``    be one of the values (bool excluded)
``fixed_size``         ``[length]``      have exactly this many elements (characters)
``not_empty``          ``[]``            have at least one element (character)
``unique``             ``[]``            have no repeated element (arrays)
``element_not_empty``  ``[]``            have no empty string element (string_array)
``size_of``            ``[name]``        have as many elements as the string_array ``name``
``per_joint``          ``[name]``        have 1 element (for every joint) or one per element
                                         of ``name`` (the joint names)
``per_joint_matrix``   ``[name]``        have n (a diagonal) or n·n (row-major) elements,
                                         n the length of ``name``
=====================  ================  =====================================================

The last three read another parameter of the same schema (a ``string_array``), so they are
checked on the whole set of values: :meth:`Schema.validate` takes every value at once.

Errors: a malformed schema raises :class:`SchemaError`; a value of the wrong type
:class:`ParameterTypeError`, an invalid or missing one :class:`ParameterValueError` (both
name the full dotted parameter, its type and the value), an unknown name
:class:`UnknownParameterError`. All derive from
:class:`ftde_control.core.errors.ParameterError`.

This module reads the format (:func:`parse_schema`, :func:`load_schema`); the rest is in
:mod:`.values` (the types, the conversion of values, the errors), :mod:`.validators` (the
validators above) and :mod:`.spec` (:class:`ParameterSpec`, :class:`Schema` and its
validation of values). Every name is imported from here as well, as before the split.
"""

from __future__ import annotations

import numbers
import re
from dataclasses import replace
from pathlib import Path
from typing import Any, Dict, Mapping, Union

import yaml

from .spec import ParameterSpec, Schema
from .validators import RULES, Validator
from .values import (
    SCALAR_TYPES,
    TYPES,
    ParameterTypeError,
    ParameterValueError,
    SchemaError,
    UnknownParameterError,
    _convert_scalar,
    format_value,
)

LEAF_KEYS = ('type', 'default_value', 'required', 'description', 'read_only', 'validation')
_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*\Z')


def _schema_error(source: str, name: str, message: str) -> SchemaError:
    return SchemaError(f'{source}: {name}: {message}')


def _validator(source: str, spec_name: str, kind: str, key: Any, raw: Any) -> Validator:
    if not isinstance(key, str):
        raise _schema_error(source, spec_name, f'validator names are strings, got {key!r}')
    name = key.removesuffix('<>')
    rule = RULES.get(name)
    if rule is None:
        raise _schema_error(
            source, spec_name, f'unknown validator {key!r}; known: {", ".join(RULES)}'
        )
    if kind not in rule.types:
        raise _schema_error(
            source, spec_name, f'validator {name} applies to {", ".join(rule.types)}, not {kind}'
        )
    args = [] if raw is None else raw
    if not isinstance(args, list):
        raise _schema_error(
            source,
            spec_name,
            f'validator {name} takes a list of arguments (e.g. {name}: [...]), got {raw!r}',
        )
    if len(args) != len(rule.arguments):
        raise _schema_error(
            source,
            spec_name,
            f'validator {name} takes {len(rule.arguments)} argument(s) '
            f'({", ".join(rule.arguments) or "none"}), got {len(args)}: {args!r}',
        )
    for argument, value in zip(rule.arguments, args):
        ok = {
            'number': isinstance(value, numbers.Real) and not isinstance(value, bool),
            'length': isinstance(value, int) and not isinstance(value, bool) and value >= 0,
            'values': isinstance(value, list) and len(value) > 0,
            'parameter': isinstance(value, str),
        }[argument]
        if not ok:
            raise _schema_error(
                source, spec_name, f'validator {name}: {value!r} is not a valid {argument}'
            )
    if rule.arguments == ('values',):
        try:  # one_of's values are values of the parameter's type
            args = [[_convert_scalar(kind, v) for v in args[0]]]
        except TypeError:
            raise _schema_error(
                source, spec_name, f'one_of: every value must be a {kind}, got {args[0]!r}'
            ) from None
    return Validator(name, tuple(args))


def _leaf(source: str, name: str, node: Mapping[str, Any]) -> ParameterSpec:
    extra = [key for key in node if key not in LEAF_KEYS]
    if extra:
        raise _schema_error(
            source, name, f'unknown key(s) {extra}; a parameter has {", ".join(LEAF_KEYS)}'
        )
    kind = node['type']
    if kind not in TYPES:
        raise _schema_error(source, name, f'type must be one of {", ".join(TYPES)}, got {kind!r}')
    for key in ('required', 'read_only'):
        if not isinstance(node.get(key, False), bool):
            raise _schema_error(source, name, f'{key} must be true or false, got {node[key]!r}')
    description = node.get('description', '')
    if not isinstance(description, str):
        raise _schema_error(source, name, f'description must be a string, got {description!r}')
    validation = node.get('validation') or {}
    if not isinstance(validation, dict):
        raise _schema_error(
            source,
            name,
            f'validation must be a mapping of validator to arguments, got {validation!r}',
        )
    validators = tuple(_validator(source, name, kind, k, v) for k, v in validation.items())
    spec = ParameterSpec(
        name,
        kind,
        None,
        node.get('required', False),
        description.strip(),
        node.get('read_only', False),
        validators,
    )
    if 'default_value' in node:
        if spec.required:
            raise _schema_error(source, name, 'a required parameter has no default_value')
        raw = node['default_value']
        if raw is None or (spec.is_array and isinstance(raw, list) and not raw):
            raise _schema_error(
                source,
                name,
                f'default_value {format_value(raw)} is no value: leave the default out '
                '(the parameter is then optional)',
            )
        try:
            default = spec.convert(raw)
        except ParameterTypeError as error:
            raise _schema_error(source, name, f'default_value: {error}') from None
        spec = replace(spec, default=default)
    return spec


def _walk(source: str, group: Mapping[str, Any], prefix: str, out: Dict[str, ParameterSpec]):
    for key, node in group.items():
        name = f'{prefix}{key}'
        if not isinstance(key, str) or not _NAME.match(key):
            raise _schema_error(
                source, name, 'names are letters, digits and _, starting with a letter'
            )
        if not isinstance(node, dict) or not node:
            raise _schema_error(
                source,
                name,
                f'expected a parameter (a mapping with a type) or a group, got {node!r}',
            )
        if isinstance(node.get('type'), str):  # a group may hold a parameter named type
            out[name] = _leaf(source, name, node)
        else:
            _walk(source, node, f'{name}.', out)


def parse_schema(content: Any, source: str = '<schema>') -> Schema:
    """Build the schema of already-parsed YAML content; see the module docstring.

    Raises:
        SchemaError: the content is not a valid schema; the message names the parameter.
    """
    if not isinstance(content, dict) or len(content) != 1:
        raise SchemaError(f'{source}: a schema has one top-level key, the node name')
    ((node, tree),) = content.items()
    if not isinstance(node, str) or not _NAME.match(node) or not isinstance(tree, dict):
        raise SchemaError(f'{source}: expected <node name>: <parameters and groups>')
    parameters: Dict[str, ParameterSpec] = {}
    _walk(source, tree, '', parameters)
    for spec in parameters.values():
        for validator in spec.validation:
            if RULES[validator.name].arguments == ('parameter',):
                other = parameters.get(validator.args[0])
                if other is None or other.type != 'string_array':
                    raise _schema_error(
                        source,
                        spec.name,
                        f'{validator.name} names {validator.args[0]!r}, which is not a '
                        'string_array parameter of this schema',
                    )
    schema = Schema(node, parameters, source)
    try:
        schema.validate({}, require=False)
    except ParameterValueError as error:
        raise SchemaError(f'{source}: a default_value fails its validation: {error}') from None
    return schema


def load_schema(path: Union[str, Path]) -> Schema:
    """Load the schema file at ``path``.

    Raises:
        SchemaError: the file is not YAML or not a valid schema.
    """
    path = Path(path)
    try:
        content = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise SchemaError(f'{path}: not valid YAML: {error}') from error
    return parse_schema(content, str(path))


__all__ = [
    'LEAF_KEYS',
    'RULES',
    'SCALAR_TYPES',
    'TYPES',
    'ParameterSpec',
    'ParameterTypeError',
    'ParameterValueError',
    'Schema',
    'SchemaError',
    'UnknownParameterError',
    'Validator',
    'format_value',
    'load_schema',
    'parse_schema',
]
