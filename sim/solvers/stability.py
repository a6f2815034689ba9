"""Floquet stability of the trimmed system at one inflow ratio (paper III.B, IV).

``analyze_point``: trim (``sim.solvers.trim``), linearise the residual over one revolution (``sim.solvers.linearization``), Floquet
analysis of the periodic A(psi) (``ident.floquet``), participation of every label group (``sim.solvers.mode_labels``): a
``sim.solvers.floquet_point.FloquetPoint``, the same whatever was analysed before (so points can be computed in any order,
in parallel, and cached). ``analyze_stability`` names its modes (``sim.solvers.mode_naming``): by continuity from
``previous`` (a neighbouring analysis), or, without one, by participation.

Per mode: the exponent s (rad/s), frequency Im(s)/Omega [per rev], real part Re(s)/Omega [per rev, positive =
unstable], damping ratio -Re(s)/|s| and whether its multiplier is real. A complex pair that becomes two real
multipliers (a "1/rev divergence" when the branch frequency is 1/rev, paper IV) is one mode with two branches: the
mode itself carries the less stable branch and ``split_real_part`` the other one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ident.floquet import FloquetResult, floquet
from ident.periodic_matrix import PeriodicMatrix
from sim.caveats import Caveat, CaveatKind
from sim.errors import ModeNotFoundError
from sim.solvers.floquet_point import FloquetPoint, floquet_point
from sim.solvers.linearization import DEFAULT_AZIMUTH_SAMPLES, linearize
from sim.solvers.mode_labels import label_groups, participation
from sim.solvers.mode_naming import NamedMode, NamedPoint, continue_names, name_first_point, with_ambiguity_caveat
from sim.solvers.trim import TrimResult, trim_windmill


@dataclass(frozen=True, eq=False)
class StabilityMode:
    """One named mode of the coupled system at one inflow ratio (``sim.solvers.mode_naming.NamedMode`` with its shape)."""

    label: str
    name: str
    exponent: complex  # rad/s, branch chosen
    multiplier: complex
    frequency_per_rev: float
    real_part_per_rev: float
    damping_ratio: float
    real_multiplier: bool
    split_real_part_per_rev: float | None
    participation: np.ndarray  # fraction per label group (same order as ``StabilityResult.group_labels``)
    shape: np.ndarray  # sampled periodic eigenvector, displacement part (M, n), of the less stable branch
    floquet_index: int  # index of the (less stable) Floquet mode in ``StabilityResult.floquet``

    @property
    def is_split(self) -> bool:
        return self.split_real_part_per_rev is not None


@dataclass(frozen=True, eq=False)
class StabilityResult:
    """Trim, Floquet result and named modes at one inflow ratio."""

    inflow_ratio: float
    trim: TrimResult
    floquet: FloquetResult
    modes: tuple[StabilityMode, ...]
    group_labels: tuple[str, ...]
    residual_evaluations: int
    caveats: tuple[Caveat, ...]
    """The trim's caveats, the Floquet analysis's (monodromy not converged, defective multipliers) and the naming's."""
    named: NamedPoint
    """The compact point and its names, from which a neighbouring analysis continues the names."""

    def mode(self, label: str) -> StabilityMode:
        for mode in self.modes:
            if mode.label == label:
                return mode
        raise ModeNotFoundError(f"no mode labelled {label!r} at inflow ratio {self.inflow_ratio:.6g}; modes there: "
                                f"{', '.join(m.label for m in self.modes)}")


@dataclass(frozen=True, eq=False)
class PointAnalysis:
    """What ``analyze_point`` computes: the compact point, and the trim and full Floquet result behind it."""

    point: FloquetPoint
    trim: TrimResult
    floquet: FloquetResult


