# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A complete controller parameter file for one URDF arm (``ftde setup``), pure Python.

:func:`arm_values` chooses every value the controller needs for the arm and says where each
came from; :func:`setup_file` renders them from the controller's schema
(:func:`ftde_control.parameters.render_parameter_file`, as ``config/`` is rendered), under a
header with that provenance and what to check before the arm moves; :func:`load_setup_file`
reads a file back through the controller's own configure path (:func:`build_config`,
:func:`supervision_from`, :func:`start_checks`). The M̄ is the caller's: ``ftde setup`` (in
ftde_sim, which has the simulator) runs ``ftde check-mbar``'s check and passes its result as a
:class:`MbarCheckSummary`.

What the file holds, per value (the real-arm settings are those of
``config/controller_ros2_control.yaml``, :data:`REAL_ARM_SETTINGS`; a test holds them equal):

- ``joints``: the URDF's, in the order asked: the command order.
- ``effort_limits``: the URDF's ``<limit effort>`` per joint times ``effort_scale``.
- ``position_limits``: the URDF's ``<limit lower upper>``, each moved inwards by
  ``limit_inset`` rad (at most a quarter of the joint's range); a continuous joint gets
  ±:data:`CONTINUOUS_LIMIT` (no limit in effect).
- ``max_joint_speed``: the largest ``<limit velocity>`` of the joints (a sample that moved
  faster is a glitch), or the value given.
- ``feedback_timeout``: :data:`FEEDBACK_TIMEOUT_PERIODS` periods of ``rate_hz``;
  ``command_delay``: one period (the driver at the controller's rate), unless
  ``use_measured_effort``.
- ``inertia_bar``: the check's M̄, n·n row-major; ``tde.filter_time_constant`` the check's.
- the gains: the schema's defaults (the paper's), one value for every joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

from ftde_msgs_py import topics

from ..core.errors import ParameterError
from ..core.linalg import FloatArray
from ..realtime import LOOP_PRIORITY

#: the law the file runs (positions only), and its reference at activation
LAW = 'ft_tde_ob'
#: the settings of a real arm, as config/controller_ros2_control.yaml has them
REAL_ARM_SETTINGS: Dict[str, Any] = {
    'autostart': False,
    'reference.type': 'hold',
    'start_blend_time': 3.0,
    'change_blend_time': 1.0,
    'stop_hold_time': 0.5,
}
#: feedback_timeout in control periods (the templates' 50 ms at 1 kHz)
FEEDBACK_TIMEOUT_PERIODS = 50
#: position limit written for a continuous joint, rad (none in effect)
CONTINUOUS_LIMIT = 1000.0
#: a URDF limit at or above this is no limit (a parser's "unset": inf or the largest double)
_NO_LIMIT = 1e10


@dataclass(frozen=True)
class MbarCheckSummary:
    """The result of ``ftde check-mbar``'s check of the M̄ that goes into the file.

    Attributes:
        inertia_bar: M̄, (n, n), kg·m², symmetric positive definite.
        filter_time_constant: the TDE filter T_w the check's loop has, s.
        samples: configurations sampled.
        half_width: the sampled box q0 ± half_width, rad (``None``: the whole range).
        worst_radius: the worst TDE spectral radius over the sample.
        margin: the proposal's goal, worst radius <= 1 − margin.
        armature: rotor inertia added to M(q), (n,), kg·m², or ``None``.
        loop: how the closed loop ran (``'live loop, command_delay'``, ...).
        verified: the closed loop met the goal (``True``), missed it (``False``), was not
            run (``None``).
        max_error: the worst joint's max |e| after settling, rad (``None``: not run).
        saturated_share: share of samples with a torque at its limit (``None``: not run).
        error_goal, saturation_goal: the goal of the closed loop, rad and share.
        scale: ``inertia_bar`` is the proposal times this (1: the proposal itself; less: the
            proposal missed the closed-loop goal and setup backed off to the first scale that
            met it).
        proposal_max_error, proposal_saturated_share: the proposal's own closed-loop figures
            when it missed (``scale`` < 1), rad and share; else ``None``.
    """

    inertia_bar: FloatArray
    filter_time_constant: float
    samples: int
    half_width: Optional[float]
    worst_radius: float
    margin: float
    armature: Optional[FloatArray]
    loop: str
    verified: Optional[bool]
    max_error: Optional[float] = None
    saturated_share: Optional[float] = None
    error_goal: float = 1e-3
    saturation_goal: float = 0.01
    scale: float = 1.0
    proposal_max_error: Optional[float] = None
    proposal_saturated_share: Optional[float] = None


def _finite(
    name: str, value: float, low: float, high: float = math.inf, *, open_low: bool = True
) -> float:
    value = float(value)
    ok = math.isfinite(value) and (value > low if open_low else value >= low) and value <= high
    if not ok:
        bound = f'> {low:g}' if open_low else f'>= {low:g}'
        bound += '' if math.isinf(high) else f' and <= {high:g}'
        raise ParameterError(f'{name} must be a finite number {bound}, got {value!r}')
    return value


@dataclass(frozen=True)
class SetupRequest:
    """What ``ftde setup`` is asked for one arm; validated when built.

    Attributes:
        urdf: the URDF file (for the header).
        rate_hz: the control rate, Hz, > 0 (and the driver's).
        q0: the work pose, (n,) rad; it must lie within the inset position limits.
        q0_given: ``q0`` was given (else the middle of the limits).
        joints_given: the joints were chosen (``--joints``), else every movable joint.
        effort_scale: the URDF's effort limits times this, 0 < s <= 1.
        limit_inset: rad each position limit is moved inwards, >= 0.
        max_joint_speed: rad/s, > 0; ``None``: the URDF's largest velocity limit.
        thread_priority: SCHED_FIFO priority of the controller's threads, 0..99.
        measured_effort: TDE on the effort the arm reports (``use_measured_effort``).
        command: the command line, for the header.
    """

    urdf: Path
    rate_hz: float
    q0: Tuple[float, ...]
    q0_given: bool = False
    joints_given: bool = False
    effort_scale: float = 1.0
    limit_inset: float = 0.05
    max_joint_speed: Optional[float] = None
    thread_priority: int = LOOP_PRIORITY
    measured_effort: bool = False
    command: str = ''

    def __post_init__(self) -> None:
        _finite('--rate', self.rate_hz, 0.0, 20000.0)
        _finite('--effort-scale', self.effort_scale, 0.0, 1.0)
        _finite('--limit-inset', self.limit_inset, 0.0, open_low=False)
        if self.max_joint_speed is not None:
            _finite('--max-joint-speed', self.max_joint_speed, 0.0)
        if not 0 <= int(self.thread_priority) <= 99:
            raise ParameterError(f'--thread-priority must be in 0..99, got {self.thread_priority}')
        if not all(math.isfinite(float(x)) for x in self.q0):
            raise ParameterError(f'--q0: every value must be finite, got {list(self.q0)}')


@dataclass(frozen=True)
class ArmValue:
    """One value of the file and where it came from.

    Attributes:
        name: the controller parameter (dotted).
        value: what is written (plain YAML values).
        source: one line: the URDF element, the check, a setting, the schema's default.
    """

    name: str
    value: Any
    source: str


def _urdf_limit(values: ArrayLike) -> FloatArray:
    """Per-joint URDF limits with ``nan`` where the URDF gives none (inf, 0 or unset)."""
    array = np.array(values, dtype=float).ravel()
    none = ~np.isfinite(array) | (np.abs(array) >= _NO_LIMIT) | (array <= 0.0)
    array[none] = np.nan
    return array


def _round(values: ArrayLike) -> List[float]:
    """Values as the file writes them: 6 significant digits, plain floats."""
    return [float(f'{float(x):.6g}') for x in np.asarray(values, dtype=float).ravel()]


def _vector(values: ArrayLike) -> str:
    return '[' + ', '.join(f'{float(x):.4g}' for x in np.asarray(values, dtype=float).ravel()) + ']'


def arm_values(model: Any, request: SetupRequest, check: MbarCheckSummary) -> List[ArmValue]:
    """Choose every value of the file for the arm of ``model``; see the module docstring.

    Args:
        model: has ``joint_names`` (n), ``effort_limits`` (n,) N·m, ``velocity_limits`` (n,)
            rad/s and ``position_limits = (lower, upper)`` (n,) rad, as
            :class:`ftde_control.models.UrdfModel`.
        request: the options (validated).
        check: the M̄ check's result (its M̄ (n, n)).

    Returns:
        The values with their sources, in the order the header lists them.

    Raises:
        ParameterError: a joint without an effort limit, no velocity limit and no
            ``max_joint_speed``, a q0 of the wrong count or outside the inset limits, an M̄
            of the wrong shape; the message names the joint or the option.
    """
    names = [str(name) for name in model.joint_names]
    n = len(names)
    urdf = request.urdf.name
    q0 = np.array(request.q0, dtype=float).ravel()
    if q0.size != n:
        raise ParameterError(f'--q0 takes {n} values (one per joint), got {q0.size}')
    matrix = np.asarray(check.inertia_bar, dtype=float)
    if matrix.shape != (n, n):
        raise ParameterError(f'inertia_bar: {n} joints for an M-bar of shape {matrix.shape}')

    effort = _urdf_limit(model.effort_limits)
    missing = [names[i] for i in np.flatnonzero(np.isnan(effort))]
    if missing:
        raise ParameterError(
            f'{request.urdf}: no <limit effort> for joint(s) {", ".join(missing)}: the '
            "controller needs a torque limit per joint; add them to the URDF (the drives' "
            'rated torque)'
        )
    effort_limits = [float(x) for x in effort * request.effort_scale]  # as computed: no rounding up

    lower = np.array(model.position_limits[0], dtype=float).ravel()
    upper = np.array(model.position_limits[1], dtype=float).ravel()
    continuous = ~(np.isfinite(lower) & np.isfinite(upper))
    inset = np.minimum(request.limit_inset, 0.25 * np.where(continuous, 0.0, upper - lower))
    low = np.where(continuous, -CONTINUOUS_LIMIT, lower + inset)
    high = np.where(continuous, CONTINUOUS_LIMIT, upper - inset)
    for i, name in enumerate(names):
        if not low[i] < q0[i] < high[i]:
            raise ParameterError(
                f'--q0: {name} = {q0[i]:g} rad is not inside its position limits inset by '
                f'{inset[i]:g} rad, ({low[i]:g}, {high[i]:g}); the controller would stop there'
            )

    velocity = _urdf_limit(model.velocity_limits)
    if request.max_joint_speed is not None:
        speed, speed_source = request.max_joint_speed, '--max-joint-speed'
    elif np.all(np.isnan(velocity)):
        raise ParameterError(
            f'{request.urdf}: no <limit velocity> for any joint; give --max-joint-speed RAD_S '
            "(the fastest joint's rated speed)"
        )
    else:
        fastest = int(np.nanargmax(velocity))
        speed = float(velocity[fastest])
        speed_source = (
            f'{urdf}: the largest <limit velocity> of the joints ({names[fastest]}); a sample '
            'that moved faster is refused as a glitch'
        )

    period = 1.0 / request.rate_hz
    continuous_note = (
        ''
        if not np.any(continuous)
        else f'; continuous joint(s) {", ".join(np.array(names)[continuous])}: '
        f'±{CONTINUOUS_LIMIT:g} rad, no limit in effect'
    )
    armature = (
        'no armature'
        if check.armature is None
        else f'armature {_vector(check.armature)} kg m^2 added to M(q)'
    )
    region = (
        f'within q0 ± {check.half_width:g} rad'
        if check.half_width is not None
        else 'over the whole joint range'
    )
    if check.verified is None:
        closed_loop = 'closed loop NOT run (--no-verify)'
    else:
        closed_loop = (
            f'closed loop in PyBullet ({check.loop}) '
            + ('meets' if check.verified else 'MISSES')
            + f' its goal: max |e| {check.max_error:.3g} rad (goal <= {check.error_goal:g}), '
            f'{check.saturated_share:.1%} of samples at a torque limit '
            f'(goal <= {check.saturation_goal:.0%})'
        )
    q0_source = '--q0' if request.q0_given else 'the middle of the limits'
    backoff = ''
    if check.scale != 1.0:
        backoff = (
            f' times {check.scale:g} (the proposal itself missed the closed-loop goal: max |e| '
            f'{check.proposal_max_error:.3g} rad, {check.proposal_saturated_share:.1%} of '
            'samples at a torque limit)'
        )
    mbar_source = (
        f"ftde check-mbar's proposal{backoff} (full M-bar, n*n row-major) for q0 = "
        f'{_vector(q0)} rad '
        f'({q0_source}), {check.samples} configurations {region}, {armature}; worst TDE '
        f'radius {check.worst_radius:.4f} (goal <= {1.0 - check.margin:g}); {closed_loop}'
    )
    real_arm = 'the real-arm settings of config/controller_ros2_control.yaml'
    values = [
        ArmValue(
            'joints',
            names,
            f'{urdf}: '
            + (
                'the <joint> elements of --joints, in its order'
                if request.joints_given
                else 'its movable <joint> elements, in its order'
            )
            + ': the command order',
        ),
        ArmValue('law', LAW, 'output feedback (positions only), the one check-mbar checked'),
        ArmValue('rate_hz', float(request.rate_hz), '--rate (the driver must run at it too)'),
        ArmValue(
            'thread_priority',
            int(request.thread_priority),
            f"--thread-priority (default {LOOP_PRIORITY}, the real-arm templates'; SCHED_FIFO, "
            'a warning where refused; 0: normal scheduling)',
        ),
        ArmValue(
            'effort_limits',
            effort_limits,
            f'{urdf}: <limit effort> of each joint x {request.effort_scale:g} (--effort-scale)',
        ),
        ArmValue(
            'position_limits.lower',
            [float(x) for x in low],  # not rounded: no limit moves outwards
            f'{urdf}: <limit lower> + {request.limit_inset:g} rad (--limit-inset; at most a '
            f'quarter of the range){continuous_note}',
        ),
        ArmValue(
            'position_limits.upper',
            [float(x) for x in high],
            f'{urdf}: <limit upper> - {request.limit_inset:g} rad (likewise)',
        ),
        ArmValue('max_joint_speed', float(f'{speed:.6g}'), speed_source),
        ArmValue(
            'feedback_timeout',
            float(f'{FEEDBACK_TIMEOUT_PERIODS * period:.6g}'),
            f"{FEEDBACK_TIMEOUT_PERIODS} periods of rate_hz (the templates' 50 ms at 1 kHz)",
        ),
        ArmValue(
            'use_measured_effort',
            bool(request.measured_effort),
            '--measured-effort' if request.measured_effort else 'off (--measured-effort: on)',
        ),
    ]
    if not request.measured_effort:
        values.append(
            ArmValue(
                'command_delay',
                float(f'{period:.6g}'),
                "one period of rate_hz: a command acts at the driver's next cycle "
                "(docs/live_loop.md), as the check's live loop ran",
            )
        )
    values += [
        ArmValue('inertia_bar', _round(matrix), mbar_source),
        ArmValue(
            'tde.filter_time_constant',
            float(check.filter_time_constant),
            "the TDE filter of the check's loop (ft_tde_ob's default)",
        ),
    ]
    values += [ArmValue(name, value, real_arm) for name, value in REAL_ARM_SETTINGS.items()]
    return values


#: the source of a value the schema gives
DEFAULT_SOURCE = "the schema's defaults (the paper's gains: one value for every joint)"


def _default_values(chosen: Mapping[str, Any]) -> List[ArmValue]:
    """Return the schema's defaults of what the law and the hold reference read, setup leaves."""
    from ..config import controller_schema, used_parameters

    schema = controller_schema()
    skip = {'tde.inertia_scale', 'reference.offset'}  # unused: constant M-bar, hold
    out = []
    for name in used_parameters(LAW, REAL_ARM_SETTINGS['reference.type']):
        default = schema[name].default
        if name in chosen or name in skip or default is None:
            continue
        out.append(ArmValue(name, default, DEFAULT_SOURCE))
    return out


#: what to check before the arm moves, the header's last lines
CHECKLIST = (
    "joints are the driver's names, in the order of its effort controller's joints",
    "effort_limits are at or below what the drives may apply (a URDF's are not always the "
    "arm's); start with --effort-scale below 1",
    "position_limits lie inside the hard stops and the driver's own limits, and the pose at "
    'activation inside them',
    'the driver runs at rate_hz, stamps each JointState when it was sampled, and zeroes the '
    'torque when commands stop (JointGroupEffortController does not: README, Safety)',
    'use_measured_effort only if the driver reports the applied torque in N m',
    'M-bar was checked on the URDF (and the armature given), not on the arm: rotor inertia and '
    f'friction differ; watch {topics.CONTROLLER_STATE_RESOLVED} (torque) at the first hold '
    '(docs/real_arm.md, 5)',
    'a hardware emergency stop is within reach',
)


def setup_file(model: Any, request: SetupRequest, check: MbarCheckSummary) -> str:
    """Render the arm's complete controller parameter file (header, then the schema's comments).

    Args: as :func:`arm_values`.

    Returns:
        The file's text: ``controller: ros__parameters:`` with every value the controller
        reads for ``ft_tde_ob`` and a hold reference, under a header of comment lines saying
        where each came from and what to check before the arm moves.

    Raises:
        ParameterError: see :func:`arm_values`; or a value the schema refuses.
    """
    from ..config import controller_schema
    from ..parameters import render_parameter_file

    chosen = arm_values(model, request, check)
    values = chosen + _default_values({value.name: value for value in chosen})
    command = request.command or 'ftde setup'
    lines = [
        f'# Controller parameters for the {len(model.joint_names)} joints of',
        f'#   {request.urdf}, written by',
        *_wrapped(command, '#   ', '#     ', ' \\'),
        '# The controller runs from this file alone, inactive until configured and activated:',
        '#   ros2 run ftde_control controller --ros-args --params-file THIS_FILE \\',
        f'#     -r {topics.JOINT_STATES}:=/<namespace>{topics.JOINT_STATES} \\',
        f'#     -r {topics.EFFORT_COMMANDS}:=/<controller_name>/commands',
        '#   ftde lifecycle controller configure    # validates',
        '#   ftde lifecycle controller activate     # holds the pose measured now, blended in',
        '#   ftde lifecycle controller deactivate   # zero torque, then no more commands',
        '# Where each value comes from:',
    ]
    sources: Dict[str, List[str]] = {}  # source -> its parameters, in order
    for value in values:
        sources.setdefault(value.source, []).append(value.name)
    for source, names in sources.items():
        lines += _wrapped(f'{", ".join(names)}: {source}', '#   ', '#     ')
    lines.append('# Check before the arm moves:')
    for number, item in enumerate(CHECKLIST, 1):
        lines += _wrapped(f'{number}. {item}', '#   ', '#      ')
    lines.append('# The comments below come from the schema (docs/parameters.md).')
    header = '\n'.join(lines) + '\n'
    return render_parameter_file(
        controller_schema(), {value.name: value.value for value in values}, header
    )


def _wrapped(text: str, first: str, rest: str, end: str = '') -> List[str]:
    """Wrap ``text`` to the files' width, ``end`` after every line but the last."""
    import textwrap

    from ..parameters.render import WIDTH

    lines = textwrap.wrap(
        text,
        WIDTH - len(end),
        initial_indent=first,
        subsequent_indent=rest,
        break_long_words=False,
        break_on_hyphens=False,
    )
    return [line + end for line in lines[:-1]] + lines[-1:]


@dataclass(frozen=True)
class LoadedSetup:
    """A parameter file read through the controller's configure path.

    Attributes:
        values: the flat parameters of the file.
        config: the built :class:`~ftde_control.config.ControllerConfig`.
        supervision: the built :class:`~ftde_control.config.supervision.Supervision`.
        warnings: what configure would warn of.
    """

    values: Dict[str, Any]
    config: Any
    supervision: Any
    warnings: Tuple[str, ...]


def load_setup_file(
    path: Union[str, Path], overrides: Optional[Mapping[str, Any]] = None
) -> LoadedSetup:
    """Read a controller parameter file as the controller's ``configure`` does.

    Args:
        path: the file (``controller: ros__parameters:``).
        overrides: values given beside it (``-p name:=value``), flat names.

    Returns:
        :class:`LoadedSetup`.

    Raises:
        ParameterError: what configure would refuse, the parameter named.
    """
    from ..config import build_config, controller_parameters
    from ..config.checks import start_checks
    from ..config.supervision import supervision_from

    values = {**controller_parameters(Path(path)), **dict(overrides or {})}
    config = build_config(values)
    supervision = supervision_from(values, len(config.joints))
    warnings = tuple(start_checks(config, supervision))
    return LoadedSetup(values, config, supervision, warnings)
