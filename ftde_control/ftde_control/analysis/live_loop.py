# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A sampled-data loop that is not lockstep: jitter, command delay, lost commands, late stamps.

:func:`ftde_control.analysis.simulate` runs the ideal loop: the controller samples exactly every
T, and its torque acts from that very instant until the next sample. A live loop on a real arm
breaks each of these; :func:`simulate_live_loop` models them one at a time or together
(:class:`LiveLoopScenario`), with the conventions of ``simulate`` otherwise (the plant is
injected, the controller is any law of :func:`~ftde_control.core.make_controller`):

* **Sampling jitter.** Sample k is taken at ``s_k = t0 + (k + j u_k) T`` with u_k uniform in
  [−1, 1] (u_0 = 0); ``j < 1/2`` keeps the samples in order.
* **Command delay.** The torque computed from sample k reaches the arm at ``a_k = s_k + d_k T``,
  with ``d_k = d`` (fixed) or uniform in [0, d] (random). Commands act in the order they
  arrive: at any instant the arm applies the last command that has arrived (a late command
  that arrives after a newer one overwrites it, as on a topic). The arm holds the torque.
* **Lost commands.** Each command is lost with probability p; the arm keeps the previous one.
* **Stamps.** The law is stepped at the stamp of the sample, either the sampling instant s_k or
  a publish time ``s_k + ℓ_k T`` with ℓ_k uniform in [0, ℓ] (a driver that stamps when it
  publishes, or a node that stamps on receipt). The law's reference is sampled at the stamp,
  as the node does.
* **Effort feedback.** With it, the law gets the effort the arm reports (``applied_torque`` of
  :meth:`~ftde_control.core.laws.base.Controller.step`, as the runtime passes it with
  ``use_measured_effort``). A driver reports the torque it is applying when it samples, so the
  default report (``effort_report='instant'``) is the torque in force just before s_k (a command
  arriving exactly at s_k is counted after the sample). ``'interval_mean'`` reports instead the
  time average over [s_{k−1}, s_k], what TDE's eq. (5) assumes acted. Without effort feedback the
  law assumes that its own last torque acted (``applied_torque=None``, as the runtime does).
