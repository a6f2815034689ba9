"""The motion of one Floquet mode, x(t) = Re(a exp(s t) p(t)), over a few revolutions: what "the chord mode" or
"the 1/rev torsion divergence" moves, for an animation in the viewer.

The mode is named as a sweep from low inflow names it (``sim.workflows.sweep.analyze_by_continuation``). Its periodic
eigenvector p(t) (sampled at t_j = j T / M by ``ident.floquet``) is interpolated by its Fourier series, which is
exact for the band-limited samples, and multiplied by exp(i omega t) (growth removed: a steady animation of the
shape, however stable or unstable the mode) or by exp(s t) (growth shown). The exponent and the eigenvector are the
Floquet solver's own pair (the branch choice of the named mode shifts both and leaves x(t) unchanged). The
amplitude a is real and scales the largest coordinate over the first revolution, translations divided by the
rotor radius and angles in rad (``sim.solvers.linearization.model_scales``), to ``amplitude``; the elastic blade modal
coordinates count with their own values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.errors import ModeNotFoundError, SimulationError
from sim.solvers.linearization import model_scales
from sim.solvers.stability import StabilityMode, StabilityResult
from sim.workflows.sweep import analyze_by_continuation


@dataclass(frozen=True, eq=False)
class ModeAnimation:
    """One mode's motion: ``time`` (T,) [s]; ``displacement`` (T, n) absolute (trim plus the modal motion);
    ``mode`` the named mode (frequency, Re(s)/Omega, damping); ``growth_removed`` whether exp(Re(s) t) was left
    out; ``analysis`` the stability analysis it came from (its trim gives the model and the reference)."""

    mode: StabilityMode
    analysis: StabilityResult
    time: np.ndarray
    displacement: np.ndarray
    growth_removed: bool
    amplitude: float

    @property
    def perturbation(self) -> np.ndarray:
        return self.displacement - self.analysis.trim.displacement


def periodic_interpolation(samples: np.ndarray, period: float, time: np.ndarray) -> np.ndarray:
    """The trigonometric interpolant of ``samples`` (M, ...) taken at t_j = j T / M, evaluated at ``time`` (T,):
    (T, ...). Exact for a signal whose harmonics lie below M / 2 per period."""
    count = samples.shape[0]
    coefficients = np.fft.fft(samples, axis=0) / count
    harmonics = np.fft.fftfreq(count, 1.0 / count)
    if count % 2 == 0:  # the Nyquist harmonic is split evenly between +M/2 and -M/2 (real-valued when the data are)
        nyquist = count // 2
        coefficients = np.concatenate([coefficients, coefficients[nyquist:nyquist + 1] / 2.0])
        coefficients[nyquist] /= 2.0
        harmonics = np.concatenate([harmonics, [count / 2.0]])
        harmonics[nyquist] = -count / 2.0
    phase = np.exp(2j * math.pi * np.outer(np.asarray(time, dtype=float) / period, harmonics))
    return np.tensordot(phase, coefficients, axes=(1, 0))


def animate_mode(model, label: str, inflow_ratio: float, *, revolutions: float = 4.0,
                 samples_per_revolution: int = 32, amplitude: float = 0.01,
                 growth_removed: bool = True) -> ModeAnimation:
    """The motion of mode ``label`` at ``inflow_ratio`` (see the module docstring)."""
    if not (revolutions > 0 and samples_per_revolution >= 4 and amplitude > 0):
        raise SimulationError(f"mode animation over {revolutions} revolutions at {samples_per_revolution} samples "
                              f"each, amplitude {amplitude}: give positive revolutions and amplitude and at least 4 "
                              "samples per revolution")
    analysis = analyze_by_continuation(model, float(inflow_ratio))
    try:
        mode = analysis.mode(label)
    except ModeNotFoundError:
        labels = ", ".join(m.label for m in analysis.modes)
        raise ModeNotFoundError(f"--mode {label!r}: no such mode at inflow ratio {inflow_ratio:g}; modes there: "
                                f"{labels}") from None
    result = analysis.floquet
    n = analysis.trim.model.dimension
    period = result.period
    samples = int(round(revolutions * samples_per_revolution))
    time = np.arange(samples + 1) * period / samples_per_revolution
    shape = periodic_interpolation(result.periodic_eigenvectors[:, :n, mode.floquet_index], period, time)
    exponent = complex(result.exponents[mode.floquet_index])
    factor = np.exp(1j * exponent.imag * time) if growth_removed else np.exp(exponent * time)
    motion = np.real(shape * factor[:, None])
    first_revolution = time <= period * (1.0 + 1e-12)
    size = float(np.max(np.abs(motion[first_revolution] / model_scales(analysis.trim.model))))
    if size == 0.0:
        raise SimulationError(f"mode {label!r} at inflow ratio {inflow_ratio:g} has no displacement to animate")
    displacement = analysis.trim.displacement + motion * (amplitude / size)
    return ModeAnimation(mode, analysis, time, displacement, growth_removed, float(amplitude))
