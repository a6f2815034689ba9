"""Identification of periodic (rotor) systems: harmonic families, matching to Floquet exponents, once-per-rev data.

A linear system with period T = 2 pi / Omega (a two-bladed rotor, whose coefficients vary once per half revolution
or once per revolution) has solutions x(t) = p(t) exp(s t) with p periodic (Floquet 1883). Expanding p in a Fourier
series, a response carries the Floquet exponent s at every s + i k Omega, k integer: a harmonic family. A time-domain
identification (ERA, Prony, matrix pencil) models the response as time-invariant and so returns several poles of one
family, all with the same real part Re(s) and damped frequencies |Im(s) + k Omega|, while a Floquet analysis returns
each exponent with Im(s) known only modulo Omega. Hence (design document, "Time marching and identification"):

* compare frequencies modulo Omega: for a real signal the family of omega is {+-omega + k Omega}, which the folded
  frequency min(omega mod Omega, Omega - omega mod Omega) in [0, Omega/2] represents (:func:`folded_frequency`);
* compare the real part Re(s) directly; the damping ratio -Re(s)/|s| depends on the member of the family, so it is
  compared after moving the Floquet exponent onto the identified member's branch;
* sampled once per revolution, x_(j+1) = Phi x_j with the monodromy matrix Phi: the sequence is that of a
  time-invariant discrete system whose eigenvalues are the Floquet multipliers Lambda = exp(s T) themselves
  (:func:`identify_from_once_per_revolution`; the exponents then come out on the principal branch,
  |Im(s)| <= Omega / 2).

References
----------
Floquet, G. (1883). Sur les equations differentielles lineaires a coefficients periodiques. Ann. Sci. ENS 12, 47-88.
Peters, D. A. & Hohenemser, K. H. (1971). Application of the Floquet transition matrix to problems of lifting rotor
stability. J. American Helicopter Society 16(2), 25-33.
Juang, J.-N. & Pappa, R. S. (1985). An eigensystem realization algorithm for modal parameter identification and model
reduction. J. Guidance, Control, and Dynamics 8(5), 620-627.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ident.era import EraParameters, era
from ident.errors import IdentificationError
from ident.modal_estimates import IdentificationResult, IdentifiedMode
from ident.signal_checks import as_complex_vector, as_signal_matrix, check_positive_finite

#: Smallest ratio of extreme singular values of the sampled states accepted for the direct monodromy estimate.
MONODROMY_CONDITION_LIMIT = 1e-10


def frequency_modulo(angular_frequency: float, rotor_angular_speed: float) -> float:
    """``angular_frequency`` (rad/s) reduced modulo Omega = ``rotor_angular_speed`` (rad/s), in [0, Omega)."""
    omega = check_positive_finite(rotor_angular_speed, "rotor_angular_speed")
    return float(np.mod(angular_frequency, omega))


def folded_frequency(angular_frequency: float, rotor_angular_speed: float) -> float:
    """Representative in [0, Omega/2] of the harmonic family {+-omega + k Omega} of a real signal (rad/s)."""
    reduced = frequency_modulo(angular_frequency, rotor_angular_speed)
    return float(min(reduced, rotor_angular_speed - reduced))


def harmonic_family_distance(first: float, second: float, rotor_angular_speed: float) -> float:
    """min over k and sign of |first - (+-second + k Omega)| (rad/s): 0 when both frequencies are of one family."""
    return abs(folded_frequency(first, rotor_angular_speed) - folded_frequency(second, rotor_angular_speed))


class FamilyMemberSelection(enum.Enum):
    """Which identified member of a harmonic family represents it in a :class:`FloquetMatch`.

    ``LARGEST_PARTICIPATION``: the member carrying most of the response (usually the best-determined pole).
    ``SMALLEST_FREQUENCY_DIFFERENCE``: the member closest to the family in frequency modulo Omega.
    """

    LARGEST_PARTICIPATION = "largest_participation"
    SMALLEST_FREQUENCY_DIFFERENCE = "smallest_frequency_difference"


@dataclass(frozen=True, eq=False)
class FloquetMatch:
    """One Floquet exponent and the identified mode of its harmonic family that represents it.

    floquet_exponent: s_F as given (1/s). branch_exponent: s_F moved onto the identified mode's branch,
    Re(s_F) + i (+-Im(s_F) + harmonic_index Omega). harmonic_index, conjugate_branch: the branch (conjugate_branch
    True when the identified frequency is -Im(s_F) + k Omega). frequency_difference: identified angular frequency
    minus that of the branch (rad/s). real_part_difference: Re(s_identified) - Re(s_F) (1/s).
    damping_ratio_difference: damping ratio of the identified mode minus that of the branch exponent.
    n_family_members: identified modes found within the frequency tolerance of the family.
    """

    floquet_exponent: complex
    identified_mode: IdentifiedMode
    branch_exponent: complex
    harmonic_index: int
    conjugate_branch: bool
    frequency_difference: float
    real_part_difference: float
    damping_ratio_difference: float
    n_family_members: int


@dataclass(frozen=True, eq=False)
class FloquetComparison:
    """Result of :func:`match_to_floquet`: one row per distinct Floquet family matched, and those not found."""

    matches: tuple[FloquetMatch, ...]
    unmatched_exponents: tuple[complex, ...]
    rotor_angular_speed: float
    frequency_tolerance: float


def on_branch(exponent: complex, branch_frequency: float, rotor_angular_speed: float) -> complex:
    """The member of ``exponent``'s harmonic family, Re(s) + i (+-Im(s) + k Omega), whose frequency is closest to
    ``branch_frequency`` (rad/s): an identified pole put on a Floquet mode's frequency branch, so that the damping
    ratios -Re(s)/|s| of the two are formed at the same frequency."""
    candidates = []
    for sign in (1.0, -1.0):
        k = round((branch_frequency - sign * exponent.imag) / rotor_angular_speed)
        candidates.append(complex(exponent.real, sign * exponent.imag + k * rotor_angular_speed))
    return min(candidates, key=lambda s: abs(s.imag - branch_frequency))


def _branch(identified_frequency: float, exponent: complex, rotor_speed: float):
    """(harmonic index, conjugate flag, branch frequency) of the family member nearest ``identified_frequency``."""
    direct = round((identified_frequency - exponent.imag) / rotor_speed)
    conjugate = round((identified_frequency + exponent.imag) / rotor_speed)
    direct_frequency = exponent.imag + direct * rotor_speed
    conjugate_frequency = -exponent.imag + conjugate * rotor_speed
    if abs(identified_frequency - direct_frequency) <= abs(identified_frequency - conjugate_frequency):
        return int(direct), False, direct_frequency
    return int(conjugate), True, conjugate_frequency


def match_to_floquet(
    identified_modes,
    floquet_exponents,
    rotor_angular_speed: float,
    frequency_tolerance: float | None = None,
    selection: FamilyMemberSelection = FamilyMemberSelection.LARGEST_PARTICIPATION,
    minimum_participation: float = 0.0,
) -> FloquetComparison:
    """Match identified poles to Floquet exponents by frequency modulo Omega; compare real parts directly.

    ``identified_modes``: an :class:`IdentificationResult` or an iterable of :class:`IdentifiedMode`.
    ``floquet_exponents``: complex exponents s (1/s), any branch; exponents of one family (conjugates, branches
    differing by multiples of Omega, with equal real parts within ``frequency_tolerance`` in 1/s) are merged, keeping
    the first. ``rotor_angular_speed``: Omega (rad/s). ``frequency_tolerance``: largest distance modulo Omega
    (:func:`harmonic_family_distance`, rad/s) for a mode to belong to a family; ``None``: 0.01 Omega. Modes with
    participation below ``minimum_participation`` are ignored. A mode may represent several exponents when their
    families lie within the tolerance of each other.
    """
    omega = check_positive_finite(rotor_angular_speed, "rotor_angular_speed")
    tolerance = 0.01 * omega if frequency_tolerance is None else check_positive_finite(
        frequency_tolerance, "frequency_tolerance"
    )
    if not isinstance(selection, FamilyMemberSelection):
        raise IdentificationError(f"selection: expected a FamilyMemberSelection member, got {selection!r}")
    if isinstance(identified_modes, IdentificationResult):
        modes = identified_modes.modes
    else:
        try:
            modes = tuple(identified_modes)
        except TypeError:
            modes = (identified_modes,)
    if not all(isinstance(mode, IdentifiedMode) for mode in modes):
        raise IdentificationError(
            "identified_modes: expected an IdentificationResult or IdentifiedMode objects; pass result.modes"
        )
    exponents = as_complex_vector(floquet_exponents, "floquet_exponents")
    distinct: list[complex] = []
    for exponent in exponents:
        duplicate = any(
            harmonic_family_distance(exponent.imag, other.imag, omega) <= tolerance
            and abs(exponent.real - other.real) <= tolerance
            for other in distinct
        )
        if not duplicate:
            distinct.append(complex(exponent))
    candidates = [mode for mode in modes if mode.participation >= minimum_participation]
    matches = []
    unmatched = []
    for exponent in distinct:
        family = [
            mode
            for mode in candidates
            if harmonic_family_distance(mode.angular_frequency, exponent.imag, omega) <= tolerance
        ]
        if not family:
            unmatched.append(exponent)
            continue
        if selection is FamilyMemberSelection.LARGEST_PARTICIPATION:
            chosen = max(family, key=lambda mode: mode.participation)
        else:
            chosen = min(
                family, key=lambda mode: harmonic_family_distance(mode.angular_frequency, exponent.imag, omega)
            )
        index, conjugate, branch_frequency = _branch(chosen.angular_frequency, exponent, omega)
        branch_exponent = complex(exponent.real, branch_frequency)
        branch_damping = -branch_exponent.real / abs(branch_exponent) if abs(branch_exponent) > 0.0 else 0.0
        matches.append(
            FloquetMatch(
                floquet_exponent=exponent,
                identified_mode=chosen,
                branch_exponent=branch_exponent,
                harmonic_index=index,
                conjugate_branch=conjugate,
                frequency_difference=chosen.angular_frequency - branch_frequency,
                real_part_difference=chosen.real_part - exponent.real,
                damping_ratio_difference=chosen.damping_ratio - branch_damping,
                n_family_members=len(family),
            )
        )
    return FloquetComparison(tuple(matches), tuple(unmatched), omega, tolerance)


@dataclass(frozen=True, eq=False)
class OncePerRevolutionIdentification:
    """Floquet multipliers identified from once-per-revolution samples.

    era_result: ERA on the sampled sequence with sampling interval T = 2 pi / Omega; its modes' discrete eigenvalues
    are Floquet multipliers and their continuous eigenvalues Floquet exponents on the principal branch.
    floquet_multipliers: every ERA eigenvalue (conjugates included), sorted by decreasing modulus, read-only.
    monodromy_estimate: when the full state was sampled, the least-squares monodromy matrix Phi = X_1 X_0^+ from
    consecutive samples, else ``None``; monodromy_multipliers: its eigenvalues (same order), else ``None``.
    """

    rotor_angular_speed: float
    revolution_period: float
    era_result: IdentificationResult
    floquet_multipliers: np.ndarray
    monodromy_estimate: np.ndarray | None
    monodromy_multipliers: np.ndarray | None

    @property
    def floquet_exponents(self) -> np.ndarray:
        """ln(Lambda) / T on the principal branch (1/s), for ``floquet_multipliers``."""
        return np.log(self.floquet_multipliers) / self.revolution_period

    @property
    def monodromy_exponents(self) -> np.ndarray | None:
        """ln(Lambda) / T of the direct monodromy estimate, or ``None``."""
        if self.monodromy_multipliers is None:
            return None
        return np.log(self.monodromy_multipliers) / self.revolution_period


def _sorted_by_modulus(values: np.ndarray) -> np.ndarray:
    order = np.lexsort((values.imag, -np.abs(values)))
    result = np.asarray(values, dtype=complex)[order]
    result.setflags(write=False)
    return result


def identify_from_once_per_revolution(
    samples,
    rotor_angular_speed: float,
    era_parameters: EraParameters = EraParameters(),
    full_state: bool = False,
) -> OncePerRevolutionIdentification:
    """Floquet multipliers from a free response sampled once per revolution (at the same azimuth each time).

    ``samples``: (n_revolutions + 1, n_channels), row j at t = j T, T = 2 pi / ``rotor_angular_speed`` (rad/s).
    ERA (``era_parameters``) identifies the discrete system x_(j+1) = Phi x_j, whose eigenvalues are the Floquet
    multipliers. With ``full_state`` the channels are the complete state vector, and the monodromy matrix is also
    estimated directly by least squares, Phi = X_1 X_0^+ with X_0 = samples[:-1].T, X_1 = samples[1:].T; this needs
    at least as many revolutions as states and samples that span the state space (every mode excited).
    """
    omega = check_positive_finite(rotor_angular_speed, "rotor_angular_speed")
    data = as_signal_matrix(samples, name="samples")
    period = 2.0 * math.pi / omega
    result = era(data, period, era_parameters)
    multipliers = []
    for mode in result.modes:
        multipliers.append(mode.discrete_eigenvalue)
        if not mode.is_real_pole:
            multipliers.append(np.conj(mode.discrete_eigenvalue))
    monodromy = None
    monodromy_multipliers = None
    if full_state:
        n_revolutions, n_states = data.shape[0] - 1, data.shape[1]
        if n_revolutions < n_states:
            raise IdentificationError(
                f"samples: {n_revolutions} revolutions are too few for a direct monodromy estimate of "
                f"{n_states} states; record at least {n_states} revolutions or set full_state=False"
            )
        before, after = data[:-1].T, data[1:].T
        singular_values = np.linalg.svd(before, compute_uv=False)
        if singular_values[-1] <= MONODROMY_CONDITION_LIMIT * singular_values[0]:
            raise IdentificationError(
                "samples: the sampled states do not span the state space (smallest/largest singular value "
                f"{singular_values[-1] / singular_values[0]:.3g}); the response does not excite every mode, so the "
                "monodromy matrix is not determined; excite all modes or set full_state=False"
            )
        monodromy = np.linalg.lstsq(before.T, after.T, rcond=None)[0].T
        monodromy.setflags(write=False)
        monodromy_multipliers = _sorted_by_modulus(np.linalg.eigvals(monodromy))
    return OncePerRevolutionIdentification(
        rotor_angular_speed=omega,
        revolution_period=period,
        era_result=result,
        floquet_multipliers=_sorted_by_modulus(np.array(multipliers, dtype=complex)),
        monodromy_estimate=monodromy,
        monodromy_multipliers=monodromy_multipliers,
    )
