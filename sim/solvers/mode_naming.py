"""Names of the coupled modes (beta0, beta1, zeta1, b, c, t ...): given by participation where a continuation
starts, then carried by continuity of the Floquet modes from point to point (``ident.floquet_tracking``).

First point: the neutral rotor-azimuth mode (multiplier 1, azimuth participation above one half) is named
``rotor_azimuth``; two real multipliers of the same sign with similar shapes form a split pair (one mode whose
complex pair split on the real axis); units are assigned to the label groups of ``sim.solvers.mode_labels`` by maximum total
participation, less ``FREQUENCY_WEIGHT`` times the relative distance of a unit's frequency from a wing group's
in-vacuo frequency (two coupled wing-rotor modes can share a wing mode's participation almost equally at low inflow;
the one near the wing mode's own frequency is that wing mode); a unit left over (a model with more modes than label groups, such as the elastic blade's higher
modes) is named after the group it participates in most, numbered from 2 (``eta1_2``, ``zeta1_2`` ...), so every mode
has a name and an instability is always reported under one. Each mode's frequency branch is the dominant harmonic of
its periodic eigenvector in its own group's coordinates (paper IV).

Next points: every named mode continues onto the Floquet unit(s) that continue it (``ident.floquet_tracking``:
multiplier and shape continuity, plus the unit's participation in the mode's own group and the frequency at which
that group sees it, ``_character_cost``; through the 1/rev split a mode holds both real branches, the less stable
carrying its real part and boundary). A name follows its mode continuously: through a wide veering, where two
modes hand their characters over gradually, it stays on its branch, so a mode named at low inflow may end with
another group's character (``NamedMode.participation`` says which, and a critical inflow ratio reports its
``dominant_group``). Its frequency branch is the paper's, the
dominant harmonic of its periodic eigenvector in its own group's coordinates, at every point. A continuation whose
cost is high or whose choice is a near tie is reported (``Continuation.ambiguous``) so that the sweep can take a
finer step there; what stays ambiguous at the finest step, and a mode that appears or vanishes, is a caveat of the
point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ident.floquet_tracking import FloquetModes, continue_tracks, multiplier_distance, shape_similarity
from sim.caveats import Caveat, CaveatKind
from sim.errors import ModeNotFoundError
from sim.solvers.floquet_point import FloquetPoint
from sim.solvers.mode_labels import LABEL_NAMES

NEUTRAL_MULTIPLIER_TOLERANCE = 1e-6
MULTIPLIER_SCALE = 0.2
"""Exponent move (per rev) between neighbouring points that costs as much as a change of shape (``ident.
floquet_tracking``) or a quarter of a mode's own-group participation: a name goes with its character where that is
clear, and continuity decides where it is not; a jump to a mode a whole rev away costs 25 times more."""
FREQUENCY_SCALE = 0.2
"""Change of a mode's own-group frequency (per rev) from one point to the next that costs as much as a change of its
multiplier by the tracking's multiplier scale."""
FREQUENCY_WEIGHT = 0.5
"""Weight of a unit's relative frequency distance from a wing group's in-vacuo frequency (capped at 1) against its
participation fraction, in the first point's naming."""
SPLIT_SHAPE_CORRELATION = 0.5
"""MAC of two real units' shapes above which they are one split pair at the first point."""
PARTICIPATION_WEIGHT = 4.0
"""Weight of a unit's missing participation in a mode's own group, 1 - p, in the cost of continuing the mode on it:
through a veering, where two modes hand their characters over, a name goes with its character (a unit with 0.9 of
the chord group's energy is the chord mode rather than one with 0.4 a multiplier step away), while the multiplier
term keeps a name from jumping to a distant mode of similar character."""
FINER_STEP_MOVE = 0.05
"""A continuation in which a mode's exponent or its own-group frequency moves by this much (per rev) or more in one
step is worth a finer step: where two modes' multipliers cross, a fast-moving mode may land on the other."""
LOST_COST = 25.0
"""A continuation of this cost or more at the finest step (the multiplier moved by 0.25/rev) is a lost track."""
HEAVILY_DAMPED = -0.5
"""Re(s)/Omega below which a mode (before and after a step) decays by a factor e^pi per revolution or more: its
continuation does not ask for a finer step, nor is its ambiguity a caveat (its name cannot matter for stability; a
mode that comes back above this is followed again)."""
AMBIGUOUS_MARGIN = 0.05
"""Two tracks whose swapped continuation would cost less than this more are a near tie: worth a finer step, and a
caveat at the finest one."""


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
    """The named next point; ``reasons`` say where the step was ambiguous (a near tie, a lost or new mode: a caveat
    if it stays so at the finest step), ``coarse`` where a mode moved enough to deserve a finer step."""

    named: NamedPoint
    reasons: tuple[str, ...]
    coarse: tuple[str, ...] = ()

    @property
    def ambiguous(self) -> bool:
        return bool(self.reasons)

    @property
    def wants_finer_step(self) -> bool:
        return bool(self.reasons or self.coarse)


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
    neutral = [] if _neutral_unit(point) is None else [_neutral_unit(point)]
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
    expected = point.group_expected_frequency
    for row, members in enumerate(units):
        primary = max(members, key=lambda k: abs(point.multipliers[k]))
        distance = np.abs(point.group_frequency[primary] - expected) / np.where(expected > 0, expected, np.inf)
        cost[row] += FREQUENCY_WEIGHT * np.where(np.isfinite(expected), np.minimum(distance, 1.0), 0.0)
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


