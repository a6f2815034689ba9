"""Tracking Floquet modes along a parameter (ident.floquet_tracking) on families with known behaviour: a true
crossing (shapes kept), a veering (eigenvalue branches kept, shapes exchanged), a complex pair splitting into two
real multipliers and merging again, and the damped Mathieu equation through its 1/rev resonance tongue."""

import math

import numpy as np
import pytest

from ident.floquet import floquet
from ident.floquet_tracking import FloquetModes, continue_tracks, multiplier_distance

PERIOD = 0.5


def _multiplier(real_part, frequency):
    return np.exp(complex(real_part, frequency) * PERIOD)


def _follow(points):
    """Tracks of the first point continued through ``points`` (FloquetModes); [(members per track) per point]."""
    tracks = [(k,) for k in range(points[0].count)]
    history = [tracks]
    for previous, current in zip(points, points[1:]):
        continuation = continue_tracks(tracks, previous, current)
        tracks = [members for members in continuation.members]
        history.append(tracks)
    return history


def test_the_multiplier_distance_is_that_of_the_exponents_free_of_the_branch():
    """exp(s T) and exp((s + i 2 pi / T) T) are one multiplier; a conjugate is the same mode of a real system."""
    first = np.array([_multiplier(-0.1, 3.0)])
    assert multiplier_distance(first, first * np.exp(2j * math.pi))[0, 0] == pytest.approx(0.0, abs=1e-15)
    assert multiplier_distance(first, np.conj(first))[0, 0] == pytest.approx(0.0, abs=1e-15)
    shifted = np.array([_multiplier(-0.1 + 0.2 * math.pi / PERIOD, 3.0)])
    assert multiplier_distance(first, shifted)[0, 0] == pytest.approx(0.1, rel=1e-12)


def test_a_true_crossing_keeps_each_mode_on_its_own_shape():
    """Mode 0 (shape e1) rises through mode 1 (shape e2) in frequency without interacting; ordering by frequency
    would swap them at the crossing, the tracks do not."""
    e1, e2 = np.eye(2)
    points = []
    for frequency in np.linspace(2.0, 4.0, 41):
        multipliers = np.array([_multiplier(-0.05, frequency), _multiplier(-0.02, 3.0)])
        points.append(FloquetModes(multipliers, np.stack([e1, e2], axis=1).astype(complex)))
    for tracks in _follow(points):
        assert tracks == [(0,), (1,)]


def test_a_veering_keeps_the_eigenvalue_branches():
    """K(p) = [[1 + p, c], [c, 2 - p]] with c = 0.05: the eigenvalues approach within 2c at p = 0.5 and repel, their
    eigenvectors turn by 90 degrees. The tracks follow the continuous eigenvalue branches (the lower stays lower)."""
    points, lower = [], []
    for p in np.linspace(0.0, 1.0, 51):
        values, vectors = np.linalg.eigh(np.array([[1.0 + p, 0.05], [0.05, 2.0 - p]]))
        order = [1, 0] if p > 0.7 else [0, 1]  # the order given by the point does not matter
        frequency = np.sqrt(values)[order]
        points.append(FloquetModes(np.array([_multiplier(-0.01, f) for f in frequency]),
                                   vectors[:, order].astype(complex)))
        lower.append(order.index(0))
    history = _follow(points)
    for k, tracks in enumerate(history):
        assert tracks[0] == (lower[k],), k  # track 0 began on the lower branch and stays on it
    first_shape = points[0].vectors[:, history[0][0][0]]
    last_shape = points[-1].vectors[:, history[-1][0][0]]
    assert abs(np.vdot(first_shape, last_shape)) < 0.1  # its shape changed character through the veering


def test_a_complex_pair_splitting_into_two_real_multipliers_keeps_both_branches_in_one_track():
    """A pair r exp(+-i theta) meets the positive real axis and splits into r exp(+-kappa), then merges again:
    the track holds two members exactly while the multipliers are real, and no mode is left over."""
    points, split = [], []
    other = _multiplier(-0.3, 7.0)
    angles = np.linspace(0.2, -0.2, 41)  # > 0: complex pair at angle theta; < 0: real pair r exp(+-|theta|)
    for angle in angles:
        radius = 0.9
        shape = np.array([1.0, 0.5 + 0.3j, 0.0])
        if angle > 0:
            multipliers = np.array([radius * np.exp(1j * angle), other])
            vectors = np.stack([shape, [0.0, 0.0, 1.0]], axis=1)
            split.append(False)
        else:
            multipliers = np.array([radius * np.exp(-angle), radius * np.exp(angle), other])
            vectors = np.stack([shape.real + 0.1 * angle * shape.imag, shape.real - 0.1 * angle * shape.imag,
                                [0.0, 0.0, 1.0]], axis=1).astype(complex)
            split.append(True)
        points.append(FloquetModes(multipliers, vectors))
    tracks = [(0,), (1,)]
    for k in range(1, len(points)):
        continuation = continue_tracks(tracks, points[k - 1], points[k])
        tracks = list(continuation.members)
        assert continuation.new_modes == (), k
        assert len(tracks[0]) == (2 if split[k] else 1), k
        assert np.all(np.abs(points[k].multipliers[list(tracks[1])] - other) < 1e-12)


