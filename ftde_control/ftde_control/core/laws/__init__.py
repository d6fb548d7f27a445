# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The control laws: FT-TDE (eq. 12), FT-TDE-OB (eqs. 21–22), FIDC (eq. 24), classic TDC.

All laws share one calling convention::

    controller.reset(t, q)                                         # once, before the first step
    tau = controller.step(t, q, q_ref=q_d, dq_ref=dq_d, ddq_ref=ddq_d, dq=dq)  # every sample

The time and the measured position are positional; every other vector is keyword-only, so
a call names what it passes and two vectors of the same shape cannot trade places unnoticed.
The internal hooks follow the same rule and keep one order: the position, then by keyword the
reference ``q_ref, dq_ref, ddq_ref``, the velocity the law uses ``dq`` (measured or observed),
and last the torque-side input (``applied_torque``, or the TDE estimate ``w_hat``)::

    step(t, q, *, q_ref, dq_ref, ddq_ref, dq=None, applied_torque=None)  # and step_floats
    _advance(t, q, *, q_ref, dq_ref, ddq_ref, dq, applied_torque)
    _compute(dt, q, *, q_ref, dq_ref, ddq_ref, dq, applied_torque)
    OuterLoop.command(q, *, q_ref, dq_ref, ddq_ref, dq, w_hat)  # FtHinfLaw, PdLaw

So do the building blocks the laws are made of, with the period first::

    TimeDelayEstimator.propose_from_velocity(dt, *, velocity, previous_velocity,
                                             applied_torque=None)
    HighGainObserver.propose(dt, q, *, u)

Times are in s, positions in rad, velocities in rad/s, accelerations in rad/s², torques
in N·m; vectors have shape (n,). The period used by a step is the measured ``t`` minus
the ``t`` of the previous call, never a nominal one. The first step may be at the reset
time (dt = 0: no history yet, ŵ = 0); later steps must advance time strictly.

A step either returns a finite, limited torque and commits its new state, or raises and
leaves the controller exactly as it was (bad input loses nothing).

One module per law, on a common driver:

- :mod:`.base`: :class:`Controller`, the driver (timing, input checks, the command delay's
  schedule, limits, transactional state);
- :mod:`.tde_law`: what the TDE laws share (the :class:`OuterLoop` interface, the driver of
  the laws that feed TDE the measured velocity);
- :mod:`.ft_hinf`: the finite-time H∞ v of eq. (11) (:class:`FtHinfLaw`,
  :func:`ft_hinf_acceleration`), FT-TDE and FT-TDE-OB;
- :mod:`.fidc`: FIDC; :mod:`.tdc`: classic TDC and its PD outer loop.

Every name is imported from here, ``ftde_control.core.laws``, as before the split.
"""

from .base import Controller
from .fidc import FidcController, InverseDynamics
from .ft_hinf import (
    DEFAULT_DESIGN_PERIOD,
    FtHinfLaw,
    FtTdeController,
    FtTdeObController,
    ft_hinf_acceleration,
)
from .tdc import PdLaw, TdcController
from .tde_law import OuterLoop

__all__ = [
    'DEFAULT_DESIGN_PERIOD',
    'Controller',
    'FidcController',
    'FtHinfLaw',
    'FtTdeController',
    'FtTdeObController',
    'InverseDynamics',
    'OuterLoop',
    'PdLaw',
    'TdcController',
    'ft_hinf_acceleration',
]