def _neutral_unit(point: FloquetPoint) -> int | None:
    """The neutral rotor-azimuth unit: multiplier 1 (the free rotor's azimuth), azimuth participation above half."""
    azimuth = point.group_labels.index("rotor_speed")
    for k in range(point.unit_count):
        if abs(point.multipliers[k] - 1.0) < NEUTRAL_MULTIPLIER_TOLERANCE and point.participation[k, azimuth] > 0.5:
            return k
    return None


def continue_names(previous: NamedPoint, point: FloquetPoint) -> Continuation:
    """The modes of ``point`` named by continuity from ``previous`` (module docstring); the neutral rotor-azimuth
    mode is recognised at every point by its multiplier 1, not tracked."""
    neutral = _neutral_unit(point)
    previous_modes = [m for m in previous.modes if m.label != "rotor_azimuth"]
    tracks = [mode.members for mode in previous_modes]
    keep = [k for k in range(point.unit_count) if k != neutral]
    subset = FloquetModes(point.multipliers[keep], point.tracking_vectors[:, keep])
    continuation = continue_tracks(tracks, _tracking_modes(previous.point), subset,
                                   multiplier_scale=MULTIPLIER_SCALE, track_cost=_character_cost(previous_modes, point,
                                                                                                  keep))
    modes, reasons, caveats, coarse = [], [], [], []
    if neutral is not None:
        modes.append(_mode(point, "rotor_azimuth", (neutral,), 0.0))
    for before, subset_members, cost, margin in zip(previous_modes, continuation.members, continuation.cost,
                                                   continuation.margin):
        members = tuple(keep[k] for k in subset_members)
        if not members:
            caveats.append(Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                                  f"mode {before.label} found no continuation", point.inflow_ratio))
            reasons.append(f"{before.label} lost")
            continue
        damped = (before.real_part_per_rev < HEAVILY_DAMPED and
                  max(point.principal_exponents[k].real for k in members) / point.rotational_speed < HEAVILY_DAMPED)
        if not damped and (cost >= LOST_COST * len(members) or margin < AMBIGUOUS_MARGIN):
            reasons.append(f"{before.label} (cost {cost:.3g}, margin {margin:.3g})")
        elif not damped and _moved(before, point, members) >= FINER_STEP_MOVE:
            coarse.append(before.label)
        primary = max(members, key=lambda k: abs(point.multipliers[k]))
        modes.append(_mode(point, before.label, members,
                           _branch_frequency(point, primary, _group_of(point, before.label), before.exponent.imag)))
    taken = {m.label for m in modes}
    for unit in (keep[k] for k in continuation.new_modes):
        label = _leftover_label(point, unit, taken)
        taken.add(label)
        group = point.group_index(label.rpartition("_")[0])
        modes.append(_mode(point, label, (unit,), point.group_frequency[unit, group]))
        if point.principal_exponents[unit].real / point.rotational_speed >= HEAVILY_DAMPED:
            caveats.append(Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                                  f"mode {label} appeared without a continuation from the previous point",
                                  point.inflow_ratio))
            reasons.append(f"{label} appeared")
    named = NamedPoint(point, _ordered(modes), tuple(caveats) + tuple(_defective_caveats(point, modes)))
    return Continuation(named, tuple(reasons), tuple(coarse))


