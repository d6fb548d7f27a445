# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
from setuptools import find_packages, setup

package_name = 'ftde_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/urdf', ['ftde_sim/urdf/two_link.urdf']),
    ],
    package_data={'ftde_sim': ['urdf/*.urdf']},
    install_requires=['setuptools'],
    zip_safe=False,  # numba caches compiled code next to plants/two_link.py
    maintainer='ftde developers',
    maintainer_email='ftde@example.com',
    description='Simulated arms for ftde: the analytic two-link arm of the paper and a PyBullet URDF arm, and the arm_sim node.',
    license='Apache-2.0',
    entry_points={'console_scripts': ['arm_sim = ftde_sim.arm_sim_node:main']},
)
