# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Simulated arm, controller and recorder, for users with a full ROS 2 Jazzy install.

    ros2 launch ftde_sim demo.launch.py backend:=pybullet law:=ft_tde_ob

The controller's parameter file follows the backend, because M̄ must satisfy (A5) on the arm
being simulated: ``controller.yaml`` (M̄ = diag(7.5, 6.5), 0.361 on the eq. (23) arm) for
``analytic``, ``controller_pybullet.yaml`` (the full M̄ that gives 0.27 on the PyBullet arm,
whose M(q) differs) for ``pybullet``. These are ``ftde demo``'s M̄ per backend
(``ftde_sim.demo.INERTIA_BAR``); ftde_sim/test/test_launch.py checks both. Like ``ftde demo``,
the controller takes the applied torque that arm_sim reports in JointState.effort
(``use_measured_effort``). Without ``launch`` (a pip-installed ROS 2), ``ftde demo`` starts the
same three nodes as processes.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution, PythonExpression
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from ftde_control.core import LAWS

#: the controller's parameter file (in ftde_control's share/config) for each backend of arm_sim
CONTROLLER_PARAMETERS = {'analytic': 'controller.yaml', 'pybullet': 'controller_pybullet.yaml'}


def generate_launch_description() -> LaunchDescription:
    backend = LaunchConfiguration('backend')
    law = LaunchConfiguration('law')
    # evaluated at launch time: "{'analytic': ..., 'pybullet': ...}['<backend>']"
    controller_file = PythonExpression([repr(CONTROLLER_PARAMETERS), "['", backend, "']"])
    controller_params = PathJoinSubstitution(
        [FindPackageShare('ftde_control'), 'config', controller_file]
    )
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                'backend',
                default_value='pybullet',
                choices=sorted(CONTROLLER_PARAMETERS),
                description='simulated arm: pybullet | analytic (sets the controller M-bar)',
            ),
            DeclareLaunchArgument(
                'law',
                default_value='ft_tde_ob',
                choices=sorted(LAWS),
                description='the control law (ft_tde_ob: positions only)',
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
                parameters=[
                    controller_params,
                    {'law': law, 'use_measured_effort': True, 'use_sim_time': True},
                ],
            ),
            Node(
                package='ftde_sim',
                executable='arm_sim',
                name='arm_sim',
                parameters=[{'backend': backend, 'mode': 'lockstep', 'wait_for_subscribers': 2}],
            ),
        ]
    )
