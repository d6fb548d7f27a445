# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The nodes' parameters as declarative schemas (one YAML file per node, shipped here).

:mod:`.schema` loads and validates (the format is described there; the code is split into
:mod:`.values`, :mod:`.validators` and :mod:`.spec`, re-exported by it), :mod:`.render` writes
the Markdown tables (docs/parameters.md) and the commented parameter files (config/*.yaml)
from a schema; ``python -m ftde_control.parameters`` regenerates both. :mod:`.render` also
gives a node's ``--help`` its parameter list. The ROS side (declaring a schema on a node) is
:mod:`ftde_control.nodes.parameters`. Pure Python: no rclpy here.
"""

from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import Union

from .render import (
    read_parameter_file,
    render_help,
    render_markdown,
    render_markdown_document,
    render_parameter_file,
    split_header,
)
from .schema import (
    ParameterSpec,
    ParameterTypeError,
    ParameterValueError,
    Schema,
    SchemaError,
    UnknownParameterError,
    load_schema,
    parse_schema,
)

#: the nodes of this package whose schemas ship here (``<node>.yaml``)
NODES = ('controller', 'recorder', 'player')


@lru_cache(maxsize=None)
def node_schema(node: str) -> Schema:
    """Return the shipped schema of one of this package's :data:`NODES`."""
    if node not in NODES:
        raise SchemaError(f'no shipped schema for {node!r}; ftde_control has {", ".join(NODES)}')
    resource = files(__package__) / f'{node}.yaml'
    return parse_schema(_yaml(resource.read_text()), f'ftde_control/parameters/{node}.yaml')


def schema_from(name_or_path: Union[str, Path]) -> Schema:
    """Return a shipped schema by node name, or load a schema file by path."""
    if str(name_or_path) in NODES:
        return node_schema(str(name_or_path))
    return load_schema(name_or_path)


def _yaml(text: str):
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise SchemaError(f'not valid YAML: {error}') from error


__all__ = [
    'NODES',
    'ParameterSpec',
    'ParameterTypeError',
    'ParameterValueError',
    'Schema',
    'SchemaError',
    'UnknownParameterError',
    'load_schema',
    'node_schema',
    'parse_schema',
    'read_parameter_file',
    'render_help',
    'render_markdown',
    'render_markdown_document',
    'render_parameter_file',
    'schema_from',
    'split_header',
]
