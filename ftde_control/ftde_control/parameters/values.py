# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The parameter types of a schema, the conversion of values to them, and the errors.

The types are :data:`TYPES`; :func:`_convert_scalar` takes a value to one of them with the
schema's one coercion (an integer given for a double is a float); :func:`format_value` writes a
value as YAML does. The errors are those of :mod:`.schema`'s module docstring, all
:class:`ftde_control.core.errors.ParameterError`.
"""

from __future__ import annotations

import array
import numbers
from typing import Any

import yaml

from ..core.errors import ParameterError

SCALAR_TYPES = ('bool', 'int', 'double', 'string')
TYPES = SCALAR_TYPES + tuple(f'{t}_array' for t in SCALAR_TYPES)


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
