# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Exception hierarchy of the ftde control core.

Every error raised on purpose by :mod:`ftde_control.core` derives from
:class:`FtdeError`, so callers can catch the library's errors without catching
programming mistakes.
"""


class FtdeError(Exception):
    """Root of all errors raised by the ftde control core."""


class ParameterError(FtdeError, ValueError):
    """A parameter is out of its admissible range or has the wrong shape."""


class SampleTimeError(FtdeError, ValueError):
    """``step`` was called with a time that does not advance past the previous call."""


class StateError(FtdeError, RuntimeError):
    """A controller was used before :meth:`reset` or with inconsistent state."""


class InputError(FtdeError, ValueError):
    """A measurement or reference given to ``step`` is malformed or not finite."""


class NumericalError(FtdeError, ArithmeticError):
    """A law produced a torque that is not finite although its inputs were."""
