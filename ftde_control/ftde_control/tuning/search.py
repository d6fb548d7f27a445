# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The search of ``ftde tune-mbar``, without ROS: from measured windows to the next M̄.

TDE's one gain M̄ is found on the arm (docs/design.md, "Tuning M̄ on the arm"): the
controller holds a small excitation with a conservative M̄, and the search raises M̄
geometrically, step by step, until the torque chatters or the tracking stops improving, then
backs off by a margin. This module holds that logic on plain arrays:

* :func:`measure_window` turns one step's recorded torques and errors into a
  :class:`StepMeasurement` (max and RMS error, the torque's RMS step per tick relative to its
  range, the share of ticks at an effort limit), per joint;
* :class:`MbarSearch` keeps a scale per joint (``M̄ = D M̄₀ D``, ``D = diag(√s)``, so that a
  full M̄₀ stays symmetric positive definite and its diagonal is scaled by ``s``), decides
  after each step which joints stop (chatter, plateau, the top of the range) and what the
  next step's scales are, and gives the result: the margin times the scale at which each
  joint stopped;
* :func:`scaled_inertia` builds the M̄ of a scale vector.

A joint *chatters* in a window when the RMS of its torque's step per tick, relative to the
torque's range over the window (the *step ratio*), exceeds ``chatter_ratio``, or grows more
than ``chatter_growth`` times over the previous step's (while M̄ grew ``ratio`` times), or
when more than ``limit_share`` of the window's ticks are at its effort limit. It has *reached
a plateau* when its RMS error fails to improve by ``min_improvement`` on the best of the
earlier steps ``plateau_steps`` times in a row; it then keeps its best step's scale (or the
margin of the last, if lower).

Measured on the stand-in (driver_arm, the paper's arm with rotor inertia and friction its
model lacks, 500 Hz, TDE on the measured effort): the step ratio stayed at 0.04–0.08 from 0.4
to 1.2 times the file's M̄, while the error fell 100-fold; at 1.5 times it jumped to 0.17–0.25
(3–3.5 times the step before) with 6 % of the ticks at a limit. So the growth is the sharp
sign, the absolute bound a backstop, and the share at a limit catches bursts. That share is
1 % by default, not less: on a busy machine a late tick of the loop puts the torque at a limit
for a tick or two now and then (0.3 % of the ticks seen, with calm step ratios of 0.04–0.07)
without any chatter; chatter at 1 kHz put 1.3 % of the ticks there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from ..core.errors import FtdeError, ParameterError
from ..core.linalg import FloatArray

#: the torque range of a window is at least this fraction of the effort limit (a hold's range
#: can be near zero, and its ratio would then be noise over nothing)
RANGE_FLOOR = 0.01
#: a torque within this fraction of its limit counts as at the limit
AT_LIMIT = 1e-6


class TuningError(FtdeError):
    """The search cannot go on: it was given inconsistent measurements or was misused."""


