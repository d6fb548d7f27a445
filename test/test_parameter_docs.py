# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""docs/parameters.md and the README's summary are renderings of the nodes' parameter schemas."""

import textwrap
from pathlib import Path

import pytest
import yaml

from ftde_control.parameters import node_schema, parse_schema, render_markdown_document
from ftde_control.parameters.__main__ import DOCS_PREAMBLE
from ftde_control.parameters.render import (
    README_BEGIN,
    README_END,
    main,
    readme_block,
    render_markdown_summary,
    update_readme,
)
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


def test_readme_controller_summary_is_the_rendering_of_its_schema():
    """Regenerate with ``python -m ftde_control.parameters.render README.md``."""
    readme = (REPO / 'README.md').read_text()
    begin, end = readme_block(readme)
    assert readme[begin:end] == render_markdown_summary(node_schema('controller'))
    assert update_readme(readme, node_schema('controller')) == readme


def test_readme_summary_names_every_controller_parameter_and_links_the_descriptions():
    readme = (REPO / 'README.md').read_text()
    begin, end = readme_block(readme)
    block = readme[begin:end]
    for spec in node_schema('controller'):
        group, dot, key = spec.name.partition('.')
        if dot:
            assert f'| `{group}.*` |' in block and f'`{key}' in block, spec.name
        else:
            assert f'| `{spec.name}` | {spec.type} |' in block, spec.name
    # the descriptions are not copied into the README: they are written once, in the schema
    for spec in node_schema('controller'):
        if len(spec.description) > 40:
            assert spec.description not in readme, spec.name
    assert '(docs/parameters.md)' in readme[:begin]


SCHEMA = parse_schema(
    yaml.safe_load(
        textwrap.dedent(
            """
            node:
              rate: {type: double, default_value: 1.0, read_only: true, description: the rate}
              out: {type: string, description: 'where | when'}
              a:
                b:
                  gain: {type: double_array, default_value: [1.0], description: gains}
                c: {type: string, default_value: x, read_only: true}
                d: {type: string, required: true}
              topics: {type: string_array, default_value: [t, u], description: topics}
            """
        )
    ),
    'test.yaml',
)


def test_the_summary_has_a_row_per_parameter_and_one_per_group_without_descriptions():
    assert render_markdown_summary(SCHEMA) == textwrap.dedent(
        """\
        | Parameter | Type | Default | Read-only |
        | --- | --- | --- | --- |
        | `rate` | double | `1.0` | yes |
        | `out` | string | *not set* |  |
        | `a.*` | | `b.gain: [1.0]`, `c: x` (read-only), `d` *required* | |
        | `topics` | string_array | `[t, u]` |  |
        """
    )


def test_update_readme_replaces_only_the_generated_block(tmp_path):
    text = f'# title\n\nbefore\n{README_BEGIN}\nold rows\n{README_END}\nafter\n'
    updated = update_readme(text, SCHEMA)
    assert updated == text.replace('old rows\n', render_markdown_summary(SCHEMA))
    assert update_readme(updated, SCHEMA) == updated
    path = tmp_path / 'README.md'
    path.write_text(text)
    assert main([str(path)]) == 0  # it renders the controller's schema
    assert path.read_text() == update_readme(text, node_schema('controller'))
    with pytest.raises(ValueError):
        readme_block('no markers here')
    (tmp_path / 'other.md').write_text('no markers here')
    assert main([str(tmp_path / 'other.md')]) == 2
    assert main([]) == 2
