"""Names of the coupled modes (beta0, beta1, zeta1, b, c, t ...): given by participation where a continuation
starts, then carried by continuity of the Floquet modes from point to point (``ident.floquet_tracking``).

First point: the neutral rotor-azimuth mode (multiplier 1, azimuth participation above one half) is named
``rotor_azimuth``; two real multipliers of the same sign with similar shapes form a split pair (one mode whose
complex pair split on the real axis); units are assigned to the label groups of ``sim.mode_labels`` by maximum total
participation; a unit left over (a model with more modes than label groups, such as the elastic blade's higher
modes) is named after the group it participates in most, numbered from 2 (``eta1_2``, ``zeta1_2`` ...), so every mode
has a name and an instability is always reported under one. Each mode's frequency branch is the dominant harmonic of
its periodic eigenvector in its own group's coordinates (paper IV).

Next points: every named mode continues onto the Floquet unit(s) that continue it (multiplier and shape continuity,
through veerings and through the 1/rev split, where a mode holds both real branches, the less stable carrying its
real part and boundary). Its frequency stays on the branch nearest to the one it had (so curves are continuous and a
name never jumps to another member of a harmonic family). A continuation whose cost is high or whose choice is
ambiguous is reported (``Continuation.ambiguous``) so that the sweep can take a finer step there; what stays
ambiguous at the finest step, and a mode that appears or vanishes, is a caveat of the point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ident.floquet_tracking import FloquetModes, continue_tracks, shape_similarity
from sim.caveats import Caveat, CaveatKind
from sim.errors import ModeNotFoundError
from sim.floquet_point import FloquetPoint
from sim.mode_labels import LABEL_NAMES

NEUTRAL_MULTIPLIER_TOLERANCE = 1e-6
SPLIT_SHAPE_CORRELATION = 0.5
"""MAC of two real units' shapes above which they are one split pair at the first point."""
AMBIGUOUS_COST = 1.0
"""A continuation of this cost or more (a multiplier move of 0.02/rev with the same shape, or a shape that changed
completely) is worth a finer step."""
AMBIGUOUS_MARGIN = 0.05
"""A continuation whose second-best choice costs less than this more is worth a finer step."""


@dataclass(frozen=True)
class NamedMode:
    """A named mode at one point: ``members`` are indices of the point's Floquet units (two for a split pair, the
    first of them ``primary``, the less stable one), the exponent on the mode's frequency branch (rad/s) and the
    figures derived from it, the other branch's real part of a split pair, the participation of its primary unit."""

    label: str
    name: str
    members: tuple[int, ...]
    exponent: complex
    multiplier: complex
    frequency_per_rev: float
    real_part_per_rev: float
    damping_ratio: float
    real_multiplier: bool
    split_real_part_per_rev: float | None
    participation: np.ndarray

    @property
    def primary(self) -> int:
        return self.members[0]

    @property
    def is_split(self) -> bool:
        return len(self.members) == 2


@dataclass(frozen=True, eq=False)
class NamedPoint:
    """A Floquet point with its named modes and the caveats of its naming."""

    point: FloquetPoint
    modes: tuple[NamedMode, ...]
    caveats: tuple[Caveat, ...] = ()

    @property
    def inflow_ratio(self) -> float:
        return self.point.inflow_ratio

    def mode(self, label: str) -> NamedMode:
        for mode in self.modes:
            if mode.label == label:
                return mode
        raise ModeNotFoundError(f"no mode labelled {label!r} at inflow ratio {self.inflow_ratio:.6g}; modes there: "
                                f"{', '.join(m.label for m in self.modes)}")


@dataclass(frozen=True, eq=False)
class Continuation:
    """The named next point, and whether the step was ambiguous (``reasons`` say where)."""

    named: NamedPoint
    reasons: tuple[str, ...]

    @property
    def ambiguous(self) -> bool:
        return bool(self.reasons)


def _tracking_modes(point: FloquetPoint) -> FloquetModes:
    return FloquetModes(point.multipliers, point.tracking_vectors)


