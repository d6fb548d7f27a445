# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller schema and the law registry agree: the laws, and each gain's default.

The schema (parameters/controller.yaml) is where the ROS parameters' defaults, ranges and
descriptions are written; the library's defaults (the paper's) are the parameter dataclasses'
signatures, which each LawSpec reads. These tests hold the two equal, so neither can drift.
"""

import numpy as np
import pytest

from ftde_control.config import controller_schema, parameter_name
from ftde_control.core import LAWS


def test_the_schema_offers_exactly_the_registered_laws():
    (one_of,) = [v for v in controller_schema()['law'].validation if v.name == 'one_of']
    assert sorted(one_of.args[0]) == sorted(LAWS)
    assert controller_schema()['law'].default in LAWS


def _fields(spec):
    return [(group, name) for group in spec.parameter_sets for name in spec.group_fields(group)]


@pytest.mark.parametrize('law', sorted(LAWS))
def test_every_law_parameter_is_a_schema_parameter_in_a_group_it_reads(law):
    spec = LAWS[law]
    schema = controller_schema()
    for group, name in _fields(spec):
        parameter = parameter_name(spec, name)
        assert parameter in schema.parameters, (law, group, name)
        assert parameter.split('.')[0] in spec.parameter_groups, (law, parameter)


def default_mismatches(spec, schema_default):
    """Return the law's parameters whose schema default differs from the dataclass's.

    A schema default equals the dataclass's (a per-joint one as its one value); no schema
    default ("not set") is the law's own. A dataclass default of ``None`` (derived, as fidc's
    beta2, or the paper arm's M-bar) must have no schema default, which would override it.
    """
    defaults = spec.defaults()
    wrong = []
    for group, name in _fields(spec):
        library, parameter = defaults[group][name], parameter_name(spec, name)
        given = schema_default(parameter)
        if given is None:
            continue
        values = np.asarray(given, dtype=float).ravel()
        if library is None or values.size != 1 or values[0] != library:
            wrong.append((parameter, given, library))
    return wrong


@pytest.mark.parametrize('law', sorted(LAWS))
def test_each_law_gain_default_in_the_schema_is_the_libraries(law):
    schema = controller_schema()
    assert default_mismatches(LAWS[law], lambda name: schema[name].default) == []


def test_the_defaults_check_can_fail():
    schema = controller_schema()
    spec = LAWS['fidc']
    changed = {'fidc.kp': [10.0], 'fidc.beta2': 0.82}
    found = default_mismatches(spec, lambda name: changed.get(name, schema[name].default))
    assert found == [('fidc.kp', [10.0], 100.0), ('fidc.beta2', 0.82, None)]
    # every FT-H∞ and observer gain has a schema default, so every one is compared
    ob = LAWS['ft_tde_ob']
    compared = {name for group, name in _fields(ob) if group in ('ft', 'observer')}
    assert all(schema[parameter_name(ob, name)].default is not None for name in compared)