def test_a_split_keeps_its_second_real_multiplier_against_a_neighbour_that_prefers_it():
    """One step through a split: the pair 0.9 exp(+-0.02 i) becomes 0.9 exp(+-0.06) while a neighbouring mode
    (0.95 exp(0.05 i), another shape) stays where it is but carries a caller's track cost of 4 on itself and none on
    the others (as a character term can when the neighbour's own group no longer describes it). Taken alone, the
    neighbour's cheapest continuation is the growing real multiplier 0.956, near its own; but a complex pair cannot
    become one real multiplier, so the pair keeps both real ones and the neighbour continues on itself."""
    pair_shape = np.array([1.0, 0.5 + 0.3j, 0.0])
    neighbour_shape = np.array([0.0, 0.0, 1.0], dtype=complex)
    neighbour = 0.95 * np.exp(0.05j)
    previous = FloquetModes(np.array([0.9 * np.exp(0.02j), neighbour]), np.stack([pair_shape, neighbour_shape], 1))
    halves = [0.9 * np.exp(-0.06), 0.9 * np.exp(0.06)]
    current = FloquetModes(np.array([halves[0], halves[1], neighbour]),
                           np.stack([pair_shape.real, pair_shape.real, neighbour_shape], axis=1).astype(complex))
    track_cost = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 4.0]])
    continuation = continue_tracks([(0,), (1,)], previous, current, track_cost=track_cost)
    assert sorted(continuation.members[0]) == [0, 1]
    assert continuation.members[1] == (2,)
    assert continuation.new_modes == ()


def test_a_split_pair_keeps_a_second_real_multiplier_that_moved_far():
    """A split pair 0.9 exp(+-0.3) whose decaying multiplier falls fast, to 0.9 exp(-1.2) in one step (0.14/rev in the
    exponent; a caller's track cost of 10 on it, as a character term can give when the branch changes character):
    the assignment alone leaves it without a track, but the pair has not merged (its other member is still real), so
    the track keeps it and no mode appears."""
    shape = np.array([1.0, 0.5, 0.0], dtype=complex)
    other = np.array([0.0, 0.0, 1.0], dtype=complex)
    previous = FloquetModes(np.array([0.9 * np.exp(0.3), 0.9 * np.exp(-0.3), 0.3 * np.exp(2.0j)]),
                            np.stack([shape, shape, other], axis=1))
    current = FloquetModes(np.array([0.9 * np.exp(0.35), 0.9 * np.exp(-1.2), 0.3 * np.exp(2.0j)]),
                           np.stack([shape, shape, other], axis=1))
    track_cost = np.array([[0.0, 10.0, 10.0], [10.0, 10.0, 0.0]])
    continuation = continue_tracks([(0, 1), (2,)], previous, current, track_cost=track_cost)
    assert continuation.members == ((0, 1), (2,))
    assert continuation.new_modes == ()


def _mathieu_modes(stiffness: float, excitation: float, damping: float) -> FloquetModes:
    """x'' + 2 damping x' + (stiffness + excitation cos t) x = 0, period 2 pi: its Floquet modes."""
    def system(t):
        return np.array([[0.0, 1.0], [-(stiffness + excitation * math.cos(t)), -2.0 * damping]])

    result = floquet(system, 2.0 * math.pi, tolerance=1e-11)
    keep = np.flatnonzero(result.is_representative)
    return FloquetModes(result.multipliers[keep], result.periodic_eigenvectors[0][:, keep])


def test_the_damped_mathieu_equation_through_its_one_per_rev_tongue():
    """Through the second resonance tongue (stiffness near 1: natural frequency near 1/rev) the pair of multipliers
    becomes two positive real ones and then a pair again; one track follows it throughout, with two members exactly
    where the multipliers are real, and its growing member is unstable inside the tongue (|Lambda| > 1)."""
    stiffnesses = np.linspace(0.8, 1.3, 51)
    points = [_mathieu_modes(k, 0.6, 0.005) for k in stiffnesses]
    tracks = [tuple(range(points[0].count))] if points[0].count == 1 else [(0,)]
    assert points[0].count == 1  # a complex pair below the tongue
    unstable = []
    for k in range(1, len(points)):
        continuation = continue_tracks(tracks, points[k - 1], points[k])
        tracks = list(continuation.members)
        assert len(tracks) == 1 and continuation.new_modes == ()
        real = bool(np.all(points[k].is_real))
        assert len(tracks[0]) == (2 if real else 1), stiffnesses[k]
        unstable.append(np.max(np.abs(points[k].multipliers[list(tracks[0])])) > 1.0)
    assert any(unstable) and not unstable[-1]
