# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The README's Python example runs as printed and gives what its comments say."""

import math
import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_library_example_runs_and_returns_a_finite_torque():
    blocks = re.findall(r'```python\n(.*?)```', README.read_text(), flags=re.DOTALL)
    assert blocks, 'the README lost its Python example'
    namespace = {}
    exec(compile(blocks[0], str(README), 'exec'), namespace)  # noqa: S102 - our own README
    tau = namespace['tau']
    assert tau.shape == (2,) and np.all(np.isfinite(tau))
    # from rest at 0.2 rad with the reference at 0 moving at 2π rad/s, the law pushes forward hard
    assert np.all(tau > 100.0) and namespace['dq_d'][0] == math.tau
