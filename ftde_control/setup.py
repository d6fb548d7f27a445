# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_control: the laws, the nodes and the CLI (ament_python; ROS dependencies in package.xml)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'ftde_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # the repository's config/ (one level up): the controller's and recorder's files
        (
            'share/' + package_name + '/config',
            sorted(glob('../config/controller*.yaml') + glob('../config/recorder.yaml')),
        ),
    ],
    package_data={'ftde_control': ['parameters/*.yaml']},  # the nodes' parameter schemas
    # the non-ROS Python distributions this package imports (test/test_dependencies.py checks)
    install_requires=['setuptools', 'numpy', 'PyYAML', 'matplotlib', 'pin'],
    extras_require={'test': ['pytest', 'rosbags', 'mcap', 'hypothesis', 'pytest-timeout', 'ruff']},
    zip_safe=True,
    maintainer='ftde developers',
    maintainer_email='ftde@example.com',
    description='Robust finite-time H-infinity tracking control with time-delay estimation and a '
    'high-gain observer (Zhang & Zhang 2020), its baselines, the nodes, analysis and CLI.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ftde = ftde_control.cli:main',
            'controller = ftde_control.nodes.controller:main',
            'recorder = ftde_control.nodes.recorder:main',
            'player = ftde_control.nodes.player:main',
        ],
    },
)
