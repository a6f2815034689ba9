"""Following Floquet modes from one point of a parameter sweep to the next, through veerings and through the split of
a complex pair into two real multipliers.

A mode of a point is a Floquet multiplier Lambda (one per conjugate pair; either member) with its eigenvector v
(the monodromy eigenvector, or any representation of the mode's shape shared by both points). Two distances compare
a mode a of one point with a mode b of the next:

- the multiplier distance d_ab = |log Lambda_a - log Lambda_b| / (2 pi) with the imaginary parts of the logarithms
  wrapped to (-pi, pi] and the conjugate of b equally admissible: the distance of the exponents s T / (2 pi) in per
  rev, free of the branch ambiguity of the frequency (Im s is known only modulo Omega, paper IV), and meaningful for
  heavily damped modes whose multipliers all crowd near 0;
- the shape distance 1 - MAC(v_a, v_b) (Allemang & Brown 1982), again with the conjugate of b admissible.

The cost of continuing a by b is C_ab = (d_ab / multiplier_scale)^2 + shape_weight (1 - MAC_ab), and the
continuation is the assignment of least total cost (``scipy.optimize.linear_sum_assignment``). Eigenvalues move
continuously with the parameter while shapes exchange at a veering, so the multiplier term dominates: a track follows
its eigenvalue branch through a veering and, at a true crossing (equal multipliers), the shape term keeps each mode on
its own branch.

A track is a tuple of one or two mode indices: one for a complex pair or a lone real multiplier, two for the two
real multipliers of a split pair (a complex pair whose multipliers met on the real axis, at k/2 per rev, and split
into two real ones: the "1/rev divergence" when they are positive). A track with two members is assigned member by
member. A track of one member that lands on a real multiplier while a second real multiplier of the same sign is left
without a track, close to the track's previous multiplier (within ``split_scale`` in the distance above), takes it as
its second member: the split. A track of two members that finds only one mode (the two real multipliers met again
and became a complex pair) continues with that one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ident.errors import IdentificationError
from ident.mode_tracking import modal_assurance_criterion

DEFAULT_MULTIPLIER_SCALE = 0.02
"""Multiplier distance (per rev) that costs as much as the shape term of a fully dissimilar shape, when
``shape_weight`` is 1: neighbouring points of a sweep move a mode's exponent by much less."""
DEFAULT_SHAPE_WEIGHT = 1.0
DEFAULT_SPLIT_SCALE = 0.05
"""Largest multiplier distance (per rev) between a track's previous complex multiplier and a second real multiplier
it takes as the other half of its split."""


@dataclass(frozen=True, eq=False)
class FloquetModes:
    """The modes of one point: ``multipliers`` (k,) complex (one per conjugate pair, each real multiplier on its own),
    ``vectors`` (m, k) their shapes as columns in a representation common to the points compared."""

    multipliers: np.ndarray
    vectors: np.ndarray

    def __post_init__(self) -> None:
        multipliers = np.asarray(self.multipliers, dtype=complex)
        vectors = np.asarray(self.vectors)
        if multipliers.ndim != 1 or vectors.ndim != 2 or vectors.shape[1] != multipliers.size:
            raise IdentificationError(
                f"multipliers (k,) and vectors (m, k) must agree, got {multipliers.shape} and {vectors.shape}")
        if not np.all(np.isfinite(multipliers)) or np.any(multipliers == 0.0) or not np.all(np.isfinite(vectors)):
            raise IdentificationError("multipliers must be finite and non-zero, vectors finite")
        object.__setattr__(self, "multipliers", multipliers)
        object.__setattr__(self, "vectors", vectors)

    @property
    def count(self) -> int:
        return int(self.multipliers.size)

    @property
    def is_real(self) -> np.ndarray:
        return np.abs(self.multipliers.imag) <= 1e-8 * np.abs(self.multipliers)


@dataclass(frozen=True)
class TrackContinuation:
    """Where each previous track went: ``members[t]`` the indices of its modes at the new point (one or two; empty
    when it found none), ``cost[t]`` the summed cost of its members, ``margin[t]`` how much more the next best
    choice of its first member would have cost (small: an ambiguous step, worth a finer step), ``new_modes`` the
    modes of the new point continuing no track."""

    members: tuple[tuple[int, ...], ...]
    cost: tuple[float, ...]
    margin: tuple[float, ...]
    new_modes: tuple[int, ...]


