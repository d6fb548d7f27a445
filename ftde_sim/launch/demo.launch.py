# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Simulated arm, controller and recorder, for users with a full ROS 2 Jazzy install.

    ros2 launch ftde_sim demo.launch.py backend:=pybullet law:=ft_tde_ob

(This machine has no `launch`; `ftde demo` starts the same three nodes as processes.)
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description() -> LaunchDescription:
    backend = LaunchConfiguration('backend')
    law = LaunchConfiguration('law')
    controller_params = PathJoinSubstitution(
        [FindPackageShare('ftde_control'), 'config', 'controller_pybullet.yaml']
    )
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                'backend', default_value='pybullet', description='pybullet | analytic'
            ),
            DeclareLaunchArgument(
                'law', default_value='ft_tde_ob', description='ft_tde_ob | ft_tde | fidc | tdc'
            ),
            Node(
                package='ftde_control',
                executable='recorder',
                name='recorder',
                parameters=[{'use_sim_time': True}],
            ),
            Node(
                package='ftde_control',
                executable='controller',
                name='controller',
                parameters=[controller_params, {'law': law, 'use_sim_time': True}],
            ),
            Node(
                package='ftde_sim',
                executable='arm_sim',
                name='arm_sim',
                parameters=[{'backend': backend, 'mode': 'lockstep', 'wait_for_subscribers': 2}],
            ),
        ]
    )
