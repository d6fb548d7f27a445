# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Each package declares exactly what it imports: package.xml (rosdep keys) and setup.py.

Imports are read from the source with ``ast``: the package's modules (and launch files) are
what it runs, its ``test/`` folder and a ``testing.py`` module are what its tests need.
ROS packages are declared by their own names; other Python distributions by their rosdep key
in package.xml and by their PyPI name in setup.py (``install_requires`` for running,
``extras_require['test']`` for testing only).
"""

import ast
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ('ftde_msgs_py', 'ftde_control', 'ftde_sim')
#: import name -> (rosdep key, PyPI distribution) of the non-ROS libraries the project uses
PYTHON_LIBRARIES = {
    'numpy': ('python3-numpy', 'numpy'),
    'yaml': ('python3-yaml', 'PyYAML'),
    'matplotlib': ('python3-matplotlib', 'matplotlib'),
    'mcap': ('python3-mcap', 'mcap'),
    'pybullet': ('python3-pybullet', 'pybullet'),
    'numba': ('python3-numba', 'numba'),
    'scipy': ('python3-scipy', 'scipy'),
    'pytest': ('python3-pytest', 'pytest'),
    'rosbags': ('python3-rosbags', 'rosbags'),
    'hypothesis': ('python3-hypothesis', 'hypothesis'),
    'packaging': ('python3-packaging', 'packaging'),
    'pinocchio': ('pinocchio', 'pin'),
}


#: what every package's tests run without importing it: ruff (test/test_lint.py, through
#: ftde_msgs_py.testing) and pytest-timeout (the timeout in setup.cfg), as (rosdep key, PyPI)
TEST_TOOLS = {('python3-ruff', 'ruff'), ('python3-pytest-timeout', 'pytest-timeout')}


def imported_modules(files) -> set:
    """Top-level names of the absolute imports in ``files`` that are not the standard library."""
    names = set()
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                names.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split('.')[0])
    return {name for name in names if name not in sys.stdlib_module_names}


def source_files(package: str):
    """(files the package runs, files only its tests use)."""
    root = REPO / package
    tests = sorted((root / 'test').rglob('*.py'))
    testing = sorted((root / package).rglob('testing.py'))
    running = sorted(
        (set((root / package).rglob('*.py')) | set(root.glob('launch/*.py'))) - set(testing)
    )
    return running, tests + testing


def local_test_modules(package: str) -> set:
    """Names of the helper modules in the package's test folders (``arms``), imported locally."""
    return {path.stem for path in (REPO / package / 'test').rglob('*.py')}


def rosdep_key(module: str) -> str:
    return PYTHON_LIBRARIES[module][0] if module in PYTHON_LIBRARIES else module


def manifest(package: str) -> tuple:
    """(exec_depend keys, test_depend keys) of the package's package.xml."""
    root = ElementTree.parse(REPO / package / 'package.xml').getroot()
    return (
        {element.text for element in root.iter('exec_depend')},
        {element.text for element in root.iter('test_depend')},
    )


def setup_requirements(package: str) -> tuple:
    """(install_requires, extras_require['test']) of the package's setup.py, read with ast."""
    tree = ast.parse((REPO / package / 'setup.py').read_text())
    call = next(
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and getattr(node.func, 'id', None) == 'setup'
    )
    keywords = {keyword.arg: keyword.value for keyword in call.keywords}
    install = set(ast.literal_eval(keywords['install_requires'])) - {'setuptools'}
    extras = ast.literal_eval(keywords['extras_require']) if 'extras_require' in keywords else {}
    return install, set(extras.get('test', []))


@pytest.mark.parametrize('package', PACKAGES)
def test_package_xml_declares_exactly_what_the_package_imports(package):
    running, testing = source_files(package)
    run_modules = imported_modules(running) - {package}
    test_modules = imported_modules(testing) - {package} - run_modules - local_test_modules(package)
    exec_depends, test_depends = manifest(package)
    assert exec_depends == {rosdep_key(m) for m in run_modules}
    assert test_depends == {rosdep_key(m) for m in test_modules} | {k for k, _ in TEST_TOOLS}


@pytest.mark.parametrize('package', PACKAGES)
def test_setup_py_declares_exactly_the_python_libraries_it_imports(package):
    running, testing = source_files(package)
    run_modules = imported_modules(running)
    test_modules = imported_modules(testing) - run_modules - local_test_modules(package)
    install, test = setup_requirements(package)
    assert install == {PYTHON_LIBRARIES[m][1] for m in run_modules if m in PYTHON_LIBRARIES}
    assert test == {PYTHON_LIBRARIES[m][1] for m in test_modules if m in PYTHON_LIBRARIES} | {
        name for _, name in TEST_TOOLS
    }


def test_the_controller_does_not_depend_on_the_simulator():
    exec_depends, _ = manifest('ftde_control')
    assert 'ftde_sim' not in exec_depends
    assert not {'python3-pybullet', 'python3-numba'} & exec_depends


def test_imports_are_found_in_code(tmp_path):
    sample = tmp_path / 'm.py'
    sample.write_text(
        'import os\nimport numpy.linalg\nfrom yaml import safe_load\nfrom . import x\n'
    )
    assert imported_modules([sample]) == {'numpy', 'yaml'}
