# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
r"""Choosing the constant M̄ of TDE for an arm: condition (A5) and the TDE error map.

Pure numpy (no scipy: ftde_control does not depend on it). It works on any model with
``mass_matrix(q) -> (n, n)`` (kg·m²) and, if it has them, ``position_limits = (lower, upper)``
(rad), e.g.
:class:`ftde_control.models.UrdfModel` and :class:`ftde_control.models.TwoLinkModel`.

The TDE error map
-----------------
Plant (1) ``M(q) q̈ + N = τ`` (N: Coriolis, gravity, disturbance, slowly varying), law (6)
``τ_k = M̄ (b_k − ŵ_k)`` with ``b_k = q̈_d + v`` the bracket of (12)/(22), held over
``[t_k, t_k + L]``. Write ``P = M(q)⁻¹ M̄``. The acceleration over the period is

    a_k = P (b_k − ŵ_k) − M⁻¹N.

TDE (:mod:`ftde_control.core.tde`, eq. (5) derived from (2)–(4)) forms the raw estimate
``ā_k − M̄⁻¹τ_k = a_k − b_k + ŵ_k`` one period late and low-passes it,
``ŵ_{k+1} = ŵ_k + β (raw − ŵ_k)``, ``β = 1 − exp(−L/T_w)`` (β = 1 without filter). So

    ŵ_{k+1} = ŵ_k + β (d_k − P ŵ_k),        d_k = (P − I) b_k − M⁻¹N,

and the deviation ``s = ŵ − P⁻¹d`` from the estimate that would cancel the uncertainty obeys,
for b and N locally constant (the forcing terms ς1, ς2 of (A4)),

    s_{k+1} = (I − β M⁻¹M̄) s_k.                                        (TDE error map)

With β = 1 this is the paper's (A4), ``δ_t = E δ_{t−L} + …`` with ``E = I − M⁻¹M̄``: the
acceleration error ``δ_k = a_k − b_k = −P s_k`` obeys ``δ_{k+1} = P (I − βP) P⁻¹ δ_k``, the
same spectrum. The estimate converges iff the *spectral radius* of this map is < 1, which is
what (A5) is meant to guarantee: ``‖E‖₂ < 1`` is a sufficient condition only, and a poor one
on a coupled arm, because ``P`` is not symmetric: ``‖I − P‖₂`` can be large where every
eigenvalue of ``P`` is in the stable range (the full M(q0) of the iiwa scores 8.85 and
converges; the one diagonal that passes diverges).

The eigenvalues λ of ``P = M⁻¹M̄`` are those of the symmetric pencil ``(M̄, M)``: real and > 0
for symmetric positive definite M̄ and M. The map decouples into modes with
``1 − βλ``: stable iff ``0 < λ < 2/β``.

FT-TDE-OB feeds TDE the observer's acceleration instead (:mod:`ftde_control.core.observer`):
the observer's input is ``M̄⁻¹τ + ŵ = b``, its prediction error is driven by ``a − b = −P s``
and TDE integrates its innovation r with gain ``β k2 / L``. Per mode λ of P the error
``(q − q̂, q̇ − q̂̇, −λ s)`` obeys

    z_{k+1} = (I − K_λ C) F z_k,   F = [[1, L, L²/2], [0, 1, L], [0, 0, 1]],
    K_λ = (k1, k2, λ β k2 / L)ᵀ,   C = (1, 0, 0),

which is :func:`ftde_control.core.stability.observer_tde_error_matrix` with β replaced by λβ
(λ = 1: the model is exact). For the paper's observer, T_w = 4 ms at 1 kHz its radius is 0.75
at λ = 1 and < 1 for 0 < λ < about 4.3.

In both cases the radius of one mode is a function ρ(λ) that falls and then rises, so the
worst radius over a set of configurations is ``max(ρ(λ_min), ρ(λ_max))`` over the extreme
eigenvalues of the pencils: minimising it over M̄ is minimising the spread ``λ_max/λ_min`` of
``M(q)⁻¹M̄`` over the configurations (the shape of M̄), then choosing its scale.

What the map leaves out: the outer loop v. In closed loop the filtered TDE and v also need λ
not too *small* (v's gain is multiplied by λ; the 1-DOF tolerance measured for FT-TDE-OB is
λ in about 0.3–3), which is why a diagonal M̄ fails on the coupled iiwa near a pose where the

The code: :mod:`.error_map` (:class:`TdeLoop`, the map of a law at a period),
:mod:`.evaluate` (sampling configurations, a work pose, the rotor inertia added to M(q),
(A5) and the map's radius over them, the worst case of one M̄) and :mod:`.propose`
(:func:`propose_mbar`, :func:`yaml_snippet`). Every name is imported from
here, ``ftde_control.analysis.mbar``, as before the split.
"""

from .error_map import TDE_LAWS, TdeLoop
from .evaluate import (
    CONTINUOUS_RANGE,
    A5Point,
    ArmatureModel,
    WorstCase,
    a5_norm,
    sample_configurations,
    work_configuration,
    worst_case,
)
from .propose import MbarProposal, Objective, propose_mbar, yaml_snippet

__all__ = [
    'CONTINUOUS_RANGE',
    'TDE_LAWS',
    'A5Point',
    'ArmatureModel',
    'MbarProposal',
    'Objective',
    'TdeLoop',
    'WorstCase',
    'a5_norm',
    'propose_mbar',
    'sample_configurations',
    'work_configuration',
    'worst_case',
    'yaml_snippet',
]
