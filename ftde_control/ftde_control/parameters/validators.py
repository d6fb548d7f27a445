# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The validators of a schema's ``validation`` entries: what each checks and how it reads.

:data:`RULES` maps each validator name of the table in :mod:`.schema`'s module docstring to
how its arguments are typed, which parameter types it applies to, its test and its text;
:class:`Validator` is one entry of a parameter, a rule name and its arguments.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, Mapping, Optional, Tuple

from .values import SCALAR_TYPES, format_value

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
