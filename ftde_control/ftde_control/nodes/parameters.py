# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Declaring a parameter schema (:mod:`ftde_control.parameters`) on a ROS 2 node.

:class:`DeclaredParameters` does, in order:

1. Validate every value given to the node (``--params-file``, ``-p``, and ``Node(...,
   parameter_overrides=...)``, which rclpy gathers in ``node._parameter_overrides``) through
   the schema, before anything is declared: an error names the parameter, its type and the
   value (:class:`~ftde_control.parameters.ParameterValueError`), instead of rclpy's
   exceptions. Integers given for doubles (YAML's ``500``) are turned into doubles there, as
   ROS's static typing would refuse them.
2. Declare each parameter with its real type and a ``ParameterDescriptor``: description,
   ``read_only``, the constraints as ``additional_constraints`` text, and a
   ``FloatingPointRange``/``IntegerRange`` where the bounds fit one (inclusive bounds on a
   scalar; an int's exclusive bound is the next integer). An optional parameter that is not
   set is declared with its type only.
3. On a runtime change: turn integers for doubles into doubles (a pre-set callback), then
   validate the whole set of values with the change through the schema and the node's own
   ``check`` (on-set callback); a refusal carries the reason. ROS itself refuses read-only
   parameters and values of the wrong type.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Optional

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..core.errors import FtdeError
from ..parameters import ParameterSpec, ParameterValueError, Schema

#: the ROS 2 parameter type of each schema type
ROS_TYPES = {
    'bool': Parameter.Type.BOOL,
    'int': Parameter.Type.INTEGER,
    'double': Parameter.Type.DOUBLE,
    'string': Parameter.Type.STRING,
    'bool_array': Parameter.Type.BOOL_ARRAY,
    'int_array': Parameter.Type.INTEGER_ARRAY,
    'double_array': Parameter.Type.DOUBLE_ARRAY,
    'string_array': Parameter.Type.STRING_ARRAY,
}
#: parameters that rclpy declares itself on every node (not in any schema)
ROS_OWN_PARAMETERS = ('use_sim_time', 'start_type_description_service')
_INT64 = (-(2**63), 2**63 - 1)


def _range(spec: ParameterSpec) -> Dict[str, list]:
    """Return the descriptor's range for ``spec``'s bounds if they fit a ROS range, else {}."""
    if spec.type not in ('int', 'double'):
        return {}
    low, high, exact = None, None, True
    for validator in spec.validation:
        args = validator.args
        if validator.name in ('gt_eq', 'bounds'):
            low = args[0] if low is None else max(low, args[0])
        if validator.name in ('lt_eq', 'bounds'):
            high = args[-1] if high is None else min(high, args[-1])
        if validator.name in ('gt', 'lt'):
            if spec.type == 'double' or args[0] != int(args[0]):
                exact = False  # ROS ranges include their ends
            elif validator.name == 'gt':
                low = int(args[0]) + 1 if low is None else max(low, int(args[0]) + 1)
            else:
                high = int(args[0]) - 1 if high is None else min(high, int(args[0]) - 1)
    if not exact or (low is None and high is None):
        return {}
    if spec.type == 'int':
        low = _INT64[0] if low is None else int(math.ceil(low))
        high = _INT64[1] if high is None else int(math.floor(high))
        return {'integer_range': [IntegerRange(from_value=low, to_value=high, step=0)]}
    low = -math.inf if low is None else float(low)
    high = math.inf if high is None else float(high)
    return {'floating_point_range': [FloatingPointRange(from_value=low, to_value=high, step=0.0)]}


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """Return the ROS ``ParameterDescriptor`` of a schema parameter."""
    return ParameterDescriptor(
        name=spec.name,
        type=ROS_TYPES[spec.type].value,
        description=spec.description,
        read_only=spec.read_only,
        additional_constraints=', '.join(spec.constraints()),
        **_range(spec),
    )


class DeclaredParameters:
    """A node's parameters, declared from a schema and validated up front and on every change.

    Args:
        node: the node, before it declares any of the schema's parameters.
        schema: the node's schema.
        check: called with the complete values (flat dotted names, ``None``: not set) at
            start-up and on every runtime change, after the schema's validation; it may raise
            :class:`~ftde_control.core.errors.FtdeError` or ``ValueError`` to refuse them
            (e.g. the controller builds its law from them).
        on_change: called with the new complete values once a runtime change is set.

    Attributes:
        values: the current values, complete and validated.

    Raises:
        ParameterError: a value given to the node is of the wrong type, invalid, or a
            required one is missing; or ``check`` refused the values.
    """

    def __init__(
        self,
        node: Node,
        schema: Schema,
        check: Optional[Callable[[Dict[str, Any]], Any]] = None,
        on_change: Optional[Callable[[Dict[str, Any]], None]] = None,
    ) -> None:
        self.node, self.schema = node, schema
        self._check, self._on_change = check, on_change
        self._proposed: Optional[Dict[str, Any]] = None
        overrides = node._parameter_overrides  # params files, -p, and parameter_overrides=
        given = {
            name: parameter.value
            for name, parameter in overrides.items()
            if name in schema and parameter.type_ != Parameter.Type.NOT_SET
        }
        unknown = sorted(
            name
            for name in overrides
            if name not in schema
            and name not in ROS_OWN_PARAMETERS
            and not name.startswith('qos_overrides.')
        )
        if unknown:
            node.get_logger().warn(
                f'ignoring parameter(s) that {schema.node} does not have: {", ".join(unknown)}'
            )
        self.values = schema.validate(given)
        for name in given:
            value = self.values[name]
            if isinstance(value, list) and not value:  # rclpy would declare a byte array
                raise ParameterValueError(
                    name, schema[name].type, value, 'ROS 2 cannot declare an empty array'
                )
            overrides[name] = Parameter(name, ROS_TYPES[schema[name].type], value)
        if check is not None:
            check(dict(self.values))
        for spec in schema:
            value = self.values[spec.name]
            node.declare_parameter(
                spec.name,
                ROS_TYPES[spec.type] if value is None else value,
                descriptor(spec),
            )
        node.add_pre_set_parameters_callback(self._coerce)
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._commit)

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def _coerce(self, parameters: List[Parameter]) -> List[Parameter]:
        """Pre-set: integers given for doubles become doubles, as at start-up."""
        coerced = []
        for parameter in parameters:
            spec = self.schema.parameters.get(parameter.name)
            if spec is not None and spec.type in ('double', 'double_array'):
                if parameter.type_ in (Parameter.Type.INTEGER, Parameter.Type.INTEGER_ARRAY):
                    value = spec.convert(parameter.value)
                    parameter = Parameter(parameter.name, ROS_TYPES[spec.type], value)
            coerced.append(parameter)
        return coerced

    def _validate(self, parameters: List[Parameter]) -> SetParametersResult:
        """On-set: the values with this change must pass the schema and ``check``."""
        changes = {p.name: p.value for p in parameters if p.name in self.schema}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            values = self.schema.validate({**self._given(), **changes})
            if self._check is not None:
                self._check(dict(values))
        except (FtdeError, ValueError, TypeError) as error:
            self._proposed = None
            return SetParametersResult(successful=False, reason=str(error))
        self._proposed = values
        return SetParametersResult(successful=True)

    def _commit(self, parameters: List[Parameter]) -> None:
        """Post-set: the change is in; keep the new values and tell the node."""
        if self._proposed is None or not any(p.name in self.schema for p in parameters):
            return
        self.values, self._proposed = self._proposed, None
        if self._on_change is not None:
            self._on_change(dict(self.values))

    def _given(self) -> Dict[str, Any]:
        return {name: value for name, value in self.values.items() if value is not None}
