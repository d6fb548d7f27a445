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
"""

from __future__ import annotations

import array
import difflib
import numbers
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Tuple, Union

import yaml

from ..core.errors import ParameterError

SCALAR_TYPES = ('bool', 'int', 'double', 'string')
TYPES = SCALAR_TYPES + tuple(f'{t}_array' for t in SCALAR_TYPES)
LEAF_KEYS = ('type', 'default_value', 'required', 'description', 'read_only', 'validation')
_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*\Z')


class SchemaError(ParameterError):
    """A schema file is malformed: the message names the file and the parameter."""


class UnknownParameterError(ParameterError):
    """A value was given for a name the schema does not have."""


class ParameterValueError(ParameterError):
    """A value is invalid or missing; names the parameter, its type and the value.

    Attributes:
        name: the full dotted parameter name.
        expected: its schema type (``double``, ``string_array``, ...).
        value: the value given (``None``: not set).
        reason: what is wrong, without the name (``is required and not set`` for ``None``).
    """

    def __init__(self, name: str, expected: str, value: Any, reason: str) -> None:
        super().__init__(
            f'parameter {name!r} ({expected}) {reason}'
            if value is None
            else f'parameter {name!r} ({expected}) = {value!r}: {reason}'
        )
        self.name, self.expected, self.value, self.reason = name, expected, value, reason


class ParameterTypeError(ParameterValueError, TypeError):
    """A value is not of the parameter's type (and not an integer given for a double)."""

    def __init__(self, name: str, expected: str, value: Any, detail: str = '') -> None:
        got = detail or f'got {_kind(value)}'
        ParameterError.__init__(
            self, f'parameter {name!r} expects {_article(expected)} {expected}, {got}: {value!r}'
        )
        self.name, self.expected, self.value, self.reason = name, expected, value, got


def _article(word: str) -> str:
    return 'an' if word[0] in 'aeiou' else 'a'


def _kind(value: Any) -> str:
    """Name the type of ``value`` in the schema's words (``a double``)."""
    if isinstance(value, bool):
        return 'a bool'
    if isinstance(value, numbers.Integral):
        return 'an int'
    if isinstance(value, numbers.Real):
        return 'a double'
    if isinstance(value, str):
        return 'a string'
    if isinstance(value, (list, tuple, array.array)):
        return 'an array'
    if isinstance(value, dict):
        return 'a mapping'
    return f'a {type(value).__name__}'


def _convert_scalar(kind: str, value: Any) -> Any:
    """``value`` as a ``kind`` scalar, or raise TypeError."""
    if kind == 'bool' and isinstance(value, bool):
        return value
    if kind == 'int' and isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if kind == 'double' and isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    if kind == 'string' and isinstance(value, str):
        return value
    raise TypeError(kind)


