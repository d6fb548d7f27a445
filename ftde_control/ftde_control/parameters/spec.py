# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A loaded schema: :class:`ParameterSpec` (one parameter) and :class:`Schema` (one node's).

:meth:`ParameterSpec.convert` gives a value the parameter's type, and :meth:`Schema.validate`
checks a whole set of values (the cross-parameter validators read the others) and completes it
with the defaults. The file format and its loader are :mod:`.schema`'s.
"""

from __future__ import annotations

import array
import difflib
from dataclasses import dataclass
from typing import Any, Dict, Iterator, List, Mapping, Tuple

from .validators import Validator
from .values import (
    ParameterTypeError,
    ParameterValueError,
    UnknownParameterError,
    _convert_scalar,
    _kind,
)


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter of a schema.

    Attributes:
        name: full dotted name (``ft.l1``).
        type: one of :data:`~.values.TYPES`.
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
    """The parameters of one node, in schema order; :mod:`.schema` describes the format.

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
