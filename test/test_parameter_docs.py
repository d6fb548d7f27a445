# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""docs/parameters.md is the rendering of the five nodes' parameter schemas."""

from pathlib import Path

from ftde_control.parameters import node_schema, render_markdown_document
from ftde_control.parameters.__main__ import DOCS_PREAMBLE
from ftde_sim.parameters import arm_sim_schema, driver_arm_schema

REPO = Path(__file__).resolve().parents[1]


def test_docs_parameters_md_is_the_rendering_of_the_schemas():
    """Regenerate with the command in the file's preamble."""
    schemas = [node_schema('controller'), node_schema('recorder'), node_schema('player')]
    expected = render_markdown_document(
        schemas + [arm_sim_schema(), driver_arm_schema()], DOCS_PREAMBLE
    )
    assert (REPO / 'docs' / 'parameters.md').read_text() == expected


def test_every_parameter_of_every_node_is_in_the_docs():
    text = (REPO / 'docs' / 'parameters.md').read_text()
    for schema in (
        node_schema('controller'),
        node_schema('player'),
        arm_sim_schema(),
        driver_arm_schema(),
    ):
        assert f'## {schema.node}\n' in text
        for spec in schema:
            assert f'| `{spec.name}` | {spec.type} |' in text


def test_readme_controller_table_is_the_rendering_of_its_schema():
    from ftde_control.parameters.render import render_markdown

    readme = (REPO / 'README.md').read_text()
    start = readme.index('<!-- generated: controller parameters')
    block = readme[readme.index('\n', start) + 1 : readme.index('<!-- end of generated table -->')]
    assert block == render_markdown(node_schema('controller'), '####')
