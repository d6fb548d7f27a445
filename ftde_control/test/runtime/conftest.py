# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The runtime tests' shared helpers (:mod:`arms`: the test arms and the loop that feeds them).

``colcon test`` (``ftde_control/setup.cfg``) imports test modules in pytest's prepend mode,
which puts this folder on ``sys.path``; ``make test`` (the repository's ``pytest.ini``) uses
``--import-mode=importlib``, which puts no test folder there. This folder is put there for
both, so that ``from arms import ...`` finds the helpers without an ``__init__.py``.
"""

import sys
from pathlib import Path

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)