def with_ambiguity_caveat(continuation: Continuation) -> NamedPoint:
    """The named point with a caveat saying its continuation stayed ambiguous at the finest step."""
    named = continuation.named
    if not continuation.ambiguous:
        return named
    caveat = Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                    f"the continuation from the previous point stayed ambiguous at the finest step: "
                    f"{'; '.join(continuation.reasons)}; names there may have swapped", named.inflow_ratio)
    return NamedPoint(named.point, named.modes, named.caveats + (caveat,))


def _moved(before: NamedMode, point: FloquetPoint, members) -> float:
    """How far (per rev) the mode moved in the step: its exponent (modulo the branch: the multiplier distance of its
    less stable member) or its own-group frequency, whichever moved more."""
    primary = max(members, key=lambda k: abs(point.multipliers[k]))
    distance = float(multiplier_distance(np.array([before.multiplier]), point.multipliers[[primary]])[0, 0])
    frequency = _branch_frequency(point, primary, _group_of(point, before.label), before.exponent.imag)
    return max(distance, abs(frequency - before.exponent.imag) / point.rotational_speed)


def _character_cost(modes, point: FloquetPoint, keep) -> np.ndarray:
    """(modes, kept units): what continuing a mode on a unit costs beyond multiplier and shape continuity, from the
    mode's own label group: ``PARTICIPATION_WEIGHT`` (1 - the unit's participation in it), and
    ((f_unit - f_mode) / (Omega FREQUENCY_SCALE))^2, at most ``LOST_COST``, with f the frequency of the group's
    dominant harmonic (the fixed-frame frequency at which the motion that names the mode is seen): two modes whose
    multipliers meet (frequencies equal modulo Omega, e.g. a wing torsion mode near 1.3/rev and a wing yaw mode near
    3.3/rev) differ in it."""
    omega = point.rotational_speed
    cost = np.zeros((len(modes), len(keep)))
    for row, mode in enumerate(modes):
        group = _group_of(point, mode.label)
        frequency = np.array([_branch_frequency(point, unit, group, mode.exponent.imag) for unit in keep])
        cost[row] = np.minimum(((frequency - mode.exponent.imag) / (omega * FREQUENCY_SCALE)) ** 2, LOST_COST)
        cost[row] += PARTICIPATION_WEIGHT * (1.0 - point.participation[keep, group])
    return cost


def _branch_frequency(point: FloquetPoint, unit: int, group: int, previous_frequency: float) -> float:
    """A unit's frequency as the mode of ``group`` continuing from ``previous_frequency`` (rad/s) sees it: the
    group's dominant harmonic for a complex pair; for a real multiplier, whose branches k Omega / 2 (k even for a
    positive multiplier, odd for a negative one) are all alike, the branch nearest to ``previous_frequency`` (so a
    complex mode locking onto 1/rev splits into 1/rev branches, the paper's "1/rev divergence")."""
    if not point.real_multiplier[unit]:
        return float(point.group_frequency[unit, group])
    omega = point.rotational_speed
    offset = 0.0 if point.multipliers[unit].real > 0 else 0.5 * omega
    k = round((previous_frequency - offset) / omega)
    return abs(offset + max(k, 0) * omega) if offset == 0.0 else abs(offset + k * omega)


def _group_of(point: FloquetPoint, label: str) -> int:
    """The label group whose coordinates fix a mode's frequency branch: its own, or its base group's (eta1_2)."""
    if label in point.group_labels:
        return point.group_index(label)
    return point.group_index(label.rpartition("_")[0])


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