@dataclass(frozen=True)
class SearchSettings:
    """How :class:`MbarSearch` steps, and what it calls chatter and a plateau.

    Attributes:
        start: the first step's scale of the file's M̄ (conservative), > 0.
        ratio: each step's scale is the last one's times this, > 1.
        max_scale: no scale beyond this; a joint that reaches it stops there.
        margin: the result is this times the scale at which a joint stopped, in (0, 1].
        chatter_ratio: step ratio (RMS torque step per tick over the torque's range) above
            which a joint chatters, > 0.
        chatter_growth: growth of the step ratio from one step to the next above which a
            joint chatters, > 1.
        limit_share: share of ticks at an effort limit above which a joint chatters, in [0, 1).
        min_improvement: relative improvement of the RMS error on the best earlier step
            below which a step does not count as better, in [0, 1).
        plateau_steps: steps in a row that are not better after which a joint has reached
            its plateau, >= 1 (one noisy window on a busy machine is no plateau).
        common_scale: one scale for every joint (all stop when the first one stops), not one
            per joint.
        max_steps: at most this many steps (the time budget), >= 1.
    """

    start: float = 0.5
    ratio: float = 1.25
    max_scale: float = 4.0
    margin: float = 0.7
    chatter_ratio: float = 0.15
    chatter_growth: float = 2.0
    limit_share: float = 0.01
    min_improvement: float = 0.05
    plateau_steps: int = 2
    common_scale: bool = False
    max_steps: int = 14

    def __post_init__(self) -> None:
        checks = [
            ('start', self.start > 0.0 and math.isfinite(self.start), 'a finite number > 0'),
            ('ratio', self.ratio > 1.0 and math.isfinite(self.ratio), 'a finite number > 1'),
            (
                'max_scale',
                math.isfinite(self.max_scale) and self.max_scale >= self.start,
                f'finite and >= start ({self.start:g})',
            ),
            ('margin', 0.0 < self.margin <= 1.0, 'in (0, 1]'),
            ('chatter_ratio', 0.0 < self.chatter_ratio < math.inf, 'a finite number > 0'),
            ('chatter_growth', 1.0 < self.chatter_growth < math.inf, 'a finite number > 1'),
            ('limit_share', 0.0 <= self.limit_share < 1.0, 'in [0, 1)'),
            ('min_improvement', 0.0 <= self.min_improvement < 1.0, 'in [0, 1)'),
            ('plateau_steps', self.plateau_steps >= 1, 'at least 1'),
            ('max_steps', self.max_steps >= 1, 'at least 1'),
        ]
        for name, ok, what in checks:
            if not ok:
                raise ParameterError(
                    f'{name} must be {what}, got {getattr(self, name)!r}', fields=(name,)
                )

    def planned_scales(self) -> List[float]:
        """Return the scales a joint that never stops goes through (at most ``max_steps``)."""
        scales = [self.start]
        while len(scales) < self.max_steps and scales[-1] * self.ratio <= self.max_scale * (
            1 + 1e-9
        ):
            scales.append(scales[-1] * self.ratio)
        return scales


@dataclass(frozen=True)
class StepMeasurement:
    """What one step's window showed, per joint (each array (n,)).

    Attributes:
        ticks: commands in the window.
        max_abs_error: max |q − q_ref|, rad.
        rms_error: RMS of q − q_ref, rad.
        rms_step: RMS of the torque's change from one command to the next, N·m.
        torque_range: max − min of the torque, N·m (at least RANGE_FLOOR of the limit).
        step_ratio: ``rms_step / torque_range``.
        limit_share: share of the ticks with the torque at its effort limit.
    """

    ticks: int
    max_abs_error: FloatArray
    rms_error: FloatArray
    rms_step: FloatArray
    torque_range: FloatArray
    step_ratio: FloatArray
    limit_share: FloatArray


def measure_window(
    torque: FloatArray, error: FloatArray, effort_limits: FloatArray
) -> StepMeasurement:
    """Measure one window of commands.

    Args:
        torque: (m, n) N·m, the torques sent, in order (m >= 2).
        error: (m, n) rad, q − q_ref of the same samples.
        effort_limits: (n,) N·m, each > 0 and finite.

    Raises:
        TuningError: shapes that do not match, fewer than 2 samples, values not finite.
    """
    torque = np.asarray(torque, dtype=float)
    error = np.asarray(error, dtype=float)
    limits = np.asarray(effort_limits, dtype=float).ravel()
    if torque.ndim != 2 or torque.shape != error.shape or torque.shape[1] != limits.size:
        raise TuningError(
            f'torque {torque.shape}, error {error.shape} and effort limits {limits.shape} '
            'do not match: expected (m, n), (m, n) and (n,)'
        )
    if torque.shape[0] < 2:
        raise TuningError(f'a window needs at least 2 commands, got {torque.shape[0]}')
    if not (np.all(np.isfinite(torque)) and np.all(np.isfinite(error))):
        raise TuningError('a window holds values that are not finite')
    if not (np.all(np.isfinite(limits)) and np.all(limits > 0.0)):
        raise TuningError(f'effort limits must be finite and > 0, got {limits.tolist()}')
    steps = np.diff(torque, axis=0)
    rms_step = np.sqrt(np.mean(steps**2, axis=0))
    torque_range = np.maximum(np.ptp(torque, axis=0), RANGE_FLOOR * limits)
    at_limit = np.abs(torque) >= limits * (1.0 - AT_LIMIT)
    return StepMeasurement(
        ticks=int(torque.shape[0]),
        max_abs_error=np.max(np.abs(error), axis=0),
        rms_error=np.sqrt(np.mean(error**2, axis=0)),
        rms_step=rms_step,
        torque_range=torque_range,
        step_ratio=rms_step / torque_range,
        limit_share=np.mean(at_limit, axis=0),
    )


