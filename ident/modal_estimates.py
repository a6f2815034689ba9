"""Result types shared by every identification method, and the step that turns discrete poles into modes.

Every method (ERA, Prony, matrix pencil) ends with a set of discrete-time poles z_i of a model sampled at the
interval dt. They are turned into modes the same way, in :func:`build_identification_result`:

* continuous eigenvalue s = ln(z) / dt with the principal logarithm, so Im(s) lies in (-pi/dt, pi/dt]; a real signal
  has its poles in conjugate pairs, and one mode is kept per pair (the member with Im(s) >= 0); real poles are kept
  as modes of their own (a negative real z is a pole at the Nyquist frequency pi/dt);
* the complex amplitudes c_i (one per channel) by linear least squares of the whole record on the identified poles,
  y_k ~ sum_i Re(c_i z_i^k) (the amplitude step of Prony's method, Hildebrand 1956; Marple 1987 ch. 11);
* per mode: ``amplitude`` = ||c_i|| (Euclidean norm over channels, the modal contribution at t = 0 is
  amplitude * Re(shape * exp(i initial_phase))), ``shape`` = c_i / ||c_i|| rotated so that its largest component is
  real and positive, ``participation`` = share of the mode in the sum of the modal energies over the record (modes
  are not orthogonal, so this is not a variance decomposition), and quality indicators (:class:`ModeQuality`).

Definitions: angular_frequency = Im(s) (damped frequency, rad/s), damping_ratio = -Re(s) / |s| (negative for a growing
mode), real_part = Re(s) (1/s). The modal phase collinearity (MPC, Pappa, Elliott & Schenk 1993) measures how close
the shape is to monophase (all entries in phase or in anti-phase). It is computed in the eigenvalue form of Pastor,
Binda & Harcarik (2012): MPC = ((l1 - l2) / (l1 + l2))^2 with l1 >= l2 the eigenvalues of the 2 x 2 matrix of inner
products of the real and imaginary parts of the shape (not mean-centred); it is invariant to a rotation of the shape,
1 for a monophase shape and 0 for a circular one; for two equal-magnitude entries with relative phase beta it is
cos^2(beta).
The modal assurance criterion (``ident.mode_tracking``) follows Allemang & Brown (1982).

References
----------
Pappa, R. S., Elliott, K. B. & Schenk, A. (1993). Consistent-mode indicator for the eigensystem realization algorithm.
J. Guidance, Control, and Dynamics 16(5), 852-858.
Pastor, M., Binda, M. & Harcarik, T. (2012). Modal assurance criterion. Procedia Engineering 48, 543-548.
Allemang, R. J. & Brown, D. L. (1982). A correlation coefficient for modal vector analysis. Proc. 1st IMAC, 110-116.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ident.hankel import conjugate_representative_indices, exponential_contributions, fit_exponential_coefficients
from ident.signal_checks import as_time_vector, check_positive_finite


class IdentificationMethod(enum.Enum):
    """Which algorithm produced an :class:`IdentificationResult`."""

    ERA = "eigensystem_realisation"
    CONTROL_ERA = "python_control_eigensystem_realisation"
    PRONY = "prony"
    MATRIX_PENCIL = "matrix_pencil"


@dataclass(frozen=True)
class ModeQuality:
    """Quality indicators of one identified mode, all in [0, 1] except ``fit_contribution``.

    modal_phase_collinearity:
        MPC of the shape (Pappa, Elliott & Schenk 1993); 1 for one channel.
    fit_contribution:
        Increase of the normalised reconstruction error of the whole record when this mode is left out, the others
        unchanged. Physical modes carrying the response score high; noise poles score near zero.
    extended_modal_amplitude_coherence:
        EMAC of ERA (Pappa, Elliott & Schenk 1993): agreement, in amplitude and phase, of the mode's last time-shifted
        blocks of the identified observability and controllability matrices with their prediction from the first
        block and the eigenvalue. ``None`` for methods without a realisation (Prony, matrix pencil).
    consistency:
        The consistent-mode indicator CMI = EMAC * MPC of Pappa et al. (1993) for ERA; ``None`` otherwise.
    """

    modal_phase_collinearity: float
    fit_contribution: float
    extended_modal_amplitude_coherence: float | None = None
    consistency: float | None = None


@dataclass(frozen=True, eq=False)
class IdentifiedMode:
    """One identified mode (a conjugate pair of poles, or one real pole). See the module docstring for definitions.

    continuous_eigenvalue: s (1/s), Im(s) >= 0.
    discrete_eigenvalue: z = exp(s dt), dt the sampling interval of the identification.
    shape: complex, one entry per channel, unit Euclidean norm, largest entry real positive (read-only array).
    amplitude: norm over channels of the complex modal amplitude at t = 0 (units of the signals).
    initial_phase: phase (rad) of the largest shape entry at t = 0.
    participation: share of the mode in the sum of the modal energies over the record.
    """

    continuous_eigenvalue: complex
    discrete_eigenvalue: complex
    shape: np.ndarray
    amplitude: float
    initial_phase: float
    participation: float
    quality: ModeQuality

    @property
    def angular_frequency(self) -> float:
        """Damped angular frequency Im(s), rad/s."""
        return float(self.continuous_eigenvalue.imag)

    @property
    def frequency_hz(self) -> float:
        """Damped frequency Im(s) / (2 pi), Hz."""
        return self.angular_frequency / (2.0 * math.pi)

    @property
    def undamped_angular_frequency(self) -> float:
        """|s|, rad/s."""
        return float(abs(self.continuous_eigenvalue))

    @property
    def real_part(self) -> float:
        """Re(s), 1/s (negative = decaying)."""
        return float(self.continuous_eigenvalue.real)

    @property
    def damping_ratio(self) -> float:
        """-Re(s) / |s| (negative = unstable); -1 or +1 for a real pole, 0 for s = 0."""
        magnitude = abs(self.continuous_eigenvalue)
        return float(-self.continuous_eigenvalue.real / magnitude) if magnitude > 0.0 else 0.0

    @property
    def is_real_pole(self) -> bool:
        """True when the discrete eigenvalue is real (no conjugate partner)."""
        return self.discrete_eigenvalue.imag == 0.0

    def frequency_per_rev(self, rotor_angular_speed: float) -> float:
        """Damped frequency in multiples of the rotor speed, Im(s) / Omega (``rotor_angular_speed`` in rad/s)."""
        return self.angular_frequency / check_positive_finite(rotor_angular_speed, "rotor_angular_speed")

    def contribution(self, times: np.ndarray) -> np.ndarray:
        """Modal response amplitude * Re(shape exp(i initial_phase) exp(s t)), shape (n_times, n_channels)."""
        times = as_time_vector(times)
        if self.amplitude == 0.0:
            return np.zeros((times.size, self.shape.size))
        weights = self.amplitude * np.exp(1j * self.initial_phase) * self.shape
        return (np.exp(self.continuous_eigenvalue * times)[:, np.newaxis] * weights[np.newaxis, :]).real


@dataclass(frozen=True, eq=False)
class IdentificationResult:
    """Modal model identified from a free response.

    method: the algorithm. model_order: number of discrete poles of the model (conjugates counted separately; the
    state dimension for ERA). sampling_interval: s. modes: one per conjugate pair or real pole, sorted by
    angular_frequency then real_part. singular_values: of the method's data matrix (block Hankel for ERA, stacked
    channel Hankel for Prony and the matrix pencil), descending, read-only. normalised_reconstruction_error:
    ||Y - Y_model||_F / ||Y||_F over the identification record. data_matrix_shape: (rows, columns) of that data
    matrix (for ERA q r x c). Times t = 0 at the first sample.
    """

    method: IdentificationMethod
    model_order: int
    sampling_interval: float
    modes: tuple[IdentifiedMode, ...]
    singular_values: np.ndarray
    normalised_reconstruction_error: float
    n_samples: int
    n_channels: int
    data_matrix_shape: tuple[int, int]

    def reconstruct(self, times) -> np.ndarray:
        """Model response at ``times`` (s, from the first sample), sum of the modal contributions.

        Shape (n_times, n_channels), also for one channel.
        """
        times = as_time_vector(times)
        total = np.zeros((times.size, self.n_channels))
        for mode in self.modes:
            total += mode.contribution(times)
        return total

    def nearest_mode(self, angular_frequency: float) -> IdentifiedMode:
        """The mode whose damped angular frequency (rad/s) is closest to ``angular_frequency``."""
        if not self.modes:
            raise LookupError("the identification result holds no modes")
        return min(self.modes, key=lambda mode: abs(mode.angular_frequency - angular_frequency))


def modal_phase_collinearity(shape: np.ndarray) -> float:
    """MPC of a complex shape vector (Pappa, Elliott & Schenk 1993; eigenvalue form of Pastor et al. 2012)."""
    shape = np.asarray(shape, dtype=complex)
    real, imaginary = shape.real, shape.imag
    covariance = np.array([[real @ real, real @ imaginary], [real @ imaginary, imaginary @ imaginary]])
    smaller, larger = np.linalg.eigvalsh(covariance)
    total = larger + smaller
    if total <= 0.0:
        return 0.0
    return float(((larger - smaller) / total) ** 2)


def build_identification_result(
    method: IdentificationMethod,
    discrete_eigenvalues: np.ndarray,
    signals: np.ndarray,
    sampling_interval: float,
    singular_values: np.ndarray,
    data_matrix_shape: tuple[int, int],
    extended_modal_amplitude_coherence: np.ndarray | None = None,
) -> IdentificationResult:
    """Modes, amplitudes and quality indicators from the poles of a real model fitted to ``signals``.

    ``discrete_eigenvalues`` are the model poles z (eigenvalues of a real matrix or roots of a real polynomial, in
    exact conjugate pairs). ``signals`` (n_samples, n_channels) is the record the model was identified from; the
    modal amplitudes are fitted to it by least squares. ``data_matrix_shape`` is that of the method's data matrix.
    ``extended_modal_amplitude_coherence`` (ERA only) is aligned with ``discrete_eigenvalues``.
    """
    eigenvalues = np.asarray(discrete_eigenvalues, dtype=complex)
    selected = conjugate_representative_indices(eigenvalues)
    representatives = eigenvalues[selected]
    n_samples, n_channels = signals.shape
    signal_norm = float(np.linalg.norm(signals))
    if representatives.size == 0:
        modes: tuple[IdentifiedMode, ...] = ()
        error = 1.0
    else:
        coefficients = fit_exponential_coefficients(representatives, signals)
        contributions = exponential_contributions(representatives, coefficients, np.arange(n_samples))
        residual = signals - contributions.sum(axis=0)
        residual_norm = float(np.linalg.norm(residual))
        error = residual_norm / signal_norm
        energies = np.einsum("mkc,mkc->m", contributions, contributions)
        energy_total = float(energies.sum())
        mode_list = []
        for index, pole in enumerate(representatives):
            coefficient = coefficients[index]
            amplitude = float(np.linalg.norm(coefficient))
            if amplitude > 0.0:
                phase = float(np.angle(coefficient[np.argmax(np.abs(coefficient))]))
                shape = coefficient * np.exp(-1j * phase) / amplitude
            else:
                phase = 0.0
                shape = np.zeros(n_channels, dtype=complex)
            shape.setflags(write=False)
            without = float(np.linalg.norm(residual + contributions[index])) / signal_norm
            mpc = modal_phase_collinearity(shape)
            if extended_modal_amplitude_coherence is None:
                quality = ModeQuality(modal_phase_collinearity=mpc, fit_contribution=without - error)
            else:
                emac = float(extended_modal_amplitude_coherence[selected[index]])
                quality = ModeQuality(
                    modal_phase_collinearity=mpc,
                    fit_contribution=without - error,
                    extended_modal_amplitude_coherence=emac,
                    consistency=emac * mpc,
                )
            mode_list.append(
                IdentifiedMode(
                    continuous_eigenvalue=complex(np.log(pole) / sampling_interval),
                    discrete_eigenvalue=complex(pole),
                    shape=shape,
                    amplitude=amplitude,
                    initial_phase=phase,
                    participation=float(energies[index] / energy_total) if energy_total > 0.0 else 0.0,
                    quality=quality,
                )
            )
        modes = tuple(sorted(mode_list, key=lambda mode: (mode.angular_frequency, mode.real_part)))
    singular_values = np.array(singular_values, dtype=float)
    singular_values.setflags(write=False)
    return IdentificationResult(
        method=method,
        model_order=int(eigenvalues.size),
        sampling_interval=float(sampling_interval),
        modes=modes,
        singular_values=singular_values,
        normalised_reconstruction_error=float(error),
        n_samples=n_samples,
        n_channels=n_channels,
        data_matrix_shape=(int(data_matrix_shape[0]), int(data_matrix_shape[1])),
    )
