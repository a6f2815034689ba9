"""What the response itself shows while a simulation runs: the identified damping of the predicted modes and the
growth of the dominant coordinates, computed block by block (``sim.workflows.simulation_blocks``) with bounded memory.

Identified damping: for each predicted mode (``sim.workflows.onset_prediction``), moving-block analysis in sliding windows
(``ident.sliding_damping``) of the perturbation of its dominant coordinate, at the mode's predicted frequency at the
window centre; windows of ``WINDOW_REVOLUTIONS`` revolutions (block of half that: a Hann main lobe of +-0.5/rev,
which separates the wing modes of the baseline), one every ``HOP_REVOLUTIONS``. Only reliable windows (a straight
ln F line) are reported, each at its window centre, as Re(s)/Omega = -sigma/Omega and the damped frequency per rev.
The prediction only chooses where to look (coordinate and frequency); the damping comes from the response alone.

Growth: for each dominant coordinate, g = ln(a / a_limit) with a = sqrt(2) times the rms of the perturbation about
its mean over the last ``ENVELOPE_REVOLUTIONS`` revolutions (the amplitude of a sinusoid; unlike a peak it changes
smoothly from sample to sample) and a_limit the run's amplitude limit for its unit (g = 0 near where the run
stops); a straight line of slope 2 pi Re(s)/Omega per revolution where one mode dominates. Reported every
``ENVELOPE_SAMPLES_PER_REVOLUTION``-th of a revolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ident.sliding_damping import SlidingMovingBlock, SlidingWindowParameters
from sim.workflows.onset_prediction import OnsetPrediction
from sim.workflows.simulation_blocks import SimulationBlock

WINDOW_REVOLUTIONS = 8.0
HOP_REVOLUTIONS = 0.5
ENVELOPE_REVOLUTIONS = 2.0
ENVELOPE_SAMPLES_PER_REVOLUTION = 8


@dataclass(frozen=True)
class IdentifiedDamping:
    """A reliable window estimate of mode ``label`` on coordinate ``channel`` at ``time`` [s] (window centre):
    Re(s)/Omega and damped frequency [per rev], damping ratio [-]."""

    label: str
    channel: str
    time: float
    real_part_per_rev: float
    frequency_per_rev: float
    damping_ratio: float


@dataclass(frozen=True)
class GrowthSample:
    """ln(amplitude / limit) [-] of coordinate ``channel`` at ``time`` [s] (see the module docstring)."""

    channel: str
    time: float
    log_amplitude_ratio: float


@dataclass(frozen=True)
class MonitorUpdate:
    """What one block added: identified damping estimates and growth samples."""

    damping: tuple[IdentifiedDamping, ...]
    growth: tuple[GrowthSample, ...]


class ResponseMonitor:
    """Identified damping and growth of a running simulation (see the module docstring).

    prediction: the modes to look at; trim: the run's start (its displacement is the reference of the
    perturbation); step: the sampling interval [s]; translation_limit [m], rotation_limit [rad]: the run's amplitude
    limits.
    """

    def __init__(self, prediction: OnsetPrediction, trim, step: float, translation_limit: float,
                 rotation_limit: float) -> None:
        self.prediction = prediction
        omega = prediction.rotational_speed
        self._omega = omega
        period = 2.0 * math.pi / omega
        self._step = float(step)
        self._reference = np.array(trim.displacement)
        parameters = SlidingWindowParameters(WINDOW_REVOLUTIONS * period, HOP_REVOLUTIONS * period)
        self._inflow_times = np.zeros(0)
        self._inflow_values = np.zeros(0)
        self._analyses = []
        for mode in prediction.modes:
            self._analyses.append((mode, SlidingMovingBlock(
                self._step, parameters,
                lambda centre, mode=mode: float(mode.frequency_at(self._inflow_at(centre))) * omega)))
        layout = trim.model.layout
        self._channels = sorted({mode.channel_index for mode in prediction.modes})
        self._limits = np.array([translation_limit if layout.dofs[i].unit == "m" else rotation_limit
                                 for i in self._channels])
        self._channel_names = [layout.names[i] for i in self._channels]
        self._envelope_samples = max(2, int(round(ENVELOPE_REVOLUTIONS * period / self._step)))
        self._envelope_every = max(1, int(round(period / ENVELOPE_SAMPLES_PER_REVOLUTION / self._step)))
        self._recent = np.zeros((0, len(self._channels)))
        self._recent_times = np.zeros(0)
        self._samples_seen = 0
        self._history_samples = int(round(WINDOW_REVOLUTIONS * period / self._step)) + 2

    def _inflow_at(self, time: float) -> float:
        return float(np.interp(time, self._inflow_times, self._inflow_values))

    def push(self, block: SimulationBlock) -> MonitorUpdate:
        """Analyse the samples of ``block`` (consecutive with the previous ones)."""
        self._inflow_times = np.concatenate([self._inflow_times, block.time])[-self._history_samples:]
        self._inflow_values = np.concatenate([self._inflow_values, block.inflow_ratio])[-self._history_samples:]
        perturbation = block.displacement - self._reference
        damping = []
        for mode, analysis in self._analyses:
            for estimate in analysis.push(perturbation[:, mode.channel_index]):
                if not estimate.reliable:
                    continue
                damping.append(IdentifiedDamping(
                    mode.label, mode.channel, estimate.centre_time, estimate.real_part / self._omega,
                    estimate.angular_frequency / self._omega, estimate.damping_ratio))
        growth = []
        if self._channels:
            values = perturbation[:, self._channels]
            self._recent = np.concatenate([self._recent, values])
            self._recent_times = np.concatenate([self._recent_times, block.time])
            for local in range(block.sample_count):
                index = self._samples_seen + local
                if index % self._envelope_every or index + 1 < self._envelope_samples:
                    continue
                end = self._recent.shape[0] - (block.sample_count - local)
                window = self._recent[end - self._envelope_samples + 1:end + 1]
                amplitude = np.sqrt(2.0) * window.std(axis=0)
                ratio = np.log(np.maximum(amplitude, 1e-300) / self._limits)
                growth.extend(GrowthSample(name, float(block.time[local]), float(value))
                              for name, value in zip(self._channel_names, ratio))
            self._recent = self._recent[-self._envelope_samples:]
            self._recent_times = self._recent_times[-self._envelope_samples:]
        self._samples_seen += block.sample_count
        return MonitorUpdate(tuple(damping), tuple(growth))
