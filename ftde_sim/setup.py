# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_sim: simulated arms and the demos (ament_python; ROS dependencies in package.xml)."""

from glob import glob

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
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        # the repository's config/ (one level up): the simulator's and the paper's files
        (
            'share/' + package_name + '/config',
            sorted(glob('../config/arm_sim.yaml') + glob('../config/paper_section4.yaml')),
        ),
    ],
    package_data={'ftde_sim': ['urdf/*.urdf', 'parameters/*.yaml']},
    # the non-ROS Python distributions this package imports (test/test_dependencies.py checks)
    install_requires=['setuptools', 'numpy', 'PyYAML', 'pybullet', 'numba'],
    extras_require={'test': ['pytest', 'scipy', 'matplotlib', 'pytest-timeout', 'ruff']},
    zip_safe=False,  # numba caches compiled code next to plants/two_link.py
    maintainer='ftde developers',
    maintainer_email='ftde@example.com',
    description='Simulated arms for ftde (the paper two-link arm, PyBullet URDF arms), the '
    'arm_sim node, the paper reproduction and the demo.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'arm_sim = ftde_sim.arm_sim_node:main',
            'driver_arm = ftde_sim.driver_arm_node:main',
            'bench_echo = ftde_sim.echo_node:main',
        ],
        # subcommands of `ftde` (ftde_control's command line) that need the simulator
        'ftde.commands': [
            'bench = ftde_sim.cli:add_bench',
            'check-mbar = ftde_sim.cli:add_check_mbar',
            'demo = ftde_sim.cli:add_demo',
            'reproduce = ftde_sim.cli:add_reproduce',
            'setup = ftde_sim.cli:add_setup',
        ],
    },
)
