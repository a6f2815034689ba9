"""Following Floquet modes from one point of a parameter sweep to the next, through veerings and through the split of
a complex pair into two real multipliers.

A mode of a point is a Floquet multiplier Lambda (one per conjugate pair; either member) with its eigenvector v
(the monodromy eigenvector, or any representation of the mode's shape shared by both points). Two distances compare
a mode a of one point with a mode b of the next:

- the multiplier distance d_ab = |log Lambda_a - log Lambda_b| / (2 pi) with the imaginary parts of the logarithms
  wrapped to (-pi, pi] and the conjugate of b equally admissible: the distance of the exponents s T / (2 pi) in per
  rev, free of the branch ambiguity of the frequency (Im s is known only modulo Omega, paper IV), and meaningful for
  heavily damped modes whose multipliers all crowd near 0;
- the shape distance 1 - MAC(v_a, v_b) (Allemang & Brown 1982), again with the conjugate of b admissible;
- optionally, the character distance: half the summed absolute difference of the modes' participation fractions in
  named groups of coordinates (0 for the same character, 1 for disjoint ones), which does not depend on the branch,
  the normalisation or the coordinates of a point.

The cost of continuing a by b is C_ab = (d_ab / multiplier_scale)^2 + shape_weight (1 - MAC_ab) + character_weight
p_ab, and the continuation is the assignment of least total cost (``scipy.optimize.linear_sum_assignment``). The
multiplier term keeps a track from jumping to a distant mode; where two modes' multipliers meet (a true crossing, or
a coincidence modulo the branch: two modes whose frequencies differ by a multiple of Omega have equal multipliers) the
shape and character terms keep each on its own mode. A veering whose gap is small against ``multiplier_scale``, where
the two modes exchange their character, is followed by character; a wide one by the eigenvalue branch.

A track is a tuple of one or two mode indices: one for a complex pair or a lone real multiplier, two for the two
real multipliers of a split pair (a complex pair whose multipliers met on the real axis, at k/2 per rev, and split
into two real ones: the "1/rev divergence" when they are positive). A track with two members is assigned member by
member. A track of one complex member that lands on a real multiplier has split (a complex pair cannot become one
real multiplier): it takes a second real multiplier of the same sign, assigned together with every other track's
mode (a neighbouring mode of similar multiplier does not take it), when the pair's mean exponent real part is that of
the previous complex pair within ``split_scale`` per rev (the trace of the pair's 2 x 2 block, the sum of the
exponents, is continuous through the split while the multipliers themselves move apart like the square root of the
distance from it); where two tracks could claim the same multipliers, the better mean continues. A track of two
members that finds only one mode, complex (the two real multipliers met again and became a complex pair), continues
with that one; one that keeps one real member takes a real multiplier left over within ``SPLIT_BRANCH_MOVE`` of its
other member.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ident.errors import IdentificationError
from ident.mode_tracking import modal_assurance_criterion

DEFAULT_MULTIPLIER_SCALE = 0.05
"""Multiplier distance (per rev) that costs as much as the shape term of a fully dissimilar shape, when
``shape_weight`` is 1: neighbouring points of a sweep move a mode's exponent by much less."""
DEFAULT_SHAPE_WEIGHT = 0.5
DEFAULT_CHARACTER_WEIGHT = 4.0
DEFAULT_SPLIT_SCALE = 0.05
"""Largest difference (per rev) between the mean exponent real part of a split pair and that of the complex pair it
came from."""
SPLIT_BRANCH_MOVE = 0.25
"""Largest move (per rev) of a split pair's second real multiplier in one step for which a left-over real multiplier
is taken as it."""


