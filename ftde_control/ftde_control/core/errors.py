# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Exception hierarchy of the ftde control core.

Every error raised on purpose by :mod:`ftde_control.core` derives from
:class:`FtdeError`, so callers can catch the library's errors without catching
programming mistakes.
"""

from typing import Any, Iterable, Tuple


class FtdeError(Exception):
    """Root of all errors raised by the ftde control core."""


class ParameterError(FtdeError, ValueError):
    """A parameter is out of its admissible range or has the wrong shape.

    Args:
        message: what is wrong, naming the parameters as the library spells them.
        fields: the parameters the error is about, by the names of the dataclass fields or
            arguments that took them (``('l0', 'lambda1')``), in the order the message names
            them; empty when the error is about no one parameter. A caller with its own names
            for them (the controller node's ROS parameters) maps these, not the message.
    """

    def __init__(self, message: str = '', *, fields: Iterable[str] = ()) -> None:
        super().__init__(message)
        self.fields: Tuple[str, ...] = tuple(fields)

    def __reduce__(self) -> Tuple[Any, ...]:
        # keep ``fields`` across pickling (a process pool), which passes only ``args``
        return (_parameter_error, (str(self), self.fields))


def _parameter_error(message: str, fields: Tuple[str, ...]) -> ParameterError:
    return ParameterError(message, fields=fields)


class SampleTimeError(FtdeError, ValueError):
    """``step`` was called with a time that does not advance past the previous call."""


class StateError(FtdeError, RuntimeError):
    """A controller was used before :meth:`reset` or with inconsistent state."""


class InputError(FtdeError, ValueError):
    """A measurement or reference given to ``step`` is malformed or not finite."""


class NumericalError(FtdeError, ArithmeticError):
    """A law produced a torque that is not finite although its inputs were."""