def _mode(point: FloquetPoint, label: str, members, frequency: float) -> NamedMode:
    """The named mode of ``members`` with the branch frequency ``frequency`` (rad/s, >= 0)."""
    members = sorted(members, key=lambda k: -abs(point.multipliers[k]))  # the less stable first
    primary = members[0]
    omega = point.rotational_speed
    exponent = complex(point.principal_exponents[primary].real, frequency)
    magnitude = abs(exponent)
    split = None if len(members) == 1 else float(point.principal_exponents[members[1]].real / omega)
    return NamedMode(
        label=label,
        name=_name_of(label),
        members=tuple(int(m) for m in members),
        exponent=exponent,
        multiplier=complex(point.multipliers[primary]),
        frequency_per_rev=float(frequency / omega),
        real_part_per_rev=float(exponent.real / omega),
        damping_ratio=float(-exponent.real / magnitude) if magnitude > 0 else 0.0,
        real_multiplier=bool(point.real_multiplier[primary]),
        split_real_part_per_rev=split,
        participation=np.array(point.participation[primary]),
    )


def _name_of(label: str) -> str:
    if label in LABEL_NAMES:
        return LABEL_NAMES[label]
    base, _, number = label.rpartition("_")
    if base in LABEL_NAMES and number.isdigit():
        return f"{LABEL_NAMES[base]} ({number})"
    return label


def _leftover_label(point: FloquetPoint, unit: int, taken: set[str]) -> str:
    """``<group>_<k>`` for the group the unit participates in most, k from 2 up, not yet taken."""
    order = np.argsort(-point.participation[unit])
    group = next((point.group_labels[j] for j in order if point.group_labels[j] in LABEL_NAMES),
                 point.group_labels[order[0]])
    k = 2
    while f"{group}_{k}" in taken:
        k += 1
    return f"{group}_{k}"


def name_first_point(point: FloquetPoint) -> NamedPoint:
    """Names by participation (module docstring) at the point where a continuation starts."""
    labels = point.group_labels
    fractions = point.participation
    count = point.unit_count
    azimuth = labels.index("rotor_speed")
    neutral = [k for k in range(count) if abs(point.multipliers[k] - 1.0) < NEUTRAL_MULTIPLIER_TOLERANCE
               and fractions[k, azimuth] > 0.5][:1]
    used = set(neutral)
    units: list[tuple[int, ...]] = []
    real = [k for k in range(count) if point.real_multiplier[k] and k not in used]
    similarity = shape_similarity(point.tracking_vectors, point.tracking_vectors)
    for position, a in enumerate(real):
        if a in used:
            continue
        for b in real[position + 1:]:
            same_sign = np.sign(point.multipliers[a].real) == np.sign(point.multipliers[b].real)
            if b not in used and same_sign and similarity[a, b] > SPLIT_SHAPE_CORRELATION:
                units.append((a, b))
                used.update((a, b))
                break
    units.extend((k,) for k in range(count) if k not in used)
    cost = np.stack([-fractions[list(members)].mean(axis=0) for members in units])
    rows, columns = linear_sum_assignment(cost)
    modes = []
    if neutral:
        modes.append(_mode(point, "rotor_azimuth", neutral, 0.0))
    named_rows = set()
    for row, column in zip(rows, columns):
        label = labels[column]
        if label not in LABEL_NAMES:  # a group that only takes participation (uncondensed wing coordinates)
            continue
        named_rows.add(row)
        members = units[row]
        primary = max(members, key=lambda k: abs(point.multipliers[k]))
        modes.append(_mode(point, label, members, point.group_frequency[primary, column]))
    taken = {m.label for m in modes}
    for row, members in enumerate(units):
        if row in named_rows:
            continue
        primary = max(members, key=lambda k: abs(point.multipliers[k]))
        label = _leftover_label(point, primary, taken)
        taken.add(label)
        group = point.group_index(label.rpartition("_")[0])
        modes.append(_mode(point, label, members, point.group_frequency[primary, group]))
    return NamedPoint(point, _ordered(modes), tuple(_defective_caveats(point, modes)))