def format_value(value: Any) -> str:
    """``value`` as YAML writes it in flow style (``1000.0``, ``[joint1, joint2]``, ``''``)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 30, allow_unicode=True)
    return text.removesuffix('\n...\n').strip()


# -- validators ---------------------------------------------------------------------------------
_NUMERIC = ('int', 'double', 'int_array', 'double_array')
_ARRAYS = tuple(f'{t}_array' for t in SCALAR_TYPES)
_SIZED = _ARRAYS + ('string',)


@dataclass(frozen=True)
class _Rule:
    """How one validator is checked and described."""

    arguments: Tuple[str, ...]  # kinds: 'number', 'length', 'values', 'parameter'
    types: Tuple[str, ...]
    #: (value, arguments, all values) -> whether the value passes
    test: Callable[[Any, Tuple[Any, ...], Mapping[str, Any]], bool]
    #: (arguments, whether the parameter is an array) -> the constraint as text
    text: Callable[[Tuple[Any, ...], bool], str]


def _each(compare: Callable[..., bool]) -> Callable[..., bool]:
    def test(value, args, _values):
        items = value if isinstance(value, list) else [value]
        return all(compare(item, *args) for item in items)

    return test


def _bound_text(symbol: str) -> Callable[[Tuple[Any, ...], bool], str]:
    return lambda args, is_array: (
        ('each ' if is_array else '') + f'{symbol} {format_value(args[0])}'
    )


def _joint_count(args, values) -> Optional[int]:
    joints = values.get(args[0])
    return None if joints is None else len(joints)


def _sizes_test(sizes: Callable[[int], Tuple[int, ...]]) -> Callable[..., bool]:
    def test(value, args, values):
        n = _joint_count(args, values)
        return n is None or len(value) in sizes(n)

    return test


RULES: Dict[str, _Rule] = {
    'gt': _Rule(('number',), _NUMERIC, _each(lambda x, a: x > a), _bound_text('>')),
    'gt_eq': _Rule(('number',), _NUMERIC, _each(lambda x, a: x >= a), _bound_text('>=')),
    'lt': _Rule(('number',), _NUMERIC, _each(lambda x, a: x < a), _bound_text('<')),
    'lt_eq': _Rule(('number',), _NUMERIC, _each(lambda x, a: x <= a), _bound_text('<=')),
    'bounds': _Rule(
        ('number', 'number'),
        _NUMERIC,
        _each(lambda x, low, high: low <= x <= high),
        lambda args, is_array: (
            ('each ' if is_array else '') + f'in [{format_value(args[0])}, {format_value(args[1])}]'
        ),
    ),
    'one_of': _Rule(
        ('values',),
        ('int', 'double', 'string'),
        lambda value, args, _values: value in args[0],
        lambda args, _is_array: 'one of ' + ' | '.join(format_value(v) for v in args[0]),
    ),
    'fixed_size': _Rule(
        ('length',),
        _SIZED,
        lambda value, args, _values: len(value) == args[0],
        lambda args, is_array: f'{args[0]} ' + ('values' if is_array else 'characters'),
    ),
    'not_empty': _Rule(
        (), _SIZED, lambda value, _args, _values: len(value) > 0, lambda *_: 'not empty'
    ),
    'unique': _Rule(
        (),
        _ARRAYS,
        lambda value, _args, _values: len(set(value)) == len(value),
        lambda *_: 'unique',
    ),
    'element_not_empty': _Rule(
        (),
        ('string_array',),
        lambda value, _args, _values: all(value),
        lambda *_: 'no empty element',
    ),
    'size_of': _Rule(
        ('parameter',),
        _ARRAYS,
        _sizes_test(lambda n: (n,)),
        lambda args, _is_array: f'len({args[0]}) values',
    ),
    'per_joint': _Rule(
        ('parameter',),
        _ARRAYS,
        _sizes_test(lambda n: (1, n)),
        lambda args, _is_array: f'1 or len({args[0]}) values',
    ),
    'per_joint_matrix': _Rule(
        ('parameter',),
        _ARRAYS,
        _sizes_test(lambda n: (n, n * n)),
        lambda args, _is_array: f'len({args[0]}) or len({args[0]})^2 values',
    ),
}


def _failure(name: str, args: Tuple[Any, ...], value: Any, values: Mapping[str, Any]) -> str:
    """Why ``value`` fails validator ``name``, as the end of an error message."""
    rule = RULES[name]
    expected = rule.text(args, isinstance(value, list))
    if rule.arguments == ('parameter',):
        return (
            f'must have {expected}, has {len(value)} '
            f'({args[0]} has {_joint_count(args, values)} names)'
        )
    if name in ('fixed_size', 'not_empty'):
        return f'must have {expected}, has {len(value)}' if name == 'fixed_size' else 'is empty'
    if name == 'unique':
        repeated = sorted({v for v in value if value.count(v) > 1}, key=str)
        return f'must be unique; repeated: {", ".join(format_value(v) for v in repeated)}'
    if name == 'element_not_empty':
        return 'must not contain an empty string'
    return f'must be {expected}'


@dataclass(frozen=True)
class Validator:
    """One validation entry of a parameter: a rule name and its arguments."""

    name: str
    args: Tuple[Any, ...]

    def check(self, value: Any, values: Mapping[str, Any]) -> Optional[str]:
        """Return None if ``value`` passes, else why not (``values``: all, for cross-checks)."""
        if RULES[self.name].test(value, self.args, values):
            return None
        return _failure(self.name, self.args, value, values)

    def describe(self, is_array: bool) -> str:
        """Return the constraint as short text, e.g. ``> 0.0`` or ``one of a | b``."""
        return RULES[self.name].text(self.args, is_array)


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter of a schema.

    Attributes:
        name: full dotted name (``ft.l1``).
        type: one of :data:`TYPES`.
        default: the converted default value; ``None`` for none (optional or required).
        required: a value must be given (only without a default).
        description: one line of text.
        read_only: settable at start-up only.
        validation: the validators, in schema order.
    """

    name: str
    type: str
    default: Any
    required: bool
    description: str
    read_only: bool
    validation: Tuple[Validator, ...]

    @property
    def is_array(self) -> bool:
        """Whether the type is one of the ``*_array`` types."""
        return self.type.endswith('_array')

    def convert(self, value: Any) -> Any:
        """``value`` with this parameter's type (int → float for doubles; arrays as lists).

        Raises:
            ParameterTypeError: ``value`` is of another type; names the parameter and the type.
        """
        if not self.is_array:
            try:
                return _convert_scalar(self.type, value)
            except TypeError:
                raise ParameterTypeError(self.name, self.type, value) from None
        if not isinstance(value, (list, tuple, array.array)):
            raise ParameterTypeError(self.name, self.type, value)
        kind = self.type[: -len('_array')]
        converted = []
        for index, item in enumerate(value):
            try:
                converted.append(_convert_scalar(kind, item))
            except TypeError:
                raise ParameterTypeError(
                    self.name, self.type, value, f'element {index} is {_kind(item)}'
                ) from None
        return converted

    def constraints(self) -> List[str]:
        """Return the constraints as short texts: ``required`` and each validator's."""
        return (['required'] if self.required else []) + [
            v.describe(self.is_array) for v in self.validation
        ]


