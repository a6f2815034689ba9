"""Floquet analysis from one of N symmetric passages (``ident.floquet.floquet``'s ``passage_symmetry``): with
A(t + T/N) = S A(t) S^-1, Phi(T) = S^N (S^-1 Phi(T/N))^N, and the sample propagators of the later passages are
S^k B S^-k. Checked against the integration of the whole period (two independent paths to the same monodromy),
including an S whose N-th power is -I (so the general composition, not Phi(T) = (S^-1 Phi(T/N))^N, is needed)."""

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from ident.errors import IdentificationError
from ident.floquet import floquet
from ident.periodic_matrix import PeriodicMatrix

PERIOD = 0.4


def symmetric_samples(rng, symmetry, passages, samples_per_passage, scale=3.0):
    """Samples A_k of one period with A_(k + j m) = S^j A_k S^-j (m samples per passage): random in the first."""
    n = symmetry.shape[0]
    first = scale * rng.standard_normal((samples_per_passage, n, n))
    inverse = np.linalg.inv(symmetry)
    blocks, current = [first], first
    for _ in range(1, passages):
        current = symmetry @ current @ inverse
        blocks.append(current)
    return np.concatenate(blocks)


def two_blade_symmetry():
    """Coordinates (teeter, blade 1, blade 2, wing x3): a blade passage swaps the blades, flips the teeter."""
    s = np.zeros((6, 6))
    s[0, 0] = -1.0
    s[1, 2] = s[2, 1] = 1.0
    s[3:, 3:] = np.eye(3)
    return s


def three_passage_symmetry_with_negative_cube():
    """S = -P, P cycling two triples of coordinates: S^3 = -I."""
    p = np.zeros((6, 6))
    for start in (0, 3):
        for k in range(3):
            p[start + (k + 1) % 3, start + k] = 1.0
    return -p


def matched_difference(first, second):
    distance = np.abs(first[:, None] - second[None, :])
    rows, columns = linear_sum_assignment(distance)
    return float(np.max(distance[rows, columns] / np.maximum(1.0, np.abs(first[rows]))))


@pytest.mark.parametrize("symmetry, passages", [(two_blade_symmetry(), 2),
                                                (three_passage_symmetry_with_negative_cube(), 3)])
def test_one_passage_gives_the_monodromy_of_the_whole_period(symmetry, passages):
    """Same multipliers (1e-11 relative), monodromy (1e-10 of its norm) and periodic eigenvectors (1e-9) as the
    integration over the whole period, for 1/N of the evaluations of A."""
    rng = np.random.default_rng(5 + passages)
    system = PeriodicMatrix.from_samples(symmetric_samples(rng, symmetry, passages, 4), PERIOD)
    samples = 24
    whole = floquet(system, PERIOD, eigenvector_samples=samples)
    passage = floquet(system, PERIOD, eigenvector_samples=samples, passage_symmetry=symmetry, passages=passages)
    assert passage.integrated_passages == passages and whole.integrated_passages == 1
    assert matched_difference(passage.multipliers, whole.multipliers) < 1e-11
    assert np.linalg.norm(passage.monodromy - whole.monodromy) < 1e-10 * np.linalg.norm(whole.monodromy)
    assert passage.steps == whole.steps
    assert passage.matrix_evaluations * passages == whole.matrix_evaluations
    order = [int(np.argmin(np.abs(whole.exponents - s))) for s in passage.exponents]
    assert np.allclose(passage.exponents, whole.exponents[order], rtol=0, atol=1e-9 * np.abs(whole.exponents).max())
    assert np.max(np.abs(passage.periodic_eigenvectors - whole.periodic_eigenvectors[:, :, order])) < 1e-9


def test_a_symmetry_the_system_does_not_have_is_refused():
    """The comparison can fail: a system without the symmetry, or another S, is refused with the size of the
    mismatch, and nothing is integrated."""
    rng = np.random.default_rng(3)
    symmetry = two_blade_symmetry()
    plain = PeriodicMatrix.from_samples(3.0 * rng.standard_normal((8, 6, 6)), PERIOD)
    with pytest.raises(IdentificationError, match="does not have the passage symmetry"):
        floquet(plain, PERIOD, passage_symmetry=symmetry, passages=2)
    symmetric = PeriodicMatrix.from_samples(symmetric_samples(rng, symmetry, 2, 4), PERIOD)
    with pytest.raises(IdentificationError, match="does not have the passage symmetry"):
        floquet(symmetric, PERIOD, passage_symmetry=np.eye(6), passages=2)


def test_bad_passage_arguments_name_what_is_wrong():
    rng = np.random.default_rng(4)
    symmetry = two_blade_symmetry()
    system = PeriodicMatrix.from_samples(symmetric_samples(rng, symmetry, 2, 4), PERIOD)
    with pytest.raises(IdentificationError, match="needs the passage_symmetry"):
        floquet(system, PERIOD, passages=2)
    with pytest.raises(IdentificationError, match="passages must be a whole number"):
        floquet(system, PERIOD, passage_symmetry=symmetry, passages=0)
    with pytest.raises(IdentificationError, match=r"must be a finite \(6, 6\) matrix"):
        floquet(system, PERIOD, passage_symmetry=np.eye(5), passages=2)
    with pytest.raises(IdentificationError, match="multiple of 12"):
        floquet(system, PERIOD, passage_symmetry=symmetry, passages=3, eigenvector_samples=16)
