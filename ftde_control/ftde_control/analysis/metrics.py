# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Tracking metrics of a run, from simulation or from any recording.

The metrics need only sampled arrays, so they apply equally to a simulated
:class:`RunRecord` and to one rebuilt from a bag. A metric the record cannot support is
``None`` (``null`` in ``metrics.json``, ``n/a`` in :func:`metrics_table`), never invented:

=============================  ==========================================================
key                            meaning (times are s after the record's first sample)
=============================  ==========================================================
``response_time_s``            first time after which every joint's |e| stays ≤ 0.01 rad
                               to the end; ``None`` if it is outside the band at the end
``steady_max_abs_error_rad``   per joint, max |e| for t ≥ 2 s (:data:`STEADY_FROM_S`)
``rms_error_rad``              per joint, RMS of e for t ≥ 1 s (:data:`RMS_FROM_S`)
``peak_torque_nm``             per joint, max |τ| over the whole record
``dissipation_ratio``          ∫‖z‖² / (γ²∫‖w̃‖² + 2V(0)), eqs. (10), (14), (19); ≤ 1: the
                               L2-gain bound held (:func:`dissipation_ratio`)
=============================  ==========================================================

The two window metrics are ``None`` when their window holds fewer than
:data:`MIN_WINDOW_SAMPLES` samples (100: 0.1 s at 1 kHz): a 1 s record has one sample at
t ≥ 1 s, whose "RMS" would be one error value, and none at t ≥ 2 s. The windows stay fixed
rather than scaling with the record, so a number in a column always means the same thing.
The ratio needs ground truth (the true velocity for η1, the true uncertainty w, and the law's
ŵ); it is ``None`` without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..core.errors import ParameterError
from ..core.law_specs import LAWS
from ..core.params import FtHinfGains
from ..core.sig import sig

#: start of the steady-state window of ``steady_max_abs_error_rad``, s after the first sample
STEADY_FROM_S = 2.0
#: start of the window of ``rms_error_rad``, s after the first sample
RMS_FROM_S = 1.0
#: a window metric is ``None`` if its window holds fewer samples than this
MIN_WINDOW_SAMPLES = 100


@dataclass
class RunRecord:
    """Samples of one closed-loop run; arrays are shape (N,) for ``t`` and (N, n) otherwise.

    Attributes:
        law: name of the controller.
        t: sample times, s, increasing.
        q, q_ref, dq_ref, ddq_ref: measured position and the reference (rad, rad/s, rad/s²).
        torque: commanded torque, N·m.
        dq: true/measured velocity, rad/s (``None`` if not recorded).
        velocity_estimate: the velocity the law used, rad/s (``None`` if not recorded).
        w_hat: the law's TDE estimate ŵ, rad/s² (``None`` for laws without TDE).
        w_true: the true uncertainty w = q̈ − M̄⁻¹τ, rad/s² (``None`` without ground truth).
        joints: the joint names, in column order (``None``: unnamed; see :attr:`joint_names`).
    """

    law: str
    t: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray
    dq_ref: np.ndarray
    ddq_ref: np.ndarray
    torque: np.ndarray
    dq: Optional[np.ndarray] = None
    velocity_estimate: Optional[np.ndarray] = None
    w_hat: Optional[np.ndarray] = None
    w_true: Optional[np.ndarray] = None
    joints: Optional[Sequence[str]] = None

    def __post_init__(self) -> None:
        self.t = np.asarray(self.t, dtype=float)
        if self.t.ndim != 1 or self.t.size < 2 or np.any(np.diff(self.t) <= 0.0):
            raise ParameterError('t must be a strictly increasing vector of at least 2 samples')
        for name in (
            'q',
            'q_ref',
            'dq_ref',
            'ddq_ref',
            'torque',
            'dq',
            'velocity_estimate',
            'w_hat',
            'w_true',
        ):
            value = getattr(self, name)
            if value is None:
                continue
            value = np.asarray(value, dtype=float)
            if value.ndim != 2 or value.shape[0] != self.t.size:
                raise ParameterError(
                    f'{name} must have shape ({self.t.size}, n), got {value.shape}'
                )
            setattr(self, name, value)
        if self.joints is not None:
            self.joints = tuple(str(name) for name in self.joints)
            if len(self.joints) != self.q.shape[1]:
                raise ParameterError(
                    f'joints must name the {self.q.shape[1]} columns, got {list(self.joints)}'
                )

    @property
    def joint_names(self) -> Tuple[str, ...]:
        """The joint names, or ``joint1``, ``joint2``, … (the paper arm's) if unnamed."""
        if self.joints is not None:
            return tuple(self.joints)
        return tuple(f'joint{i + 1}' for i in range(self.q.shape[1]))

    @property
    def error(self) -> np.ndarray:
        """Tracking error e = q − q_d, shape (N, n), rad."""
        return self.q - self.q_ref


def response_time(t: np.ndarray, error: np.ndarray, tolerance: float = 0.01) -> Optional[float]:
    """First time after which every joint's |e| stays ≤ ``tolerance`` to the end of the run.

    Args:
        t: times (N,), s.
        error: tracking errors (N, n), rad.
        tolerance: band, rad.

    Returns:
        The time in s, or ``None`` if the error is outside the band at the last sample.
    """
    outside = np.flatnonzero(np.any(np.abs(error) > tolerance, axis=1))
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == t.size - 1:
        return None
    return float(t[outside[-1] + 1])


def dissipation_ratio(record: RunRecord, gains: FtHinfGains) -> Optional[float]:
    """``∫‖z‖² dt / (γ² ∫‖w̃‖² dt + 2 V(0))`` from eqs. (10), (14) and (19).

    Integrating (19) over the run gives ``∫‖z‖² ≤ γ²∫‖w̃‖² + 2V(0) − 2V(T)``, so a ratio ≤ 1
    means the L2-gain bound held. z = [λ1 x1; λ2 η1] and V use the *true* velocity, and
    w̃ = w − ŵ the true uncertainty, so the ratio needs ground truth; ``None`` without it.
    """
    if record.dq is None or record.w_true is None or record.w_hat is None:
        return None
    x1 = record.error
    x2 = record.dq - record.dq_ref
    rho1 = -gains.l0 * x1 - gains.l1 * sig(x1, gains.xi)
    eta1 = x2 - rho1
    z_squared = gains.lambda1**2 * np.sum(x1**2, axis=1) + gains.lambda2**2 * np.sum(
        eta1**2, axis=1
    )
    w_tilde_squared = np.sum((record.w_true - record.w_hat) ** 2, axis=1)
    initial_storage = 0.5 * (np.sum(x1[0] ** 2) + np.sum(eta1[0] ** 2))
    denominator = gains.gamma**2 * np.trapezoid(w_tilde_squared, record.t) + 2.0 * initial_storage
    return float(np.trapezoid(z_squared, record.t) / denominator)


#: the laws that eq. (19)'s L2-gain bound is about: the finite-time H∞ law with TDE
FT_HINF_LAWS = tuple(name for name, spec in LAWS.items() if spec.gains is FtHinfGains)


def ft_hinf_gains(law: str, gains: object) -> Optional[FtHinfGains]:
    """Return the FT-H∞ gains a law was built with, for :func:`dissipation_ratio`.

    Args:
        law: the law's name.
        gains: its gains (:attr:`ControllerConfig.gains` of
            :func:`ftde_control.config.build_config`).

    Returns:
        The gains, or ``None`` for a law without them (FIDC, TDC): (19) says nothing about it.
    """
    if law not in FT_HINF_LAWS or not isinstance(gains, FtHinfGains):
        return None
    return gains


def window_mask(record: RunRecord, start: float) -> np.ndarray:
    """Select the samples at ``start`` s after the record's first sample or later (N,) bool."""
    return record.t - record.t[0] >= start - 1e-9


def unavailable_reasons(
    record: RunRecord,
    metrics: Mapping[str, object],
    min_window_samples: int = MIN_WINDOW_SAMPLES,
) -> Dict[str, str]:
    """Explain each ``None`` in ``metrics`` (of :func:`compute_metrics` with default windows).

    Returns:
        ``{key: reason}`` for the metrics that are ``None``.
    """
    reasons = {}
    for key, start in (('steady_max_abs_error_rad', STEADY_FROM_S), ('rms_error_rad', RMS_FROM_S)):
        if metrics.get(key) is None:
            count = int(window_mask(record, start).sum())
            reasons[key] = (
                f'its window t >= {start:g} s holds {count} sample{"" if count == 1 else "s"}, '
                f'fewer than {min_window_samples}'
            )
    if metrics.get('response_time_s') is None:
        reasons['response_time_s'] = '|e| is outside the band at the last sample'
    if metrics.get('dissipation_ratio') is None:
        if record.w_hat is None:
            reasons['dissipation_ratio'] = 'the law has no TDE estimate w-hat'
        elif record.w_true is None or record.dq is None:
            reasons['dissipation_ratio'] = (
                'needs ground truth: the true velocity, and w (with M-bar)'
            )
        else:
            reasons['dissipation_ratio'] = 'eq. (19) bounds the FT-H-infinity laws only'
    return reasons


def compute_metrics(
    record: RunRecord,
    gains: Optional[FtHinfGains] = None,
    tolerance: float = 0.01,
    steady_from: float = STEADY_FROM_S,
    rms_from: float = RMS_FROM_S,
    min_window_samples: int = MIN_WINDOW_SAMPLES,
) -> Dict[str, object]:
    """Compute the metrics of the paper comparison for one run (table in the module docstring).

    Args:
        record: the run.
        gains: FT-H∞ gains that define z and V for :func:`dissipation_ratio`; defaults to the
            paper's for the record's joint count.
        tolerance: band of :func:`response_time`, rad.
        steady_from: start of the steady-state window, s after the first sample.
        rms_from: start of the RMS window, s after the first sample.
        min_window_samples: fewest samples a window needs for its metric (else ``None``).

    Returns:
        ``response_time_s`` (float or None), ``steady_max_abs_error_rad`` (list per joint,
        or None), ``rms_error_rad`` (list per joint, or None), ``peak_torque_nm`` (list per
        joint) and ``dissipation_ratio`` (float or None).
    """
    n = record.q.shape[1]
    gains = FtHinfGains(n) if gains is None else gains
    error = record.error
    elapsed = record.t - record.t[0]
    steady = error[window_mask(record, steady_from)]
    rms_window = error[window_mask(record, rms_from)]
    return {
        'response_time_s': response_time(elapsed, error, tolerance),
        'steady_max_abs_error_rad': np.abs(steady).max(axis=0).tolist()
        if len(steady) >= min_window_samples
        else None,
        'rms_error_rad': np.sqrt(np.mean(rms_window**2, axis=0)).tolist()
        if len(rms_window) >= min_window_samples
        else None,
        'peak_torque_nm': np.abs(record.torque).max(axis=0).tolist(),
        'dissipation_ratio': dissipation_ratio(record, gains),
    }


def metrics_table(metrics: Dict[str, Dict[str, object]]) -> str:
    """Format the metrics as a fixed-width text table, one row per law."""

    def fmt(value, spec='.3g'):
        if value is None:
            return 'n/a'
        if isinstance(value, list):
            return ' / '.join(format(v, spec) for v in value)
        return format(value, spec)

    header = (
        f'{"law":<10} {"response (s)":>12} {"steady max |e| (rad)":>22} '
        f'{f"RMS e, t>={RMS_FROM_S:g}s (rad)":>22} {"peak |tau| (N m)":>18} {"L2 ratio":>9}'
    )
    rows = [header, '-' * len(header)]
    for law, m in metrics.items():
        rows.append(
            f'{law:<10} {fmt(m["response_time_s"], ".3f"):>12} '
            f'{fmt(m["steady_max_abs_error_rad"]):>22} {fmt(m["rms_error_rad"]):>22} '
            f'{fmt(m["peak_torque_nm"], ".4g"):>18} {fmt(m["dissipation_ratio"], ".3g"):>9}'
        )
    return '\n'.join(rows)
