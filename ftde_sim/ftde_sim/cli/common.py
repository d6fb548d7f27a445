# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What the subcommands share: :func:`freeze_loaded_objects`, called after their imports."""

from __future__ import annotations

import gc


def freeze_loaded_objects() -> None:
    """Exempt every object alive now (mostly imported modules) from cyclic garbage collection.

    With numpy, numba and matplotlib loaded a process holds ~10^5 objects, and each full
    collection re-traverses all of them (≈50 ms, as long as a whole simulated run of 5 s).
    Right after the imports they are modules, classes and functions that live as long as the
    process anyway, so freezing them loses nothing collectable.
    """
    gc.freeze()