def multiplier_distance(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """|log a - log b| / (2 pi) for every pair (a in ``first``, b or conj(b) in ``second``), imaginary parts of the
    logarithms wrapped modulo 2 pi: (len(first), len(second)), per rev."""
    log_a = np.log(np.asarray(first, dtype=complex))[:, None]
    log_b = np.log(np.asarray(second, dtype=complex))[None, :]

    def wrapped(difference):
        angle = np.angle(np.exp(1j * difference.imag))
        return np.hypot(difference.real, angle) / (2.0 * math.pi)

    return np.minimum(wrapped(log_a - log_b), wrapped(log_a - np.conj(log_b)))


def shape_similarity(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """MAC of every column pair, the conjugate of each ``second`` column equally admissible: (k1, k2)."""
    return np.maximum(modal_assurance_criterion(first, second), modal_assurance_criterion(first, np.conj(second)))


def continuation_cost(previous: FloquetModes, current: FloquetModes, *,
                      multiplier_scale: float = DEFAULT_MULTIPLIER_SCALE,
                      shape_weight: float = DEFAULT_SHAPE_WEIGHT) -> np.ndarray:
    """C_ab of every previous mode a and current mode b (module docstring)."""
    if previous.vectors.shape[0] != current.vectors.shape[0]:
        raise IdentificationError(
            f"the shapes of the two points must have the same length, got {previous.vectors.shape[0]} and "
            f"{current.vectors.shape[0]}")
    distance = multiplier_distance(previous.multipliers, current.multipliers)
    similarity = shape_similarity(previous.vectors, current.vectors)
    return (distance / multiplier_scale) ** 2 + shape_weight * (1.0 - similarity)


def continue_tracks(tracks, previous: FloquetModes, current: FloquetModes, *,
                    multiplier_scale: float = DEFAULT_MULTIPLIER_SCALE, shape_weight: float = DEFAULT_SHAPE_WEIGHT,
                    split_scale: float = DEFAULT_SPLIT_SCALE) -> TrackContinuation:
    """Continue ``tracks`` (a sequence of tuples of mode indices of ``previous``) onto the modes of ``current``."""
    tracks = [tuple(int(i) for i in track) for track in tracks]
    used = [i for track in tracks for i in track]
    if any(len(track) not in (1, 2) for track in tracks) or len(set(used)) != len(used) or any(
            not 0 <= i < previous.count for i in used):
        raise IdentificationError("tracks must be disjoint tuples of one or two indices of the previous modes")
    cost = continuation_cost(previous, current, multiplier_scale=multiplier_scale, shape_weight=shape_weight)
    rows = [(t, i) for t, track in enumerate(tracks) for i in track]
    row_cost = cost[[i for _, i in rows]] if rows else np.zeros((0, current.count))
    # the second member of a split pair may find no mode of its own (the pair merged into a complex one): it has a
    # private "no mode" column costing as much as the farthest admissible split partner
    seconds = [r for r, (t, i) in enumerate(rows) if len(tracks[t]) == 2 and i == tracks[t][1]]
    unmatched_cost = (split_scale / multiplier_scale) ** 2 + shape_weight
    padding = np.full((len(rows), len(seconds)), np.inf)
    for column, r in enumerate(seconds):
        padding[r, column] = unmatched_cost
    padded = np.concatenate([row_cost, padding], axis=1)
    finite = np.where(np.isfinite(padded), padded, 1e300)
    assigned_rows, assigned_columns = linear_sum_assignment(finite)
    members: list[list[int]] = [[] for _ in tracks]
    track_cost = [0.0 for _ in tracks]
    for row, column in zip(assigned_rows, assigned_columns):
        if column >= current.count:
            continue  # a second member without a mode: the pair merged
        track = rows[row][0]
        members[track].append(int(column))
        track_cost[track] += float(row_cost[row, column])
    margin = []
    for t, track in enumerate(tracks):
        first_row = rows.index((t, track[0]))
        ordered = np.sort(row_cost[first_row])
        margin.append(float(ordered[1] - ordered[0]) if ordered.size > 1 else math.inf)
    real = current.is_real
    for t, track in enumerate(tracks):  # two members that are not both real cannot be a split pair: keep the better
        if len(members[t]) == 2 and not (real[members[t][0]] and real[members[t][1]]):
            keep = min(members[t], key=lambda column: min(cost[i, column] for i in track))
            members[t] = [keep]
    taken = {column for member in members for column in member}
    free_real = [b for b in range(current.count) if b not in taken and real[b]]
    distance = multiplier_distance(previous.multipliers, current.multipliers)
    for b in free_real:  # a split: a real multiplier left over next to a track whose one member became real
        candidates = []
        for t, track in enumerate(tracks):
            if len(members[t]) != 1 or not real[members[t][0]] or len(track) != 1:
                continue
            partner = members[t][0]
            same_sign = np.sign(current.multipliers[partner].real) == np.sign(current.multipliers[b].real)
            if same_sign and distance[track[0], b] <= split_scale:
                candidates.append((float(cost[track[0], b]), t))
        if candidates:
            _, t = min(candidates)
            members[t].append(b)
            taken.add(b)
            track_cost[t] += float(cost[tracks[t][0], b])
    new_modes = tuple(b for b in range(current.count) if b not in taken)
    return TrackContinuation(tuple(tuple(m) for m in members), tuple(track_cost), tuple(margin), new_modes)