* **Delay compensation** (the core's fix, :meth:`Controller.set_command_delay`): the law is told
  when its commands take effect, either the true delay of each command once it is sent
  (``'measured'``: what a node that times its own publishing knows) or a constant, the mean of the
  delay distribution (``'nominal'``).

The plant is integrated exactly between events (samples and arrivals): the torque is constant
on each segment, and the plant's own integrator subdivides a segment into steps no longer than
its ``max_step``. No time is rounded to a grid, so a delay of 0.3 T acts at 0.3 T.

Metrics (:class:`LiveLoopResult`): the error at each sample is ``q(s_k) − q_d(stamp_k)``, what the
node logs (q against the reference it was given); its RMS per joint is taken over the samples
at ``s_k − t0 ≥ settle_time`` (0.5 s by default). The same against the reference at the true
sampling instant, ``q(s_k) − q_d(s_k)``, is kept too (``rms_error_true_time``): late stamps add a
lag of the mean stamp latency to it. A run has diverged, and stops, when the plant or the law
produces a non-finite value, when some |e| exceeds ``divergence_error`` (1 rad), or some |τ|
exceeds ``divergence_torque``.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from ..core.errors import FtdeError, ParameterError
from ..core.laws import Controller
from .simulate import _float_stepper

#: delay distributions: ``'fixed'`` d·T, ``'uniform'`` in [0, d·T]
DELAY_DISTRIBUTIONS = ('fixed', 'uniform')
#: what the arm reports as its applied effort (see the module docstring)
EFFORT_REPORTS = ('instant', 'interval_mean')
#: what the law is told of the command delay (:meth:`Controller.set_command_delay`)
DELAY_COMPENSATIONS = ('none', 'measured', 'nominal')


@dataclass(frozen=True)
class LiveLoopScenario:
    """The timing of a live loop; fractions are of the nominal period T.

    Attributes:
        period: nominal sampling period T, s (> 0).
        duration: simulated time, s (> 0); ``round(duration / T) + 1`` samples.
        jitter: j in [0, 0.5): sampling instants uniform within ±j·T of the nominal grid.
        command_delay: d ≥ 0: the delay of a command after its sample, in periods.
        delay_distribution: ``'fixed'`` (every command d·T late) or ``'uniform'`` (in [0, d·T]).
        loss_probability: p in [0, 1): probability that a command never reaches the arm.
        stamp_latency: ℓ ≥ 0: the stamp is the sampling instant plus uniform [0, ℓ·T] (0: the
            stamp is the sampling instant). ``2 j + ℓ < 1`` keeps stamps increasing.
        effort_feedback: the law gets the arm's reported effort as ``applied_torque``.
        effort_report: ``'instant'`` or ``'interval_mean'`` (see the module docstring).
        delay_compensation: ``'none'``, ``'measured'`` or ``'nominal'``.
        settle_time: the RMS window starts this long after the first sample, s (≥ 0).
        divergence_error: |e| (rad) beyond which the run has diverged (> 0).
        divergence_torque: |τ| (N·m) beyond which the run has diverged (> 0).
        seed: seed of the random draws. Jitter, delays, losses and stamp latencies come from
            separate streams of one generator, so two scenarios with the same seed share the
            draws they have in common (e.g. the same jitter with and without delay).
    """

    period: float = 1e-3
    duration: float = 3.0
    jitter: float = 0.0
    command_delay: float = 0.0
    delay_distribution: str = 'fixed'
    loss_probability: float = 0.0
    stamp_latency: float = 0.0
    effort_feedback: bool = False
    effort_report: str = 'instant'
    delay_compensation: str = 'none'
    settle_time: float = 0.5
    divergence_error: float = 1.0
    divergence_torque: float = 1e4
    seed: int = 0

    def __post_init__(self) -> None:
        def check(name: str, ok: bool, requirement: str) -> None:
            if not ok:
                raise ParameterError(f'{name} must be {requirement}, got {getattr(self, name)!r}')

        for name in (
            'period',
            'duration',
            'jitter',
            'command_delay',
            'loss_probability',
            'stamp_latency',
            'settle_time',
            'divergence_error',
            'divergence_torque',
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f'{name} must be a number, got {value!r}')
            check(name, math.isfinite(value), 'finite')
        check('period', self.period > 0.0, '> 0 s')
        check('duration', self.duration >= self.period, '>= one period')
        check('jitter', 0.0 <= self.jitter < 0.5, 'in [0, 0.5) periods')
        check('command_delay', self.command_delay >= 0.0, '>= 0 periods')
        check('loss_probability', 0.0 <= self.loss_probability < 1.0, 'in [0, 1)')
        check('stamp_latency', self.stamp_latency >= 0.0, '>= 0 periods')
        check(
            'stamp_latency',
            2.0 * self.jitter + self.stamp_latency < 1.0,
            f'< 1 - 2 jitter = {1.0 - 2.0 * self.jitter:g} periods (stamps must increase)',
        )
        check('settle_time', 0.0 <= self.settle_time < self.duration, 'in [0, duration) s')
        check('divergence_error', self.divergence_error > 0.0, '> 0 rad')
        check('divergence_torque', self.divergence_torque > 0.0, '> 0 N·m')
        check('delay_distribution', self.delay_distribution in DELAY_DISTRIBUTIONS,
              f'one of {DELAY_DISTRIBUTIONS}')  # fmt: skip
        check('effort_report', self.effort_report in EFFORT_REPORTS, f'one of {EFFORT_REPORTS}')
        check('delay_compensation', self.delay_compensation in DELAY_COMPENSATIONS,
              f'one of {DELAY_COMPENSATIONS}')  # fmt: skip
        check('effort_feedback', isinstance(self.effort_feedback, bool), 'a bool')
        check('seed', isinstance(self.seed, int) and not isinstance(self.seed, bool), 'an int')

    @property
    def sample_count(self) -> int:
        """Number of samples N (the first at the plant's start time)."""
        return int(round(self.duration / self.period)) + 1

    @property
    def nominal_delay(self) -> float:
        """The mean command delay, s: d·T (fixed) or d·T/2 (uniform)."""
        scale = 1.0 if self.delay_distribution == 'fixed' else 0.5
        return scale * self.command_delay * self.period


@dataclass
class LiveLoopResult:
    """The outcome of one live-loop run; arrays have one row per sample taken (M ≤ N).

    Attributes:
        law: the controller's name.
        scenario: the scenario that was run.
        rms_error: per joint, RMS of ``q(s_k) − q_d(stamp_k)`` over ``s_k − t0 ≥ settle_time``,
            shape (n,), rad; NaN if the run diverged before the window.
        rms_error_true_time: the same against ``q_d(s_k)``, shape (n,), rad.
        peak_torque: per joint, max |τ| over the commands computed, shape (n,), N·m.
        diverged: the run stopped on divergence (see the module docstring).
        divergence: why it diverged (empty if it did not).
        commands_lost: how many commands never reached the arm.
        sample_time: s_k, shape (M,), s. stamp: the law's stamps, shape (M,), s.
        error: ``q(s_k) − q_d(stamp_k)``, shape (M, n), rad. torque: commands, (M, n), N·m.
    """

    law: str
    scenario: LiveLoopScenario
    rms_error: np.ndarray
    rms_error_true_time: np.ndarray
    peak_torque: np.ndarray
    diverged: bool
    divergence: str
    commands_lost: int
    sample_time: np.ndarray = field(repr=False)
    stamp: np.ndarray = field(repr=False)
    error: np.ndarray = field(repr=False)
    torque: np.ndarray = field(repr=False)

    @property
    def rms_worst(self) -> float:
        """The worst joint's RMS error, rad (inf if the run diverged)."""
        return math.inf if self.diverged else float(np.max(self.rms_error))


def _timing(scenario: LiveLoopScenario, t0: float) -> Tuple[np.ndarray, ...]:
    """Return the sampling instants, stamps, arrival times, lost flags and delays (s), (N,)."""
    count = scenario.sample_count
    streams = np.random.default_rng(scenario.seed).spawn(4)
    jitter_draw, delay_draw, loss_draw, stamp_draw = (s.random(count) for s in streams)
    offset = np.arange(count) + scenario.jitter * (2.0 * jitter_draw - 1.0)
    offset[0] = 0.0
    delay = (
        np.full(count, scenario.command_delay)
        if scenario.delay_distribution == 'fixed'
        else scenario.command_delay * delay_draw
    )
    period = scenario.period
    # the same expression for sample and arrival: a delay of exactly one period arrives at the
    # next sampling instant in floating point too
    sample_time = t0 + period * offset
    arrival = t0 + period * (offset + delay)
    stamp = sample_time + period * scenario.stamp_latency * stamp_draw
    lost = loss_draw < scenario.loss_probability
    return sample_time, stamp, arrival, lost, delay * period


def simulate_live_loop(
    controller: Controller, plant, reference, scenario: LiveLoopScenario
) -> LiveLoopResult:
    """Run ``controller`` on ``plant`` under the timing of ``scenario``.

    Args:
        controller: any law from :func:`ftde_control.core.make_controller` (n joints).
        plant: an n-joint plant (``ftde_sim.plants.Plant``) already reset to its initial state;
            it is advanced in place. A plant error (``ValueError``, e.g. a non-finite state) is
            counted as divergence.
        reference: object with ``sample(t) -> (q_d, q̇_d, q̈_d)`` broadcasting over a column of
            times (N, 1) -> (N, n), like :class:`~ftde_control.core.SineReference`.
        scenario: the timing (:class:`LiveLoopScenario`).

    Returns:
        :class:`LiveLoopResult`.

    Raises:
        ParameterError: ``scenario`` is not a :class:`LiveLoopScenario`, or the plant and the
            controller disagree on n.
    """
    if not isinstance(scenario, LiveLoopScenario):
        raise ParameterError(f'scenario must be a LiveLoopScenario, got {type(scenario).__name__}')
    n = plant.n_joints
    if controller.n_joints != n:
        raise ParameterError(f'controller has {controller.n_joints} joints, plant {n}')
    t0 = float(plant.time)
    sample_time, stamp, arrival, lost, delay = _timing(scenario, t0)
    count = sample_time.size
    q_ref, dq_ref, ddq_ref = (
        np.broadcast_to(a, (count, n)).tolist() for a in reference.sample(stamp[:, np.newaxis])
    )
    q_ref_true = np.broadcast_to(reference.sample(sample_time[:, np.newaxis])[0], (count, n))
    plant_step = _float_stepper(plant)
    step = controller.step_floats
    feedback, mean_report = scenario.effort_feedback, scenario.effort_report == 'interval_mean'
    compensation = scenario.delay_compensation
    if compensation == 'nominal':
        controller.set_command_delay(scenario.nominal_delay)
    bound_error, bound_torque = scenario.divergence_error, scenario.divergence_torque

    position, velocity = plant.position.tolist(), plant.velocity.tolist()
    controller.reset(float(stamp[0]), position)
    applied = [0.0] * n  # the torque the arm holds now, N·m (none sent yet)
    in_flight: List[Tuple[float, int, List[float]]] = []  # (arrival time, k, torque)
    t_plant = t0
    interval_integral = [0.0] * n  # ∫τ dt since the last sample, for 'interval_mean'
    positions: List[List[float]] = []
    torques: List[List[float]] = []
    divergence = ''

    def advance(until: float) -> None:
        nonlocal t_plant, position, velocity
        span = until - t_plant
        if span > 0.0:
            position, velocity, _ = plant_step(applied, span)
            for i in range(n):
                interval_integral[i] += applied[i] * span
            t_plant = until

    sample_times, stamps, arrivals = sample_time.tolist(), stamp.tolist(), arrival.tolist()
    for k in range(count):
        s = sample_times[k]
        try:
            while in_flight and in_flight[0][0] < s:  # arrivals at s count after the sample
                arrived, _, torque = heapq.heappop(in_flight)
                advance(arrived)
                applied = torque
            advance(s)
        except ValueError as error:  # the plant's report of a non-finite state
            divergence = f'plant: {error}'
            break
        error_now = [p - r for p, r in zip(position, q_ref[k])]
        if not all(abs(e) <= bound_error for e in error_now):  # NaN fails too
            divergence = f'|e| > {bound_error:g} rad at t = {s - t0:.4f} s'
            positions.append(position)
            break
        if feedback:
            if mean_report and k > 0:
                span = s - sample_times[k - 1]
                effort = [x / span for x in interval_integral]
            else:
                effort = list(applied)
        interval_integral = [0.0] * n
        try:
            torque = step(
                stamps[k],
                position,
                q_ref=q_ref[k],
                dq_ref=dq_ref[k],
                ddq_ref=ddq_ref[k],
                dq=velocity,
                applied_torque=effort if feedback else None,
            )
        except FtdeError as error:  # NumericalError: the law's torque is not finite
            divergence = f'law: {error}'
            positions.append(position)
            break
        positions.append(position)
        torques.append(torque)
        if compensation == 'measured':
            controller.set_command_delay(delay[k])  # known once the command is sent
        if not all(abs(x) <= bound_torque for x in torque):
            divergence = f'|τ| > {bound_torque:g} N·m at t = {s - t0:.4f} s'
            break
        if not lost[k]:
            heapq.heappush(in_flight, (arrivals[k], k, torque))

    taken = len(positions)
    q = np.array(positions, dtype=float).reshape(taken, n)
    tracking_error = q - np.asarray(q_ref[:taken], dtype=float).reshape(taken, n)
    error_true_time = q - q_ref_true[:taken]
    window = sample_time[:taken] - t0 >= scenario.settle_time
    torque_rows = np.array(torques, dtype=float).reshape(len(torques), n)
    diverged = bool(divergence)

    def rms(e: np.ndarray) -> np.ndarray:
        if diverged or not window.any():
            return np.full(n, np.nan)
        return np.sqrt(np.mean(e[window] ** 2, axis=0))

    return LiveLoopResult(
        law=controller.name,
        scenario=scenario,
        rms_error=rms(tracking_error),
        rms_error_true_time=rms(error_true_time),
        peak_torque=(np.abs(torque_rows).max(axis=0) if len(torques) else np.zeros(n)),
        diverged=diverged,
        divergence=divergence,
        commands_lost=int(lost[: len(torques)].sum()),
        sample_time=sample_time[:taken].copy(),
        stamp=stamp[:taken].copy(),
        error=tracking_error,
        torque=torque_rows,
    )
