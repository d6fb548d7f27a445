# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_msgs_py: the interface contract (ament_python; ROS dependencies are in package.xml)."""

from setuptools import find_packages, setup

package_name = 'ftde_msgs_py'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    # the non-ROS Python distributions this package imports (test/test_dependencies.py checks)
    install_requires=['setuptools', 'numpy', 'PyYAML', 'mcap'],
    extras_require={'test': ['pytest', 'rosbags', 'pytest-timeout', 'ruff', 'hypothesis']},
    zip_safe=True,
    maintainer='ftde developers',
    maintainer_email='ftde@example.com',
    description='The interface contract of ftde: topic names, QoS, message conversions, bag I/O.',
    license='Apache-2.0',
    entry_points={'console_scripts': []},
)