def analyze_point(
    model,
    inflow_ratio: float,
    *,
    azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES,
    floquet_tolerance: float = 1e-10,
    wing_element_count: int | None = None,
) -> PointAnalysis:
    """Trim, linearise and analyse ``model`` at ``inflow_ratio``, from a cold start (the result does not depend on
    what was analysed before). ``wing_element_count`` N: the model with its wing in N finite elements instead of
    condensed to its tip (``sim.structure.wing_finite_elements``; shapes and tracking coordinates then hold the 6 (N - 1)
    internal wing coordinates after the model's); None, the default: the model's own wing."""
    if wing_element_count is not None and wing_element_count != model.wing_element_count:
        model = model.with_wing_elements(wing_element_count)
    trim = trim_windmill(model, inflow_ratio)
    system = linearize(trim.model, trim.displacement, azimuth_samples=azimuth_samples)
    groups = label_groups(trim.model)
    tracking = trim.model.tracking_map()
    n = system.mass.shape[1]
    displacement_weight = sum(np.diag(g.weight) for g in groups)
    weights = np.concatenate([displacement_weight / np.max(displacement_weight), np.zeros(n)])
    periodic = PeriodicMatrix.from_samples(system.state_matrices, system.period)
    result = floquet(periodic, system.period, tolerance=floquet_tolerance, harmonic_weights=weights,
                     passage_symmetry=system.state_passage_symmetry, passages=system.passages)
    units = np.flatnonzero(result.is_representative)
    fractions = participation(groups, result.periodic_eigenvectors[:, :n, units])
    caveats = tuple(c.at(inflow_ratio) for c in trim.caveats) + _floquet_caveats(result, inflow_ratio)
    point = floquet_point(inflow_ratio, trim.collective, result, groups, fractions, tracking,
                          system.residual_evaluations, caveats)
    return PointAnalysis(point, trim, result)


def analyze_stability(
    model,
    inflow_ratio: float,
    *,
    azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES,
    previous: StabilityResult | NamedPoint | None = None,
    floquet_tolerance: float = 1e-10,
    wing_element_count: int | None = None,
) -> StabilityResult:
    """``analyze_point`` with the modes named: by continuity from ``previous`` (the analysis of a neighbouring
    inflow ratio, named the same way; ``sim.workflows.sweep.analyze_by_continuation`` starts the chain at low inflow), or by
    participation alone without it."""
    analysis = analyze_point(model, inflow_ratio, azimuth_samples=azimuth_samples,
                             floquet_tolerance=floquet_tolerance, wing_element_count=wing_element_count)
    if previous is None:
        named = name_first_point(analysis.point)
    else:
        before = previous.named if isinstance(previous, StabilityResult) else previous
        named = with_ambiguity_caveat(continue_names(before, analysis.point))
    return stability_result(analysis, named)


def stability_result(analysis: PointAnalysis, named: NamedPoint) -> StabilityResult:
    """The StabilityResult of an analysed point and its names."""
    n = analysis.floquet.periodic_eigenvectors.shape[1] // 2
    indices = analysis.point.floquet_indices
    modes = tuple(_stability_mode(mode, analysis.floquet, indices, n) for mode in named.modes)
    return StabilityResult(analysis.point.inflow_ratio, analysis.trim, analysis.floquet, modes,
                           analysis.point.group_labels, analysis.point.residual_evaluations,
                           analysis.point.caveats + named.caveats, named)


def _stability_mode(mode: NamedMode, result: FloquetResult, indices: np.ndarray, n: int) -> StabilityMode:
    index = int(indices[mode.primary])
    return StabilityMode(mode.label, mode.name, mode.exponent, mode.multiplier, mode.frequency_per_rev,
                         mode.real_part_per_rev, mode.damping_ratio, mode.real_multiplier, mode.split_real_part_per_rev,
                         mode.participation, result.periodic_eigenvectors[:, :n, index], index)


def _floquet_caveats(result: FloquetResult, inflow_ratio: float) -> tuple[Caveat, ...]:
    if result.converged:
        return ()
    return (Caveat(
        CaveatKind.NOT_CONVERGED, "Floquet monodromy",
        f"the multipliers' error estimate {result.error_estimate:.2g} stayed above the tolerance at "
        f"{result.steps} steps per revolution; the exponents may be inaccurate", inflow_ratio),)


def critical_crossing(real_parts: np.ndarray) -> int | None:
    """Index k of the first sample where the real part passes from <= 0 (at k - 1) to > 0 (at k), or None."""
    for k in range(1, len(real_parts)):
        if math.isfinite(real_parts[k - 1]) and real_parts[k - 1] <= 0.0 < real_parts[k]:
            return k
    return None