@dataclass(frozen=True, eq=False)
class FloquetModes:
    """The modes of one point: ``multipliers`` (k,) complex (one per conjugate pair, each real multiplier on its own),
    ``vectors`` (m, k) their shapes as columns in a representation common to the points compared."""

    multipliers: np.ndarray
    vectors: np.ndarray
    participation: np.ndarray | None = None  # (k, g) fractions of named coordinate groups, rows summing to 1

    def __post_init__(self) -> None:
        multipliers = np.asarray(self.multipliers, dtype=complex)
        vectors = np.asarray(self.vectors)
        if self.participation is not None:
            fractions = np.asarray(self.participation, dtype=float)
            if fractions.ndim != 2 or fractions.shape[0] != multipliers.size or not np.all(np.isfinite(fractions)):
                raise IdentificationError(f"participation must be (k, g) finite fractions, got {fractions.shape}")
            object.__setattr__(self, "participation", fractions)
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
    when it found none), ``cost[t]`` the summed cost of its members, ``margin[t]`` how much the total cost would rise
    if track t swapped its first member with that of any other track (small: a near tie between two assignments, an
    ambiguous step worth a finer one; infinite when there is no other track), ``new_modes`` the modes of the new
    point continuing no track."""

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
                      shape_weight: float = DEFAULT_SHAPE_WEIGHT,
                      character_weight: float = DEFAULT_CHARACTER_WEIGHT) -> np.ndarray:
    """C_ab of every previous mode a and current mode b (module docstring); the character term where both points
    give participation fractions."""
    if previous.vectors.shape[0] != current.vectors.shape[0]:
        raise IdentificationError(
            f"the shapes of the two points must have the same length, got {previous.vectors.shape[0]} and "
            f"{current.vectors.shape[0]}")
    distance = multiplier_distance(previous.multipliers, current.multipliers)
    similarity = shape_similarity(previous.vectors, current.vectors)
    cost = (distance / multiplier_scale) ** 2 + shape_weight * (1.0 - similarity)
    if previous.participation is not None and current.participation is not None:
        if previous.participation.shape[1] != current.participation.shape[1]:
            raise IdentificationError("the two points' participation fractions must be over the same groups")
        character = 0.5 * np.abs(previous.participation[:, None, :] - current.participation[None, :, :]).sum(axis=2)
        cost = cost + character_weight * character
    return cost


def continue_tracks(tracks, previous: FloquetModes, current: FloquetModes, *,
                    multiplier_scale: float = DEFAULT_MULTIPLIER_SCALE, shape_weight: float = DEFAULT_SHAPE_WEIGHT,
                    character_weight: float = DEFAULT_CHARACTER_WEIGHT,
                    split_scale: float = DEFAULT_SPLIT_SCALE,
                    track_cost: np.ndarray | None = None) -> TrackContinuation:
    """Continue ``tracks`` (a sequence of tuples of mode indices of ``previous``) onto the modes of ``current``;
    ``track_cost`` (tracks, current modes) is added to the cost of every member of a track (what a caller knows of
    a track beyond its modes, e.g. the frequency its name has been seen at)."""
    tracks = [tuple(int(i) for i in track) for track in tracks]
    used = [i for track in tracks for i in track]
    if any(len(track) not in (1, 2) for track in tracks) or len(set(used)) != len(used) or any(
            not 0 <= i < previous.count for i in used):
        raise IdentificationError("tracks must be disjoint tuples of one or two indices of the previous modes")
    cost = continuation_cost(previous, current, multiplier_scale=multiplier_scale, shape_weight=shape_weight,
                             character_weight=character_weight)
    if track_cost is not None:
        track_cost = np.asarray(track_cost, dtype=float)
        if track_cost.shape != (len(tracks), current.count):
            raise IdentificationError(f"track_cost must be (tracks, current modes) = ({len(tracks)}, "
                                      f"{current.count}), got {track_cost.shape}")
    rows = [(t, i) for t, track in enumerate(tracks) for i in track]
    row_cost = cost[[i for _, i in rows]] if rows else np.zeros((0, current.count))
    if track_cost is not None and rows:
        row_cost = row_cost + track_cost[[t for t, _ in rows]]
    unmatched_cost = (2.0 * split_scale / multiplier_scale) ** 2 + shape_weight + character_weight
    seconds = [r for r, (t, i) in enumerate(rows) if len(tracks[t]) == 2 and i == tracks[t][1]]
    members, summed = _assign(rows, row_cost, seconds, unmatched_cost, len(tracks), current.count)
    real = current.is_real
    log_radius = np.log(np.abs(current.multipliers)) / (2.0 * math.pi)  # exponent real part T / (2 pi): per rev
    previous_log_radius = np.log(np.abs(previous.multipliers)) / (2.0 * math.pi)

    def split_partners(t: int, first: int) -> tuple[np.ndarray, np.ndarray]:
        """(admissible, mismatch) per mode as the second real multiplier of track t's complex pair split onto
        ``first``: real, of the same sign, and the pair's mean exponent real part that of the complex pair within
        ``split_scale`` (the mismatch)."""
        same_sign = np.sign(current.multipliers.real) == np.sign(current.multipliers[first].real)
        mismatch = np.abs(0.5 * (log_radius + log_radius[first]) - previous_log_radius[tracks[t][0]])
        admissible = real & same_sign & (mismatch <= split_scale)
        admissible[first] = False
        return admissible, mismatch

    # A complex pair cannot become one real multiplier: a track whose complex member landed on a real one has split,
    # and its second real multiplier is assigned together with every other track's mode (not only taken when left
    # over, where a neighbouring track of similar multiplier may have taken it). The first member stays where it
    # landed; the second may find none (the split seen from a point where the other branch is not yet real).
    # Two tracks may claim one real multiplier (a neighbour of similar multiplier that landed on the other branch):
    # the claims are taken in the order of how well the pair's mean exponent real part continues the complex pair's
    # (the trace of the pair's block is continuous through a split), and a claim that overlaps an accepted one is not
    # a split.
    claims = []
    for t, track in enumerate(tracks):
        if len(track) != 1 or previous.is_real[track[0]] or len(members[t]) != 1 or not real[members[t][0]]:
            continue
        first = members[t][0]
        partners, mismatch = split_partners(t, first)
        if partners.any():
            claims.append((float(mismatch[partners].min()), t, first, partners))
    splitting, claimed = [], np.zeros(current.count, dtype=bool)
    for _, t, first, partners in sorted(claims, key=lambda claim: claim[:2]):
        if not claimed[first] and not (partners & claimed).any():
            splitting.append(t)
            claimed[first] = True
            claimed |= partners
    if splitting:
        forced_cost = row_cost.copy()
        extra_rows, extra_cost = [], []
        for t in splitting:
            first = members[t][0]
            row = rows.index((t, tracks[t][0]))
            forced_cost[row] = np.where(np.arange(current.count) == first, row_cost[row], np.inf)
            extra_rows.append((t, tracks[t][0]))
            extra_cost.append(np.where(split_partners(t, first)[0], row_cost[row], np.inf))
        split_rows = rows + extra_rows
        split_cost = np.vstack([forced_cost, np.array(extra_cost)])
        split_seconds = seconds + list(range(len(rows), len(split_rows)))
        members, summed = _assign(split_rows, split_cost, split_seconds, unmatched_cost, len(tracks), current.count)

    def cost_of(t: int, i: int, b: int) -> float:
        return float(cost[i, b] + (0.0 if track_cost is None else track_cost[t, b]))

    first_member = [members[t][0] if members[t] else -1 for t in range(len(tracks))]
    margin = []
    for t, track in enumerate(tracks):
        best = math.inf
        a = first_member[t]
        for u, other in enumerate(tracks):
            b = first_member[u]
            if u == t or a < 0 or b < 0:
                continue
            swap = (cost_of(t, track[0], b) + cost_of(u, other[0], a) - cost_of(t, track[0], a)
                    - cost_of(u, other[0], b))
            best = min(best, float(swap))
        margin.append(best)
    for t, track in enumerate(tracks):  # two members that are not both real cannot be a split pair: keep the better
        if len(members[t]) == 2 and not (real[members[t][0]] and real[members[t][1]]):
            keep = min(members[t], key=lambda column: min(cost_of(t, i, column) for i in track))
            members[t] = [keep]
    taken = {column for member in members for column in member}
    free_real = [b for b in range(current.count) if b not in taken and real[b]]
    # A real multiplier left over next to a track whose complex member became real (a split), or next to a split
    # pair that kept one member, still real (the pair has not merged: merging makes it complex; its second member
    # moved too far for the assignment, as a heavily damped branch can in one step): the track's second member.
    for b in free_real:
        candidates = []
        for t, track in enumerate(tracks):
            if len(members[t]) != 1 or not real[members[t][0]]:
                continue
            partner = members[t][0]
            if np.sign(current.multipliers[partner].real) != np.sign(current.multipliers[b].real):
                continue
            if len(track) == 1 and not previous.is_real[track[0]]:
                mismatch = abs(0.5 * (log_radius[partner] + log_radius[b]) - previous_log_radius[track[0]])
                if mismatch <= split_scale:
                    candidates.append((float(mismatch), t))
            elif len(track) == 2:
                second = track[1] if cost_of(t, track[0], partner) <= cost_of(t, track[1], partner) else track[0]
                distance = float(multiplier_distance(previous.multipliers[[second]], current.multipliers[[b]])[0, 0])
                if distance <= SPLIT_BRANCH_MOVE:
                    candidates.append((distance, t))
        if candidates:
            _, t = min(candidates)
            members[t].append(b)
            taken.add(b)
            summed[t] += float(cost_of(t, tracks[t][0], b))
    new_modes = tuple(b for b in range(current.count) if b not in taken)
    return TrackContinuation(tuple(tuple(m) for m in members), tuple(summed), tuple(margin), new_modes)


def _assign(rows, row_cost: np.ndarray, seconds, unmatched_cost: float, track_count: int, mode_count: int
            ) -> tuple[list[list[int]], list[float]]:
    """The least-cost assignment of the member rows ``rows`` [(track, previous mode)] to the current modes:
    (members per track, summed cost per track). The rows in ``seconds`` (second members of split pairs) may find no
    mode of their own (the pair merged into a complex one): each has a private "no mode" column costing
    ``unmatched_cost``, as much as a mode twice as far as the farthest admissible split partner and of another shape
    and character."""
    padding = np.full((len(rows), len(seconds)), np.inf)
    for column, r in enumerate(seconds):
        padding[r, column] = unmatched_cost
    padded = np.concatenate([row_cost, padding], axis=1)
    finite = np.where(np.isfinite(padded), padded, 1e300)
    assigned_rows, assigned_columns = linear_sum_assignment(finite)
    members: list[list[int]] = [[] for _ in range(track_count)]
    summed = [0.0 for _ in range(track_count)]
    for row, column in zip(assigned_rows, assigned_columns):
        if column >= mode_count or not np.isfinite(padded[row, column]):
            continue  # a second member without a mode: the pair merged
        track = rows[row][0]
        members[track].append(int(column))
        summed[track] += float(row_cost[row, column])
    return members, summed
