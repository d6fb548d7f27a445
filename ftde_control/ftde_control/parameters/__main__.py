# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
r"""Regenerate the parameter docs and commented parameter files from the schemas.

    python -m ftde_control.parameters markdown controller recorder player \
        ftde_sim/ftde_sim/parameters/arm_sim.yaml ftde_sim/ftde_sim/parameters/driver_arm.yaml \
        --out docs/parameters.md
    python -m ftde_control.parameters config controller --values config/controller.yaml \
        --out config/controller.yaml

A NODE is the name of one of ftde_control's nodes or the path of a schema file. ``config``
keeps the values file's leading comment block (its free header) and writes its values of
NODE's section, with the schema's comments.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

from ..core.errors import ParameterError
from . import (
    read_parameter_file,
    render_markdown_document,
    render_parameter_file,
    schema_from,
    split_header,
)

#: the text above the tables in docs/parameters.md
DOCS_PREAMBLE = """\
<!-- SPDX-FileCopyrightText: 2026 ftde developers -->
<!-- SPDX-License-Identifier: Apache-2.0 -->
# Node parameters

Generated from the nodes' parameter schemas (`ftde_control/ftde_control/parameters/*.yaml`,
`ftde_sim/ftde_sim/parameters/*.yaml`; the format is described in
`ftde_control/ftde_control/parameters/schema.py`); do not edit, regenerate with

    python -m ftde_control.parameters markdown controller recorder player \\
        ftde_sim/ftde_sim/parameters/arm_sim.yaml ftde_sim/ftde_sim/parameters/driver_arm.yaml \\
        --out docs/parameters.md

A test holds this file equal to the schemas. A parameter without a default is *not set*
unless given: the description says what that means (a library default, or none). Read-only
parameters are set at start-up only (`--ros-args -p name:=value` or `--params-file`);
the others can change at runtime (`ros2 param set`), validated like at start-up. Integers
given for doubles are taken as doubles.
"""


def _write(text: str, out: Optional[str]) -> None:
    if out:
        Path(out).write_text(text)
    else:
        sys.stdout.write(text)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog='python -m ftde_control.parameters', description=__doc__.split('\n')[0]
    )
    commands = parser.add_subparsers(dest='command', required=True)
    markdown = commands.add_parser('markdown', help='parameter tables of one or more nodes')
    markdown.add_argument('nodes', nargs='+', metavar='NODE', help='node name or schema file')
    markdown.add_argument('--out', help='file to write (default: standard output)')
    config = commands.add_parser('config', help='a commented ROS 2 parameter file')
    config.add_argument('node', metavar='NODE', help='node name or schema file')
    config.add_argument(
        '--values', required=True, help='parameter file whose values (and header) to write'
    )
    config.add_argument('--out', help='file to write (default: standard output)')
    args = parser.parse_args(argv)
    try:
        if args.command == 'markdown':
            schemas = [schema_from(node) for node in args.nodes]
            _write(render_markdown_document(schemas, DOCS_PREAMBLE), args.out)
        else:
            schema = schema_from(args.node)
            header, _ = split_header(Path(args.values).read_text())
            values = read_parameter_file(args.values, schema.node)
            _write(render_parameter_file(schema, values, header), args.out)
    except (ParameterError, OSError) as error:
        print(f'{parser.prog}: {error}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
