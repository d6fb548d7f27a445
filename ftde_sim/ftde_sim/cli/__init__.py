# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The simulator's subcommands of ``ftde``: reproduce, demo, check-mbar, setup and bench.

``ftde_control``'s command line finds them through the ``ftde.commands`` entry points this
package declares (``ftde_sim.cli:add_reproduce`` and so on), so a controller installed without
the simulator has no PyBullet or numba to import and says which package these commands need.

One module per subcommand, each with its ``add_<command>`` (the entry point, which registers
the parser) and its handler: :mod:`.reproduce`, :mod:`.demo`, :mod:`.check_mbar`,
:mod:`.setup`, :mod:`.bench`; :mod:`.common` holds :func:`freeze_loaded_objects`. Every name
is imported from here, ``ftde_sim.cli``, as before the split.
"""

from .bench import add_bench
from .check_mbar import add_check_mbar, gain_parameters
from .common import freeze_loaded_objects
from .demo import add_demo
from .reproduce import add_reproduce
from .setup import add_setup

__all__ = [
    'add_bench',
    'add_check_mbar',
    'add_demo',
    'add_reproduce',
    'add_setup',
    'freeze_loaded_objects',
    'gain_parameters',
]
