# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Figures name their run and the joints by name, and laws that coincide can be told apart."""

import numpy as np

from ftde_control.analysis import RunRecord
from ftde_control.analysis.plots import (
    error_figure,
    joint_file_stems,
    overview_figure,
    plt,
    rerun_figure,
    torque_figure,
    write_run_figures,
)


def _record(law, joints=('shoulder', 'elbow'), torque_offset=0.0):
    t = np.arange(2001) * 1e-3
    q_ref = np.column_stack([np.sin(t), np.cos(t)])
    error = 0.2 * np.exp(-20.0 * t)[:, None] * np.ones(2)
    torque = np.column_stack([400.0 * np.sin(6.0 * t), 300.0 * np.cos(6.0 * t)])
    torque[:50] += 2000.0  # the start-up transient
    zeros = np.zeros_like(q_ref)
    return RunRecord(
        law=law,
        t=t,
        q=q_ref + error,
        q_ref=q_ref,
        dq_ref=zeros,
        ddq_ref=zeros,
        torque=torque + torque_offset,
        joints=joints,
    )


def _texts(figure):
    texts = []
    for axis in figure.axes:
        texts += [axis.get_title(), axis.get_ylabel()]
    return [text for text in texts if text]


def test_titles_name_the_run_and_axes_name_the_joints():
    record = _record('recorded')
    figures = [
        error_figure([record], 1, 'recorded: bags/run'),
        torque_figure([record], 1, 'recorded: bags/run'),
        overview_figure([record], 'recorded: bags/run'),
        rerun_figure(record, record.torque, 'ft_tde', 'recorded: bags/run'),
    ]
    try:
        for figure in figures:
            assert 'bags/run' in figure.get_suptitle()
            texts = _texts(figure)
            assert any('elbow' in text for text in texts), texts
            assert not any('joint' in text for text in texts), texts
    finally:
        for figure in figures:
            plt.close(figure)


def test_files_are_named_after_the_joints(tmp_path):
    paths = write_run_figures(_record('recorded', ('arm/shoulder', 'elbow')), tmp_path, 'run')
    assert sorted(p.name for p in paths) == [
        'error_arm_shoulder.png',
        'error_elbow.png',
        'overview.png',
        'torque_arm_shoulder.png',
        'torque_elbow.png',
    ]
    assert all(p.stat().st_size > 10_000 for p in paths)
    assert joint_file_stems(['a b', 'a:b', '']) == ['a_b', 'a_b_2', 'joint3']


def test_unnamed_columns_are_the_paper_arms_joint1_joint2():
    record = _record('ft_tde', joints=None)
    assert record.joint_names == ('joint1', 'joint2')


def test_overview_tells_coinciding_laws_apart():
    """Three laws whose torques differ by 1 N·m out of 2 kN·m: style, legend and a Δτ row."""
    records = [
        _record('ft_tde'),
        _record('ft_tde_ob', torque_offset=1.0),
        _record('fidc', torque_offset=2.0),
    ]
    figure = overview_figure(records, "the paper's Section 4")
    try:
        lines = figure.axes[0].get_lines()
        assert len({line.get_color() for line in lines}) == 3
        assert len({(line.get_linestyle(), line.get_linewidth()) for line in lines}) == 3
        assert len({line.get_zorder() for line in lines}) == 3  # broken lines over solid
        legend = figure.legends[0]
        assert [text.get_text() for text in legend.get_texts()] == ['FT-TDE', 'FT-TDE-OB', 'FIDC']
        titles = [axis.get_title() for axis in figure.axes]
        differences = [i for i, t in enumerate(titles) if 'minus FT-TDE' in t]
        assert len(differences) == 2  # one per joint
        values = [line.get_ydata()[-1] for line in figure.axes[differences[0]].get_lines()]
        np.testing.assert_allclose(values, [0.0, 1.0, 2.0])
        insets = [inset for axis in figure.axes for inset in axis.child_axes]
        assert len(insets) == 2 and all('zoom' in inset.get_title() for inset in insets)
    finally:
        plt.close(figure)
