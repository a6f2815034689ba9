"""Floquet stability of the trimmed system at one inflow ratio (paper III.B, IV).

Trim (``sim.trim``), linearise the residual over one revolution (``sim.linearization``), Floquet analysis of the
periodic A(psi) (``ident.floquet``) with the frequency branch of every exponent chosen from the dominant harmonic of its
periodic eigenvector (displacements weighted by their label-group energy), then name the modes by participation
(``sim.mode_labels``).

Per mode: the exponent s (rad/s), frequency Im(s)/Omega [per rev], real part Re(s)/Omega [per rev, positive =
unstable], damping ratio -Re(s)/|s| and whether its multiplier is real. A complex pair that becomes two real
multipliers (a "1/rev divergence" when the branch frequency is 1/rev, paper IV) is reported as two branches: the mode
itself carries the less stable branch and ``split_real_part`` the other one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ident.floquet import FloquetResult, floquet
from ident.mode_tracking import modal_assurance_criterion
from ident.periodic_matrix import PeriodicMatrix
from sim.caveats import Caveat, CaveatKind
from sim.errors import ModeNotFoundError
from sim.linearization import DEFAULT_AZIMUTH_SAMPLES, linearize
from sim.mode_labels import LABEL_NAMES, label_groups, participation
from sim.trim import TrimResult, trim_windmill
from sim.wing_finite_elements import uncondense

NEUTRAL_MULTIPLIER_TOLERANCE = 1e-6
SPLIT_SHAPE_CORRELATION = 0.5  # MAC of the displacement shapes above which two real branches are one split pair
CONTINUITY_WEIGHT = 0.5  # weight of the MAC with the previous inflow ratio's mode against the participation fraction


@dataclass(frozen=True, eq=False)
class StabilityMode:
    """One named mode of the coupled system at one inflow ratio."""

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
    shape: np.ndarray  # sampled periodic eigenvector, displacement part (M, n), for tracking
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
    caveats: tuple[Caveat, ...] = ()
    """The trim's caveats and the Floquet analysis's (monodromy not converged, defective multipliers)."""

    def mode(self, label: str) -> StabilityMode:
        for mode in self.modes:
            if mode.label == label:
                return mode
        raise ModeNotFoundError(f"no mode labelled {label!r} at inflow ratio {self.inflow_ratio:.6g}; modes there: "
                                f"{', '.join(m.label for m in self.modes)}")


def analyze_stability(
    model,
    inflow_ratio: float,
    *,
    azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES,
    initial_collective: float | None = None,
    previous: StabilityResult | None = None,
    floquet_tolerance: float = 1e-10,
    wing_element_count: int | None = None,
) -> StabilityResult:
    """Trim, linearise and analyse ``model`` at ``inflow_ratio``; ``previous`` (a neighbouring inflow ratio) keeps
    the labels continuous where participation alone is ambiguous. ``wing_element_count`` N: the wing in N finite
    elements instead of condensed to its tip (``sim.wing_finite_elements``; the modes' shapes then hold the
    6 (N - 1) internal wing coordinates after the model's); None, the default: condensed (paper III.B)."""
    trim = trim_windmill(
        model, inflow_ratio, initial_collective=initial_collective, initial=None if previous is None else previous.trim
    )
    system = linearize(trim.model, trim.displacement, azimuth_samples=azimuth_samples)
    groups = label_groups(trim.model)
    if wing_element_count is not None:
        system, groups = uncondense(trim.model, system, groups, wing_element_count)
    n = system.mass.shape[1]
    displacement_weight = sum(np.diag(g.weight) for g in groups)
    weights = np.concatenate([displacement_weight / np.max(displacement_weight), np.zeros(n)])
    periodic = PeriodicMatrix.from_samples(system.state_matrices, system.period)
    result = floquet(periodic, system.period, tolerance=floquet_tolerance, harmonic_weights=weights)
    modes = _name_modes(result, groups, n, trim.model.parameters.rotor.rotational_speed, previous)
    caveats = tuple(c.at(inflow_ratio) for c in trim.caveats) + _floquet_caveats(result, modes, inflow_ratio)
    return StabilityResult(
        inflow_ratio, trim, result, modes, tuple(g.label for g in groups), system.residual_evaluations, caveats
    )


def _floquet_caveats(result: FloquetResult, modes, inflow_ratio: float) -> tuple[Caveat, ...]:
    caveats = []
    if not result.converged:
        caveats.append(Caveat(
            CaveatKind.NOT_CONVERGED, "Floquet monodromy",
            f"the multipliers' error estimate {result.error_estimate:.2g} stayed above the tolerance at "
            f"{result.steps} steps per revolution; the exponents may be inaccurate", inflow_ratio))
    defective = [m.label for m in modes if bool(result.is_defective[m.floquet_index])]
    if defective:
        caveats.append(Caveat(
            CaveatKind.DEFECTIVE, "Floquet multipliers",
            f"the multipliers of {', '.join(defective)} are numerically part of a Jordan block (two modes "
            "coalescing, e.g. at the onset of a 1/rev split): their eigenvectors and names are unreliable there",
            inflow_ratio))
    return tuple(caveats)


def _name_modes(result: FloquetResult, groups, n: int, omega: float, previous: StabilityResult | None):
    representative = np.flatnonzero(result.is_representative)
    shapes = result.periodic_eigenvectors[:, :n, :]  # (M, n, 2n)
    fractions = participation(groups, shapes[:, :, representative])
    group_labels = [g.label for g in groups]
    azimuth_group = group_labels.index("rotor_speed")
    exponents = result.exponents[representative]
    real = result.is_real_multiplier[representative]
    multipliers = result.multipliers[representative]

    # the neutral rotor-azimuth mode: multiplier 1, azimuth-dominated
    neutral = [
        k
        for k in range(len(representative))
        if abs(multipliers[k] - 1.0) < NEUTRAL_MULTIPLIER_TOLERANCE and fractions[k, azimuth_group] > 0.5
    ]
    neutral = neutral[:1]
    # split pairs: two real branches with the same branch frequency and similar shapes
    units: list[tuple[int, ...]] = []
    used = set(neutral)
    flat = shapes[:, :, representative].reshape(-1, len(representative))
    mac = modal_assurance_criterion(flat, flat)
    real_indices = [k for k in range(len(representative)) if real[k] and k not in used]
    for a_pos, a in enumerate(real_indices):
        if a in used:
            continue
        for b in real_indices[a_pos + 1 :]:
            if b in used:
                continue
            same_frequency = abs(exponents[a].imag - exponents[b].imag) < 1e-6 * omega
            if same_frequency and mac[a, b] > SPLIT_SHAPE_CORRELATION:
                units.append((a, b))
                used.update((a, b))
                break
    units.extend((k,) for k in range(len(representative)) if k not in used)

    # assignment of units to labels by participation (+ continuity with the previous inflow ratio)
    cost = np.zeros((len(units), len(groups)))
    for u, members in enumerate(units):
        cost[u] = -fractions[list(members)].mean(axis=0)
    if previous is not None:
        known = [(j, label) for j, label in enumerate(group_labels) if any(m.label == label for m in previous.modes)]
        if known:
            reference = np.stack([previous.mode(label).shape.reshape(-1) for _, label in known], axis=1)
            leading = flat[:, [members[0] for members in units]]
            continuity = modal_assurance_criterion(leading, reference)  # (units, known labels)
            for column, (j, label) in enumerate(known):
                cost[:, j] -= CONTINUITY_WEIGHT * continuity[:, column]
                # a split pair (two real multipliers of one mode) continues the split pair of the previous point
                # with the same multiplier sign and a similar shape: near k/rev the participation of the locked mode
                # is shared with the rotor modes it locks to, and only this continuity names it
                before = previous.mode(label)
                if before.split_real_part_per_rev is None:
                    continue
                for u, members in enumerate(units):
                    same_sign = np.sign(multipliers[members[0]].real) == np.sign(before.multiplier.real)
                    if len(members) == 2 and same_sign and continuity[u, column] > SPLIT_SHAPE_CORRELATION:
                        cost[u, j] -= 1.0
    rows, columns = linear_sum_assignment(cost)
    modes = []
    if neutral:
        modes.append(
            _mode("rotor_azimuth", (neutral[0],), groups[azimuth_group], result, representative, fractions, shapes, omega)
        )
    for row, column in zip(rows, columns):
        if group_labels[column] not in LABEL_NAMES:  # a group that only takes participation (uncondensed wing)
            continue
        modes.append(_mode(group_labels[column], units[row], groups[column], result, representative, fractions, shapes, omega))
    # more modes than label groups (the higher blade modes of the elastic model): the least damped of the modes left
    # without a label is kept as "other", so that no instability goes unreported
    named = {row for row, column in zip(rows, columns) if group_labels[column] in LABEL_NAMES}
    leftover = [u for u in range(len(units)) if u not in named]
    if leftover:
        worst = max(leftover, key=lambda u: max(exponents[k].real for k in units[u]))
        group = groups[int(np.argmax(fractions[list(units[worst])].mean(axis=0)))]
        modes.append(_mode("other", units[worst], group, result, representative, fractions, shapes, omega))
    order = {label: i for i, label in enumerate(LABEL_NAMES)}
    return tuple(sorted(modes, key=lambda m: order.get(m.label, len(order))))


def _mode(label, members, group, result, representative, fractions, shapes, omega) -> StabilityMode:
    positions = [representative[k] for k in members]
    exponents = [result.exponents[p] for p in positions]
    main = int(np.argmax([e.real for e in exponents]))
    primary = positions[main]
    shift = _group_harmonic(shapes[:, :, primary], group.weight)
    exponent = complex(result.exponents[primary]) + 1j * shift * omega
    if bool(result.is_real_multiplier[primary]) or exponent.imag < 0.0:
        exponent = complex(exponent.real, abs(exponent.imag))
    split = None
    if len(members) == 2:
        split = float(exponents[1 - main].real / omega)
    magnitude = abs(exponent)
    return StabilityMode(
        label=label,
        name=LABEL_NAMES[label],
        exponent=exponent,
        multiplier=complex(result.multipliers[primary]),
        frequency_per_rev=float(exponent.imag / omega),
        real_part_per_rev=float(exponent.real / omega),
        damping_ratio=float(-exponent.real / magnitude) if magnitude > 0 else 0.0,
        real_multiplier=bool(result.is_real_multiplier[primary]),
        split_real_part_per_rev=split,
        participation=fractions[members[main]],
        shape=shapes[:, :, primary],
        floquet_index=int(primary),
    )


def _group_harmonic(shape: np.ndarray, weight: np.ndarray) -> int:
    """Dominant harmonic j of a periodic eigenvector p(t) (M, n) seen through its label group's coordinates.

    The Floquet branch is fixed by the dominant harmonic of the periodic eigenvector (paper IV); measuring it in the
    coordinates that name the mode (the wing mode's modal coordinate, or the rotor's multiblade coordinates) makes
    the branch follow the mode's own motion rather than whichever coordinates happen to be largest. Participation
    does not depend on the branch, so labelling comes first.
    """
    values, vectors = np.linalg.eigh(weight)
    keep = values > 1e-12 * max(values.max(), 1e-300)
    coordinates = shape @ (vectors[:, keep] * np.sqrt(values[keep]))  # (M, r)
    spectrum = np.fft.fft(coordinates, axis=0)
    energy = np.sum(np.abs(spectrum) ** 2, axis=1)
    harmonics = np.fft.fftfreq(shape.shape[0], 1.0 / shape.shape[0]).astype(int)
    best = int(np.argmax(energy + 1e-12 * energy.max() * (harmonics >= 0)))
    return int(harmonics[best])


def critical_crossing(real_parts: np.ndarray) -> int | None:
    """Index k of the first sample where the real part passes from <= 0 (at k - 1) to > 0 (at k), or None."""
    for k in range(1, len(real_parts)):
        if math.isfinite(real_parts[k - 1]) and real_parts[k - 1] <= 0.0 < real_parts[k]:
            return k
    return None
