# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The errors of :mod:`ftde_msgs_py.bag`: one root, :class:`BagError`, and typed subclasses."""


class BagError(Exception):
    """A bag cannot be written or read: the root of the errors of :mod:`ftde_msgs_py.bag`."""


class BagArgumentError(BagError, ValueError):
    """A bad argument: an invalid option, or a message for a topic never declared."""


class BagIOError(BagError, OSError):
    """The operating system refused or failed: no such bag, the folder exists, a full disk."""


class BagFormatError(BagError):
    """The content is not a usable rosbag2 MCAP bag: not MCAP, damaged, or missing a topic."""