def continue_names(previous: NamedPoint, point: FloquetPoint) -> Continuation:
    """The modes of ``point`` named by continuity from ``previous`` (module docstring)."""
    tracks = [mode.members for mode in previous.modes]
    continuation = continue_tracks(tracks, _tracking_modes(previous.point), _tracking_modes(point))
    omega = point.rotational_speed
    modes, reasons, caveats = [], [], []
    for before, members, cost, margin in zip(previous.modes, continuation.members, continuation.cost,
                                            continuation.margin):
        if not members:
            caveats.append(Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                                  f"mode {before.label} found no continuation", point.inflow_ratio))
            reasons.append(f"{before.label} lost")
            continue
        if cost >= AMBIGUOUS_COST * len(members) or margin < AMBIGUOUS_MARGIN:
            reasons.append(f"{before.label} (cost {cost:.3g}, margin {margin:.3g})")
        primary = max(members, key=lambda k: abs(point.multipliers[k]))
        modes.append(_mode(point, before.label, members,
                           _nearest_branch(point.principal_exponents[primary], bool(point.real_multiplier[primary]),
                                           before.exponent.imag, omega)))
    taken = {m.label for m in modes}
    for unit in continuation.new_modes:
        label = _leftover_label(point, unit, taken)
        taken.add(label)
        group = point.group_index(label.rpartition("_")[0])
        modes.append(_mode(point, label, (unit,), point.group_frequency[unit, group]))
        caveats.append(Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                              f"mode {label} appeared without a continuation from the previous point",
                              point.inflow_ratio))
        reasons.append(f"{label} appeared")
    named = NamedPoint(point, _ordered(modes), tuple(caveats) + tuple(_defective_caveats(point, modes)))
    return Continuation(named, tuple(reasons))


def with_ambiguity_caveat(continuation: Continuation) -> NamedPoint:
    """The named point with a caveat saying its continuation stayed ambiguous at the finest step."""
    named = continuation.named
    if not continuation.ambiguous:
        return named
    caveat = Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                    f"the continuation from the previous point stayed ambiguous at the finest step: "
                    f"{'; '.join(continuation.reasons)}; names there may have swapped", named.inflow_ratio)
    return NamedPoint(named.point, named.modes, named.caveats + (caveat,))


def _nearest_branch(principal: complex, real: bool, previous_frequency: float, omega: float) -> float:
    """|Im s| of the branch of ``principal`` (or its conjugate) nearest to ``previous_frequency`` (rad/s)."""
    candidates = []
    for sign in ((1.0,) if real else (1.0, -1.0)):
        k = round((previous_frequency - sign * principal.imag) / omega)
        for shift in (k - 1, k, k + 1):
            candidates.append(sign * principal.imag + shift * omega)
    best = min(candidates, key=lambda f: (abs(f - previous_frequency), -f))
    return abs(best)


def _defective_caveats(point: FloquetPoint, modes) -> list[Caveat]:
    defective = [m.label for m in modes if any(point.defective[k] for k in m.members)]
    if not defective:
        return []
    return [Caveat(CaveatKind.DEFECTIVE, "Floquet multipliers",
                   f"the multipliers of {', '.join(defective)} are numerically part of a Jordan block (two modes "
                   "coalescing, e.g. at the onset of a 1/rev split): their eigenvectors are unreliable there",
                   point.inflow_ratio)]


def _ordered(modes) -> tuple[NamedMode, ...]:
    order = {label: i for i, label in enumerate(LABEL_NAMES)}

    def key(mode: NamedMode):
        base, _, number = mode.label.rpartition("_")
        if mode.label in order:
            return (order[mode.label], 0)
        if base in order and number.isdigit():
            return (order[base], int(number))
        return (len(order), 0)

    return tuple(sorted(modes, key=key))

