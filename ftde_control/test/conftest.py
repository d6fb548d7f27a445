# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Fixtures shared by ftde_control's tests: DDS, nodes (:mod:`ftde_control.testing`), a URDF arm."""

import pytest

from ftde_control.testing import node_process
from ftde_msgs_py.testing import domain_id, ros_context, spin_until

__all__ = ['domain_id', 'node_process', 'ros_context', 'spin_until', 'three_joint_urdf']


#: a planar three-joint arm (z axes), for a controller given its model by a URDF
THREE_JOINT_URDF = (
    '<?xml version="1.0"?>\n<robot name="three">'
    + ''.join(
        f"""
  <link name="link{i}">
    <inertial><origin xyz="0.2 0 0"/><mass value="{2.0 - 0.5 * i}"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>
  </link>"""
        for i in range(4)
    )
    + ''.join(
        f"""
  <joint name="j{i}" type="revolute">
    <parent link="link{i - 1}"/><child link="link{i}"/>
    <origin xyz="{0.0 if i == 1 else 0.4} 0 0"/><axis xyz="0 0 1"/>
    <limit effort="{100 - 20 * i}" lower="-2.5" upper="2.5" velocity="3"/>
  </joint>"""
        for i in (1, 2, 3)
    )
    + '\n</robot>\n'
)


@pytest.fixture
def three_joint_urdf(tmp_path):
    path = tmp_path / 'three.urdf'
    path.write_text(THREE_JOINT_URDF)
    return str(path)