def scaled_inertia(inertia_bar: FloatArray, scales: FloatArray) -> FloatArray:
    """Return ``D M̄₀ D`` with ``D = diag(√scales)``: M̄₀'s diagonal scaled by ``scales``.

    Args:
        inertia_bar: (n, n) symmetric positive-definite M̄₀, kg·m².
        scales: (n,) each > 0.
    """
    root = np.sqrt(np.asarray(scales, dtype=float))
    result: FloatArray = root[:, None] * np.asarray(inertia_bar, dtype=float) * root[None, :]
    return result


#: why a joint stopped rising
CHATTER, PLATEAU, TOP, BUDGET = 'chatter', 'plateau', 'max scale', 'step budget'


@dataclass
class StepRecord:
    """One step: the scales it ran with, what it measured, and what the search made of it.

    Attributes:
        scales: (n,) the scales of the step.
        measurement: its window.
        chatter: (n,) bool, the joints that chattered.
        verdicts: per joint, '' (rising on), a stop reason (:data:`CHATTER`, :data:`PLATEAU`,
            :data:`TOP`, :data:`BUDGET`), or 'held' (stopped before, at its result).
    """

    scales: FloatArray
    measurement: StepMeasurement
    chatter: np.ndarray
    verdicts: List[str] = field(default_factory=list)


