# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Repository-wide pytest set-up for `make test`, which runs every package's tests in one go.

pytest's importlib mode names a test module after its path from here: ``ftde_control/test/
core/test_laws.py`` becomes ``ftde_control.test.core.test_laws``, and it registers a stand-in
for any parent module not yet imported, which would shadow the real ``ftde_control``. Importing
the three packages first keeps the real ones. (``colcon test`` runs each package's tests from
inside the package, where this does not arise.)
"""

import ftde_control  # noqa: F401
import ftde_msgs_py  # noqa: F401
import ftde_sim  # noqa: F401


def pytest_sessionstart(session):
    """Release what a killed node of an earlier run left locked, before any node starts.

    Once per run: in pytest-xdist's controller (or a run without it), before its workers
    start, not in each worker while the others' nodes are up.
    """
    if hasattr(session.config, 'workerinput'):
        return
    from ftde_msgs_py.testing import release_stale_fastdds_locks

    for path in release_stale_fastdds_locks():
        print(f'removed a Fast DDS shared-memory lock left by a dead process: {path}')