class Schema:
    """The parameters of one node, in schema order; see the module docstring for the format.

    Args:
        node: the node name (the schema's top-level key).
        parameters: the parameters by full dotted name, in order.
        source: where the schema came from, for messages.
    """

    def __init__(
        self, node: str, parameters: Mapping[str, ParameterSpec], source: str = '<schema>'
    ) -> None:
        self.node = node
        self.parameters: Dict[str, ParameterSpec] = dict(parameters)
        self.source = source

    def __iter__(self) -> Iterator[ParameterSpec]:
        return iter(self.parameters.values())

    def __len__(self) -> int:
        return len(self.parameters)

    def __contains__(self, name: object) -> bool:
        return name in self.parameters

    def __getitem__(self, name: str) -> ParameterSpec:
        return self.parameters[name]

    def __repr__(self) -> str:
        return f'Schema({self.node!r}, {len(self)} parameters, from {self.source})'

    def defaults(self) -> Dict[str, Any]:
        """Every parameter's default, ``None`` where there is none."""
        return {spec.name: spec.default for spec in self}

    def validate(self, values: Mapping[str, Any], require: bool = True) -> Dict[str, Any]:
        """Check a set of values against the schema and complete it with the defaults.

        Args:
            values: flat dotted names to values; a name left out (or ``None``) takes the
                default, or stays not set (``None``) if the parameter has none.
            require: whether a required parameter must be given (false: a partial set, such
                as a parameter file that leaves one to the command line).

        Returns:
            Every parameter of the schema, in order, with converted values (``None``: not set).

        Raises:
            UnknownParameterError: a name that the schema does not have.
            ParameterTypeError: a value of the wrong type.
            ParameterValueError: a value that fails validation, or a required one not given.
        """
        unknown = [name for name in values if name not in self.parameters]
        if unknown:
            hints = []
            for name in unknown:
                close = difflib.get_close_matches(name, list(self.parameters), n=1)
                hints.append(f'{name!r}' + (f' (did you mean {close[0]!r}?)' if close else ''))
            raise UnknownParameterError(f'unknown parameter(s) of {self.node}: {", ".join(hints)}')
        result: Dict[str, Any] = {}
        for spec in self:
            value = values.get(spec.name)
            if value is None:  # a copy: callers may change the lists they get
                value = list(spec.default) if spec.is_array and spec.default else spec.default
                result[spec.name] = value
            else:
                result[spec.name] = spec.convert(value)
        for spec in self:
            value = result[spec.name]
            if value is None:
                if spec.required and require:
                    raise ParameterValueError(spec.name, spec.type, None, 'is required and not set')
                continue
            for validator in spec.validation:
                reason = validator.check(value, result)
                if reason is not None:
                    raise ParameterValueError(spec.name, spec.type, value, reason)
        return result


# -- loading ------------------------------------------------------------------------------------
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