class MbarSearch:
    """Raise M̄'s scale per joint until chatter or a plateau; the result backs off by a margin.

    Use: ``scales`` is the first step's; after each step's window call :meth:`record`; while
    not :attr:`done` run the next step with ``scales``. Then :attr:`result` (the scales to
    keep, (n,)) or :attr:`aborted` (why there is none). A stopped joint is held at its result
    in the later steps, so that the other joints are tuned beside its final M̄.

    Args:
        n: joints.
        settings: the search's settings.
    """

    def __init__(self, n: int, settings: SearchSettings) -> None:
        if n < 1:
            raise ParameterError(f'n must be at least 1, got {n}', fields=('n',))
        self.n = n
        self.settings = settings
        self.scales: FloatArray = np.full(n, settings.start)
        #: the scale at which each joint stopped (NaN while it rises)
        self.stopped_at: FloatArray = np.full(n, math.nan)
        #: why each joint stopped ('' while it rises)
        self.reasons: List[str] = [''] * n
        self.history: List[StepRecord] = []
        #: why the search gave no result ('' while it has not)
        self.aborted = ''
        #: the scale each joint keeps (NaN while it rises): see :attr:`result`
        self.kept: FloatArray = np.full(n, math.nan)
        self._best_rms: FloatArray = np.full(n, math.inf)
        self._best_scale: FloatArray = np.full(n, math.nan)
        self._stale = np.zeros(n, dtype=int)  # steps in a row without an improvement

    @property
    def rising(self) -> np.ndarray:
        """(n,) bool: the joints whose scale still rises."""
        return np.isnan(self.stopped_at)

    @property
    def done(self) -> bool:
        """Whether the search is over (every joint stopped, or aborted)."""
        return bool(self.aborted) or not bool(np.any(self.rising))

    @property
    def result(self) -> Optional[FloatArray]:
        """(n,) the scales to keep; ``None`` while the search runs, or if it aborted.

        ``margin`` times the scale at which each joint stopped; at a plateau, the scale of its
        best step if that is lower (it is: ``ratio**plateau_steps`` below, 0.64 by default).
        """
        if self.aborted or not self.done:
            return None
        return self.kept.copy()

    def chatters(self, measurement: StepMeasurement) -> np.ndarray:
        """(n,) bool: the joints whose torque chattered in ``measurement`` (a step to record).

        The step ratio against its absolute bound and against the last recorded step's; the
        share at a limit only where the RMS error did not improve on that step (by
        ``min_improvement``): at the first steps a low M̄ can leave a joint hitting its limit
        while it tracks poorly, with calm steps, and a higher M̄ is then what it needs
        (seen at 0.5 times the file's M̄ on a loaded machine: 2.5–3 % at a limit, step ratio
        0.05, and none at 0.625). Chatter from too high an M̄ makes the error worse too.
        """
        s = self.settings
        ratio = np.asarray(measurement.step_ratio, dtype=float)
        chatter: np.ndarray = ratio > s.chatter_ratio
        at_limit = np.asarray(measurement.limit_share) > s.limit_share
        if not self.history:
            return chatter
        last = self.history[-1].measurement
        before = np.asarray(last.step_ratio, dtype=float)
        rms = np.asarray(measurement.rms_error, dtype=float)
        improving = rms <= (1.0 - s.min_improvement) * np.asarray(last.rms_error, dtype=float)
        return chatter | (ratio > s.chatter_growth * before) | (at_limit & ~improving)

    def record(self, measurement: StepMeasurement) -> StepRecord:
        """Take the window of the step just run with :attr:`scales`; set the next scales.

        Raises:
            TuningError: the search is over, or the measurement has the wrong joint count.
        """
        if self.done:
            raise TuningError('the search is over: no step to record')
        if np.asarray(measurement.rms_error).shape != (self.n,):
            raise TuningError(
                f'a measurement of {np.asarray(measurement.rms_error).size} joints, expected '
                f'{self.n}'
            )
        s = self.settings
        first = not self.history
        chatter = self.chatters(measurement)
        rising = self.rising
        record = StepRecord(self.scales.copy(), measurement, chatter)
        self.history.append(record)
        if first and np.any(chatter):
            joints = ', '.join(str(i) for i in np.flatnonzero(chatter))
            self.aborted = (
                f'the torque chatters already at the first, conservative M-bar (scale '
                f"{s.start:g} of the file's; joints {joints}): lower --start, or check the "
                'gains and the effort limits'
            )
            record.verdicts = [CHATTER if c else '' for c in chatter]
            return record
        rms = np.asarray(measurement.rms_error, dtype=float)
        improved = rms <= (1.0 - s.min_improvement) * self._best_rms
        self._stale = np.where(improved, 0, self._stale + 1)
        better = rms < self._best_rms
        self._best_scale = np.where(better, self.scales, self._best_scale)
        self._best_rms = np.where(better, rms, self._best_rms)
        plateau = self._stale >= s.plateau_steps
        stops: List[str] = [''] * self.n
        for i in range(self.n):
            if not rising[i]:
                continue
            if chatter[i]:
                stops[i] = CHATTER
            elif plateau[i]:
                stops[i] = PLATEAU
            elif self.scales[i] * s.ratio > s.max_scale * (1 + 1e-9):
                stops[i] = TOP
            elif len(self.history) >= s.max_steps:
                stops[i] = BUDGET
        if s.common_scale and any(stops):
            first_reason = next(reason for reason in stops if reason)
            stops = [(stops[i] or first_reason) if rising[i] else '' for i in range(self.n)]
        for i in range(self.n):
            if stops[i]:
                self.stopped_at[i] = self.scales[i]
                self.reasons[i] = stops[i]
                self.kept[i] = s.margin * self.scales[i]
                if stops[i] == PLATEAU:
                    self.kept[i] = min(self.kept[i], self._best_scale[i])
        record.verdicts = [stops[i] if rising[i] else 'held' for i in range(self.n)]
        following = self.scales * s.ratio
        self.scales = np.where(self.rising, following, self.kept)
        return record

    def confirms(self, measurement: StepMeasurement) -> Tuple[bool, np.ndarray]:
        """Judge the window of the result's confirmation step: (no joint chatters, chatter).

        The absolute bounds, and the growth over each joint's step ratio in the last step at
        which it did not chatter (the step it stopped at may have).
        """
        s = self.settings
        ratio = np.asarray(measurement.step_ratio, dtype=float)
        chatter: np.ndarray = (ratio > s.chatter_ratio) | (
            np.asarray(measurement.limit_share) > s.limit_share
        )
        for i in range(self.n):
            calm = [r for r in self.history if not r.chatter[i]]
            if calm:
                before = float(np.asarray(calm[-1].measurement.step_ratio)[i])
                chatter[i] = chatter[i] or ratio[i] > s.chatter_growth * before
        return not bool(np.any(chatter)), chatter


__all__ = [
    'BUDGET',
    'CHATTER',
    'MbarSearch',
    'PLATEAU',
    'RANGE_FLOOR',
    'SearchSettings',
    'StepMeasurement',
    'StepRecord',
    'TOP',
    'TuningError',
    'measure_window',
    'scaled_inertia',
]
